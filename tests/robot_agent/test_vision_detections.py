"""Heuristics of the detections vision (paper 4.1): false objects are removed."""

import numpy as np
import pytest

from robot_agent.drivers.camera_model import DetectionCamera, DetectionImage
from robot_agent.interfaces import CameraImage, VisualObservation
from robot_agent.vision.detections import DetectionVision, time_process
from shared.simlink import CameraTruth


def image(t=1.0, balls=(), lines=None, obstacles=()):
    b = np.array(balls, dtype=float).reshape(-1, 3)
    o = np.array(obstacles, dtype=float).reshape(-1, 3)
    pts = np.zeros((0, 2)) if lines is None else np.array(lines, dtype=float).reshape(-1, 2)
    return DetectionImage(capture_time=t, balls=b, line_points=pts, obstacles=o)


def test_rejects_other_image_kinds():
    class Rendered(CameraImage):
        capture_time = 0.0

    with pytest.raises(TypeError, match="DetectionImage"):
        DetectionVision().process(Rendered())
    with pytest.raises(TypeError):
        DetectionVision().process(np.zeros((480, 640, 3)))  # type: ignore[arg-type]


def test_passes_plausible_objects_through():
    obs = DetectionVision().process(image(balls=[(2.0, 0.5, 0.22)], lines=[(1.0, 0.0), (0.0, 2.0)], obstacles=[(3.0, -1.0, 0.5)]))
    assert isinstance(obs, VisualObservation)
    assert obs.capture_time == 1.0
    assert len(obs.balls) == 1 and obs.balls[0].x == 2.0 and obs.balls[0].z is None
    assert obs.line_points.shape == (2, 2)
    assert len(obs.obstacles) == 1 and obs.obstacles[0].width == 0.5


def test_drops_small_obstacles():
    obs = DetectionVision().process(image(obstacles=[(2.0, 0.0, 0.05), (3.0, 1.0, 0.45)]))
    assert [o.x for o in obs.obstacles] == [3.0]


def test_drops_balls_of_implausible_size_and_inside_robots():
    obs = DetectionVision().process(image(balls=[(1.0, 0.0, 0.04), (2.0, 0.0, 0.8), (3.0, 1.0, 0.22)], obstacles=[(3.0, 1.05, 0.5)]))
    assert obs.balls == ()


def test_several_balls_keep_the_one_consistent_with_the_last_frame():
    v = DetectionVision()
    first = v.process(image(t=1.0, balls=[(2.0, 0.0, 0.22)]))
    assert first.balls[0].confidence < 1.0  # to be confirmed
    obs = v.process(image(t=1.033, balls=[(-1.5, 2.0, 0.23), (2.05, 0.02, 0.2)]))
    assert len(obs.balls) == 1 and obs.balls[0].x == 2.05 and obs.balls[0].confidence == 1.0
    # a jump far away from the last ball is kept (the only candidate) but with low confidence
    jump = v.process(image(t=1.066, balls=[(-1.5, 2.0, 0.22)]))
    assert jump.balls[0].x == -1.5 and jump.balls[0].confidence < 1.0


def test_several_balls_without_history_prefer_ball_sized():
    obs = DetectionVision().process(image(balls=[(1.0, 0.0, 0.35), (2.0, 1.0, 0.22)]))
    assert obs.balls[0].x == 2.0 and obs.balls[0].confidence < 1.0


def test_drops_line_points_on_robots_and_on_the_own_body():
    pts = [(2.0, 0.0), (3.0, 1.0), (3.1, 1.1), (0.1, 0.05), (-2.0, -2.0)]
    obs = DetectionVision().process(image(lines=pts, obstacles=[(3.0, 1.0, 0.5)]))
    kept = {tuple(p) for p in obs.line_points.tolist()}
    assert kept == {(2.0, 0.0), (-2.0, -2.0)}


def test_with_the_camera_model_removes_most_false_balls():
    from robot_agent.drivers.camera_model import CameraModelParams

    cam = DetectionCamera(np.random.default_rng(2), CameraModelParams(false_ball_rate=0.3))
    v = DetectionVision()
    wrong = 0
    n = 600
    for i in range(n):
        obs = v.process(cam.capture(CameraTruth(i / 30.0, (0.0, 0.0, 0.0), (2.0, 1.0, 0.11), ((4.0, -1.0, 0.0),))))
        if obs.balls and abs(obs.balls[0].x - 2.0) + abs(obs.balls[0].y - 1.0) > 0.5:
            wrong += 1
    assert wrong < 0.02 * n  # 30 % spurious blobs in, almost none out


def test_timing_process():
    print(f"\nDetectionVision.process: {time_process(frames=500) * 1e3:.3f} ms per frame")
