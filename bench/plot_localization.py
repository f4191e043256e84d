"""The paper's Figure 7, redrawn: the error term E of eq. (1) around a robot's pose, and the white
points projected onto the field map at the pose that minimises it.

Left: a grey-level image of min over phi of E(p, phi) for positions p in a 3 x 3 m window
around the true pose (for each position the best heading within 15 degrees of the found one);
bright = small E. The circle marks the minimum found by `LineLocalizer`'s minimiser (started
20 cm and 5 degrees off), the cross the true position. Right: the field's markings with the
white points of the camera frame (black spots) projected at the found pose, and the robot.
Written with OpenCV (no matplotlib).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from robot_agent.drivers.camera_model import DetectionCamera
from robot_agent.vision.detections import DetectionVision
from robot_agent.world_model.localization import FieldDistanceMap, LocalizationParams, fit_pose, robust_error
from shared.geometry import BALL, FIELD
from shared.simlink import CameraTruth

_FONT = cv2.FONT_HERSHEY_SIMPLEX


def error_landscape(
    points: np.ndarray, centre: tuple[float, float], phi: float, half: float = 1.5, step: float = 0.03,
    heading_span: float = math.radians(15.0), heading_step: float = math.radians(1.0), kernel: float = 0.25,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(xs, ys, E) with E[i, j] = min over headings near `phi` of E((xs[i], ys[j]), heading)."""
    dmap = FieldDistanceMap.for_field()
    xs = centre[0] + np.arange(-half, half + 1e-9, step)
    ys = centre[1] + np.arange(-half, half + 1e-9, step)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    best = np.full(gx.shape, np.inf)
    for h in phi + np.arange(-heading_span, heading_span + 1e-9, heading_step):
        c, s = math.cos(h), math.sin(h)
        ux = c * points[:, 0] - s * points[:, 1]
        uy = s * points[:, 0] + c * points[:, 1]
        wx = gx.ravel()[:, None] + ux[None, :]
        wy = gy.ravel()[:, None] + uy[None, :]
        e = robust_error(dmap.distance(wx.ravel(), wy.ravel()), kernel).reshape(wx.shape).sum(axis=1)  # eq. (1)
        np.minimum(best, e.reshape(gx.shape), out=best)
    return xs, ys, best


def _text(img: np.ndarray, s: str, org: tuple[int, int], scale: float = 0.5, color: tuple[int, int, int] = (20, 20, 20)) -> None:
    cv2.putText(img, s, org, _FONT, scale, color, 1, cv2.LINE_AA)


def plot_localization_error(path: str | Path, seed: int = 0) -> dict[str, Any]:
    """Write the figure as a PNG to `path`; returns {path, true_pose, minimum, error, points}."""
    rng = np.random.default_rng(seed)
    true = (float(rng.uniform(-6.5, -3.0)), float(rng.uniform(-3.5, 3.5)), float(rng.uniform(-math.pi, math.pi)))
    others = []
    while len(others) < 5:
        o = (float(rng.uniform(-8, 8)), float(rng.uniform(-5, 5)), 0.0)
        if math.hypot(o[0] - true[0], o[1] - true[1]) > 1.0:
            others.append(o)
    cam = DetectionCamera(np.random.default_rng(seed + 1))
    pts = DetectionVision().process(cam.capture(CameraTruth(0.0, true, (true[0] + 1.5, true[1], BALL.radius), tuple(others)))).line_points
    pts = np.asarray(pts, dtype=float)
    dmap = FieldDistanceMap.for_field()
    fit = fit_pose(dmap, pts, true[0] + 0.2, true[1] - 0.1, true[2] + math.radians(5.0), LocalizationParams())
    half, step = 1.5, 0.03
    xs, ys, E = error_landscape(pts, (true[0], true[1]), fit.phi, half, step)

    # --- left: grey levels of E, bright = small; x to the right, y up
    lo, hi = float(E.min()), float(np.percentile(E, 99))
    v = np.clip((E - lo) / max(hi - lo, 1e-9), 0.0, 1.0) ** 0.6
    grey = (255.0 * (1.0 - v)).astype(np.uint8).T[::-1]  # rows: y from top (high) to bottom
    size = 420
    left = cv2.resize(grey, (size, size), interpolation=cv2.INTER_CUBIC)
    left = cv2.cvtColor(left, cv2.COLOR_GRAY2BGR)
    px_per_m = size / (xs[-1] - xs[0] + step)

    def to_left(x: float, y: float) -> tuple[int, int]:
        return int(round((x - xs[0] + step / 2) * px_per_m)), int(round((ys[-1] + step / 2 - y) * px_per_m))

    cv2.circle(left, to_left(fit.x, fit.y), 12, (0, 0, 230), 2, cv2.LINE_AA)
    tx, ty = to_left(true[0], true[1])
    cv2.drawMarker(left, (tx, ty), (0, 170, 0), cv2.MARKER_CROSS, 14, 2, cv2.LINE_AA)

    # --- right: the field map with the points at the found pose
    fm = FIELD
    scale = 30.0  # px per m
    border = 1.0
    W = int((fm.length + 2 * border) * scale)
    H = int((fm.width + 2 * border) * scale)
    right = np.full((H, W, 3), 255, np.uint8)

    def to_map(x: float, y: float) -> tuple[int, int]:
        return int(round((x + fm.half_length + border) * scale)), int(round((fm.half_width + border - y) * scale))

    lw = max(2, int(round(fm.line_width * scale)))
    segs, arcs = fm.lines()
    for s_ in segs:
        cv2.line(right, to_map(s_.x0, s_.y0), to_map(s_.x1, s_.y1), (170, 170, 170), lw, cv2.LINE_AA)
    for a in arcs:
        ang = np.linspace(a.a0, a.a1, 90)
        poly = np.array([to_map(a.cx + a.r * math.cos(t), a.cy + a.r * math.sin(t)) for t in ang], np.int32)
        cv2.polylines(right, [poly], False, (170, 170, 170), lw, cv2.LINE_AA)
    # the E window, the robot, the points
    c0, c1 = to_map(xs[0], ys[-1]), to_map(xs[-1], ys[0])
    cv2.rectangle(right, c0, c1, (200, 150, 60), 1, cv2.LINE_AA)
    c, s = math.cos(fit.phi), math.sin(fit.phi)
    for qx, qy in pts.tolist():
        cv2.circle(right, to_map(fit.x + c * qx - s * qy, fit.y + s * qx + c * qy), 3, (0, 0, 0), -1, cv2.LINE_AA)
    rc = to_map(fit.x, fit.y)
    cv2.circle(right, rc, int(0.25 * scale), (0, 0, 230), 2, cv2.LINE_AA)
    cv2.line(right, rc, to_map(fit.x + 0.5 * c, fit.y + 0.5 * s), (0, 0, 230), 2, cv2.LINE_AA)

    # --- compose with titles and captions
    pad, top, bottom = 16, 46, 84
    canvas_h = top + max(size, H) + bottom
    canvas = np.full((canvas_h, pad + size + pad + W + pad, 3), 255, np.uint8)
    canvas[top : top + size, pad : pad + size] = left
    canvas[top : top + H, 2 * pad + size : 2 * pad + size + W] = right
    cv2.rectangle(canvas, (pad - 1, top - 1), (pad + size, top + size), (80, 80, 80), 1)
    _text(canvas, "E(p, best phi) of eq. (1), 3 x 3 m around the robot", (pad, 20), 0.52)
    _text(canvas, "bright = small E;  red circle: minimum found;  green cross: true position", (pad, 38), 0.42)
    _text(canvas, "white points (black) projected at the found pose", (2 * pad + size, 20), 0.52)
    _text(canvas, f"{len(pts)} points; blue box: the window on the left", (2 * pad + size, 38), 0.42)
    y0 = top + max(size, H) + 42
    _text(canvas, f"true pose  ({true[0]:.3f}, {true[1]:.3f}, {math.degrees(true[2]):.1f} deg)", (pad, y0), 0.46)
    _text(canvas, f"found      ({fit.x:.3f}, {fit.y:.3f}, {math.degrees(fit.phi):.1f} deg), E = {fit.error:.2f}, "
          f"quality 1 - E/N = {fit.quality:.2f}", (pad, y0 + 22), 0.46)
    _text(canvas, f"x: {xs[0]:.1f} .. {xs[-1]:.1f} m", (pad, top + size + 14), 0.38, (90, 90, 90))
    _text(canvas, f"y: {ys[0]:.1f} .. {ys[-1]:.1f} m", (pad + size - 100, top + size + 14), 0.38, (90, 90, 90))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(path), canvas):
        raise OSError(f"could not write {path}")
    return {
        "path": str(path),
        "true_pose": [round(v, 4) for v in true],
        "minimum": [round(fit.x, 4), round(fit.y, 4), round(fit.phi, 4)],
        "error": round(fit.error, 3),
        "points": int(len(pts)),
    }


if __name__ == "__main__":
    import json
    import sys

    print(json.dumps(plot_localization_error(sys.argv[1] if len(sys.argv) > 1 else "localization_error.png")))
