"""The error-minimising self-localization of paper 4.2.1 (`LineLocalizer`) against synthetic truth:
the distance map, the minimiser of eq. (1), the curvature as reliability, the Kalman filter with
odometry, the lost flag and global relocalization (up to the field's symmetry)."""

import math

import numpy as np
import pytest

from robot_agent.drivers.camera_model import CameraModelParams, DetectionCamera
from robot_agent.vision.detections import DetectionVision
from robot_agent.world_model.localization import (
    FieldDistanceMap,
    LineLocalizer,
    LocalizationParams,
    fit_pose,
    inv3,
    pose_error,
    solve3,
    twin,
)
from shared.geometry import BALL, FIELD, wrap_angle
from shared.simlink import CameraTruth

DT = 1.0 / 30.0
CLEAN = CameraModelParams(
    line_range_noise_base=0.0, line_range_noise_quad=0.0, line_bearing_noise=0.0, false_line_points_mean=0.0,
    line_detection_prob=1.0, line_far_detection_prob=1.0,
)
CLUTTER = ((2.0, 1.0, 0.0), (-3.0, -2.0, 0.0), (4.0, -2.5, 0.0), (-6.0, 3.0, 0.0))


def points_at(cam, pose, robots=(), t=0.0):
    truth = CameraTruth(t, pose, (pose[0] + 1.0, pose[1], BALL.radius), tuple(robots))
    return DetectionVision().process(cam.capture(truth)).line_points


def robocentric(world, pose):
    """World points -> robocentric points of a robot at `pose`."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    d = np.asarray(world, dtype=float) - np.array(pose[:2])
    return np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=1)


def pose_err(est, true):
    return math.hypot(est[0] - true[0], est[1] - true[1]), abs(wrap_angle(est[2] - true[2]))


def sym_err(est, true):
    """Errors of the estimate or of its twin, whichever is nearer."""
    return min(pose_err(est, true), pose_err(twin(*est), true), key=lambda e: e[0] + e[1])


# ----------------------------------------------------------------------------------------------
# distance map


def test_distance_map_is_right_at_known_places():
    m = FieldDistanceMap(FIELD, 0.025, 2.5)  # a fresh build, not the cached one (its time is a benchmark's business)
    assert m.build_s > 0.0
    on_lines_x = [0.0, 3.0, -9.0, 2.0 * math.cos(1.0), -6.75, 8.25, -4.0]
    on_lines_y = [3.0, 6.0, 2.0, 2.0 * math.sin(1.0), 1.0, -1.0, -6.0]
    assert np.allclose(m.distance(on_lines_x, on_lines_y), 0.0, atol=2e-3)
    # 1 m from the halfway line, far (2 m and more) from every other marking
    assert np.allclose(m.distance([1.0, -1.0, 1.0], [4.0, -4.0, -4.2]), 1.0, atol=2e-3)
    # between markings, and outside the field beyond a corner (distance to the corner point)
    assert m.distance(4.0, 0.0)[0] == pytest.approx(2.0, abs=2e-3)  # halfway line 4 m, circle 2 m
    assert m.distance(9.5, 7.0)[0] == pytest.approx(math.hypot(0.5, 1.0), abs=2e-3)
    # the gradient points away from the nearest marking
    ix, iy = int((1.0 - m.x0) / m.res), int((4.0 - m.y0) / m.res)
    assert m.gradient_grid[ix, iy] == pytest.approx([1.0, 0.0], abs=1e-3)
    ix, iy = int((-1.0 - m.x0) / m.res), int((-4.0 - m.y0) / m.res)
    assert m.gradient_grid[ix, iy] == pytest.approx([-1.0, 0.0], abs=1e-3)


def test_distance_map_is_cached_per_field_and_resolution():
    a = FieldDistanceMap.for_field(FIELD, 0.025, 2.5)
    assert FieldDistanceMap.for_field(FIELD, 0.025, 2.5) is a
    assert FieldDistanceMap.for_field(FIELD, 0.05, 2.5) is not a


# ----------------------------------------------------------------------------------------------
# the minimiser of eq. (1)


def test_minimiser_converges_from_nearby_starts():
    cam = DetectionCamera(np.random.default_rng(1), CLEAN)
    m = FieldDistanceMap.for_field()
    p = LocalizationParams()
    rng = np.random.default_rng(2)
    worst = (0.0, 0.0)
    for _ in range(25):
        true = (float(rng.uniform(-8.5, 8.5)), float(rng.uniform(-5.5, 5.5)), float(rng.uniform(-math.pi, math.pi)))
        pts = points_at(cam, true)
        assert len(pts) >= 20
        for k in range(4):
            a = rng.uniform(0.0, 2.0 * math.pi)
            start = (true[0] + 0.3 * math.cos(a), true[1] + 0.3 * math.sin(a), true[2] + math.radians(10.0) * (-1) ** k)
            f = fit_pose(m, pts, *start, p)
            e = pose_err((f.x, f.y, f.phi), true)
            worst = max(worst, e)
            assert e[0] < 0.02 and e[1] < math.radians(1.0), (true, start, e)
            assert f.quality > 0.95
    assert worst[0] > 0.0  # the comparison was made


def test_error_is_smallest_at_the_true_pose():
    cam = DetectionCamera(np.random.default_rng(3), CLEAN)
    m = FieldDistanceMap.for_field()
    true = (-3.0, 2.0, 0.7)
    pts = points_at(cam, true)
    e0 = pose_error(m, pts, *true)
    assert e0 < 0.01 * len(pts)
    for d in ((0.1, 0.0, 0.0), (0.0, -0.1, 0.0), (0.0, 0.0, 0.05)):
        assert pose_error(m, pts, true[0] + d[0], true[1] + d[1], true[2] + d[2]) > e0 + 1.0


def test_curvature_is_small_along_parallel_lines():
    """Points on two lines parallel to x only: the minimum is a valley along x."""
    true = (-6.0, 4.5, 0.3)
    world = [(x, 6.0) for x in np.linspace(-5.5, -1.0, 25)] + [(x, 3.25) for x in np.linspace(-8.8, -7.3, 10)]
    pts = robocentric(world, true)
    m = FieldDistanceMap.for_field()
    f = fit_pose(m, pts, true[0] + 0.2, true[1] + 0.05, true[2] + 0.01, LocalizationParams())
    H = f.curvature
    assert H[0, 0] < 0.01 * H[1, 1]
    assert abs(f.y - true[1]) < 0.01 and abs(wrap_angle(f.phi - true[2])) < math.radians(0.5)
    assert abs(f.x - (true[0] + 0.2)) < 0.05  # nothing pulls along the lines: the start stays
    # the filter keeps its own (odometry) belief along the valley, and learns across it
    loc = LineLocalizer()
    loc.reset(true[0] + 0.2, true[1] + 0.05, true[2] + 0.01)
    P0 = loc.covariance
    loc.correct(0.0, pts)
    P = loc.covariance
    assert P[0, 0] > 0.8 * P0[0, 0]
    assert P[1, 1] < 0.05 * P0[1, 1]
    assert abs(loc.pose[1] - true[1]) < 0.01


def test_curvature_is_large_with_well_spread_points():
    cam = DetectionCamera(np.random.default_rng(4), CLEAN)
    true = (-6.0, 1.0, 0.2)  # sees the penalty area from inside: lines in both directions
    pts = points_at(cam, true)
    f = fit_pose(FieldDistanceMap.for_field(), pts, *true, LocalizationParams())
    ev = np.linalg.eigvalsh(f.curvature[:2, :2])
    assert ev.min() > 0.2 * ev.max()


# ----------------------------------------------------------------------------------------------
# Kalman filter


def test_prediction_follows_a_pure_odometry_drive():
    loc = LineLocalizer()
    loc.reset(1.0, -2.0, 0.0)
    vx, vy, om = 1.0, 0.5, 0.5
    loc.predict(0.0, vx, vy, om)
    traces = []
    for i in range(1, 61):
        loc.predict(i * DT, vx, vy, om)
        traces.append(np.trace(loc.covariance))
    t = 2.0
    # exact integral of a constant robot-frame twist
    ex = 1.0 + (math.sin(om * t) * vx - (1.0 - math.cos(om * t)) * vy) / om
    ey = -2.0 + ((1.0 - math.cos(om * t)) * vx + math.sin(om * t) * vy) / om
    x, y, phi = loc.pose
    assert math.hypot(x - ex, y - ey) < 2e-3
    assert phi == pytest.approx(om * t, abs=1e-9)
    assert all(b > a for a, b in zip(traces, traces[1:]))  # uncertainty grows while driving blind


def test_heading_wraps_in_prediction_and_update():
    loc = LineLocalizer()
    loc.reset(0.0, 0.0, 0.0)
    loc.predict(0.0, 0.0, 0.0, 2.0)
    for i in range(1, 91):
        loc.predict(i * DT, 0.0, 0.0, 2.0)
    assert -math.pi <= loc.pose[2] < math.pi
    assert loc.pose[2] == pytest.approx(wrap_angle(6.0), abs=1e-6)
    # an update across the +-pi seam: the estimate moves by 0.02 rad, not by 2 pi
    cam = DetectionCamera(np.random.default_rng(5), CLEAN)
    true = (-5.0, 2.0, -math.pi + 0.01)
    loc.reset(true[0], true[1], math.pi - 0.01)
    loc.correct(0.0, points_at(cam, true))
    assert pose_err(loc.pose, true)[1] < math.radians(0.3)


def slipping_drive(loc, seconds=10.0, seed=1):
    """Waypoints at up to 2.5 m/s while turning; odometry with scale errors, a yaw bias and noise;
    noisy camera with clutter. Returns the errors per frame and the dead-reckoning errors."""
    rng = np.random.default_rng(seed)
    cam = DetectionCamera(np.random.default_rng(seed + 100))
    x, y, phi = -7.0, -3.0, 0.3
    loc.reset(x, y, phi)
    dr = [x, y, phi]
    waypoints = [(6, -4), (6, 4), (-6, 4), (0, 0)]
    wi = 0
    loc.predict(0.0, 0.0, 0.0, 0.0)
    errs, drs = [], []
    for i in range(int(seconds / DT)):
        t = (i + 1) * DT
        tx, ty = waypoints[wi % len(waypoints)]
        d = math.hypot(tx - x, ty - y)
        if d < 0.3:
            wi += 1
        sp = min(2.5, d)
        c, s = math.cos(phi), math.sin(phi)
        wvx, wvy = sp * (tx - x) / d, sp * (ty - y) / d
        vx, vy = c * wvx + s * wvy, -s * wvx + c * wvy
        om = 1.2 * math.sin(0.4 * t)
        ph = phi + 0.5 * om * DT
        x += (math.cos(ph) * vx - math.sin(ph) * vy) * DT
        y += (math.sin(ph) * vx + math.cos(ph) * vy) * DT
        phi = wrap_angle(phi + om * DT)
        ovx = vx * 1.07 + 0.05 * rng.standard_normal()
        ovy = vy * 0.94 + 0.05 * rng.standard_normal()
        oom = om * 1.05 + 0.04 + 0.05 * rng.standard_normal()
        ph = dr[2] + 0.5 * oom * DT
        dr[0] += (math.cos(ph) * ovx - math.sin(ph) * ovy) * DT
        dr[1] += (math.sin(ph) * ovx + math.cos(ph) * ovy) * DT
        dr[2] += oom * DT
        loc.predict(t, ovx, ovy, oom)
        loc.correct(t, points_at(cam, (x, y, phi), CLUTTER, t))
        errs.append((*pose_err(loc.pose, (x, y, phi)), loc.lost))
        drs.append(math.hypot(dr[0] - x, dr[1] - y))
    return np.array(errs), np.array(drs)


def test_tracking_keeps_the_pose_while_dead_reckoning_drifts():
    loc = LineLocalizer(rng=np.random.default_rng(0))
    err, dr = slipping_drive(loc)
    assert err[:, 0].mean() < 0.04 and err[:, 0].max() < 0.15
    assert math.degrees(err[:, 1].mean()) < 1.0
    assert not err[:, 2].any()
    assert dr.mean() > 0.5  # the odometry alone is far off
    P = loc.covariance
    assert np.allclose(P, P.T) and np.all(np.linalg.eigvalsh(P) > 0.0)
    assert loc.quality > 0.8 and loc.relocalizations == 0


def test_too_few_points_leave_the_prediction_alone():
    loc = LineLocalizer()
    loc.reset(1.0, 2.0, 0.3)
    loc.correct(0.0, np.array([[1.0, 0.0], [2.0, 1.0]]))
    assert loc.pose == pytest.approx((1.0, 2.0, 0.3), abs=1e-12) and loc.last_fit is None


# ----------------------------------------------------------------------------------------------
# lost and relocalization


def static_frames(loc, true, frames, seed, start_t=0.0):
    cam = DetectionCamera(np.random.default_rng(seed))
    history = []
    for i in range(frames):
        t = start_t + i * DT
        loc.predict(t, 0.0, 0.0, 0.0)
        loc.correct(t, points_at(cam, true, CLUTTER, t))
        history.append((loc.lost, *sym_err(loc.pose, true), *pose_err(loc.pose, true)))
    return history


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_lost_when_points_come_from_elsewhere_and_relocalized_by_global_search(seed):
    rng = np.random.default_rng(seed)
    true = (float(rng.uniform(-7.5, 7.5)), float(rng.uniform(-4.5, 4.5)), float(rng.uniform(-math.pi, math.pi)))
    loc = LineLocalizer(rng=np.random.default_rng(seed))
    start = (-true[0] * 0.5 + 2.0, true[1] * -0.7 + 1.0, true[2] + 2.0)  # somewhere else
    loc.reset(*start)
    hist = static_frames(loc, true, 40, seed + 10)
    first_lost = next(i for i, h in enumerate(hist) if h[0])
    assert first_lost <= 5
    assert loc.relocalizations >= 1 and not loc.lost
    _, e, h, _, _ = hist[-1]
    assert e < 0.05 and h < math.radians(2.0)  # the true pose or its twin
    assert loc.iterations > 0


def test_relocalization_takes_the_twin_nearest_to_the_prior():
    """A robot pushed 1.5 m away (not carried across the field): the global search finds both
    twins with equal E; the prior (last reliable pose + odometry) picks the right one."""
    for k, true0 in enumerate([(-5.0, 2.0, 0.5), (4.0, -3.0, 2.5), (6.5, 1.0, -1.0)]):
        loc = LineLocalizer(rng=np.random.default_rng(k))
        loc.reset(*true0)
        hist = static_frames(loc, true0, 10, 20 + k)
        assert not any(h[0] for h in hist)
        pushed = (true0[0] + 1.2, true0[1] - 0.9, true0[2] + 0.6)
        hist = static_frames(loc, pushed, 40, 30 + k, start_t=1.0)
        assert any(h[0] for h in hist)  # it noticed
        assert loc.relocalizations == 1
        e, h = pose_err(loc.pose, pushed)
        assert e < 0.05 and h < math.radians(2.0), (k, loc.pose, pushed)


def test_params_from_a_dict_and_unknown_keys_refused():
    assert LineLocalizer({"kernel": 0.3}).params.kernel == 0.3
    with pytest.raises(ValueError):
        LineLocalizer({"kernal": 0.3})


def goal_frames(loc, true, frames, seed, start_t=0.0):
    """Static frames with the coloured goals: the own goal (team frame x = -9) is the blue one."""
    cam = DetectionCamera(np.random.default_rng(seed))
    vis = DetectionVision()
    for i in range(frames):
        t = start_t + i * DT
        loc.predict(t, 0.0, 0.0, 0.0)
        obs = vis.process(cam.capture(CameraTruth(t, true, (true[0] + 1.0, true[1], BALL.radius), CLUTTER, own_goal_blue=True)))
        loc.correct(t, obs.line_points, [(g.colour == "blue", g.bearing) for g in obs.goals])


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_coloured_goals_tell_a_kidnapped_robot_which_twin_it_is(seed):
    rng = np.random.default_rng(seed)
    start = (float(rng.uniform(-7.5, 7.5)), float(rng.uniform(-4.5, 4.5)), float(rng.uniform(-math.pi, math.pi)))
    true = (float(rng.uniform(-7.5, 7.5)), float(rng.uniform(-4.5, 4.5)), float(rng.uniform(-math.pi, math.pi)))
    loc = LineLocalizer(rng=np.random.default_rng(seed))
    loc.reset(*start)
    goal_frames(loc, start, 10, seed + 40)
    goal_frames(loc, true, 60, seed + 50, start_t=0.5)  # carried somewhere else
    assert loc.relocalizations >= 1
    e, h = pose_err(loc.pose, true)
    assert e < 0.1 and h < math.radians(3.0) and not loc.lost, (loc.pose, true)


def test_a_mirrored_estimate_flips_to_its_twin_when_the_goals_disagree():
    true = (-4.0, 1.5, 0.7)
    loc = LineLocalizer(rng=np.random.default_rng(3))
    loc.reset(*twin(*true))  # placed on the twin: tracking from a known pose is not questioned
    goal_frames(loc, true, 30, 60)
    assert loc.flips == 0
    loc._relocalized_at = 0.9  # as if a global search had just chosen the twin
    goal_frames(loc, true, 5, 61, start_t=1.0)
    assert loc.flips == 0  # a few frames are not enough
    goal_frames(loc, true, 20, 62, start_t=1.2)
    assert loc.flips == 1
    e, h = pose_err(loc.pose, true)
    assert e < 0.1 and h < math.radians(3.0)
    # and a correct estimate never flips
    loc2 = LineLocalizer(rng=np.random.default_rng(4))
    loc2.reset(*true)
    loc2._relocalized_at = 0.0
    goal_frames(loc2, true, 40, 63)
    assert loc2.flips == 0 and pose_err(loc2.pose, true)[0] < 0.1


@pytest.mark.parametrize("true, turn", [((0.07, -1.2, -0.68), 1.1), ((0.62, 1.38, 0.71), -1.52), ((-1.54, 0.18, -0.31), -1.3)])
def test_a_pose_turned_about_the_centre_is_lost_by_the_goals_and_found_by_the_search(true, turn):
    """Near the centre circle a turn about the field's centre changes little of what the camera
    sees: the white points fit such a pose well enough to track it. The goals are not where it,
    nor its twin, expects them: lost, and the global search, which weighs the goals' bearings
    too, finds the pose (before, the search found the same wrong pose, or the local fit ended it
    first)."""
    c, s = math.cos(turn), math.sin(turn)
    loc = LineLocalizer(rng=np.random.default_rng(5))
    loc.reset(c * true[0] - s * true[1], s * true[0] + c * true[1], true[2] + turn)
    goal_frames(loc, true, 90, 70)
    assert loc.relocalizations >= 1
    e, h = pose_err(loc.pose, true)
    assert e < 0.1 and h < math.radians(3.0) and not loc.lost, (loc.pose, true)


def test_a_tracked_pose_is_not_lost_by_the_goals_seen_beside_their_centre():
    """A goal close by, or partly hidden, is seen off its centre: only what lies beyond its
    angular half-width counts, so a keeper in front of its goal stays found."""
    for true in ((-8.4, 0.3, 0.2), (-7.0, -1.5, 2.5), (0.0, 0.5, 1.0)):
        loc = LineLocalizer(rng=np.random.default_rng(6))
        loc.reset(*true)
        goal_frames(loc, true, 60, 71)
        assert not loc.lost and loc.relocalizations == 0 and pose_err(loc.pose, true)[0] < 0.1


def test_distance_map_is_cached_on_disk_and_shared(tmp_path, monkeypatch):
    import robot_agent.world_model.localization as L

    monkeypatch.setenv("TRIBOTS_CACHE", str(tmp_path))
    monkeypatch.setattr(L, "_MAPS", {})
    built = L.FieldDistanceMap.for_field(FIELD, 0.05, 1.0)
    assert not built.from_cache and len(list(tmp_path.glob("distance-map-*.npy"))) == 3
    monkeypatch.setattr(L, "_MAPS", {})
    loaded = L.FieldDistanceMap.for_field(FIELD, 0.05, 1.0)
    # the maps are views of the file's pages (shared by every robot process), not copies
    assert loaded.from_cache and isinstance(loaded.table.base, np.memmap) and not loaded.table.flags.writeable
    xs, ys = np.array([0.0, 0.3, -9.0, 4.1]), np.array([3.0, 0.0, 2.0, -1.7])
    assert np.array_equal(loaded.distance(xs, ys), built.distance(xs, ys))
    # a damaged cache file is rebuilt, not trusted
    for f in tmp_path.glob("distance-map-*.table.npy"):
        f.write_bytes(b"garbage")
    monkeypatch.setattr(L, "_MAPS", {})
    again = L.FieldDistanceMap.for_field(FIELD, 0.05, 1.0)
    assert not again.from_cache and np.array_equal(again.distance(xs, ys), built.distance(xs, ys))


def test_the_small_solvers_agree_with_numpy():
    rng = np.random.default_rng(5)
    for _ in range(200):
        A, b = rng.normal(size=(3, 3)), rng.normal(size=3)
        assert np.allclose(solve3(A, b), np.linalg.solve(A, b), rtol=1e-7, atol=1e-9)
        assert np.allclose(inv3(A), np.linalg.inv(A), rtol=1e-7, atol=1e-9)
    singular = np.array([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 1.0, 1.0]])
    assert solve3(singular, np.ones(3)) is None and inv3(singular) is None
