"""The paper's image pipeline for the omnidirectional camera (4.1): colour classes in HSI space,
adaptive exposure and white balance, white line points along radial scan lines, the ball and the
obstacles, each projected to robocentric ground coordinates through the calibrated mirror model.

Per frame (about 1 ms here):
1. Samples along `rays` radial scan lines, one per image pixel of radius, one per two near the
   robot where the floor's resolution is highest (precomputed flat indices into the image); the
   scan lines skip the dead angles of the mirror mount, and start just after one, so that no
   blob is cut by the seam of the polar grid.
2. Auto white balance and exposure: the mean colour of the samples classified as carpet is
   compared with the carpet's reference colour; per-channel gains follow it smoothly.
3. Colour classes from a lookup table over 32 x 32 x 32 colour cells, computed in HSI space
   for the current gains (rebuilt when the gains have moved by more than a few per cent):
   carpet (green), line (white), ball (orange), obstacle (black), other.
4. Line points: runs of white along a scan line with carpet on both sides, no longer than a
   line of MSL width crossed obliquely at that distance; the point is the run's centre.
5. Ball: connected orange regions on the (scan line x radius) grid. A ball on the floor seen
   at viewing angles beta_near..beta_far from the vertical has its centre at
   beta_c = (beta_near + beta_far) / 2, so D = (height - r) tan(beta_c). Heuristics on shape
   and size (radial and angular extent against what a 22 cm ball at that distance gives), the
   position relative to obstacles (not inside one) and consistency with the last frame remove
   false balls; a ball in the air looks too long radially and is flagged with lower confidence.
6. Obstacles: connected black regions that reach the rim of the mirror (robots are taller than
   the camera and hide everything behind them); the near edge gives the distance, the angular
   extent the width.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from robot_agent.interfaces import BallObservation, CameraImage, GoalObservation, ObstacleObservation, Vision, VisualObservation
from robot_agent.vision.mirror import HEIGHT, WIDTH, MirrorModel, calibrated_mirror
from shared.geometry import BALL, FIELD, ROBOT

GREEN, WHITE, ORANGE, BLACK, BLUE, YELLOW, OTHER = 1, 2, 3, 4, 5, 6, 0
CLASS_NAMES = {GREEN: "carpet", WHITE: "line", ORANGE: "ball", BLACK: "obstacle", BLUE: "blue goal", YELLOW: "yellow goal", OTHER: "other"}


@dataclass(frozen=True)
class OmniVisionParams:
    rays: int = 120
    strut_angles: tuple[float, ...] = (math.radians(60.0), math.radians(180.0), math.radians(300.0))
    strut_margin: float = math.radians(3.5)  # half width of the dead angle, with a margin
    rho_start: float = 4.0  # px beyond the mirror's inner radius where scanning starts
    rho_stop: float = 3.0  # px before its rim
    # radial sampling: every pixel of radius, but every `near_step`-th where the floor is nearer
    # than `near_step_within` m (a line of MSL width is 5 px wide and more there, the ball 25 px)
    near_step: int = 2
    near_step_within: float = 1.4
    # HSI classes (on white-balanced colours, 0..255 intensity, hue in degrees)
    black_max_intensity: float = 60.0
    white_max_saturation: float = 0.22
    white_min_intensity: float = 165.0
    orange_hue: tuple[float, float] = (4.0, 42.0)
    orange_min_saturation: float = 0.55
    orange_min_intensity: float = 55.0
    green_hue: tuple[float, float] = (75.0, 170.0)
    green_min_saturation: float = 0.25
    blue_hue: tuple[float, float] = (190.0, 250.0)
    yellow_hue: tuple[float, float] = (45.0, 70.0)
    goal_min_saturation: float = 0.5
    goal_min_intensity: float = 70.0
    goal_min_samples: int = 12  # samples of a goal colour on the scan lines to report the goal
    # adaptive exposure and white balance
    carpet_reference: tuple[float, float, float] = (40.0, 140.0, 50.0)  # BGR the carpet should have
    gain_smoothing: float = 0.2
    lut_rebuild: float = 0.03  # rebuild the table when a gain moved by more than this share
    gain_limits: tuple[float, float] = (0.5, 2.0)
    # line points
    line_width: float = FIELD.line_width
    line_max_obliquity: float = 3.0  # runs up to this many times the perpendicular width
    line_max_distance: float = 7.0  # m
    line_confirm_samples: int = 4  # a neighbouring scan line's run within this many samples confirms a point
    # ball
    ball_radius: float = BALL.radius
    ball_size_tolerance: tuple[float, float] = (0.35, 2.2)  # radial extent / expected
    ball_angular_tolerance: tuple[float, float] = (0.3, 2.5)  # pixel area / expected
    ball_max_distance: float = 7.0
    speck_within: float = 2.5  # m: orange blobs nearer than this and much shorter than a ball are dropped unrefined
    ball_in_obstacle: float = 0.8  # drop balls closer than this * width / 2 to an obstacle centre
    track_gate: float = 1.0  # m: a ball this close to last frame's is the same ball
    track_memory: float = 0.5  # s
    jump_confidence: float = 0.5
    # obstacles
    obstacle_min_rays: int = 2
    obstacle_rim_margin: int = 4  # samples: a robot's blob reaches the rim within this
    robot_radius: float = ROBOT.radius
    mirror_file: str | None = None  # a calibration file; default: the shipped calibration


_CELL = (np.arange(32) * 8 + 4).astype(np.float64)  # the centres of the colour cells of a channel
_CELL_B, _CELL_G, _CELL_R = (a.ravel() for a in np.meshgrid(_CELL, _CELL, _CELL, indexing="ij"))


def _hue_within(cos_h: np.ndarray, flip: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Whether the HSI hue lies in [lo, hi] degrees, from its cosine: the hue is arccos(cos_h),
    or 360 degrees less that where `flip` (blue above green)."""
    out = np.zeros(cos_h.shape, bool)
    a0, a1 = max(lo, 0.0), min(hi, 180.0)
    if a0 <= a1:
        out |= (cos_h >= math.cos(math.radians(a1))) & (cos_h <= math.cos(math.radians(a0))) & ~flip
    b0, b1 = max(lo, 180.0), min(hi, 360.0)
    if b0 <= b1:  # 360 - arccos in [b0, b1]: arccos in [360 - b1, 360 - b0]
        out |= (cos_h >= math.cos(math.radians(360.0 - b0))) & (cos_h <= math.cos(math.radians(360.0 - b1))) & flip
    return out


class OmniVision(Vision):
    """Vision component "omni": accepts `OmniImage` (the omnidirectional camera driver)."""

    def __init__(self, params: OmniVisionParams | dict | None = None, mirror: MirrorModel | None = None) -> None:
        if isinstance(params, dict):
            params = OmniVisionParams(**params)
        self.params = p = params or OmniVisionParams()
        cv2.setNumThreads(1)  # one process per robot: OpenCV's worker threads would only compete
        self.mirror = m = mirror or (MirrorModel.load(p.mirror_file) if p.mirror_file else calibrated_mirror())
        # scan lines: azimuths outside the dead angles, starting just after the first strut
        step = 2.0 * math.pi / p.rays
        start = min(p.strut_angles) + p.strut_margin + 0.5 * step
        alphas = []
        for k in range(p.rays):
            a = (start + k * step) % (2.0 * math.pi)
            if all(abs((a - s + math.pi) % (2.0 * math.pi) - math.pi) > p.strut_margin for s in p.strut_angles):
                alphas.append(a)
        self.alphas = np.array(alphas)
        # a gap in the azimuths (a strut) separates blobs; consecutive rays are neighbours
        gaps = np.diff(np.unwrap(self.alphas)) > 1.5 * step
        self._gap_after = np.concatenate([gaps, [True]])
        r0, r1 = m.rho_min + p.rho_start, m.rho_max - p.rho_stop
        r_near = min(r1, max(r0, float(m.radius(p.near_step_within))))
        coarse = np.arange(r0, r_near, float(max(1, p.near_step)))
        rho = np.concatenate([coarse, np.arange(coarse[-1] + p.near_step if len(coarse) else r0, r1, 1.0)])
        self.rho = rho
        self._rho_step = np.gradient(rho) if len(rho) > 1 else np.ones(1)  # px per sample
        self.dist = np.asarray(m.distance(rho))
        self.beta = np.arctan2(self.dist, m.height)  # viewing angle from the vertical
        U = np.empty((len(alphas), len(rho)))
        V = np.empty_like(U)
        for k, a in enumerate(alphas):
            U[k], V[k] = m.ray_pixels(a, rho)
        ui = np.clip(np.round(U).astype(np.int64), 0, WIDTH - 1)
        vi = np.clip(np.round(V).astype(np.int64), 0, HEIGHT - 1)
        self._flat = (vi * WIDTH + ui).ravel()
        self._shape = U.shape
        self._cos, self._sin = np.cos(self.alphas), np.sin(self.alphas)
        # the longest run a line crossed obliquely gives, in samples
        mpp = np.array([m.metres_per_pixel(r) for r in rho])
        self._line_max_len = np.maximum(2.0, (p.line_max_obliquity * p.line_width / mpp + 1.0) / self._rho_step)
        self._close_kernel = np.ones((1, 5), np.uint8)  # bridges gaps of up to 3 samples along a scan line
        self._confirm_kernel = np.ones((1, 2 * p.line_confirm_samples + 1), np.uint8)
        self._gain = np.ones(3)
        self._lut_gain = None
        self._lut = None
        self._build_lut()
        self._last_ball: tuple[float, float, float] | None = None
        self.dropped = {"balls": 0, "obstacles": 0, "line_runs": 0}
        self.frames = 0
        self.stereo_hits = 0
        self.last_classes: np.ndarray | None = None
        self._ball_ray: tuple[float, float] | None = None
        from robot_agent.drivers.perspective_camera import PerspectiveModel

        self.perspective_model = PerspectiveModel()  # calibrated once, like the mirror

    # -- colour classes --------------------------------------------------------------------------
    def _build_lut(self) -> None:
        """Class of every 32 x 32 x 32 colour cell (index b >> 3 << 10 | g >> 3 << 5 | r >> 3)
        after the current white balance, from its HSI coordinates.

        Rebuilt whenever the white balance moves by `lut_rebuild` (a robot crossing the sunlit
        patch: every thirty frames or so), so it is made cheaply: the hue's ranges are compared
        as ranges of its cosine (no arc cosine of 32768 cells), the classes chosen in one pass
        in order of precedence. The table is the same as from the hue in degrees."""
        p = self.params
        b, g, r = _CELL_B * self._gain[0], _CELL_G * self._gain[1], _CELL_R * self._gain[2]
        i = r + g
        i += b
        i /= 3.0
        s = np.minimum(r, g)
        np.minimum(s, b, out=s)
        s /= i  # i > 0: every cell's centre is at least 4 and the gains at least gain_limits[0] > 0
        np.subtract(1.0, s, out=s)
        rg, rb = r - g, r - b
        cos_h = rg + rb
        cos_h *= 0.5
        den = rg * rg
        den += rb * (g - b)
        np.sqrt(den, out=den)
        den += 1e-9
        cos_h /= den
        np.clip(cos_h, -1.0, 1.0, out=cos_h)
        flip = b > g  # the hue is 360 degrees less the arc cosine there

        def hue(lo: float, hi: float) -> np.ndarray:
            return _hue_within(cos_h, flip, lo, hi)

        goal = (s >= p.goal_min_saturation) & (i >= p.goal_min_intensity)
        conditions = [  # the first that holds decides
            i <= p.black_max_intensity,
            (s <= p.white_max_saturation) & (i >= p.white_min_intensity),
            goal & hue(*p.yellow_hue),
            goal & hue(*p.blue_hue),
            hue(*p.orange_hue) & (s >= p.orange_min_saturation) & (i >= p.orange_min_intensity),
            hue(*p.green_hue) & (s >= p.green_min_saturation) & (i > p.black_max_intensity),
        ]
        self._lut = np.select(conditions, [BLACK, WHITE, YELLOW, BLUE, ORANGE, GREEN], OTHER).astype(np.uint8)
        self._lut_gain = self._gain.copy()

    def classify(self, samples: np.ndarray) -> np.ndarray:
        """Colour classes of BGR samples (..., 3) uint8 with the current table."""
        q = samples >> 3  # in place of int32 arithmetic: three times faster
        idx = q[..., 0].astype(np.uint16)
        idx <<= 5
        idx |= q[..., 1]
        idx <<= 5
        idx |= q[..., 2]
        return self._lut.take(idx)

    def _adapt(self, samples: np.ndarray, cls: np.ndarray) -> None:
        """Auto white balance and exposure from the carpet's colour (paper 4.1)."""
        p = self.params
        mask = (cls == GREEN).view(np.uint8)
        if cv2.countNonZero(mask) < 700:
            return
        mean = cv2.mean(np.ascontiguousarray(samples), mask=mask)  # every carpet sample, in one pass
        lo, hi = p.gain_limits
        k = p.gain_smoothing
        self._gain = np.array([min(hi, max(lo, (1.0 - k) * g + k * ref / max(m, 1.0))) for g, ref, m in zip(self._gain.tolist(), p.carpet_reference, mean)])
        if max(abs(g / g0 - 1.0) for g, g0 in zip(self._gain.tolist(), self._lut_gain.tolist())) > p.lut_rebuild:
            self._build_lut()

    # -- the pipeline ------------------------------------------------------------------------------
    def process(self, image: CameraImage) -> VisualObservation:
        if not hasattr(image, "sample") or not hasattr(image, "window"):
            raise TypeError(f"OmniVision accepts OmniImage (640 x 480 BGR), not {type(image).__name__}")
        t = image.capture_time
        bgr = image  # pixels are read through sample() and window(): a simulated frame renders only those
        samples = image.sample(self._flat).reshape(*self._shape, 3)
        cls = self.classify(samples)
        self._adapt(samples, cls)
        self.last_classes = cls
        self.frames += 1
        obstacles = self._obstacles(cls)
        self._ball_ray = None
        self._ball_mono_ok = True
        if hasattr(image, "has_perspective"):
            stereo = bool(image.has_perspective)  # without rendering the view
        else:
            stereo = getattr(image, "perspective", None) is not None
        balls = self._balls(bgr, cls, obstacles, t, stereo=stereo)
        in_view = self._ball_ray is not None and abs((self._ball_ray[0] + math.pi) % (2 * math.pi) - math.pi) <= 0.5 * self.perspective_model.aperture + 0.1
        if stereo and balls and in_view:
            b3 = self._stereo(image.perspective, *self._ball_ray)  # rendered only now, when there is a ball it can see
            if b3 is not None:
                self.stereo_hits += 1
                conf = 1.0 if self._ball_mono_ok or b3[2] > 2.0 * self.params.ball_radius else balls[0].confidence
                balls = (BallObservation(b3[0], b3[1], b3[2], conf),)
                self._last_ball = (b3[0], b3[1], t)
            elif not self._ball_mono_ok:
                balls = ()  # neither a ball on the floor nor confirmed by the second camera
        lines = self._line_points(cls)
        return VisualObservation(capture_time=t, balls=balls, line_points=lines, obstacles=tuple(obstacles), goals=self._goals(cls))

    def _goals(self, cls: np.ndarray) -> tuple[GoalObservation, ...]:
        """The coloured goals: the mean azimuth of each goal colour's samples on the scan lines."""
        out = []
        for code, colour in ((BLUE, "blue"), (YELLOW, "yellow")):
            mask = cls == code
            if cv2.countNonZero(mask.view(np.uint8)) >= self.params.goal_min_samples:
                per_ray = np.count_nonzero(mask, axis=1)  # each sample counts with its ray's azimuth
                out.append(GoalObservation(colour, math.atan2(float(per_ray @ self._sin), float(per_ray @ self._cos))))
        return tuple(out)

    def _line_points(self, cls: np.ndarray) -> np.ndarray:
        p = self.params
        white = cls == WHITE
        K, S = white.shape
        pad = np.zeros((K, S + 2), bool)
        pad[:, 1:-1] = white
        # the changes along each scan line: a run's start (first white sample) and its end
        # (first sample after) alternate, since every row begins and ends outside a run
        edges = np.flatnonzero(pad[:, 1:] != pad[:, :-1])
        if not len(edges):
            return np.zeros((0, 2))
        ks, s0 = np.divmod(edges[0::2], S + 1)
        s1 = edges[1::2] - ks * (S + 1)
        green = cls == GREEN
        before = np.maximum(s0 - 1, 0)
        after = np.minimum(s1, S - 1)
        before2 = np.maximum(s0 - 2, 0)
        after2 = np.minimum(s1 + 1, S - 1)
        ok = (s0 > 0) & (s1 < S)
        ok &= green[ks, before] | green[ks, before2]
        ok &= green[ks, after] | green[ks, after2]
        centre = 0.5 * (s0 + s1 - 1)
        ci = np.minimum(centre.astype(np.int64), S - 1)  # (centre >= 0: s1 > s0 >= 0)
        ok &= (s1 - s0) <= self._line_max_len[ci]
        ks, centre, ci = ks[ok], centre[ok], ci[ok]
        # a line crosses neighbouring scan lines at nearly the same radius; the long edge of a
        # white object that runs along a scan line (a post, a line pointing at the robot)
        # flickers between classes and leaves isolated short runs: keep confirmed ones only
        if len(ks):
            grid = np.zeros((K, S), np.uint8)
            grid[ks, ci] = 1
            grid = cv2.dilate(grid, self._confirm_kernel)
            prev_ok = (ks > 0) & ~self._gap_after[np.maximum(ks - 1, 0)]
            next_ok = (ks < K - 1) & ~self._gap_after[ks]
            conf = np.zeros(len(ks), bool)
            conf |= prev_ok & (grid[np.maximum(ks - 1, 0), ci] > 0)
            conf |= next_ok & (grid[np.minimum(ks + 1, K - 1), ci] > 0)
            ks, centre = ks[conf], centre[conf]
        self.dropped["line_runs"] += int(len(ok) - len(ks))
        dist = np.interp(centre, np.arange(S), self.dist)
        near = dist <= p.line_max_distance
        ks, dist = ks[near], dist[near]
        out = np.empty((len(ks), 2))
        np.multiply(dist, self._cos[ks], out=out[:, 0])
        np.multiply(dist, self._sin[ks], out=out[:, 1])
        return out

    def _blobs(self, mask: np.ndarray) -> list[tuple[int, int, int, int, int, float, float]]:
        """Connected regions of a (rays x samples) mask: (k0, k1, s0, s1, area, mean k, mean s)."""
        n, labels, stats, cent = cv2.connectedComponentsWithStats(mask.view(np.uint8), connectivity=8, ltype=cv2.CV_16U)  # 16-bit labels: 3x faster
        if n <= 1:
            return []
        return [(y, y + h - 1, x, x + w - 1, area, cy, cx) for (x, y, w, h, area), (cx, cy) in zip(stats[1:n].tolist(), cent[1:n].tolist())]

    def _alpha_at(self, k: float) -> float:
        k0 = int(math.floor(k))
        k1 = min(k0 + 1, len(self.alphas) - 1)
        f = k - k0
        a0, a1 = self.alphas[k0], self.alphas[k1]
        da = (a1 - a0 + math.pi) % (2.0 * math.pi) - math.pi
        return a0 + f * da

    def _obstacles(self, cls: np.ndarray) -> list[ObstacleObservation]:
        p = self.params
        black = cls == BLACK
        S = black.shape[1]
        out = []
        step = 2.0 * math.pi / p.rays
        for k0, k1, s0, s1, area, km, sm in self._blobs(black):
            if s1 < S - 1 - p.obstacle_rim_margin or k1 - k0 + 1 < p.obstacle_min_rays:
                self.dropped["obstacles"] += 1
                continue
            near = float(self.dist[s0])
            if not math.isfinite(near):
                continue
            width = (k1 - k0 + 1) * step * (near + p.robot_radius)
            d = near + p.robot_radius
            a = self._alpha_at(0.5 * (k0 + k1))
            out.append(ObstacleObservation(d * math.cos(a), d * math.sin(a), width))
        return out

    def _stereo(self, img: np.ndarray, alpha: float, beta: float) -> tuple[float, float, float] | None:
        """The ball's 3D position from the stereo pair (4.1): its blob in the perspective image,
        found on a coarse grid and measured at full resolution, gives a second viewing ray; the
        midpoint of the shortest segment between it and the omni camera's ray is the ball, if
        the rays nearly meet (the epipolar check) in front of both cameras."""
        pm = self.perspective_model
        sub = img[2::4, 2::4]
        mask = (self.classify(sub) == ORANGE).view(np.uint8)
        n, labels, stats, cent = cv2.connectedComponentsWithStats(mask, connectivity=8, ltype=cv2.CV_16U)
        if n <= 1:
            return None
        m = self.mirror
        o1 = np.array([0.0, 0.0, m.height])
        d1 = np.array([math.sin(beta) * math.cos(alpha), math.sin(beta) * math.sin(alpha), -math.cos(beta)])
        best = None
        for j in range(1, n):
            cx, cy = cent[j]
            uc, vc = 4.0 * cx + 2.0, 4.0 * cy + 2.0
            half = int(min(60, 4 * max(stats[j][2], stats[j][3]) + 4))
            u0, u1 = max(0, int(uc) - half), min(img.shape[1], int(uc) + half + 1)
            v0, v1 = max(0, int(vc) - half), min(img.shape[0], int(vc) + half + 1)
            w = (self.classify(img[v0:v1, u0:u1]) == ORANGE)
            vv, uu = np.nonzero(w)
            if len(uu) < 3:
                continue
            o2, d2 = pm.ray(float(uu.mean() + u0), float(vv.mean() + v0))
            # closest points of the two rays o1 + s d1, o2 + t d2
            w0 = o1 - o2
            b = float(d1 @ d2)
            dd, e = float(d1 @ w0), float(d2 @ w0)
            den = 1.0 - b * b
            if den < 1e-6:
                continue
            s1, s2 = (b * e - dd) / den, (e - b * dd) / den
            if s1 <= 0.0 or s2 <= 0.0:
                continue
            p1, p2 = o1 + s1 * d1, o2 + s2 * d2
            gap = float(np.linalg.norm(p1 - p2))
            if gap < 0.25 and (best is None or gap < best[0]):
                mid = 0.5 * (p1 + p2)
                best = (gap, float(mid[0]), float(mid[1]), float(max(mid[2], self.params.ball_radius)))
        return None if best is None else best[1:]

    def _refine(self, bgr, k: float, s0: int, s1: int) -> tuple[float, float, float, int] | None:
        """The ball's blob in the image around a scan-line seed (region growing in a window):
        its radial extent rho_near..rho_far and mean azimuth, from every orange pixel."""
        m = self.mirror
        a = self._alpha_at(k)
        r_mid = 0.5 * (self.rho[s0] + self.rho[s1])
        u, v = m.ray_pixels(a, np.array([r_mid]))
        half = int(min(40, max(5, 0.9 * (self.rho[s1] - self.rho[s0]) + 5)))
        uc, vc = int(round(u[0])), int(round(v[0]))
        u0, u1 = max(0, uc - half), min(WIDTH, uc + half + 1)
        v0, v1 = max(0, vc - half), min(HEIGHT, vc + half + 1)
        win = bgr.window(v0, v1, u0, u1)
        mask = (self.classify(win) == ORANGE).view(np.uint8)
        n, labels = cv2.connectedComponents(mask, connectivity=8, ltype=cv2.CV_16U)
        if n <= 1:
            return None
        lab = labels[min(vc - v0, labels.shape[0] - 1), min(uc - u0, labels.shape[1] - 1)]
        if lab == 0:  # the seed fell on an edge pixel: take the biggest region
            lab = int(np.argmax(np.bincount(labels.ravel())[1:])) + 1
        vv, uu = np.nonzero(labels == lab)
        du, dv = uu + u0 - m.cx, vv + v0 - m.cy
        rho = np.hypot(du, dv)
        # the pixels' mean azimuth: the direction of the mean of their unit vectors, which are
        # (-dv, -du) / rho turned by theta0 (alpha = atan2(-du, -dv) + theta0)
        inv = 1.0 / np.maximum(rho, 1e-9)
        mean = math.atan2(-float(du @ inv), -float(dv @ inv)) + m.theta0
        return float(rho.min()) - 0.5, float(rho.max()) + 0.5, mean, int(len(rho))

    def _floor_ball_angle(self, rho0: float, rho1: float) -> float:
        """The viewing angle (from the vertical) of the centre of a ball on the floor whose image
        spans the radii rho0..rho1 (step 5 of the module docstring)."""
        m = self.mirror
        b0 = math.atan2(float(m.distance(max(rho0, 0.0))), m.height)
        b1 = math.atan2(float(m.distance(min(rho1, m.rho_h - 1.0))), m.height)
        return 0.5 * (b0 + b1)

    def _ball_radial_size(self, bc: float) -> tuple[float, float]:
        """A ball on the floor seen at viewing angle bc: its distance D and the radial extent of
        its image, px (at least 1)."""
        m, rb = self.mirror, self.params.ball_radius
        h = m.height
        D = (h - rb) * math.tan(bc)
        delta = math.asin(min(1.0, rb / math.hypot(D, h - rb)))
        return D, max(1.0, float(m.radius(h * math.tan(min(bc + delta, 1.55)))) - float(m.radius(h * math.tan(max(bc - delta, 0.0)))))

    def _balls(self, bgr, cls: np.ndarray, obstacles: list[ObstacleObservation], t: float, stereo: bool = False) -> tuple[BallObservation, ...]:
        """The ball (at most one). With a stereo pair, candidates that do not look like a ball
        on the floor (a flying ball looks farther and larger) are kept for the stereo check;
        `self._ball_ray` holds the chosen one's viewing ray and `self._ball_mono_ok` whether it
        passed the floor-ball checks."""
        p = self.params
        m = self.mirror
        rb, h = p.ball_radius, m.height
        cands = []
        orange = cv2.morphologyEx((cls == ORANGE).view(np.uint8), cv2.MORPH_CLOSE, self._close_kernel)
        lo, hi = p.ball_size_tolerance
        alo, ahi = p.ball_angular_tolerance
        steps = self._rho_step
        for k0, k1, s0, s1, area, km, sm in self._blobs(orange):
            # a ball nearer than `speck_within` is wider than two scan lines, so one of them
            # crosses it near its middle: there the blob's radial extent on the scan lines is at
            # most a sample short at each end of the ball's. A blob too short even so is a speck,
            # not worth the ball's window (farther away a scan line may just graze the ball)
            r0, r1 = self.rho[s0] - steps[s0], self.rho[s1] + steps[s1]
            D0, exp0 = self._ball_radial_size(self._floor_ball_angle(r0, r1))
            if D0 < p.speck_within and r1 - r0 < lo * exp0:
                self.dropped["balls"] += 1
                continue
            ref = self._refine(bgr, km, s0, s1)
            if ref is None:
                self.dropped["balls"] += 1
                continue
            rho0, rho1, a, npx = ref
            bc = self._floor_ball_angle(rho0, rho1)
            D, exp_rad = self._ball_radial_size(bc)  # where a ball on the floor would be, and its look
            dist_ok = 0.2 < D <= p.ball_max_distance
            if not dist_ok and not (stereo and D > 0.2):
                self.dropped["balls"] += 1
                continue
            got_rad = rho1 - rho0
            exp_px = math.pi / 4.0 * exp_rad * max(1.0, 0.5 * (rho0 + rho1) * 2.0 * math.asin(min(1.0, rb / D)))
            size_ok = lo <= got_rad / exp_rad <= hi
            area_ok = alo <= npx / max(exp_px, 1.0) <= ahi
            if got_rad / exp_rad < lo or (not area_ok and not (stereo and npx / max(exp_px, 1.0) > ahi)):
                self.dropped["balls"] += 1
                continue
            mono_ok = dist_ok and area_ok
            x, y = D * math.cos(a), D * math.sin(a)
            inside = any((x - o.x) ** 2 + (y - o.y) ** 2 < (0.5 * p.ball_in_obstacle * o.width) ** 2 for o in obstacles)
            if inside:
                self.dropped["balls"] += 1
                continue
            score = abs(math.log(max(got_rad, 0.5) / exp_rad)) + 0.5 * abs(math.log(max(npx, 1) / max(exp_px, 1.0)))
            cands.append((score + (0.0 if mono_ok else 5.0), x, y, size_ok and mono_ok, a, bc, mono_ok))
        if not cands:
            return ()
        last = self._last_ball if self._last_ball is not None and t - self._last_ball[2] <= p.track_memory else None
        if last is not None:
            best = min(cands, key=lambda c: (c[1] - last[0]) ** 2 + (c[2] - last[1]) ** 2 + c[0])
            jump = math.hypot(best[1] - last[0], best[2] - last[1])
            conf = 1.0 if jump <= p.track_gate else p.jump_confidence
        else:
            best = min(cands)
            conf = p.jump_confidence
        if not best[3]:
            conf = min(conf, p.jump_confidence)  # radially too long: in the air, or two balls
        self.dropped["balls"] += len(cands) - 1
        self._last_ball = (best[1], best[2], t)
        self._ball_ray = (best[4], best[5])
        self._ball_mono_ok = best[6]
        return (BallObservation(best[1], best[2], None, conf),)
