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

exact for any omega and well-conditioned as omega -> 0. M(tau) acts as multiplication by the
complex number mu = tau sinc(omega tau / 2) e^(i m), so with z = x + i y and v = u + i w the
2N equations are the complex regression z_i = p0 + mu_i v, solved in closed form. Output: robot-frame (u, w, omega) and the
team-frame velocity R(phi(t)) (u, w) at the requested time (the model's heading there). The
estimate is an average over the window: it lags a change of velocity by about half the window.
"""

from __future__ import annotations

import cmath
import logging
import math
from collections import deque
from dataclasses import dataclass
from typing import NamedTuple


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


def _arc(phi0: float, omega: float, tau: float) -> complex:
    """M(tau) as the complex number mu = a + i b of M = [[a, -b], [b, a]]."""
    half = 0.5 * omega * tau
    sinc = math.sin(half) / half if abs(half) > 1e-9 else 1.0 - half * half / 6.0
    return cmath.rect(tau * sinc, phi0 + half)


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
        """The two regressions of the module docstring, in plain floats (ten poses at most)."""
        n = len(self._poses)
        if n < 2:
            self._fit = None
            return
        t_ref = self._poses[-1][0]
        taus = [q[0] - t_ref for q in self._poses]
        # step 1: heading = phi0 + omega tau (both weights equal: plain regression)
        tm = sum(taus) / n
        hm = sum(q[3] for q in self._poses) / n
        stt = sum((t - tm) * (t - tm) for t in taus)
        if stt <= 1e-12:
            self._fit = None
            return
        omega = sum((t - tm) * (q[3] - hm) for t, q in zip(taus, self._poses)) / stt
        phi0 = hm - omega * tm
        # step 2: given omega, z_i = p0 + mu_i v, a complex linear regression
        mus = [_arc(phi0, omega, t) for t in taus]
        zs = [complex(q[1], q[2]) for q in self._poses]
        mm, zm = sum(mus) / n, sum(zs) / n
        smm = sum(abs(m - mm) ** 2 for m in mus)
        if smm <= 1e-18:
            self._fit = None
            return
        v = sum((m - mm).conjugate() * (z - zm) for m, z in zip(mus, zs)) / smm
        p0 = zm - mm * v
        self._fit = (t_ref, phi0, omega, p0.real, p0.imag, v.real, v.imag)

    def estimate(self, t: float | None = None) -> Egomotion | None:
        """The velocity (and the model's pose) at time t (default: the latest pose's time);
        None with fewer than two poses."""
        if self._fit is None:
            return None
        t_ref, phi0, omega, p0x, p0y, u, w = self._fit
        tau = 0.0 if t is None else t - t_ref
        z = complex(p0x, p0y) + _arc(phi0, omega, tau) * complex(u, w)
        x, y = z.real, z.imag
        phi = phi0 + omega * tau
        c, s = math.cos(phi), math.sin(phi)
        return Egomotion(u, w, omega, c * u - s * w, s * u + c * w, x, y, math.remainder(phi, 2.0 * math.pi), len(self._poses))
