"""Stuck detection (paper 4.2): odometry against egomotion, 500 ms of disagreement, acceleration
intervals excluded; table-driven over synthetic velocity traces."""

import math

import numpy as np
import pytest

from robot_agent.world_model.egomotion import EgomotionEstimator
from robot_agent.world_model.stuck import StuckDetector, StuckParams

DT = 1.0 / 30.0


def run(trace, seconds=4.0, commanded=None):
    """trace(t) -> (odo_vx, ego_vx); returns the times at which the detector said stuck."""
    det = StuckDetector()
    out = []
    for i in range(int(seconds / DT)):
        t = i * DT
        o, e = trace(t)
        cmd = commanded(t) if commanded else None
        if det.update(t, o, 0.0, 0.0, e, 0.0, 0.0, commanded=cmd):
            out.append(t)
    return out


def test_fires_after_500_ms_of_disagreement():
    # driving steadily at 1.5 m/s, blocked from t = 1 s on: the wheels keep turning
    fired = run(lambda t: (1.5, 1.5 if t < 1.0 else 0.0))
    assert fired, "never detected"
    assert 1.5 < fired[0] <= 1.5 + 2 * DT
    assert fired[-1] == pytest.approx(4.0 - DT)  # and stays stuck


def test_not_on_a_short_disagreement():
    assert run(lambda t: (1.5, 0.0 if 1.0 <= t < 1.4 else 1.5)) == []


def test_not_during_acceleration():
    # 0 -> 3 m/s at 4 m/s^2; the egomotion lags 0.2 s behind and the wheels slip by 30 %
    def trace(t):
        odo = min(4.0 * t, 3.0)
        ego = 0.7 * min(4.0 * max(t - 0.2, 0.0), 3.0) if t < 0.95 else 3.0
        return odo, ego

    assert run(trace) == []
    # the same without the exclusion would fire: the test is not vacuous
    det = StuckDetector(StuckParams(accel_threshold=1e9, alpha_threshold=1e9))
    fired = [det.update(i * DT, *trace(i * DT)[:1], 0.0, 0.0, trace(i * DT)[1], 0.0, 0.0) for i in range(40)]
    assert any(fired)


def test_commanded_acceleration_is_excluded_too():
    # the odometry is smooth but the command jumps: a hold-off starts at every jump
    fired = run(lambda t: (1.5, 0.0), commanded=lambda t: (0.0 if (t // 0.3) % 2 else 2.0, 0.0, 0.0))
    assert fired == []


def test_blocked_after_spinning_up():
    # wheels spin up against a wall: odometry ramps, egomotion zero
    fired = run(lambda t: (min(5.0 * t, 1.5), 0.0))
    p = StuckParams()
    # the ramp ends at 0.3 s; its acceleration is still seen over the next accel_window
    expected = 1.5 / 5.0 + p.accel_window + p.holdoff + p.duration
    assert fired and expected - DT < fired[0] < expected + 3 * DT


def test_free_driving_with_slippage_and_noise_never_fires():
    rng = np.random.default_rng(2)
    speeds = [2.0, 3.0, 0.5, -1.5]

    def trace(t):
        v = speeds[int(t // 1.0) % 4]
        return v * 1.1, v + 0.08 * rng.standard_normal()  # odometry reads 10 % high

    assert run(trace, seconds=8.0) == []


def test_with_the_egomotion_estimator_on_a_blocked_robot():
    ego = EgomotionEstimator()
    det = StuckDetector()
    rng = np.random.default_rng(0)
    x = 0.0
    fired_at = None
    for i in range(90):
        t = i * DT
        v = 1.2 if t < 1.0 else 0.0  # true speed: blocked at t = 1
        x += v * DT
        ego.add(t, x + 0.01 * rng.standard_normal(), 0.02 * rng.standard_normal(), 0.005 * rng.standard_normal())
        e = ego.estimate()
        if e is None:
            continue
        if det.update(t, 1.2, 0.0, 0.0, e.vx, e.vy, e.omega) and fired_at is None:
            fired_at = t
    assert fired_at is not None and 1.5 < fired_at < 1.8
    assert det.stuck and not det.accelerating
    assert math.isfinite(det.disagreement)


def test_holdoff_after_acceleration():
    """The egomotion may catch up a while after the odometry has stopped accelerating (slip,
    window lag): the hold-off keeps that from counting; without it the detector fires."""

    def trace(t):
        return min(4.0 * t, 2.0), (2.0 if t >= 1.25 else 0.0)

    assert run(trace) == []
    det = StuckDetector(StuckParams(holdoff=0.0))
    assert any(det.update(i * DT, trace(i * DT)[0], 0.0, 0.0, trace(i * DT)[1], 0.0, 0.0) for i in range(60))
