"""The omnidirectional camera, its mirror model, the image pipeline and the calibration, on
rendered images of known scenes (paper 4.1)."""

import math

import numpy as np
import pytest

from robot_agent.drivers.omni_camera import BALL_BGR, OmniCamera
from robot_agent.vision.calibration import default_markers, detect_markers, fit, predict_centroids
from robot_agent.vision.mirror import NOMINAL_MIRROR, TRUE_MIRROR, MirrorModel, calibrated_mirror
from robot_agent.vision.omni import BLACK, GREEN, ORANGE, WHITE, OmniVision
from shared.geometry import BALL, FIELD
from shared.simlink import CameraTruth


def robot_frame(pose, x, y):
    c, s = math.cos(pose[2]), math.sin(pose[2])
    dx, dy = x - pose[0], y - pose[1]
    return c * dx + s * dy, -s * dx + c * dy


def marking_distance(x, y):
    segs, arcs = FIELD.lines()
    best = math.inf
    for g in segs:
        ex, ey = g.x1 - g.x0, g.y1 - g.y0
        t = max(0.0, min(1.0, ((x - g.x0) * ex + (y - g.y0) * ey) / (ex * ex + ey * ey)))
        best = min(best, math.hypot(x - g.x0 - t * ex, y - g.y0 - t * ey))
    for a in arcs:
        ang = math.atan2(y - a.cy, x - a.cx) % (2 * math.pi)
        if a.a0 <= ang <= a.a1 or a.a1 - a.a0 >= 2 * math.pi - 1e-9:
            best = min(best, abs(math.hypot(x - a.cx, y - a.cy) - a.r))
    return best


# ---------------------------------------------------------------------------------------------
def test_mirror_maps_round_trip():
    m = TRUE_MIRROR
    d = np.array([0.3, 1.0, 2.0, 5.0, 9.0])
    assert np.allclose(m.distance(m.radius(d)), d)
    x, y = np.array([1.0, -2.0, 0.5, 3.0]), np.array([0.0, 1.0, -4.0, 3.0])
    u, v = m.pixel(x, y)
    gx, gy = m.ground(u, v)
    assert np.allclose(gx, x, atol=1e-9) and np.allclose(gy, y, atol=1e-9)
    # forward is up in the image, left is left
    u, v = m.pixel(2.0, 0.0)
    assert v < m.cy - 100 and abs(u - m.cx) < 10
    u, v = m.pixel(0.0, 2.0)
    assert u < m.cx - 100
    # resolution falls with distance; a ball is still several pixels wide at 5 m
    assert m.metres_per_pixel(float(m.radius(1.0))) < 0.03 < m.metres_per_pixel(float(m.radius(5.0)))
    assert float(m.radius(5.0 + BALL.radius)) - float(m.radius(5.0 - BALL.radius)) > 1.5


def test_mirror_files(tmp_path):
    p = tmp_path / "m.json"
    p.write_text(TRUE_MIRROR.to_json())
    assert MirrorModel.load(p) == TRUE_MIRROR
    p.write_text('{"cx": 1, "focal": 3}')
    with pytest.raises(ValueError, match="focal"):
        MirrorModel.load(p)
    # the shipped calibration is close to the robots' true mirror, the nominal one is not
    cal = calibrated_mirror()
    u, v = TRUE_MIRROR.pixel(4.0, 1.0)
    assert math.dist(cal.ground(u, v), (4.0, 1.0)) < 0.02
    assert math.dist(NOMINAL_MIRROR.ground(u, v), (4.0, 1.0)) > 0.1


# ---------------------------------------------------------------------------------------------
POSE = (-3.0, 1.0, 0.3)
ROBOTS = ((-1.0, 0.0, 0.0), (-4.5, 3.0, 1.0), (-6.5, -1.0, 0.0))


def scene(ball=(-1.5, 1.6, BALL.radius), pose=POSE, robots=ROBOTS):
    return CameraTruth(0.0, pose, ball, robots)


def test_the_colour_table_is_the_hsi_classes_of_the_white_balanced_cells():
    """The table is built from the hue's cosine (cheaply, for the rebuilds as the light drifts);
    the classes are those of the paper's HSI definition with the hue in degrees, for any white
    balance."""
    from robot_agent.vision.omni import BLUE, OTHER, YELLOW

    vis = OmniVision()
    p = vis.params
    q = np.arange(32) * 8.0 + 4.0
    for gain in [np.ones(3), *np.random.default_rng(5).uniform(0.5, 2.0, (40, 3))]:
        vis._gain = gain.copy()
        vis._build_lut()
        b, g, r = (a * k for a, k in zip(np.meshgrid(q, q, q, indexing="ij"), gain))
        i = (r + g + b) / 3.0
        s = 1.0 - np.minimum(np.minimum(r, g), b) / i
        h = np.degrees(np.arccos(np.clip(0.5 * ((r - g) + (r - b)) / (np.sqrt((r - g) ** 2 + (r - b) * (g - b)) + 1e-9), -1.0, 1.0)))
        h = np.where(b > g, 360.0 - h, h)
        want = np.full(b.shape, OTHER, np.uint8)
        within = lambda hue: (h >= hue[0]) & (h <= hue[1])  # noqa: E731
        want[within(p.green_hue) & (s >= p.green_min_saturation) & (i > p.black_max_intensity)] = GREEN
        want[within(p.orange_hue) & (s >= p.orange_min_saturation) & (i >= p.orange_min_intensity)] = ORANGE
        goal = (s >= p.goal_min_saturation) & (i >= p.goal_min_intensity)
        want[goal & within(p.blue_hue)] = BLUE
        want[goal & within(p.yellow_hue)] = YELLOW
        want[(s <= p.white_max_saturation) & (i >= p.white_min_intensity)] = WHITE
        want[i <= p.black_max_intensity] = BLACK
        assert np.array_equal(vis._lut, want.ravel()), gain
    assert {GREEN, ORANGE, BLUE, YELLOW, WHITE, BLACK, OTHER} <= set(np.unique(vis._lut).tolist())


def test_render_draws_what_is_there():
    cam = OmniCamera(np.random.default_rng(1))
    img = cam.render(scene())
    assert img.shape == (480, 640, 3) and img.dtype == np.uint8
    m = cam.mirror
    vis = OmniVision(mirror=m)
    cls = lambda u, v: int(vis.classify(img[int(round(v)), int(round(u))][None])[0])  # noqa: E731
    # the ball is orange where the mirror shows it
    bx, by = robot_frame(POSE, -1.5, 1.6)
    assert cls(*m.pixel(bx, by, BALL.radius)) == ORANGE
    # a robot is black, and hides the floor behind it
    rx, ry = robot_frame(POSE, -1.0, 0.0)
    assert cls(*m.pixel(rx, ry)) == BLACK
    assert cls(*m.pixel(rx * 2.0, ry * 2.0)) == BLACK
    # open carpet is green; the halfway line ... seen from here, a point on it is white
    assert cls(*m.pixel(*robot_frame(POSE, -2.0, -2.5))) == GREEN
    assert cls(*m.pixel(*robot_frame(POSE, -4.75, 3.25))) == WHITE or cls(*m.pixel(*robot_frame(POSE, -6.75, 3.25))) == WHITE
    # outside the mirror and inside the own body: black
    assert (img[0:5, 0:5] == 0).all() and (img[int(m.cy), int(m.cx)] < 20).all()


def test_lighting_drifts_within_its_bounds():
    from robot_agent.drivers.omni_camera import OmniCameraParams

    cam = OmniCamera(np.random.default_rng(2), params=OmniCameraParams(drift_per_frame=0.01))
    means = []
    for _ in range(200):
        img = cam.render(scene())
        means.append(img[100:380, 200:440].reshape(-1, 3).mean(axis=0))
    means = np.array(means)
    lo, hi = cam.params.brightness_range
    assert means[:, 1].max() / means[:, 1].min() > 1.05  # it does drift
    assert means[:, 1].max() / means[:, 1].min() < hi / lo * 1.3


# ---------------------------------------------------------------------------------------------
def observe(truth, frames=4, mirror=TRUE_MIRROR, seed=3, brightness=None):
    cam = OmniCamera(np.random.default_rng(seed))
    if brightness is not None:
        cam._brightness = brightness
        cam.params = type(cam.params)(**{**cam.params.__dict__, "brightness_range": (brightness, brightness)})
    vis = OmniVision(mirror=mirror)
    for _ in range(frames):
        obs = vis.process(cam.capture(truth))
    return obs, vis


@pytest.mark.parametrize("brightness", [None, 0.7, 1.25])
def test_vision_finds_lines_ball_and_robots(brightness):
    obs, vis = observe(scene(), frames=12, brightness=brightness)
    # white points lie on the field's markings
    c, s = math.cos(POSE[2]), math.sin(POSE[2])
    pts = obs.line_points
    assert len(pts) > 40
    errs = [marking_distance(POSE[0] + c * x - s * y, POSE[1] + s * x + c * y) for x, y in pts]
    assert np.median(errs) < 0.04 and np.percentile(errs, 90) < 0.15
    # the ball, within a few centimetres
    assert len(obs.balls) == 1
    bx, by = robot_frame(POSE, -1.5, 1.6)
    assert math.hypot(obs.balls[0].x - bx, obs.balls[0].y - by) < 0.08
    assert obs.balls[0].confidence == 1.0
    # every robot within 4 m, at its centre
    for rx, ry, _ in ROBOTS:
        x, y = robot_frame(POSE, rx, ry)
        if math.hypot(x, y) < 4.0:
            assert min(math.hypot(o.x - x, o.y - y) for o in obs.obstacles) < 0.25, (x, y, obs.obstacles)


def test_vision_does_not_see_a_hidden_or_far_ball():
    # hidden right behind a robot
    rx, ry, _ = ROBOTS[0]
    hidden = (POSE[0] + 1.6 * (rx - POSE[0]), POSE[1] + 1.6 * (ry - POSE[1]), BALL.radius)
    obs, _ = observe(scene(ball=hidden))
    assert obs.balls == ()
    # 9 m away: too small to be recognised
    obs, _ = observe(scene(ball=(6.0, 1.0, BALL.radius), robots=()))
    assert obs.balls == ()


def test_a_ball_at_five_metres_is_still_seen():
    pose = (0.0, 0.0, 0.0)
    obs, _ = observe(scene(ball=(4.8, -1.0, BALL.radius), pose=pose, robots=()), frames=6)
    assert len(obs.balls) == 1
    assert math.hypot(obs.balls[0].x - 4.8, obs.balls[0].y + 1.0) < 0.35


def test_uncalibrated_mirror_projects_worse():
    good, _ = observe(scene())
    bad, _ = observe(scene(), mirror=NOMINAL_MIRROR)
    bx, by = robot_frame(POSE, -1.5, 1.6)
    e_good = math.hypot(good.balls[0].x - bx, good.balls[0].y - by)
    e_bad = math.hypot(bad.balls[0].x - bx, bad.balls[0].y - by) if bad.balls else math.inf
    assert e_bad > 2 * e_good


def test_vision_refuses_other_images():
    from robot_agent.drivers.camera_model import DetectionImage

    with pytest.raises(TypeError):
        OmniVision().process(DetectionImage(0.0, np.zeros((0, 3)), np.zeros((0, 2)), np.zeros((0, 3))))


# ---------------------------------------------------------------------------------------------
def test_calibration_recovers_the_true_mirror():
    cam = OmniCamera(np.random.default_rng(5))
    pics, layouts = [], []
    for k in range(2):
        markers = np.array(default_markers(rotation_deg=7.5 * k))
        truth = CameraTruth(0.0, (0.2, -0.3, 0.4 + k), (20.0, 20.0, BALL.radius), ())
        pics.append(cam.render(truth, markers=tuple(map(tuple, markers))))
        layouts.append(markers)
    found = detect_markers(pics[0])
    assert len(found) == len(layouts[0])
    # the predicted centroids of the true mirror match the blobs to a pixel
    pred = predict_centroids(TRUE_MIRROR, layouts[0])
    assert np.median(np.min(np.hypot(*(pred[:, None, :] - found[None, :, :]).transpose(2, 0, 1)), axis=1)) < 1.0
    model, report = fit(pics, layouts, initial=NOMINAL_MIRROR)
    assert report["matched"] == sum(len(x) for x in layouts)
    assert report["residual_px_rms"] < 0.5
    assert abs(model.cx - TRUE_MIRROR.cx) < 0.3 and abs(model.cy - TRUE_MIRROR.cy) < 0.3
    assert abs(model.theta0 - TRUE_MIRROR.theta0) < math.radians(0.2)
    u, v = TRUE_MIRROR.pixel(5.0, 0.0)
    assert math.dist(model.ground(u, v), (5.0, 0.0)) < 0.03


def test_calibration_refuses_images_without_markers():
    cam = OmniCamera(np.random.default_rng(6))
    img = cam.render(CameraTruth(0.0, (0.0, 0.0, 0.0), (20.0, 20.0, BALL.radius), ()))
    with pytest.raises(ValueError, match="matched"):
        fit([img], [np.array(default_markers())])


# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("ball,z_tol", [((-5.5, -0.5, BALL.radius), 0.03), ((-5.9, 0.5, 0.35), 0.05), ((-5.2, 0.4, 0.5), 0.08)])
def test_goalkeeper_stereo_pair_gives_the_balls_height(ball, z_tol):
    keeper = (-7.5, 0.3, 0.2)
    cam = OmniCamera(np.random.default_rng(4), number=1)
    assert OmniCamera(np.random.default_rng(4), number=3).perspective is None  # field players: omni only
    vis = OmniVision(mirror=TRUE_MIRROR)
    truth = CameraTruth(0.0, keeper, ball, ((-4.0, -1.0, 0.0),))
    for _ in range(3):
        img = cam.capture(truth)
        obs = vis.process(img)
    assert img.perspective is not None and img.perspective.shape == (480, 640, 3)
    assert len(obs.balls) == 1 and obs.balls[0].z is not None
    bx, by = robot_frame(keeper, ball[0], ball[1])
    b = obs.balls[0]
    assert abs(b.z - ball[2]) < z_tol
    assert math.hypot(b.x - bx, b.y - by) < 0.15
    # the omni camera alone would have put a flying ball far too far away
    mono = OmniVision(mirror=TRUE_MIRROR)
    m_obs = mono.process(type(img)(img.capture_time, img.bgr))
    if ball[2] > 0.2 and m_obs.balls:
        assert math.hypot(m_obs.balls[0].x, m_obs.balls[0].y) > math.hypot(bx, by) + 0.3


def test_goal_posts_do_not_make_line_points():
    """A white post hides the floor behind it: its long radial edge must not leave white
    points behind the goal line (seen from a goalkeeper, who stands next to the posts)."""
    vis = OmniVision(mirror=TRUE_MIRROR)
    cam = OmniCamera(np.random.default_rng(1))
    behind = 0
    for x0, y0 in ((-8.7, -0.8), (-8.7, 0.8), (-8.3, 0.0)):
        for ph in np.linspace(-math.pi, math.pi, 9)[:-1]:
            truth = CameraTruth(0.0, (x0, y0, float(ph)), (-3.0, 1.0, BALL.radius), ((-5.0, 1.0, 0.0),))
            for _ in range(2):
                obs = vis.process(cam.capture(truth))
            c, s = math.cos(ph), math.sin(ph)
            wx = x0 + c * obs.line_points[:, 0] - s * obs.line_points[:, 1]
            behind += int(np.count_nonzero(wx < -9.15))
    assert behind == 0


def test_a_frame_rendered_sparsely_is_the_frame_rendered_whole():
    """The vision reads a simulated frame through sample()/window(), which render only those
    pixels: they must be the whole image's pixels, up to anti-aliased edges."""
    cam = OmniCamera(np.random.default_rng(7))
    vis = OmniVision(params={"near_step": 1})  # the pixels of scan lines at every radius
    truth = scene(robots=ROBOTS + ((0.0, -1.0, 0.0), (-2.0, 3.0, 0.0)))
    img = cam.capture(truth)
    sparse = img.sample(vis._flat).astype(int)
    win = img.window(150, 200, 300, 340).astype(int)
    full = img.bgr  # now rendered whole, from the same scene, light and noise
    d = np.abs(sparse - full.reshape(-1, 3).take(vis._flat, axis=0).astype(int)).max(axis=1)
    assert np.mean(d <= 12) > 0.97 and np.median(d) <= 3
    dw = np.abs(win - full[150:200, 300:340].astype(int)).max(axis=2)
    assert np.mean(dw <= 12) > 0.97
    # and the vision sees the same things in both
    a = OmniVision(mirror=vis.mirror).process(cam.capture(truth))
    from robot_agent.drivers.omni_camera import OmniImage

    b = OmniVision(mirror=vis.mirror).process(OmniImage(0.0, cam.render(truth)))
    assert len(a.balls) == len(b.balls) == 1
    assert math.hypot(a.balls[0].x - b.balls[0].x, a.balls[0].y - b.balls[0].y) < 0.05
    assert abs(len(a.line_points) - len(b.line_points)) <= 0.15 * len(b.line_points)


def test_a_sparse_frame_keeps_nothing_of_the_frame_before():
    """The sparse render reuses its label image from frame to frame: what an earlier frame drew
    (a robot close by, the ball) must be gone in the next one."""
    vis = OmniVision(params={"near_step": 1})
    crowded = scene(robots=ROBOTS + ((0.8, 0.3, 0.0), (0.0, -0.9, 0.0)))
    empty = CameraTruth(0.0, (0.0, 0.0, 0.0), (20.0, 20.0, BALL.radius), ())
    seen = []
    for first in (crowded, empty):  # same seed: the second frames have the same light and noise
        cam = OmniCamera(np.random.default_rng(8))
        cam.capture(first).sample(vis._flat)
        seen.append(cam.capture(empty).sample(vis._flat))
    assert np.array_equal(seen[0], seen[1])


def test_vision_sees_the_coloured_goals():
    pose = (-3.0, 1.0, 0.3)
    obs, _ = observe(CameraTruth(0.0, pose, (1.0, 0.0, BALL.radius), (), own_goal_blue=True), frames=3)
    blue = [g for g in obs.goals if g.colour == "blue"]
    assert len(blue) == 1
    expect = math.atan2(0.0 - pose[1], -(FIELD.half_length + FIELD.goal_depth / 2) - pose[0]) - pose[2]
    assert abs((blue[0].bearing - expect + math.pi) % (2 * math.pi) - math.pi) < 0.1
    # the other way round in the second half: the own goal is the yellow one
    obs, _ = observe(CameraTruth(0.0, pose, (1.0, 0.0, BALL.radius), (), own_goal_blue=False), frames=3)
    assert [g.colour for g in obs.goals] == ["yellow"]
    # without the knowledge, grey nets: no goal reported
    obs, _ = observe(CameraTruth(0.0, pose, (1.0, 0.0, BALL.radius), ()), frames=3)
    assert obs.goals == ()


def test_the_perspective_view_is_rendered_only_for_a_ball_it_can_see():
    keeper = (-8.5, 0.0, 0.0)
    cam, vis = OmniCamera(np.random.default_rng(4), number=1), OmniVision(mirror=TRUE_MIRROR)
    beside = cam.capture(CameraTruth(0.0, keeper, (-8.5, 3.0, BALL.radius), (), own_goal_blue=True))
    obs = vis.process(beside)
    assert obs.balls and obs.balls[0].z is None and beside._persp is None  # 90 degrees left: not rendered
    ahead = cam.capture(CameraTruth(0.1, keeper, (-6.0, 0.5, BALL.radius), (), own_goal_blue=True))
    obs = vis.process(ahead)
    assert ahead._persp is not None and obs.balls[0].z is not None


def test_perspective_view_read_sparsely_is_the_whole_view():
    cam = OmniCamera(np.random.default_rng(9), number=1)
    truth = CameraTruth(0.0, (-7.5, 0.3, 0.2), (-4.5, 1.0, 0.6), ((-4.0, -1.0, 0.0), (-3.0, 2.5, 1.0)), own_goal_blue=True)
    view = cam.capture(truth).perspective
    grid, win = view[2::4, 2::4].astype(int), view[200:260, 300:360].astype(int)
    whole = np.asarray(view).astype(int)
    assert grid.shape == (120, 160, 3) and win.shape == (60, 60, 3)
    for part, ref in ((grid, whole[2::4, 2::4]), (win, whole[200:260, 300:360])):
        d = np.abs(part - ref).max(axis=2)
        assert np.mean(d <= 12) > 0.97
