"""The paper's world model (component "tribots") against synthetic truth: localization through
the camera's latency with slipping odometry, relocalization after a kidnapping, the ball's
velocity, prediction, possession, stuck, and the team ball."""

import math

import numpy as np
import pytest

from robot_agent.drivers.camera_model import DetectionCamera
from robot_agent.interfaces import BallObservation, DriveCommand, Odometry, TeamInfo, VisualObservation
from robot_agent.vision.detections import DetectionVision
from robot_agent.world_model.localization import twin
from robot_agent.world_model.tribots import TribotsWorldModel
from robot_agent import components
from shared.geometry import BALL, wrap_angle
from shared.simlink import CameraTruth

DT = 1.0 / 30.0
NO_TEAM = TeamInfo()


def odo(t, vx=0.0, vy=0.0, om=0.0):
    return Odometry(t, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), vx, vy, om)


def empty(t, balls=()):
    return VisualObservation(t, tuple(balls), np.zeros((0, 2)), ())


def drive(wm, seconds, seed=1, start=(-7.0, -3.0, 0.3), latency=0.05, kidnap_at=None, kidnap_to=None, ball=(1.0, 0.5)):
    rng = np.random.default_rng(seed)
    cam = DetectionCamera(np.random.default_rng(seed + 100))
    vis = DetectionVision()
    x, y, phi = start
    wm.reset_pose(x, y, phi)
    waypoints = [(6, -4), (6, 4), (-6, 4), (-6, -4), (0, 0), (7, 1), (-7, -1)]
    wi, hist, out = 0, [(0.0, x, y, phi)], []
    lag = round(latency / DT)
    robots = ((2.0, 1.0, 0.0), (-3.0, -2.0, 0.0), (4.0, -2.5, 0.0))
    for i in range(int(seconds / DT)):
        t = (i + 1) * DT
        if kidnap_at is not None and abs(t - kidnap_at) < DT / 2:
            x, y, phi = kidnap_to
            hist = [(t - k * DT, x, y, phi) for k in range(lag + 1)][::-1]
        tx, ty = waypoints[wi % len(waypoints)]
        d = math.hypot(tx - x, ty - y)
        if d < 0.3:
            wi += 1
        sp = min(2.0, d)
        c, s = math.cos(phi), math.sin(phi)
        wvx, wvy = sp * (tx - x) / d, sp * (ty - y) / d
        vx, vy = c * wvx + s * wvy, -s * wvx + c * wvy
        om = 1.0 * math.sin(0.3 * t)
        ph = phi + 0.5 * om * DT
        x += (math.cos(ph) * vx - math.sin(ph) * vy) * DT
        y += (math.sin(ph) * vx + math.cos(ph) * vy) * DT
        phi = wrap_angle(phi + om * DT)
        hist.append((t, x, y, phi))
        ovx, ovy = vx * 1.06 + 0.05 * rng.standard_normal(), vy * 0.95 + 0.05 * rng.standard_normal()
        oom = om * 1.04 + 0.03 + 0.05 * rng.standard_normal()
        tc, cx, cy, cphi = hist[max(0, len(hist) - 1 - lag)]
        obs = vis.process(cam.capture(CameraTruth(tc, (cx, cy, cphi), (ball[0], ball[1], BALL.radius), robots)))
        wm.update(odo(t, ovx, ovy, oom), obs, NO_TEAM)
        b = wm.belief(t)
        out.append((t, math.hypot(b.x - x, b.y - y), abs(wrap_angle(b.phi - phi)), b.lost, (x, y, phi), b))
    return out


def test_registered_by_name():
    assert isinstance(components.create("world_model", "tribots", number=2), TribotsWorldModel)
    with pytest.raises(ValueError, match="unknown"):
        TribotsWorldModel(params={"no_such": 1})


def test_tracks_the_pose_through_latency_and_slippage():
    out = drive(TribotsWorldModel(), 30.0)
    err = np.array([o[1] for o in out])
    head = np.array([o[2] for o in out])
    assert err.mean() < 0.08 and np.percentile(err, 95) < 0.2, (err.mean(), np.percentile(err, 95))
    assert math.degrees(head.mean()) < 2.0
    assert not any(o[3] for o in out[30:])  # never lost


def test_relocalizes_after_a_kidnapping_up_to_the_fields_symmetry():
    out = drive(TribotsWorldModel(), 14.0, kidnap_at=6.0, kidnap_to=(3.0, 2.5, -2.0))
    lost = [o for o in out if o[3]]
    assert lost, "a kidnapped robot must notice that it is lost"
    t_end = out[-1][0]
    late = [o for o in out if o[0] > t_end - 2.0]
    b, (x, y, phi) = late[-1][5], late[-1][4]
    tx, ty, tphi = twin(x, y, phi)
    e = min(math.hypot(b.x - x, b.y - y), math.hypot(b.x - tx, b.y - ty))
    assert e < 0.3 and not late[-1][3]


def test_ball_velocity_and_prediction_to_the_latency():
    wm = TribotsWorldModel(latency=0.1)
    wm.reset_pose(0.0, 0.0, 0.0)
    for i in range(30):
        t = i * DT
        # a ball rolling at 2 m/s along +y, 2 m ahead, seen 50 ms late (robocentric = team frame here)
        tc = t - 0.05
        wm.update(odo(t), empty(tc, [BallObservation(2.0, -1.0 + 2.0 * tc, None, 1.0)]), NO_TEAM)
    b = wm.belief(t)
    assert b.ball.source == "own"
    assert b.ball.vy == pytest.approx(2.0, abs=0.25) and abs(b.ball.vx) < 0.25
    # predicted to t + 0.1 s: where the ball will be when the decision acts
    assert b.ball.y == pytest.approx(-1.0 + 2.0 * (t + 0.1), abs=0.12)
    # the own pose follows the last command through the drive's lag, accelerating at most
    # max_accel over the 0.1 s
    wm.note_command(DriveCommand(vx=2.0), t)
    b2 = wm.belief(t)
    a = wm.params.max_accel
    assert 0.005 < b2.x <= 0.5 * a * 0.1**2 + 1e-6 and 0.2 < b2.vx <= a * 0.1 + 1e-6


def test_possession_and_the_team_ball():
    from robot_agent.interfaces import TeamInfo as TI
    from shared.geometry import ROBOT

    wm = TribotsWorldModel()
    wm.reset_pose(0.0, 0.0, 0.0)
    for i in range(5):
        wm.update(odo(i * DT), empty(i * DT, [BallObservation(ROBOT.mouth_distance, 0.0, None, 1.0)]), NO_TEAM)
    assert wm.belief(4 * DT).ball_possession
    # no own sighting for long: the team's ball
    team = TI(received_time=10.0, ball=(3.0, 2.0, 0.0, 0.0), ball_age=0.1)
    for i in range(5):
        wm.update(odo(10.0 + i * DT), empty(10.0 + i * DT), team)
    b = wm.belief(10.0 + 4 * DT)
    assert b.ball.source == "team" and b.ball.x == pytest.approx(3.0, abs=0.05) and not b.ball_possession


def test_stuck_when_the_wheels_turn_but_the_robot_does_not_move():
    cam, vis = DetectionCamera(np.random.default_rng(3)), DetectionVision()
    wm = TribotsWorldModel()
    pose = (-2.0, 1.0, 0.0)
    wm.reset_pose(*pose)
    flags = []
    for i in range(60):
        t = (i + 1) * DT
        obs = vis.process(cam.capture(CameraTruth(t - 0.05, pose, (5.0, 5.0, BALL.radius), ())))
        wm.note_command(DriveCommand(vx=1.5), t)
        wm.update(odo(t, 1.5 if i >= 10 else 1.5 * i / 10.0), obs, NO_TEAM)  # pushing a wall: odometry says 1.5 m/s
        flags.append(wm.belief(t).stuck)
    assert not any(flags[:15]) and all(flags[-10:])
