"""Self-localization by error minimisation on the white field markings, fused with odometry by a
Kalman filter (paper 4.2.1; the method of Lauer, Lange, Riedmiller 2006, "Calculating the perfect
match: an efficient and accurate approach for robot self-localization").

What this module holds:

- `FieldDistanceMap`: d(.) of eq. (1), the distance of a field point to the nearest marking. The
  marking centre lines of `FIELD.lines()` are rasterised on a grid (2.5 cm, with a margin around
  the field); `scipy.ndimage.distance_transform_edt` finds for every cell the nearest marking
  cell, and from that marking the exact foot point of the cell centre. Each cell stores the
  tangent plane of the distance function at its centre, (g, c) with g the unit gradient, so that
  for a point q in the cell  r(q) = g . q - c  is its distance to the nearest marking, signed
  relative to the cell centre's side (exact for straight lines, within a millimetre on arcs). The
  signed form is what a Gauss-Newton step needs: r changes sign across a line, |r| is d. Built
  once per process and field (module-level cache), in about a quarter of a second.
- `LineLocalizer`: the error minimiser with its Kalman filter, its reliability estimate, its
  "lost" flag and global relocalization; `LocalizationParams` holds every constant.

The minimiser. E(p, phi) = sum_i rho(d(p + R(phi) s_i)) with the M-estimator
rho(e) = 1 - c^2 / (c^2 + e^2) (c = 0.25 m as in Lauer et al.) is minimised by iteratively
reweighted Gauss-Newton (IRLS) with a small Levenberg-Marquardt damping. Why IRLS rather than the
paper's RPROP: rho is concave in e^2, so each reweighted least-squares step is a
majorise-minimise step - E never increases - and the Gauss-Newton steps converge in 3 to 6
iterations where RPROP needs a few dozen gradient evaluations; every iteration is one vectorised
lookup of the N points and a 3x3 solve. The kernel width c starts wider (`kernel_start`) and
shrinks to its final value over the first iterations (graduated non-convexity), which widens the
basin of attraction from a few centimetres to some decimetres and ten degrees. The damping keeps
the start (the Kalman prediction) in directions that the points do not determine.

Reliability (the paper's curvature). At the minimum, H = sum_i rho'(r_i)/r_i J_i^T J_i is the
(Gauss-Newton) curvature of E. Its inverse, scaled by the per-point noise and a cap on how many
points count as independent, is the measurement covariance: many well spread points give a sharp
minimum, points on parallel lines only give a flat valley along them (H is near singular there)
and the odometry prediction keeps that direction. The Kalman update is done in information form
(P+ = (P^-1 + R^-1)^-1), so a singular curvature needs no special case.

Lost and relocalization. The value of E at the minimum, as 1 - E/N (the share of points that
fit, softly), smoothed over frames, is the pose quality; below `lost_below` the robot is lost.
Then a global search scores a coarse grid of candidate poses by E with a subsampled point set,
spread over several cycles (`search_poses_per_cycle`); the candidates are kept in the frame of
the search's first cycle and carried to the present by the odometry since then. The best few
(distinct) candidates are refined by the local minimiser, and the best one, if it fits well
enough, resets the filter.

Symmetry, honestly: the field is point-symmetric (a rotation by 180 degrees about the centre
spot maps it onto itself), so every pose has a twin, (-x, -y, phi + pi), with exactly the same E.
White points alone cannot tell the two apart; the search scores only half the field and adds the
twins. Among candidates whose E is within `twin_tolerance` of the best, the one nearest to the
prior is taken: the last reliable pose carried on by the odometry since then. That is right when
the robot got lost by drifting or a bump (the prior is near the truth); after a real kidnapping
(carried to an unknown place) the prior says nothing and the choice between the twins is a coin
toss: half of such relocalizations end on the twin, mirrored, until something else tells the
robot which half is its own. The MSL goals of the paper's time were coloured (one blue, one
yellow): when the vision reports their bearings (`correct(..., goals=...)`), ties are decided
by where the goals are seen, and for a while after a relocalization an estimate whose goals
keep appearing where its twin would see them flips to the twin (`_check_mirror`). Tracking
from a known pose never jumps to the twin, so the goals are not asked then: at a change of
ends the field turns before the robot hears of it, and a check then would flip it wrongly.

It can slide into another wrong pose, though: near the centre circle a turn about the centre
spot changes little of what the camera sees (the circle maps onto itself; only the few points of
the halfway line disagree), and wheels that spin against an opponent turn the prediction that
way. Such a pose fits well enough to be tracked. The goals tell: seen beside where both the
estimate and its twin expect them (beyond the goal's angular half-width, for `goals_lost_frames`
frames in a row), the robot is lost and only the global search ends that (`_check_goals`); the
search then weighs the goals' bearings in its coarse score too (`_goal_penalty`), for the
candidates that fit the white points alike differ there.

Latency: `correct(t, points)` takes points seen at the time of the latest `predict`; the caller
handles the camera's latency (e.g. by a pose history, as the simple world model does).
"""

from __future__ import annotations

import hashlib
import logging
import math
import os
import time
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from shared.geometry import FIELD, FieldGeometry

log = logging.getLogger(__name__)

_TWO_PI = 2.0 * math.pi
_MAP_VERSION = 1  # bump when the distance map's construction changes (invalidates disk caches)


def wrap(a: float) -> float:
    """Angle in [-pi, pi)."""
    return (a + math.pi) % _TWO_PI - math.pi


# ----------------------------------------------------------------------------------------------
# d(.) of eq. (1): distance to the nearest field marking
# ----------------------------------------------------------------------------------------------

_MAPS: dict[tuple[FieldGeometry, float, float], "FieldDistanceMap"] = {}


class FieldDistanceMap:
    """Distance of field points to the nearest white marking (centre lines), on a grid.

    Cell (ix, iy) covers [x0 + ix res, x0 + (ix+1) res) x [y0 + iy res, ...). Arrays:

    - `distance_grid` (nx, ny) float32: d at the cell centres;
    - `gradient_grid` (nx, ny, 2) float32: the unit gradient of d there (away from the marking;
      on a marking the marking's normal);
    - `table` (nx * ny, 3) float64: rows (g_x, g_y, c) of the tangent form r(q) = g . q - c.

    Points outside the grid use the nearest border cell, whose tangent form extrapolates.
    """

    def _geometry(self, field: FieldGeometry, resolution: float, margin: float) -> None:
        self.field, self.res, self.margin = field, float(resolution), float(margin)
        self.x0 = -field.half_length - margin
        self.y0 = -field.half_width - margin
        self.nx = int(math.ceil((field.length + 2 * margin) / resolution))
        self.ny = int(math.ceil((field.width + 2 * margin) / resolution))
        self.from_cache = False

    def __init__(self, field: FieldGeometry = FIELD, resolution: float = 0.025, margin: float = 2.5) -> None:
        t0 = time.perf_counter()
        self._geometry(field, resolution, margin)
        res, nx, ny = self.res, self.nx, self.ny
        segs, arcs = field.lines()
        # rasterise: sample each marking at a third of a cell, mark the cells, remember which marking
        owner = np.full((nx, ny), -1, dtype=np.int32)
        for k, s in enumerate(segs):
            n = int(math.hypot(s.x1 - s.x0, s.y1 - s.y0) / res * 3) + 2
            u = np.linspace(0.0, 1.0, n)
            self._mark(owner, s.x0 + u * (s.x1 - s.x0), s.y0 + u * (s.y1 - s.y0), k)
        for k, a in enumerate(arcs):
            n = int(abs(a.a1 - a.a0) * a.r / res * 3) + 2
            ang = np.linspace(a.a0, a.a1, n)
            self._mark(owner, a.cx + a.r * np.cos(ang), a.cy + a.r * np.sin(ang), len(segs) + k)
        # nearest marking cell of every cell (imported here: a robot that finds the map in the
        # cache never needs scipy.ndimage and its memory)
        from scipy import ndimage

        _, (ix, iy) = ndimage.distance_transform_edt(owner < 0, return_indices=True)
        near = owner[ix, iy]  # (nx, ny): index of the nearest marking
        qx = (self.x0 + (np.arange(nx) + 0.5) * res)[:, None] * np.ones((1, ny))
        qy = (self.y0 + (np.arange(ny) + 0.5) * res)[None, :] * np.ones((nx, 1))
        fx, fy = np.empty((nx, ny)), np.empty((nx, ny))  # exact foot points on that marking
        lnx, lny = np.empty((nx, ny)), np.empty((nx, ny))  # the marking's normal there
        for k, s in enumerate(segs):
            m = near == k
            ex, ey = s.x1 - s.x0, s.y1 - s.y0
            ln2 = ex * ex + ey * ey
            u = np.clip(((qx[m] - s.x0) * ex + (qy[m] - s.y0) * ey) / ln2, 0.0, 1.0)
            fx[m], fy[m] = s.x0 + u * ex, s.y0 + u * ey
            ln = math.sqrt(ln2)
            lnx[m], lny[m] = -ey / ln, ex / ln
        for k, a in enumerate(arcs):
            m = near == len(segs) + k
            ang = np.arctan2(qy[m] - a.cy, qx[m] - a.cx)
            span = a.a1 - a.a0
            rel = (ang - a.a0) % _TWO_PI
            if span < _TWO_PI - 1e-9:  # beyond an end: the nearer end point
                out = rel > span
                rel = np.where(out, np.where(rel - span < _TWO_PI - rel, span, 0.0), rel)
            ang = a.a0 + rel
            fx[m], fy[m] = a.cx + a.r * np.cos(ang), a.cy + a.r * np.sin(ang)
            lnx[m], lny[m] = np.cos(ang), np.sin(ang)
        dx, dy = qx - fx, qy - fy
        d = np.hypot(dx, dy)
        on = d < 1e-9
        with np.errstate(invalid="ignore", divide="ignore"):
            gx = np.where(on, lnx, dx / d)
            gy = np.where(on, lny, dy / d)
        self.distance_grid = d.astype(np.float32)
        self.gradient_grid = np.stack([gx, gy], axis=-1).astype(np.float32)
        self.table = np.stack([gx.ravel(), gy.ravel(), (gx * fx + gy * fy).ravel()], axis=1)
        self._dflat = self.distance_grid.ravel()
        self.build_s = time.perf_counter() - t0
        log.debug("distance map %dx%d built in %.0f ms", nx, ny, self.build_s * 1e3)

    def _mark(self, owner: np.ndarray, x: np.ndarray, y: np.ndarray, k: int) -> None:
        ix = np.floor((x - self.x0) / self.res).astype(np.intp)
        iy = np.floor((y - self.y0) / self.res).astype(np.intp)
        ok = (ix >= 0) & (ix < self.nx) & (iy >= 0) & (iy < self.ny)
        owner[ix[ok], iy[ok]] = k

    @staticmethod
    def for_field(field: FieldGeometry = FIELD, resolution: float = 0.025, margin: float = 2.5) -> "FieldDistanceMap":
        """The map of `field` at `resolution`, once per process: loaded from the disk cache
        (memory-mapped read-only, so that the robots on one machine share its pages and none
        pays the ~100 MB the build needs for a moment), else built and stored there."""
        key = (field, float(resolution), float(margin))
        m = _MAPS.get(key)
        if m is None:
            m = _MAPS[key] = FieldDistanceMap._cached(field, float(resolution), float(margin))
        return m

    @staticmethod
    def _cache_files(field: FieldGeometry, resolution: float, margin: float) -> list[Path] | None:
        base = os.environ.get("TRIBOTS_CACHE") or os.path.join(os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "tribots")
        tag = hashlib.sha1(repr((field, resolution, margin, _MAP_VERSION)).encode()).hexdigest()[:16]
        return [Path(base) / f"distance-map-{tag}.{name}.npy" for name in ("distance", "gradient", "table")]

    @staticmethod
    def _cached(field: FieldGeometry, resolution: float, margin: float) -> "FieldDistanceMap":
        files = FieldDistanceMap._cache_files(field, resolution, margin)
        try:
            arrays = [np.load(f, mmap_mode="r") for f in files]
            m = FieldDistanceMap.__new__(FieldDistanceMap)
            m._geometry(field, resolution, margin)
            if arrays[0].shape != (m.nx, m.ny) or arrays[2].shape != (m.nx * m.ny, 3):
                raise ValueError("cached distance map of another shape")
            # plain ndarray views of the maps (still shared, read-only pages): indexing a
            # np.memmap goes through its Python __getitem__ and makes a memmap every time
            m.distance_grid, m.gradient_grid, m.table = (a.view(np.ndarray) for a in arrays)
            m._dflat = m.distance_grid.ravel()
            m.build_s = 0.0
            m.from_cache = True
            return m
        except (OSError, ValueError):
            pass
        m = FieldDistanceMap(field, resolution, margin)
        try:
            files[0].parent.mkdir(parents=True, exist_ok=True)
            for f, a in zip(files, (m.distance_grid, m.gradient_grid, m.table)):
                tmp = f.with_suffix(f".{os.getpid()}.tmp")
                with open(tmp, "wb") as fh:
                    np.save(fh, a)
                os.replace(tmp, f)  # atomic: robots starting together never read half a file
        except OSError as e:
            log.info("distance map not cached (%s): each process builds its own", e)
        return m

    def cells(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Flat cell index of each point (clamped to the grid)."""
        ix = ((x - self.x0) * (1.0 / self.res)).astype(np.intp)
        iy = ((y - self.y0) * (1.0 / self.res)).astype(np.intp)
        # clamped with the ufuncs themselves: np.clip's Python wrapper costs more than the work
        np.minimum(np.maximum(ix, 0, out=ix), self.nx - 1, out=ix)
        np.minimum(np.maximum(iy, 0, out=iy), self.ny - 1, out=iy)
        ix *= self.ny
        ix += iy
        return ix

    def signed(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(r, g_x, g_y): the tangent-form distance r = g . q - c and its gradient g, per point."""
        row = self.table.take(self.cells(x, y), axis=0)  # take: four times faster than table[idx]
        gx, gy = row[:, 0], row[:, 1]
        return gx * x + gy * y - row[:, 2], gx, gy

    def distance(self, x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray:
        """d(q): distance of each point to the nearest marking, metres."""
        xa, ya = np.atleast_1d(np.asarray(x, dtype=float)), np.atleast_1d(np.asarray(y, dtype=float))
        return np.abs(self.signed(xa, ya)[0])

    def distance_coarse(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """d at the centre of each point's cell (one gather; for the global search)."""
        return self._dflat[self.cells(x, y)]


# ----------------------------------------------------------------------------------------------
# Parameters
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class LocalizationParams:
    """Every constant of `LineLocalizer` (metres, radians, seconds)."""

    # distance map
    map_resolution: float = 0.025
    map_margin: float = 2.5
    # robust error, eq. (1): rho(e) = 1 - c^2 / (c^2 + e^2)
    kernel: float = 0.25  # c, as in Lauer et al. 2006
    kernel_start: float = 0.6  # first iteration's c, shrunk by `kernel_decay` per iteration
    kernel_decay: float = 0.6
    sure_sigma_xy: float = 0.05  # m: a reliable prediction this precise starts with the final kernel
    max_iterations: int = 8
    min_iterations: int = 2
    step_tolerance: float = 1e-3  # m (and rad x 1 m): a smaller step ends the minimisation
    damping: float = 1e-3  # Levenberg-Marquardt damping, relative to the curvature's trace
    max_step_xy: float = 0.5  # m per iteration
    max_step_phi: float = 0.3  # rad per iteration
    min_points: int = 8  # fewer white points: no correction
    # measurement covariance from the curvature
    point_sigma: float = 0.05  # m, error of one white point against the model
    max_effective_points: float = 40.0  # a frame's points are not independent: cap their weight
    # odometry (slippage) noise: variance per second = (rel * speed)^2 + min^2
    odo_trans_noise: float = 0.12  # per sqrt(s), relative to the speed
    odo_trans_noise_min: float = 0.02  # m / sqrt(s)
    odo_rot_noise: float = 0.1  # relative to |omega|
    odo_rot_noise_trans: float = 0.05  # rad per m driven
    odo_rot_noise_min: float = 0.01  # rad / sqrt(s)
    initial_sigma_xy: float = 0.1
    initial_sigma_phi: float = 0.05
    max_sigma_xy: float = 3.0
    max_sigma_phi: float = 1.0
    # quality, lost flag
    # (with the detections camera model a tracked pose has a frame quality of 0.83 to 0.99 and a
    # smoothed one above 0.86; a wrong pose that fits a few lines, 0.4 to 0.65)
    quality_smoothing: float = 0.3  # weight of the newest frame
    lost_below: float = 0.75  # smoothed quality under which the robot is lost ...
    found_above: float = 0.8  # ... and from which it is found again (also: a relocalization's fit)
    min_update_quality: float = 0.5  # a fit of a lower frame quality does not update the filter
    reliable_above: float = 0.85  # quality from which the pose counts as reliable (the prior)
    # global search
    search_step_xy: float = 0.4  # m, candidate grid (half the field + the border; twins added)
    search_headings: int = 40
    search_border: float = 0.75  # m beyond the outer lines
    search_points: int = 24  # subsampled white points to score candidates
    search_near_range: float = 4.0  # m; nearer points are preferred for scoring
    search_kernel: float = 0.4  # m, c of the coarse scoring
    search_poses_per_cycle: int = 2500  # CPU bound of a cycle (some 3 ms here: a lost robot keeps its 30 Hz)
    search_candidates: int = 6  # best distinct candidates refined
    search_refines_per_cycle: int = 2  # of them per cycle (each some 1 ms here)
    search_separation: float = 0.8  # m (or 0.5 rad): distinct candidates
    refine_kernel_start: float = 1.0
    refine_iterations: int = 12
    twin_tolerance: float = 0.03  # relative difference of E under which candidates tie
    search_goal_kernel: float = 0.3  # rad, of the goals' bearings in the coarse score ...
    search_goal_weight: float = 0.3  # ... a goal seen far off weighs this share of the points
    # the coloured goals against the twin ambiguity
    mirror_error: float = 1.2  # rad: the goals are this far off where the estimate expects them ...
    mirror_match: float = 0.5  # ... and within this of where its twin does ...
    mirror_frames: int = 10  # ... for this many frames in a row: flip
    mirror_window: float = 10.0  # s after a relocalization in which the check runs (tracking never jumps to the twin)
    # the goals this far (rad) beside where the estimate and its twin expect them, beyond the
    # goal's angular half-width, for this many frames in a row: lost (`_check_goals`)
    goals_lost_error: float = 0.5
    goals_lost_frames: int = 10
    relocalized_sigma_xy: float = 0.1
    relocalized_sigma_phi: float = 0.05


@dataclass(frozen=True)
class Fit:
    """Result of one local minimisation of E."""

    x: float
    y: float
    phi: float
    error: float  # E at the minimum, with the final kernel
    points: int
    curvature: np.ndarray  # 3x3, sum rho'(r)/r J^T J at the minimum
    iterations: int

    @property
    def quality(self) -> float:
        """1 - E/N: the soft share of points that fit (0..1)."""
        return 1.0 - self.error / self.points if self.points else 0.0


def make_params(cls: type, params: object) -> object:
    """A params dataclass from itself or from a dict (unknown keys are an error)."""
    if isinstance(params, cls):
        return params
    if isinstance(params, dict):
        known = {f.name for f in fields(cls)}
        bad = set(params) - known
        if bad:
            raise ValueError(f"unknown {cls.__name__} keys: {sorted(bad)}")
        return cls(**params)
    raise TypeError(f"expected {cls.__name__} or dict, got {type(params).__name__}")


def robust_error(r: np.ndarray, c: float) -> np.ndarray:
    """rho(e) = 1 - c^2 / (c^2 + e^2), the M-estimator of eq. (1) (Geman-McClure form)."""
    c2 = c * c
    return 1.0 - c2 / (c2 + r * r)


def transform_points(points: np.ndarray, x: float, y: float, phi: float) -> np.ndarray:
    """Robocentric points -> field points at pose (x, y, phi): p + R(phi) s."""
    c, s = math.cos(phi), math.sin(phi)
    out = np.empty_like(points, dtype=float)
    out[:, 0] = x + c * points[:, 0] - s * points[:, 1]
    out[:, 1] = y + s * points[:, 0] + c * points[:, 1]
    return out


def pose_error(dmap: FieldDistanceMap, points: np.ndarray, x: float, y: float, phi: float, kernel: float = 0.25) -> float:
    """E(p, phi) of eq. (1) for one pose."""
    w = transform_points(points, x, y, phi)
    return float(robust_error(dmap.distance(w[:, 0], w[:, 1]), kernel).sum())  # eq. (1)


def fit_pose(
    dmap: FieldDistanceMap,
    points: np.ndarray,
    x: float,
    y: float,
    phi: float,
    p: LocalizationParams,
    kernel_start: float | None = None,
    max_iterations: int | None = None,
) -> Fit:
    """Minimise E of eq. (1) from (x, y, phi) by IRLS Gauss-Newton with a shrinking kernel.

    With r_i the signed distance of world point w_i = p + R(phi) s_i and g_i its gradient, the
    Jacobian row is J_i = (g_x, g_y, g . (dR/dphi s_i)) = (g_x, g_y, -g_x (w_y - y) + g_y (w_x - x));
    the IRLS weight of rho is rho'(r)/(2r) = c^2 / (c^2 + r^2)^2, and a step solves
    (J^T W J + lambda D) delta = -J^T W r.
    """
    sx, sy = points[:, 0], points[:, 1]
    n = len(sx)
    c_k = p.kernel_start if kernel_start is None else kernel_start
    iters = p.max_iterations if max_iterations is None else max_iterations
    J = np.empty((3, n))
    it = 0
    for it in range(1, iters + 1):
        c_k = max(p.kernel, c_k)
        c2 = c_k * c_k
        cp, sp = math.cos(phi), math.sin(phi)
        ux = cp * sx - sp * sy  # R(phi) s
        uy = sp * sx + cp * sy
        r, gx, gy = dmap.signed(x + ux, y + uy)
        J[0], J[1] = gx, gy
        np.subtract(gy * ux, gx * uy, out=J[2])
        w = c2 / (c2 + r * r)
        w *= w  # IRLS weight (up to the constant 2 / c^2)
        Jw = J * w
        H = Jw @ J.T
        b = Jw @ r
        lam = p.damping * (H[0, 0] + H[1, 1] + H[2, 2]) + 1e-9
        H[0, 0] += lam
        H[1, 1] += lam
        H[2, 2] += lam
        d = solve3(H, b)
        if d is None:
            break
        dx, dy, dphi = -d[0], -d[1], -d[2]
        sxy = math.hypot(dx, dy)
        if sxy > p.max_step_xy:
            dx, dy = dx * p.max_step_xy / sxy, dy * p.max_step_xy / sxy
        dphi = max(-p.max_step_phi, min(p.max_step_phi, dphi))
        x, y, phi = x + dx, y + dy, phi + dphi
        final = c_k <= p.kernel * 1.0001
        c_k *= p.kernel_decay
        if final and it >= p.min_iterations and math.hypot(dx, dy) + abs(dphi) < p.step_tolerance:
            break
    # value and curvature of E at the minimum, with the final kernel
    c2 = p.kernel * p.kernel
    cp, sp = math.cos(phi), math.sin(phi)
    ux = cp * sx - sp * sy
    uy = sp * sx + cp * sy
    r, gx, gy = dmap.signed(x + ux, y + uy)
    J[0], J[1] = gx, gy
    np.subtract(gy * ux, gx * uy, out=J[2])
    q = c2 / (c2 + r * r)
    err = float(n - q.sum())  # eq. (1): sum of rho = sum (1 - c^2/(c^2 + r^2))
    wcurv = (2.0 / c2) * q * q  # rho'(r) / r
    H = (J * wcurv) @ J.T
    return Fit(x, y, wrap(phi), err, n, H, it)


def solve3(A: np.ndarray, b: np.ndarray) -> tuple[float, float, float] | None:
    """x with A x = b for a 3 x 3 matrix, through `inv3` (np.linalg.solve costs ten times as
    much for one small system); None if A is singular."""
    Ai = inv3(A)
    return None if Ai is None else tuple((Ai @ b).tolist())  # type: ignore[return-value]


def inv3(A: np.ndarray) -> np.ndarray | None:
    """The inverse of a 3 x 3 matrix by its cofactors (np.linalg.inv costs ten times as much
    for one); None if A is singular."""
    (a, b, c), (d, e, f), (g, h, i) = A.tolist()
    c0, c1, c2 = e * i - f * h, f * g - d * i, d * h - e * g
    det = a * c0 + b * c1 + c * c2
    if det == 0.0 or not math.isfinite(det):
        return None
    k = 1.0 / det
    return np.array([
        [c0 * k, (c * h - b * i) * k, (b * f - c * e) * k],
        [c1 * k, (a * i - c * g) * k, (c * d - a * f) * k],
        [c2 * k, (b * g - a * h) * k, (a * e - b * d) * k],
    ])


def goal_bearing_error(field: FieldGeometry, x: float, y: float, phi: float, goals: list[tuple[bool, float]],
                       beyond_width: bool = False) -> float:
    """Mean angular error (rad) between the seen bearings of the coloured goals and where they
    would be from pose (x, y, phi) (the own goal's centre at -x, the other's at +x); `goals`:
    (is the own goal, robot-frame bearing). `beyond_width`: only what lies beyond the goal's
    angular half-width from there (a goal partly hidden is seen off its centre)."""
    gx = field.half_length + field.goal_depth / 2.0
    err = 0.0
    for own, bearing in goals:
        px = -gx if own else gx
        e = abs(wrap(bearing - (math.atan2(-y, px - x) - phi)))
        if beyond_width:
            e = max(0.0, e - math.atan2(field.goal_width / 2.0, max(math.hypot(px - x, y), 0.1)))
        err += e
    return err / len(goals)


def twin(x: float, y: float, phi: float) -> tuple[float, float, float]:
    """The pose that the point-symmetric field cannot tell from (x, y, phi)."""
    return -x, -y, wrap(phi + math.pi)


def _compose(a: tuple[float, float, float], b: tuple[float, float, float]) -> tuple[float, float, float]:
    """Pose a followed by the motion b given in a's frame."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], wrap(a[2] + b[2])


# ----------------------------------------------------------------------------------------------
# The localizer
# ----------------------------------------------------------------------------------------------


class _GlobalSearch:
    """A global search over a grid of candidate poses, spread over cycles.

    Candidates live in the frame of the search's start; `motion` is the robot's motion since
    then (odometry, in the start pose's frame), so candidate k at the present is
    compose(candidate_k, motion)."""

    def __init__(self, grid: np.ndarray, points: np.ndarray, kernel: float) -> None:
        self.grid = grid  # (M, 3)
        self.points = points  # the subsampled points of the start frame
        self.full_points: np.ndarray | None = None
        self.kernel = kernel
        self.scores = np.empty(len(grid))
        self.done = 0
        self.motion = (0.0, 0.0, 0.0)
        self.goals: list[tuple[bool, float]] | None = None  # the coloured goals of the start frame
        self.chosen: list[np.ndarray] | None = None  # the best distinct candidates, once scored
        self.refined: list = []  # their local fits (and twins), a few per cycle


class LineLocalizer:
    """Error-minimising self-localization with a Kalman filter (see the module docstring).

    Call `reset` with the start pose, then per cycle `predict(t, vx, vy, omega)` with the
    odometry (robot-frame velocities since the last call) and, when a camera frame has arrived,
    `correct(t, points)` with its white points (robocentric, seen at the time of the latest
    predict). `pose`, `covariance`, `quality` and `lost` hold the present estimate.
    """

    def __init__(
        self,
        params: LocalizationParams | dict = LocalizationParams(),
        rng: np.random.Generator | None = None,
        field: FieldGeometry = FIELD,
    ) -> None:
        self.params: LocalizationParams = make_params(LocalizationParams, params)  # type: ignore[assignment]
        p = self.params
        self.rng = rng if rng is not None else np.random.default_rng(0)  # for the point subsampling
        self.field = field
        self.map = FieldDistanceMap.for_field(field, p.map_resolution, p.map_margin)
        self._grid = self._search_grid()
        self.relocalizations = 0
        self.flips = 0  # mirrored estimates turned to their twin by the goals
        self._mirror_votes = 0
        self._goal_votes = 0
        self._goals: list[tuple[bool, float]] | None = None
        self.iterations = 0  # minimiser iterations, summed
        self.last_fit: Fit | None = None
        self.reset(0.0, 0.0, 0.0)

    def _search_grid(self) -> np.ndarray:
        """Candidate poses on half the field (x >= 0) plus the border; twins are added later."""
        p, f = self.params, self.field
        xs = np.arange(0.0, f.half_length + p.search_border + 1e-9, p.search_step_xy)
        ys = np.arange(-f.half_width - p.search_border, f.half_width + p.search_border + 1e-9, p.search_step_xy)
        hs = np.arange(p.search_headings) * (_TWO_PI / p.search_headings)
        g = np.stack(np.meshgrid(xs, ys, hs, indexing="ij"), axis=-1).reshape(-1, 3)
        return g

    # ------------------------------------------------------------------------------------------
    def reset(self, x: float, y: float, phi: float) -> None:
        """Start from a known pose (the lost flag is cleared, the search abandoned)."""
        p = self.params
        self._x, self._y, self._phi = float(x), float(y), wrap(float(phi))
        self._P = np.diag([p.initial_sigma_xy**2, p.initial_sigma_xy**2, p.initial_sigma_phi**2])
        self._t: float | None = None
        self._quality = 1.0
        self._lost = False
        self._search: _GlobalSearch | None = None
        self._mirror_votes = 0
        self._goal_votes = 0
        self._search_held = False  # lost by the goals: the search, not the local fit, finds the pose
        self._relocalized_at = -math.inf  # a pose from tracking is never the twin: the goals are asked only after a search
        self._prior = (self._x, self._y, self._phi)  # last reliable pose + odometry since
        self.last_error = 0.0
        self._info: np.ndarray | None = None  # information of the last measurement (R^-1)

    @property
    def measurement_covariance(self) -> np.ndarray | None:
        """R of the last Kalman update (the inverse of the curvature information; for displays
        and diagnostics, computed when asked)."""
        return None if self._info is None else np.linalg.pinv(self._info)

    @property
    def pose(self) -> tuple[float, float, float]:
        return self._x, self._y, self._phi

    @property
    def covariance(self) -> np.ndarray:
        return self._P.copy()

    @property
    def quality(self) -> float:
        return self._quality

    @property
    def lost(self) -> bool:
        return self._lost

    @property
    def searching(self) -> bool:
        return self._search is not None

    def start_search(self, hold: bool = False) -> None:
        """Take the pose for lost now (another estimator knows it is): the global search starts
        with the next `correct`. `hold`: only the search ends the lost state, not the local fit
        finding its way back (it may fit a wrong pose well)."""
        self._lost, self._quality, self._search = True, 0.0, None
        self._search_held = hold

    # ------------------------------------------------------------------------------------------
    def predict(self, t: float, vx: float, vy: float, omega: float) -> None:
        """Dead reckoning up to time `t` with the robot-frame velocities (vx, vy, omega) held
        since the previous call; the covariance grows by the slippage model."""
        if self._t is None:
            self._t = t
            return
        dt = t - self._t
        self._t = t
        if dt <= 0.0:
            return
        p = self.params
        dphi = omega * dt
        ph = self._phi + 0.5 * dphi  # midpoint heading
        c, s = math.cos(ph), math.sin(ph)
        ddx, ddy = vx * dt, vy * dt  # robot frame
        wx, wy = c * ddx - s * ddy, s * ddx + c * ddy
        self._x += wx
        self._y += wy
        self._phi = wrap(self._phi + dphi)
        F = np.array([[1.0, 0.0, -wy], [0.0, 1.0, wx], [0.0, 0.0, 1.0]])
        speed = math.hypot(vx, vy)
        var_t = ((p.odo_trans_noise * speed) ** 2 + p.odo_trans_noise_min**2) * dt
        var_r = ((p.odo_rot_noise * abs(omega)) ** 2 + (p.odo_rot_noise_trans * speed) ** 2 + p.odo_rot_noise_min**2) * dt
        Q = np.array([[var_t, 0.0, 0.0], [0.0, var_t, 0.0], [0.0, 0.0, var_r]])
        P = F @ self._P @ F.T + Q
        vmax_xy, vmax_phi = p.max_sigma_xy**2, p.max_sigma_phi**2
        for i, vm in ((0, vmax_xy), (1, vmax_xy), (2, vmax_phi)):
            if P[i, i] > vm:  # cap a variance, scaling its row and column
                k = math.sqrt(vm / P[i, i])
                P[i, :] *= k
                P[:, i] *= k
        self._P = P
        # the prior (last reliable pose) and a running search follow the same odometry
        pr = self._prior
        cr, sr = math.cos(pr[2] + 0.5 * dphi), math.sin(pr[2] + 0.5 * dphi)
        self._prior = (pr[0] + cr * ddx - sr * ddy, pr[1] + sr * ddx + cr * ddy, wrap(pr[2] + dphi))
        if self._search is not None:
            m = self._search.motion
            cm, sm = math.cos(m[2] + 0.5 * dphi), math.sin(m[2] + 0.5 * dphi)
            self._search.motion = (m[0] + cm * ddx - sm * ddy, m[1] + sm * ddx + cm * ddy, m[2] + dphi)

    # ------------------------------------------------------------------------------------------
    def goal_error(self, x: float, y: float, phi: float, goals: list[tuple[bool, float]]) -> float:
        """Mean angular error (rad) between the seen bearings of the coloured goals and where
        they would be from pose (x, y, phi); `goals`: (is the own goal, robot-frame bearing)."""
        return goal_bearing_error(self.field, x, y, phi, goals)

    def _check_goals(self, goals: list[tuple[bool, float]]) -> None:
        """The goals seen beside where both the estimate and its twin expect them (beyond the
        goal's angular half-width) for a few frames in a row: the white points fit a wrong pose
        (near the centre circle a turn about the field's centre changes little of what the
        camera sees), so it is lost and the global search starts."""
        p = self.params
        x, y, phi = self._x, self._y, self._phi
        if (goal_bearing_error(self.field, x, y, phi, goals, True) > p.goals_lost_error
                and goal_bearing_error(self.field, *twin(x, y, phi), goals, True) > p.goals_lost_error):
            self._goal_votes += 1
        else:
            self._goal_votes = 0
        if self._goal_votes >= p.goals_lost_frames:
            self._goal_votes = 0
            log.info("lost: the goals are not where (%.2f, %.2f, %.2f) expects them", x, y, phi)
            self.start_search(hold=True)  # the local fit fits the wrong pose well: only the search decides

    def _check_mirror(self, goals: list[tuple[bool, float]]) -> None:
        """White points cannot tell a pose from its twin (the field is point-symmetric); the
        coloured goals can: if the goals are seen where the twin would see them, for a few
        frames in a row, the estimate is mirrored and flips to the twin."""
        p = self.params
        x, y, phi = self._x, self._y, self._phi
        here = self.goal_error(x, y, phi, goals)
        there = self.goal_error(*twin(x, y, phi), goals)
        if here > p.mirror_error and there < p.mirror_match:
            self._mirror_votes += 1
        else:
            self._mirror_votes = 0
        if self._mirror_votes >= p.mirror_frames:
            self._x, self._y, self._phi = twin(x, y, phi)
            self._prior = (self._x, self._y, self._phi)
            self._mirror_votes = 0
            self.flips += 1
            log.info("mirrored: the goals say the twin (%.2f, %.2f, %.2f)", self._x, self._y, self._phi)

    def correct(self, t: float, points: np.ndarray, goals: list[tuple[bool, float]] | None = None) -> None:
        """Innovation with the white points (N, 2) of a camera frame seen at time `t` (the time of
        the latest predict): local minimisation of E from the prediction, Kalman update with its
        pose and curvature covariance, quality and lost flag, and while lost a share of the
        global search. `goals`, if the vision saw coloured goals: (is the own goal, bearing),
        which decide between a pose and its twin."""
        p = self.params
        self._goals = list(goals) if goals else None
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        if self._goals and not self._lost and self._search is None and t - self._relocalized_at <= p.mirror_window:
            self._check_mirror(self._goals)
        if self._goals and not self._lost and self._search is None:
            self._check_goals(self._goals)
        if len(pts) < p.min_points:
            return
        # a prediction the filter is sure of needs no wide kernel to pull it in from afar
        P = self._P
        sure = not self._lost and self._quality >= p.reliable_above and P[0, 0] + P[1, 1] < p.sure_sigma_xy**2
        fit = fit_pose(self.map, pts, self._x, self._y, self._phi, p, kernel_start=p.kernel if sure else None)
        self.iterations += fit.iterations
        self.last_fit = fit
        self.last_error = fit.error
        q = fit.quality
        self._quality += p.quality_smoothing * (q - self._quality)
        if q >= p.min_update_quality:
            self._kalman_update(fit, len(pts))
        if not self._lost and self._quality < p.lost_below:
            self._lost = True
            log.info("lost: quality %.2f at (%.2f, %.2f, %.2f)", self._quality, self._x, self._y, self._phi)
        elif self._lost and self._quality >= p.found_above and not self._search_held:
            self._lost = False  # the local filter found its way back by itself
            self._search = None
        if not self._lost and self._quality >= p.reliable_above:
            self._prior = (self._x, self._y, self._phi)
        if self._lost:
            self._relocalize(pts)

    def _kalman_update(self, fit: Fit, n: int) -> None:
        p = self.params
        scale = p.kernel**2 / (2.0 * p.point_sigma**2) * min(1.0, p.max_effective_points / n)
        info = fit.curvature * scale  # R^-1, the measurement information
        self._info = info
        P_inv = inv3(self._P)
        Pn = None if P_inv is None else inv3(P_inv + info)
        if Pn is None:  # a degenerate covariance: keep the state, it is not worth a crash
            return
        nu = np.array([fit.x - self._x, fit.y - self._y, wrap(fit.phi - self._phi)])
        dx = (Pn @ (info @ nu)).tolist()
        self._x += dx[0]
        self._y += dx[1]
        self._phi = wrap(self._phi + dx[2])
        self._P = 0.5 * (Pn + Pn.T)

    # ------------------------------------------------------------------------------------------
    def _subsample(self, pts: np.ndarray) -> np.ndarray:
        """At most `search_points` points, preferring near ones, spread over the list."""
        p = self.params
        r2 = pts[:, 0] ** 2 + pts[:, 1] ** 2
        near = pts[r2 < p.search_near_range**2]
        src = near if len(near) >= p.search_points // 2 else pts
        if len(src) > p.search_points:
            idx = np.sort(self.rng.choice(len(src), p.search_points, replace=False))
            src = src[idx]
        return src

    def _relocalize(self, pts: np.ndarray) -> None:
        """One cycle's share of the global search; when scoring is done, refine and decide."""
        p = self.params
        s = self._search
        if s is None:
            s = self._search = _GlobalSearch(self._grid, self._subsample(pts), p.search_kernel)
            s.full_points = pts
            s.goals = self._goals
            return  # the scoring starts next cycle (this one spent its time on the local fit)
        g = s.grid
        i0, i1 = s.done, min(len(g), s.done + p.search_poses_per_cycle)
        if i0 < i1:
            cand = g[i0:i1]
            c, sn = np.cos(cand[:, 2])[:, None], np.sin(cand[:, 2])[:, None]
            sx, sy = s.points[:, 0][None, :], s.points[:, 1][None, :]
            wx = cand[:, 0:1] + c * sx - sn * sy
            wy = cand[:, 1:2] + sn * sx + c * sy
            d = self.map.distance_coarse(wx.ravel(), wy.ravel()).reshape(wx.shape)
            s.scores[i0:i1] = robust_error(d, s.kernel).sum(axis=1)  # eq. (1), coarse
            if s.goals:
                s.scores[i0:i1] += self._goal_penalty(cand, s.goals, len(s.points))
            s.done = i1
            return  # the refinement of the best candidates gets a cycle of its own
        self._finish_search(s, pts)

    def _goal_penalty(self, cand: np.ndarray, goals: list[tuple[bool, float]], n: int) -> np.ndarray:
        """A candidate's share of the coarse score from the coloured goals: the robust error of
        their bearings beyond the goal's angular half-width, of the candidate or of its twin,
        whichever fits (the twin is decided after the refinement), weighted against the n points.
        Near the centre circle many poses turned about the field's centre fit the white points
        alike; the goals tell them apart."""
        p, f = self.params, self.field
        gx = f.half_length + f.goal_depth / 2.0
        here = np.zeros(len(cand))
        there = np.zeros(len(cand))
        x, y, phi = cand[:, 0], cand[:, 1], cand[:, 2]
        for own, bearing in goals:
            px = -gx if own else gx
            for acc, X, Y, ph in ((here, x, y, phi), (there, -x, -y, phi + math.pi)):
                e = np.abs((bearing - (np.arctan2(-Y, px - X) - ph) + math.pi) % _TWO_PI - math.pi)
                e -= np.arctan2(f.goal_width / 2.0, np.maximum(np.hypot(px - X, Y), 0.1))
                acc += robust_error(np.maximum(e, 0.0), p.search_goal_kernel)
        return (p.search_goal_weight * n / len(goals)) * np.minimum(here, there)

    def _finish_search(self, s: _GlobalSearch, pts: np.ndarray) -> None:
        p = self.params
        if s.chosen is None:
            # best distinct candidates (non-maximum suppression), refined with the start frame's points
            order = np.argsort(s.scores)
            chosen: list[np.ndarray] = []
            for k in order[: 400]:
                c = s.grid[k]
                if all(math.hypot(c[0] - o[0], c[1] - o[1]) > p.search_separation or abs(wrap(c[2] - o[2])) > 0.5 for o in chosen):
                    chosen.append(c)
                    if len(chosen) >= p.search_candidates:
                        break
            s.chosen = chosen
        assert s.full_points is not None
        k0 = len(s.refined) // 2
        for c in s.chosen[k0 : k0 + p.search_refines_per_cycle]:
            f = fit_pose(self.map, s.full_points, float(c[0]), float(c[1]), float(c[2]), p,
                         kernel_start=p.refine_kernel_start, max_iterations=p.refine_iterations)
            self.iterations += f.iterations
            s.refined.append(f)
            tx, ty, tphi = twin(f.x, f.y, f.phi)  # the same E on the point-symmetric field
            s.refined.append(Fit(tx, ty, tphi, f.error, f.points, f.curvature, 0))
        if len(s.refined) < 2 * len(s.chosen):
            return  # more candidates to refine in the next cycle
        refined = s.refined
        self._search = None
        self._search_held = False
        if not refined:
            return
        best = min(f.error for f in refined)
        tol = p.twin_tolerance * s.full_points.shape[0]  # E is at most N
        ties = [f for f in refined if f.error <= best + tol]
        # among ties, the one whose view of the coloured goals fits (when the vision saw one),
        # else the one nearest to the prior (last reliable pose + odometry since)
        pr = self._prior
        now = [_compose((f.x, f.y, f.phi), s.motion) for f in ties]
        goals = self._goals

        def dist(q: tuple[float, float, float]) -> float:
            d = math.hypot(q[0] - pr[0], q[1] - pr[1]) + abs(wrap(q[2] - pr[2]))
            return d if not goals else 100.0 * self.goal_error(q[0], q[1], q[2], goals) + 0.01 * d

        cx, cy, cphi = min(now, key=dist)
        # polish with the present points, and accept only a good fit
        f = fit_pose(self.map, pts, cx, cy, cphi, p, kernel_start=0.4)
        self.iterations += f.iterations
        if f.quality >= p.found_above:
            self._x, self._y, self._phi = f.x, f.y, f.phi
            self._P = np.diag([p.relocalized_sigma_xy**2, p.relocalized_sigma_xy**2, p.relocalized_sigma_phi**2])
            self._quality = f.quality
            self._lost = False
            self._prior = (f.x, f.y, f.phi)
            self.relocalizations += 1
            self._relocalized_at = self._t if self._t is not None else 0.0
            log.info("relocalized at (%.2f, %.2f, %.2f), quality %.2f", f.x, f.y, f.phi, f.quality)
        # otherwise the next cycle starts a new search with new points
