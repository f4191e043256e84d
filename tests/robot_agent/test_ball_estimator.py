"""The windowed-regression ball estimators (paper 4.2.2): recovery of known motion, the
consistency check after kicks and against lone outliers, ridge regression, and the ECM estimator
for mixed monocular and binocular sightings against the binocular-only one."""

import math

import numpy as np
import pytest

from robot_agent.world_model.ball import (
    Ball3DEstimator,
    Ball3DParams,
    BallEstimator,
    BallParams,
    BinocularBallEstimator,
    fit_linear,
    fit_linear_equal,
    range_sigma,
)
from shared.geometry import BALL

DT = 1.0 / 30.0
G = 9.81


def test_exact_linear_motion_is_recovered():
    be = BallEstimator()
    for i in range(20):
        t = 0.5 + i * DT
        be.add(t, 1.0 + 2.0 * t, -0.5 - 1.5 * t, 0.02)
    x, y, vx, vy = be.estimate(2.0)
    assert vx == pytest.approx(2.0, abs=1e-9) and vy == pytest.approx(-1.5, abs=1e-9)
    assert x == pytest.approx(5.0, abs=1e-9) and y == pytest.approx(-3.5, abs=1e-9)
    assert be.observations == BallParams().max_observations  # the window is bounded


def test_noisy_motion_velocity_within_noise_and_weights_matter():
    rng = np.random.default_rng(3)
    errs = []
    for _ in range(50):
        be = BallEstimator()
        for i in range(12):
            t = i * DT
            d = 2.0 + 0.3 * t
            s = range_sigma(d)
            be.add(t, d + s * rng.standard_normal(), 0.8 * t + s * rng.standard_normal(), s)
        _, _, vx, vy = be.estimate(11 * DT)
        errs.append(math.hypot(vx - 0.3, vy - 0.8))
    assert float(np.mean(errs)) < 0.2
    # a far (noisy) sighting weighs less than near ones
    f = fit_linear([0.0, 0.1, 0.2], [0.0, 0.1, 1.0], [0.0, 0.0, 0.0], [1.0, 1.0, 1e-4])
    assert f.vx == pytest.approx(1.0, abs=0.01)


def test_ridge_shrinks_the_velocity():
    ts = [0.0, DT, 2 * DT]
    xs = [0.0, 0.1, 0.2]
    plain = fit_linear(ts, xs, [0.0] * 3, [1.0] * 3)
    ridged = fit_linear(ts, xs, [0.0] * 3, [1.0] * 3, ridge=0.01)
    assert plain.vx == pytest.approx(3.0)
    assert 0.0 < ridged.vx < 0.5 * plain.vx


def _kick_run(check: bool, seed: int, sigma: float = 0.01) -> list[float]:
    """Rolling at (1, 0) m/s, kicked to (-2, 3) m/s at frame 30; velocity errors per frame."""
    rng = np.random.default_rng(seed)
    be = BallEstimator(BallParams(consistency_check=check))
    errs = []
    for i in range(60):
        t = i * DT
        if i <= 30:
            x, y, vx, vy = t, 0.0, 1.0, 0.0
        else:
            tk = t - 30 * DT
            x, y, vx, vy = 30 * DT - 2.0 * tk, 3.0 * tk, -2.0, 3.0
        be.add(t, x + sigma * rng.standard_normal(), y + sigma * rng.standard_normal(), sigma)
        _, _, evx, evy = be.estimate(t)
        errs.append(math.hypot(evx - vx, evy - vy))
    return errs


def test_consistency_check_reconverges_after_a_kick_within_a_few_frames():
    with_check = np.array([_kick_run(True, s) for s in range(20)])
    without = np.array([_kick_run(False, s) for s in range(20)])
    # four frames after the kick the track follows the new motion
    assert float(np.mean(with_check[:, 34])) < 0.3
    assert float(np.mean(without[:, 34])) > 2.0
    assert float(np.mean(with_check[:, 31:45])) < 0.3 * float(np.mean(without[:, 31:45]))
    be = BallEstimator()
    for i in range(60):
        t = i * DT
        be.add(t, t if i <= 30 else 1.0 - 2.0 * (t - 1.0), 0.0 if i <= 30 else 3.0 * (t - 1.0), 0.01)
    assert be.restarts == 1 and be.outliers == 0


@pytest.mark.parametrize("offset", [0.25, 0.8])  # a plausible kick (held back a frame); an impossible one
def test_lone_outlier_does_not_break_the_track(offset):
    rng = np.random.default_rng(7)
    be = BallEstimator()
    for i in range(40):
        t = i * DT
        x, y = 1.5 * t, -0.5 * t
        if i == 20:
            x += offset  # a false sighting (a reflection, another ball)
        be.add(t, x + 0.01 * rng.standard_normal(), y + 0.01 * rng.standard_normal(), 0.01)
        if i >= 20:  # the held-back sighting never reaches the estimate
            _, _, vx, vy = be.estimate(t)
            assert math.hypot(vx - 1.5, vy + 0.5) < 0.2, i
    assert be.outliers == 1 and be.restarts == 0
    # without the check the outlier drags the velocity for the whole window
    be = BallEstimator(BallParams(consistency_check=False))
    worst = 0.0
    for i in range(40):
        t = i * DT
        be.add(t, 1.5 * t + (offset if i == 20 else 0.0), -0.5 * t, 0.01)
        _, _, vx, vy = be.estimate(t)
        worst = max(worst, math.hypot(vx - 1.5, vy + 0.5))
    assert worst > 0.5


def test_gap_and_reset():
    be = BallEstimator()
    assert be.estimate(0.0) is None
    be.add(0.0, 0.0, 0.0, 0.02)
    be.add(DT, 0.1, 0.0, 0.02)
    be.add(5.0, 3.0, 3.0, 0.02)  # long unseen: a new track
    assert be.observations == 1 and be.estimate(5.0)[2:] == (0.0, 0.0)
    be.reset()
    assert be.estimate(5.0) is None
    with pytest.raises(ValueError):
        be.add(6.0, 0.0, 0.0, 0.0)


# ----------------------------------------------------------------------------------------------
# 3D


def _chip(seed: int, est: Ball3DEstimator, frames: int = 18, bino_every: int = 4):
    """A chip kick towards a camera at (5, 0.5, 0.72): rays every frame, a binocular sighting
    every `bino_every`-th frame. Returns the position and velocity errors at the last frame."""
    rng = np.random.default_rng(seed)
    cam = np.array([5.0, 0.5, 0.72])
    p0, v = np.array([0.0, 0.0, BALL.radius]), np.array([4.0, 0.5, 3.5])
    for i in range(frames):
        t = i * DT
        p = p0 + v * t - np.array([0.0, 0.0, 0.5 * G * t * t])
        dist = float(np.linalg.norm(p - cam))
        if i % bino_every == 0:
            s = 0.02 + 0.01 * dist**2
            est.add_bino(t, *(p + s * rng.standard_normal(3)), s)
        u = (p - cam) / dist + 0.01 * rng.standard_normal(3)
        est.add_mono(t, *cam, *u, 0.01)
    e = est.estimate(t)
    vt = v - np.array([0.0, 0.0, G * t])
    return float(np.linalg.norm(np.array(e[:3]) - p)), float(np.linalg.norm(np.array(e[3:]) - vt))


def test_ecm_recovers_a_noise_free_flight_from_mostly_monocular_sightings():
    cam = np.array([4.0, -1.0, 0.72])
    est = Ball3DEstimator()
    p0, v = np.array([0.5, 0.2, BALL.radius]), np.array([3.0, 0.0, 3.0])
    for i in range(15):
        t = i * DT
        p = p0 + v * t - np.array([0.0, 0.0, 0.5 * G * t * t])
        if i in (0, 7):
            est.add_bino(t, *p, 0.05)
        else:
            est.add_mono(t, *cam, *(p - cam), 0.01)
    e = est.estimate(0.0)
    assert (e.x, e.y, e.z) == pytest.approx(tuple(p0), abs=2e-3)
    assert (e.vx, e.vy, e.vz) == pytest.approx(tuple(v), abs=2e-2)
    assert 1 < est.iterations < est.params.max_iterations


def test_ecm_reaches_the_likelihood_maximum():
    est = Ball3DEstimator(Ball3DParams(tolerance=1e-8, max_iterations=2000))
    _chip(1, est)
    est.estimate(0.0)
    ref = est.ecm_fixed_point_reference()
    assert np.max(np.abs(est._theta - ref)) < 1e-4


def test_ecm_beats_binocular_only_on_a_chip_kick():
    ecm = np.array([_chip(s, Ball3DEstimator()) for s in range(30)])
    bino = np.array([_chip(s, BinocularBallEstimator()) for s in range(30)])
    assert ecm[:, 0].mean() < 0.75 * bino[:, 0].mean()  # position
    assert ecm[:, 1].mean() < 0.75 * bino[:, 1].mean()  # velocity


def test_monocular_ground_projection_and_too_few_sightings():
    est = Ball3DEstimator()
    assert est.estimate(0.0) is None
    # a ray through the floor point (2, 0) at ball-radius height from a camera at (0, 0, 0.72)
    est.add_mono_ground(0.0, 2.0, 0.0, 0.0, 0.0, 0.72, 0.01)
    assert est.estimate(0.0) is None  # one sighting: no motion
    bino = BinocularBallEstimator()
    bino.add_mono(0.0, 0.0, 0.0, 0.72, 1.0, 0.0, -0.3, 0.01)
    bino.add_mono(DT, 0.0, 0.0, 0.72, 1.0, 0.0, -0.3, 0.01)
    assert bino.estimate(0.0) is None  # it ignores rays
    est.add_mono_ground(DT, 2.1, 0.0, 0.0, 0.0, 0.72, 0.01)
    est.add_mono_ground(2 * DT, 2.2, 0.0, 0.0, 0.0, 0.72, 0.01)
    e = est.estimate(2 * DT)
    assert e.x == pytest.approx(2.2, abs=0.05) and e.vx == pytest.approx(3.0, abs=0.3)


def test_the_equal_weight_fit_is_the_weighted_fit():
    rng = np.random.default_rng(3)
    for n in (1, 2, 5, 10):
        t0 = float(rng.uniform(0.0, 600.0))  # late in a game: times far from zero
        obs = [(t0 + i / 30.0, float(rng.normal()), float(rng.normal())) for i in range(n)]
        for ridge in (0.0, 0.01):
            a = fit_linear([o[0] for o in obs], [o[1] for o in obs], [o[2] for o in obs], [400.0] * n, ridge)
            b = fit_linear_equal(obs, 400.0, ridge)
            assert np.allclose(a, b, rtol=1e-9, atol=1e-9)
    moving = [(k / 30.0, 1.0 + 2.0 * k / 30.0, -0.5 * k / 30.0) for k in range(10)]
    f = fit_linear_equal(moving, 400.0)
    assert f.vx == pytest.approx(2.0) and f.vy == pytest.approx(-0.5)
