"""The goalkeeper's second camera (paper 4.1, Figure 5): a perspective camera looking forward
(80 degree aperture), mounted in front of and below the omnidirectional camera's viewpoint, so
that the two form a stereo pair; its angular resolution is three times the omni camera's at a
few metres. Rendered from the same camera truth: the floor by one perspective warp of the field
texture, then robots (dark boxes), the goals' posts and the ball (a disc of its projected size),
farthest first; light drift and noise like the omni camera.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from robot_agent.drivers.omni_camera import BALL_BGR, POST, ROBOT_BGR, WALL, _remap_points, _texture
from shared.geometry import BALL, FIELD, ROBOT
from shared.simlink import CameraTruth

P_WIDTH, P_HEIGHT = 640, 480


@dataclass(frozen=True)
class PerspectiveModel:
    """Pinhole camera in the robot frame: centre (x, y, z), looking along +x pitched down."""

    x: float = 0.20
    y: float = 0.0
    z: float = 0.45
    pitch: float = math.radians(10.0)  # down from the horizontal
    aperture: float = math.radians(80.0)  # horizontal
    width: int = P_WIDTH
    height: int = P_HEIGHT

    @property
    def f(self) -> float:
        return (self.width / 2.0) / math.tan(self.aperture / 2.0)

    def axes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Forward, right and down unit vectors of the camera, robot frame."""
        cp, sp = math.cos(self.pitch), math.sin(self.pitch)
        fwd = np.array([cp, 0.0, -sp])
        right = np.array([0.0, -1.0, 0.0])
        down = np.cross(fwd, right)
        return fwd, right, down

    def project(self, x: float, y: float, z: float) -> tuple[float, float, float]:
        """Image (u, v) and depth of a robot-frame point (depth <= 0: behind the camera)."""
        fwd, right, down = self.axes()
        d = np.array([x - self.x, y - self.y, z - self.z])
        depth = float(d @ fwd)
        if depth <= 1e-6:
            return math.nan, math.nan, depth
        f = self.f
        return self.width / 2.0 + f * float(d @ right) / depth, self.height / 2.0 + f * float(d @ down) / depth, depth

    def ray(self, u: float, v: float) -> tuple[np.ndarray, np.ndarray]:
        """Origin and unit direction (robot frame) of the viewing ray through pixel (u, v)."""
        fwd, right, down = self.axes()
        f = self.f
        d = fwd + right * ((u - self.width / 2.0) / f) + down * ((v - self.height / 2.0) / f)
        return np.array([self.x, self.y, self.z]), d / np.linalg.norm(d)


class PerspectiveCamera:
    def __init__(self, rng: np.random.Generator, model: PerspectiveModel | None = None, sun: tuple = (-3.0, 4.0, 3.5, 0.45)) -> None:
        self.model = model or PerspectiveModel()
        self.rng = rng
        self._tex, self._tx0, self._ty0 = _texture(FIELD, 0.0125, sun)
        self._res = 0.0125
        noise = rng.normal(0.0, 4.0, (2, P_HEIGHT, P_WIDTH, 3)).astype(np.float32)
        self._noise_add = np.clip(noise[0], 0, 255).astype(np.uint8)
        self._noise_sub = np.clip(-noise[1], 0, 255).astype(np.uint8)
        self._ramp = np.arange(256, dtype=np.float64)

    def _floor_homography(self, px: float, py: float, phi: float) -> np.ndarray:
        """3 x 3 map from texture pixels to image pixels for the floor plane z = 0."""
        m = self.model
        fwd, right, down = m.axes()
        f = m.f
        K = np.array([[f, 0.0, m.width / 2.0], [0.0, f, m.height / 2.0], [0.0, 0.0, 1.0]])
        Rc = np.stack([right, down, fwd])  # robot frame -> camera (x right, y down, z forward)
        c, s = math.cos(phi), math.sin(phi)
        # texture pixel (tc, tr, 1) -> world (X, Y, 1) -> robot frame (x, y, 0, 1) -> camera
        T = np.array([[self._res, 0.0, self._tx0 + 0.5 * self._res], [0.0, -self._res, self._ty0 - 0.5 * self._res], [0.0, 0.0, 1.0]])
        W2R = np.array([[c, s, -(c * px + s * py)], [-s, c, (s * px - c * py)], [0.0, 0.0, 1.0]])
        cam = np.array([m.x, m.y, m.z])
        # robot-frame floor point (x, y, 0): camera coords = Rc ((x, y, 0) - cam)
        P = np.column_stack([Rc[:, 0], Rc[:, 1], -Rc @ cam])  # (x, y, 1) -> camera xyz
        return K @ P @ W2R @ T

    def render(self, truth: CameraTruth, gains: tuple[float, float, float] = (1.0, 1.0, 1.0)) -> np.ndarray:
        m = self.model
        px, py, phi = truth.pose
        H = self._floor_homography(px, py, phi)
        img = cv2.warpPerspective(self._tex, H, (m.width, m.height), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=WALL)
        # above the horizon: the hall
        horizon = m.height / 2.0 - m.f * math.tan(m.pitch)
        if horizon > 0:
            img[: int(min(m.height, horizon)) + 1] = (80, 75, 72)
        for kind, g, col in self._objects(truth):
            if kind == "box":
                self._box(img, *g, col)
                continue
            u, v, depth = m.project(*g)
            if depth > 0.05 and math.isfinite(u):
                r = m.f * BALL.radius / depth
                if -r < u < m.width + r and -r < v < m.height + r:
                    cv2.circle(img, (int(round(u * 16)), int(round(v * 16))), max(1, int(round(r * 16))), col, -1, cv2.LINE_AA, 4)
        lut = np.clip(self._ramp[:, None] * np.asarray(gains)[None, :], 0, 255).astype(np.uint8)
        cv2.LUT(img, lut.reshape(256, 1, 3), dst=img)
        cv2.add(img, self._noise_add, dst=img)
        cv2.subtract(img, self._noise_sub, dst=img)
        img.setflags(write=False)
        return img

    def _box(self, img: np.ndarray, x: float, y: float, radius: float, top: float, colour: tuple) -> None:
        pts = self._box_poly(x, y, radius, top)
        if pts is not None:
            cv2.fillPoly(img, [pts], colour, cv2.LINE_AA, 4)

    def _box_poly(self, x: float, y: float, radius: float, top: float) -> np.ndarray | None:
        """A vertical cylinder as the quadrilateral of its silhouette (left and right edges),
        fixed point (4 bits), or None when it is not in view."""
        m = self.model
        d = math.hypot(x, y)
        if d < radius + 0.05:
            return None
        # the silhouette edges as seen from the camera: perpendicular to the line of sight
        nx, ny = -y / d * radius, x / d * radius
        pts = []
        for (ex, ey), z in (((x + nx, y + ny), 0.0), ((x - nx, y - ny), 0.0), ((x - nx, y - ny), top), ((x + nx, y + ny), top)):
            u, v, depth = m.project(ex - 0.6 * radius * x / d, ey - 0.6 * radius * y / d, z)
            if depth <= 0.05 or not math.isfinite(u):
                return None
            pts.append((int(round(u * 16)), int(round(v * 16))))
        if all(p[0] < 0 for p in pts) or all(p[0] > m.width * 16 for p in pts):
            return None
        return np.array(pts, np.int32)

    # -- rendering where it is looked at ---------------------------------------------------------
    def frame(self, truth: CameraTruth, gains: tuple[float, float, float] = (1.0, 1.0, 1.0)) -> "PerspectiveFrame":
        """The view of `truth`, rendered when and where it is read (see `PerspectiveFrame`)."""
        return PerspectiveFrame(self, truth, gains)

    def _objects(self, truth: CameraTruth) -> list[tuple[str, tuple, tuple]]:
        """Robots, posts and the ball in the robot frame, farthest first."""
        px, py, phi = truth.pose
        c, s = math.cos(phi), math.sin(phi)

        def rel(x: float, y: float) -> tuple[float, float]:
            dx, dy = x - px, y - py
            return c * dx + s * dy, -s * dx + c * dy

        items = []
        for rx, ry, _ in truth.robots:
            x, y = rel(rx, ry)
            items.append((math.hypot(x, y), "box", (x, y, ROBOT.radius, ROBOT.height), ROBOT_BGR))
        for gx, gy in FIELD.posts():
            x, y = rel(gx, gy)
            items.append((math.hypot(x, y), "box", (x, y, FIELD.post_radius, FIELD.goal_height), POST))
        bx, by, bz = truth.ball
        x, y = rel(bx, by)
        items.append((math.hypot(x, y), "ball", (x, y, bz), BALL_BGR))
        items.sort(key=lambda it: -it[0])
        return [(k, g, col) for _, k, g, col in items]

    def _labels(self, truth: CameraTruth) -> tuple[np.ndarray, np.ndarray]:
        """The objects as a label image (0: floor or hall) and the colour of each label."""
        m = self.model
        label = np.zeros((m.height, m.width), np.uint8)
        colours = [(0, 0, 0)]
        for kind, g, col in self._objects(truth):
            code = len(colours)
            if code > 255:
                break
            if kind == "box":
                pts = self._box_poly(*g)
                if pts is None:
                    continue
                cv2.fillPoly(label, [pts], code, cv2.LINE_8, 4)
            else:
                u, v, depth = m.project(*g)
                if not (depth > 0.05 and math.isfinite(u)):
                    continue
                r = m.f * BALL.radius / depth
                cv2.circle(label, (int(round(u * 16)), int(round(v * 16))), max(1, int(round(r * 16))), code, -1, cv2.LINE_8, 4)
            colours.append(col)
        return label, np.asarray(colours, np.uint8)

    def _sparse(self, truth: CameraTruth, gains: tuple[float, float, float], vv: np.ndarray, uu: np.ndarray, labels) -> np.ndarray:
        """`render(truth, gains)` at pixels (vv, uu) only, (N, 3) uint8."""
        m = self.model
        px, py, phi = truth.pose
        Hinv = np.linalg.inv(self._floor_homography(px, py, phi))
        pts = _remap_points(np.stack([uu, vv], axis=1).astype(np.float32))
        tex = cv2.perspectiveTransform(pts, Hinv)
        out = cv2.remap(self._tex, tex, None, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=WALL).reshape(-1, 3)[: len(uu)]
        horizon = m.height / 2.0 - m.f * math.tan(m.pitch)
        if horizon > 0:
            out[vv <= int(min(m.height, horizon))] = (80, 75, 72)
        label, colours = labels
        lab = label[vv, uu]
        hit = np.nonzero(lab)[0]
        if hit.size:
            out[hit] = colours[lab[hit]]
        lut = np.clip(self._ramp[:, None] * np.asarray(gains)[None, :], 0, 255).astype(np.uint8)
        o = out.reshape(-1, 1, 3)
        cv2.LUT(o, lut.reshape(256, 1, 3), dst=o)
        cv2.add(o, self._noise_add[vv, uu].reshape(-1, 1, 3), dst=o)
        cv2.subtract(o, self._noise_sub[vv, uu].reshape(-1, 1, 3), dst=o)
        return out


class PerspectiveFrame:
    """A perspective view rendered where it is read: indexing with two slices (`frame[2::4,
    2::4]`, `frame[v0:v1, u0:u1]`) renders just those pixels, `np.asarray(frame)` the whole
    image; the same scene, light and noise either way (objects without anti-aliasing)."""

    def __init__(self, camera: PerspectiveCamera, truth: CameraTruth, gains: tuple[float, float, float]) -> None:
        self.camera, self.truth, self.gains = camera, truth, gains
        m = camera.model
        self.shape = (m.height, m.width, 3)
        self._labels = None
        self._full: np.ndarray | None = None

    def __getitem__(self, key) -> np.ndarray:
        if self._full is not None:
            return self._full[key]
        if not (isinstance(key, tuple) and len(key) == 2 and all(isinstance(k, slice) for k in key)):
            return np.asarray(self)[key]
        rows = np.arange(self.shape[0])[key[0]]
        cols = np.arange(self.shape[1])[key[1]]
        vv, uu = np.meshgrid(rows, cols, indexing="ij")
        if self._labels is None:
            self._labels = self.camera._labels(self.truth)
        out = self.camera._sparse(self.truth, self.gains, vv.ravel(), uu.ravel(), self._labels)
        return out.reshape(len(rows), len(cols), 3)

    def __array__(self, dtype=None, copy=None) -> np.ndarray:
        if self._full is None:
            self._full = self.camera.render(self.truth, self.gains)
        return self._full if dtype is None else self._full.astype(dtype)
