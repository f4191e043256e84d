"""Egomotion: the robot's own velocity from its recent self-localization poses, independent of the
wheel encoders (paper 4.2.3; the odometry suffers from slippage, fig. 8).

Motion model: constant linear velocity (u, w) in the robot frame (u forward, w left) and constant
angular velocity omega over the window, i.e. motion on a circular arc of unknown radius:

    phi(t) = phi0 + omega tau,                                   tau = t - t_ref
    p(t)   = p0 + integral_0^tau R(phi0 + omega s) ds (u, w)^T = p0 + M(tau) (u, w)^T.

Non-linear in (phi0, omega, p0, u, w) together, but hierarchical (the paper's approach): first
omega and phi0 by linear regression of the unwrapped heading on time; given them, M(tau) is
known and p(t) is linear in (p0x, p0y, u, w), solved by linear least squares over the 2N position
equations. With m = phi0 + omega tau / 2 and sinc(a) = sin(a) / a,

    M(tau) = tau sinc(omega tau / 2) [[cos m, -sin m], [sin m, cos m]],

exact for any omega and well-conditioned as omega -> 0. Output: robot-frame (u, w, omega) and the
team-frame velocity R(phi(t)) (u, w) at the requested time (the model's heading there). The
estimate is an average over the window: it lags a change of velocity by about half the window.
"""

from __future__ import annotations

import logging
import math
from collections import deque
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class EgomotionParams:
    max_poses: int = 10  # window length (1/3 s at 30 Hz)
    max_age: float = 0.4  # s: older poses leave the window
    max_gap: float = 0.5  # s without a pose: the window restarts
    position_sigma: float = 0.03  # m, frame-to-frame noise of the self-localization
    heading_sigma: float = 0.02  # rad
    max_jump: float = 0.5  # m: a pose this far from the model's prediction restarts the window (relocalization)


class Egomotion(NamedTuple):
    vx: float  # robot frame, m/s (forward)
    vy: float  # robot frame, m/s (left)
    omega: float  # rad/s
    vx_team: float  # team frame velocity at the estimate's time, m/s
    vy_team: float
    x: float  # the model's pose at that time
    y: float
    phi: float
    poses: int  # how many poses the estimate rests on


def _arc_matrix(phi0: float, omega: float, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The two independent entries (a, b) of M(tau) = [[a, -b], [b, a]]."""
    half = 0.5 * omega * tau
    sinc = np.sinc(half / math.pi)  # numpy's sinc is sin(pi x) / (pi x)
    m = phi0 + half
    return tau * sinc * np.cos(m), tau * sinc * np.sin(m)


class EgomotionEstimator:
    """Hierarchical regression over a window of self-localization poses; see the module docstring."""

    def __init__(self, params: EgomotionParams = EgomotionParams()) -> None:
        self.params = params
        self.reset()

    def reset(self) -> None:
        self._poses: deque[tuple[float, float, float, float]] = deque(maxlen=self.params.max_poses)
        self._unwrapped = 0.0
        self._fit: tuple[float, float, float, float, float, float, float] | None = None

    def add(self, t: float, x: float, y: float, phi: float) -> None:
        """A self-localization pose (team frame) at time t; poses must come in time order."""
        p = self.params
        if self._poses and (t - self._poses[-1][0] > p.max_gap or t <= self._poses[-1][0]):
            self.reset()
        if self._fit is not None and len(self._poses) >= 3:
            e = self.estimate(t)
            if e is not None and math.hypot(x - e.x, y - e.y) > p.max_jump:
                log.debug("egomotion: pose jump of %.2f m at t=%.3f, window restarted", math.hypot(x - e.x, y - e.y), t)
                self.reset()
        if self._poses:
            last = self._poses[-1][3]
            self._unwrapped = last + math.remainder(phi - last, 2.0 * math.pi)
        else:
            self._unwrapped = phi
        while self._poses and t - self._poses[0][0] > p.max_age:
            self._poses.popleft()
        self._poses.append((float(t), float(x), float(y), self._unwrapped))
        self._solve()

    def _solve(self) -> None:
        n = len(self._poses)
        if n < 2:
            self._fit = None
            return
        a = np.array(self._poses)
        t_ref = float(a[-1, 0])
        tau = a[:, 0] - t_ref
        # step 1: heading = phi0 + omega tau (both weights equal: plain regression)
        tm = float(tau.mean())
        dt = tau - tm
        stt = float(dt @ dt)
        if stt <= 1e-12:
            self._fit = None
            return
        omega = float(dt @ (a[:, 3] - a[:, 3].mean())) / stt
        phi0 = float(a[:, 3].mean()) - omega * tm
        # step 2: given omega, p = p0 + M(tau) (u, w) is linear in (p0x, p0y, u, w)
        ma, mb = _arc_matrix(phi0, omega, tau)
        A = np.zeros((2 * n, 4))
        A[0::2, 0] = 1.0
        A[1::2, 1] = 1.0
        A[0::2, 2], A[0::2, 3] = ma, -mb
        A[1::2, 2], A[1::2, 3] = mb, ma
        b = np.empty(2 * n)
        b[0::2], b[1::2] = a[:, 1], a[:, 2]
        sol, *_ = np.linalg.lstsq(A, b, rcond=None)
        p0x, p0y, u, w = (float(v) for v in sol)
        self._fit = (t_ref, phi0, omega, p0x, p0y, u, w)

    def estimate(self, t: float | None = None) -> Egomotion | None:
        """The velocity (and the model's pose) at time t (default: the latest pose's time);
        None with fewer than two poses."""
        if self._fit is None:
            return None
        t_ref, phi0, omega, p0x, p0y, u, w = self._fit
        tau = 0.0 if t is None else t - t_ref
        ma, mb = _arc_matrix(phi0, omega, np.array([tau]))
        a, b = float(ma[0]), float(mb[0])
        x, y = p0x + a * u - b * w, p0y + b * u + a * w
        phi = phi0 + omega * tau
        c, s = math.cos(phi), math.sin(phi)
        return Egomotion(u, w, omega, c * u - s * w, s * u + c * w, x, y, math.remainder(phi, 2.0 * math.pi), len(self._poses))
