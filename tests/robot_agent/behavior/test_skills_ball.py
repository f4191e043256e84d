"""Ball skills in situations: approach from behind, intercept a rolling ball, dribble, turn with
the ball; and the Situation's view of the ball."""

import math

import pytest

from robot_agent.behavior.framework import BehaviorTree
from robot_agent.behavior.skills import (
    ApproachBall,
    ApproachParams,
    Dribble,
    DribbleParams,
    InterceptBall,
    TurnWithBall,
    TurnWithBallParams,
    meet_point,
)
from robot_agent.behavior.skills.testing import NO_BALL, angle_between, ball, sit, step, team_velocity
from shared.geometry import BALL, ROBOT


# --- the situation ---------------------------------------------------------------------------


def test_situation_sees_the_ball_relative_to_the_robot():
    s = sit(1.0, 1.0, math.pi / 2, b=ball(1.0, 3.0))
    assert s.ball_rel == pytest.approx((2.0, 0.0))
    assert s.ball_distance == pytest.approx(2.0) and s.ball_bearing == pytest.approx(0.0)
    s = sit(0.0, 0.0, 0.0, b=ball(0.0, -1.0))
    assert s.ball_bearing == pytest.approx(-math.pi / 2)
    assert sit(b=NO_BALL).ball_known is False


def test_ball_in_mouth_from_possession_or_geometry():
    assert sit(b=ball(ROBOT.mouth_distance, 0.0)).ball_in_mouth
    assert not sit(b=ball(ROBOT.mouth_distance, 0.2)).ball_in_mouth  # beside the mouth
    assert not sit(b=ball(-ROBOT.mouth_distance, 0.0)).ball_in_mouth  # behind the robot
    assert not sit(b=ball(1.0, 0.0)).ball_in_mouth
    assert sit(b=ball(1.0, 0.0), possession=True).ball_in_mouth


# --- ApproachBall --------------------------------------------------------------------------------


def test_approach_from_behind_drives_at_the_ball_facing_the_goal_with_the_dribbler():
    cmd = step(ApproachBall(), sit(-1.0, 0.0, 0.0, b=ball(0.0, 0.0), dt=1.0))
    assert cmd.vx > 0.5 and abs(cmd.vy) < 0.05 * cmd.vx
    assert abs(cmd.omega) < 1e-6
    assert cmd.dribbler and cmd.kick == "none"


def test_approach_from_far_has_the_dribbler_off():
    cmd = step(ApproachBall(), sit(-4.0, 0.0, 0.0, b=ball(0.0, 0.0), dt=1.0))
    assert cmd.vx > 1.0 and not cmd.dribbler


@pytest.mark.parametrize("y, sign", [(0.05, 1.0), (-0.05, -1.0)])
def test_approach_from_in_front_goes_round_the_ball_on_the_nearer_side(y, sign):
    s = sit(0.8, y, math.pi, b=ball(0.0, 0.0), dt=1.0)
    vx, vy = team_velocity(s, step(ApproachBall(), s))
    assert sign * vy > 0.5  # round the side the robot is on ...
    assert angle_between(math.atan2(vy, vx), math.pi) > 0.5  # ... on a tangent, not at the ball


def test_approach_relative_to_another_target():
    # the same place in front of the ball is behind it when the ball is to go to the own goal
    s = sit(0.8, 0.0, math.pi, b=ball(0.0, 0.0), dt=1.0)
    cmd = step(ApproachBall(target=(-9.0, 0.0)), s)
    assert cmd.vx > 0.5 and abs(cmd.vy) < 0.05 * cmd.vx


def test_approach_domain():
    a = ApproachBall()
    assert not a.invocation(sit(b=NO_BALL))
    assert not a.invocation(sit(b=ball(1.0, 0.0), possession=True))
    assert not a.invocation(sit(b=ball(1.0, 0.0), lost=True))
    assert a.invocation(sit(b=ball(1.0, 0.0)))


def test_approach_keeps_its_lane_memory_out_of_control_only_near_the_ball():
    asked = []

    def target(s):
        asked.append(s)
        return (9.0, 0.0)

    a = ApproachBall(target=target)
    near = sit(-0.5, 0.0, 0.0, b=ball(0.0, 0.0))  # in the lane behind the ball
    a.transition(near)
    assert a.taking and len(asked) == 1  # out of control, near: the memory follows the lane
    far = sit(-3.0, 0.0, 0.0, b=ball(0.0, 0.0))  # in the lane too, but 3 m off
    a.transition(far)
    assert not a.taking and len(asked) == 1  # forgotten, and the target not asked for
    a.gain_control(far)
    a.transition(far)
    assert a.taking and len(asked) == 3  # in control: at any distance
    a.lose_control(far)
    assert not a.taking


def test_approach_on_an_ideal_robot_ends_with_the_ball_in_the_mouth_facing_the_goal():
    tree = BehaviorTree(ApproachBall(), debug=True)
    x, y, phi, v, dt = 1.2, 0.3, math.pi, (0.0, 0.0, 0.0), 1.0 / 30.0
    b = ball(0.0, 0.0)
    cmd = None
    for _ in range(int(8.0 / dt)):
        s = sit(x, y, phi, b=b, v=v, dt=dt)
        cmd = tree.step(s)
        if cmd is None:
            break
        rx, ry = s.ball_rel
        if abs(math.atan2(ry, rx)) > ROBOT.mouth_half_angle:  # the body never runs into the ball
            assert math.hypot(rx, ry) > ROBOT.radius + BALL.radius - 0.02
        vx, vy = team_velocity(s, cmd)
        x, y, phi = x + vx * dt, y + vy * dt, phi + cmd.omega * dt
        v = (vx, vy, cmd.omega)
    assert cmd is None, "did not get the ball"
    assert sit(x, y, phi, b=b).ball_in_mouth
    assert x < 0.0 and angle_between(phi, 0.0) < math.radians(15.0)


def _taking(params, x, y, phi=0.0):
    """An approach in the lane behind a ball at rest at the origin (to the opponent goal), the
    robot at (x, y, phi): its command, team-frame velocity, and whether it aligns."""
    a = ApproachBall(params=params)
    s = sit(x, y, phi, b=ball(0.0, 0.0), dt=1.0)
    a.gain_control(s)
    assert a.taking
    cmd = a.output(s)
    return cmd, team_velocity(s, cmd), a.aligning


def test_an_aligned_take_of_a_ball_at_rest_steps_sideways_before_the_contact():
    """0.1 m beside the line, close behind the ball, the mouth would meet the ball with its edge:
    with `align_width` the robot stops closing in and steps onto the line; without, or with the
    ball on the mouth's axis, it drives on at the ball; farther off it closes in, braking to stop
    `align_gap` short of the ball."""
    aligned = ApproachParams(align_width=0.05)
    x = -(ROBOT.mouth_distance + aligned.align_gap)
    cmd, (vx, vy), aligning = _taking(aligned, x, 0.1)
    assert aligning and vy < -0.1 and abs(vx) < 0.05  # to the line, not at the ball
    assert cmd.kick == "none"
    _, (vx, vy), aligning = _taking(ApproachParams(), x, 0.1)
    assert not aligning and vx > 0.3  # the default drives on
    _, (vx, _), aligning = _taking(aligned, x, 0.01)
    assert not aligning and vx > 0.3  # on the axis: on at the ball
    _, (far, _), aligning = _taking(aligned, -1.0, 0.1)
    _, (default, _), _ = _taking(ApproachParams(), -1.0, 0.1)
    assert aligning and 0.3 < far < default  # far off: closing in, more slowly
    # the heading counts too: square behind the ball but turned 15 degrees, the ball lies
    # beside the mouth's axis
    _, _, aligning = _taking(aligned, x, 0.0, math.radians(15.0))
    assert aligning


def test_an_aligning_approach_goes_on_only_once_well_inside_the_width():
    """Hysteresis: aligning, the robot waits until the ball lies within half of `align_width`
    of the axis; not aligning, it goes on up to the full width."""
    p = ApproachParams(align_width=0.06)
    a = ApproachBall(params=p)
    x = -(ROBOT.mouth_distance + 0.12)
    s = sit(x, 0.1, 0.0, b=ball(0.0, 0.0), dt=1.0)
    a.gain_control(s)
    a.output(s)
    assert a.aligning
    a.output(sit(x, 0.04, 0.0, b=ball(0.0, 0.0), dt=1.0))
    assert a.aligning  # 0.04 < 0.06, but not within 0.03 yet
    a.output(sit(x, 0.02, 0.0, b=ball(0.0, 0.0), dt=1.0))
    assert not a.aligning
    a.output(sit(x, 0.04, 0.0, b=ball(0.0, 0.0), dt=1.0))
    assert not a.aligning  # going on: up to the full width
    a.output(sit(x, 0.1, 0.0, b=ball(0.0, 0.0, vx=1.0), dt=1.0))
    assert not a.aligning  # a rolling ball is taken as it comes
    a.lose_control(s)
    assert not a.aligning


@pytest.mark.parametrize("y, phi", [(0.2, 0.0), (0.2, 0.3), (-0.3, -0.3)])
def test_an_aligned_approach_on_an_ideal_robot_takes_the_ball_on_the_mouth_centre(y, phi):
    """From beside the line, or turned, an ideal robot takes the ball within a few centimetres
    of the mouth's axis with `align_width`; without, the ball comes into the mouth off its centre
    (the mouth's edge: on a real body, its side)."""

    def take(params):
        tree = BehaviorTree(ApproachBall(params=params), debug=True)
        x, yy, ph, v, dt = -0.9, y, phi, (0.0, 0.0, 0.0), 1.0 / 30.0
        for _ in range(int(8.0 / dt)):
            s = sit(x, yy, ph, b=ball(0.0, 0.0), v=v, dt=dt)
            cmd = tree.step(s)
            if cmd is None:  # the ball in the mouth: how far beside its axis
                return abs(s.ball_rel[1])
            vx, vy = team_velocity(s, cmd)
            x, yy, ph = x + vx * dt, yy + vy * dt, ph + cmd.omega * dt
            v = (vx, vy, cmd.omega)
        raise AssertionError("did not get the ball")

    assert take(ApproachParams(align_width=0.05)) <= 0.025
    assert take(ApproachParams()) > 0.05


def _take_then(speed, act, seconds):
    """In the simulator's physics: a robot drives at `speed` into a ball at rest 1.5 m ahead,
    then acts: `act(situation, last)` (the belief taken from the truth; `last` the previous
    command in the team frame) gives a robot-frame command, or None to stop, for at most
    `seconds`. Returns (physics, whether the ball was taken, seconds after the take at which it
    first was out of the mouth, or None)."""
    import numpy as np

    from shared.kinematics import KINEMATICS
    from sim.physics import Physics, RobotCommand

    ph = Physics(1, rng=np.random.default_rng(0))
    ph.place_robot(0, -1.5, 0.0, 0.0)
    ph.place_ball(0.0, 0.0)
    dt, taken, lost, last = 1.0 / 30.0, None, None, (speed, 0.0, 0.0)
    for k in range(int((seconds + 2.0) / dt)):
        x, y, phi = (float(q) for q in ph.pose[0])
        if taken is None:
            command = (speed, 0.0, 0.0)
            taken = k if ph.ball_in_mouth(0) else None
        else:
            if lost is None and not ph.ball_in_mouth(0):
                lost = (k - taken) * dt
            if (k - taken) * dt > seconds:
                break
            bx, by = (float(q) for q in ph.ball_pos[:2])
            s = sit(x, y, phi, b=ball(bx, by), possession=bool(ph.ball_in_mouth(0)), v=tuple(float(q) for q in ph.vel[0]), dt=dt)
            cmd = act(s, last)
            if cmd is None:
                break
            command = (cmd.vx, cmd.vy, cmd.omega)
            c, sn = math.cos(phi), math.sin(phi)
            last = (c * cmd.vx - sn * cmd.vy, sn * cmd.vx + c * cmd.vy, cmd.omega)
        ph.set_command(0, RobotCommand(wheels=tuple(KINEMATICS.inverse(*command)), kick="none", kick_speed=0.0, dribbler=True))
        ph.step(dt)
    return ph, taken is not None, lost


@pytest.mark.parametrize("speed, target", [(1.2, (-3.0, 0.5)), (1.6, (-1.0, 3.0)), (1.6, (-2.0, -2.0))])
def test_a_ball_taken_at_speed_stays_in_the_mouth_dribbling_to_a_target_behind(speed, target):
    """In the simulator's physics: taken at `speed`, dribbled towards a target behind the
    robot (braking to turn): the ball stays in the mouth. Turning about the centre swept it out
    within 0.7 s."""
    import dataclasses

    from robot_agent.behavior.skills import dribble_command

    _, taken, lost = _take_then(speed, lambda s, last: dribble_command(dataclasses.replace(s, commanded=last), target), 3.0)
    assert taken
    assert lost is None, f"the ball rolled out after {lost:.2f} s"


# --- TurnWithBall: braking the forward motion ------------------------------------------------------


def test_turning_with_the_ball_brakes_the_forward_motion_gently():
    """Coming with 1.2 m/s, the turn slows the robot by `brake_accel` a cycle, not to a dead
    stop; at rest it turns on the spot."""
    from robot_agent.behavior.skills import turn_with_ball_command
    p = TurnWithBallParams()
    dt = 1.0 / 30.0
    moving = sit(0.0, 0.0, 0.0, b=ball(ROBOT.mouth_distance, 0.0), possession=True, v=(1.2, 0.0, 0.0), dt=dt)
    cmd = turn_with_ball_command(moving, math.pi / 2)
    assert cmd.vx == pytest.approx(1.2 - p.brake_accel * dt) and cmd.omega > 0.0 and cmd.dribbler
    turned = sit(0.0, 0.0, math.pi / 2, b=ball(0.0, ROBOT.mouth_distance), possession=True, v=(0.0, 1.2, 0.0), dt=dt)
    assert turn_with_ball_command(turned, math.pi).vx == pytest.approx(1.2 - p.brake_accel * dt)  # forward is the robot's
    still = sit(0.0, 0.0, 0.0, b=ball(ROBOT.mouth_distance, 0.0), possession=True, dt=dt)
    assert turn_with_ball_command(still, math.pi / 2).vx == 0.0


@pytest.mark.parametrize("speed", [0.9, 1.5])
def test_a_ball_taken_at_speed_stays_in_the_mouth_through_a_turn(speed):
    """In the simulator's physics: the robot takes a ball at rest at `speed` and turns with it
    by 90 degrees (`TurnWithBall`, the belief taken from the truth): the ball stays in the
    mouth. A dead stop at the contact (the turn before the braking) lost it."""
    tree = BehaviorTree(TurnWithBall(heading=math.pi / 2), debug=True)
    ph, taken, _ = _take_then(speed, lambda s, last: tree.step(s), 3.0)  # None once turned (or lost: checked below)
    assert taken
    assert ph.ball_in_mouth(0), "the ball rolled out of the mouth"
    assert angle_between(float(ph.pose[0][2]), math.pi / 2) < 2.0 * TurnWithBallParams().tolerance


# --- InterceptBall -------------------------------------------------------------------------------


def test_meet_point_lies_ahead_of_a_rolling_ball():
    s = sit(2.0, 3.0, math.pi, b=ball(0.0, 0.0, vx=0.0, vy=2.0))
    t, mx, my = meet_point(s)
    assert t > 0.3
    assert abs(mx) < 1e-9 and my > 0.5  # on the ball's way, ahead of it
    assert my <= 2.0 * t  # no farther than the ball rolls in that time
    faster = meet_point(sit(2.0, 3.0, math.pi, b=ball(0.0, 0.0, vx=0.0, vy=3.0)))
    assert faster[2] > my
    assert meet_point(sit(2.0, 3.0, b=ball(1.0, -1.0)))[1:] == (1.0, -1.0)  # lying: where it is


def test_intercept_drives_to_the_meet_point_not_at_the_ball():
    s = sit(2.0, 3.0, math.pi, b=ball(0.0, 0.0, vx=0.0, vy=3.0), dt=1.0)
    cmd = step(InterceptBall(), s)
    _, mx, my = meet_point(s)
    vx, vy = team_velocity(s, cmd)
    way = math.atan2(vy, vx)
    assert angle_between(way, math.atan2(my - 3.0, mx - 2.0)) < 0.2
    assert angle_between(way, math.atan2(-3.0, -2.0)) > 0.5
    assert vy > -0.6 * abs(vx)  # not running down to where the ball is now
    assert cmd.omega > 0.0  # facing pi, the ball at -124 degrees: the short way is counter-clockwise


def test_intercept_domain():
    i = InterceptBall()
    assert i.invocation(sit(3.0, 0.0, b=ball(0.0, 0.0, vx=1.0)))
    assert not i.invocation(sit(3.0, 0.0, b=ball(0.0, 0.0, vx=0.2)))  # lying: approach it instead
    assert i.commitment(sit(3.0, 0.0, b=ball(0.0, 0.0, vx=0.4)))  # slowed down, still rolling
    assert not i.invocation(sit(3.0, 0.0, b=NO_BALL))
    assert not i.invocation(sit(3.0, 0.0, b=ball(0.0, 0.0, vx=1.0), possession=True))


# --- Dribble ---------------------------------------------------------------------------------


def test_dribble_forward_with_the_dribbler_on():
    cmd = step(Dribble((4.0, 0.0)), sit(possession=True, b=ball(0.33, 0.0), dt=1.0))
    assert cmd.vx == pytest.approx(DribbleParams().speed)
    assert cmd.vy == 0.0 and cmd.omega == 0.0
    assert cmd.dribbler and cmd.kick == "none"


def test_dribble_accelerates_gently():
    cmd = step(Dribble((4.0, 0.0)), sit(possession=True))
    assert 0.0 < cmd.vx <= DribbleParams().accel / 30.0 + 1e-9


@pytest.mark.parametrize("ty, omega_sign", [(4.0, 1.0), (-4.0, -1.0)])
def test_dribble_to_the_side_turns_about_a_point_in_front(ty, omega_sign):
    cmd = step(Dribble((0.0, ty)), sit(possession=True, dt=1.0))
    assert cmd.vx == pytest.approx(0.0, abs=1e-9)  # 90 degrees off: no speed
    assert cmd.vy == pytest.approx(-cmd.omega * DribbleParams().pivot_distance)  # sideways only against the turn
    assert omega_sign * cmd.omega == pytest.approx(DribbleParams().omega)
    half = step(Dribble((3.0, 3.0)), sit(possession=True, dt=1.0))
    assert half.vx == pytest.approx(0.5 * DribbleParams().speed)  # 45 degrees: cos^2 = 0.5


def test_dribble_never_backwards():
    cmd = step(Dribble((-4.0, 0.1)), sit(possession=True, dt=1.0))
    assert cmd.vx == 0.0 and cmd.omega > 0.0 and cmd.vy == pytest.approx(-cmd.omega * DribbleParams().pivot_distance)


def test_dribble_steers_round_an_obstacle():
    cmd = step(Dribble((4.0, 0.0)), sit(possession=True, obstacles=[(1.5, 0.1)], dt=1.0))
    assert cmd.omega < 0.0 and cmd.vx > 0.0  # obstacle left of the way: steer right


def test_dribble_domain():
    d = Dribble((4.0, 0.0))
    assert not d.invocation(sit(b=ball(1.0, 0.0)))  # ball not in the mouth
    assert d.invocation(sit(b=ball(ROBOT.mouth_distance, 0.0)))
    assert not d.invocation(sit(3.8, 0.0, possession=True))  # arrived
    assert d.commitment(sit(3.8, 0.0, possession=True))
    assert not d.commitment(sit(3.9, 0.0, possession=True))


# --- TurnWithBall ----------------------------------------------------------------------------


@pytest.mark.parametrize("heading, sign", [(math.pi / 2, 1.0), (-math.pi / 2, -1.0)])
def test_turn_with_ball_turns_gently_about_a_point_in_front(heading, sign):
    p = TurnWithBallParams()
    cmd = step(TurnWithBall(heading=heading), sit(possession=True, dt=1.0))
    assert sign * cmd.omega == pytest.approx(p.omega)
    assert cmd.vx == 0.0 and cmd.vy == pytest.approx(-cmd.omega * p.pivot_distance)
    assert cmd.dribbler and cmd.kick == "none"
    slow = step(TurnWithBall(heading=heading), sit(possession=True))
    assert 0.0 < sign * slow.omega <= p.alpha / 30.0 + 1e-9


def test_turn_with_ball_domain():
    t = TurnWithBall(point=(0.0, 3.0))
    assert t.invocation(sit(possession=True))
    assert not t.invocation(sit(phi=math.pi / 2, possession=True))  # facing it already
    assert not t.invocation(sit(b=ball(2.0, 0.0)))  # no ball
