"""Stuck detection: self-surveillance by comparing odometry with the egomotion estimate
(paper 4.2 / 4.2.3).

When an obstacle blocks the robot the wheels keep turning while the robot does not move: the
odometry (wheel encoders) reports motion that the self-localization does not see. Or the robot is
pushed: it moves while the wheels stand. Both are a disagreement between the robot-frame
odometry velocity and the egomotion estimate (`egomotion.EgomotionEstimator`).

Rule. Each update computes the disagreement

    e_v = |(odo_vx, odo_vy) - (ego_vx, ego_vy)|,   e_w = |odo_omega - ego_omega|,

which counts when e_v > v_threshold + v_relative * |odo_v| or e_w > omega_threshold (the relative
part tolerates the ordinary slippage that makes odometry read high, fig. 8). The robot is stuck
once the disagreement has lasted without interruption for more than `duration` (500 ms, the
paper's figure). Intervals of acceleration are excluded, because the egomotion estimate (a
window average) lags behind a change of velocity and hard accelerations make the wheels slip:
while the odometry's acceleration (over `accel_window`) or the commanded acceleration (when the
command is given) exceeds `accel_threshold` (or `alpha_threshold` for the rotation), and for
`holdoff` after, the disagreement timer is reset and `stuck` is False. A stuck robot whose
commands keep changing hard is therefore not reported until they settle.
"""

from __future__ import annotations

import logging
import math
from collections import deque
from dataclasses import dataclass

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class StuckParams:
    duration: float = 0.5  # s of continuous disagreement (paper: 500 ms)
    v_threshold: float = 0.3  # m/s
    v_relative: float = 0.3  # of the odometry speed
    omega_threshold: float = 1.0  # rad/s
    accel_threshold: float = 2.0  # m/s^2: faster changes of the velocity are acceleration intervals
    alpha_threshold: float = 6.0  # rad/s^2
    accel_window: float = 0.1  # s over which the odometry's acceleration is measured
    holdoff: float = 0.3  # s after an acceleration interval (about the egomotion window)


class StuckDetector:
    """See the module docstring; one `update` per cycle, in time order."""

    def __init__(self, params: StuckParams = StuckParams()) -> None:
        self.params = params
        self.reset()

    def reset(self) -> None:
        self._odo: deque[tuple[float, float, float, float]] = deque()
        self._cmd: deque[tuple[float, float, float, float]] = deque()
        self._since: float | None = None  # start of the current disagreement
        self._accel_until = -math.inf
        self._stuck = False
        self.accelerating = False  # whether the last update was in an excluded interval
        self.disagreement = 0.0  # e_v of the last update, m/s

    @property
    def stuck(self) -> bool:
        return self._stuck

    def _rate(self, hist: deque[tuple[float, float, float, float]], t: float, v: tuple[float, float, float]) -> tuple[float, float]:
        """Linear and angular acceleration over the history (oldest entry within the window)."""
        hist.append((t, *v))
        while len(hist) > 2 and t - hist[1][0] >= self.params.accel_window:
            hist.popleft()
        t0, vx0, vy0, w0 = hist[0]
        dt = t - t0
        if dt <= 1e-6:
            return 0.0, 0.0
        return math.hypot(v[0] - vx0, v[1] - vy0) / dt, abs(v[2] - w0) / dt

    def update(
        self,
        t: float,
        odo_vx: float,
        odo_vy: float,
        odo_omega: float,
        ego_vx: float,
        ego_vy: float,
        ego_omega: float,
        commanded: tuple[float, float, float] | None = None,
    ) -> bool:
        """One cycle: odometry and egomotion velocities (robot frame), optionally the commanded
        velocity (robot frame). Returns whether the robot is stuck now."""
        p = self.params
        a, al = self._rate(self._odo, t, (odo_vx, odo_vy, odo_omega))
        if commanded is not None:
            ca, cal = self._rate(self._cmd, t, commanded)
            a, al = max(a, ca), max(al, cal)
        if a > p.accel_threshold or al > p.alpha_threshold:
            self._accel_until = t + p.holdoff
        self.accelerating = t <= self._accel_until
        ev = math.hypot(odo_vx - ego_vx, odo_vy - ego_vy)
        ew = abs(odo_omega - ego_omega)
        self.disagreement = ev
        disagree = ev > p.v_threshold + p.v_relative * math.hypot(odo_vx, odo_vy) or ew > p.omega_threshold
        if self.accelerating or not disagree:
            self._since = None
        elif self._since is None:
            self._since = t
        was = self._stuck
        self._stuck = self._since is not None and t - self._since > p.duration
        if self._stuck != was:
            log.info("stuck" if self._stuck else "no longer stuck", extra={"t": t, "disagreement": ev})
        return self._stuck
