"""Calibration of the mirror model from images of known markers (`tribots calibrate`, paper 4.1:
"a geometric model of the catadioptric camera which is calibrated once before the games").

The procedure a team follows at the field: put balls on the floor at known places around the
robot (the default layout: nine directions between the struts of the mirror mount, seven
distances from 0.5 to 5 m), take a few pictures while the robot stands still (light and noise
differ from picture to picture), find the orange blobs, and fit the five parameters of
`MirrorModel` (centre cx, cy, mount rotation theta0, scale a, horizon rho_h) by least squares
on the blobs' centroids (scipy's `least_squares` with a robust loss, so that a wrongly matched
blob does not pull the fit). The centroid of a sphere's image is predicted the way the image
forms: the sphere spans the viewing angles beta_c +- delta from the vertical, and its image the
radii rho(beta_c - delta) .. rho(beta_c + delta).

In simulation the pictures come from the camera driver, which renders with the robot's true
mirror; the report compares the fit with it (a real robot has no such truth, only residuals).
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from scipy.optimize import least_squares

from robot_agent.vision.mirror import CALIBRATION_FILE, NOMINAL_MIRROR, MirrorModel
from shared.geometry import BALL

DISTANCES = (0.5, 2.5, 0.8, 3.5, 1.2, 5.0, 1.8)  # around the robot in this order: neighbours far apart in the image
STRUTS_DEG = (60.0, 180.0, 300.0)
PARAMS = ("cx", "cy", "theta0", "a", "rho_h")


def default_markers(rotation_deg: float = 0.0) -> list[tuple[float, float]]:
    """Robot-frame places of the calibration balls: one every 15 degrees, distances cycling
    through `DISTANCES` so that neighbours lie far apart radially in the image, none whose image
    touches a strut of the mirror mount."""
    out = []
    i = 0
    for slot in range(24):
        a = (7.5 + 15.0 * slot + rotation_deg) % 360.0
        d = DISTANCES[i % len(DISTANCES)]
        half = math.degrees(math.asin(BALL.radius / d)) + 3.0
        if all(abs((a - s + 180.0) % 360.0 - 180.0) > half for s in STRUTS_DEG):
            out.append((d * math.cos(math.radians(a)), d * math.sin(math.radians(a))))
            i += 1
    return out


def detect_markers(bgr: np.ndarray, min_area: int = 3) -> np.ndarray:
    """Centroids (u, v) of orange blobs in a BGR image."""
    hsv = cv2.cvtColor(bgr, cv2.COLOR_BGR2HSV)
    mask = cv2.inRange(hsv, (3, 120, 60), (22, 255, 255))
    n, _, stats, cent = cv2.connectedComponentsWithStats(mask, connectivity=8)
    keep = [j for j in range(1, n) if stats[j][4] >= min_area]
    return cent[keep].astype(float) if keep else np.zeros((0, 2))


def predict_centroids(m: MirrorModel, markers: np.ndarray) -> np.ndarray:
    """Image centroids of balls lying on the floor at robot-frame places `markers` (N, 2)."""
    x, y = markers[:, 0], markers[:, 1]
    d = np.hypot(x, y)
    h, r = m.height, BALL.radius
    beta = np.arctan2(d, h - r)
    delta = np.arcsin(np.minimum(1.0, r / np.hypot(d, h - r)))
    b1 = np.minimum(beta + delta, math.pi / 2 - 1e-3)
    r0 = m.rho_h * (h * np.tan(np.maximum(beta - delta, 0.0))) / (m.a + h * np.tan(np.maximum(beta - delta, 0.0)))
    r1 = m.rho_h * (h * np.tan(b1)) / (m.a + h * np.tan(b1))
    rc = 0.5 * (r0 + r1)
    az = np.arctan2(y, x) - m.theta0
    return np.stack([m.cx - rc * np.sin(az), m.cy - rc * np.cos(az)], axis=1)


def _with(m: MirrorModel, v: np.ndarray) -> MirrorModel:
    return replace(m, **dict(zip(PARAMS, (float(x) for x in v))))


def match(m: MirrorModel, markers: np.ndarray, found: np.ndarray, gate_px: float = 12.0) -> tuple[np.ndarray, np.ndarray]:
    """Pairs (marker index, found index) by nearest predicted centroid within `gate_px`, each
    found blob used once."""
    if not len(found):
        return np.zeros(0, int), np.zeros(0, int)
    pred = predict_centroids(m, markers)
    dd = np.hypot(pred[:, None, 0] - found[None, :, 0], pred[:, None, 1] - found[None, :, 1])
    mi, fi, used = [], [], set()
    for i in np.argsort(dd.min(axis=1)):
        j = int(np.argmin(dd[i]))
        if dd[i, j] <= gate_px and j not in used:
            used.add(j)
            mi.append(int(i))
            fi.append(j)
    return np.array(mi, int), np.array(fi, int)


def fit(images: list[np.ndarray], layouts: list[np.ndarray], initial: MirrorModel = NOMINAL_MIRROR) -> tuple[MirrorModel, dict[str, Any]]:
    """Fit the mirror model to the marker blobs of `images`; `layouts[k]` (N_k, 2) are the
    robot-frame places of the balls in image k."""
    m = initial
    found = [detect_markers(img) for img in images]
    gate = 25.0
    for _ in range(3):  # match with the current model, fit, match again more tightly
        pairs = [match(m, mk, f, gate) for mk, f in zip(layouts, found)]
        P = np.concatenate([mk[mi] for mk, (mi, _) in zip(layouts, pairs)]) if pairs else np.zeros((0, 2))
        F = np.concatenate([f[fi] for f, (_, fi) in zip(found, pairs)]) if pairs else np.zeros((0, 2))
        if len(P) < 8:
            raise ValueError(f"only {len(P)} markers matched: cannot calibrate")
        v0 = np.array([getattr(m, k) for k in PARAMS])

        def residuals(v: np.ndarray) -> np.ndarray:
            return (predict_centroids(_with(m, v), P) - F).ravel()

        sol = least_squares(residuals, v0, loss="soft_l1", f_scale=1.0, x_scale=[10, 10, 0.02, 0.1, 5.0])
        m = _with(m, sol.x)
        gate = 8.0
    res = residuals(sol.x).reshape(-1, 2)
    err = np.hypot(res[:, 0], res[:, 1])
    report = {
        "images": len(images),
        "markers": int(sum(len(mk) for mk in layouts)),
        "matched": int(len(P)),
        "residual_px_rms": round(float(np.sqrt(np.mean(err**2))), 3),
        "residual_px_max": round(float(err.max()), 3),
        "parameters": {k: round(float(getattr(m, k)), 5) for k in PARAMS},
    }
    return m, report


def run_calibration(out: str | Path | None = None, seed: int = 0, images: int = 4) -> dict[str, Any]:
    """`tribots calibrate`: pictures of the calibration scene from the simulated camera, the fit,
    and the calibration file the vision loads (default: the shipped one)."""
    from robot_agent.drivers.omni_camera import OmniCamera
    from shared.simlink import CameraTruth

    cv2.setNumThreads(1)
    rng = np.random.default_rng(seed)
    cam = OmniCamera(rng)
    pics, layouts = [], []
    for k in range(images):
        markers = np.array(default_markers(rotation_deg=7.5 * k))  # the balls are moved between pictures
        phi = float(rng.uniform(-math.pi, math.pi))
        truth = CameraTruth(0.0, (float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), phi), (20.0, 20.0, BALL.radius), ())
        for _ in range(int(rng.integers(1, 6))):
            cam.render(truth)  # let light drift between pictures
        pics.append(cam.render(truth, markers=tuple(map(tuple, markers))))
        layouts.append(markers)
    model, report = fit(pics, layouts)
    path = Path(out) if out else CALIBRATION_FILE
    path.write_text(model.to_json() + "\n")
    true = cam.mirror
    report["file"] = str(path)
    report["error_vs_true_mirror"] = {k: round(float(getattr(model, k) - getattr(true, k)), 5) for k in PARAMS}
    # what the error means on the floor: projected ground distance error at 1, 3, 5 m
    errs = {}
    for d in (1.0, 3.0, 5.0):
        u, v = true.pixel(np.array([d]), np.array([0.3 * d]))
        gx, gy = model.ground(u, v)
        errs[f"{d:g}m"] = round(float(math.hypot(gx[0] - d, gy[0] - 0.3 * d)), 4)
    report["ground_error_m"] = errs
    return report
