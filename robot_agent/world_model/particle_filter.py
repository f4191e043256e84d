"""Self-localization by a particle filter (condensation; the alternative that paper 4.2.1 compares
the error minimiser with: it "either needs a multiple of time or yields estimates with lower
accuracy"). Same API as `robot_agent.world_model.localization.LineLocalizer`, so that the two
can be run side by side on the same frames (`bench/localization.py`).

- Motion update: every particle moves by the odometry with its own sample of the slippage noise
  (robot-frame translation noise growing with the speed, rotation noise with |omega| and speed).
- Measurement update: the likelihood of the white points at a particle's pose is
  exp(-beta E), E the robust error of eq. (1) over a random subset of `points` white points,
  looked up in the same `FieldDistanceMap`; beta = (effective points / points) / temperature
  says how many of a frame's points count as independent (they are not: one line gives many).
- Resampling: low-variance (systematic) resampling when the effective sample size falls below
  `resample_threshold` of the particle count.
- Estimate: the weighted mean (circular mean for the heading) of the particles near the heaviest
  one (within `estimate_radius`): on a point-symmetric field a cloud may hold both twins, and
  the plain mean of two twins is the centre spot.
- Lost: the quality 1 - E/N at the estimate, smoothed as in the error minimiser; while lost, a
  share `reseed_share` of the particles is re-seeded uniformly over the field every frame, so
  that the filter can relocalize (how fast depends on luck and the particle count; the benchmark
  measures it). Like any method using only the white points it cannot tell a pose from its twin.

The default of 500 particles is meant as the fair comparison: about the smallest count that
tracks at 3 m/s and still relocalizes within seconds, at a CPU cost of the same order as the
error minimiser's. Fewer particles cost less and track a little less accurately, many more match
the minimiser's accuracy at several times its CPU; `bench/localization.py --pf-particles N`
measures any count.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from robot_agent.world_model.localization import FieldDistanceMap, make_params, robust_error, wrap
from shared.geometry import FIELD, FieldGeometry

log = logging.getLogger(__name__)

_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class ParticleFilterParams:
    """Every constant of `ParticleFilterLocalizer` (metres, radians, seconds)."""

    particles: int = 500  # CPU of the same order as the error minimiser here (see the benchmark)
    map_resolution: float = 0.025
    map_margin: float = 2.5
    kernel: float = 0.25  # c of rho, as in the error minimiser
    points: int = 50  # white points used per frame (a random subset)
    min_points: int = 8
    effective_points: float = 10.0  # of a frame's points, this many count as independent
    temperature: float = 0.08  # 2 sigma^2 / c^2 for sigma = 5 cm: rho / temperature ~ r^2 / (2 sigma^2)
    # motion noise: displacement variance per second = (rel * speed)^2 + min^2
    odo_trans_noise: float = 0.15
    odo_trans_noise_min: float = 0.03
    odo_rot_noise: float = 0.15
    odo_rot_noise_trans: float = 0.08
    odo_rot_noise_min: float = 0.03
    initial_sigma_xy: float = 0.1
    initial_sigma_phi: float = 0.05
    resample_threshold: float = 0.5  # of the particle count, effective sample size
    estimate_radius: float = 0.5  # m (and 0.5 rad): particles averaged around the heaviest
    quality_smoothing: float = 0.3
    lost_below: float = 0.75  # as in LocalizationParams
    found_above: float = 0.8
    reseed_share: float = 0.1  # of the particles, re-seeded uniformly each frame while lost
    reseed_border: float = 0.75  # m beyond the outer lines


class ParticleFilterLocalizer:
    """Condensation self-localization; see the module docstring. API as `LineLocalizer`."""

    def __init__(
        self,
        params: ParticleFilterParams | dict = ParticleFilterParams(),
        rng: np.random.Generator | None = None,
        field: FieldGeometry = FIELD,
    ) -> None:
        self.params: ParticleFilterParams = make_params(ParticleFilterParams, params)  # type: ignore[assignment]
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.field = field
        self.map = FieldDistanceMap.for_field(field, self.params.map_resolution, self.params.map_margin)
        self.relocalizations = 0
        self.iterations = 0  # measurement updates
        self.last_error = 0.0
        self.reset(0.0, 0.0, 0.0)

    # ------------------------------------------------------------------------------------------
    def reset(self, x: float, y: float, phi: float) -> None:
        """All particles around a known pose."""
        p, n = self.params, self.params.particles
        r = self.rng
        self.particles = np.empty((n, 3))
        self.particles[:, 0] = x + p.initial_sigma_xy * r.standard_normal(n)
        self.particles[:, 1] = y + p.initial_sigma_xy * r.standard_normal(n)
        self.particles[:, 2] = phi + p.initial_sigma_phi * r.standard_normal(n)
        self.weights = np.full(n, 1.0 / n)
        self._t: float | None = None
        self._quality = 1.0
        self._lost = False
        self._estimate()

    @property
    def pose(self) -> tuple[float, float, float]:
        return self._pose

    @property
    def covariance(self) -> np.ndarray:
        """Weighted covariance of the particles around the estimate (heading wrapped)."""
        d = self.particles - np.array(self._pose)
        d[:, 2] = (d[:, 2] + math.pi) % _TWO_PI - math.pi
        return (d * self.weights[:, None]).T @ d

    @property
    def quality(self) -> float:
        return self._quality

    @property
    def lost(self) -> bool:
        return self._lost

    # ------------------------------------------------------------------------------------------
    def predict(self, t: float, vx: float, vy: float, omega: float) -> None:
        """Move every particle by the odometry since the last call, with sampled slippage."""
        if self._t is None:
            self._t = t
            return
        dt = t - self._t
        self._t = t
        if dt <= 0.0:
            return
        p = self.params
        n = len(self.particles)
        speed = math.hypot(vx, vy)
        sd_t = math.sqrt(((p.odo_trans_noise * speed) ** 2 + p.odo_trans_noise_min**2) * dt)
        sd_r = math.sqrt(((p.odo_rot_noise * omega) ** 2 + (p.odo_rot_noise_trans * speed) ** 2 + p.odo_rot_noise_min**2) * dt)
        noise = self.rng.standard_normal((3, n))
        dx = vx * dt + sd_t * noise[0]
        dy = vy * dt + sd_t * noise[1]
        dphi = omega * dt + sd_r * noise[2]
        P = self.particles
        ph = P[:, 2] + 0.5 * dphi
        c, s = np.cos(ph), np.sin(ph)
        P[:, 0] += c * dx - s * dy
        P[:, 1] += s * dx + c * dy
        P[:, 2] = (P[:, 2] + dphi + math.pi) % _TWO_PI - math.pi
        x, y, phi = self._pose
        cp, sp = math.cos(phi + 0.5 * omega * dt), math.sin(phi + 0.5 * omega * dt)
        self._pose = (x + cp * vx * dt - sp * vy * dt, y + sp * vx * dt + cp * vy * dt, wrap(phi + omega * dt))

    # ------------------------------------------------------------------------------------------
    def correct(self, t: float, points: np.ndarray) -> None:
        """Weight the particles by the likelihood of the white points (N, 2, robocentric, seen at
        the time of the latest predict), resample, estimate, and re-seed while lost."""
        p = self.params
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        if len(pts) < p.min_points:
            return
        self.iterations += 1
        sub = pts if len(pts) <= p.points else pts[self.rng.choice(len(pts), p.points, replace=False)]
        P = self.particles
        c, s = np.cos(P[:, 2])[:, None], np.sin(P[:, 2])[:, None]
        sx, sy = sub[:, 0][None, :], sub[:, 1][None, :]
        wx = P[:, 0:1] + c * sx - s * sy
        wy = P[:, 1:2] + s * sx + c * sy
        r = self.map.signed(wx.ravel(), wy.ravel())[0].reshape(wx.shape)
        E = robust_error(r, p.kernel).sum(axis=1)  # eq. (1) per particle
        beta = min(1.0, p.effective_points / len(sub)) / p.temperature
        logw = np.log(self.weights + 1e-300) - beta * (E - E.min())
        w = np.exp(logw - logw.max())
        w /= w.sum()
        self.weights = w
        self._estimate()  # before resampling: afterwards every weight is equal
        n_eff = 1.0 / float(np.dot(w, w))
        if n_eff < p.resample_threshold * len(w):
            self._resample()
        # quality at the estimate, with all points
        x, y, phi = self._pose
        cp, sp = math.cos(phi), math.sin(phi)
        rr = self.map.signed(x + cp * pts[:, 0] - sp * pts[:, 1], y + sp * pts[:, 0] + cp * pts[:, 1])[0]
        err = float(robust_error(rr, p.kernel).sum())  # eq. (1)
        self.last_error = err
        q = 1.0 - err / len(pts)
        self._quality += p.quality_smoothing * (q - self._quality)
        if not self._lost and self._quality < p.lost_below:
            self._lost = True
            log.info("lost: quality %.2f", self._quality)
        elif self._lost and self._quality >= p.found_above:
            self._lost = False
            self.relocalizations += 1
        if self._lost:
            self._reseed()

    def _resample(self) -> None:
        """Low-variance (systematic) resampling."""
        n = len(self.weights)
        u = (self.rng.random() + np.arange(n)) / n
        idx = np.searchsorted(np.cumsum(self.weights), u)
        np.clip(idx, 0, n - 1, out=idx)
        self.particles = self.particles[idx]
        self.weights = np.full(n, 1.0 / n)

    def _reseed(self) -> None:
        p, f = self.params, self.field
        n = len(self.particles)
        k = max(1, int(p.reseed_share * n))
        idx = self.rng.choice(n, k, replace=False)
        hl, hw = f.half_length + p.reseed_border, f.half_width + p.reseed_border
        self.particles[idx, 0] = self.rng.uniform(-hl, hl, k)
        self.particles[idx, 1] = self.rng.uniform(-hw, hw, k)
        self.particles[idx, 2] = self.rng.uniform(-math.pi, math.pi, k)
        self.weights[idx] = 1.0 / n
        self.weights /= self.weights.sum()

    def _estimate(self) -> None:
        """Weighted mean of the particles near the heaviest one (circular mean for the heading)."""
        p = self.params
        P, w = self.particles, self.weights
        b = P[int(np.argmax(w))]
        dphi = (P[:, 2] - b[2] + math.pi) % _TWO_PI - math.pi
        near = (np.hypot(P[:, 0] - b[0], P[:, 1] - b[1]) < p.estimate_radius) & (np.abs(dphi) < 0.5)
        wn = w[near]
        sw = float(wn.sum())
        if sw <= 0.0:
            self._pose = (float(b[0]), float(b[1]), float(b[2]))
            return
        x = float(np.dot(wn, P[near, 0]) / sw)
        y = float(np.dot(wn, P[near, 1]) / sw)
        phi = math.atan2(float(np.dot(wn, np.sin(P[near, 2]))), float(np.dot(wn, np.cos(P[near, 2]))))
        self._pose = (x, y, phi)
