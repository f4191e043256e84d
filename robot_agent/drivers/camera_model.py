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
        segs, arcs = field.lines()
        self._segs = np.array([[g.x0, g.y0, g.x1, g.y1] for g in segs], dtype=float)
        self._arcs = np.array([[c.cx, c.cy, c.r, c.a0, c.a1 - c.a0] for c in arcs], dtype=float)
        # radial scan rays, robot frame, evenly spread (half a step off the heading)
        k = p.line_rays
        self._ray_angles = (np.arange(k) + 0.5) * (_TWO_PI / k)
        self._ray_dirs = np.stack([np.cos(self._ray_angles), np.sin(self._ray_angles)], axis=1)  # (K, 2)
        # the markings within reach of a robot standing in each cell of a coarse grid
        self._cell = 0.5
        m = field.border + 1.0
        self._gx0, self._gy0 = -field.half_length - m, -field.half_width - m
        self._gnx = int(math.ceil((field.length + 2 * m) / self._cell))
        self._gny = int(math.ceil((field.width + 2 * m) / self._cell))
        self._near_cache: dict[int, tuple] = {}
        # rays inside a dead angle never see anything
        self._ray_step = _TWO_PI / k
        self._strut_rays = np.zeros(k, dtype=bool)
        for a_s in p.strut_angles:
            off = np.abs((self._ray_angles - a_s + math.pi) % _TWO_PI - math.pi)
            self._strut_rays |= off <= p.strut_width / 2.0
        self._tmax0 = np.where(self._strut_rays, 0.0, p.line_max_range)
        # occluders: (bearing, half angular width, distance of the near side); struts first
        self._struts = [(a_s % _TWO_PI, p.strut_width / 2.0, 0.0) for a_s in p.strut_angles]
        self._empty2 = _readonly(np.zeros((0, 2)))
        self._empty3 = _readonly(np.zeros((0, 3)))

    # ------------------------------------------------------------------------------------------
    @staticmethod
    def _visible(bearing: float, half: float, occluders: list[tuple[float, float, float]], dist: float) -> list[tuple[float, float]]:
        """Parts of the bearing interval [bearing - half, bearing + half] not hidden by an
        occluder nearer than `dist`, as offsets from `bearing` (sorted, disjoint)."""
        cover = []
        for b, h, f in occluders:
            if f >= dist:
                continue
            off = (b - bearing + math.pi) % _TWO_PI - math.pi
            lo, hi = max(off - h, -half), min(off + h, half)
            if lo < hi:
                cover.append((lo, hi))
        if not cover:
            return [(-half, half)]
        cover.sort()
        pieces = []
        x = -half
        for lo, hi in cover:
            if lo > x:
                pieces.append((x, lo))
            if hi > x:
                x = hi
        if x < half:
            pieces.append((x, half))
        return pieces

    # ------------------------------------------------------------------------------------------
    def capture(self, truth: CameraTruth) -> DetectionImage:
        p = self.params
        rng = self.rng
        px, py, phi = truth.pose
        c, s = math.cos(phi), math.sin(phi)
        # scalar random numbers of this frame, drawn in two batches (cheaper than one by one)
        un = iter(rng.random(10 + len(truth.robots)).tolist())
        zn = iter(rng.standard_normal(3 + 3 * len(truth.robots)).tolist())
        occ = list(self._struts)
        tmax = self._tmax0.copy()  # per scan ray: distance up to which the floor is visible
        K, step = len(tmax), self._ray_step

        # --- other robots, nearest first: obstacle blobs, and what they hide
        obstacles: list[tuple[float, float, float]] = []
        rob = []
        for rx, ry, _ in truth.robots:
            dx, dy = rx - px, ry - py
            d = math.hypot(dx, dy)
            if d > 1e-6:
                rob.append((d, math.atan2(-s * dx + c * dy, c * dx + s * dy) % _TWO_PI))
        rob.sort()
        R = p.robot_radius
        reach = max(p.obstacle_max_range, p.ball_max_range, p.line_max_range) + R
        for d, bearing in rob:
            if d > reach:  # neither seen nor hiding anything that could be seen
                break
            half = math.asin(min(1.0, R / d))
            front = max(d - R, 0.0)
            if front < p.obstacle_max_range:
                pieces = self._visible(bearing, half, occ, front + 1e-9)
                vis = sum(hi - lo for lo, hi in pieces)
                if vis > p.obstacle_min_visible * 2.0 * half and next(un) < p.obstacle_detection_prob:
                    centre = bearing + sum((hi - lo) * (hi + lo) for lo, hi in pieces) / (2.0 * vis)
                    width = vis * d * (1.0 + p.obstacle_width_noise * next(zn))
                    dn = d + (p.range_noise_base + p.range_noise_quad * d * d) * next(zn)
                    bn = centre + p.bearing_noise * next(zn)
                    obstacles.append((dn * math.cos(bn), dn * math.sin(bn), max(width, 0.0)))
            occ.append((bearing, half, front))
            # scan rays through the robot end at its near side
            k0 = math.ceil((bearing - half) / step - 0.5)
            k1 = math.floor((bearing + half) / step - 0.5)
            for kk in range(k0, k1 + 1):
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
        z = max(bz, rb)
        if d > p.ball_min_range and z < h - 0.02:
            d_proj = d * (h - rb) / (h - z)  # monocular projection onto the floor-ball plane
            pdet = p.ball_detection_prob * min(1.0, max(0.0, (p.ball_max_range - d_proj) / (p.ball_max_range - p.ball_full_range)))
            if pdet > 0.0:
                bearing = math.atan2(-s * dx + c * dy, c * dx + s * dy) % _TWO_PI
                half = math.asin(min(1.0, rb / d))
                visible = sum(hi - lo for lo, hi in self._visible(bearing, half, occ, d)) / (2.0 * half)
                if visible >= p.ball_min_visible and next(un) < pdet:
                    dn = d_proj + (p.range_noise_base + p.range_noise_quad * d_proj * d_proj) * next(zn)
                    bn = bearing + p.bearing_noise * next(zn)
                    size = 2.0 * rb * (d_proj / d) * (1.0 + p.ball_size_noise * next(zn))
                    balls.append((dn * math.cos(bn), dn * math.sin(bn), max(size, 0.0)))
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
            balls=_readonly(np.array(balls, dtype=float)) if balls else self._empty3,
            line_points=self._line_points(px, py, phi, tmax),
            obstacles=_readonly(np.array(obstacles, dtype=float)) if obstacles else self._empty3,
        )

    # ------------------------------------------------------------------------------------------
    def _markings_near(self, px: float, py: float) -> tuple:
        """Precomputed arrays of the markings that a ray of `line_max_range` from anywhere in the
        grid cell of (px, py) may reach (built once per cell, then looked up)."""
        ix = min(max(int((px - self._gx0) / self._cell), 0), self._gnx - 1)
        iy = min(max(int((py - self._gy0) / self._cell), 0), self._gny - 1)
        key = ix * self._gny + iy
        hit = self._near_cache.get(key)
        if hit is not None:
            return hit
        p = self.params
        cx = self._gx0 + (ix + 0.5) * self._cell
        cy = self._gy0 + (iy + 0.5) * self._cell
        reach = p.line_max_range + self._cell  # half a cell diagonal is less than a cell
        g = self._segs
        ex, ey = g[:, 2] - g[:, 0], g[:, 3] - g[:, 1]
        ln2 = ex * ex + ey * ey
        u = np.clip(((cx - g[:, 0]) * ex + (cy - g[:, 1]) * ey) / ln2, 0.0, 1.0)
        dist = np.hypot(g[:, 0] + u * ex - cx, g[:, 1] + u * ey - cy)
        sg = g[dist < reach]
        sex, sey = sg[:, 2] - sg[:, 0], sg[:, 3] - sg[:, 1]
        seg = (
            sg[:, 0].copy(), sg[:, 1].copy(),
            np.stack([sey, -sex]),  # (2, S): U @ this = cross(u, e)
            (p.line_min_crossing_sin * np.hypot(sex, sey)) ** 2,
            sex, sey,
        )
        a = self._arcs
        da = np.abs(np.hypot(a[:, 0] - cx, a[:, 1] - cy) - a[:, 2])
        sa = a[da < reach]
        arc = (sa[:, 0].copy(), sa[:, 1].copy(), sa[:, 2].copy(), sa[:, 3].copy(), sa[:, 4].copy(),
               bool((sa[:, 4] >= _TWO_PI - 1e-9).all()))
        hit = (seg if len(sg) else None, arc if len(sa) else None)
        self._near_cache[key] = hit
        return hit

    def _line_points(self, px: float, py: float, phi: float, tmax: np.ndarray) -> np.ndarray:
        """Crossings of the radial scan lines with the field markings, robocentric, noisy; ray k
        sees the floor up to `tmax[k]`."""
        p = self.params
        rng = self.rng
        c, s = math.cos(phi), math.sin(phi)
        U = self._ray_dirs @ np.array([[c, s], [-s, c]])  # (K, 2) world directions of the rays
        tmax = tmax[:, None]
        seg, arc = self._markings_near(px, py)
        t_all: list[np.ndarray] = []
        k_all: list[np.ndarray] = []
        if seg is not None:
            ax, ay, E, min_den2, ex, ey = seg
            wx, wy = ax - px, ay - py  # from the robot to each segment's start
            den = U @ E  # (K, S) cross(u, e)
            num_s = U @ np.stack([-wy, wx])  # cross(w, u)
            with np.errstate(divide="ignore", invalid="ignore"):  # rays exactly parallel to a line
                t = (wx * ey - wy * ex) / den  # p + t u = a + s e  ->  t = cross(w, e) / cross(u, e)
                sp = num_s / den
            ok = (den * den > min_den2) & (sp >= 0.0) & (sp <= 1.0) & (t > p.line_min_range) & (t < tmax)
            ki, _ = np.nonzero(ok)
            t_all.append(t[ok])
            k_all.append(ki)
        if arc is not None:
            cx, cy, r, a0, span, full = arc
            wx, wy = px - cx, py - cy
            bb = U @ np.stack([wx, wy])  # (K, C) u . (p - c)
            disc = bb * bb - (wx * wx + wy * wy - r * r)
            good = disc > (p.line_min_crossing_sin * r) ** 2  # crosses, and not grazing
            root = np.sqrt(np.where(good, disc, 0.0))
            for t in (-bb - root, -bb + root):
                okc = good & (t > p.line_min_range) & (t < tmax)
                if not full:
                    ang = (np.arctan2(wy + t * U[:, 1:], wx + t * U[:, :1]) - a0) % _TWO_PI
                    okc &= ang <= span
                kc, _ = np.nonzero(okc)
                t_all.append(t[okc])
                k_all.append(kc)
        if t_all:
            t = np.concatenate(t_all) if len(t_all) > 1 else t_all[0]
            k = np.concatenate(k_all) if len(k_all) > 1 else k_all[0]
        else:
            t = k = np.zeros(0, dtype=np.intp)
        n = t.size
        u = rng.random(n)
        z = rng.standard_normal((2, n))
        # detection probability falls with distance (thinner lines in the mirror image)
        slope = (p.line_detection_prob - p.line_far_detection_prob) / (p.line_max_range - p.line_full_range)
        keep = u < p.line_detection_prob - slope * np.maximum(t - p.line_full_range, 0.0)
        t, k, z = t[keep], k[keep], z[:, keep]
        dn = t + (p.line_range_noise_base + p.line_range_noise_quad * t * t) * z[0]  # sigma_r grows with d^2
        bn = self._ray_angles[k] + p.line_bearing_noise * z[1]
        nf = int(rng.poisson(p.false_line_points_mean)) if p.false_line_points_mean > 0 else 0
        if nf:
            f = rng.random((2, nf))
            dn = np.concatenate([dn, p.line_min_range + (p.line_max_range - p.line_min_range) * f[0]])
            bn = np.concatenate([bn, _TWO_PI * f[1]])
        if dn.size == 0:
            return self._empty2
        out = np.empty((dn.size, 2))
        out[:, 0] = dn * np.cos(bn)
        out[:, 1] = dn * np.sin(bn)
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
