"""Egomotion from self-localization poses (paper 4.2.3): the hierarchical regression recovers a
circular arc, straight drives, sideways motion, and copes with heading wrap-around and jumps."""

import math

import numpy as np
import pytest

from robot_agent.world_model.egomotion import EgomotionEstimator, EgomotionParams

DT = 1.0 / 30.0


def arc_pose(t, u, w, omega, x0=1.0, y0=-2.0, phi0=2.9):
    """Exact pose of a robot driving with robot-frame velocity (u, w) and turn rate omega."""
    phi = phi0 + omega * t
    if abs(omega) < 1e-12:
        c, s = math.cos(phi0), math.sin(phi0)
        return x0 + (c * u - s * w) * t, y0 + (s * u + c * w) * t, phi
    sc = (math.sin(phi) - math.sin(phi0)) / omega
    ss = (math.cos(phi0) - math.cos(phi)) / omega
    return x0 + sc * u - ss * w, y0 + ss * u + sc * w, phi


def test_recovers_a_circular_arc_exactly():
    ego = EgomotionEstimator()
    for i in range(30):  # crosses the +-pi wrap of the heading
        t = 0.2 + i * DT
        x, y, phi = arc_pose(t, 1.8, 0.4, 1.5)
        ego.add(t, x, y, math.remainder(phi, 2 * math.pi))
    e = ego.estimate()
    assert e.omega == pytest.approx(1.5, abs=1e-6)
    assert e.vx == pytest.approx(1.8, abs=1e-6) and e.vy == pytest.approx(0.4, abs=1e-6)
    x, y, phi = arc_pose(t, 1.8, 0.4, 1.5)
    assert (e.x, e.y) == pytest.approx((x, y), abs=1e-6)
    c, s = math.cos(phi), math.sin(phi)
    assert (e.vx_team, e.vy_team) == pytest.approx((c * 1.8 - s * 0.4, s * 1.8 + c * 0.4), abs=1e-6)
    assert e.poses == EgomotionParams().max_poses


def test_a_straight_line_model_would_not_do():
    """On a tight arc the chord of the window is shorter than the path: a straight-line fit
    underestimates the speed, the arc model does not."""
    ego = EgomotionEstimator()
    pts = []
    for i in range(10):
        t = i * DT
        x, y, phi = arc_pose(t, 2.0, 0.0, 4.0)
        ego.add(t, x, y, phi)
        pts.append((t, x, y))
    a = np.array(pts)
    vx = np.polyfit(a[:, 0], a[:, 1], 1)[0]
    vy = np.polyfit(a[:, 0], a[:, 2], 1)[0]
    assert math.hypot(vx, vy) < 1.95
    assert ego.estimate().vx == pytest.approx(2.0, abs=1e-6)


def test_noisy_arc_within_the_noise():
    rng = np.random.default_rng(5)
    err_v, err_w = [], []
    for _ in range(40):
        ego = EgomotionEstimator()
        for i in range(10):
            t = i * DT
            x, y, phi = arc_pose(t, 1.2, -0.6, -0.8)
            ego.add(t, x + 0.02 * rng.standard_normal(), y + 0.02 * rng.standard_normal(), phi + 0.01 * rng.standard_normal())
        e = ego.estimate()
        err_v.append(math.hypot(e.vx - 1.2, e.vy + 0.6))
        err_w.append(abs(e.omega + 0.8))
    assert float(np.mean(err_v)) < 0.15
    assert float(np.mean(err_w)) < 0.15


def test_standstill_jump_and_gap():
    ego = EgomotionEstimator()
    assert ego.estimate() is None
    for i in range(10):
        ego.add(i * DT, 2.0, 1.0, 0.5)
    e = ego.estimate()
    assert abs(e.vx) < 1e-9 and abs(e.vy) < 1e-9 and abs(e.omega) < 1e-9
    ego.add(10 * DT, 4.0, 1.0, 0.5)  # relocalized 2 m away: no 60 m/s
    assert ego.estimate() is None  # one pose in a fresh window
    ego.add(11 * DT, 4.0, 1.0, 0.5)
    assert abs(ego.estimate().vx) < 1e-9
    ego.add(5.0, 4.0, 1.0, 0.5)  # long gap
    assert ego.estimate() is None
