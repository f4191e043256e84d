"""Vision for the "detections" camera model: the object heuristics of paper 4.1.

The detections camera (`robot_agent.drivers.camera_model`) already did the colour segmentation
and the projection onto the ground; what is left for the vision component is what the paper
calls the heuristics that "eliminate misclassified objects" by "the shape of the coloured areas,
their size, and their relative positions":

- obstacles: black blobs narrower than `min_obstacle_width` are shadows or dirt, not robots;
- balls: a blob whose apparent diameter does not fit a ball is dropped, so is one lying inside an
  obstacle's footprint (a ball cannot be inside a robot); of several candidates the one closest
  to last frame's ball is kept (if that was recent), otherwise the one of the most ball-like size.
  Its confidence is lowered when it jumped far from the last frame's ball, or when it is the
  first sighting after a while, so that the world model can be sceptical;
- line points: points within the own robot's body radius, and points inside an obstacle's
  footprint (white markings on the robots, reflections) are dropped.

`DetectionVision.process` accepts only `DetectionImage`; anything else is a `TypeError`.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass

import numpy as np

from robot_agent.drivers.camera_model import DetectionCamera, DetectionImage
from robot_agent.interfaces import GoalObservation
from robot_agent.interfaces import BallObservation, CameraImage, ObstacleObservation, Vision, VisualObservation
from shared.geometry import BALL, ROBOT

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class DetectionVisionParams:
    min_obstacle_width: float = 0.15  # m; a robot is about 0.5 m wide
    min_ball_size: float = 0.12  # m, apparent diameter of a ball blob (a real ball: 0.22 m)
    max_ball_size: float = 0.40
    ball_in_obstacle: float = 0.8  # drop balls closer than this * width/2 to an obstacle centre
    line_obstacle_margin: float = 0.05  # m added to an obstacle's half width for line points
    min_line_range: float = ROBOT.radius  # m; the own body
    track_gate: float = 1.0  # m: a ball this close to last frame's is the same ball
    track_memory: float = 0.5  # s: last frame's ball counts for this long
    jump_confidence: float = 0.5  # confidence of a ball that is not where the last one was


class DetectionVision(Vision):
    """Accepts `DetectionImage`, returns a filtered `VisualObservation` (robocentric)."""

    def __init__(self, params: DetectionVisionParams | dict = DetectionVisionParams()) -> None:
        self.params = DetectionVisionParams(**params) if isinstance(params, dict) else params
        self._last_ball: tuple[float, float, float] | None = None  # x, y, capture time
        self._empty = np.zeros((0, 2))
        self._empty.setflags(write=False)
        self.dropped = {"balls": 0, "obstacles": 0, "line_points": 0}

    def process(self, image: CameraImage) -> VisualObservation:
        if not isinstance(image, DetectionImage):
            raise TypeError(f"DetectionVision accepts DetectionImage (the detections camera model), not {type(image).__name__}")
        p = self.params
        t = image.capture_time
        dropped = self.dropped

        # obstacles: drop blobs too small to be a robot. Each kept one hides line points within
        # its footprint, a circle around (ox, oy) of radius r: |q - o|^2 < r^2, which is
        # 2 q . o + r^2 - |o|^2 > |q|^2, a dot product with (2 ox, 2 oy, r^2 - |o|^2); so does
        # the own body (a circle around the origin). Balls inside 0.8 of a footprint are dropped.
        obstacles: list[ObstacleObservation] = []
        circles = [(0.0, 0.0, p.min_line_range * p.min_line_range)]
        if image.obstacles.shape[0]:
            margin, min_w = p.line_obstacle_margin, p.min_obstacle_width
            for ox, oy, w in image.obstacles.tolist():
                if w >= min_w:
                    obstacles.append(ObstacleObservation(ox, oy, w))
                    r = 0.5 * w + margin
                    circles.append((2.0 * ox, 2.0 * oy, r * r - ox * ox - oy * oy))
                else:
                    dropped["obstacles"] += 1

        # balls: plausible size, not inside a robot, consistent with the last frame
        balls: tuple[BallObservation, ...] = ()
        if image.balls.shape[0]:
            cands: list[tuple[float, float, float]] = []
            k_ball = 0.5 * p.ball_in_obstacle
            for bx, by, size in image.balls.tolist():
                if p.min_ball_size <= size <= p.max_ball_size:
                    for o in obstacles:
                        rr = k_ball * o.width
                        if (bx - o.x) ** 2 + (by - o.y) ** 2 < rr * rr:
                            break
                    else:
                        cands.append((bx, by, size))
                        continue
                dropped["balls"] += 1
            if cands:
                last = self._last_ball if self._last_ball is not None and t - self._last_ball[2] <= p.track_memory else None
                if last is not None:
                    best = min(cands, key=lambda c: (c[0] - last[0]) ** 2 + (c[1] - last[1]) ** 2)
                    jump = math.hypot(best[0] - last[0], best[1] - last[1])
                    conf = 1.0 if jump <= p.track_gate else p.jump_confidence
                else:
                    best = min(cands, key=lambda c: abs(math.log(c[2] / (2.0 * BALL.radius))))
                    conf = p.jump_confidence  # a first sighting is yet to be confirmed
                dropped["balls"] += len(cands) - 1
                balls = (BallObservation(best[0], best[1], None, conf),)
                self._last_ball = (best[0], best[1], t)

        # line points: not on the own body, not on another robot
        pts = image.line_points
        n = pts.shape[0]
        if n:
            x, y = pts[:, 0], pts[:, 1]
            q2 = x * x
            q2 += y * y
            if len(circles) == 1:
                keep = q2 >= circles[0][2]
            else:
                qh = np.empty((3, n))  # homogeneous points, one per column
                qh[:2] = pts.T
                qh[2] = 1.0
                keep = np.dot(np.array(circles), qh).max(axis=0) <= q2
            n_keep = int(np.count_nonzero(keep))
            if n_keep < n:
                dropped["line_points"] += n - n_keep
                pts = pts[keep]
        else:
            pts = self._empty
        goals = tuple(GoalObservation(colour, bearing) for colour, bearing in image.goals)
        return VisualObservation(capture_time=t, balls=balls, line_points=pts, obstacles=tuple(obstacles), goals=goals)


def time_process(frames: int = 2000, seed: int = 0) -> float:
    """Mean CPU seconds of one `process` on camera frames of a mid-field situation."""
    from shared.simlink import CameraTruth

    cam = DetectionCamera(np.random.default_rng(seed))
    rng = np.random.default_rng(seed + 1)
    images = []
    for i in range(64):
        robots = tuple((float(rng.uniform(-4, 4)), float(rng.uniform(-4, 4)), 0.0) for _ in range(9))
        images.append(cam.capture(CameraTruth(i / 30.0, (float(rng.uniform(-3, 3)), float(rng.uniform(-3, 3)), 0.0), (1.0, 0.5, BALL.radius), robots)))
    vis = DetectionVision()
    t0 = time.process_time()
    for i in range(frames):
        vis.process(images[i % len(images)])
    return (time.process_time() - t0) / frames


if __name__ == "__main__":
    print(f"DetectionVision.process: {time_process() * 1e3:.3f} ms per frame")
