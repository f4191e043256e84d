"""The detections sensor model: range, occlusion, dead angles, projection, line points, noise,
false positives (robot_agent.drivers.camera_model)."""

import math

import numpy as np
import pytest

from robot_agent.drivers.camera_model import CameraModelParams, DetectionCamera, DetectionImage, time_capture
from shared.geometry import BALL, FIELD
from shared.simlink import CameraTruth

CLEAN = CameraModelParams(false_ball_rate=0.0, false_line_points_mean=0.0, false_obstacle_rate=0.0)
FLOOR = BALL.radius


def cam(seed=0, params=CLEAN):
    return DetectionCamera(np.random.default_rng(seed), params)


def truth(pose=(0.0, 0.0, 0.0), ball=(2.0, 0.0, FLOOR), robots=(), t=1.0):
    return CameraTruth(t, pose, ball, tuple(robots))


def frames(c, tr, n):
    return [c.capture(tr) for _ in range(n)]


def marking_distance(x, y):
    """Exact distance of field points to the nearest white marking (independent of the models)."""
    segs, arcs = FIELD.lines()
    best = np.full(x.shape, np.inf)
    for s in segs:
        ex, ey = s.x1 - s.x0, s.y1 - s.y0
        u = np.clip(((x - s.x0) * ex + (y - s.y0) * ey) / (ex * ex + ey * ey), 0, 1)
        best = np.minimum(best, np.hypot(x - s.x0 - u * ex, y - s.y0 - u * ey))
    for a in arcs:
        ang = np.arctan2(y - a.cy, x - a.cx)
        rel = (ang - a.a0) % (2 * math.pi)
        inside = rel <= (a.a1 - a.a0) + 1e-12
        d_arc = np.abs(np.hypot(x - a.cx, y - a.cy) - a.r)
        e0 = np.hypot(x - a.cx - a.r * math.cos(a.a0), y - a.cy - a.r * math.sin(a.a0))
        e1 = np.hypot(x - a.cx - a.r * math.cos(a.a1), y - a.cy - a.r * math.sin(a.a1))
        best = np.minimum(best, np.where(inside, d_arc, np.minimum(e0, e1)))
    return best


def test_image_is_a_frozen_detection_image():
    img = cam().capture(truth())
    assert isinstance(img, DetectionImage)
    assert img.capture_time == 1.0
    assert img.balls.shape[1] == 3 and img.line_points.shape[1] == 2 and img.obstacles.shape[1] == 3
    with pytest.raises(ValueError):
        img.line_points[0, 0] = 1.0  # read-only


def test_ball_near_is_seen_where_it_is():
    c = cam()
    seen = [f.balls for f in frames(c, truth(pose=(1.0, 1.0, 0.5), ball=(1.0 + 2.0 * math.cos(0.5), 1.0 + 2.0 * math.sin(0.5), FLOOR)), 200)]
    hits = [b for b in seen if len(b)]
    assert len(hits) >= 185  # ~97 %
    xy = np.array([b[0, :2] for b in hits])
    assert np.allclose(xy.mean(axis=0), (2.0, 0.0), atol=0.03)  # robocentric: straight ahead
    assert np.all(np.hypot(xy[:, 0] - 2.0, xy[:, 1]) < 0.3)
    sizes = np.array([b[0, 2] for b in hits])
    assert abs(sizes.mean() - 2 * BALL.radius) < 0.02


def test_ball_detection_falls_with_distance_and_ends_before_6m():
    c = cam()
    rate = {}
    for d in (3.0, 5.0, 5.8, 6.5, 8.0):
        rate[d] = np.mean([len(f.balls) > 0 for f in frames(c, truth(ball=(d, 0.0, FLOOR)), 300)])
    assert rate[3.0] > 0.9
    assert 0.2 < rate[5.0] < 0.7
    assert rate[5.8] < rate[5.0]
    assert rate[6.5] == 0.0 and rate[8.0] == 0.0


def test_range_noise_grows_with_distance():
    c = cam()
    spread = {}
    for d in (1.0, 4.0):
        xs = [f.balls[0, 0] for f in frames(c, truth(ball=(d, 0.0, FLOOR)), 400) if len(f.balls)]
        spread[d] = np.std(xs)
    assert spread[4.0] > 4 * spread[1.0]
    assert spread[1.0] < 0.04 and spread[4.0] < 0.3


def test_ball_hidden_behind_a_robot():
    c = cam()
    robots = [(2.0, 0.0, 0.0)]
    assert all(len(f.balls) == 0 for f in frames(c, truth(ball=(4.0, 0.0, FLOOR), robots=robots), 100))
    # the same ball beside the robot is seen, and a ball in front of the robot too
    assert np.mean([len(f.balls) > 0 for f in frames(c, truth(ball=(3.0, 1.2, FLOOR), robots=robots), 100)]) > 0.9
    assert np.mean([len(f.balls) > 0 for f in frames(c, truth(ball=(1.2, 0.0, FLOOR), robots=robots), 100)]) > 0.9


def test_farther_robot_hidden_and_partly_hidden_robot_narrower():
    c = cam()
    full = c.capture(truth(robots=[(3.0, 0.0, 0.0)])).obstacles
    assert len(full) == 1 and abs(full[0, 2] - 0.5) < 0.1
    hidden = c.capture(truth(robots=[(1.5, 0.0, 0.0), (3.0, 0.0, 0.0)])).obstacles
    assert len(hidden) == 1 and abs(hidden[0, 0] - 1.5) < 0.2
    partly = c.capture(truth(robots=[(1.5, 0.0, 0.0), (3.0, 0.6, 0.0)])).obstacles
    assert len(partly) == 2
    far = partly[np.argmax(partly[:, 0])]
    assert far[2] < 0.4  # only part of it is visible
    assert far[1] > 0.6  # and the visible part lies on the unhidden side


def test_line_points_hidden_behind_a_robot():
    c = cam()
    pose = (-3.0, 0.0, 0.0)  # looking at the centre line (x = 0), 3 m ahead
    def ahead(pts):
        return int(np.sum((np.abs(np.arctan2(pts[:, 1], pts[:, 0])) < 0.05) & (pts[:, 0] > 2.0)))
    free = sum(ahead(f.line_points) for f in frames(c, truth(pose=pose), 50))
    blocked = sum(ahead(f.line_points) for f in frames(c, truth(pose=pose, robots=[(-2.0, 0.0, 0.0)]), 50))
    assert free > 30 and blocked == 0


def test_rays_exactly_parallel_to_lines_are_harmless():
    """On the centre line, turned so that scan rays run exactly parallel to the touch lines: no
    division warnings, and the points still lie on the markings."""
    import warnings

    c = cam()
    for k in range(-4, 5):
        pose = (0.0, 0.0, k * math.pi / CLEAN.line_rays)  # rays at odd multiples of pi / line_rays
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            p = c.capture(truth(pose=pose)).line_points
        assert len(p) > 10
        wx = math.cos(pose[2]) * p[:, 0] - math.sin(pose[2]) * p[:, 1]
        wy = math.sin(pose[2]) * p[:, 0] + math.cos(pose[2]) * p[:, 1]
        assert np.median(marking_distance(wx, wy)) < 0.05


def test_ball_hidden_in_a_dead_angle():
    c = cam()
    strut = CLEAN.strut_angles[1]  # 180 degrees: behind
    in_strut = (2.5 * math.cos(strut), 2.5 * math.sin(strut), FLOOR)
    beside = (2.5 * math.cos(strut + 0.2), 2.5 * math.sin(strut + 0.2), FLOOR)
    assert all(len(f.balls) == 0 for f in frames(c, truth(ball=in_strut), 100))
    assert np.mean([len(f.balls) > 0 for f in frames(c, truth(ball=beside), 100)]) > 0.9
    # the struts are fixed to the robot: turn the robot and the same ball is visible
    assert np.mean([len(f.balls) > 0 for f in frames(c, truth(pose=(0.0, 0.0, 0.5), ball=in_strut), 100)]) > 0.9


def test_lifted_ball_appears_farther():
    c = cam()
    z = 0.4
    d = [f.balls[0, 0] for f in frames(c, truth(ball=(2.0, 0.0, z)), 100) if len(f.balls)]
    expected = 2.0 * (CLEAN.camera_height - BALL.radius) / (CLEAN.camera_height - z)  # ray hits the floor farther out
    assert len(d) > 50
    assert abs(np.median(d) - expected) < 0.15
    assert all(len(f.balls) == 0 for f in frames(c, truth(ball=(2.0, 0.0, 0.9)), 30))  # above the camera


@pytest.mark.parametrize("pose", [(0.0, 0.0, 0.0), (-6.5, 3.0, 2.0), (7.5, -5.0, -0.7), (-8.5, 0.5, 3.0), (3.0, 5.5, 1.2)])
def test_line_points_lie_on_markings(pose):
    c = cam(seed=3)
    all_pts = []
    for f in frames(c, truth(pose=pose, ball=(20.0, 0.0, FLOOR)), 20):
        p = f.line_points
        assert 0 < len(p) < 400  # a few hundred at most
        r = np.hypot(p[:, 0], p[:, 1])
        assert r.max() < CLEAN.line_max_range + 0.6
        x, y, phi = pose
        wx = x + math.cos(phi) * p[:, 0] - math.sin(phi) * p[:, 1]
        wy = y + math.sin(phi) * p[:, 0] + math.cos(phi) * p[:, 1]
        d = marking_distance(wx, wy)
        sigma = CLEAN.line_range_noise_base + CLEAN.line_range_noise_quad * r * r + CLEAN.line_bearing_noise * r
        all_pts.append(d / sigma)
    z = np.concatenate(all_pts)
    assert np.mean(z < 4.0) > 0.99  # on the markings within the modelled noise


def test_false_positives_at_the_configured_rate():
    params = CameraModelParams(false_ball_rate=0.1, false_line_points_mean=4.0, false_obstacle_rate=0.05)
    c = cam(seed=5, params=params)
    n = 2000
    imgs = frames(c, truth(pose=(0.0, 0.0, 0.0), ball=(30.0, 0.0, FLOOR)), n)
    balls = sum(len(f.balls) for f in imgs)
    obstacles = sum(len(f.obstacles) for f in imgs)
    assert abs(balls - 0.1 * n) < 5 * math.sqrt(0.1 * n)
    assert abs(obstacles - 0.05 * n) < 5 * math.sqrt(0.05 * n)
    # spurious line points: the ones away from every marking (some land near a line by chance)
    off = 0
    for f in imgs[:500]:
        p = f.line_points
        off += int(np.sum(marking_distance(p[:, 0], p[:, 1]) > 0.3))
    assert 0.5 * 4.0 * 500 < off < 1.1 * 4.0 * 500


def test_built_from_a_config_dict():
    c = DetectionCamera(np.random.default_rng(0), {"false_ball_rate": 0.5, "strut_angles": [1.0, 3.0]})
    assert c.params.false_ball_rate == 0.5 and c.params.strut_angles == (1.0, 3.0)


def test_seeded_and_deterministic():
    tr = truth(pose=(1.0, -2.0, 0.3), ball=(2.0, -1.0, FLOOR), robots=[(3.0, -2.0, 0.0)])
    a = cam(seed=7, params=CameraModelParams()).capture(tr)
    b = cam(seed=7, params=CameraModelParams()).capture(tr)
    assert np.array_equal(a.line_points, b.line_points) and np.array_equal(a.balls, b.balls)
    assert np.array_equal(a.obstacles, b.obstacles)


def test_timing_capture():
    print(f"\nDetectionCamera.capture: {time_capture(frames=500) * 1e3:.3f} ms per frame")
