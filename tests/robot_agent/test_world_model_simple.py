"""The simple world model against synthetic truth: self-localization with drifting odometry and
delayed camera frames, ball filter, team ball, obstacles, possession, prediction."""

import math

import numpy as np
import pytest

from robot_agent.drivers.camera_model import CameraModelParams, DetectionCamera
from robot_agent.interfaces import (
    BallObservation,
    DriveCommand,
    ObstacleObservation,
    Odometry,
    TeamInfo,
    TeammateInfo,
    VisualObservation,
)
from robot_agent.vision.detections import DetectionVision
from robot_agent.world_model.prediction import own_motion
from robot_agent.world_model.simple import LineMap, SimpleWorldModel, time_update
from shared.geometry import BALL, FIELD, ROBOT, wrap_angle
from shared.simlink import CameraTruth

DT = 1.0 / 30.0
NO_TEAM = TeamInfo()


def odo(t, vx=0.0, vy=0.0, om=0.0):
    return Odometry(t, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), vx, vy, om)


def empty_obs(t, balls=(), obstacles=()):
    return VisualObservation(t, tuple(balls), np.zeros((0, 2)), tuple(obstacles))


def drive(seconds=40.0, seed=1, lines=True, latency=0.05, robots=((2.0, 1.0, 0.0), (-3.0, -2.0, 0.0), (4.0, -2.5, 0.0)), goals=False):
    """Drive waypoints around the field at up to 2 m/s while turning; the wheel odometry slips
    (scale errors, a yaw bias, noise); the camera frame is `latency` older than the encoders.
    Returns the position errors of the world model and of dead reckoning alone."""
    rng = np.random.default_rng(seed)
    cam = DetectionCamera(np.random.default_rng(seed + 100))
    vis = DetectionVision()
    wm = SimpleWorldModel(latency=0.0)
    if goals:
        wm.note_own_goal("blue")
    x, y, phi = -7.0, -3.0, 0.3
    wm.reset_pose(x, y, phi)
    dr = [x, y, phi]
    waypoints = [(6, -4), (6, 4), (-6, 4), (-6, -4), (0, 0), (7, 1), (-7, -1)]
    wi = 0
    wv = (0.0, 0.0)
    hist = [(0.0, x, y, phi)]
    err, dr_err = [], []
    lag = round(latency / DT)
    for i in range(int(seconds / DT)):
        t = (i + 1) * DT
        tx, ty = waypoints[wi % len(waypoints)]
        d = math.hypot(tx - x, ty - y)
        if d < 0.3:
            wi += 1
        sp = min(2.0, d)
        c, s = math.cos(phi), math.sin(phi)
        # towards the waypoint, accelerating as the wheels' traction allows (3 m/s^2)
        dvx, dvy = sp * (tx - x) / d - wv[0], sp * (ty - y) / d - wv[1]
        k = min(1.0, 3.0 * DT / max(math.hypot(dvx, dvy), 1e-9))
        wv = (wv[0] + k * dvx, wv[1] + k * dvy)
        wvx, wvy = wv
        vx, vy = c * wvx + s * wvy, -s * wvx + c * wvy  # robot frame
        om = 1.0 * math.sin(0.3 * t)
        ph = phi + 0.5 * om * DT
        x += (math.cos(ph) * vx - math.sin(ph) * vy) * DT
        y += (math.sin(ph) * vx + math.cos(ph) * vy) * DT
        phi = wrap_angle(phi + om * DT)
        hist.append((t, x, y, phi))
        # slipping wheels
        ovx = vx * 1.06 + 0.05 * rng.standard_normal()
        ovy = vy * 0.95 + 0.05 * rng.standard_normal()
        oom = om * 1.04 + 0.03 + 0.05 * rng.standard_normal()
        ph = dr[2] + 0.5 * oom * DT
        dr[0] += (math.cos(ph) * ovx - math.sin(ph) * ovy) * DT
        dr[1] += (math.sin(ph) * ovx + math.cos(ph) * ovy) * DT
        dr[2] += oom * DT
        tc, cx, cy, cphi = hist[max(0, len(hist) - 1 - lag)]
        obs = vis.process(cam.capture(CameraTruth(tc, (cx, cy, cphi), (1.0, 0.5, BALL.radius), robots, own_goal_blue=True if goals else None)))
        if not lines:
            obs = VisualObservation(obs.capture_time, obs.balls, np.zeros((0, 2)), obs.obstacles)
        wm.update(odo(t, ovx, ovy, oom), obs, NO_TEAM)
        b = wm.belief(t)
        err.append((math.hypot(b.x - x, b.y - y), abs(wrap_angle(b.phi - phi)), b.lost))
        dr_err.append(math.hypot(dr[0] - x, dr[1] - y))
    return np.array(err), np.array(dr_err), wm


def test_line_map_distance_matches_the_markings():
    m = LineMap.for_field(FIELD, 0.05, 2.0)
    xs = np.array([0.0, 0.3, -9.0, 2.0, -8.0, 5.0])
    ys = np.array([3.0, 0.0, 2.0, 0.0, 0.0, 6.2])
    d = m.distance(xs, ys)
    # on the centre line, 0.3 m from it, on the goal line, on the centre circle, 0.25 from the goal area's front, 0.2 outside
    assert np.allclose(d, [0.0, 0.3, 0.0, 0.0, 0.25, 0.2], atol=0.01)


def test_localization_keeps_the_pose_while_dead_reckoning_drifts():
    err, dr_err, wm = drive()
    mean_err = err[:, 0].mean()
    print(f"\nmean position error with line correction {mean_err:.3f} m (max {err[:, 0].max():.3f}),"
          f" heading {math.degrees(err[:, 1].mean()):.2f} deg; dead reckoning alone {dr_err.mean():.2f} m")
    assert mean_err < 0.1
    assert err[:, 0].max() < 0.3
    assert dr_err.mean() > 1.0
    assert not err[:, 2].any()  # never lost
    P = wm.pose_covariance
    assert P.shape == (3, 3) and np.array_equal(P, P.T) and np.all(np.linalg.eigvalsh(P) > 0.0)


def test_without_line_points_the_model_is_dead_reckoning():
    err, dr_err, _ = drive(seconds=15.0, lines=False)
    print(f"\nno line points: mean position error {err[:, 0].mean():.2f} m, dead reckoning {dr_err.mean():.2f} m")
    assert abs(err[:, 0].mean() - dr_err.mean()) < 0.2 * dr_err.mean() + 0.05


def test_wrong_start_pose_is_corrected():
    cam = DetectionCamera(np.random.default_rng(4))
    vis = DetectionVision()
    wm = SimpleWorldModel(latency=0.0)
    true = (-4.0, 1.0, 0.4)
    wm.reset_pose(true[0] + 0.4, true[1] - 0.3, true[2] + 0.08)
    for i in range(60):
        t = (i + 1) * DT
        wm.update(odo(t), vis.process(cam.capture(CameraTruth(t - 0.05, true, (30.0, 0.0, BALL.radius), ()))), NO_TEAM)
    b = wm.belief(2.0)
    assert math.hypot(b.x - true[0], b.y - true[1]) < 0.05
    assert abs(wrap_angle(b.phi - true[2])) < 0.02
    assert b.pose_quality > 0.7 and not b.lost


@pytest.mark.parametrize("push", [(0.3, 0.0, 0.0), (0.0, 0.5, 0.0), (0.0, 0.0, 0.3), (0.6, -0.4, 0.2)])
def test_a_push_the_wheels_did_not_feel_is_recovered(push):
    cam = DetectionCamera(np.random.default_rng(9))
    vis = DetectionVision()
    wm = SimpleWorldModel(latency=0.0)
    x, y, phi = -3.0, 1.0, 0.4
    wm.reset_pose(x, y, phi)
    for i in range(60):
        t = (i + 1) * DT
        if i == 20:  # a collision moves the robot; the encoders report nothing
            x, y, phi = x + push[0], y + push[1], phi + push[2]
        wm.update(odo(t), vis.process(cam.capture(CameraTruth(t - 0.05, (x, y, phi), (30.0, 0.0, BALL.radius), ((x + 1.5, y, 0.0),)))), NO_TEAM)
    b = wm.belief(t)  # 1.3 s after the push
    assert math.hypot(b.x - x, b.y - y) < 0.05 and abs(wrap_angle(b.phi - phi)) < 0.03
    assert not b.lost


def test_parallel_lines_correct_only_across_them():
    """Only the touch line in view: the fit pulls y and the heading, x stays with the odometry."""
    params = CameraModelParams(line_max_range=2.4, false_line_points_mean=0.0)
    cam = DetectionCamera(np.random.default_rng(5), params)
    vis = DetectionVision()
    wm = SimpleWorldModel(latency=0.0)
    x, y, phi = -4.5, -5.0, 0.0
    wm.reset_pose(x, y + 0.2, phi + 0.03)  # wrong across the line and in heading
    for i in range(90):
        t = (i + 1) * DT
        x += 0.5 * DT
        # the odometry says 0.7 m/s instead of 0.5: an x error builds up that lines cannot see
        wm.update(odo(t, 0.7, 0.0, 0.0), vis.process(cam.capture(CameraTruth(t, (x, y, phi), (30.0, 0.0, BALL.radius), ()))), NO_TEAM)
    b = wm.belief(t)
    assert abs(b.y - y) < 0.04
    assert abs(wrap_angle(b.phi - phi)) < 0.02
    assert abs((b.x - x) - 0.2 * 3.0) < 0.1  # the odometry's drift, neither more nor a jump


def test_nonsense_line_points_make_it_lost():
    rng = np.random.default_rng(6)
    wm = SimpleWorldModel(latency=0.0)
    wm.reset_pose(0.0, 0.0, 0.0)
    for i in range(60):
        t = (i + 1) * DT
        pts = rng.uniform(-4.0, 4.0, (80, 2)) + 0.0
        wm.update(odo(t), VisualObservation(t, (), pts, ()), NO_TEAM)
    b = wm.belief(t)
    assert b.lost and b.pose_quality < 0.5


def test_rolling_ball_velocity():
    cam = DetectionCamera(np.random.default_rng(7))
    vis = DetectionVision()
    wm = SimpleWorldModel(latency=0.0)
    pose = (0.0, -1.0, 0.5)
    wm.reset_pose(*pose)
    bx, by, bvx, bvy = -1.5, -2.5, 1.6, 1.2
    decel = 0.4
    for i in range(45):
        t = (i + 1) * DT
        tc = t - 0.05
        wm.update(odo(t), vis.process(cam.capture(CameraTruth(tc, pose, (bx, by, BALL.radius), ()))), NO_TEAM)
        sp = math.hypot(bvx, bvy)
        ns = sp - decel * DT
        bvx, bvy = bvx * ns / sp, bvy * ns / sp
        bx, by = bx + bvx * DT, by + bvy * DT
    b = wm.belief(t).ball
    assert b.source == "own"
    # the belief is at time t (latency 0): compare with the truth then
    assert math.hypot(b.vx - bvx, b.vy - bvy) < 0.25
    assert math.hypot(b.x - bx, b.y - by) < 0.15
    assert b.confidence > 0.8 and b.age < 0.1


def test_kicked_ball_is_followed_quickly():
    wm = SimpleWorldModel(latency=0.0)
    wm.reset_pose(0.0, 0.0, 0.0)
    t = 0.0
    for i in range(30):  # still ball at 1 m
        t = (i + 1) * DT
        wm.update(odo(t), empty_obs(t, [BallObservation(1.0, 0.0)]), NO_TEAM)
    x = 1.0
    for i in range(8):  # kicked at 5 m/s
        t += DT
        x += 5.0 * DT
        wm.update(odo(t), empty_obs(t, [BallObservation(x, 0.0)]), NO_TEAM)
    b = wm.belief(t).ball
    assert abs(b.vx - 5.0) < 0.8 and abs(b.x - x) < 0.15


def _deflected_ball(obstacle_at):
    """A ball rolling at 2 m/s along y = 0 that turns round at x = 2 (as off a robot standing
    there, seen as an obstacle when `obstacle_at`), seen from the origin with the camera's noise:
    the frames after the turn until the belief's velocity points back (vx < -1 m/s)."""
    rng = np.random.default_rng(3)
    wm = SimpleWorldModel(latency=0.0)
    wm.reset_pose(0.0, -1.5, 0.0)
    x, vx, t = 0.5, 2.0, 0.0
    turned = None
    for i in range(60):
        t = (i + 1) * DT
        if turned is None and x >= 2.0:
            vx, turned = -1.5, i
        x += vx * DT
        d = math.hypot(x, 1.5)
        r = d + (0.01 + 0.008 * d * d) * rng.standard_normal()
        a = math.atan2(1.5, x) + 0.01 * rng.standard_normal()
        obstacles = [ObstacleObservation(2.0 + ROBOT.radius + BALL.radius, 1.5, 0.5)] if obstacle_at else []
        wm.update(odo(t), empty_obs(t, [BallObservation(r * math.cos(a), r * math.sin(a))], obstacles), NO_TEAM)
        if turned is not None and wm.belief(t).ball.vx < -1.0:
            return i - turned
    return 99


def test_a_ball_turned_round_at_a_robot_is_followed_within_a_few_frames():
    """Where the ball may touch a robot its velocity may change at once (a kick, a deflection):
    a misfit there lets the velocity follow the sightings within frames; in open field the
    same turn (no robot there) takes the filter's ordinary, smooth course."""
    at_robot, in_open = _deflected_ball(True), _deflected_ball(False)
    assert at_robot <= 5
    assert in_open > at_robot + 3


def test_a_lone_false_ball_is_ignored():
    wm = SimpleWorldModel(latency=0.0)
    wm.reset_pose(0.0, 0.0, 0.0)
    for i in range(30):
        t = (i + 1) * DT
        balls = [BallObservation(-2.0, 3.0, None, 1.0)] if i == 20 else [BallObservation(2.0, 0.0)]
        wm.update(odo(t), empty_obs(t, balls), NO_TEAM)
        b = wm.belief(t).ball
        if i > 2:
            assert math.hypot(b.x - 2.0, b.y) < 0.1


def test_team_ball_when_own_absent_and_none_when_nothing_known():
    wm = SimpleWorldModel(latency=0.0)
    wm.reset_pose(0.0, 0.0, 0.0)
    wm.update(odo(1.0), empty_obs(1.0), NO_TEAM)
    assert wm.belief(1.0).ball.source == "none"
    assert wm.belief(1.0).ball.confidence == 0.0
    team = TeamInfo(received_time=1.0, ball=(3.0, -2.0, 0.0, 0.0), ball_age=0.2)
    wm.update(odo(1.1), empty_obs(1.1), team)
    b = wm.belief(1.1).ball
    assert b.source == "team" and (b.x, b.y) == (3.0, -2.0) and abs(b.age - 0.3) < 1e-9
    assert 0.0 < b.confidence < 1.0
    # own sightings (two agreeing) take over
    for i in range(3):
        t = 1.2 + i * DT
        wm.update(odo(t), empty_obs(t, [BallObservation(1.0, 1.0)]), team)
    b = wm.belief(t).ball
    assert b.source == "own" and math.hypot(b.x - 1.0, b.y - 1.0) < 0.05
    # not seen for a while: the fresher team ball wins again, with decaying confidence
    team2 = TeamInfo(received_time=t + 1.0, ball=(4.0, 0.0, 0.0, 0.0), ball_age=0.1)
    wm.update(odo(t + 1.0), empty_obs(t + 1.0), team2)
    b2 = wm.belief(t + 1.0).ball
    assert b2.source == "team" and b2.x == pytest.approx(4.0)


def test_confidence_decays_with_age():
    wm = SimpleWorldModel(latency=0.0)
    wm.reset_pose(0.0, 0.0, 0.0)
    for i in range(3):
        t = (i + 1) * DT
        wm.update(odo(t), empty_obs(t, [BallObservation(2.0, 0.0)]), NO_TEAM)
    c0 = wm.belief(t).ball.confidence
    c1 = wm.belief(t + 2.0).ball.confidence
    assert c0 > 0.9 and c1 < 0.5 * c0


def test_possession():
    wm = SimpleWorldModel(latency=0.0)
    wm.reset_pose(1.0, 1.0, math.pi / 2)
    for i in range(4):
        t = (i + 1) * DT
        wm.update(odo(t), empty_obs(t, [BallObservation(ROBOT.mouth_distance, 0.02)]), NO_TEAM)
    b = wm.belief(t)
    assert b.ball_possession
    assert b.ball.x == pytest.approx(1.0, abs=0.05) and b.ball.y == pytest.approx(1.0 + ROBOT.mouth_distance, abs=0.05)
    wm2 = SimpleWorldModel(latency=0.0)
    wm2.reset_pose(1.0, 1.0, 0.0)
    for i in range(4):
        t = (i + 1) * DT
        wm2.update(odo(t), empty_obs(t, [BallObservation(0.0, ROBOT.mouth_distance)]), NO_TEAM)  # beside
    assert not wm2.belief(t).ball_possession


def test_prediction_uses_the_commanded_motion():
    wm = SimpleWorldModel(latency=0.15)
    wm.reset_pose(0.0, 0.0, 0.0)
    wm.update(odo(1.0), None, NO_TEAM)
    b = wm.belief(1.0)
    assert b.time == pytest.approx(1.15) and b.x == pytest.approx(0.0)
    wm.note_command(DriveCommand(vx=2.0), 1.0)
    b = wm.belief(1.0)
    # towards 2 m/s through the drive's lag, accelerating at most max_accel (3.5 m/s^2) over
    # 0.15 s: 0.5 m/s and 4 cm at most, clearly moving
    a = wm.params.max_accel
    assert 0.02 < b.x <= 0.5 * a * 0.15**2 + 1e-6 and 0.3 < b.vx <= a * 0.15 + 1e-6
    # a ball in the mouth moves with the robot
    for i in range(3):
        t = 1.0 + (i + 1) * DT
        wm.update(odo(t), empty_obs(t, [BallObservation(ROBOT.mouth_distance, 0.0)]), NO_TEAM)
    wm.note_command(DriveCommand(vx=2.0), t)
    b = wm.belief(t)
    assert b.ball_possession and b.ball.x - b.x == pytest.approx(ROBOT.mouth_distance, abs=0.05)


def test_rolling_ball_prediction_slows_down():
    wm = SimpleWorldModel(latency=1.0)
    wm.reset_pose(0.0, 0.0, 0.0)
    x = 1.0
    for i in range(20):
        t = (i + 1) * DT
        x += 2.0 * DT
        wm.update(odo(t), empty_obs(t, [BallObservation(x, 0.0)]), NO_TEAM)
    b = wm.belief(t).ball
    decel = wm.params.ball_rolling_decel
    assert b.x == pytest.approx(x + 2.0 - 0.5 * decel, abs=0.15)
    assert b.vx == pytest.approx(2.0 - decel, abs=0.15)


def test_obstacles_and_teammates():
    cam = DetectionCamera(np.random.default_rng(8))
    vis = DetectionVision()
    wm = SimpleWorldModel(latency=0.0, number=2)
    pose = (-2.0, 0.0, 0.3)
    wm.reset_pose(*pose)
    mates = (TeammateInfo(2, -2.0, 0.0, 0.3, 0.0, 0.0, "attacker", False, 0.1), TeammateInfo(3, -4.0, 2.0, 0.0, 0.0, 0.0, "defender", False, 0.3))
    team = TeamInfo(received_time=0.0, teammates=mates)
    robots = ((0.0, 1.0, 0.0), (1.0, -2.0, 0.0))
    for i in range(20):
        t = (i + 1) * DT
        wm.update(odo(t), vis.process(cam.capture(CameraTruth(t, pose, (30.0, 0.0, BALL.radius), robots))), team)
    b = wm.belief(t)
    assert len(b.obstacles) == 2
    for rx, ry, _ in robots:
        o = min(b.obstacles, key=lambda o: math.hypot(o.x - rx, o.y - ry))
        assert math.hypot(o.x - rx, o.y - ry) < 0.2
        assert math.hypot(o.vx, o.vy) < 0.3
        assert 0.15 <= o.radius <= 0.35
    assert [m.number for m in b.teammates] == [3]  # not oneself
    assert b.line_points_world is not None and b.line_points_world.shape[1] == 2


def test_relayed_teammates_are_carried_on_to_the_beliefs_time():
    # a team-mate running at 1.5 m/s, measured 0.1 s before the coach's message arrived at t=1.0:
    # the belief at t=1.2 has it 0.3 s on, where the camera sees it, and says how old it is
    wm = SimpleWorldModel(latency=0.0, number=2)
    wm.reset_pose(0.0, 0.0, 0.0)
    runner = TeammateInfo(3, -1.0, 2.0, 0.0, 1.5, 0.0, "supporter", False, 0.1)
    still = TeammateInfo(4, -4.0, 1.0, 0.0, 0.0, 0.0, "defender", False, 0.1)
    wm.update(odo(1.0), None, TeamInfo(received_time=1.0, teammates=(runner, still)))
    m3, m4 = wm.belief(1.2).teammates
    assert (m3.x, m3.y, m3.age) == pytest.approx((-1.0 + 1.5 * 0.3, 2.0, 0.3))
    assert (m4.x, m4.y) == pytest.approx((-4.0, 1.0))
    # news 3 s old: carried on for half a second at most
    assert wm.belief(4.0).teammates[0].x == pytest.approx(-1.0 + 1.5 * 0.5)


def test_observation_older_than_history_and_gaps_do_not_crash():
    wm = SimpleWorldModel(latency=0.0)
    wm.reset_pose(0.0, 0.0, 0.0)
    wm.update(odo(1.0, 1.0), empty_obs(-5.0, [BallObservation(1.0, 0.0)]), NO_TEAM)
    wm.update(odo(3.0, 1.0), empty_obs(3.5), NO_TEAM)  # gap, capture after the encoders
    b = wm.belief(3.0)
    assert math.isfinite(b.x) and b.x < 0.5


def test_timing_update():
    u, b = time_update(cycles=300)
    print(f"\nSimpleWorldModel.update: {u * 1e3:.3f} ms, belief: {b * 1e3:.3f} ms per cycle")


@pytest.mark.parametrize("own_goal", ["blue", None])
def test_a_mirrored_pose_is_turned_to_its_twin_by_the_coloured_goals(own_goal):
    # the robot believes the twin of where it is: the white points fit both equally (the field
    # is point-symmetric), the goals do not; without knowing its own goal it cannot tell
    cam = DetectionCamera(np.random.default_rng(6))
    vis = DetectionVision()
    wm = SimpleWorldModel(latency=0.0)
    if own_goal:
        wm.note_own_goal(own_goal)
    true = (-3.0, 1.5, 0.4)
    wm.reset_pose(3.0, -1.5, wrap_angle(0.4 + math.pi))
    for i in range(60):
        t = (i + 1) * DT
        truth = CameraTruth(t - 0.05, true, (30.0, 0.0, BALL.radius), (), own_goal_blue=True)
        wm.update(odo(t), vis.process(cam.capture(truth)), NO_TEAM)
    b = wm.belief(2.0)
    if own_goal:
        assert wm.flips == 1
        assert math.hypot(b.x - true[0], b.y - true[1]) < 0.1 and abs(wrap_angle(b.phi - true[2])) < 0.05
    else:
        assert wm.flips == 0 and math.hypot(b.x + true[0], b.y + true[1]) < 0.1


def test_a_correct_pose_never_flips():
    err, _, wm = drive(seconds=20.0, goals=True)  # around the field, both goals seen from everywhere
    assert wm.flips == 0 and err[:, 0].mean() < 0.1


def test_a_robot_carried_far_away_finds_its_pose_by_the_global_search():
    # lost for good: the local fit cannot pull back a pose 5 m off; the paper's global search,
    # started after a second lost, finds it (the goals tell it from its twin)
    cam = DetectionCamera(np.random.default_rng(11))
    vis = DetectionVision()
    wm = SimpleWorldModel(latency=0.0)
    wm.note_own_goal("blue")
    true = (-5.0, 2.0, 0.3)
    wm.reset_pose(1.0, -1.5, 2.0)
    lost_seen, found_at = False, None
    for i in range(150):
        t = (i + 1) * DT
        truth = CameraTruth(t - 0.05, true, (30.0, 0.0, BALL.radius), (), own_goal_blue=True)
        wm.update(odo(t), vis.process(cam.capture(truth)), NO_TEAM)
        b = wm.belief(t)
        lost_seen |= b.lost
        if found_at is None and not b.lost and math.hypot(b.x - true[0], b.y - true[1]) < 0.1:
            found_at = t
    b = wm.belief(5.0)
    assert lost_seen and wm.relocalizations == 1
    assert found_at is not None and found_at < 4.0
    assert math.hypot(b.x - true[0], b.y - true[1]) < 0.1 and abs(wrap_angle(b.phi - true[2])) < 0.05 and not b.lost


def test_a_pose_turned_about_the_centre_is_found_again_by_the_goals():
    # near the centre circle a turn about the field's centre changes little of what the camera
    # sees: the lines fit a pose 1.9 m and 87 degrees off well enough not to be lost. The goals
    # are not where that pose, nor its twin, expects them: lost, and the global search finds
    # the pose
    cam = DetectionCamera(np.random.default_rng(4))
    vis = DetectionVision()
    wm = SimpleWorldModel(latency=0.05)
    wm.note_own_goal("blue")
    true = (0.62, 1.38, 0.71)
    a = -1.52
    wm.reset_pose(math.cos(a) * true[0] - math.sin(a) * true[1], math.sin(a) * true[0] + math.cos(a) * true[1], true[2] + a)
    lost_seen = False
    for i in range(150):
        t = (i + 1) * DT
        truth = CameraTruth(t - 0.05, true, (30.0, 0.0, BALL.radius), (), own_goal_blue=True)
        wm.update(odo(t), vis.process(cam.capture(truth)), NO_TEAM)
        lost_seen |= wm.belief(t).lost
    b = wm.belief(t)
    assert lost_seen and wm.relocalizations >= 1
    assert math.hypot(b.x - true[0], b.y - true[1]) < 0.1 and abs(wrap_angle(b.phi - true[2])) < 0.05 and not b.lost


def test_wheels_spinning_against_a_robot_do_not_carry_the_pose_away():
    # the robot pushes against another for 3 s: it stands, its wheels spin and the encoders
    # report 1.8 m/s and a slow turn. The camera's corrections show the slip and the lines keep
    # the pose (before, it drifted 1.4 m and 70 degrees, the quality still 0.76)
    cam = DetectionCamera(np.random.default_rng(3))
    vis = DetectionVision()
    wm = SimpleWorldModel(latency=0.05)
    wm.note_own_goal("blue")
    x, y, phi = 0.15, -1.14, -0.09
    wm.reset_pose(x, y, phi)
    ov, oa, om = 1.83, 2.73, -0.28
    worst = 0.0
    for i in range(150):
        t = (i + 1) * DT
        spinning = 15 <= i < 105
        o = Odometry(t, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), *((ov * math.cos(oa), ov * math.sin(oa), om) if spinning else (0.0, 0.0, 0.0)))
        truth = CameraTruth(t - 0.05, (x, y, phi), (30.0, 0.0, BALL.radius), ((x - 0.5, y + 0.2, 0.0),), own_goal_blue=True)
        wm.update(o, vis.process(cam.capture(truth)), NO_TEAM)
        b = wm.belief(t)
        worst = max(worst, math.hypot(b.x - x, b.y - y))
        assert not b.lost
    assert worst < 0.4  # the encoders' motion of the last frame and the camera's latency, carried forward
    assert math.hypot(b.x - x, b.y - y) < 0.05 and abs(wrap_angle(b.phi - phi)) < 0.03


def test_braking_wheels_slip_and_the_belief_keeps_the_bodys_speed():
    """The encoders read the wheels: braked harder than the carpet's traction allows, they
    slip and read almost nothing while the body still rolls on. The belief's own velocity
    changes by at most max_accel, and the pose moves with it."""
    wm = SimpleWorldModel(latency=0.0)
    wm.reset_pose(0.0, 0.0, 0.0)
    t = 0.0
    for _ in range(30):
        t += DT
        wm.update(odo(t, 2.0), None, NO_TEAM)
    b = wm.belief(t)
    assert b.vx == pytest.approx(2.0, abs=1e-6)
    x0 = b.x
    for _ in range(3):
        t += DT
        wm.update(odo(t, 0.1), None, NO_TEAM)
    b = wm.belief(t)
    a = wm.params.max_accel
    assert b.vx == pytest.approx(2.0 - a * 3 * DT, abs=1e-6)  # not the encoders' 0.1 m/s
    assert b.x - x0 > 3 * DT * (2.0 - a * 3 * DT)
    for _ in range(30):
        t += DT
        wm.update(odo(t, 0.1), None, NO_TEAM)
    assert wm.belief(t).vx == pytest.approx(0.1, abs=1e-6)  # the wheels grip again


def test_own_motion_changes_the_translation_by_at_most_max_accel():
    # braking from 2 m/s for 0.2 s: the lag alone would have the robot at 0.4 m/s
    _, _, _, vx, _, _ = own_motion(0.0, 0.0, 0.0, (2.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.2, 8, 0.12)
    assert vx == pytest.approx(2.0 * math.exp(-0.2 / 0.12), rel=1e-6)
    x, _, _, vx, _, _ = own_motion(0.0, 0.0, 0.0, (2.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.2, 8, 0.12, 3.5)
    assert vx == pytest.approx(2.0 - 3.5 * 0.2, rel=1e-6)
    assert x == pytest.approx(2.0 * 0.2 - 0.5 * 3.5 * 0.2**2, rel=1e-6)
    # a small change within the limit follows the lag as before
    _, _, _, vx, _, _ = own_motion(0.0, 0.0, 0.0, (1.0, 0.0, 0.0), (1.1, 0.0, 0.0), 0.1, 4, 0.12, 3.5)
    assert vx == pytest.approx(1.1 - 0.1 * math.exp(-0.1 / 0.12), rel=1e-6)
