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
"""

from __future__ import annotations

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


def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


class _Pool:
    """Random numbers drawn in large batches and handed out in slices: at the few dozen numbers a
    frame needs, a numpy call costs far more than the numbers themselves. Every number is used
    once, so the slices are as independent as one-by-one draws (only their order in the
    generator's stream differs). `draw(n)` makes a batch: an array (`take` returns writable
    views, to be modified in place) or a list of Python floats for scalar arithmetic."""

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


class _CellMarkings:
    """The markings that a scan ray from anywhere in one grid cell may reach, prepared so that a
    frame needs only a few numpy calls on (candidates x rays) tables.

    Every per-ray quantity of the intersection formulas is a dot product u_k . v of the ray's
    world direction u_k = R(phi) d_k with a vector v = v0 + px vx + py vy that is affine in the
    robot position p = (px, py); every per-marking quantity independent of the ray is a
    polynomial h in p. Since u_k . v = d_k . (R(phi)^T v), one matrix product with
    q = (c, s, px c, px s, py c, py s, 1, px, py, px^2 + py^2), c = cos(phi), s = sin(phi), gives
    all the rotated vectors g = R(phi)^T v and all the h:

        (g_0x, g_0y, g_1x, ..., h_0, h_1, ...) = `coef` @ q,   Z[n, k] = g_n . d_k.

    Rows n of Z, for the S segments (start a, direction e, w = a - p):
        den = cross(u, e), X = 2 cross(w, u) - den;
    for the C arcs (centre c, radius r): nbb = u . (c - p);
    for partial arcs (directions d0, d1 of their ends from the centre), near and far root:
        cu0 = cross(d0, u), cu1 = cross(u, d1).
    The h: num_t = cross(w, e) of the segments, cc = |p - c|^2 - r^2 of the arcs, and
    cw0 = cross(d0, p - c), cw1 = cross(p - c, d1) of partial arcs (twice).

    A ray crosses segment j at t = num_t / den, where the crossing parameter s = cross(w, u) / den
    along the segment is in [0, 1], i.e. |X| <= |den|, unless it is grazing,
    |den| <= `line_min_crossing_sin` |e|. It crosses arc i at t = nbb -+ sqrt(nbb^2 - cc) unless
    the discriminant is below (`line_min_crossing_sin` r)^2 (grazing); the crossing point lies on
    a partial arc (span at most pi) where cross(d0, q - c) >= 0 and cross(q - c, d1) >= 0, that is
    cw0 + t cu0 >= 0 and cw1 + t cu1 >= 0 (a full circle among partial arcs gets cu = 0, cw = 1).
    Arcs of more than half a turn, but less than a full one, are split in two beforehand.
    """

    __slots__ = ("S", "C", "partial", "NZ", "coef", "seg_graze", "arc_graze", "T", "ray_angle2")

    def __init__(self, segs: np.ndarray, arcs: np.ndarray, min_sin: float, ray_angles: np.ndarray) -> None:
        S, C = len(segs), len(arcs)
        self.S, self.C = S, C
        ax, ay, ex, ey = segs[:, 0], segs[:, 1], segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1]
        cx, cy, r, a0, span = arcs.T if C else (np.zeros(0),) * 5
        self.partial = bool(C) and bool((span < _TWO_PI - 1e-9).any())
        zs, os, zc, oc = np.zeros(S), np.ones(S), np.zeros(C), np.ones(C)
        # v = v0 + px vx + py vy as columns (v0x, v0y, vxx, vxy, vyx, vyy), one row per row of Z
        v = [
            np.stack([ey, -ex, zs, zs, zs, zs], axis=1),  # den = u . (ey, -ex)
            np.stack([-2.0 * ay - ey, 2.0 * ax + ex, zs, -2.0 * os, 2.0 * os, zs], axis=1),  # X
            np.stack([cx, cy, -oc, zc, zc, -oc], axis=1),  # nbb
        ]
        # h as coefficients of (1, px, py, px^2 + py^2), one row per h
        h = [
            np.stack([ax * ey - ay * ex, -ey, ex, zs], axis=1),  # num_t
            np.stack([cx * cx + cy * cy - r * r, -2.0 * cx, -2.0 * cy, oc], axis=1),  # cc
        ]
        if self.partial:
            full = span >= _TWO_PI - 1e-9
            f = np.where(full, 0.0, 1.0)
            d0x, d0y = np.cos(a0) * f, np.sin(a0) * f
            d1x, d1y = np.cos(a0 + span) * f, np.sin(a0 + span) * f
            cu0 = np.stack([-d0y, d0x, zc, zc, zc, zc], axis=1)  # cross(d0, u) = u . (-d0y, d0x)
            cu1 = np.stack([d1y, -d1x, zc, zc, zc, zc], axis=1)  # cross(u, d1) = u . (d1y, -d1x)
            cw0 = np.stack([np.where(full, 1.0, d0y * cx - d0x * cy), -d0y, d0x, zc], axis=1)  # cross(d0, p - c)
            cw1 = np.stack([np.where(full, 1.0, d1x * cy - d1y * cx), d1y, -d1x, zc], axis=1)  # cross(p - c, d1)
            v += [cu0, cu0, cu1, cu1]
            h += [cw0, cw0, cw1, cw1]
        v6, h4 = np.concatenate(v), np.concatenate(h)
        self.NZ = NZ = len(v6)
        # g_n = R^T v_n: g_x = (c, s) . (v0x, v0y) + px (c, s) . (vxx, vxy) + py ..., and
        # g_y = (-s, c) . (v0x, v0y) + ...; in terms of q = (c, s, px c, px s, py c, py s, ...)
        coef = np.zeros((2 * NZ + len(h4), 10))
        coef[0 : 2 * NZ : 2, :6] = v6
        coef[1 : 2 * NZ : 2, :6] = v6[:, [1, 0, 3, 2, 5, 4]] * [1.0, -1.0, 1.0, -1.0, 1.0, -1.0]
        coef[2 * NZ :, 6:] = h4
        self.coef = coef
        self.seg_graze = (min_sin * np.hypot(ex, ey))[:, None]  # |den| must exceed this
        self.arc_graze = ((min_sin * r) ** 2)[:, None]  # the discriminant must exceed this
        K, N = len(ray_angles), S + 2 * C
        self.T = np.empty((N, K))  # distance along ray k to candidate crossing n, NaN: none
        # for each element of T, flat: the ray's bearing, and the bearing - pi/2 (its cos is the sine)
        self.ray_angle2 = np.tile(np.stack([ray_angles, ray_angles - 0.5 * math.pi], axis=1), (N, 1))


class DetectionCamera:
    """Camera driver of the detections sensor model: `capture(truth)` -> `DetectionImage`."""

    def __init__(
        self,
        rng: np.random.Generator,
        params: CameraModelParams | dict = CameraModelParams(),
        field: FieldGeometry = FIELD,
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
        # `line_max_range`. Drawn as a random detection range V per crossing, P(V > t) being just
        # that: with u uniform, V = (b - u) / slope if u < prob, else -inf (never detected).
        slope = (p.line_detection_prob - p.line_far_detection_prob) / (p.line_max_range - p.line_full_range)
        b = p.line_detection_prob + slope * p.line_full_range
        if slope < 0.0:  # more likely farther away: not a detection range, see _line_points
            self._line_detection = _Pool(rng.random, 4096)
        else:
            self._line_detection = _Pool(
                lambda n: np.where(u < p.line_detection_prob, (b - u) / slope if slope > 0.0 else np.inf, -np.inf) if (u := rng.random(n)).size else u,
                4096,
            )
        self._line_slope, self._line_b = slope, b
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
        # radial scan rays, robot frame, evenly spread (half a step off the heading)
        k = p.line_rays
        self._ray_angles = (np.arange(k) + 0.5) * (_TWO_PI / k)
        self._ray_dirs = np.stack([np.cos(self._ray_angles), np.sin(self._ray_angles)], axis=1)  # (K, 2)
        self._ray_dirs_t = np.ascontiguousarray(self._ray_dirs.T)  # (2, K)
        # the markings within reach of a robot standing in each cell of a coarse grid
        self._cell = 0.5
        m = field.border + 1.0
        self._gx0, self._gy0 = -field.half_length - m, -field.half_width - m
        self._gnx = int(math.ceil((field.length + 2 * m) / self._cell))
        self._gny = int(math.ceil((field.width + 2 * m) / self._cell))
        self._near_cache: dict[int, _CellMarkings | None] = {}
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
    @staticmethod
    def _visible(bearing: float, half: float, occluders: list[tuple[float, float, float]], dist: float) -> tuple[float, float]:
        """The part of the bearing interval [bearing - half, bearing + half] not hidden by an
        occluder nearer than `dist`: its angular size, and the offset of its centre of mass
        from `bearing` (0 if nothing is visible)."""
        cover = None
        for b, h, f in occluders:
            if f < dist:
                off = (b - bearing + math.pi) % _TWO_PI - math.pi
                lo = off - h if off - h > -half else -half
                hi = off + h if off + h < half else half
                if lo < hi:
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
        robots = truth.robots
        # scalar random numbers of this frame, from the pool (unused ones are simply dropped)
        un = iter(self._uniform_floats.take(10 + len(robots)))
        zn = iter(self._normal_floats.take(3 + 3 * len(robots)))
        occ = list(self._struts)
        tmax = self._tmax0.copy()  # per scan ray: distance up to which the floor is visible
        K, step = len(tmax), self._ray_step
        sig_b, sig_r0, sig_r2 = p.bearing_noise, p.range_noise_base, p.range_noise_quad

        # --- other robots, nearest first: obstacle blobs, and what they hide
        obstacles: list[tuple[float, float, float]] = []
        rob = []
        reach = self._reach
        for rx, ry, _ in robots:
            dx, dy = rx - px, ry - py
            d = math.hypot(dx, dy)
            if 1e-6 < d <= reach:  # farther ones are neither seen nor hide anything that could be
                rob.append((d, math.atan2(c * dy - s * dx, c * dx + s * dy) % _TWO_PI))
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
                        obstacles.append((dn * math.cos(bn), dn * math.sin(bn), width if width > 0.0 else 0.0))
                occ.append((bearing, half, front))
                # scan rays through the robot end at its near side
                for kk in range(math.ceil((bearing - half) / step - 0.5), math.floor((bearing + half) / step - 0.5) + 1):
                    kk %= K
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
            obstacles.append((rr * math.cos(aa), rr * math.sin(aa), 0.05 + 0.55 * next(un)))

        return DetectionImage(
            capture_time=truth.capture_time,
            balls=_readonly(np.array(balls)) if balls else self._empty3,
            line_points=self._line_points(px, py, c, s, tmax),
            obstacles=_readonly(np.array(obstacles)) if obstacles else self._empty3,
        )

    # ------------------------------------------------------------------------------------------
    def _markings_near(self, px: float, py: float) -> _CellMarkings | None:
        """The markings that a ray of `line_max_range` from anywhere in the grid cell of (px, py)
        may reach (built once per cell, then looked up); None if there are none."""
        ix = min(max(int((px - self._gx0) / self._cell), 0), self._gnx - 1)
        iy = min(max(int((py - self._gy0) / self._cell), 0), self._gny - 1)
        key = ix * self._gny + iy
        try:
            return self._near_cache[key]
        except KeyError:
            pass
        p = self.params
        cx = self._gx0 + (ix + 0.5) * self._cell
        cy = self._gy0 + (iy + 0.5) * self._cell
        reach = p.line_max_range + self._cell  # half a cell diagonal is less than a cell
        g = self._segs
        ex, ey = g[:, 2] - g[:, 0], g[:, 3] - g[:, 1]
        ln2 = ex * ex + ey * ey
        u = np.clip(((cx - g[:, 0]) * ex + (cy - g[:, 1]) * ey) / ln2, 0.0, 1.0)
        dist = np.hypot(g[:, 0] + u * ex - cx, g[:, 1] + u * ey - cy)
        a = self._arcs
        da = np.abs(np.hypot(a[:, 0] - cx, a[:, 1] - cy) - a[:, 2])
        sg, sa = g[dist < reach], a[da < reach]
        hit = _CellMarkings(sg, sa, p.line_min_crossing_sin, self._ray_angles) if len(sg) or len(sa) else None
        self._near_cache[key] = hit
        return hit

    def _line_points(self, px: float, py: float, c: float, s: float, tmax: np.ndarray) -> np.ndarray:
        """Crossings of the radial scan lines with the field markings, robocentric, noisy; ray k
        sees the floor up to `tmax[k]`. The robot stands at (px, py) heading (cos, sin) = (c, s)."""
        p = self.params
        m = self._markings_near(px, py)
        nk = 0
        if m is not None:
            S, C, NZ = m.S, m.C, m.NZ
            gh = np.dot(m.coef, np.array([c, s, px * c, px * s, py * c, py * s, 1.0, px, py, px * px + py * py]))
            Z = np.dot(gh[: 2 * NZ].reshape(NZ, 2), self._ray_dirs_t)  # (NZ, K), see _CellMarkings
            H = gh[2 * NZ :, None]
            T = m.T
            if S:
                den = Z[:S]
                A = np.abs(Z[: 2 * S])
                ad, ax = A[:S], A[S:]
                np.maximum(ax, m.seg_graze, out=ax)  # |X| <= |den|: within the segment; |den| > graze
                np.divide(H[:S], np.where(ax < ad, den, np.nan), out=T[:S])  # t = cross(w, e) / cross(u, e)
            if C:
                nbb = Z[2 * S : 2 * S + C]
                disc = nbb * nbb
                disc -= H[S : S + C]
                root = np.sqrt(np.where(disc > m.arc_graze, disc, np.nan))  # crosses, and not grazing
                np.subtract(nbb, root, out=T[S : S + C])
                np.add(nbb, root, out=T[S + C :])
                if m.partial:  # the crossing must lie on the arc
                    Ta = T[S:]
                    z0, z1 = 2 * S + C, 2 * S + 3 * C
                    h0, h1 = S + C, S + 3 * C
                    s0 = Ta * Z[z0:z1]
                    s0 += H[h0:h1]
                    s1 = Ta * Z[z1:]
                    s1 += H[h1:]
                    np.minimum(s0, s1, out=s0)
                    np.copyto(Ta, np.nan, where=s0 < 0.0)
            ok = T > p.line_min_range
            ok &= T < tmax
            idx = ok.ravel().nonzero()[0]
            if idx.size:
                t = T.ravel()[idx]
                # detection probability falls with distance (thinner lines in the mirror image)
                if self._line_slope >= 0.0:
                    keep = t < self._line_detection.take(idx.size)
                else:
                    keep = self._line_detection.take(idx.size) < np.maximum(self._line_b - self._line_slope * t, p.line_detection_prob)
                t = t[keep]
                nk = t.size
                # noisy polar coordinates: sigma_r grows with d^2; cos(b - pi/2) is sin(b)
                dn = t * t
                dn *= p.line_range_noise_quad
                dn += p.line_range_noise_base
                dn *= self._normals.take(nk)
                dn += t
                bn = m.ray_angle2[idx[keep]]  # (nk, 2)
                bn += self._bearing_noise.take(nk)[:, None]
        nf = int(self.rng.poisson(p.false_line_points_mean)) if p.false_line_points_mean > 0 else 0
        if nk + nf == 0:
            return self._empty2
        out = np.empty((nk + nf, 2))
        if nk:
            xy = out[:nk]
            np.cos(bn, out=xy)
            xy *= dn[:, None]
        if nf:  # spurious points, anywhere in the scan range
            f = self._uniform_floats.take(2 * nf)
            r0, dr = p.line_min_range, p.line_max_range - p.line_min_range
            for i in range(nf):
                rr, aa = r0 + dr * f[2 * i], _TWO_PI * f[2 * i + 1]
                out[nk + i] = (rr * math.cos(aa), rr * math.sin(aa))
        return _readonly(out)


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
