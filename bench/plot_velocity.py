"""The paper's figure 8 as a PNG drawn with OpenCV: commanded, odometry and self-localization
(egomotion) forward velocity over time for a straight drive at constant commanded velocity.

The drive runs in the simulator physics (`sim.physics.Physics`, default parameters): the robot
starts at rest and is commanded 2.5 m/s forward for 3 s. Odometry is the forward kinematics of
the mean wheel speeds of each frame (the encoders). The self-localization poses are the TRUE
pose plus white noise of 2 cm and 0.01 rad per frame (about the frame-to-frame jitter of a
line-based localization), fed to `EgomotionEstimator`; the SimpleWorldModel is not used.

What the picture shows about this physics: the wheels slip while the drive accelerates (the
motor current exceeds what the carpet's traction carries), so the odometry reads high, up to
about 0.9 m/s above the true speed; once the speed is reached the slip vanishes, because the
simulated body meets no rolling resistance or drag. The paper's persistent gap at constant speed
(fig. 8) is therefore reproduced only during the acceleration phase.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from robot_agent.world_model.egomotion import EgomotionEstimator
from shared.kinematics import KINEMATICS
from sim.physics import Physics, RobotCommand

DT = 1.0 / 30.0

_W, _H = 960, 560
_L, _R, _T, _B = 90, 30, 50, 80  # plot margins, px
_WHITE, _BLACK, _GREY = (255, 255, 255), (0, 0, 0), (215, 215, 215)
_COLOURS = {"commanded": (40, 40, 40), "odometry": (200, 90, 20), "self-localization": (30, 30, 210), "true": (60, 160, 60)}


def simulate(seed: int = 0, speed: float = 2.5, seconds: float = 3.0) -> dict[str, np.ndarray]:
    """Time series of the drive: time, commanded, odometry, egomotion and true forward speed."""
    rng = np.random.default_rng(seed)
    ph = Physics(1, rng=np.random.default_rng(seed))
    ph.place_robot(0, -6.0, 0.0, 0.0)
    ego = EgomotionEstimator()
    start = 6  # frames at rest before the command
    rows = []
    for f in range(int(seconds / DT) + start):
        cmd = speed if f >= start else 0.0
        ph.set_command(0, RobotCommand(wheels=KINEMATICS.inverse(cmd, 0.0, 0.0)))
        ph.step()
        t = ph.time
        odo = KINEMATICS.forward(ph.mean_wheel_speed[0])[0]
        true = ph.robot_velocity(0)[0]
        x, y, phi = ph.pose[0].tolist()
        ego.add(t, x + 0.02 * rng.standard_normal(), y + 0.02 * rng.standard_normal(), phi + 0.01 * rng.standard_normal())
        e = ego.estimate()
        rows.append((t, cmd, odo, e.vx if e is not None else math.nan, true))
    a = np.array(rows)
    return {"time": a[:, 0], "commanded": a[:, 1], "odometry": a[:, 2], "self-localization": a[:, 3], "true": a[:, 4]}


def _polyline(img: np.ndarray, pts: list[tuple[int, int]], colour: tuple[int, int, int], style: str, width: int = 2) -> None:
    """A solid, dashed or dotted polyline (dash pattern measured along the line)."""
    on, off = {"solid": (1e9, 0.0), "dashed": (14.0, 8.0), "dotted": (3.0, 6.0)}[style]
    phase = 0.0
    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
        seg = math.hypot(x1 - x0, y1 - y0)
        pos = 0.0
        while pos < seg:
            period = on + off
            into = phase % period
            if into < on:
                step = min(on - into, seg - pos)
                a, b = pos / seg, (pos + step) / seg
                p = (round(x0 + a * (x1 - x0)), round(y0 + a * (y1 - y0)))
                q = (round(x0 + b * (x1 - x0)), round(y0 + b * (y1 - y0)))
                cv2.line(img, p, q, colour, width, cv2.LINE_AA)
            else:
                step = min(period - into, seg - pos)
            pos += step
            phase += step


def _text(img: np.ndarray, s: str, org: tuple[int, int], scale: float = 0.55, colour=_BLACK, centre: bool = False) -> None:
    font = cv2.FONT_HERSHEY_SIMPLEX
    (w, h), _ = cv2.getTextSize(s, font, scale, 1)
    x, y = org
    if centre:
        x -= w // 2
    cv2.putText(img, s, (x, y), font, scale, colour, 1, cv2.LINE_AA)


def plot_velocity(path: str | Path, seed: int = 0) -> dict[str, Any]:
    """Draw the figure to `path` (PNG); returns the numbers behind it."""
    d = simulate(seed)
    t = d["time"]
    img = np.full((_H, _W, 3), 255, np.uint8)
    x0, x1, y0, y1 = _L, _W - _R, _T, _H - _B
    tmax = float(math.ceil(t[-1] * 2) / 2)
    vmax = float(math.ceil(max(np.nanmax(d["odometry"]), np.nanmax(d["commanded"])) + 0.5))
    vmin = -0.5

    def px(tt: float, v: float) -> tuple[int, int]:
        v = min(max(v, vmin), vmax)
        return round(x0 + (x1 - x0) * tt / tmax), round(y1 - (y1 - y0) * (v - vmin) / (vmax - vmin))

    # grid, axes, ticks
    for k in range(int(tmax / 0.5) + 1):
        tt = 0.5 * k
        xp = px(tt, vmin)[0]
        cv2.line(img, (xp, y0), (xp, y1), _GREY, 1)
        cv2.line(img, (xp, y1), (xp, y1 + 6), _BLACK, 1)
        _text(img, f"{tt:.1f}", (xp, y1 + 24), centre=True)
    for k in range(int((vmax - vmin) / 0.5) + 1):
        v = vmin + 0.5 * k
        yp = px(0.0, v)[1]
        cv2.line(img, (x0, yp), (x1, yp), _GREY, 1)
        cv2.line(img, (x0 - 6, yp), (x0, yp), _BLACK, 1)
        _text(img, f"{v:.1f}", (x0 - 44, yp + 5))
    cv2.rectangle(img, (x0, y0), (x1, y1), _BLACK, 1)
    _text(img, "time [s]", ((x0 + x1) // 2, _H - 28), 0.65, centre=True)
    label = np.full((40, 260, 3), 255, np.uint8)
    _text(label, "forward velocity [m/s]", (130, 27), 0.65, centre=True)
    label = cv2.rotate(label, cv2.ROTATE_90_COUNTERCLOCKWISE)
    ly = (y0 + y1) // 2 - label.shape[0] // 2
    img[ly : ly + label.shape[0], 4 : 4 + label.shape[1]] = label
    _text(img, "Straight drive, constant commanded velocity (simulator physics)", ((x0 + x1) // 2, 32), 0.65, centre=True)

    styles = {"commanded": "dashed", "odometry": "solid", "self-localization": "dotted", "true": "solid"}
    widths = {"commanded": 2, "odometry": 2, "self-localization": 3, "true": 1}
    for name in ("true", "commanded", "odometry", "self-localization"):
        v = d[name]
        pts = [px(float(tt), float(vv)) for tt, vv in zip(t, v) if math.isfinite(vv)]
        _polyline(img, pts, _COLOURS[name], styles[name], widths[name])
    # legend
    lx, ly = x0 + (x1 - x0) - 330, y1 - 140
    cv2.rectangle(img, (lx, ly), (lx + 315, ly + 125), _WHITE, -1)
    cv2.rectangle(img, (lx, ly), (lx + 315, ly + 125), _BLACK, 1)
    entries = [
        ("commanded", "commanded (desired)"),
        ("odometry", "odometry (wheel encoders)"),
        ("self-localization", "self-localization (egomotion)"),
        ("true", "true (simulator)"),
    ]
    for k, (name, text) in enumerate(entries):
        yy = ly + 24 + 28 * k
        _polyline(img, [(lx + 12, yy - 5), (lx + 62, yy - 5)], _COLOURS[name], styles[name], widths[name])
        _text(img, text, (lx + 72, yy))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(path), img):
        raise OSError(f"could not write {path}")

    accel = (d["commanded"] > 0) & (np.abs(d["true"] - d["commanded"]) > 0.05)
    steady = (d["commanded"] > 0) & ~accel & (t > t[np.argmax(d["commanded"] > 0)] + 1.0)
    slip = d["odometry"] - d["true"]
    ego_err = d["self-localization"] - d["true"]
    return {
        "path": str(path),
        "seed": seed,
        "commanded_m_s": float(d["commanded"].max()),
        "acceleration_s": round(float(accel.sum() * DT), 3),
        "odometry_minus_true_max_m_s": round(float(np.nanmax(slip)), 3),
        "odometry_minus_true_mean_accel_m_s": round(float(np.nanmean(slip[accel])), 3),
        "odometry_minus_true_mean_steady_m_s": round(float(np.nanmean(slip[steady])), 3),
        "egomotion_minus_true_rms_steady_m_s": round(float(np.sqrt(np.nanmean(ego_err[steady] ** 2))), 3),
    }


if __name__ == "__main__":
    import json
    import sys

    print(json.dumps(plot_velocity(sys.argv[1] if len(sys.argv) > 1 else "figure8.png")))
