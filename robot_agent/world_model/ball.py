"""Ball movement estimation by regression over a temporal window (paper 4.2.2).

Ground plane (`BallEstimator`). The ball is assumed to move linearly, eq. (2):

    b(t) = b0 + v t,

and b0, v are fitted by weighted least squares to the latest observations (a temporal window of
at most `max_observations` sightings no older than `max_age`), each weighted by 1 / sigma_i^2
with the range-dependent noise sigma_i that the caller gives (`range_sigma` is the camera's
sigma_r = base + quad * d^2). Time is centred on the window's weighted mean time, so that the
position and the velocity estimates are uncorrelated; optionally ridge regression [45] adds
`ridge * W * |v|^2` (W the sum of the weights, `ridge` in s^2) to the squared error, which
shrinks the velocity towards zero when the window is short and noisy.

Consistency check. Before a new observation enters the window it is compared with the current
model's prediction for its time; its normalised distance is

    r = |b_new - b(t_new)| / sqrt(sigma_new^2 + min_sigma^2 + var_pred(t_new)),

var_pred being the regression's variance of the predicted position (large for a young window).
A sighting with r <= `gate` enters the window. One with r > `gate` is held back, and the next
sighting decides what it was:

- if the next sighting fits the current model (r <= gate), the held-back one was a lone outlier:
  it is forgotten (`outliers` counts these) and the track goes on undisturbed;
- if the next sighting does not fit either and the two are consistent with each other (a ball
  no faster than `max_speed` can have been at both, with 3 sigmas of slack), the ball has been
  kicked or has collided: the window is cut to these latest two observations (the paper's rule;
  `restarts` counts these), so that the velocity follows the new motion at once;
- otherwise the held-back sighting is forgotten and the new one is held back in its place.

While a sighting is held back the estimate is the old model's. The cost: a kick is followed one
frame later than it is first noticed; in exchange a lone false sighting never reaches the
estimate, and noise excursions beyond the gate are harmless unless two come in a row, so the
gate can be tight (3 sigmas). The two-point velocity right after a cut is as noisy as
sqrt(2) sigma / dt (about 1 m/s for 3 cm of noise at 30 Hz); it improves quickly as the window
grows again. With `consistency_check=False` every observation enters the window; the velocity
then adapts only as old sightings leave it.

3D (`Ball3DEstimator`, mixed monocular and binocular observations). A binocular sighting (both
cameras) gives the ball's centre (x, y, z); a monocular one gives only the viewing ray from the
camera, c + lambda d, with the distance lambda along the ray missing. The motion model is linear
in the ground plane and ballistic in height,

    x(t) = x0 + vx t,  y(t) = y0 + vy t,  z(t) = z0 + vz t - g t^2 / 2,

valid for one flight: bounces, spin and air drag are out of scope (the caller resets the
estimator at a kick or a landing). It is linear in theta = (x0, vx, y0, vy, z0, vz) once the
known gravity term is moved to the observation side. The maximum likelihood estimate with the
missing distances is found by the ECM algorithm [46] (Meng & Rubin):

- E-step: given theta, the conditional expectation of a monocular sighting's complete data (the
  3D point on its ray) is the point of the ray nearest to the model's position at its time,
  lambda_i = d_i . (p_theta(t_i) - c_i) / |d_i|^2 (clipped to lambda >= 0). This assumes an
  isotropic Gaussian error of the complete point of sigma_i = sigma_angle * lambda_i and ignores
  the lambda^2 Jacobian of the ray's density (fine when sigma_i << lambda_i);
- CM-steps: given the completed points, theta maximises the expected complete-data likelihood:
  a weighted linear regression of x, y and z on time. With isotropic weights the three
  conditional maximisations (x-, y- and z-parameters given the others) are independent, so one
  cycle of them is a full M-step.

Without any binocular sighting the rays alone hardly tell a flying ball from a rolling one (the
problem is ill-conditioned); then the ball is assumed on the floor (z = ball radius, vz = 0) and
the rays' intersections with that plane are fitted in the ground plane.

The iteration starts from the binocular-only fit when there are at least two binocular sightings,
else (a single one) from the rays' intersections with the plane z = ball radius, and stops when theta changes by less than `tolerance` or after `max_iterations`. Within a round the
monocular sigmas are frozen (then re-evaluated at the estimate for `reweightings` more rounds),
so each round maximises a fixed likelihood. Plain ECM converges slowly here (the missing
distances hold much of the information: some hundred iterations), so each step is
over-relaxed adaptively (Salakhutdinov & Roweis, ICML 2003): theta + eta (theta_ECM - theta)
with eta doubling while that lowers the observed-data objective more than the plain step, and
back to 1 when it does not; the fixed point is that of ECM. (With fixed weights
the ECM fixed point is also the minimum of a linear least-squares problem in the rays'
perpendicular residuals; `ecm_fixed_point_reference` solves that directly, for the tests.)
`BinocularBallEstimator` ignores the monocular sightings: the comparison of the paper.
"""

from __future__ import annotations

import logging
import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from shared.geometry import BALL

log = logging.getLogger(__name__)

GRAVITY = 9.81


def range_sigma(distance: float, base: float = 0.01, quad: float = 0.008, bearing: float = 0.01) -> float:
    """Isotropic position noise of a sighting at `distance`: the larger of the range noise
    base + quad * d^2 and the lateral bearing noise d * bearing (the camera model's defaults)."""
    return max(base + quad * distance * distance, distance * bearing)


class LinearFit(NamedTuple):
    """A weighted linear regression b(t) = b0 + v (t - t_ref) in the plane (eq. (2))."""

    t_ref: float  # weighted mean time of the window
    x: float  # position at t_ref
    y: float
    vx: float
    vy: float
    var_pos: float  # variance of x (= of y) at t_ref, m^2
    var_vel: float  # variance of vx (= of vy), (m/s)^2

    def at(self, t: float) -> tuple[float, float]:
        dt = t - self.t_ref
        return self.x + self.vx * dt, self.y + self.vy * dt

    def var_at(self, t: float) -> float:
        dt = t - self.t_ref
        return self.var_pos + dt * dt * self.var_vel


def fit_linear(ts: list[float], xs: list[float], ys: list[float], ws: list[float], ridge: float = 0.0) -> LinearFit:
    """Weighted least squares of eq. (2) over the given observations (weights 1 / sigma^2);
    `ridge` (s^2) adds ridge * sum(w) * |v|^2 to the error. One observation: zero velocity with
    an infinite velocity variance."""
    W = sum(ws)
    tm = sum(w * t for w, t in zip(ws, ts)) / W
    xm = sum(w * x for w, x in zip(ws, xs)) / W
    ym = sum(w * y for w, y in zip(ws, ys)) / W
    stt = stx = sty = 0.0
    for t, x, y, w in zip(ts, xs, ys, ws):
        d = t - tm
        stt += w * d * d
        stx += w * d * (x - xm)
        sty += w * d * (y - ym)
    stt += ridge * W
    if stt <= 1e-12:
        return LinearFit(tm, xm, ym, 0.0, 0.0, 1.0 / W, math.inf)
    return LinearFit(tm, xm, ym, stx / stt, sty / stt, 1.0 / W, 1.0 / stt)


def fit_linear_equal(obs: Sequence[tuple[float, float, float]], w: float, ridge: float = 0.0) -> LinearFit:
    """`fit_linear` of (t, x, y) observations that all weigh w, in two plain loops (a tracker
    refits several of these every frame)."""
    n = len(obs)
    tm = xm = ym = 0.0
    for t, x, y in obs:
        tm += t
        xm += x
        ym += y
    tm, xm, ym = tm / n, xm / n, ym / n
    stt = stx = sty = 0.0
    for t, x, y in obs:
        d = t - tm
        stt += d * d
        stx += d * (x - xm)
        sty += d * (y - ym)
    W = n * w
    stt = w * stt + ridge * W
    if stt <= 1e-12:
        return LinearFit(tm, xm, ym, 0.0, 0.0, 1.0 / W, math.inf)
    return LinearFit(tm, xm, ym, w * stx / stt, w * sty / stt, 1.0 / W, 1.0 / stt)


@dataclass(frozen=True)
class BallParams:
    """Every constant of the ground-plane ball estimator (SI units)."""

    max_observations: int = 12  # window length (0.4 s at 30 Hz)
    max_age: float = 0.5  # s: older sightings leave the window
    max_gap: float = 1.0  # s without a sighting: the track restarts
    ridge: float = 0.0  # s^2; 0: plain weighted least squares
    consistency_check: bool = True
    gate: float = 3.0  # normalised distance (sigmas) beyond which a sighting does not fit
    min_sigma: float = 0.02  # m added in quadrature: model error (rolling friction, bumps)
    max_speed: float = 12.0  # m/s: two sightings further apart are not one ball (kick 7 + robot 3, slack)


class BallEstimator:
    """Windowed regression of the ball's ground-plane motion with the consistency check; see the
    module docstring. Observations are in the team frame and must come in time order."""

    def __init__(self, params: BallParams = BallParams()) -> None:
        self.params = params
        self.restarts = 0  # confirmed kicks / collisions
        self.outliers = 0  # lone sightings that did not fit and were forgotten
        self.reset()

    def reset(self) -> None:
        self._obs: deque[tuple[float, float, float, float]] = deque(maxlen=self.params.max_observations)
        self._fit: LinearFit | None = None
        self._pending: tuple[float, float, float, float] | None = None  # a held-back sighting

    @property
    def observations(self) -> int:
        return len(self._obs)

    def _refit(self) -> None:
        o = self._obs
        self._fit = fit_linear([a[0] for a in o], [a[1] for a in o], [a[2] for a in o], [a[3] for a in o], self.params.ridge)

    def _distance(self, fit: LinearFit | None, t: float, x: float, y: float, sigma: float) -> float:
        """Normalised distance of a sighting from a model's prediction (0 without a model)."""
        if fit is None or not math.isfinite(fit.var_vel):
            return 0.0
        px, py = fit.at(t)
        var = sigma * sigma + self.params.min_sigma**2 + fit.var_at(t)
        return math.hypot(x - px, y - py) / math.sqrt(var)

    def add(self, t: float, x: float, y: float, sigma: float) -> None:
        """A sighting at time t, team frame position (x, y), isotropic noise sigma (m)."""
        p = self.params
        if sigma <= 0.0:
            raise ValueError("sigma must be positive")
        obs = (float(t), float(x), float(y), 1.0 / (sigma * sigma))
        if self._obs and t - self._obs[-1][0] > p.max_gap:
            self.reset()
        while self._obs and t - self._obs[0][0] > p.max_age:
            self._obs.popleft()
        if not p.consistency_check or len(self._obs) < 2:
            self._pending = None
            self._append(obs)
            return
        fits = self._distance(self._fit, t, x, y, sigma) <= p.gate
        held = self._pending
        self._pending = None
        if fits:
            if held is not None:
                self.outliers += 1  # the held-back sighting was alone: forget it
                log.debug("ball: lone outlier forgotten at t=%.3f", held[0])
            self._append(obs)
        elif held is not None and self._agree(held, obs):
            # two sightings in a row off the model and consistent with each other: a kick or a
            # collision; the track restarts from the latest two
            self.restarts += 1
            log.debug("ball: kick or collision at t=%.3f", held[0])
            self._obs.clear()
            self._obs.append(held)
            self._append(obs)
        else:
            if held is not None:
                self.outliers += 1
            self._pending = obs  # held back until the next sighting decides

    def _agree(self, a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> bool:
        """Whether a ball can have been at both sightings (no faster than max_speed, 3 sigmas slack)."""
        dt = b[0] - a[0]
        slack = 3.0 * (1.0 / math.sqrt(a[3]) + 1.0 / math.sqrt(b[3]))
        return dt > 0.0 and math.hypot(b[1] - a[1], b[2] - a[2]) <= self.params.max_speed * dt + slack

    def _append(self, obs: tuple[float, float, float, float]) -> None:
        self._obs.append(obs)
        self._refit()

    def fit(self) -> LinearFit | None:
        return self._fit if self._obs else None

    def estimate(self, t: float) -> tuple[float, float, float, float] | None:
        """(x, y, vx, vy) predicted to time t with eq. (2); None before the first sighting."""
        f = self.fit()
        if f is None:
            return None
        x, y = f.at(t)
        return x, y, f.vx, f.vy


# ----------------------------------------------------------------------------------------------
# 3D: mixed monocular and binocular sightings
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Ball3DParams:
    """Every constant of the 3D ball estimator (SI units)."""

    max_observations: int = 45  # a chip kick's flight (1.5 s at 30 Hz)
    max_age: float = 1.5  # s
    gravity: float = GRAVITY
    use_monocular: bool = True
    max_iterations: int = 300  # ECM iterations in all
    tolerance: float = 1e-5  # m (m/s) change of theta at which ECM stops
    reweightings: int = 1  # extra rounds with the monocular sigmas re-evaluated at the estimate
    max_relaxation: float = 16.0  # longest over-relaxed step, in ECM steps
    min_sigma: float = 0.01  # m, floor of every sighting's sigma
    ball_radius: float = BALL.radius


class Ball3DEstimate(NamedTuple):
    x: float
    y: float
    z: float  # height of the ball's centre above the floor
    vx: float
    vy: float
    vz: float


class Ball3DEstimator:
    """ML estimate of a flying ball from mixed monocular and binocular sightings by ECM; see the
    module docstring. Team frame, z up (the ball's centre height); time order is not required."""

    def __init__(self, params: Ball3DParams = Ball3DParams()) -> None:
        self.params = params
        self.iterations = 0  # ECM iterations of the last estimate
        self.reset()

    def reset(self) -> None:
        # binocular: (t, x, y, z, sigma); monocular: (t, cx, cy, cz, dx, dy, dz, sigma_angle)
        self._bino: deque[tuple[float, ...]] = deque()
        self._mono: deque[tuple[float, ...]] = deque()
        self._theta: np.ndarray | None = None
        self._dirty = True

    def _trim(self, t: float) -> None:
        p = self.params
        for q in (self._bino, self._mono):
            while q and (t - q[0][0] > p.max_age):
                q.popleft()
        while len(self._bino) + len(self._mono) > p.max_observations:
            if self._mono and (not self._bino or self._mono[0][0] <= self._bino[0][0]):
                self._mono.popleft()
            else:
                self._bino.popleft()

    def add_bino(self, t: float, x: float, y: float, z: float, sigma: float) -> None:
        """A binocular sighting: the ball's centre at (x, y, z) with isotropic noise sigma."""
        self._bino.append((float(t), float(x), float(y), float(z), max(float(sigma), self.params.min_sigma)))
        self._trim(t)
        self._dirty = True

    def add_mono(self, t: float, cx: float, cy: float, cz: float, dx: float, dy: float, dz: float, sigma_angle: float) -> None:
        """A monocular sighting: the ray from the camera at (cx, cy, cz) along (dx, dy, dz);
        `sigma_angle` (rad) is the angular noise of the ray."""
        n = math.sqrt(dx * dx + dy * dy + dz * dz)
        if n <= 0.0:
            raise ValueError("the ray direction must not be zero")
        self._mono.append((float(t), cx, cy, cz, dx / n, dy / n, dz / n, float(sigma_angle)))
        self._trim(t)
        self._dirty = True

    def add_mono_ground(self, t: float, gx: float, gy: float, cx: float, cy: float, cz: float, sigma_angle: float) -> None:
        """A monocular sighting as a single-camera vision reports it: (gx, gy) where the ray
        meets the plane z = ball radius (the ball assumed on the floor), camera at (cx, cy, cz)."""
        self.add_mono(t, cx, cy, cz, gx - cx, gy - cy, self.params.ball_radius - cz, sigma_angle)

    def _solve(self, ts: np.ndarray, pts: np.ndarray, w: np.ndarray, t0: float) -> np.ndarray | None:
        """Weighted regression of x, y, z (z with the gravity term removed) on time."""
        if len(ts) < 2 or float(np.ptp(ts)) <= 1e-9:
            return None
        tau = ts - t0
        A = np.stack([np.ones_like(tau), tau], axis=1)
        Aw = A * w[:, None]
        N = A.T @ Aw
        g = self.params.gravity
        zc = pts[:, 2] + 0.5 * g * tau * tau
        theta = np.empty(6)
        for k, col in enumerate((pts[:, 0], pts[:, 1], zc)):
            theta[2 * k : 2 * k + 2] = np.linalg.solve(N, Aw.T @ col)
        return theta

    def _predict(self, theta: np.ndarray, tau: np.ndarray) -> np.ndarray:
        g = self.params.gravity
        return np.stack(
            [theta[0] + theta[1] * tau, theta[2] + theta[3] * tau, theta[4] + theta[5] * tau - 0.5 * g * tau * tau], axis=1
        )

    def _t0(self) -> float:
        ts = [o[0] for o in self._bino] + ([o[0] for o in self._mono] if self.params.use_monocular else [])
        return max(ts) if ts else 0.0

    def _update(self) -> None:
        if not self._dirty:
            return
        self._dirty = False
        p = self.params
        self._theta = None
        self._mono_sigma = np.zeros(0)
        self._floor = False  # the floor model (z = ball radius, vz = 0): rays only
        self.iterations = 0
        t0 = self._t0()
        self._t_ref = t0
        if self._bino:
            b = np.array(self._bino)
            tb, pb, wb = b[:, 0], b[:, 1:4], 1.0 / b[:, 4] ** 2
        else:
            tb, pb, wb = np.zeros(0), np.zeros((0, 3)), np.zeros(0)
        theta = self._solve(tb, pb, wb, t0) if len(tb) >= 2 else None
        if not (p.use_monocular and self._mono):
            self._theta = theta
            return
        m = np.array(self._mono)
        tm, c, d, sa = m[:, 0], m[:, 1:4], m[:, 4:7], m[:, 7]
        tau_m = tm - t0
        if len(tb) == 0:
            # rays alone hardly tell a flying ball from a rolling one: the ball on the floor
            down = d[:, 2] < -1e-6
            if int(down.sum()) < 2:
                return
            lam = (p.ball_radius - c[down, 2]) / d[down, 2]
            q = c[down] + lam[:, None] * d[down]
            q[:, 2] = p.ball_radius
            th = self._solve(tm[down], q, 1.0 / np.maximum(sa[down] * lam, p.min_sigma) ** 2, t0)
            if th is not None:
                th[4:6] = (p.ball_radius, 0.0)
                self._floor = True
            self._theta = th
            return
        if theta is None:  # start from the ball on the floor: the rays' intersection with z = r
            lam = np.where(d[:, 2] < -1e-6, (p.ball_radius - c[:, 2]) / np.minimum(d[:, 2], -1e-6), 3.0)
            lam = np.clip(lam, 0.1, 15.0)
        else:
            lam = np.maximum(np.einsum("ij,ij->i", d, self._predict(theta, tau_m) - c), 0.05)
        ts = np.concatenate([tb, tm])
        pts = np.concatenate([pb, np.zeros_like(c)])
        nb = len(tb)

        def e_step(th: np.ndarray) -> np.ndarray:
            """The expected missing distances given the parameters."""
            return np.maximum(np.einsum("ij,ij->i", d, self._predict(th, tau_m) - c), 0.05)

        def cm_steps(lam_: np.ndarray, w: np.ndarray) -> np.ndarray | None:
            """The motion parameters given the completed monocular points."""
            pts[nb:] = c + lam_[:, None] * d
            return self._solve(ts, pts, w, t0)

        def objective(th: np.ndarray, w: np.ndarray) -> float:
            """Observed-data negative log-likelihood (up to constants): binocular squared errors
            plus the monocular squared distances of the model's positions from their rays."""
            rb = pb - self._predict(th, tb - t0)
            rm = self._predict(th, tau_m) - c
            rm -= d * np.einsum("ij,ij->i", d, rm)[:, None]
            return float(w[:nb] @ np.einsum("ij,ij->i", rb, rb) + w[nb:] @ np.einsum("ij,ij->i", rm, rm))

        it = 0
        for _ in range(p.reweightings + 1):
            # the monocular sigmas grow with the distance along the ray: frozen within a round
            w = np.concatenate([wb, 1.0 / np.maximum(sa * lam, p.min_sigma) ** 2])
            if theta is None:
                theta = cm_steps(lam, w)
                if theta is None:
                    break
            eta = 1.0
            while it < p.max_iterations:
                it += 1
                em = cm_steps(e_step(theta), w)
                if em is None:
                    break
                # adaptive over-relaxation (Salakhutdinov & Roweis 2003): a longer step along the
                # ECM direction when it lowers the objective further, else the plain ECM step
                new, f_new = em, objective(em, w)
                if eta > 1.0:
                    trial = theta + eta * (em - theta)
                    f_trial = objective(trial, w)
                    if f_trial <= f_new:
                        new, f_new = trial, f_trial
                        eta = min(2.0 * eta, p.max_relaxation)
                    else:
                        eta = 1.0
                else:
                    eta = 2.0
                change = float(np.max(np.abs(new - theta)))
                theta = new
                if change < p.tolerance:
                    break
            self._mono_sigma = 1.0 / np.sqrt(w[nb:])
            lam = e_step(theta)
        self.iterations = it
        self._theta = theta

    def estimate(self, t: float) -> Ball3DEstimate | None:
        """(x, y, z, vx, vy, vz) at time t (z: centre height); None without enough sightings."""
        self._update()
        th = self._theta
        if th is None:
            return None
        tau = t - self._t_ref
        g = 0.0 if self._floor else self.params.gravity
        return Ball3DEstimate(
            th[0] + th[1] * tau, th[2] + th[3] * tau, th[4] + th[5] * tau - 0.5 * g * tau * tau, th[1], th[3], th[5] - g * tau
        )

    def ecm_fixed_point_reference(self) -> np.ndarray | None:
        """For the tests: theta minimising the binocular squared errors plus the monocular
        squared perpendicular distances to the rays, with the weights of ECM's last round, solved directly as one linear least-squares problem (all at reference time
        `t_ref`). ECM converges to this point when the clip lambda >= 0 is inactive."""
        self._update()
        if self._theta is None:
            return None
        p = self.params
        t0, g = self._t_ref, p.gravity
        rows, rhs, wts = [], [], []

        def block(tau: float) -> np.ndarray:
            a = np.zeros((3, 6))
            a[0, 0:2] = (1.0, tau)
            a[1, 2:4] = (1.0, tau)
            a[2, 4:6] = (1.0, tau)
            return a

        for t, x, y, z, s in self._bino:
            tau = t - t0
            rows.append(block(tau))
            rhs.append(np.array([x, y, z + 0.5 * g * tau * tau]))
            wts.append(np.full(3, 1.0 / s**2))
        if p.use_monocular and len(self._mono_sigma) == len(self._mono):
            for (t, cx, cy, cz, dx, dy, dz, _), s in zip(self._mono, self._mono_sigma):
                tau = t - t0
                d = np.array([dx, dy, dz])
                c = np.array([cx, cy, cz])
                P = np.eye(3) - np.outer(d, d)
                rows.append(P @ block(tau))
                rhs.append(P @ (c + np.array([0.0, 0.0, 0.5 * g * tau * tau])))
                wts.append(np.full(3, 1.0 / s**2))
        A = np.concatenate(rows)
        b = np.concatenate(rhs)
        w = np.sqrt(np.concatenate(wts))
        sol, *_ = np.linalg.lstsq(A * w[:, None], b * w, rcond=None)
        return sol


class BinocularBallEstimator(Ball3DEstimator):
    """The comparison of the paper: the same model fitted to the binocular sightings only."""

    def __init__(self, params: Ball3DParams = Ball3DParams()) -> None:
        from dataclasses import replace

        super().__init__(replace(params, use_monocular=False))
