"""The simulated omnidirectional camera (paper 4.1, Figure 6): renders the 640 x 480 BGR image the
robot's catadioptric camera would capture, from the camera truth the simulator sends. It lives
in the drivers, the only place that sees truth; the vision gets nothing but the image.

What is drawn: green carpet with white lines of MSL width (12.5 cm) and the border area, the
walls beyond; the orange 22 cm ball where a sphere at its height appears through the mirror;
black robots that hide everything behind them (they are taller than the camera); the goals
(grey nets, white posts); the robot's own body and the mirror mount's struts (dead angles);
mixed light (a sunlit patch on the field, baked into the carpet), a brightness and white-balance
drift from frame to frame, and sensor noise.

How it stays cheap (about 1-2 ms a frame here): everything that depends only on the mirror is
precomputed. The field is a top-down texture, once at 1.25 cm and once at 5 cm per texel; each
frame two affine warps cut robot-centred squares out of them (near: +-2.5 m at 1 cm, far:
+-12.5 m at 5 cm) into one buffer, and one `cv2.remap` with fixed maps (pixel -> floor point of
the true mirror, in fixed point) turns the buffer into the omnidirectional image. The robots,
goals and the ball are then filled polygons and ellipses in image space, farthest first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from robot_agent.interfaces import CameraImage
from robot_agent.vision.mirror import HEIGHT, TRUE_MIRROR, WIDTH, MirrorModel
from shared.geometry import BALL, FIELD, ROBOT, FieldGeometry
from shared.simlink import CameraTruth

# colours, BGR
CARPET = (40, 140, 50)
LINE = (235, 235, 235)
WALL = (95, 90, 85)
BALL_BGR = (20, 105, 235)
ROBOT_BGR = (28, 28, 30)
NET = (150, 150, 150)  # a goal whose colour is not known
BLUE_GOAL = (200, 90, 20)
YELLOW_GOAL = (30, 210, 235)
POST = (225, 225, 225)


@dataclass(frozen=True)
class OmniCameraParams:
    mirror: MirrorModel = TRUE_MIRROR
    strut_angles: tuple[float, ...] = (math.radians(60.0), math.radians(180.0), math.radians(300.0))
    strut_width: float = math.radians(4.0)
    noise_sigma: float = 4.0  # grey levels of sensor noise
    brightness_range: tuple[float, float] = (0.7, 1.25)  # global gain drifts within this
    white_balance_range: float = 0.12  # per-channel gains drift within 1 +- this
    drift_per_frame: float = 0.003  # random-walk step of the gains per frame (clouds, lamps)
    sun: tuple[float, float, float, float] = (-3.0, 4.0, 3.5, 0.45)  # sunlit patch: x, y, radius, extra brightness
    texture_res_near: float = 0.02  # m per texel
    texture_res_far: float = 0.0625
    near_half: float = 2.5  # m: the near crop covers +-near_half at near_res
    near_res: float = 0.0125
    far_half: float = 12.5
    far_res: float = 0.0625
    robot_radius: float = ROBOT.radius
    field: FieldGeometry = field(default=FIELD)
    stereo_numbers: tuple[int, ...] = (1,)  # robots that carry the forward perspective camera (the goalkeeper)


class OmniImage(CameraImage):
    """An omnidirectional frame: `bgr` (480, 640, 3) uint8, read-only; on a robot with the stereo
    pair also `perspective`, the perspective camera's frame of the same instant.

    A frame from the simulated camera is rendered when it is looked at: `bgr` renders the whole
    image (once), `sample(indices)` only the pixels asked for, with the same scene, light and
    noise (a vision that reads a few ten thousand pixels along its scan lines does not pay for
    the other quarter million). Frames from real cameras simply carry their pixels."""

    def __init__(self, capture_time: float, bgr: np.ndarray | None = None, perspective: np.ndarray | None = None, *, frame: "_Frame | None" = None) -> None:
        if bgr is None and frame is None:
            raise ValueError("an OmniImage needs its pixels or a frame to render them from")
        self.capture_time = capture_time
        self._bgr = bgr
        self._persp = perspective
        self._frame = frame

    @property
    def bgr(self) -> np.ndarray:
        if self._bgr is None:
            self._bgr = self._frame.full()  # type: ignore[union-attr]
        return self._bgr

    @property
    def has_perspective(self) -> bool:
        """Whether the frame has a perspective view, without rendering it."""
        return self._persp is not None or (self._frame is not None and self._frame.camera.perspective is not None)

    @property
    def perspective(self) -> np.ndarray | None:
        if self._persp is None and self._frame is not None:
            self._persp = self._frame.perspective()
        return self._persp

    def sample(self, flat: np.ndarray) -> np.ndarray:
        """BGR values (N, 3) uint8 of the pixels with flat indices `flat` (v * 640 + u)."""
        if self._bgr is not None or self._frame is None:
            return self.bgr.reshape(-1, 3).take(flat, axis=0)
        return self._frame.sample(flat)

    def window(self, v0: int, v1: int, u0: int, u1: int) -> np.ndarray:
        """The pixels of rows v0..v1-1 and columns u0..u1-1, (v1 - v0, u1 - u0, 3)."""
        if self._bgr is not None or self._frame is None:
            return self.bgr[v0:v1, u0:u1]
        return self._frame.window(v0, v1, u0, u1)


@dataclass
class _Scene:
    pose: tuple[float, float, float]
    gains: tuple[float, float, float]
    items: list  # (kind, geometry, colour), farthest first
    noise: int  # which noise frame
    light: np.ndarray  # the gains as a lookup table (`light_table`)


class _Frame:
    """What a lazily rendered frame needs: the camera, its scene and the truth (for the
    perspective camera)."""

    def __init__(self, camera: "OmniCamera", scene: _Scene, truth: CameraTruth) -> None:
        self.camera, self.scene, self.truth = camera, scene, truth

    def full(self) -> np.ndarray:
        return self.camera._full(self.scene)

    def sample(self, flat: np.ndarray) -> np.ndarray:
        return self.camera._sparse(self.scene, flat)

    def window(self, v0: int, v1: int, u0: int, u1: int) -> np.ndarray:
        return self.camera._window(self.scene, v0, v1, u0, u1)

    def perspective(self):
        cam = self.camera.perspective
        return cam.frame(self.truth, self.scene.gains) if cam is not None else None


def field_texture(fg: FieldGeometry, res: float, sun: tuple[float, float, float, float], extra: float = 2.5) -> tuple[np.ndarray, float, float]:
    """Top-down BGR image of the field (+x right, +y up) at `res` m per texel, with the
    sunlit patch baked in; returns (image, x of column 0's left edge, y of row 0's top edge)."""
    hl, hw = fg.half_length + fg.border + extra, fg.half_width + fg.border + extra
    w, h = int(math.ceil(2 * hl / res)), int(math.ceil(2 * hw / res))
    img = np.empty((h, w, 3), np.uint8)
    img[:] = WALL
    s = 1.0 / res

    def px(x: float, y: float) -> tuple[int, int]:  # fixed point (4 fractional bits)
        return int(round(((x + hl) * s - 0.5) * 16)), int(round(((hw - y) * s - 0.5) * 16))

    b = fg.border
    cv2.rectangle(img, px(-fg.half_length - b, fg.half_width + b), px(fg.half_length + b, -fg.half_width - b), CARPET, -1, cv2.LINE_8, 4)
    lw = max(1, int(round(fg.line_width * s)))
    segs, arcs = fg.lines()
    for sg in segs:
        cv2.line(img, px(sg.x0, sg.y0), px(sg.x1, sg.y1), LINE, lw, cv2.LINE_AA, 4)
    for a in arcs:
        n = max(8, int(abs(a.a1 - a.a0) * a.r / 0.05))
        t = np.linspace(a.a0, a.a1, n)
        pts = np.array([px(a.cx + a.r * math.cos(v), a.cy + a.r * math.sin(v)) for v in t], np.int32)
        cv2.polylines(img, [pts], False, LINE, lw, cv2.LINE_AA, 4)
    # goal floors (inside the nets)
    for sgn in (-1.0, 1.0):
        x0, x1 = sgn * fg.half_length, sgn * (fg.half_length + fg.goal_depth)
        cv2.rectangle(img, px(min(x0, x1), fg.goal_width / 2), px(max(x0, x1), -fg.goal_width / 2), (60, 110, 60), -1, cv2.LINE_8, 4)
    # mixed light: a sunlit patch, warmer and brighter (row by row: small temporaries)
    sx, sy, sr, gain = sun
    xs = ((np.arange(w) + 0.5) * res - hl).astype(np.float32)
    tint = np.array([0.92, 1.0, 1.06], np.float32)  # sunlight is warmer (BGR)
    for r0 in range(0, h, 64):
        r1 = min(h, r0 + 64)
        ys = (hw - (np.arange(r0, r1) + 0.5) * res).astype(np.float32)
        g = np.exp(-((xs[None, :] - sx) ** 2 + (ys[:, None] - sy) ** 2) / np.float32(sr * sr)) * np.float32(gain)
        lit = img[r0:r1].astype(np.float32)
        lit *= 1.0 + g[:, :, None] * tint[None, None, :]
        np.clip(lit, 0, 255, out=lit)
        img[r0:r1] = lit
    return img, -hl, hw


class OmniCamera:
    """Camera component "omni": `capture(truth) -> OmniImage`."""

    def __init__(self, rng: np.random.Generator | None = None, params: OmniCameraParams | dict | None = None, number: int | None = None) -> None:
        if isinstance(params, dict):
            params = OmniCameraParams(**params)
        self.params = p = params or OmniCameraParams()
        cv2.setNumThreads(1)  # one process per robot: OpenCV's worker threads would only compete
        self.rng = rng or np.random.default_rng(0)
        self.mirror = m = p.mirror
        self._tex_near, self._tx0, self._ty0 = _texture(p.field, p.texture_res_near, p.sun)
        self._tex_far, _, _ = _texture(p.field, p.texture_res_far, p.sun)
        nn, nf = int(round(2 * p.near_half / p.near_res)), int(round(2 * p.far_half / p.far_res))
        if nn != nf:
            raise ValueError("the near and far crops must have the same size in texels")
        self._n = nn
        self._buf = np.zeros((2 * nn, nn, 3), np.uint8)
        # fixed maps: omni pixel -> buffer pixel (near crop rows 0..n-1, far crop rows n..2n-1)
        # only the mirror's bounding box is remapped; the rest of the image stays black
        self._u0, self._u1 = max(0, int(m.cx - m.rho_max) - 1), min(WIDTH, int(m.cx + m.rho_max) + 2)
        self._v0, self._v1 = max(0, int(m.cy - m.rho_max) - 1), min(HEIGHT, int(m.cy + m.rho_max) + 2)
        u, v = np.meshgrid(np.arange(self._u0, self._u1, dtype=np.float64), np.arange(self._v0, self._v1, dtype=np.float64))
        rho = np.hypot(u - m.cx, v - m.cy)
        gx, gy = m.ground(u, v)
        inside = (rho >= m.rho_min) & (rho <= m.rho_max)
        d = np.hypot(gx, gy)
        near = inside & (d < p.near_half - 0.1)
        far = inside & ~near
        mapx = np.full(u.shape, -100.0, np.float32)
        mapy = np.full(u.shape, -100.0, np.float32)
        # crop pixel (c, r) <-> robot frame (x, y): x = half - (r + 0.5) res, y = half - (c + 0.5) res
        mapx[near] = (p.near_half - gy[near]) / p.near_res - 0.5
        mapy[near] = (p.near_half - gx[near]) / p.near_res - 0.5
        mapx[far] = (p.far_half - gy[far]) / p.far_res - 0.5
        mapy[far] = (p.far_half - gx[far]) / p.far_res - 0.5 + nn
        self._map1, self._map2 = cv2.convertMaps(mapx, mapy, cv2.CV_16SC2)
        self._struts = [self._sector(a - p.strut_width / 2, a + p.strut_width / 2, m.rho_min - 2, m.rho_max + 3) for a in p.strut_angles]
        self._strut_mask = np.zeros((HEIGHT, WIDTH), np.uint8)
        cv2.fillPoly(self._strut_mask, self._struts, 1, cv2.LINE_8, 4)
        self._strut_mask = self._strut_mask.astype(bool)
        self._pix_cache: dict = {}
        self._pix_all: dict | None = None
        self._win_tables: dict | None = None
        self._label = np.zeros((HEIGHT, WIDTH), np.uint8)  # object labels of a sparse render
        self._label_scene: _Scene | None = None
        self._label_dirty: list[tuple[int, int, int, int]] = []  # rectangles (u, v, w, h) drawn into it
        self._label_colours: list = []
        # sensor noise: a few fixed noise frames, split into what adds and what subtracts
        shape = (self._v1 - self._v0, self._u1 - self._u0, 3)
        self._noise_add = np.empty((4, *shape), np.uint8)
        self._noise_sub = np.empty((4, *shape), np.uint8)
        for k in range(4):  # frame by frame, in single precision: small temporaries
            noise = self.rng.standard_normal(shape, dtype=np.float32) * np.float32(p.noise_sigma)
            self._noise_add[k] = np.clip(noise, 0, 255)
            self._noise_sub[k] = np.clip(-noise, 0, 255)
        self._gain = [1.0, 1.0, 1.0]
        self._lit_gains = None  # the gains the lit textures were made with
        self._frame_gains = (1.0, 1.0, 1.0)  # the light of the last scene
        self._lit_cache: dict[tuple, tuple] = {}  # object colour -> colour under that light
        self._lit_near = self._tex_near
        self._lit_far = self._tex_far
        self._brightness = 1.0
        self._last_gains = (1.0, 1.0, 1.0)
        self.frames = 0
        self.perspective = None
        # the per-pixel tables of the sparse renders, now rather than in the first frame (some 40
        # ms: a robot's first cycle would miss its deadline)
        self._window_tables()
        if number is not None and number in p.stereo_numbers:
            from robot_agent.drivers.perspective_camera import PerspectiveCamera

            self.perspective = PerspectiveCamera(np.random.default_rng(self.rng.integers(1 << 31)), sun=p.sun)

    # ------------------------------------------------------------------------------------------
    def _sector(self, a0: float, a1: float, r0: float, r1: float, n: int = 6) -> np.ndarray:
        """Image polygon (fixed point, 4 bits) of the annular sector between robot-frame
        azimuths a0 < a1 and image radii r0 < r1."""
        m = self.mirror
        t = np.linspace(a0, a1, n)
        pts = []
        for r in (r0, r1):
            img = t - m.theta0
            pu, pv = m.cx - r * np.sin(img), m.cy - r * np.cos(img)
            pts.append(np.stack([pu, pv], axis=1))
        poly = np.concatenate([pts[0], pts[1][::-1]])
        return np.round(poly * 16).astype(np.int32)

    def _crop_matrix(self, px: float, py: float, phi: float, half: float, res: float, tres: float) -> np.ndarray:
        """Affine map from crop pixel (c, r) to texture pixel, for WARP_INVERSE_MAP."""
        c, s = math.cos(phi), math.sin(phi)
        # robot frame: xr = half - (r + .5) res, yr = half - (c + .5) res
        # world: X = px + c xr - s yr, Y = py + s xr + c yr
        # texture: tc = (X - tx0) / tres - .5, tr = (ty0 - Y) / tres - .5
        k = res / tres
        # d X / d col = s res, d X / d row = -c res; d Y / d col = -c res, d Y / d row = -s res
        x_at0 = px + c * (half - 0.5 * res) - s * (half - 0.5 * res)
        y_at0 = py + s * (half - 0.5 * res) + c * (half - 0.5 * res)
        return np.array(
            [
                [s * k, -c * k, (x_at0 - self._tx0) / tres - 0.5],
                [c * k, s * k, (self._ty0 - y_at0) / tres - 0.5],
            ]
        )

    def _drift(self) -> tuple[float, float, float]:
        p = self.params
        step = p.drift_per_frame
        lo, hi = p.brightness_range
        z = self.rng.standard_normal(4).tolist()
        self._brightness = min(hi, max(lo, self._brightness * (1.0 + step * z[0])))
        wb = p.white_balance_range
        self._gain = [min(1.0 + wb, max(1.0 - wb, g * (1.0 + 0.5 * step * n))) for g, n in zip(self._gain, z[1:])]
        b = self._brightness
        return b * self._gain[0], b * self._gain[1], b * self._gain[2]

    def _relight(self, sc: _Scene) -> tuple[np.ndarray, np.ndarray]:
        """The textures under a frame's light, scaled per channel (for whole images; a sparse
        render scales its floor samples instead, which is the same up to rounding and costs
        nothing like a pass over both textures)."""
        if self._lit_gains != sc.gains:
            self._lit_gains = sc.gains
            self._lit_near = cv2.LUT(self._tex_near, sc.light)
            self._lit_far = cv2.LUT(self._tex_far, sc.light)
        return self._lit_near, self._lit_far

    def _lit(self, colour: tuple) -> tuple:
        """An object's colour under this frame's light."""
        got = self._lit_cache.get(colour)
        if got is None:
            g = self._frame_gains
            got = self._lit_cache[colour] = tuple(min(255, int(c * k)) for c, k in zip(colour, g))
        return got

    # ------------------------------------------------------------------------------------------
    def capture(self, truth: CameraTruth) -> OmniImage:
        """The frame of `truth`, rendered when it is looked at (see `OmniImage`)."""
        return OmniImage(truth.capture_time, frame=_Frame(self, self._scene(truth), truth))

    def render(self, truth: CameraTruth, markers: tuple[tuple[float, float], ...] = ()) -> np.ndarray:
        """The whole image of `truth`; `markers`: extra balls lying on the floor at these
        robot-frame places (the calibration scene of `tribots calibrate`)."""
        return self._full(self._scene(truth, markers))

    def _scene(self, truth: CameraTruth, markers: tuple[tuple[float, float], ...] = ()) -> _Scene:
        """This frame's light, noise and objects, in the robot frame, farthest first."""
        p, m = self.params, self.mirror
        px, py, phi = truth.pose
        self._last_gains = gains = self._drift()
        self._frame_gains, self._lit_cache = gains, {}
        c, s = math.cos(phi), math.sin(phi)

        def rel(x: float, y: float) -> tuple[float, float]:
            dx, dy = x - px, y - py
            return c * dx + s * dy, -s * dx + c * dy

        raw: list[tuple[float, str, tuple]] = []
        for rx, ry, _ in truth.robots:
            x, y = rel(rx, ry)
            d = math.hypot(x, y)
            if 0.3 < d < m.max_distance + 1.0:
                raw.append((d, "robot", (x, y)))
        bx, by, bz = truth.ball
        x, y = rel(bx, by)
        if math.hypot(x, y) > 0.05:
            raw.append((math.hypot(x, y), "ball", (x, y, bz)))
        for mx, my in markers:
            raw.append((math.hypot(mx, my), "ball", (mx, my, BALL.radius)))
        fg = p.field
        for sgn in (-1.0, 1.0):
            # the back net and the posts of each goal, as seen from here
            xb = sgn * (fg.half_length + fg.goal_depth)
            gy = fg.goal_width / 2.0 + fg.post_radius
            if (px - xb) * sgn < 0:  # the net faces the field: seen from the front only
                x, y = rel(xb, 0.0)
                if truth.own_goal_blue is None:
                    colour = NET
                else:  # sgn < 0: the own goal
                    colour = BLUE_GOAL if (sgn < 0) == truth.own_goal_blue else YELLOW_GOAL
                raw.append((math.hypot(x, y), "net", (self._net_poly((px, py, phi), sgn), colour)))
            for ay in (gy, -gy):
                x, y = rel(sgn * fg.half_length, ay)
                raw.append((math.hypot(x, y), "post", (x, y)))
        raw.sort(key=lambda it: -it[0])
        cyl = [(g[0], g[1], p.robot_radius if kind == "robot" else fg.post_radius) for _, kind, g in raw if kind in ("robot", "post")]
        polys = iter(self._occluder_polys(cyl))
        items = []
        for _, kind, g in raw:
            if kind == "robot":
                items.append(("cylinder", (g[0], g[1], p.robot_radius, next(polys)), self._lit(ROBOT_BGR)))
            elif kind == "post":
                items.append(("cylinder", (g[0], g[1], fg.post_radius, next(polys)), self._lit(POST)))
            elif kind == "net":
                if g[0] is not None:
                    items.append(("net", (g[0],), self._lit(g[1])))
            else:
                geo = self._ball_geometry(*g)
                if geo is not None:
                    items.append(("ball", geo, (self._lit(BALL_BGR), self._lit((70, 160, 250)))))
        k = self.frames % 4
        self.frames += 1
        return _Scene((px, py, phi), gains, items, k, light_table(gains))

    def _full(self, sc: _Scene) -> np.ndarray:
        p = self.params
        px, py, phi = sc.pose
        n = self._n
        flags = cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP
        buf = self._buf
        lit_near, lit_far = self._relight(sc)
        cv2.warpAffine(lit_near, self._crop_matrix(px, py, phi, p.near_half, p.near_res, p.texture_res_near), (n, n),
                       dst=buf[:n], flags=flags, borderMode=cv2.BORDER_CONSTANT, borderValue=WALL)
        cv2.warpAffine(lit_far, self._crop_matrix(px, py, phi, p.far_half, p.far_res, p.texture_res_far), (n, n),
                       dst=buf[n:], flags=cv2.INTER_NEAREST | cv2.WARP_INVERSE_MAP, borderMode=cv2.BORDER_CONSTANT, borderValue=WALL)
        img = np.zeros((HEIGHT, WIDTH, 3), np.uint8)
        cv2.remap(buf, self._map1, self._map2, cv2.INTER_LINEAR, dst=img[self._v0 : self._v1, self._u0 : self._u1],
                  borderMode=cv2.BORDER_CONSTANT, borderValue=(0, 0, 0))
        batch: list[np.ndarray] = []  # consecutive robots (one colour): one fillPoly
        batch_col = None
        for kind, g, col in sc.items:
            if kind == "cylinder" and g[2] == p.robot_radius:
                poly = g[3]
                if poly is not None:
                    batch.append(poly)
                    batch_col = col
                continue
            if batch:
                cv2.fillPoly(img, batch, batch_col, cv2.LINE_AA, 4)
                batch = []
            if kind == "cylinder":
                poly = g[3]
                if poly is not None:
                    cv2.fillPoly(img, [poly], col, cv2.LINE_AA, 4)
            elif kind == "net":
                cv2.fillPoly(img, [g[0]], col, cv2.LINE_AA, 4)
            else:
                self._ball(img, g, col)
        if batch:
            cv2.fillPoly(img, batch, batch_col, cv2.LINE_AA, 4)
        cv2.fillPoly(img, self._struts, (8, 8, 8), cv2.LINE_8, 4)
        # the sensor's noise
        roi = img[self._v0 : self._v1, self._u0 : self._u1]
        cv2.add(roi, self._noise_add[sc.noise], dst=roi)
        cv2.subtract(roi, self._noise_sub[(sc.noise + 1) % 4], dst=roi)
        img.setflags(write=False)
        return img

    def _occluder_polys(self, cyl: list[tuple[float, float, float]]) -> list[np.ndarray | None]:
        """Image polygons (fixed point, None where nothing shows) of vertical cylinders (x, y,
        radius) taller than the camera: each hides the floor from its near side (seven points
        across its visible width) out to the rim of the mirror. All in one pass of array
        arithmetic."""
        if not cyl:
            return []
        m = self.mirror
        a = np.asarray(cyl, np.float64)
        x, y, r = a[:, 0], a[:, 1], a[:, 2]
        d = np.hypot(x, y)
        ok = d > r + 0.05
        dd = np.where(ok, d, r + 1.0)
        half = np.arcsin(np.minimum(r / dd, 1.0))
        t = half[:, None] * _SEVEN
        st = dd[:, None] * np.sin(t)
        near = dd[:, None] * np.cos(t) - np.sqrt(np.maximum((r * r)[:, None] - st * st, 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            rho = np.where(near > 0.0, m.rho_h * near / (m.a + near), 0.0)
        rmax = m.rho_max
        np.minimum(rho, rmax + 2.0, out=rho)
        ang = (np.arctan2(y, x) - m.theta0)[:, None] + t
        sa, ca = np.sin(ang), np.cos(ang)
        ro = rmax + 4.0
        u = np.concatenate([m.cx - rho * sa, (m.cx - ro * sa)[:, ::-1]], axis=1)
        v = np.concatenate([m.cy - rho * ca, (m.cy - ro * ca)[:, ::-1]], axis=1)
        pts = np.stack([u * 16.0, v * 16.0], axis=2).astype(np.int32)  # truncation, as int()
        with np.errstate(divide="ignore", invalid="ignore"):
            visible = ok & (m.rho_h * (d - r) / (m.a + d - r) < rmax)
        return [pts[i] if visible[i] else None for i in range(len(cyl))]

    def _net_poly(self, pose: tuple[float, float, float], sgn: float) -> np.ndarray | None:
        """Image polygon (fixed point) of the goal's back net at x = sgn (half length + depth),
        |y| <= half the goal width (1 m high, taller than the camera: it hides what is behind
        it), through nine points along it; None if the mirror does not show it."""
        m, fg = self.mirror, self.params.field
        px, py, phi = pose
        c, s = math.cos(phi), math.sin(phi)
        dx = sgn * (fg.half_length + fg.goal_depth) - px
        gw = fg.goal_width / 2.0 + fg.post_radius
        rho_h, a_m, rim, ro = m.rho_h, m.a, m.rho_max + 2.0, m.rho_max + 4.0
        cx, cy, th = m.cx, m.cy, m.theta0
        atan2, hypot, sin, cos = math.atan2, math.hypot, math.sin, math.cos
        inner, outer, seen = [], [], False
        for k in range(9):
            dy = -gw + k * gw / 4.0 - py
            x, y = c * dx + s * dy, -s * dx + c * dy
            d = hypot(x, y)
            rho = rho_h * d / (a_m + d)  # the mirror's radius of a floor point (`MirrorModel.radius`)
            seen |= rho < m.rho_max
            ang = atan2(y, x) - th
            sa, ca = sin(ang), cos(ang)
            r = rho if rho < rim else rim
            inner.append((cx - r * sa, cy - r * ca))
            outer.append((cx - ro * sa, cy - ro * ca))
        if not seen:
            return None
        return np.round(np.array(inner + outer[::-1]) * 16.0).astype(np.int32)

    def _ball_geometry(self, x: float, y: float, zc: float) -> tuple | None:
        """The ball (a sphere of radius r, centre at height zc) through the mirror: its image
        ellipse (centre u, v, half axes radial and tangential, angle of the radial axis in
        degrees) and the highlight's, or None where the mirror does not show it."""
        m = self.mirror
        r = BALL.radius
        dh = math.hypot(x, y)
        h = m.height
        if zc >= h - 0.02:
            return None  # above the viewpoint: the mirror does not see it
        dist3 = math.hypot(dh, h - zc)
        delta = math.asin(min(1.0, r / dist3))
        beta = math.atan2(dh, h - zc)  # from the vertical
        b0, b1 = beta - delta, beta + delta
        if b1 >= math.pi / 2 - 1e-3:
            b1 = math.pi / 2 - 1e-3
        r0 = float(m.radius(h * math.tan(max(b0, 0.0))))
        r1 = float(m.radius(h * math.tan(b1)))
        if r0 >= m.rho_max or r1 <= m.rho_min:
            return None
        rc = 0.5 * (r0 + r1)
        tang = max(0.6, rc * math.asin(min(1.0, r / max(dh, r))))
        az = math.atan2(y, x) - m.theta0
        cu, cv = m.cx - rc * math.sin(az), m.cy - rc * math.cos(az)
        ang = math.degrees(math.atan2(-math.cos(az), -math.sin(az)))  # the radial direction in the image
        a_rad, a_tan = max(0.6, 0.5 * (r1 - r0)), tang
        hl = None
        if a_rad > 1.5 and a_tan > 1.5:  # the lit top: a smaller, brighter spot towards the image centre
            hr = rc - 0.25 * (r1 - r0)
            hl = (m.cx - hr * math.sin(az), m.cy - hr * math.cos(az), a_rad / 3.0, a_tan / 3.0)
        return (cu, cv, a_rad, a_tan, ang, hl)

    def _ball(self, img: np.ndarray, g: tuple, colours: tuple) -> None:
        cu, cv, a_rad, a_tan, ang, hl = g
        f = lambda v: int(round(v * 16))  # noqa: E731 - fixed point, 4 bits
        cv2.ellipse(img, (f(cu), f(cv)), (f(a_rad), f(a_tan)), ang, 0, 360, colours[0], -1, cv2.LINE_AA, 4)
        if hl is not None:
            cv2.ellipse(img, (f(hl[0]), f(hl[1])), (f(hl[2]), f(hl[3])), ang, 0, 360, colours[1], -1, cv2.LINE_AA, 4)

    # -- sparse rendering ------------------------------------------------------------------------
    def _pixel_tables(self, chunk: int = 40000) -> dict:
        """Whole-image tables of the per-pixel constants, built in chunks (the temporaries of
        one chunk are small; a robot process is not to hold a hundred megabytes it no longer
        needs)."""
        m, p = self.mirror, self.params
        n = WIDTH * HEIGHT
        out = {
            "gx": np.empty(n, np.float32), "gy": np.empty(n, np.float32),
            "inside": np.empty(n, bool), "near": np.empty(n, bool), "in_roi": np.empty(n, bool), "roi_flat": np.empty(n, np.int64),
        }
        for i0 in range(0, n, chunk):
            i1 = min(n, i0 + chunk)
            v, u = np.divmod(np.arange(i0, i1), WIDTH)
            uf, vf = u.astype(np.float64), v.astype(np.float64)
            rho = np.hypot(uf - m.cx, vf - m.cy)
            with np.errstate(divide="ignore", invalid="ignore"):
                gx, gy = m.ground(uf, vf)
            inside = (rho >= m.rho_min) & (rho <= m.rho_max)
            in_roi = (u >= self._u0) & (u < self._u1) & (v >= self._v0) & (v < self._v1)
            out["gx"][i0:i1] = np.where(inside, gx, 0.0)
            out["gy"][i0:i1] = np.where(inside, gy, 0.0)
            out["inside"][i0:i1] = inside
            out["near"][i0:i1] = inside & (np.hypot(np.where(inside, gx, 0.0), np.where(inside, gy, 0.0)) < p.near_half - 0.1)
            out["in_roi"][i0:i1] = in_roi
            out["roi_flat"][i0:i1] = np.where(in_roi, (v - self._v0) * (self._u1 - self._u0) + (u - self._u0), 0)
        out["strut"] = self._strut_mask.ravel()
        return out

    def _tables(self) -> dict:
        """The whole-image tables of per-pixel constants (built with the camera)."""
        if self._pix_all is None:
            self._pix_all = self._pixel_tables()
        return self._pix_all

    def _pixels(self, flat: np.ndarray) -> dict:
        """Per-pixel constants of a set of pixels, gathered from the whole-image tables. The last
        few sets are kept (a vision asks for the same scan lines every frame; the ball's windows
        go through `_pixels_rect`)."""
        key = (id(flat), flat.ctypes.data, flat.size)
        got = self._pix_cache.get(key)
        if got is not None and got["flat"] is flat:
            return got
        got = {k: a.take(flat) for k, a in self._tables().items()}
        got["flat"] = flat
        got["noise"] = {}
        if len(self._pix_cache) >= 4:
            self._pix_cache.pop(next(iter(self._pix_cache)))
        self._pix_cache[key] = got
        return got

    def _floor(self, pose: tuple[float, float, float], tex: np.ndarray, res: float, g: np.ndarray) -> np.ndarray:
        """The texture `tex` (res m a texel) at the robot-frame floor points `g` (float32, 2
        channels) of a robot at `pose`: bilinear in the near texture, the nearest texel in the far
        one (as the whole render's far crop)."""
        px, py, phi = pose
        c, s = math.cos(phi), math.sin(phi)
        M = np.array([[c / res, -s / res, (px - self._tx0) / res - 0.5], [-s / res, -c / res, (self._ty0 - py) / res - 0.5]], np.float32)
        return _remap_at(tex, cv2.transform(g, M), nearest=tex is self._tex_far)

    def _window(self, sc: _Scene, v0: int, v1: int, u0: int, u1: int) -> np.ndarray:
        """`_full(sc)[v0:v1, u0:u1]`, rendered as `_sparse` renders its pixels but on the
        rectangle as a whole: the floor coordinates sliced from the whole-image tables, the
        texture(s) looked up over the window (it is small: a ball's surroundings), then the
        objects, the struts and the dark outside copied in under masks, and the noise."""
        v0, v1, u0, u1 = max(0, v0), min(HEIGHT, v1), max(0, u0), min(WIDTH, u1)
        W = self._window_tables()
        r = (slice(v0, v1), slice(u0, u1))
        p = self.params
        g = W["g"][r]
        near = W["near"][r]
        n_near = cv2.countNonZero(near)
        out = None
        for tex, res, use in ((self._tex_far, p.texture_res_far, n_near < near.size), (self._tex_near, p.texture_res_near, n_near > 0)):
            if use:
                floor = self._floor(sc.pose, tex, res, g)
                out = floor if out is None else cv2.copyTo(floor, near, out)  # the near texture where it is used
        cv2.LUT(out, sc.light, dst=out)
        label, colours = self._labels(sc)
        if len(colours) > 1:
            lab = label[r]
            if cv2.countNonZero(lab):
                table = np.zeros((256, 1, 3), np.uint8)
                table[: len(colours), 0] = colours
                cv2.copyTo(cv2.LUT(cv2.merge((lab, lab, lab)), table), lab, out)
        for mask, grey in ((W["strut"][r], _STRUT_AND_DARK[0, 0]), (W["outside"][r], _STRUT_AND_DARK[1, 0])):
            if cv2.countNonZero(mask):
                fill = np.empty_like(out)
                fill.fill(grey)  # both are grey: one value for all three channels
                cv2.copyTo(fill, mask, out)
        # the noise, inside the mirror's bounding box (the full render adds it there only)
        a0, a1, b0, b1 = max(v0, self._v0), min(v1, self._v1), max(u0, self._u0), min(u1, self._u1)
        if a0 < a1 and b0 < b1:
            o = out[a0 - v0 : a1 - v0, b0 - u0 : b1 - u0]
            rr = (slice(a0 - self._v0, a1 - self._v0), slice(b0 - self._u0, b1 - self._u0))
            cv2.add(o, self._noise_add[sc.noise][rr], dst=o)
            cv2.subtract(o, self._noise_sub[(sc.noise + 1) % 4][rr], dst=o)
        return out

    def _window_tables(self) -> dict:
        """The whole-image tables as images for `_window`: the floor points as one (H, W, 2)
        map, and 8-bit masks (near floor, strut, outside the mirror); built with the camera."""
        W = self._win_tables
        if W is None:
            T = self._tables()
            inside = T["inside"].reshape(HEIGHT, WIDTH)
            W = self._win_tables = {
                "g": np.stack([T["gx"], T["gy"]], axis=1).reshape(HEIGHT, WIDTH, 2),
                "near": (T["near"].reshape(HEIGHT, WIDTH) & ~self._strut_mask).view(np.uint8),
                "strut": (self._strut_mask & inside).view(np.uint8),
                "outside": (~inside).view(np.uint8),
            }
        return W

    def _noise_at(self, P: dict, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Noise frame k (what adds, what subtracts) at the pixels of P, made on first use."""
        got = P["noise"].get(k)
        if got is None:
            rf, roi = P["roi_flat"], P["in_roi"][:, None]
            got = P["noise"][k] = (
                np.where(roi, self._noise_add[k].reshape(-1, 3).take(rf, axis=0), 0).astype(np.uint8).reshape(-1, 1, 3),
                np.where(roi, self._noise_sub[(k + 1) % 4].reshape(-1, 3).take(rf, axis=0), 0).astype(np.uint8).reshape(-1, 1, 3),
            )
        return got

    def _labels(self, sc: _Scene) -> tuple[np.ndarray, list]:
        """The scene's objects as a label image (0: floor) and the colour of each label; drawn
        once per scene (the scan lines and the ball's window of a frame share it)."""
        if self._label_scene is sc:
            return self._label, self._label_colours
        label = self._label
        for u0, v0, w, h in self._label_dirty:  # clear what the last scene drew, not the image
            label[v0 : v0 + h, u0 : u0 + w] = 0
        dirty = self._label_dirty = []
        colours = [(0, 0, 0)]
        batch: list[np.ndarray] = []  # consecutive polygons of one colour share one label: one fillPoly

        def flush() -> None:
            if batch:
                cv2.fillPoly(label, batch, len(colours) - 1, cv2.LINE_8, 4)
                batch.clear()

        for kind, g, col in sc.items:
            if kind == "cylinder" or kind == "net":
                poly = g[3] if kind == "cylinder" else g[0]
                if poly is None:
                    continue
                if not batch or colours[-1] != col:
                    flush()
                    if len(colours) > 255:
                        break
                    colours.append(col)
                batch.append(poly)
                u0, v0, w, h = cv2.boundingRect(poly)  # fixed point: 16ths of a pixel
                dirty.append((max(0, (u0 >> 4) - 1), max(0, (v0 >> 4) - 1), (w >> 4) + 3, (h >> 4) + 3))
            else:
                flush()
                code = len(colours)
                if code > 254:
                    break
                cu, cv, a_rad, a_tan, ang, hl = g
                f = lambda v: int(round(v * 16))  # noqa: E731
                cv2.ellipse(label, (f(cu), f(cv)), (f(a_rad), f(a_tan)), ang, 0, 360, code, -1, cv2.LINE_8, 4)
                r = int(max(a_rad, a_tan)) + 2
                dirty.append((max(0, int(cu) - r), max(0, int(cv) - r), 2 * r + 1, 2 * r + 1))
                colours.append(col[0])
                if hl is not None:
                    cv2.ellipse(label, (f(hl[0]), f(hl[1])), (f(hl[2]), f(hl[3])), ang, 0, 360, code + 1, -1, cv2.LINE_8, 4)
                    colours.append(col[1])
        flush()
        self._label_scene, self._label_colours = sc, colours
        return label, colours

    def _sparse(self, sc: _Scene, flat: np.ndarray, P: dict | None = None) -> np.ndarray:
        """`_full(sc)` at the pixels `flat` only: the floor by bilinear look-ups straight from the
        lit textures (`cv2.remap` over the list of pixels), the objects' shapes filled into a label
        image (without anti-aliasing), the same noise.

        Every pixel's colour is gathered in one `take` from a table of this frame's colours: the
        floor samples, the strut's and the background's, the objects'. The table's rows are
        four bytes (BGR and a pad), so that the gather moves 32-bit words: numpy gathers rows of
        three bytes three times slower than that and the two conversions together."""
        if P is None:
            P = self._pixels(flat)
        if "base" not in P:
            self._gather_plan(P)
        p = self.params
        tab = P["table"]
        for name, tex, res in (("near", self._tex_near, p.texture_res_near), ("far", self._tex_far, p.texture_res_far)):
            g = P[name + "_g"]
            if g is not None:
                floor = self._floor(sc.pose, tex, res, g)
                cv2.LUT(floor, sc.light, dst=floor)  # this frame's light (a LUT: cv2.multiply by a scalar is three times slower)
                at = P[name + "_at"]
                cv2.cvtColor(floor, cv2.COLOR_BGR2BGRA, dst=tab[at : at + floor.shape[0] * floor.shape[1]].reshape(floor.shape[0], floor.shape[1], 4))
        # objects: the same polygons and ellipses as the whole render, filled into a label image
        # (cheap in C, only their area is touched) and read at the pixels
        label, colours = self._labels(sc)
        idx = P["base"]
        if len(colours) > 1:
            lab = label.ravel().take(flat)
            lab *= P["free"]  # struts and what lies outside the mirror cover the objects
            if lab.any():
                at = P["objects_at"]
                tab[at : at + len(colours), :3] = colours
                idx = np.where(lab != 0, lab.astype(np.int32) + np.int32(at), idx)
        words = tab.view(np.uint32).ravel().take(idx)
        out = cv2.cvtColor(words.view(np.uint8).reshape(1, -1, 4), cv2.COLOR_BGRA2BGR).reshape(-1, 3)
        add, sub = self._noise_at(P, sc.noise)
        o = out.reshape(-1, 1, 3)
        cv2.add(o, add, dst=o)
        cv2.subtract(o, sub, dst=o)
        return out

    def _gather_plan(self, P: dict) -> None:
        """Where each pixel of P takes its colour from in `_sparse`'s table: the near or the far
        floor samples (remap maps built here), the strut row, the dark row; and which pixels
        objects may cover."""
        inside, strut, near = P["inside"], P["strut"], P["near"]
        base = np.empty(P["flat"].size, np.int32)
        at = 0
        for name, sel in (("near", np.nonzero(near & ~strut)[0]), ("far", np.nonzero(inside & ~near & ~strut)[0])):
            if sel.size:
                g = _remap_points(np.stack([P["gx"][sel], P["gy"][sel]], axis=1).astype(np.float32))
                base[sel] = at + np.arange(sel.size, dtype=np.int32)
                P[name + "_at"] = at
                at += g.shape[0] * g.shape[1]
                P[name + "_g"] = g
            else:
                P[name + "_g"] = None
        base[inside & strut] = at
        base[~inside] = at + 1
        P["base"] = base
        P["objects_at"] = at + 2
        P["table"] = np.zeros((at + 2 + 256, 4), np.uint8)  # see `_sparse`; the strut's and the dark rows stay
        P["table"][at : at + 2, :3] = _STRUT_AND_DARK
        P["free"] = (inside & ~strut).astype(np.uint8)

_TEXTURES: dict = {}
def _remap_points(pts: np.ndarray, width: int = 4096) -> np.ndarray:
    """Points (N, 2) float32 laid out as the map of a `cv2.remap`: rows of `width` points
    (padded with the last point), never a column of N rows: remap works row by row, and a
    one-pixel-wide map costs it three times as much."""
    n = len(pts)
    if n <= width:
        return pts.reshape(1, n, 2)
    rows = -(-n // width)
    out = np.empty((rows * width, 2), np.float32)
    out[:n] = pts
    out[n:] = pts[-1]
    return out.reshape(rows, width, 2)


def _remap_at(tex: np.ndarray, coords: np.ndarray, nearest: bool = False) -> np.ndarray:
    """Look-ups of `tex` at the texel coordinates `coords` (float32, 2 channels): bilinear
    through fixed-point maps, which `cv2.remap` walks twice as fast as float ones (the same
    1/32 texel interpolation steps), or the nearest texel."""
    if nearest:
        return cv2.remap(tex, coords, None, cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT, borderValue=WALL)
    m1, m2 = cv2.convertMaps(coords, None, cv2.CV_16SC2)
    return cv2.remap(tex, m1, m2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=WALL)


_RAMP = np.repeat(np.arange(256, dtype=np.uint8).reshape(256, 1, 1), 3, axis=2)


def light_table(gains: tuple[float, float, float]) -> np.ndarray:
    """The lookup table (256, 1, 3) of a light's per-channel gains (BGR), rounded and
    saturated, for `cv2.LUT`."""
    return cv2.multiply(_RAMP, (gains[0], gains[1], gains[2], 0.0))


_STRUT_AND_DARK = np.array([[8, 8, 8], [0, 0, 0]], np.uint8)  # the rows of `_sparse`'s table after the floor
_SEVEN = np.linspace(-1.0, 1.0, 7)[None, :]  # the sample angles of an occluder's near side, / half


def _texture(fg: FieldGeometry, res: float, sun: tuple) -> tuple[np.ndarray, float, float]:
    key = (fg, res, sun)
    if key not in _TEXTURES:
        _TEXTURES[key] = field_texture(fg, res, sun)
    return _TEXTURES[key]
