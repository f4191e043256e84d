"""The "detections" sensor model of the omnidirectional camera (paper 4.1, limitations in 5.3).

Instead of rendering an image, this camera driver reports what the colour segmentation of the
Tribots' catadioptric camera (a camera looking up into a curved mirror, its focal point at
`ROBOT.camera_height`) would extract from one: orange ball blobs, white line points found along
radial scan lines, and black obstacle blobs, all projected onto the ground plane in robocentric
coordinates (x forward, y left). It is the only robot-side code that reads simulator truth
(`CameraTruth`, in the team frame).

What the model reproduces, each governed by a field of `CameraModelParams`:

- range: a ball-sized object is found up to about 5 m (paper 5.3), with a detection probability
  falling linearly from `ball_full_range` to zero at `ball_max_range`; line points likewise up to
  `line_max_range`;
- resolution: the mirror maps distance onto fewer and fewer pixels, so the range noise grows with
  the square of the distance, sigma_r = base + quad * d^2; the bearing noise is small and constant;
- monocular projection: the ray from the focal point through a lifted ball's centre is intersected
  with the plane of a ball lying on the floor, so a ball in the air appears farther away (and is
  lost once it is higher than the camera);
- scan lines: `line_rays` radial rays; a white point is reported where a ray crosses the centre
  of a marking of `FIELD.lines()` (segments and arcs), except at grazing angles where the white
  run along the ray is too long to be taken for a line crossing;
- occlusion: a robot hides everything behind it in its bearing range (ball, line points, farther
  robots, which are reported with their visible width only);
- dead angles: the struts of the mirror mount hide fixed robot-relative bearings (paper 5.3);
- false positives: a spurious ball, a few spurious line points and a spurious obstacle appear at
  small rates (paper 4.1: "a small percentage of erroneously detected objects remains").

All randomness comes from the generator passed in. `time_capture()` measures the CPU per frame.

Implementation: every robot runs this each frame, so it is written for few numpy calls. The scan
lines are intersected with the markings near the robot all at once, as tables of (candidate
crossing x ray) built by two small matrix products from coefficients prepared per cell of a
coarse grid (`_MarkingRows`, `_CellMarkings`); per-object work (robots, ball, occlusion) is plain
Python on floats; random numbers are drawn in batches (`_Pool`), the distance-dependent line
detection as a random detection range per crossing (`_detection_ranges`). The results equal
those of the direct formulas; only the order of the random numbers in the stream differs.
"""

from __future__ import annotations

import bisect
import logging
import math
import time
from dataclasses import dataclass

import numpy as np

from robot_agent.interfaces import CameraImage
from shared.geometry import BALL, FIELD, ROBOT, FieldGeometry
from shared.simlink import CameraTruth

log = logging.getLogger(__name__)

_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class CameraModelParams:
    """Parameters of the detections sensor model (metres, radians, per-frame rates)."""

    # ball
    ball_max_range: float = 6.0  # nothing beyond this
    ball_full_range: float = 3.5  # detection probability is `ball_detection_prob` up to here ...
    ball_detection_prob: float = 0.97  # ... and falls linearly to 0 at `ball_max_range`
    ball_min_range: float = ROBOT.radius  # the robot's own body hides the floor below the mirror
    ball_min_visible: float = 0.5  # fraction of the ball's angular extent that must be visible
    ball_size_noise: float = 0.15  # relative noise of the apparent blob diameter
    # range noise sigma_r = base + quad * d^2 (ball and obstacles), bearing noise sigma_b
    range_noise_base: float = 0.01
    range_noise_quad: float = 0.008
    bearing_noise: float = 0.01
    # white line points along radial scan lines
    line_rays: int = 72
    line_max_range: float = 5.5
    line_min_range: float = 0.3
    line_full_range: float = 3.5  # probability `line_detection_prob` up to here ...
    line_detection_prob: float = 0.9
    line_far_detection_prob: float = 0.4  # ... falling linearly to this at `line_max_range`
    line_min_crossing_sin: float = 0.15  # rays more parallel to a marking than this see a long run
    line_range_noise_base: float = 0.01
    line_range_noise_quad: float = 0.005
    line_bearing_noise: float = 0.005
    # obstacles (every other robot, black, not told apart)
    obstacle_max_range: float = 6.0
    obstacle_detection_prob: float = 0.98
    obstacle_min_visible: float = 0.15  # fraction of the angular extent that must be visible
    obstacle_width_noise: float = 0.03
    robot_radius: float = ROBOT.radius
    # dead angles of the mirror mount: strut bearings (robot frame) and their angular width
    strut_angles: tuple[float, ...] = (math.radians(60.0), math.radians(180.0), math.radians(300.0))
    strut_width: float = math.radians(4.0)
    # false positives
    false_ball_rate: float = 0.02  # probability per frame of a spurious ball
    false_line_points_mean: float = 2.0  # Poisson mean of spurious line points per frame
    false_obstacle_rate: float = 0.02  # probability per frame of a spurious obstacle
    # the coloured goals (their centres at team frame x = -+goal_x): bearing of the visible part
    goal_x: float = FIELD.half_length + FIELD.goal_depth / 2.0
    goal_max_range: float = 13.0
    goal_detection_prob: float = 0.95
    goal_bearing_noise: float = 0.03
    # geometry
    camera_height: float = ROBOT.camera_height
    ball_radius: float = BALL.radius


@dataclass(frozen=True, eq=False)
class DetectionImage(CameraImage):
    """Raw detections of one frame, robocentric ground coordinates (x forward, y left), metres.

    - balls: (K, 3) rows x, y, apparent blob diameter (as projected onto the floor)
    - line_points: (N, 2) white points
    - obstacles: (M, 3) rows x, y, visible width (centre of the visible part of a black blob)
    The arrays are read-only.
    """

    capture_time: float
    balls: np.ndarray
    line_points: np.ndarray
    obstacles: np.ndarray
    goals: tuple[tuple[str, float], ...] = ()  # (colour, bearing) of each coloured goal in view


def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


class _Pool:
    """Random numbers drawn in large batches and handed out in slices: at the few dozen numbers a
    frame needs, a numpy call costs far more than the numbers themselves. Every number is used
    once, so the slices are as independent as one-by-one draws (only their order in the
    generator's stream differs). `draw(n)` makes a batch: an array (`take` returns views of it)
    or a list of Python floats for scalar arithmetic."""

    def __init__(self, draw, batch: int) -> None:
        self._draw, self._batch = draw, batch
        self._buf = draw(0)
        self._i = 0

    def take(self, n: int):
        i, j = self._i, self._i + n
        if j > len(self._buf):
            self._buf = self._draw(max(self._batch, n))
            i, j = 0, n
        self._i = j
        return self._buf[i:j]


class _MarkingRows:
    """Coefficient rows of the ray-marking intersection formulas for all markings of the field,
    computed once; a grid cell selects the rows of the markings within its reach (`cell`).

    Every quantity of the formulas is of the form u_k . v + h: the dot product of the ray's world
    direction u_k = R(phi) d_k with a vector v = v0 + px vx + py vy that is affine in the robot
    position p = (px, py), plus a polynomial h in p that does not depend on the ray. Since
    u_k . v = d_k . (R(phi)^T v), one matrix product with
    q = (c, s, px c, px s, py c, py s, 1, px, py, px^2 + py^2), c = cos(phi), s = sin(phi), gives
    for every row n the rotated vector g_n = R(phi)^T v_n and h_n, and a second one the table

        (g_nx, g_ny, h_n) = (coef @ q)[3n : 3n + 3],   Z[n, k] = (g_nx, g_ny, h_n) . (d_kx, d_ky, 1).

    Rows, for a segment (start a, end a + e, w = a - p), each divided by |e|:
        den = cross(u, e), X = 2 cross(w, u) - den, num_t = cross(w, e);
    for an arc (centre c, radius r): nbb = u . (c - p), cc = |p - c|^2 - r^2, ccg = cc + graze;
    for a partial arc (directions d0, d1 of its ends from the centre):
        cu0 = cross(d0, u), cw0 = cross(d0, p - c), cu1 = cross(u, d1), cw1 = cross(p - c, d1).

    A ray crosses a segment at t = num_t / den, where the crossing parameter s = cross(w, u) / den
    along the segment is in [0, 1], i.e. |X| <= |den|, unless it is grazing,
    |den| <= `line_min_crossing_sin` (for the scaled den, the sine of the crossing angle). It
    crosses an arc at t = nbb -+ sqrt(nbb^2 - cc) unless the discriminant is below
    graze = (`line_min_crossing_sin` r)^2 (grazing), i.e. nbb^2 <= ccg; the crossing point q lies
    on a partial arc (span at most pi) where cross(d0, q - c) >= 0 and cross(q - c, d1) >= 0, that
    is cw0 + t cu0 >= 0 and cw1 + t cu1 >= 0 (a full circle gets cu = 0, cw = 1, always true).
    Arcs of more than half a turn, but less than a full one, are split in two beforehand.
    """

    def __init__(self, segs: np.ndarray, arcs: np.ndarray, min_sin: float) -> None:
        ax, ay, ex, ey = segs[:, 0], segs[:, 1], segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1]
        ln = np.hypot(ex, ey)
        cx, cy, r, a0, span = arcs.T
        zs, os, zc, oc = np.zeros(len(segs)), np.ones(len(segs)), np.zeros(len(arcs)), np.ones(len(arcs))
        # v0x, v0y, vxx, vxy, vyx, vyy, and h as coefficients of (1, px, py, px^2 + py^2)
        seg = [
            [ey, -ex, zs, zs, zs, zs, zs, zs, zs, zs],  # den = u . (ey, -ex)
            [-2.0 * ay - ey, 2.0 * ax + ex, zs, -2.0 * os, 2.0 * os, zs, zs, zs, zs, zs],  # X
            [zs, zs, zs, zs, zs, zs, ax * ey - ay * ex, -ey, ex, zs],  # num_t
        ]
        arc = [
            [cx, cy, -oc, zc, zc, -oc, zc, zc, zc, zc],  # nbb
            [zc, zc, zc, zc, zc, zc, cx * cx + cy * cy - r * r, -2.0 * cx, -2.0 * cy, oc],  # cc
            [zc, zc, zc, zc, zc, zc, cx * cx + cy * cy - r * r + (min_sin * r) ** 2, -2.0 * cx, -2.0 * cy, oc],  # ccg
        ]
        self.full = span >= _TWO_PI - 1e-9
        f = np.where(self.full, 0.0, 1.0)
        d0x, d0y = np.cos(a0) * f, np.sin(a0) * f
        d1x, d1y = np.cos(a0 + span) * f, np.sin(a0 + span) * f
        part = [
            [-d0y, d0x, zc, zc, zc, zc, zc, zc, zc, zc],  # cu0 = cross(d0, u) = u . (-d0y, d0x)
            [zc, zc, zc, zc, zc, zc, np.where(self.full, 1.0, d0y * cx - d0x * cy), -d0y, d0x, zc],  # cw0
            [d1y, -d1x, zc, zc, zc, zc, zc, zc, zc, zc],  # cu1 = cross(u, d1) = u . (d1y, -d1x)
            [zc, zc, zc, zc, zc, zc, np.where(self.full, 1.0, d1x * cy - d1y * cx), d1y, -d1x, zc],  # cw1
        ]
        self.seg = self._coef(np.array(seg, dtype=float)) / ln[None, :, None, None]  # (3, S, 3, 10)
        # den is never exactly zero (a ray exactly parallel to a line), which spares the division
        # a warning: the offset is far below the rounding of any den that passes the grazing test
        self.seg[0, :, 2, 6] = 1e-30
        self.arc = self._coef(np.array(arc, dtype=float))  # (3, C, 3, 10)
        self.part = self._coef(np.array(part, dtype=float))  # (4, C, 3, 10)

    @staticmethod
    def _coef(rows: np.ndarray) -> np.ndarray:
        """(kinds, 10, n) rows of (v, h) -> (kinds, n, 3, 10): coefficients of g_x, g_y and h in q.
        g_x = (c, s) . (v0x, v0y) + px (c, s) . (vxx, vxy) + py (c, s) . (vyx, vyy); g_y the same
        with (-s, c), i.e. the coefficients (v0y, -v0x, vxy, -vxx, vyy, -vyx)."""
        v = rows.transpose(0, 2, 1)  # (kinds, n, 10)
        out = np.zeros(v.shape[:2] + (3, 10))
        out[:, :, 0, :6] = v[:, :, :6]
        out[:, :, 1, :6] = v[:, :, [1, 0, 3, 2, 5, 4]] * [1.0, -1.0, 1.0, -1.0, 1.0, -1.0]
        out[:, :, 2, 6:] = v[:, :, 6:]
        return out

    def cell(self, js: np.ndarray, ia: np.ndarray, ray_angles: np.ndarray) -> "_CellMarkings":
        """The rows of segments `js` and arcs `ia`, in the layout of `_CellMarkings`."""
        S, C = len(js), len(ia)
        blocks = [self.seg[:, js].reshape(-1, 3, 10), self.arc[:, ia].reshape(-1, 3, 10)]
        partial = bool((~self.full[ia]).any())
        if partial:  # each twice: for the near and the far root
            blocks.append(np.repeat(self.part[:, None, ia], 2, axis=1).reshape(-1, 3, 10))
        return _CellMarkings(S, C, partial, np.concatenate(blocks), ray_angles)


class _CellMarkings:
    """The markings that a scan ray from anywhere in one grid cell may reach (see `_MarkingRows`),
    with scratch space for a frame's computation and named views into it (made once: a frame
    then allocates next to nothing).

    `coef` @ q (into `g`, viewed as `g3`) and `g3` @ (d_x, d_y, 1) (into `Z`) give the rows of Z:
    for the S segments `den`, `X`, `num` (S rows each), for the C arcs `nbb`, `cc`, `ccg` (C rows
    each) and, if some arc is partial, its in-span tests `cu0`, `cw0`, `cu1`, `cw1` (2C rows each,
    near and far root). `T` and `ok` hold the crossing distance of each (candidate, ray) and
    whether it is a valid crossing; rows: segments (`T_seg`), near roots (`T_near`), far roots
    (`T_far`), the last two together `T_arc`. `ray` and `ray_angle` are the ray index and bearing
    of each element of `T`, flat."""

    __slots__ = (
        "S", "C", "partial", "coef", "g", "g3", "Z", "den", "X", "num", "denX", "nbb", "cc", "ccg",
        "cu0", "cw0", "cu1", "cw1", "T", "ok", "mask", "T_flat", "ok_flat", "T_seg", "ok_seg",
        "T_near", "T_far", "T_arc", "ok_near", "ok_far", "ok_arc", "A", "ad", "ax", "disc",
        "s0", "s1", "s_ok", "ray", "ray_angle",
    )  # fmt: skip

    def __init__(self, S: int, C: int, partial: bool, coef: np.ndarray, ray_angles: np.ndarray) -> None:
        self.S, self.C, self.partial = S, C, partial
        K, N = len(ray_angles), S + 2 * C
        self.coef = coef.reshape(-1, 10)  # (3 x rows of Z, 10)
        self.g = np.empty(len(self.coef))
        self.g3 = self.g.reshape(-1, 3)
        self.Z = Z = np.empty((len(self.g3), K))
        self.den, self.X, self.num, self.denX = Z[:S], Z[S : 2 * S], Z[2 * S : 3 * S], Z[: 2 * S]
        c0 = 3 * S
        self.nbb, self.cc, self.ccg = Z[c0 : c0 + C], Z[c0 + C : c0 + 2 * C], Z[c0 + 2 * C : c0 + 3 * C]
        c0 += 3 * C
        self.cu0, self.cw0 = Z[c0 : c0 + 2 * C], Z[c0 + 2 * C : c0 + 4 * C]
        self.cu1, self.cw1 = Z[c0 + 4 * C : c0 + 6 * C], Z[c0 + 6 * C :]
        self.T = T = np.empty((N, K))
        self.ok = ok = np.empty((N, K), dtype=bool)
        self.mask = np.empty((N, K), dtype=bool)
        self.T_flat, self.ok_flat = T.ravel(), ok.ravel()
        self.T_seg, self.T_near, self.T_far, self.T_arc = T[:S], T[S : S + C], T[S + C :], T[S:]
        self.ok_seg, self.ok_near, self.ok_far, self.ok_arc = ok[:S], ok[S : S + C], ok[S + C :], ok[S:]
        self.A = np.empty((2 * S, K))
        self.ad, self.ax = self.A[:S], self.A[S:]
        self.disc = np.empty((C, K))
        self.s0, self.s1 = np.empty((2 * C, K)), np.empty((2 * C, K))
        self.s_ok = np.empty((2 * C, K), dtype=bool)
        self.ray = np.tile(np.arange(K), N)
        self.ray_angle = ray_angles[self.ray]


class DetectionCamera:
    """Camera driver of the detections sensor model: `capture(truth)` -> `DetectionImage`."""

    def __init__(
        self,
        rng: np.random.Generator,
        params: CameraModelParams | dict = CameraModelParams(),
        field: FieldGeometry = FIELD,
        number: int | None = None,  # the robot's number (this camera is the same on every robot)
    ) -> None:
        if isinstance(params, dict):  # from a configuration file
            params = CameraModelParams(**{k: tuple(v) if isinstance(v, list) else v for k, v in params.items()})
        self.rng = rng
        self.params = params
        p = params
        # random numbers, drawn in batches (see _Pool)
        self._uniform_floats = _Pool(lambda n: rng.random(n).tolist(), 512)
        self._normal_floats = _Pool(lambda n: rng.standard_normal(n).tolist(), 512)
        self._normals = _Pool(rng.standard_normal, 4096)
        self._bearing_noise = _Pool(lambda n: p.line_bearing_noise * rng.standard_normal(n), 4096)
        # A line crossing at distance t is detected with probability min(prob, b - slope t): flat
        # up to `line_full_range`, then falling linearly to `line_far_detection_prob` at
        # `line_max_range`; see _detection_ranges.
        self._line_slope = (p.line_detection_prob - p.line_far_detection_prob) / (p.line_max_range - p.line_full_range)
        self._line_b = p.line_detection_prob + self._line_slope * p.line_full_range
        self._line_detection = _Pool(self._detection_ranges if self._line_slope >= 0.0 else rng.random, 4096)
        # spurious line points: a Poisson number per frame, drawn by inverting its distribution
        # function (a table of it), each anywhere in the scan range
        lam = p.false_line_points_mean
        self._false_cdf: list[float] = []
        if 0.0 < lam <= 100.0:
            pk, cdf = math.exp(-lam), 0.0
            for k in range(1, 10000):
                cdf += pk
                self._false_cdf.append(cdf)
                pk *= lam / k
                if cdf >= 1.0 - 1e-16 or (k > lam and pk == 0.0):
                    break
        self._false_points = _Pool(self._false_point_coordinates, 1024)
        segs, arcs = field.lines()
        self._segs = np.array([[g.x0, g.y0, g.x1, g.y1] for g in segs], dtype=float).reshape(-1, 4)
        arc_rows = []
        for a in arcs:  # (cx, cy, r, a0, span); arcs of more than half a turn, not full, in two halves
            span = a.a1 - a.a0
            if math.pi < span < _TWO_PI - 1e-9:
                arc_rows += [[a.cx, a.cy, a.r, a.a0, span / 2.0], [a.cx, a.cy, a.r, a.a0 + span / 2.0, span / 2.0]]
            else:
                arc_rows.append([a.cx, a.cy, a.r, a.a0, span])
        self._arcs = np.array(arc_rows, dtype=float).reshape(-1, 5)
        self._rows = _MarkingRows(self._segs, self._arcs, p.line_min_crossing_sin)
        # radial scan rays, robot frame, evenly spread (half a step off the heading)
        k = p.line_rays
        self._ray_angles = (np.arange(k) + 0.5) * (_TWO_PI / k)
        self._ray_dirs = np.stack([np.cos(self._ray_angles), np.sin(self._ray_angles)], axis=1)  # (K, 2)
        self._ray_dirs1 = np.vstack([self._ray_dirs.T, np.ones(k)])  # (3, K): rows d_x, d_y, 1
        # the markings within reach of a robot standing in each cell of a coarse grid
        self._cell = 0.5
        m = field.border + 1.0
        self._gx0, self._gy0 = -field.half_length - m, -field.half_width - m
        self._gnx = int(math.ceil((field.length + 2 * m) / self._cell))
        self._gny = int(math.ceil((field.width + 2 * m) / self._cell))
        self._near_cache: dict[int, _CellMarkings | None] = {}
        # cells that reach the same markings share their tables (1408 cells, some 120 sets)
        self._by_markings: dict[tuple[bytes, bytes], _CellMarkings | None] = {}
        # which markings are within reach from anywhere in each cell: nearer than `line_max_range`
        # plus a cell (half a cell diagonal is less) to the cell centre
        reach = p.line_max_range + self._cell
        gx = (self._gx0 + (np.arange(self._gnx) + 0.5) * self._cell)[:, None, None]
        gy = (self._gy0 + (np.arange(self._gny) + 0.5) * self._cell)[None, :, None]
        g = self._segs
        ex, ey = g[:, 2] - g[:, 0], g[:, 3] - g[:, 1]
        u = np.clip(((gx - g[:, 0]) * ex + (gy - g[:, 1]) * ey) / (ex * ex + ey * ey), 0.0, 1.0)
        self._seg_near = np.hypot(g[:, 0] + u * ex - gx, g[:, 1] + u * ey - gy) < reach  # (gnx, gny, S)
        a = self._arcs
        self._arc_near = np.abs(np.hypot(a[:, 0] - gx, a[:, 1] - gy) - a[:, 2]) < reach  # (gnx, gny, C)
        self._last_cell: tuple = (math.inf, math.inf, None)  # corner (x0, y0) of the last cell looked up, and it
        # rays inside a dead angle never see anything
        self._ray_step = _TWO_PI / k
        self._strut_rays = np.zeros(k, dtype=bool)
        for a_s in p.strut_angles:
            off = np.abs((self._ray_angles - a_s + math.pi) % _TWO_PI - math.pi)
            self._strut_rays |= off <= p.strut_width / 2.0
        self._tmax0 = np.where(self._strut_rays, 0.0, p.line_max_range)
        # occluders: (bearing, half angular width, distance of the near side); struts first
        self._struts = [(a_s % _TWO_PI, p.strut_width / 2.0, 0.0) for a_s in p.strut_angles]
        self._reach = max(p.obstacle_max_range, p.ball_max_range, p.line_max_range) + p.robot_radius
        self._empty2 = _readonly(np.zeros((0, 2)))
        self._empty3 = _readonly(np.zeros((0, 3)))

    # ------------------------------------------------------------------------------------------
    def _detection_ranges(self, n: int) -> np.ndarray:
        """Random detection ranges V of line crossings: a crossing at distance t is detected if
        t < V. With u uniform, V = (b - u) / slope if u < `line_detection_prob`, else -inf (never
        detected), so that P(V > t) = min(prob, b - slope t), the detection probability."""
        u = self.rng.random(n)
        far = (self._line_b - u) / self._line_slope if self._line_slope > 0.0 else np.inf
        return np.where(u < self.params.line_detection_prob, far, -np.inf)

    def _false_point_coordinates(self, n: int) -> np.ndarray:
        """n / 2 spurious line points, uniform in range and bearing, as (range, bearing) pairs, flat."""
        p = self.params
        u = self.rng.random(n).reshape(-1, 2)
        u *= (p.line_max_range - p.line_min_range, _TWO_PI)
        u += (p.line_min_range, 0.0)
        return u.ravel()

    @staticmethod
    def _visible(bearing: float, half: float, occluders: list[tuple[float, float, float]], dist: float) -> tuple[float, float]:
        """The part of the bearing interval [bearing - half, bearing + half] not hidden by an
        occluder nearer than `dist`: its angular size, and the offset of its centre of mass
        from `bearing` (0 if nothing is visible)."""
        cover = None
        for b, h, f in occluders:
            if f < dist:
                off = b - bearing  # bearings are in [0, 2 pi): one turn corrects it
                if off >= math.pi:
                    off -= _TWO_PI
                elif off < -math.pi:
                    off += _TWO_PI
                if -half < off + h and off - h < half:  # overlaps
                    lo = off - h if off - h > -half else -half
                    hi = off + h if off + h < half else half
                    if cover is None:
                        cover = [(lo, hi)]
                    else:
                        cover.append((lo, hi))
        if cover is None:  # the usual case: nothing in the way
            return 2.0 * half, 0.0
        cover.sort()
        vis = moment = 0.0  # sum of the visible pieces' lengths, and of length * centre * 2
        x = -half
        for lo, hi in cover:
            if lo > x:
                vis += lo - x
                moment += (lo - x) * (lo + x)
            if hi > x:
                x = hi
        if x < half:
            vis += half - x
            moment += (half - x) * (half + x)
        return vis, (moment / (2.0 * vis) if vis > 0.0 else 0.0)

    # ------------------------------------------------------------------------------------------
    def capture(self, truth: CameraTruth) -> DetectionImage:
        p = self.params
        px, py, phi = truth.pose
        c, s = math.cos(phi), math.sin(phi)
        occ = list(self._struts)
        tmax = self._tmax0.copy()  # per scan ray: distance up to which the floor is visible
        K, step = len(tmax), self._ray_step
        sig_b, sig_r0, sig_r2 = p.bearing_noise, p.range_noise_base, p.range_noise_quad

        # --- other robots, nearest first: obstacle blobs, and what they hide
        obstacles: list[float] = []  # x, y, width of each, flat
        rob = []
        reach = self._reach
        for rx, ry, _ in truth.robots:
            dx, dy = rx - px, ry - py
            d = math.hypot(dx, dy)
            if 1e-6 < d <= reach:  # farther ones are neither seen nor hide anything that could be
                rob.append((d, math.atan2(c * dy - s * dx, c * dx + s * dy) % _TWO_PI))
        # scalar random numbers of this frame, from the pools (unused ones are simply dropped)
        un = iter(self._uniform_floats.take(10 + len(rob)))
        zn = iter(self._normal_floats.take(3 + 3 * len(rob)))
        if rob:
            rob.sort()
            R = p.robot_radius
            o_max, o_min_vis, o_prob, o_wn = p.obstacle_max_range, 2.0 * p.obstacle_min_visible, p.obstacle_detection_prob, p.obstacle_width_noise
            for d, bearing in rob:
                half = math.asin(R / d) if R < d else 0.5 * math.pi
                front = d - R if d > R else 0.0
                if front < o_max:
                    vis, centre = self._visible(bearing, half, occ, front + 1e-9)
                    if vis > o_min_vis * half and next(un) < o_prob:
                        width = vis * d * (1.0 + o_wn * next(zn))
                        dn = d + (sig_r0 + sig_r2 * d * d) * next(zn)
                        bn = bearing + centre + sig_b * next(zn)
                        obstacles += (dn * math.cos(bn), dn * math.sin(bn), width if width > 0.0 else 0.0)
                occ.append((bearing, half, front))
                # scan rays through the robot end at its near side
                k0, k1 = math.ceil((bearing - half) / step - 0.5), math.floor((bearing + half) / step - 0.5) + 1
                for kk in range(k0, k1) if 0 <= k0 and k1 <= K else (k % K for k in range(k0, k1)):
                    if tmax[kk] > front:
                        tmax[kk] = front

        # --- the ball
        balls: list[tuple[float, float, float]] = []
        bx, by, bz = truth.ball
        dx, dy = bx - px, by - py
        d = math.hypot(dx, dy)
        rb = p.ball_radius
        h = p.camera_height
        z = bz if bz > rb else rb
        if d > p.ball_min_range and z < h - 0.02:
            d_proj = d * (h - rb) / (h - z)  # monocular projection onto the floor-ball plane
            pdet = p.ball_detection_prob * min(1.0, max(0.0, (p.ball_max_range - d_proj) / (p.ball_max_range - p.ball_full_range)))
            if pdet > 0.0:
                bearing = math.atan2(c * dy - s * dx, c * dx + s * dy) % _TWO_PI
                half = math.asin(min(1.0, rb / d))
                vis, _ = self._visible(bearing, half, occ, d)
                if vis >= p.ball_min_visible * 2.0 * half and next(un) < pdet:
                    dn = d_proj + (sig_r0 + sig_r2 * d_proj * d_proj) * next(zn)
                    bn = bearing + sig_b * next(zn)
                    size = 2.0 * rb * (d_proj / d) * (1.0 + p.ball_size_noise * next(zn))
                    balls.append((dn * math.cos(bn), dn * math.sin(bn), size if size > 0.0 else 0.0))
        if next(un) < p.false_ball_rate:
            rr = 0.4 + next(un) * (p.ball_full_range + 0.6)
            aa = next(un) * _TWO_PI
            balls.append((rr * math.cos(aa), rr * math.sin(aa), 0.03 + 0.37 * next(un)))
        if next(un) < p.false_obstacle_rate:
            rr = 0.6 + next(un) * (p.obstacle_max_range - 1.6)
            aa = next(un) * _TWO_PI
            obstacles += (rr * math.cos(aa), rr * math.sin(aa), 0.05 + 0.55 * next(un))

        goals: tuple[tuple[str, float], ...] = ()
        if truth.own_goal_blue is not None:
            g = []
            for gx, own in ((-p.goal_x, True), (p.goal_x, False)):
                dx, dy = gx - px, -py
                d = math.hypot(dx, dy)
                if d <= p.goal_max_range:
                    bearing = math.atan2(c * dy - s * dx, c * dx + s * dy) % _TWO_PI
                    vis, _ = self._visible(bearing, math.atan2(1.0, max(d, 0.5)), occ, d)
                    if vis > 0.05 and self.rng.random() < p.goal_detection_prob:
                        colour = "blue" if own == truth.own_goal_blue else "yellow"
                        g.append((colour, float(bearing + p.goal_bearing_noise * self.rng.standard_normal())))
            goals = tuple(g)
        return DetectionImage(
            capture_time=truth.capture_time,
            balls=_readonly(np.array(balls)) if balls else self._empty3,
            line_points=self._line_points(px, py, c, s, tmax),
            obstacles=_readonly(np.array(obstacles).reshape(-1, 3)) if obstacles else self._empty3,
            goals=goals,
        )

    # ------------------------------------------------------------------------------------------
    def _markings_near(self, px: float, py: float) -> _CellMarkings | None:
        """The markings that a ray of `line_max_range` from anywhere in the grid cell of (px, py)
        may reach (built once per cell, then looked up); None if there are none."""
        x0, y0, hit = self._last_cell  # a robot stays in its cell for several frames
        if 0.0 <= px - x0 < self._cell and 0.0 <= py - y0 < self._cell:
            return hit
        ix = int((px - self._gx0) / self._cell)
        iy = int((py - self._gy0) / self._cell)
        ix = 0 if ix < 0 else (self._gnx - 1 if ix >= self._gnx else ix)
        iy = 0 if iy < 0 else (self._gny - 1 if iy >= self._gny else iy)
        key = ix * self._gny + iy
        try:
            hit = self._near_cache[key]
        except KeyError:
            hit = self._near_cache[key] = self._build_cell(ix, iy)
        self._last_cell = (self._gx0 + ix * self._cell, self._gy0 + iy * self._cell, hit)
        return hit

    def _build_cell(self, ix: int, iy: int) -> _CellMarkings | None:
        """The markings that a scan ray from any point of grid cell (ix, iy) may reach (built
        once for each set of markings: neighbouring cells mostly reach the same)."""
        seg, arc = self._seg_near[ix, iy], self._arc_near[ix, iy]
        key = (seg.tobytes(), arc.tobytes())
        try:
            return self._by_markings[key]
        except KeyError:
            pass
        js, ia = seg.nonzero()[0], arc.nonzero()[0]
        cell = self._by_markings[key] = self._rows.cell(js, ia, self._ray_angles) if len(js) or len(ia) else None
        return cell

    def _line_points(self, px: float, py: float, c: float, s: float, tmax: np.ndarray) -> np.ndarray:
        """Crossings of the radial scan lines with the field markings, robocentric, noisy; ray k
        sees the floor up to `tmax[k]`. The robot stands at (px, py) heading (cos, sin) = (c, s).

        Steps: the table Z of the cell's markings (see `_MarkingRows`); from it the distance T
        of every candidate crossing per ray and whether it is one (`ok`); the valid ones within
        view, each detected or not; noise in polar coordinates; the spurious points appended."""
        p = self.params
        m = self._markings_near(px, py)
        nk = 0
        if m is not None:
            q = np.array([c, s, px * c, px * s, py * c, py * s, 1.0, px, py, px * px + py * py])
            np.dot(m.coef, q, out=m.g)
            np.dot(m.g3, self._ray_dirs1, out=m.Z)  # see _MarkingRows
            if m.S:
                ad, ax = m.ad, m.ax
                np.abs(m.denX, out=m.A)
                np.fmax(ax, p.line_min_crossing_sin, out=ax)
                np.divide(m.num, m.den, out=m.T_seg)  # t = num_t / den
                np.less(ax, ad, out=m.ok_seg)  # |X| <= |den|: within the segment; |den| > graze: not grazing
            if m.C:
                nbb, disc = m.nbb, m.disc
                np.multiply(nbb, nbb, out=disc)
                np.greater(disc, m.ccg, out=m.ok_near)  # crosses, and not grazing
                np.copyto(m.ok_far, m.ok_near)
                disc -= m.cc
                np.sqrt(np.abs(disc, out=disc), out=disc)
                np.subtract(nbb, disc, out=m.T_near)
                np.add(nbb, disc, out=m.T_far)
                if m.partial:  # the crossing must lie on the arc
                    s0, s1 = m.s0, m.s1
                    np.multiply(m.T_arc, m.cu0, out=s0)
                    s0 += m.cw0
                    np.multiply(m.T_arc, m.cu1, out=s1)
                    s1 += m.cw1
                    np.minimum(s0, s1, out=s0)
                    np.greater_equal(s0, 0.0, out=m.s_ok)
                    m.ok_arc &= m.s_ok
            ok = m.ok
            ok &= np.greater(m.T, p.line_min_range, out=m.mask)
            idx = m.ok_flat.nonzero()[0]
            if idx.size:
                t = m.T_flat[idx]
                # seen if the floor is visible there (not behind a robot, not in a dead angle),
                # and detected with a probability that falls with distance (thinner lines)
                t_max = tmax[m.ray[idx]]
                if self._line_slope >= 0.0:
                    keep = t < np.fmin(t_max, self._line_detection.take(idx.size))
                else:
                    keep = t < t_max
                    keep &= self._line_detection.take(idx.size) < np.maximum(self._line_b - self._line_slope * t, p.line_detection_prob)
                t = t[keep]
                nk = t.size
        nf = 0
        if p.false_line_points_mean > 0:
            if self._false_cdf:
                nf = bisect.bisect_right(self._false_cdf, self._uniform_floats.take(1)[0])
            else:
                nf = int(self.rng.poisson(p.false_line_points_mean))
        n = nk + nf
        if n == 0:
            return self._empty2
        # noisy polar coordinates (sigma_r grows with d^2); spurious points anywhere in range
        dn, bn = np.empty(n), np.empty(n)
        if nk:
            d = dn[:nk]
            np.multiply(t, t, out=d)
            d *= p.line_range_noise_quad
            d += p.line_range_noise_base
            d *= self._normals.take(nk)
            d += t
            np.add(m.ray_angle[idx[keep]], self._bearing_noise.take(nk), out=bn[:nk])
        if nf:
            f = self._false_points.take(2 * nf)
            dn[nk:] = f[0::2]
            bn[nk:] = f[1::2]
        out = np.empty((2, n))  # x row and y row: returned transposed, as (N, 2)
        x, y = out[0], out[1]
        np.cos(bn, out=x)
        x *= dn
        np.sin(bn, out=y)
        y *= dn
        return _readonly(out.T)


def time_capture(frames: int = 2000, seed: int = 0) -> float:
    """Mean CPU seconds of one `capture` in a typical mid-field situation with 9 other robots."""
    cam = DetectionCamera(np.random.default_rng(seed))
    rng = np.random.default_rng(seed + 1)
    truths = []
    for i in range(64):
        robots = tuple((float(rng.uniform(-8, 8)), float(rng.uniform(-5, 5)), 0.0) for _ in range(9))
        truths.append(CameraTruth(i / 30.0, (float(rng.uniform(-6, 6)), float(rng.uniform(-4, 4)), float(rng.uniform(-3, 3))), (1.0, 0.5, BALL.radius), robots))
    t0 = time.process_time()
    for i in range(frames):
        cam.capture(truths[i % len(truths)])
    return (time.process_time() - t0) / frames


if __name__ == "__main__":
    print(f"DetectionCamera.capture: {time_capture() * 1e3:.3f} ms per frame")
