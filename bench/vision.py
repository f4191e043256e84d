"""`tribots bench vision`: the omnidirectional camera and the image pipeline (paper 4.1) on seeded
game-like scenes, measured against the truth the scenes are made of.

Each scene: the robot somewhere on the field with any heading, nine other robots around it
(clutter and occluders), the ball at a random distance of 0.3-7 m in a random direction (on
the floor, or flying in a share of the scenes). A few frames are rendered per scene so that the
adaptive white balance and the ball's frame-to-frame consistency work as in play; the last one
is measured.

Figures (process CPU time, one core, OpenCV single-threaded as in a robot process):
`render_ms_p50/p99` (truth to the whole image), `frame_ms_p50/p99` (whole image to objects),
`robot_camera_ms_p50/p99` (truth to objects as a robot pays for it: the frame is rendered only
where the vision reads it, see `OmniImage`), ball
detection rate and position error by distance band (rate among scenes where the ball is in
view: not hidden behind a robot or in a dead angle of the mirror mount, by the truth's
geometry), false balls (a ball reported more than 1 m from the true one), line points per
image and their distance to the nearest true marking, obstacles found among the robots within
4 m. Goal (issue 3): frame_ms_p50 <= 2 ms.
"""

from __future__ import annotations

import argparse
import math
import time
from typing import Any

import cv2
import numpy as np

from robot_agent.drivers.omni_camera import OmniCamera, OmniImage
from robot_agent.vision.omni import OmniVision
from shared.geometry import BALL, FIELD, ROBOT
from shared.simlink import CameraTruth

BANDS = ((0.0, 1.0), (1.0, 2.0), (2.0, 3.0), (3.0, 4.0), (4.0, 5.0), (5.0, 6.0), (6.0, 7.0))
STRUTS = (math.radians(60.0), math.radians(180.0), math.radians(300.0))


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scenes", type=int, default=400)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--json", action="store_true", help="print only the JSON")


def _marking_distance(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    segs, arcs = FIELD.lines()
    best = np.full(x.shape, np.inf)
    for g in segs:
        ex, ey = g.x1 - g.x0, g.y1 - g.y0
        t = np.clip(((x - g.x0) * ex + (y - g.y0) * ey) / (ex * ex + ey * ey), 0.0, 1.0)
        best = np.minimum(best, np.hypot(x - g.x0 - t * ex, y - g.y0 - t * ey))
    for a in arcs:
        ang = np.arctan2(y - a.cy, x - a.cx) % (2 * math.pi)
        on = (ang >= a.a0) & (ang <= a.a1) if a.a1 - a.a0 < 2 * math.pi - 1e-9 else np.ones(x.shape, bool)
        best = np.where(on, np.minimum(best, np.abs(np.hypot(x - a.cx, y - a.cy) - a.r)), best)
    return best


def _ball_in_view(bx: float, by: float, robots_rel: list[tuple[float, float]]) -> bool:
    """Whether the truth's geometry lets the camera see the ball (robot frame coordinates)."""
    d = math.hypot(bx, by)
    az = math.atan2(by, bx)
    half = math.asin(min(1.0, BALL.radius / max(d, BALL.radius)))
    for s in STRUTS:
        if abs((az - s + math.pi) % (2 * math.pi) - math.pi) < half + math.radians(2.5):
            return False
    for rx, ry in robots_rel:
        rd = math.hypot(rx, ry)
        if rd - ROBOT.radius < d and rd > ROBOT.radius:
            rh = math.asin(ROBOT.radius / rd)
            if abs((math.atan2(ry, rx) - az + math.pi) % (2 * math.pi) - math.pi) < rh:
                return False
    return True


def run_vision_bench(a: argparse.Namespace) -> dict[str, Any]:
    cv2.setNumThreads(1)
    rng = np.random.default_rng(a.seed)
    cam = OmniCamera(np.random.default_rng(a.seed + 1))
    vis = OmniVision()
    vis_check = OmniVision()  # the same pipeline on whole rendered images, for frame_ms
    robot_ms: list[float] = []
    render_ms, frame_ms, n_lines, line_err, found_obstacles, near_robots = [], [], [], [], 0, 0
    per_band = {b: {"in_view": 0, "detected": 0, "errors": []} for b in BANDS}
    false_balls = 0
    flying = 0
    for _ in range(a.scenes):
        px, py = rng.uniform(-FIELD.half_length + 0.5, FIELD.half_length - 0.5), rng.uniform(-FIELD.half_width + 0.5, FIELD.half_width - 0.5)
        phi = rng.uniform(-math.pi, math.pi)
        robots = []
        while len(robots) < 9:
            rx, ry = rng.uniform(-FIELD.half_length, FIELD.half_length), rng.uniform(-FIELD.half_width, FIELD.half_width)
            if math.hypot(rx - px, ry - py) > 0.8 and all(math.hypot(rx - qx, ry - qy) > 0.6 for qx, qy, _ in robots):
                robots.append((float(rx), float(ry), float(rng.uniform(-math.pi, math.pi))))
        c, s = math.cos(phi), math.sin(phi)
        rel = [(c * (rx - px) + s * (ry - py), -s * (rx - px) + c * (ry - py)) for rx, ry, _ in robots]
        while True:
            d, az = rng.uniform(0.3, 7.0), rng.uniform(-math.pi, math.pi)
            bxr, byr = d * math.cos(az), d * math.sin(az)
            if all(math.hypot(bxr - x, byr - y) > ROBOT.radius + BALL.radius + 0.05 for x, y in rel):
                break
        z = BALL.radius
        if rng.random() < 0.1:
            z = BALL.radius + float(rng.uniform(0.1, 0.4))
            flying += 1
        bx, by = px + c * bxr - s * byr, py + s * bxr + c * byr
        truth = CameraTruth(0.0, (float(px), float(py), float(phi)), (float(bx), float(by), z), tuple(robots))
        for k in range(3):  # a few frames: white balance and the ball track settle as in play
            t0 = time.process_time()
            img = cam.capture(CameraTruth(k / 30.0, truth.pose, truth.ball, truth.robots))
            obs = vis.process(img)  # as a robot does it: only the pixels the vision reads are rendered
            t1 = time.process_time()
        robot_ms.append((t1 - t0) * 1e3)
        t0 = time.process_time()
        whole = OmniImage(img.capture_time, cam.render(truth))
        t1 = time.process_time()
        vis_check.process(whole)
        t2 = time.process_time()
        render_ms.append((t1 - t0) * 1e3)
        frame_ms.append((t2 - t1) * 1e3)
        pts = obs.line_points
        n_lines.append(len(pts))
        if len(pts):
            wx, wy = px + c * pts[:, 0] - s * pts[:, 1], py + s * pts[:, 0] + c * pts[:, 1]
            line_err.extend(_marking_distance(wx, wy).tolist())
        for x, y in rel:
            if math.hypot(x, y) < 4.0:
                near_robots += 1
                if any(math.hypot(o.x - x, o.y - y) < 0.35 for o in obs.obstacles):
                    found_obstacles += 1
        if z > BALL.radius:
            continue  # flying balls: only for the false-ball count below
        band = next(b for b in BANDS if b[0] <= d < b[1])
        seen = [math.hypot(b.x - bxr, b.y - byr) for b in obs.balls]
        if any(e > 1.0 for e in seen):
            false_balls += 1
        if _ball_in_view(bxr, byr, rel):
            per_band[band]["in_view"] += 1
            good = [e for e in seen if e <= 1.0]
            if good:
                per_band[band]["detected"] += 1
                per_band[band]["errors"].append(min(good))

    def pct(xs: list[float], q: float) -> float | None:
        return round(float(np.percentile(xs, q)), 4) if xs else None

    bands = []
    for (lo, hi), e in per_band.items():
        bands.append({
            "band_m": [lo, hi],
            "scenes_in_view": e["in_view"],
            "detection_rate": round(e["detected"] / e["in_view"], 3) if e["in_view"] else None,
            "error_m_median": pct(e["errors"], 50),
            "error_m_p95": pct(e["errors"], 95),
        })
    return {
        "benchmark": "vision",
        "scenes": a.scenes,
        "seed": a.seed,
        "render_ms_p50": pct(render_ms, 50),
        "render_ms_p99": pct(render_ms, 99),
        "frame_ms_p50": pct(frame_ms, 50),
        "frame_ms_p99": pct(frame_ms, 99),
        "robot_camera_ms_p50": pct(robot_ms, 50),
        "robot_camera_ms_p99": pct(robot_ms, 99),
        "ball_by_distance": bands,
        "false_ball_share": round(false_balls / max(1, a.scenes - flying), 4),
        "line_points_per_image_mean": round(float(np.mean(n_lines)), 1),
        "line_points_per_image_p50": pct(n_lines, 50),
        "line_point_error_m_median": pct(line_err, 50),
        "line_point_error_m_p95": pct(line_err, 95),
        "obstacle_detection_rate_within_4m": round(found_obstacles / near_robots, 3) if near_robots else None,
        "goals": {"frame_ms_p50_max": 2.0},
    }
