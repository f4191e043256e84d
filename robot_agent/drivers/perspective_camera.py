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
from functools import cached_property

import cv2
import numpy as np

from robot_agent.drivers.omni_camera import BALL_BGR, POST, ROBOT_BGR, WALL, _remap_at, _texture, light_table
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

    @cached_property
    def _axes_floats(self) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
        return tuple(tuple(a.tolist()) for a in self.axes())  # type: ignore[return-value]

    def project(self, x: float, y: float, z: float) -> tuple[float, float, float]:
        """Image (u, v) and depth of a robot-frame point (depth <= 0: behind the camera); in
        plain floats (a goalkeeper's frame projects some fifty points)."""
        fwd, right, down = self._axes_floats
        dx, dy, dz = x - self.x, y - self.y, z - self.z
        depth = dx * fwd[0] + dy * fwd[1] + dz * fwd[2]
        if depth <= 1e-6:
            return math.nan, math.nan, depth
        f = self.f
        return (
            self.width / 2.0 + f * (dx * right[0] + dy * right[1] + dz * right[2]) / depth,
            self.height / 2.0 + f * (dx * down[0] + dy * down[1] + dz * down[2]) / depth,
            depth,
        )

    def ray(self, u: float, v: float) -> tuple[np.ndarray, np.ndarray]:
        """Origin and unit direction (robot frame) of the viewing ray through pixel (u, v)."""
        fwd, right, down = self._axes_floats
        a, b = (u - self.width / 2.0) / self.f, (v - self.height / 2.0) / self.f
        d = [fwd[i] + right[i] * a + down[i] * b for i in range(3)]
        n = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        return np.array([self.x, self.y, self.z]), np.array([d[0] / n, d[1] / n, d[2] / n])


class PerspectiveCamera:
    def __init__(self, rng: np.random.Generator, model: PerspectiveModel | None = None, sun: tuple = (-3.0, 4.0, 3.5, 0.45)) -> None:
        self.model = model or PerspectiveModel()
        self.rng = rng
        self._tex, self._tx0, self._ty0 = _texture(FIELD, 0.0125, sun)
        self._res = 0.0125
        noise = rng.normal(0.0, 4.0, (2, P_HEIGHT, P_WIDTH, 3)).astype(np.float32)
        self._noise_add = np.clip(noise[0], 0, 255).astype(np.uint8)
        self._noise_sub = np.clip(-noise[1], 0, 255).astype(np.uint8)
        self._grids: dict = {}  # pixel coordinate maps of the slices read, see `_grid`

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
        cv2.LUT(img, light_table(gains), dst=img)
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

    def _grid(self, truth: CameraTruth, gains: tuple[float, float, float], rows: slice, cols: slice, labels) -> np.ndarray:
        """`render(truth, gains)[rows, cols]`, rendered at those pixels only: the floor by looking
        up the texture at the pixels' floor points (the inverse homography), the labels, the
        hall above the horizon and the noise by the same slices of the whole-image arrays."""
        m = self.model
        px, py, phi = truth.pose
        key = (rows.indices(m.height), cols.indices(m.width))
        uv = self._grids.get(key)
        if uv is None:  # the pixels' coordinates as a (rows, cols, 2) map, kept for the next frame
            vs, us = np.arange(*key[0], dtype=np.float32), np.arange(*key[1], dtype=np.float32)
            uv = np.empty((len(vs), len(us), 2), np.float32)
            uv[:, :, 0], uv[:, :, 1] = us[None, :], vs[:, None]
            if len(self._grids) >= 8:
                self._grids.pop(next(iter(self._grids)))
            self._grids[key] = uv
        if uv.size == 0:
            return np.zeros((*uv.shape[:2], 3), np.uint8)
        Hinv = np.linalg.inv(self._floor_homography(px, py, phi))
        out = _remap_at(self._tex, cv2.perspectiveTransform(uv, Hinv))
        horizon = m.height / 2.0 - m.f * math.tan(m.pitch)
        if horizon > 0:  # the rows at and above the horizon: the hall
            v0, _, dv = key[0]
            above = min(out.shape[0], max(0, (int(min(m.height, horizon)) - v0) // dv + 1))
            out[:above] = (80, 75, 72)
        label, colours = labels
        lab = label[rows, cols]
        if cv2.countNonZero(lab):
            hit = lab != 0
            out[hit] = colours[lab[hit]]
        cv2.LUT(out, light_table(gains), dst=out)
        cv2.add(out, self._noise_add[rows, cols], dst=out)
        cv2.subtract(out, self._noise_sub[rows, cols], dst=out)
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
        if not (isinstance(key, tuple) and len(key) == 2 and all(isinstance(k, slice) and (k.step or 1) > 0 for k in key)):
            return np.asarray(self)[key]
        if self._labels is None:
            self._labels = self.camera._labels(self.truth)
        return self.camera._grid(self.truth, self.gains, key[0], key[1], self._labels)

    def __array__(self, dtype=None, copy=None) -> np.ndarray:
        if self._full is None:
            self._full = self.camera.render(self.truth, self.gains)
        return self._full if dtype is None else self._full.astype(dtype)
