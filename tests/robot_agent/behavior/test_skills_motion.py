"""Motion skills in situations: given this belief, GoTo / Face are (not) invocable and this
command comes out (robot frame)."""

import math

import pytest

from robot_agent.behavior.framework import BehaviorTree
from robot_agent.behavior.skills import Face, FaceParams, GoTo, GoToParams, MotionParams, drive
from robot_agent.behavior.skills.testing import ball, sit, step, team_velocity
from shared.geometry import ROBOT


def run(skill, x, y, phi, seconds=6.0, dt=1.0 / 30.0, **kw):
    """Execute the skill's commands on an ideal robot (the belief's velocity is the last
    command) until it is no longer in control; returns the poses visited and the last command."""
    tree = BehaviorTree(skill, debug=True)
    v = (0.0, 0.0, 0.0)
    poses, cmd = [(x, y, phi)], None
    for _ in range(int(seconds / dt)):
        s = sit(x, y, phi, v=v, dt=dt, **kw)
        cmd = tree.step(s)
        if cmd is None:
            break
        vx, vy = team_velocity(s, cmd)
        x, y, phi = x + vx * dt, y + vy * dt, phi + cmd.omega * dt
        v = (vx, vy, cmd.omega)
        poses.append((x, y, phi))
    return poses, cmd


def test_go_to_drives_straight_at_a_free_target_at_full_speed():
    cmd = step(GoTo((3.0, 0.0)), sit(dt=1.0))  # dt = 1 s: no acceleration limit
    assert cmd.vx == pytest.approx(MotionParams().max_speed)
    assert abs(cmd.vy) < 1e-9 and cmd.omega == 0.0
    assert cmd.kick == "none" and not cmd.dribbler


def test_go_to_command_is_in_the_robot_frame():
    # facing +y, the target at +x lies to the robot's right
    cmd = step(GoTo((3.0, 0.0)), sit(phi=math.pi / 2, dt=1.0))
    assert abs(cmd.vx) < 1e-6 and cmd.vy == pytest.approx(-MotionParams().max_speed)
    # facing -x, the target at +x lies behind
    cmd = step(GoTo((3.0, 0.0)), sit(phi=math.pi, dt=1.0))
    assert cmd.vx == pytest.approx(-MotionParams().max_speed) and abs(cmd.vy) < 1e-6


def test_go_to_brakes_into_the_target():
    far = step(GoTo((3.0, 0.0)), sit(dt=1.0))
    near = step(GoTo((0.3, 0.0)), sit(dt=1.0))
    assert 0.0 < near.vx < 0.5 * far.vx


def test_go_to_accelerates_gently_from_rest():
    cmd = step(GoTo((3.0, 0.0)), sit())
    p = MotionParams()
    assert 0.0 < math.hypot(cmd.vx, cmd.vy) <= p.max_accel / 30.0 + 1e-9


@pytest.mark.parametrize("oy, sign", [(0.1, -1.0), (-0.1, 1.0)])
def test_go_to_detours_on_the_side_away_from_an_obstacle(oy, sign):
    # obstacle slightly left (right) of the straight way: pass it on the right (left)
    cmd = step(GoTo((4.0, 0.0)), sit(obstacles=[(1.5, oy)], dt=1.0))
    assert cmd.vx > 0.0
    assert sign * cmd.vy > 0.3 * cmd.vx


def test_go_to_ignores_an_obstacle_off_the_way():
    cmd = step(GoTo((4.0, 0.0)), sit(obstacles=[(1.5, 1.5)], dt=1.0))
    assert abs(cmd.vy) < 1e-9


def test_go_to_goes_round_the_ball_only_when_asked():
    b = ball(1.0, 0.0)
    plain = step(GoTo((3.0, 0.0)), sit(b=b, dt=1.0))
    round_ = step(GoTo((3.0, 0.0), params=GoToParams(avoid_ball=True)), sit(b=b, dt=1.0))
    assert abs(plain.vy) < 1e-9 and abs(round_.vy) > 0.2


def test_go_to_turns_to_its_heading_on_the_way():
    cmd = step(GoTo((3.0, 0.0), heading=math.pi / 2), sit(dt=1.0))
    assert cmd.omega == pytest.approx(MotionParams().max_omega)
    cmd = step(GoTo((3.0, 0.0), heading=-0.2), sit(dt=1.0))
    assert cmd.omega == pytest.approx(-0.2 * MotionParams().k_phi)


def test_go_to_domain():
    g = GoTo((1.0, 0.0))
    assert g.invocation(sit())
    assert not g.invocation(sit(lost=True))
    assert not g.invocation(sit(x=0.95))  # arrived (within 0.1 m)
    assert g.commitment(sit(x=0.93))  # ... but once going, it goes on to within 0.05 m
    assert not g.commitment(sit(x=0.97))
    assert step(g, sit(x=1.0)) is None
    h = GoTo((1.0, 0.0), heading=math.pi / 2)
    assert h.invocation(sit(x=1.0))  # there, but not turned yet


def test_go_to_target_may_follow_the_situation():
    g = GoTo(lambda s: (s.ball[0] - 0.5, s.ball[1]))
    cmd = step(g, sit(b=ball(-3.0, 0.0), dt=1.0))
    assert cmd.vx < 0.0


def test_go_to_on_an_ideal_robot_reaches_the_target_around_an_obstacle():
    poses, cmd = run(GoTo((4.0, 0.0)), 0.0, 0.0, 0.0, obstacles=[(2.0, 0.05)])
    x, y, _ = poses[-1]
    assert cmd is None  # arrived: no longer in control
    assert math.hypot(x - 4.0, y) < 0.1
    gap = min(math.hypot(px - 2.0, py - 0.05) for px, py, _ in poses)
    assert gap > ROBOT.radius + 0.25  # never touched the obstacle's body


def test_drive_keeps_targets_inside_the_field():
    cmd = drive(sit(x=8.0, dt=1.0), (30.0, 0.0), None)
    # clipped to 9.4 m: 1.4 m away, braking sqrt(2 * 2 * 1.4) < 2.5
    assert cmd.vx == pytest.approx(math.sqrt(2.0 * 2.0 * 1.4))


def test_face_turns_the_short_way_to_a_point_without_moving():
    left = step(Face(point=(0.0, 2.0)), sit(dt=1.0))
    right = step(Face(point=(0.0, -2.0)), sit(dt=1.0))
    assert left.omega > 0.0 > right.omega
    assert left.vx == left.vy == 0.0
    assert abs(left.omega) <= MotionParams().max_omega
    behind = step(Face(heading=math.pi - 0.1), sit(phi=-math.pi + 0.2, dt=1.0))
    assert behind.omega < 0.0  # -pi + 0.2 -> pi - 0.1: 0.3 rad clockwise, not 5.98 counter-clockwise


def test_face_turn_rate_is_acceleration_limited():
    cmd = step(Face(heading=math.pi / 2), sit())
    assert 0.0 < cmd.omega <= MotionParams().max_alpha / 30.0 + 1e-9


def test_face_domain():
    f = Face(heading=0.5, params=FaceParams(tolerance=0.1))
    assert f.invocation(sit(phi=0.0))
    assert not f.invocation(sit(phi=0.45))
    assert f.commitment(sit(phi=0.43)) and not f.commitment(sit(phi=0.47))
    assert not f.invocation(sit(phi=0.0, lost=True))
    with pytest.raises(ValueError):
        Face()
