"""Kick skills in situations: passes dosed by the distance, a chip when an obstacle blocks the
flat line, shots at the side away from the keeper."""

import math

import pytest

from robot_agent.behavior.framework import BehaviorTree
from robot_agent.behavior.skills import (
    ChipKick,
    ChipParams,
    ChipShotParams,
    Pass,
    PassParams,
    Shoot,
    ShootParams,
    chip_height,
    chip_speed_for_range,
    choose_goal_aim,
    pass_speed,
    plan_chip_shot,
    plan_pass,
)
from robot_agent.behavior.skills.kicks import aim_heading_ok, beats_keeper, goal_line_crossing
from robot_agent.behavior.skills.testing import ball, mate, sit, step
from shared.geometry import BALL, FIELD, ROBOT


def holding(x=0.0, y=0.0, phi=0.0, **kw):
    """The robot with the ball in its mouth."""
    c, s = math.cos(phi), math.sin(phi)
    return sit(x, y, phi, b=ball(x + ROBOT.mouth_distance * c, y + ROBOT.mouth_distance * s), possession=True, **kw)


# --- passes ------------------------------------------------------------------------------------


def test_pass_speed_grows_with_the_distance_within_limits():
    p = PassParams()
    speeds = [pass_speed(d) for d in (1.0, 2.0, 4.0, 6.0, 8.0)]
    assert all(a < b for a, b in zip(speeds, speeds[1:]))
    assert pass_speed(0.0) == p.min_speed and pass_speed(100.0) == p.max_speed
    # the ball arrives at arrive_speed after rolling 4 m with rolling friction
    v = pass_speed(4.0)
    assert v * v - 2.0 * p.rolling_decel * 4.0 == pytest.approx(p.arrive_speed**2)


def test_aimed_pass_kicks_flat_with_the_dosed_speed():
    cmd = step(Pass((4.0 + ROBOT.mouth_distance, 0.0)), holding())
    assert cmd.kick == "flat" and cmd.kick_speed == pytest.approx(pass_speed(4.0))
    assert not cmd.dribbler
    near = step(Pass((2.0, 0.0)), holding())
    far = step(Pass((7.0, 0.0)), holding())
    assert near.kick_speed < cmd.kick_speed < far.kick_speed


def test_pass_takes_the_robots_own_motion_off_the_kick():
    still = step(Pass((5.0, 0.0)), holding())
    moving = step(Pass((5.0, 0.0)), holding(v=(1.0, 0.0, 0.0)))
    assert moving.kick_speed == pytest.approx(still.kick_speed - 1.0)


@pytest.mark.parametrize("ty, sign", [(4.0, 1.0), (-4.0, -1.0)])
def test_pass_not_aimed_turns_with_the_ball_first(ty, sign):
    cmd = step(Pass((1.0, ty)), holding(dt=1.0))
    assert cmd.kick == "none" and cmd.dribbler
    assert sign * cmd.omega > 0.0


def test_pass_to_a_teammate_despite_its_own_obstacle():
    s = holding(obstacles=[(4.0, 0.2)], mates=[mate(3, 4.0, 0.2)])
    cmd = step(Pass(teammate=3), s)
    assert cmd.kick == "flat"
    assert not Pass(teammate=4).invocation(s)  # unknown team-mate


def test_chip_when_an_obstacle_blocks_the_flat_pass():
    s = holding(obstacles=[(2.0, 0.05)])
    plan = plan_pass(s, (5.0, 0.0))
    assert plan is not None and plan.kind == "chip"
    cmd = step(Pass((5.0, 0.0)), s)
    assert cmd.kick == "chip" and cmd.kick_speed == pytest.approx(plan.speed)
    # the chip passes over the obstacle's body and lands at least at the target
    start = ROBOT.mouth_distance
    for u in (2.0 - 0.25 - start, 2.0 + 0.25 - start):
        assert chip_height(u, cmd.kick_speed) > ROBOT.height + BALL.radius
    assert cmd.kick_speed >= chip_speed_for_range(5.0 - start) - 1e-9
    # a clear line is a flat pass
    assert plan_pass(holding(obstacles=[(2.0, 1.5)]), (5.0, 0.0)).kind == "flat"


def test_no_pass_when_blocked_and_chipping_is_not_allowed_or_impossible():
    assert not Pass((5.0, 0.0), params=PassParams(allow_chip=False)).invocation(holding(obstacles=[(2.0, 0.0)]))
    # an obstacle right in front of the mouth: a 50 degree chip cannot get over it
    assert not Pass((5.0, 0.0)).invocation(holding(obstacles=[(0.9, 0.0)]))


def test_pass_domain():
    p = Pass((4.0, 0.0))
    assert not p.invocation(sit(b=ball(1.0, 0.0)))  # no ball in the mouth
    assert not p.invocation(holding(lost=True))
    assert not Pass((0.6, 0.0)).invocation(holding())  # too close to pass
    with pytest.raises(ValueError):
        Pass()


# --- chip kicks ------------------------------------------------------------------------------


def test_chip_kick_only_when_something_is_in_the_way():
    c = ChipKick((4.0, 0.0))
    assert not c.invocation(holding())
    s = holding(obstacles=[(2.0, 0.0)])
    assert c.invocation(s)
    cmd = step(c, s)
    assert cmd.kick == "chip" and 0.0 < cmd.kick_speed <= ChipParams().max_speed
    assert chip_height(2.0 - ROBOT.mouth_distance, cmd.kick_speed) > ROBOT.height


def test_chip_kick_out_of_reach_is_not_invocable():
    assert not ChipKick((4.0, 0.0)).invocation(holding(obstacles=[(4.0, 0.0)]))  # landing beyond 5 m: > 7 m/s
    assert ChipKick((3.0, 0.0)).invocation(holding(obstacles=[(2.0, 0.0)]))


def test_chip_kick_turns_first_when_not_aimed():
    cmd = step(ChipKick((0.0, 4.0)), holding(obstacles=[(0.0, 2.0)], dt=1.0))
    assert cmd.kick == "none" and cmd.omega > 0.0


# --- shots -----------------------------------------------------------------------------------


@pytest.mark.parametrize("keeper_y, aim_sign", [(0.5, -1.0), (-0.5, 1.0)])
def test_shot_aims_at_the_far_side_from_the_keeper(keeper_y, aim_sign):
    s = holding(5.0, 0.0, obstacles=[(8.6, keeper_y)])
    aim, margin = choose_goal_aim(s)
    assert aim[0] == 9.0 and aim_sign * aim[1] > 0.5
    # aimed there: a flat kick at full speed
    aimed = holding(5.0, 0.0, math.atan2(aim[1], 4.0), obstacles=[(8.6, keeper_y)])
    cmd = step(Shoot(), aimed)
    assert cmd.kick == "flat" and cmd.kick_speed == pytest.approx(ROBOT.max_kick_speed) and not cmd.dribbler
    # facing the keeper: it turns towards the aim instead
    cmd = step(Shoot(), holding(5.0, 0.0, math.atan2(keeper_y, 3.6), obstacles=[(8.6, keeper_y)], dt=1.0))
    assert cmd.kick == "none" and aim_sign * cmd.omega > 0.0


def test_shot_waits_while_the_heading_would_hit_the_post():
    # the keeper to the right: the aim is the left corner, 0.7 m out; a heading within the aim
    # tolerance of it that sends the ball 0.88 m out would meet the post (radius 0.0625 at
    # 1 m): the skill turns on instead of kicking
    keeper = [(8.6, -0.5)]
    aim, _ = choose_goal_aim(holding(5.0, 0.0, obstacles=keeper))
    assert aim[1] == pytest.approx(0.7)
    wide = holding(5.0, 0.0, math.atan2(0.88, 4.0), obstacles=keeper, dt=1.0)
    assert aim_heading_ok(wide, aim, ShootParams().lateral_tolerance, ShootParams().max_angle)
    cmd = step(Shoot(), wide)
    assert cmd.kick == "none" and cmd.omega < 0.0
    # the same heading, the ball inside the post: the shot goes
    assert step(Shoot(), holding(5.0, 0.0, math.atan2(0.8, 4.0), obstacles=keeper)).kick == "flat"
    # aimed, but driving sideways out: the ball keeps the robot's motion and would meet the post
    drifting = holding(5.0, 0.0, math.atan2(0.7, 4.0), obstacles=keeper, v=(0.0, 1.5, 0.0))
    assert goal_line_crossing(drifting, ROBOT.max_kick_speed) > 0.85
    assert step(Shoot(), drifting).kick == "none"


def test_shot_avoids_an_obstacle_on_one_side():
    # the keeper in the middle; a defender blocks the lines to the right-hand side
    s = holding(5.0, 0.0, obstacles=[(8.6, 0.0), (7.0, -0.4)])
    aim, _ = choose_goal_aim(s)
    assert aim[1] > 0.0


def test_shot_domain():
    sh = Shoot()
    assert sh.invocation(holding(5.0, 0.0))
    assert not sh.invocation(holding(-5.0, 0.0))  # too far
    assert not sh.invocation(sit(5.0, 0.0, b=ball(6.0, 0.0)))  # no ball in the mouth
    # the goal walled off
    wall = [(8.0, y) for y in (-1.0, -0.5, 0.0, 0.5, 1.0)]
    assert not sh.invocation(holding(5.0, 0.0, obstacles=wall))


def test_kick_skill_in_a_tree_stops_after_the_ball_left():
    tree = BehaviorTree(Pass((4.0, 0.0)), debug=True)
    assert tree.step(holding()).kick == "flat"
    assert tree.step(sit(b=ball(1.5, 0.0, vx=3.0))) is None  # the ball left the mouth: commitment false


def test_skills_compose_under_a_priority_arbitrator():
    from robot_agent.behavior.framework import PriorityArbitrator
    from robot_agent.behavior.skills import ApproachBall, Dribble

    root = PriorityArbitrator([Shoot(), Dribble((6.0, 0.0)), ApproachBall()], name="attack")
    tree = BehaviorTree(root, debug=True)
    cmd = tree.step(sit(3.0, 0.0, b=ball(4.0, 0.0)))
    assert tree.last_record.path[-1].name == "ApproachBall" and cmd.kick == "none"
    tree.step(holding(-3.0, 0.0))
    assert tree.last_record.path[-1].name == "Dribble"  # too far to shoot
    cmd = tree.step(holding(5.0, 0.0, obstacles=[(8.6, 0.5)]))
    assert tree.last_record.path[-1].name == "Shoot"


# --- chip shots over the keeper ------------------------------------------------------------------


def _chip_in_simulator(x, y, phi, speed, keeper):
    """Kick a chip of `speed` from the mouth of a robot at (x, y, phi), noise-free, against a keeper
    standing at `keeper` facing it: the events up to a goal or the ball out."""
    from sim.physics import Physics, PhysicsParams, RobotCommand

    ph = Physics(2, params=PhysicsParams(kick_speed_noise=0.0, kick_angle_noise=0.0))
    ph.place_robot(0, x, y, phi)
    ph.place_robot(1, keeper[0], keeper[1], math.pi)
    ph.place_ball(x + ROBOT.mouth_distance * math.cos(phi), y + ROBOT.mouth_distance * math.sin(phi))
    ph.set_command(1, RobotCommand(dribbler=False))
    ph.set_command(0, RobotCommand(kick="chip", kick_speed=speed, dribbler=False))
    events = []
    for k in range(90):
        for e in ph.step():
            if e.kind == "kick" or (e.kind == "touch" and e.robot == 0):
                continue
            events.append((e.kind, e.robot, e.info))
            if e.kind in ("goal", "out"):
                return events
        if k == 0:
            ph.set_command(0, RobotCommand(dribbler=False))
    return events


@pytest.mark.parametrize("d, keeper_y", [(2.5, 0.0), (3.0, 0.2), (3.5, -0.15), (4.0, 0.0)])
def test_chip_shot_drops_behind_the_keeper_under_the_bar_in_the_simulator(d, keeper_y):
    """The ball d m from the goal line, the keeper 0.6 m in front of it: the planned chip goes
    in without touching the keeper or the crossbar (the simulator's physics, kicked noise-free)."""
    hl = FIELD.half_length
    keeper = (hl - 0.6, keeper_y)
    x = hl - d - ROBOT.mouth_distance
    plan = plan_chip_shot(holding(x, 0.0, 0.0, obstacles=[keeper]))
    assert plan is not None and plan.margin >= ChipShotParams().min_margin
    assert _chip_in_simulator(x, 0.0, 0.0, plan.speed, keeper) == [("goal", 0, "")]
    # a flat shot at the same speed straight ahead hits the keeper: what the chip is for
    assert beats_keeper((x + ROBOT.mouth_distance, 0.0), (hl, 0.0), plan.speed, keeper) == -math.inf


def test_chip_shot_keeps_the_robots_own_motion():
    """The ball leaves with the robot's motion: driving at the goal, the chip is softer."""
    x = FIELD.half_length - 3.5 - ROBOT.mouth_distance
    still = plan_chip_shot(holding(x, 0.0, 0.0, obstacles=[(FIELD.half_length - 0.6, 0.0)]))
    moving = plan_chip_shot(holding(x, 0.0, 0.0, obstacles=[(FIELD.half_length - 0.6, 0.0)], v=(1.0, 0.0, 0.0)))
    assert still is not None and moving is not None and moving.speed < still.speed - 0.3


@pytest.mark.parametrize("case", ["keeper on its line", "opponent close ahead", "heading wide", "too far", "facing away"])
def test_no_chip_shot_where_none_scores(case):
    hl = FIELD.half_length
    x, phi, obstacles = hl - 3.5 - ROBOT.mouth_distance, 0.0, [(hl - 0.6, 0.0)]
    if case == "keeper on its line":  # no room between its top and the bar to drop the ball in
        obstacles = [(hl - 0.3, 0.0)]
    elif case == "opponent close ahead":  # the ball cannot rise over it
        obstacles.append((x + ROBOT.mouth_distance + 0.6, 0.0))
    elif case == "heading wide":  # crosses the goal line outside the posts
        phi = math.atan2(1.3, 3.5)
    elif case == "too far":  # beyond the kicker's 7 m/s
        x = hl - 7.0
    else:
        phi = math.pi / 2
    assert plan_chip_shot(holding(x, 0.0, phi, obstacles=obstacles)) is None


def test_chip_shot_once_turned_to_a_heading():
    """Facing the touch line, no chip now; turned on the spot to face the goal, one."""
    hl = FIELD.half_length
    s = holding(hl - 3.8, 0.3, math.pi / 2, obstacles=[(hl - 0.6, 0.0)], v=(0.0, 0.8, 0.0))
    assert plan_chip_shot(s) is None
    turned = plan_chip_shot(s, heading=math.atan2(-0.3, 3.8))
    assert turned is not None


def test_a_keeper_reacts_to_a_ball_kicked_from_beyond_its_sight_only_once_it_sees_it():
    """`beats_keeper`: within the keeper's sight the margin is reaction + the time to get into
    the way - the flight to the keeper's line; from farther out the ball flies the rest unseen
    first, by which the margin grows (the tournaments' goals: keepers moved 0.7-0.8 s after
    kicks from 6-7 m, 0.5-0.6 s after those from 5 m)."""
    hl = FIELD.half_length
    p = ShootParams()
    keeper = (hl - 0.6, 0.0)
    aim = (hl, 0.7)

    def plain(start: tuple[float, float], speed: float) -> float:
        ux, uy = aim[0] - start[0], aim[1] - start[1]
        n = math.hypot(ux, uy)
        rx, ry = keeper[0] - start[0], keeper[1] - start[1]
        need = abs(ry * ux / n - rx * uy / n) - (ROBOT.radius + BALL.radius)
        return p.keeper_reaction + math.sqrt(2.0 * need / p.keeper_accel) - (rx * ux + ry * uy) / n / speed

    near = (hl - 4.0, 0.5)
    assert beats_keeper(near, aim, 7.0, keeper) == pytest.approx(plain(near, 7.0))
    far = (hl - 8.0, 1.0)
    unseen = (math.hypot(keeper[0] - far[0], keeper[1] - far[1]) - p.keeper_sight) / 7.0
    assert unseen > 0.2
    assert beats_keeper(far, aim, 7.0, keeper) == pytest.approx(plain(far, 7.0) + unseen)
    assert beats_keeper(far, aim, 7.0, keeper, ShootParams(keeper_sight=20.0)) == pytest.approx(plain(far, 7.0))
