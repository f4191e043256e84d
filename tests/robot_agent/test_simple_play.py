"""SimplePlay in situations: given this belief and context, this kind of command comes out. Some
situations run a few seconds of an ideal kinematic robot (the command is executed exactly)."""

import math

import pytest

from robot_agent.behavior.simple_play import SimplePlay, time_decide
from robot_agent.interfaces import BallBelief, GameContext, ObstacleBelief, TeammateInfo, WorldBelief
from robot_agent.referee_state import RefereeState
from shared.geometry import BALL, FIELD, ROBOT

DT = 1.0 / 30.0


def ball(x, y, vx=0.0, vy=0.0, source="own", conf=0.9):
    return BallBelief(x, y, BALL.radius, vx, vy, 0.0, conf if source != "none" else 0.0, 0.1, source)


NO_BALL = ball(0.0, 0.0, source="none")


def belief(x=0.0, y=0.0, phi=0.0, b=NO_BALL, t=1.0, obstacles=(), mates=(), possession=False, omega=0.0):
    obs = tuple(ObstacleBelief(ox, oy, 0.0, 0.0, 0.25) for ox, oy in obstacles)
    return WorldBelief(t, x, y, phi, 0.0, 0.0, omega, 1.0, False, b, obs, tuple(mates), possession)


def referee(*commands):
    r = RefereeState()
    for i, (cmd, target) in enumerate(commands):
        r.on_command(cmd, target, float(i))
    return r


RUNNING = [("START", "both")]


def ctx(role, ref=None, number=2, strategy=None):
    return GameContext("blue", number, role=role, referee=ref if ref is not None else referee(*RUNNING), strategy=strategy or {})


def run(play, context, pose, b=NO_BALL, seconds=4.0, obstacles=(), mates=()):
    """Execute the commands on an ideal robot; returns the final pose and the last command."""
    x, y, phi = pose
    cmd = None
    for i in range(int(seconds / DT)):
        cmd = play.decide(belief(x, y, phi, b, t=i * DT, obstacles=obstacles, mates=mates), context)
        c, s = math.cos(phi), math.sin(phi)
        x += (c * cmd.vx - s * cmd.vy) * DT
        y += (s * cmd.vx + c * cmd.vy) * DT
        phi = (phi + cmd.omega * DT + math.pi) % (2 * math.pi) - math.pi
        context.referee.update(i * DT, b)
    return (x, y, phi), cmd


@pytest.mark.parametrize("phase_commands", [[("STOP", "both")], [], [("START", "both"), ("END_GAME", "both")]])
def test_stopped_or_ended_gives_zero_command(phase_commands):
    play = SimplePlay("blue", 2)
    cmd = play.decide(belief(b=ball(1.0, 0.0)), ctx("attacker", referee(*phase_commands)))
    assert (cmd.vx, cmd.vy, cmd.omega, cmd.kick, cmd.dribbler) == (0.0, 0.0, 0.0, "none", False)
    assert play.intention_path()[-1] == "stopped"


def test_attacker_behind_the_ball_drives_towards_it():
    play = SimplePlay("blue", 2)
    c = ctx("attacker")
    for i in range(10):
        cmd = play.decide(belief(-1.0, 0.0, 0.0, ball(0.0, 0.0), t=i * DT), c)
    assert cmd.vx > 0.2 and abs(cmd.vy) < 0.1 * cmd.vx
    assert cmd.dribbler and cmd.kick == "none"
    assert play.intention_path() == ["simple_play", "attacker", "take_ball"]


def test_attacker_in_front_of_the_ball_goes_around_it():
    play = SimplePlay("blue", 2)
    c = ctx("attacker")
    x, y, phi = 0.8, 0.05, math.pi
    min_dist = 9.0
    for i in range(int(4.0 / DT)):
        cmd = play.decide(belief(x, y, phi, ball(0.0, 0.0), t=i * DT), c)
        if play.intention_path()[-1] == "take_ball":
            break
        cs, sn = math.cos(phi), math.sin(phi)
        x += (cs * cmd.vx - sn * cmd.vy) * DT
        y += (sn * cmd.vx + cs * cmd.vy) * DT
        phi += cmd.omega * DT
        min_dist = min(min_dist, math.hypot(x, y))
    assert play.intention_path()[-1] == "take_ball"
    assert x < -0.3  # behind the ball, seen from the opponent goal
    assert min_dist > ROBOT.radius + BALL.radius  # never pushed it


def test_attacker_with_ball_near_goal_kicks():
    play = SimplePlay("blue", 2)
    # no keeper in sight: it would stand between ball and goal centre, so the far side is aimed at
    phi = math.atan2(-0.55 - 0.2, 9.0 - 5.5)
    b = ball(5.5 + ROBOT.mouth_distance * math.cos(phi), 0.2 + ROBOT.mouth_distance * math.sin(phi))
    cmd = play.decide(belief(5.5, 0.2, phi, b, possession=True), ctx("attacker"))
    assert cmd.kick == "flat" and 5.0 <= cmd.kick_speed <= 7.0
    assert play.intention_path()[-1] == "shoot"
    # and not twice in a row
    cmd2 = play.decide(belief(5.5, 0.2, phi, b, t=1.0 + DT, possession=True), ctx("attacker"))
    assert cmd2.kick == "none"
    # facing straight at the keeper it sees, it turns instead of shooting
    keeper = [(8.4, 0.35)]
    at_keeper = math.atan2(0.35 - 0.2, 8.4 - 5.5)
    play2 = SimplePlay("blue", 2)
    near = play2.decide(belief(5.5, 0.2, at_keeper, b, obstacles=keeper, possession=True), ctx("attacker"))
    assert near.kick == "none" and near.omega < 0.0


def test_attacker_shoots_from_farther_only_past_the_keeper():
    """From 5-7 m a shot must beat the keeper (it needs time to react and get there): to the
    far corner from straight ahead yes, from a wide angle at the near post no."""
    play = SimplePlay("blue", 2)
    rx, ry = 3.3, 0.0
    phi = math.atan2(-0.6 - ry, 9.0 - rx)
    b = ball(rx + ROBOT.mouth_distance * math.cos(phi), ry + ROBOT.mouth_distance * math.sin(phi))
    cmd = play.decide(belief(rx, ry, phi, b, obstacles=[(8.4, 0.0)], possession=True), ctx("attacker"))
    assert cmd.kick == "flat" and play.intention_path()[-1] == "shoot"
    play2 = SimplePlay("blue", 2)
    rx, ry = 3.5, 4.0
    phi = math.atan2(0.6 - ry, 9.0 - rx)
    b = ball(rx + ROBOT.mouth_distance * math.cos(phi), ry + ROBOT.mouth_distance * math.sin(phi))
    cmd = play2.decide(belief(rx, ry, phi, b, obstacles=[(8.5, 0.3)], possession=True), ctx("attacker"))
    assert cmd.kick == "none"


def test_attacker_aims_away_from_the_keeper():
    keeper = [(8.6, 0.4)]
    rx, ry = 5.0, 0.0
    away = math.atan2(-0.6 - ry, 9.0 - rx)
    at_keeper = math.atan2(0.4 - ry, 9.0 - rx)
    play = SimplePlay("blue", 2)
    b = ball(rx + 0.33, ry)
    assert play.decide(belief(rx, ry, at_keeper, b, obstacles=keeper, possession=True), ctx("attacker")).kick == "none"
    cmd = play.decide(belief(rx, ry, away, b, t=2.0, obstacles=keeper, possession=True), ctx("attacker"))
    assert cmd.kick == "flat"


def test_attacker_with_ball_far_or_blocked_dribbles():
    play = SimplePlay("blue", 2)
    c = ctx("attacker")
    for i in range(40):
        cmd = play.decide(belief(-3.0, 1.0, 0.0, ball(-2.67, 1.0), t=i * DT, possession=True), c)
    assert cmd.kick == "none" and cmd.dribbler
    assert 0.3 < math.hypot(cmd.vx, cmd.vy) <= play.params.dribble_speed + 1e-9
    assert play.intention_path()[-1] == "dribble_to_goal"
    blocked = play.decide(belief(5.0, 0.0, 0.0, ball(5.33, 0.0), t=5.0, obstacles=[(6.0, 0.0)], possession=True), c)
    assert blocked.kick == "none"


def test_attacker_scores_on_an_empty_goal():
    """Closed loop with an ideal robot and a simple ball: approach, dribble, shoot, goal."""
    play = SimplePlay("blue", 2)
    c = ctx("attacker")
    x, y, phi = -2.0, 1.5, 0.0
    bx, by, bvx, bvy = 2.0, -1.0, 0.0, 0.0
    for i in range(int(15.0 / DT)):
        dx, dy = bx - x, by - y
        fx, fy = math.cos(phi) * dx + math.sin(phi) * dy, -math.sin(phi) * dx + math.cos(phi) * dy
        poss = math.hypot(fx, fy) < ROBOT.mouth_distance + 0.08 and abs(math.atan2(fy, fx)) < ROBOT.mouth_half_angle
        cmd = play.decide(belief(x, y, phi, ball(bx, by, bvx, bvy), t=i * DT, possession=poss), c)
        cs, sn = math.cos(phi), math.sin(phi)
        vx, vy = cs * cmd.vx - sn * cmd.vy, sn * cmd.vx + cs * cmd.vy
        x, y, phi = x + vx * DT, y + vy * DT, phi + cmd.omega * DT
        if poss and cmd.kick == "flat":
            bvx, bvy = math.cos(phi) * cmd.kick_speed, math.sin(phi) * cmd.kick_speed
        elif poss and cmd.dribbler:
            bx, by, bvx, bvy = x + math.cos(phi) * ROBOT.mouth_distance, y + math.sin(phi) * ROBOT.mouth_distance, vx, vy
            continue
        d = math.hypot(bx - x, by - y)
        if d < ROBOT.radius + BALL.radius:  # pushed by the body
            nx, ny = (bx - x) / d, (by - y) / d
            bx, by = x + nx * (ROBOT.radius + BALL.radius), y + ny * (ROBOT.radius + BALL.radius)
        bx, by = bx + bvx * DT, by + bvy * DT
        if bx > FIELD.half_length:
            assert abs(by) < FIELD.goal_width / 2.0
            return
    pytest.fail(f"no goal: ball at ({bx:.2f}, {by:.2f})")


def test_goalkeeper_stays_between_ball_and_goal_facing_it():
    play = SimplePlay("blue", 1)
    for bxy in [(-5.0, 3.0), (-3.0, -2.0), (0.0, 0.0)]:
        (x, y, phi), _ = run(play, ctx("goalkeeper", number=1), (-8.5, 0.0, 0.0), ball(*bxy), seconds=3.0)
        gx, gy = -FIELD.half_length, 0.0
        # on the line goal centre -> ball, close to the goal
        to_ball = math.atan2(bxy[1] - gy, bxy[0] - gx)
        assert abs(math.atan2(y - gy, x - gx) - to_ball) < 0.1
        assert 0.3 < math.hypot(x - gx, y - gy) < 1.0
        assert abs(math.atan2(bxy[1] - y, bxy[0] - x) - phi) < 0.1  # facing the ball
        assert play.intention_path() == ["simple_play", "goalkeeper", "keep_goal"]


def test_goalkeeper_moves_to_block_a_shot():
    play = SimplePlay("blue", 1)
    cmd = None
    c = ctx("goalkeeper", number=1)
    for i in range(5):
        cmd = play.decide(belief(-8.4, 0.0, 0.0, ball(-5.0, 0.0, -5.0, -1.0), t=i * DT), c)
    assert play.intention_path()[-1] == "intercept"
    c2, s2 = math.cos(0.0), math.sin(0.0)
    assert s2 * cmd.vx + c2 * cmd.vy < -0.1  # towards negative y, where the ball goes


def test_goalkeeper_without_ball_turns_left_and_right():
    play = SimplePlay("blue", 1)
    c = ctx("goalkeeper", number=1)
    omegas = [play.decide(belief(-8.4, 0.0, 0.0, t=i * DT), c).omega for i in range(int(4.0 / DT))]
    assert max(omegas) > 0.3 and min(omegas) < -0.3
    assert play.intention_path()[-1] == "scan"


def test_field_players_spread_and_turn_without_ball():
    spots = {}
    for number, role in [(2, "attacker"), (3, "defender_left"), (4, "defender_right"), (5, "supporter")]:
        play = SimplePlay("blue", number)
        (x, y, _), cmd = run(play, ctx(role, number=number), (-1.0, 0.0, 0.0), NO_BALL, seconds=5.0)
        assert abs(cmd.omega) > 0.5  # looking around
        assert play.intention_path()[-1] == "search_ball"
        spots[role] = (x, y)
    pts = list(spots.values())
    assert min(math.hypot(a[0] - b[0], a[1] - b[1]) for i, a in enumerate(pts) for b in pts[i + 1:]) > 2.0


def test_defenders_block_the_line_ball_goal_on_their_sides():
    b = ball(0.0, 1.0)
    (lx, ly, _), _ = run(SimplePlay("blue", 3), ctx("defender_left", number=3), (-4.0, 0.0, 0.0), b)
    (rx, ry, _), _ = run(SimplePlay("blue", 4), ctx("defender_right", number=4), (-4.0, 0.0, 0.0), b)
    (ux, uy, _), _ = run(SimplePlay("blue", 6), ctx("libero", number=6), (-4.0, 0.0, 0.0), b)  # unknown role: a defender
    gx = -FIELD.half_length
    for x, y in [(lx, ly), (rx, ry), (ux, uy)]:
        assert gx + 2.0 < x < 0.0
        # close to the line goal -> ball
        ln = math.hypot(0.0 - gx, 1.0)
        dist = abs((x - gx) * 1.0 - y * (0.0 - gx)) / ln
        assert dist < 0.9
    assert ly > ry  # left is +y
    assert abs(uy - (ux - gx) / 9.0) < 0.2


def test_defender_clears_a_ball_near_the_own_penalty_area():
    play = SimplePlay("blue", 3)
    c = ctx("defender_left", number=3)
    for i in range(5):
        cmd = play.decide(belief(-5.0, 2.0, 0.0, ball(-6.0, 2.5), t=i * DT), c)
    assert play.intention_path()[-1] == "clear_ball"
    cmd = play.decide(belief(-6.4, 2.5, 0.3, ball(-6.07, 2.6), t=1.0, possession=True), c)
    assert cmd.kick == "flat"


def test_avoids_an_obstacle_in_the_way():
    play = SimplePlay("blue", 3)
    c = ctx("defender", number=3)
    (x, y, _), _ = run(play, c, (-8.0, 3.0, 0.0), ball(4.0, 3.0), seconds=0.3)  # get moving
    # an obstacle straight ahead on the way to the block position
    path_min = 9.0
    x, y, phi = -7.0, 0.0, 0.0
    obstacle = (-6.0, 0.05)
    for i in range(int(3.0 / DT)):
        cmd = play.decide(belief(x, y, phi, ball(4.0, 0.0), t=1.0 + i * DT, obstacles=[obstacle]), c)
        cs, sn = math.cos(phi), math.sin(phi)
        x += (cs * cmd.vx - sn * cmd.vy) * DT
        y += (sn * cmd.vx + cs * cmd.vy) * DT
        phi += cmd.omega * DT
        path_min = min(path_min, math.hypot(x - obstacle[0], y - obstacle[1]))
    assert path_min > 2 * ROBOT.radius + 0.05
    assert x > -5.5  # got past it


def test_commands_are_in_the_robot_frame_and_acceleration_limited():
    play = SimplePlay("blue", 3)
    c = ctx("defender", number=3)
    # facing +y (90 deg), the target lies in +x of the team frame: the robot must drive to its right
    first = play.decide(belief(-8.0, 0.0, math.pi / 2, ball(5.0, 0.0), t=0.0), c)
    assert math.hypot(first.vx, first.vy) <= play.params.max_accel * DT + 1e-9
    for i in range(30):
        cmd = play.decide(belief(-8.0, 0.0, math.pi / 2, ball(5.0, 0.0), t=(i + 1) * DT), c)
    assert cmd.vy < -0.5 and abs(cmd.vx) < abs(cmd.vy)


def test_opponent_set_piece_keeps_two_metres():
    for role, start in [("attacker", (1.5, 0.3, 0.0)), ("defender_left", (2.0, 1.2, 0.0)), ("supporter", (3.5, -0.5, 0.0)), ("defender", (0.9, 0.0, 0.0))]:
        play = SimplePlay("blue", 3)
        ref = referee(("STOP", "both"), ("FREEKICK", "opponent"))
        b = ball(2.0, 0.0)
        (x, y, _), cmd = run(play, ctx(role, ref, number=3), start, b, seconds=5.0)
        assert math.hypot(x - 2.0, y) >= 2.0, role
        assert play.intention_path()[-1] == "keep_distance"
        # after START, until the ball moved, still keeping away
        ref.on_command("START", "both", 10.0)
        (x, y, _), _ = run(play, ctx(role, ref, number=3), (x, y, 0.0), b, seconds=2.0)
        assert math.hypot(x - 2.0, y) >= 2.0, role
    # configurable distance
    play = SimplePlay("blue", 3)
    ref = referee(("FREEKICK", "opponent"))
    (x, y, _), _ = run(play, ctx("attacker", ref, number=3, strategy={"set_piece_distance": 3.0}), (1.5, 0.0, 0.0), ball(2.0, 0.0), seconds=5.0)
    assert math.hypot(x - 2.0, y) >= 3.0


@pytest.mark.parametrize("own", [True, False])
def test_kickoff_positions_in_own_half(own):
    roles = [(1, "goalkeeper"), (2, "attacker"), (3, "defender_left"), (4, "defender_right"), (5, "supporter")]
    starts = [(-8.0, 0.0), (3.0, 1.0), (2.0, -3.0), (0.5, 0.2), (4.0, 4.0)]
    for (number, role), (sx, sy) in zip(roles, starts):
        play = SimplePlay("blue", number)
        ref = referee(("STOP", "both"), ("KICKOFF", "own" if own else "opponent"))
        (x, y, phi), _ = run(play, ctx(role, ref, number=number), (sx, sy, math.pi), ball(0.0, 0.0), seconds=8.0)
        assert x <= 0.0, (role, x, y)
        if not own:
            assert math.hypot(x, y) >= FIELD.centre_circle_radius, role
        if own and role == "attacker":  # the taker: behind the ball, facing the opponent goal
            assert math.hypot(x + 0.5, y) < 0.15 and abs(phi) < 0.1


def test_own_set_piece_taker_goes_behind_the_ball_and_kicks_after_start():
    ref = referee(("STOP", "both"), ("THROWIN", "own"))
    play = SimplePlay("blue", 2)
    c = ctx("attacker", ref)
    bx, by = 3.0, FIELD.half_width - 0.25
    (x, y, phi), _ = run(play, c, (0.0, 0.0, 0.0), ball(bx, by), seconds=5.0)
    gx, gy = FIELD.half_length - bx, -by
    assert abs(math.atan2(by - y, bx - x) - math.atan2(gy, gx)) < 0.15  # behind, as seen from the goal
    assert abs(phi - math.atan2(gy, gx)) < 0.1
    assert play.intention_path()[-1] == "set_piece_position"
    ref.on_command("START", "both", 20.0)
    heading = math.atan2(gy, gx)
    mx, my = bx - math.cos(heading) * ROBOT.mouth_distance, by - math.sin(heading) * ROBOT.mouth_distance
    cmd = play.decide(belief(mx, my, heading, ball(bx, by), t=20.0, possession=True), c)
    assert cmd.kick == "flat" and play.intention_path()[-1] == "take_set_piece"
    # until the game runs, the taker does not touch the ball again (double touch)
    after = play.decide(belief(mx, my, heading, ball(bx + 0.3, by - 0.05, 4.0, -0.5), t=20.0 + DT), c)
    assert after.kick == "none" and play.intention_path()[-1] == "played_set_piece"
    ref.update(20.1, ball(bx + 1.0, by))
    ref.update(20.13, ball(bx + 1.2, by))
    ref.update(20.17, ball(bx + 1.4, by))
    assert ref.phase == "running"
    play.decide(belief(mx, my, heading, ball(bx + 1.2, by), t=20.2), c)
    assert play.intention_path()[-1] in ("take_ball", "go_behind_ball")


def test_own_set_piece_without_attacker_nearest_takes_it():
    ref = referee(("FREEKICK", "own"))
    mates = (TeammateInfo(4, 1.0, 1.0, 0.0, 0.0, 0.0, "defender_right", False, 0.1),)
    near = SimplePlay("blue", 3)
    far = SimplePlay("blue", 5)
    b = ball(0.0, 0.0)
    near.decide(belief(-0.8, 0.2, 0.0, b, mates=mates), ctx("defender_left", ref, number=3))
    far.decide(belief(-4.0, 0.2, 0.0, b, mates=mates), ctx("supporter", ref, number=5))
    assert near.intention_path()[-1] == "set_piece_position"
    assert far.intention_path()[-1] == "support_set_piece"
    # with an attacker in the team, the defender does not take it
    mates2 = mates + (TeammateInfo(2, 5.0, 0.0, 0.0, 0.0, 0.0, "attacker", False, 0.1),)
    other = SimplePlay("blue", 3)
    (x, y, _), _ = run(other, ctx("defender_left", ref, number=3), (-0.8, 0.2, 0.0), b, seconds=3.0, mates=mates2)
    assert math.hypot(x, y) >= 1.4  # out of the taker's way


def test_field_players_keep_out_of_the_own_goal_area():
    play = SimplePlay("blue", 3)
    (x, y, _), _ = run(play, ctx("defender", number=3), (-7.5, 0.0, 0.0), ball(-8.8, 0.3), seconds=4.0)
    assert not (x < -FIELD.half_length + FIELD.goal_area_depth + ROBOT.radius and abs(y) < FIELD.goal_area_width / 2.0)


def test_deterministic():
    def trace():
        play = SimplePlay("blue", 2)
        c = ctx("attacker")
        out = []
        for i in range(50):
            out.append(play.decide(belief(-1.0 + 0.02 * i, 0.5, 0.1 * i, ball(2.0, -1.0), t=i * DT, obstacles=[(0.5, 0.0)]), c))
        return out

    assert trace() == trace()


def test_timing_decide():
    print(f"\nSimplePlay.decide: {time_decide(cycles=1000) * 1e3:.3f} ms per cycle")
