"""The condensation filter (`ParticleFilterLocalizer`), the paper's point of comparison for 4.2.1:
it tracks a drive with slipping odometry, relocalizes from a wrong start (up to the field's
symmetry), resamples with low variance and averages headings on the circle."""

import math

import numpy as np
import pytest

from robot_agent.drivers.camera_model import DetectionCamera
from robot_agent.vision.detections import DetectionVision
from robot_agent.world_model.localization import twin
from robot_agent.world_model.particle_filter import ParticleFilterLocalizer
from shared.geometry import BALL, wrap_angle
from shared.simlink import CameraTruth

DT = 1.0 / 30.0
CLUTTER = ((2.0, 1.0, 0.0), (-3.0, -2.0, 0.0), (4.0, -2.5, 0.0), (-6.0, 3.0, 0.0))


def points_at(cam, pose, t=0.0):
    truth = CameraTruth(t, pose, (pose[0] + 1.0, pose[1], BALL.radius), CLUTTER)
    return DetectionVision().process(cam.capture(truth)).line_points


def pose_err(est, true):
    return math.hypot(est[0] - true[0], est[1] - true[1]), abs(wrap_angle(est[2] - true[2]))


def test_tracks_a_drive_with_slipping_odometry():
    rng = np.random.default_rng(1)
    cam = DetectionCamera(np.random.default_rng(2))
    pf = ParticleFilterLocalizer(rng=np.random.default_rng(3))
    x, y, phi = -7.0, -3.0, 0.3
    pf.reset(x, y, phi)
    pf.predict(0.0, 0.0, 0.0, 0.0)
    dr = [x, y, phi]
    errs, drs = [], []
    waypoints, wi = [(6, -4), (6, 4), (-6, 4), (0, 0)], 0
    for i in range(300):
        t = (i + 1) * DT
        tx, ty = waypoints[wi % len(waypoints)]
        d = math.hypot(tx - x, ty - y)
        if d < 0.3:
            wi += 1
        sp = min(2.5, d)
        c, s = math.cos(phi), math.sin(phi)
        wvx, wvy = sp * (tx - x) / d, sp * (ty - y) / d
        vx, vy, om = c * wvx + s * wvy, -s * wvx + c * wvy, 1.2 * math.sin(0.4 * t)
        ph = phi + 0.5 * om * DT
        x += (math.cos(ph) * vx - math.sin(ph) * vy) * DT
        y += (math.sin(ph) * vx + math.cos(ph) * vy) * DT
        phi = wrap_angle(phi + om * DT)
        ovx, ovy = vx * 1.07 + 0.05 * rng.standard_normal(), vy * 0.94 + 0.05 * rng.standard_normal()
        oom = om * 1.05 + 0.04 + 0.05 * rng.standard_normal()
        ph = dr[2] + 0.5 * oom * DT
        dr[0] += (math.cos(ph) * ovx - math.sin(ph) * ovy) * DT
        dr[1] += (math.sin(ph) * ovx + math.cos(ph) * ovy) * DT
        dr[2] += oom * DT
        pf.predict(t, ovx, ovy, oom)
        pf.correct(t, points_at(cam, (x, y, phi), t))
        errs.append((*pose_err(pf.pose, (x, y, phi)), pf.lost))
        drs.append(math.hypot(dr[0] - x, dr[1] - y))
    err = np.array(errs)
    assert err[:, 0].mean() < 0.06 and err[:, 0].max() < 0.25
    assert math.degrees(err[:, 1].mean()) < 1.5
    assert not err[:, 2].any()
    assert np.mean(drs) > 0.5
    assert pf.covariance.shape == (3, 3) and np.all(np.linalg.eigvalsh(pf.covariance) >= 0.0)


@pytest.mark.parametrize("seed", [0, 3])
def test_relocalizes_from_a_wrong_start_up_to_symmetry(seed):
    rng = np.random.default_rng(seed)
    true = (float(rng.uniform(-7.5, 7.5)), float(rng.uniform(-4.5, 4.5)), float(rng.uniform(-math.pi, math.pi)))
    pf = ParticleFilterLocalizer(rng=np.random.default_rng(seed))
    pf.reset(-0.5 * true[0] + 2.0, -0.7 * true[1] + 1.0, true[2] + 2.0)
    cam = DetectionCamera(np.random.default_rng(seed + 10))
    was_lost = False
    for i in range(300):
        t = i * DT
        pf.predict(t, 0.0, 0.0, 0.0)
        pf.correct(t, points_at(cam, true, t))
        was_lost |= pf.lost
    assert was_lost
    assert not pf.lost and pf.relocalizations >= 1
    e = min(pose_err(pf.pose, true), pose_err(twin(*pf.pose), true))
    assert e[0] < 0.1 and e[1] < math.radians(3.0)


def test_low_variance_resampling_keeps_the_proportions():
    pf = ParticleFilterLocalizer({"particles": 8}, rng=np.random.default_rng(0))
    pf.particles = np.array([[float(i), 0.0, 0.0] for i in range(8)])
    pf.weights = np.array([0.5, 0.25, 0.25, 0.0, 0.0, 0.0, 0.0, 0.0])
    pf._resample()
    counts = np.bincount(pf.particles[:, 0].astype(int), minlength=8)
    assert counts.tolist() == [4, 2, 2, 0, 0, 0, 0, 0]
    assert np.allclose(pf.weights, 1.0 / 8)


def test_heading_estimate_is_a_circular_mean():
    pf = ParticleFilterLocalizer({"particles": 4}, rng=np.random.default_rng(0))
    pf.particles = np.array([[1.0, 1.0, math.pi - 0.05], [1.0, 1.0, -math.pi + 0.05], [1.1, 1.0, math.pi - 0.03], [0.9, 1.0, -math.pi + 0.03]])
    pf.weights = np.full(4, 0.25)
    pf._estimate()
    x, y, phi = pf.pose
    assert abs(wrap_angle(phi - math.pi)) < 1e-6 and x == pytest.approx(1.0) and y == pytest.approx(1.0)
