"""The simple world model: a plain filter over detections, odometry and team information
(paper 4.2 and 4.3; the full error minimiser with its Kalman filter is another implementation).

Self-localization (4.2.1). Dead reckoning integrates the robot-frame velocities of the wheel
encoders, which drift through slippage; every camera frame corrects it by matching the white line
points to the field model. The correction is a few Gauss-Newton steps on a local form of the
robust error of eq. (1),

    E(p, phi) = sum_i rho(d(p + R(phi) s_i)) / sigma^2 + (x - x_pred)^T P^-1 (x - x_pred),

where d is the signed distance of a point to the tangent line of the nearest marking, looked up in
a grid precomputed from `FIELD.lines()` (exact for straight lines, within a millimetre on arcs),
rho is the Cauchy M-estimator, and the second term is the prior of the odometry prediction with
its covariance P (grown by a slippage model). The information matrix of the fit, J^T W J, is the
curvature of E around its minimum that the paper uses as the reliability of the estimate: where
only parallel lines are seen it is singular across them, and the prior keeps that direction;
many well spread points give a strong pull, few points a weak one. The posterior covariance is
the inverse of the combined curvature (a Kalman update in information form).

The camera's image is older than the encoder reading (latency): the filter keeps a short history
of its pose track, corrects the pose the robot had at the capture time, and carries the
correction forward as a rigid transform to every later pose. The residuals give the pose
quality (the smoothed share of points within `inlier_distance` of a marking) and the "lost"
flag. When far fewer points than usual fit the prediction, the robot was pushed or slipped more
than the odometry model allows: that frame's prior and robust kernel are widened, so that a
collision is recovered within a few frames instead of seconds. Wheels that spin against an
opponent report motion that did not happen: the rate of the camera's corrections beyond their
usual noise is added to the motion noise while it lasts. The coloured goals check the pose:
seen where its twin expects them, the estimate flips to the twin; seen beside where both expect
them, the pose is lost at once, and only the global search ends that.

Ball (4.2.2). A Kalman filter with the linear motion model of eq. (2) in the team frame (the
recursive counterpart of the paper's windowed regression) over the own observations,
each transformed with the corrected pose at its capture time, with range noise growing with the
distance. A consistency check (chi-square gate) detects kicks and collisions: an observation that
does not fit is held back; if the next one agrees with it, the track restarts from these latest
two (the paper's "reduce the number of observations ... to the latest two"); a lone outlier is
dropped. A ball changes its velocity at once only where it touches a robot, and a touch near a
robot seldom misfits by enough to restart the track (the ball is close, the change of a frame
small): there a sighting that misfits a little (`ball_contact_gate`) gets the acceleration noise
of a touch (`ball_contact_accel_noise`), and the velocity follows within a few frames instead of
the half second the ordinary noise takes to turn a ball round (`tribots bench ball`). Without
own sightings for a while the team's ball from the coach is used.

Other robots (4.2.3). Obstacles are tracked in the team frame with nearest-neighbour data
association and an alpha-beta filter for their velocity; team-mates come from the coach.

Prediction (4.3). `belief(time)` predicts everything to `time + latency`, the moment the
decision takes effect: the own pose from the last commanded velocity, reached with a first-order
lag (an approximate motion model of the drive), the ball with constant velocity slowed by rolling
friction (a ball in the robot's mouth moves with the robot), obstacles with constant velocity.
"""

from __future__ import annotations

import logging
import math
import time
from collections import deque
from dataclasses import dataclass

import numpy as np

from robot_agent.interfaces import (
    BallBelief,
    DriveCommand,
    ObstacleBelief,
    Odometry,
    TeamInfo,
    VisualObservation,
    WorldBelief,
    WorldModel,
)
from robot_agent.world_model.localization import LineLocalizer, goal_bearing_error
from robot_agent.world_model.prediction import limit_change, own_motion, predict_teammates, roll
from shared.geometry import BALL, FIELD, ROBOT, FieldGeometry

log = logging.getLogger(__name__)

_TWO_PI = 2.0 * math.pi


def _wrap(a: float) -> float:
    return (a + math.pi) % _TWO_PI - math.pi


# Symmetric 3x3 matrices (the pose covariance and information) as tuples of their upper
# triangle (m00, m01, m02, m11, m12, m22): plain floats are much cheaper than numpy at this size.
_S3 = tuple[float, float, float, float, float, float]


def _inv_sym3(a00: float, a01: float, a02: float, a11: float, a12: float, a22: float) -> _S3:
    """Inverse of a symmetric 3x3 matrix, by its cofactors."""
    c00, c01, c02 = a11 * a22 - a12 * a12, a02 * a12 - a01 * a22, a01 * a12 - a02 * a11
    det = a00 * c00 + a01 * c01 + a02 * c02
    if abs(det) < 1e-300:
        raise np.linalg.LinAlgError("singular 3x3 matrix")
    k = 1.0 / det
    return (c00 * k, c01 * k, c02 * k, (a00 * a22 - a02 * a02) * k, (a01 * a02 - a00 * a12) * k, (a00 * a11 - a01 * a01) * k)


# 2x2 matrices as tuples (a00, a01, a10, a11), for the ball filter's block algebra
_M2 = tuple[float, float, float, float]


def _mul2(a: _M2, b: _M2) -> _M2:
    return (a[0] * b[0] + a[1] * b[2], a[0] * b[1] + a[1] * b[3], a[2] * b[0] + a[3] * b[2], a[2] * b[1] + a[3] * b[3])


def _inv2(a: _M2) -> _M2:
    det = a[0] * a[3] - a[1] * a[2]
    if abs(det) < 1e-300:
        raise np.linalg.LinAlgError("singular 2x2 matrix")
    k = 1.0 / det
    return (a[3] * k, -a[1] * k, -a[2] * k, a[0] * k)


def _t2(a: _M2) -> _M2:
    return (a[0], a[2], a[1], a[3])


@dataclass(frozen=True)
class SimpleWorldModelParams:
    """Every tuning constant of the simple world model (SI units)."""

    # line map (distance lookup grid)
    grid_resolution: float = 0.05  # m per cell
    grid_margin: float = 2.0  # m beyond the outer lines (the field's border is 1 m)
    # pose fit, eq. (1)
    fit_iterations: int = 3  # at most; stops earlier when a step is small
    cauchy_scale: float = 0.15  # m, scale of the Cauchy M-estimator rho
    line_sigma: float = 0.1  # m, error of one white point against the model
    max_effective_points: float = 30.0  # a frame's points are not independent: cap their weight
    min_points: int = 8  # fewer white points than this: no correction
    # a collision (or strong slippage) moves the robot more than the odometry model allows:
    # when fewer than `bump_inliers` of the points fit the prediction, the prior is widened
    bump_inliers: float = 0.8
    bump_sigma_xy: float = 0.3  # m
    bump_sigma_phi: float = 0.15  # rad
    bump_cauchy_scale: float = 0.5  # m, first iteration's kernel (narrowed by 0.6 per step)
    fit_iterations_bumped: int = 6
    inlier_distance: float = 0.2  # m, for the quality measure
    # odometry slippage model: standard deviation per second of driving
    odo_trans_noise: float = 0.12  # relative to the speed
    odo_trans_noise_min: float = 0.01  # m/s
    odo_rot_noise: float = 0.1  # relative to |omega|
    odo_rot_noise_trans: float = 0.05  # rad/s per m/s of speed
    odo_rot_noise_min: float = 0.01  # rad/s
    # wheel slip: a robot pushing against another spins its wheels, and the encoders report
    # motion that did not happen - a bias, not noise, which the noise model above cannot hold.
    # The camera's corrections show it: their rate (smoothed over frames) beyond what the
    # noise of a frame's fit makes is added to the motion noise, so that the lines, not the
    # encoders, keep the pose while it lasts.
    slip_smoothing: float = 0.3  # weight of the newest frame's correction rate
    slip_deadband_xy: float = 0.3  # m/s of correction rate that noise and scale errors make
    slip_deadband_phi: float = 0.15  # rad/s
    slip_turn: float = 0.5  # rad/s of heading noise per m/s of slip: the same wheels turn the robot
    initial_sigma_xy: float = 0.1  # m, after reset_pose
    initial_sigma_phi: float = 0.05  # rad
    max_sigma_xy: float = 2.0  # m, the covariance is not grown beyond this
    max_sigma_phi: float = 0.5  # rad
    history_length: float = 1.0  # s of poses kept for delayed observations
    quality_smoothing: float = 0.15  # weight of the newest frame in the quality average
    lost_below: float = 0.35  # quality under which the robot counts as lost ...
    found_above: float = 0.55  # ... until it is above this again
    relocalize_after: float = 1.0  # s lost: then the paper's global search looks for the pose
    # the coloured goals against the twin: the field is point-symmetric, so white points alone
    # cannot tell (x, y, phi) from (-x, -y, phi + pi); a robot pushed or lost near the centre can
    # end up tracking the twin. If the goals are seen this far off where the estimate expects them
    mirror_error: float = 1.2  # rad ...
    mirror_match: float = 0.5  # ... and within this of where the twin expects them ...
    mirror_frames: int = 10  # ... in this many frames with goals in a row: flip to the twin
    # the goals seen beside where both the estimate and its twin expect them (beyond the goal's
    # own angular half-width) in this many frames with goals in a row: the lines fit a wrong pose
    # (near the centre circle a turn about the field's centre changes little of what the camera
    # sees), so the pose counts as lost and the global search looks for it at once
    goals_lost_error: float = 0.5  # rad
    goals_lost_frames: int = 10
    goals_lost_hold: float = 3.0  # s the local fit cannot find such a pose again (the search can)
    # ball filter
    ball_accel_noise: float = 4.0  # m/s^2 (friction, bumps, dribbling)
    # a ball changes its velocity at once only where it touches a robot (a kick, a deflection, a
    # block): there the filter lets the velocity follow the sightings within a few frames
    # instead of the half second that `ball_accel_noise` takes to turn a ball round
    ball_contact_distance: float = 0.6  # m between the ball's and a robot's centre (this robot or an obstacle track)
    ball_contact_accel_noise: float = 40.0  # m/s^2 there, for a sighting that misfits ...
    ball_contact_gate: float = 4.0  # ... by this chi^2 (2 dof; 14 % of the sightings of a ball that does not change)
    ball_range_noise_base: float = 0.02  # m; sigma_r = base + quad * d^2 (camera resolution)
    ball_range_noise_quad: float = 0.012
    ball_bearing_noise: float = 0.015  # rad
    ball_gate: float = 16.0  # chi^2 (2 dof) beyond which an observation does not fit the track
    ball_gate_unsure: float = 4.0  # the same for sightings with a vision confidence below 1
    ball_restart_speed: float = 10.0  # m/s: two observations further apart are not one ball
    ball_restart_sigma_v: float = 3.0  # m/s, prior spread of a restarted track's velocity
    ball_new_track_speed: float = 3.0  # m/s: two sightings confirming a new track are this close
    ball_confirm_window: float = 0.15  # s within which a held-back sighting can be confirmed
    ball_track_timeout: float = 1.0  # s: an own track older than this restarts on a new sighting
    ball_rolling_decel: float = 0.4  # m/s^2, rolling friction for the prediction
    ball_own_timeout: float = 0.5  # s without own sighting before the team's ball is preferred
    ball_confidence_tau: float = 1.5  # s: confidence decays as exp(-age / tau)
    ball_forget: float = 8.0  # s: an older own ball (and no team ball) is "none"
    team_ball_confidence: float = 0.7  # trust in the team's ball relative to an own sighting
    # obstacles
    obstacle_gate: float = 0.8  # m
    obstacle_alpha: float = 0.4  # alpha-beta filter gains (per 30 Hz frame)
    obstacle_beta: float = 0.05
    obstacle_timeout: float = 0.6  # s unseen before a track is dropped
    obstacle_min_hits: int = 2  # sightings before a track is believed
    obstacle_min_radius: float = 0.2
    obstacle_max_radius: float = 0.35
    # prediction, paper 4.3
    motion_lag: float = 0.12  # s, first-order time constant: commanded -> actual velocity ...
    max_accel: float = 3.5  # m/s^2 ... changing by at most this (the wheels' traction)
    command_timeout: float = 0.5  # s: an older command is not used for the prediction
    prediction_steps: int = 4
    max_prediction: float = 1.0  # s
    # ball possession (the mouth, paper fig. 2), judged on the robocentric sighting: a ball held
    # by the dribbler keeps its place relative to the robot however the filter lags
    possession_near: float = ROBOT.mouth_distance - 0.05  # m, ball centre ahead of the robot centre
    possession_far: float = ROBOT.mouth_distance + 0.05  # ... to become "in possession"
    possession_keep: float = ROBOT.mouth_distance + 0.08  # ... to stay so (hysteresis)
    possession_half_angle: float = ROBOT.mouth_half_angle
    possession_max_age: float = 0.2  # s since that sighting


# ----------------------------------------------------------------------------------------------
# The line map: signed distance to the tangent line of the nearest marking, on a grid
# ----------------------------------------------------------------------------------------------

_MAPS: dict[tuple[FieldGeometry, float, float], "LineMap"] = {}


class LineMap:
    """Grid over the field (plus margin). Column i of `table` holds, for cell i, (n_x, n_y, c):
    the unit normal n and offset c of the tangent line of the marking nearest to the cell centre,
    oriented so that n . q - c is the distance of the cell centre to it. For a point q in the
    cell, n . q - c is its signed distance to that tangent: the d of eq. (1), linear in q."""

    def __init__(self, field: FieldGeometry, resolution: float, margin: float) -> None:
        self.res = resolution
        self.x0 = -field.half_length - margin
        self.y0 = -field.half_width - margin
        self.nx = int(math.ceil((field.length + 2 * margin) / resolution))
        self.ny = int(math.ceil((field.width + 2 * margin) / resolution))
        xs = self.x0 + (np.arange(self.nx) + 0.5) * resolution
        ys = self.y0 + (np.arange(self.ny) + 0.5) * resolution
        qx, qy = (a.ravel() for a in np.meshgrid(xs, ys, indexing="ij"))  # flat index ix*ny + iy
        best = np.full(qx.shape, np.inf)
        mx = np.zeros_like(qx)
        my = np.zeros_like(qx)
        fnx = np.zeros_like(qx)  # fallback normal for cells centred on a line
        fny = np.zeros_like(qx)
        segs, arcs = field.lines()
        for s in segs:
            ex, ey = s.x1 - s.x0, s.y1 - s.y0
            ln2 = ex * ex + ey * ey
            u = np.clip(((qx - s.x0) * ex + (qy - s.y0) * ey) / ln2, 0.0, 1.0)
            px, py = s.x0 + u * ex, s.y0 + u * ey
            d = np.hypot(qx - px, qy - py)
            upd = d < best
            best[upd], mx[upd], my[upd] = d[upd], px[upd], py[upd]
            ln = math.sqrt(ln2)
            fnx[upd], fny[upd] = -ey / ln, ex / ln
        for a in arcs:
            ang = np.arctan2(qy - a.cy, qx - a.cx)
            span = a.a1 - a.a0
            rel = (ang - a.a0) % _TWO_PI
            if span < _TWO_PI - 1e-9:  # outside the arc: the nearer end point
                outside = rel > span
                to_end = rel - span
                to_start = _TWO_PI - rel
                rel = np.where(outside, np.where(to_end < to_start, span, 0.0), rel)
            ang = a.a0 + rel
            px, py = a.cx + a.r * np.cos(ang), a.cy + a.r * np.sin(ang)
            d = np.hypot(qx - px, qy - py)
            upd = d < best
            best[upd], mx[upd], my[upd] = d[upd], px[upd], py[upd]
            fnx[upd], fny[upd] = np.cos(ang[upd]), np.sin(ang[upd])
        dx, dy = qx - mx, qy - my
        on = best < 1e-9
        with np.errstate(invalid="ignore", divide="ignore"):
            nxv = np.where(on, fnx, dx / best)
            nyv = np.where(on, fny, dy / best)
        # (3, cells): rows n_x, n_y, c, so that a fit gathers a frame's cells straight into its rows
        self.table = np.stack([nxv, nyv, nxv * mx + nyv * my])
        self.hi = np.array([self.nx - 1, self.ny - 1])
        self.hi_col = self.hi[:, None].astype(float)  # for clamping grid coordinates, one per row
        self.strides = np.array([self.ny, 1])

    @staticmethod
    def for_field(field: FieldGeometry, resolution: float, margin: float) -> "LineMap":
        key = (field, resolution, margin)
        m = _MAPS.get(key)
        if m is None:
            t0 = time.perf_counter()
            m = _MAPS[key] = LineMap(field, resolution, margin)
            log.debug("line map %dx%d built in %.0f ms", m.nx, m.ny, (time.perf_counter() - t0) * 1e3)
        return m

    def distance(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Unsigned distance of points to the nearest marking (within a cell's tangent)."""
        ix = ((x - self.x0) / self.res).astype(np.intp)
        iy = ((y - self.y0) / self.res).astype(np.intp)
        np.minimum(np.maximum(ix, 0, out=ix), self.nx - 1, out=ix)  # ufuncs: np.clip's wrapper costs more
        np.minimum(np.maximum(iy, 0, out=iy), self.ny - 1, out=iy)
        nx, ny, c = self.table.take(ix * self.ny + iy, axis=1)
        return np.abs(nx * x + ny * y - c)


# ----------------------------------------------------------------------------------------------


@dataclass(slots=True, eq=False)
class _Track:
    """An obstacle track in the team frame (equal only to itself: two tracks at the same place
    are two tracks)."""

    x: float
    y: float
    vx: float
    vy: float
    t: float
    radius: float
    hits: int


class SimpleWorldModel(WorldModel):
    """See the module docstring.

    `rng` is accepted for a uniform constructor signature of world models; this filter is
    deterministic and does not use it. `latency` (s) is how far beyond the `time` passed to
    `belief` the picture is predicted: the part of the time from the decision until the drivers'
    command takes effect (motor board period, actuator latency, motor response; 0.1 s in the
    simulator) that the caller has not already added to `time`. The control loop calls
    `belief(data.time + robot.prediction_s)` (0.1 s by default), hence the default 0 here; a
    caller passing the cycle's own time should set about 0.1. The camera's latency is never to
    be included: it is known from `VisualObservation.capture_time`. `number` is the own shirt
    number, to leave oneself out of the team-mates the coach reports.
    """

    def __init__(
        self,
        rng: np.random.Generator | None = None,
        latency: float = 0.0,
        params: SimpleWorldModelParams | dict = SimpleWorldModelParams(),
        number: int | None = None,
        field: FieldGeometry = FIELD,
    ) -> None:
        if isinstance(params, dict):  # from a configuration file
            params = SimpleWorldModelParams(**params)
        self.params = params
        self.latency = latency
        self.number = number
        self.field = field
        self.map = LineMap.for_field(field, params.grid_resolution, params.grid_margin)
        p = params
        self._k2 = p.cauchy_scale * p.cauchy_scale
        self._max_var_xy, self._max_var_phi = p.max_sigma_xy**2, p.max_sigma_phi**2
        # pose track: current pose at the time of the last odometry, and its history
        self._t: float | None = None
        self._x = self._y = self._phi = 0.0
        self._odo = (0.0, 0.0, 0.0)  # last robot-frame velocity: the encoders', traction-limited
        self._vw: tuple[float, float] | None = None  # the same translation in the team frame
        self._slip = (0.0, 0.0, 0.0)  # the camera's correction rate (team frame, m/s and rad/s), smoothed
        self._slip_t: float | None = None  # capture time of the last fit
        self._P: _S3 = (p.initial_sigma_xy**2, 0.0, 0.0, p.initial_sigma_xy**2, 0.0, p.initial_sigma_phi**2)  # pose covariance
        self._hist: deque[list[float]] = deque(maxlen=max(8, int(p.history_length * 60)))
        self._quality = 1.0
        self._lost = False
        self.last_fit_points = 0
        self.last_fit_inliers = 0.0
        self._line_world: np.ndarray | None = None
        # ball track (team frame), time of its state
        # constant-velocity state [x, y, vx, vy]; covariance in 2x2 blocks [[A, B], [B^T, C]]
        # (A: position, C: velocity)
        self._bx: list[float] | None = None
        self._bA: _M2 = (0.0, 0.0, 0.0, 0.0)
        self._bB: _M2 = (0.0, 0.0, 0.0, 0.0)
        self._bC: _M2 = (0.0, 0.0, 0.0, 0.0)
        self._bt = -math.inf  # time of the track's state (capture time of the last sighting)
        self._bz = BALL.radius
        self._b_seen = -math.inf  # capture time of the last accepted own sighting
        self._b_conf = 1.0
        self._b_pending: tuple[float, float, float] | None = None  # x, y, t of a held-back sighting
        self._b_rel: tuple[float, float, float] | None = None  # last trusted sighting, robocentric, and its time
        self._possession = False
        self.ball_restarts = 0  # tracks (re)started from two sightings
        self.ball_held_back = 0  # sightings that did not fit the track (kept back for the next)
        # obstacles and team
        self._tracks: list[_Track] = []
        self._team = TeamInfo()
        self._cmd: tuple[float, float, float] | None = None
        self._cmd_t = -math.inf
        self._reset_time = -math.inf
        self._own_goal: str | None = None  # colour of the goal this robot defends
        self._mirror_votes = 0
        self._goal_votes = 0
        self._hold_lost_since: float | None = None  # lost by the goals: since (capture time; -inf: from the next frame)
        self.flips = 0  # mirrored estimates turned to their twin by the goals
        self._lost_since: float | None = None  # capture time from which the pose was lost
        self._reloc: LineLocalizer | None = None  # the global search while lost (made on first need)
        self.relocalizations = 0

    # ------------------------------------------------------------------------------------------
    def note_own_goal(self, colour: str) -> None:
        self._own_goal = colour

    def reset_pose(self, x: float, y: float, phi: float) -> None:
        p = self.params
        self._x, self._y, self._phi = float(x), float(y), _wrap(float(phi))
        self._P = (p.initial_sigma_xy**2, 0.0, 0.0, p.initial_sigma_xy**2, 0.0, p.initial_sigma_phi**2)
        self._hist.clear()
        if self._t is not None:
            self._hist.append([self._t, self._x, self._y, self._phi])
        self._quality, self._lost = 1.0, False
        self._goal_votes, self._hold_lost_since = 0, None
        self._slip, self._slip_t = (0.0, 0.0, 0.0), None
        self._tracks.clear()
        # images taken before the robot was carried here show the old place: not to be used
        self._reset_time = self._t if self._t is not None else -math.inf

    def note_command(self, command: DriveCommand, time: float) -> None:
        self._cmd = (command.vx, command.vy, command.omega)
        self._cmd_t = time

    # ------------------------------------------------------------------------------------------
    def update(self, odometry: Odometry, observation: VisualObservation | None, team: TeamInfo) -> None:
        self._integrate(odometry)
        self._team = team
        if observation is None or observation.capture_time <= self._reset_time:
            return
        tc = observation.capture_time
        xc, yc, phic = self._pose_at(tc)
        pts = observation.line_points
        n = pts.shape[0]
        if n:
            S = np.empty((3, n))  # homogeneous robocentric points, one per column: sx, sy, 1
            S[:2] = pts.T
            S[2] = 1.0
            if n >= self.params.min_points:
                xf, yf, phif = self._fit(S, xc, yc, phic)
                self._note_slip(tc, xf - xc, yf - yc, _wrap(phif - phic))
                self._apply_correction(tc, xc, yc, phic, xf, yf, phif)
                xc, yc, phic = xf, yf, phif
        if observation.goals and self._own_goal is not None:
            twin = self._check_goals(xc, yc, phic, observation.goals)
            if twin is not None:
                self._apply_correction(tc, xc, yc, phic, *twin)
                xc, yc, phic = twin
        found = self._relocalize(tc, xc, yc, phic, observation)
        if found is not None:
            self._apply_correction(tc, xc, yc, phic, *found)
            xc, yc, phic = found

        c, s = math.cos(phic), math.sin(phic)
        if n:  # the world points, (n, 2): the transpose of their x and y rows
            self._line_world = np.dot(np.array([c, -s, xc, s, c, yc]).reshape(2, 3), S).T
        if observation.balls:
            b = observation.balls[0]
            self._ball_update(tc, xc, yc, c, s, b.x, b.y, b.z, b.confidence)
            if b.confidence >= 1.0 or self._b_seen == tc:
                self._possession_update(b.x, b.y)
                self._b_rel = (b.x, b.y, tc)
        self._obstacles_update(tc, xc, yc, c, s, observation)

    # --- self-localization --------------------------------------------------------------------
    def _relocalize(self, tc: float, x: float, y: float, phi: float, obs: VisualObservation) -> tuple[float, float, float] | None:
        """A pose far off cannot be pulled back by the local fit: after `relocalize_after` s
        lost, the global search of the paper's localizer (`LineLocalizer`, spread over cycles,
        the coloured goals against the twin) runs on the frames' white points and odometry until
        it finds the pose, which it returns (at the capture time tc); None meanwhile."""
        p = self.params
        if not self._lost:
            self._lost_since = None
            if self._reloc is not None and self._reloc.searching:  # found by the local fit: drop the search
                self._reloc.reset(x, y, phi)
            return None
        if self._lost_since is None:
            self._lost_since = tc
        if self._hold_lost_since is not None:
            if self._hold_lost_since == -math.inf:
                self._hold_lost_since = tc
            elif tc - self._hold_lost_since > p.goals_lost_hold:  # the search did not find it: the fit may again
                self._hold_lost_since = None
        if tc - self._lost_since < p.relocalize_after:
            return None
        loc = self._reloc
        if loc is None:
            loc = self._reloc = LineLocalizer(field=self.field)
        if not loc.searching and not loc.lost:  # a new search, from here
            loc.reset(x, y, phi)
            loc.start_search(hold=self._hold_lost_since is not None)
        vx, vy, om = self._odo
        loc.predict(tc, vx, vy, om)
        goals = [(g.colour == self._own_goal, g.bearing) for g in obs.goals] if self._own_goal and obs.goals else None
        loc.correct(tc, obs.line_points, goals)
        if loc.lost or loc.searching:
            return None
        self._P = (p.initial_sigma_xy**2, 0.0, 0.0, p.initial_sigma_xy**2, 0.0, p.initial_sigma_phi**2)
        self._quality, self._lost, self._lost_since, self._hold_lost_since = loc.quality, False, None, None
        self.relocalizations += 1
        log.info("pose found by the global search: (%.2f, %.2f, %.2f)", *loc.pose)
        return loc.pose

    def _check_goals(self, x: float, y: float, phi: float, goals: tuple) -> tuple[float, float, float] | None:
        """The twin (-x, -y, phi + pi), if the goals have been seen where it, not the estimate,
        expects them for `mirror_frames` frames in a row; else None. Seen beside where both
        expect them for `goals_lost_frames` frames: the pose is lost (and held so, see
        `_relocalize`)."""
        p = self.params
        twin = (-x, -y, _wrap(phi + math.pi))
        seen = [(g.colour == self._own_goal, g.bearing) for g in goals]  # (own goal, bearing)
        f = self.field
        if goal_bearing_error(f, x, y, phi, seen) > p.mirror_error and goal_bearing_error(f, *twin, seen) < p.mirror_match:
            self._mirror_votes += 1
        else:
            self._mirror_votes = 0
        if (not self._lost and goal_bearing_error(f, x, y, phi, seen, True) > p.goals_lost_error
                and goal_bearing_error(f, *twin, seen, True) > p.goals_lost_error):
            self._goal_votes += 1
            if self._goal_votes >= p.goals_lost_frames:
                self._goal_votes = 0
                self._lost = True
                self._lost_since = self._hold_lost_since = -math.inf  # the search starts at once
                log.warning("pose lost: the goals are not where it expects them (%.2f, %.2f, %.2f)", x, y, phi)
        else:
            self._goal_votes = 0
        if self._mirror_votes < p.mirror_frames:
            return None
        self._mirror_votes = 0
        self.flips += 1
        log.warning("mirrored pose: the goals say the twin (%.2f, %.2f, %.2f)", *twin)
        return twin

    def _note_slip(self, tc: float, dx: float, dy: float, dphi: float) -> None:
        """Smooth the rate of the camera's corrections (the fit's pose at the capture time less
        the track's), the measure of wheel slip that `_integrate` turns into motion noise."""
        last, self._slip_t = self._slip_t, tc
        if last is None or self._lost:
            return
        dt = tc - last
        if not 0.0 < dt <= 0.2:
            return
        a = self.params.slip_smoothing
        sx, sy, sp = self._slip
        self._slip = ((1.0 - a) * sx + a * dx / dt, (1.0 - a) * sy + a * dy / dt, (1.0 - a) * sp + a * dphi / dt)

    def _body_velocity(self, odo: Odometry, dt: float | None) -> tuple[float, float, float]:
        """The robot-frame velocity the body has: the encoders' (their wheel speeds), but
        changing by at most `max_accel` (in the team frame). Wheels that the motors spin up or
        brake faster than the carpet's traction allows slip: braking hard from 2 m/s, the
        encoders read 0.2 m/s after 0.1 s while the body still makes 1.6 m/s (simulator), and a
        kick or a shot taking the robot's motion off the encoders' missed by that much."""
        c, s = math.cos(self._phi), math.sin(self._phi)
        wx, wy = c * odo.vx - s * odo.vy, s * odo.vx + c * odo.vy
        if self._vw is not None and dt is not None:
            wx, wy = limit_change(self._vw[0], self._vw[1], wx, wy, self.params.max_accel * dt)
        self._vw = (wx, wy)
        return c * wx + s * wy, -s * wx + c * wy, odo.omega

    def _integrate(self, odo: Odometry) -> None:
        p = self.params
        t = odo.time
        if self._t is None:
            self._odo = self._body_velocity(odo, None)
            self._t = t
            self._hist.append([t, self._x, self._y, self._phi])
            return
        dt = t - self._t
        if dt <= 0.0:
            self._odo = (self._odo[0], self._odo[1], odo.omega)
            return
        gap = dt > 0.5
        if gap:  # a gap in the encoder stream: trust the motion only for a cycle
            log.debug("odometry gap of %.2f s", dt)
            dt = min(dt, 0.1)
        self._odo = vx, vy, om = self._body_velocity(odo, None if gap else dt)
        ph = self._phi + 0.5 * om * dt  # heading in the middle of the step
        c, s = math.cos(ph), math.sin(ph)
        dx, dy = (c * vx - s * vy) * dt, (s * vx + c * vy) * dt
        self._x += dx
        self._y += dy
        self._phi = _wrap(self._phi + om * dt)
        self._t = t
        self._hist.append([t, self._x, self._y, self._phi])
        # covariance: heading error moves the position; slippage noise grows with the motion
        speed = math.hypot(vx, vy)
        sx, sy, sp = self._slip
        slip_xy = max(0.0, math.hypot(sx, sy) - p.slip_deadband_xy)
        slip_phi = max(0.0, abs(sp) - p.slip_deadband_phi) + p.slip_turn * slip_xy
        st = (p.odo_trans_noise * speed + p.odo_trans_noise_min + slip_xy) * dt
        sr = (p.odo_rot_noise * abs(om) + p.odo_rot_noise_trans * speed + p.odo_rot_noise_min + slip_phi) * dt
        # P <- J P J^T + Q with J = d(pose')/d(pose) = [[1, 0, -dy], [0, 1, dx], [0, 0, 1]]
        a, b, c0, e, f, i = self._P
        p02, p12 = c0 - dy * i, f + dx * i
        p00 = a - dy * c0 - dy * p02 + st * st
        p01 = b - dy * f + dx * p02
        p11 = e + dx * f + dx * p12 + st * st
        p22 = i + sr * sr
        k = min(1.0, self._max_var_xy / max(p00, p11), self._max_var_phi / p22)
        self._P = (p00 * k, p01 * k, p02 * k, p11 * k, p12 * k, p22 * k)

    def _pose_at(self, t: float) -> tuple[float, float, float]:
        """The pose track at time t (interpolated in the history; extrapolated a little beyond)."""
        h = self._hist
        if not h or self._t is None:
            return self._x, self._y, self._phi
        if t >= h[-1][0]:
            dt = min(t - h[-1][0], 0.1)
            vx, vy, om = self._odo
            c, s = math.cos(self._phi), math.sin(self._phi)
            return self._x + (c * vx - s * vy) * dt, self._y + (s * vx + c * vy) * dt, _wrap(self._phi + om * dt)
        for i in range(len(h) - 1, 0, -1):
            t0 = h[i - 1][0]
            if t0 <= t:
                a, b = h[i - 1], h[i]
                f = (t - t0) / (b[0] - t0) if b[0] > t0 else 1.0
                return a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2]), _wrap(a[3] + f * _wrap(b[3] - a[3]))
        log.debug("observation %.3f s older than the pose history", h[0][0] - t)
        return h[0][1], h[0][2], h[0][3]

    def _fit(self, S: np.ndarray, x: float, y: float, phi: float) -> tuple[float, float, float]:
        """Gauss-Newton on eq. (1) with the odometry prior, from the pose (x, y, phi) and the
        homogeneous robocentric points `S` (3, n); updates P, quality and lost."""
        p = self.params
        m = self.map
        n = S.shape[1]
        # rows of B, per point: n_x, n_y, c of the nearest tangent (d = n . q - c), 1, the
        # residual r and d r / d phi: (w B) B^T holds J^T W J, the sum of weights, J^T W r
        # (J = d r / d(x, y, phi) = rows 0, 1, 5) and the weighted squared residual in one product
        B = np.empty((6, n))
        B[3] = 1.0
        nx, ny, r, rd = B[0], B[1], B[4], B[4:6]
        tmp = np.empty((2, n))
        w = tmp[0]
        inv = 1.0 / m.res
        gx0, gy0 = m.x0, m.y0
        P = self._P
        Pi = _inv_sym3(*P)
        x0, y0, phi0 = x, y, phi
        k2 = self._k2
        info = 1.0 / (p.line_sigma * p.line_sigma)
        inlier2 = p.inlier_distance * p.inlier_distance
        Ai = P
        r2 = None
        iterations = p.fit_iterations
        bumped = False
        it = 0
        while it < iterations:
            c, s = math.cos(phi), math.sin(phi)
            # W = T S: grid coordinates (gx, gy) of each point, and the world point q = p + R s
            # with d q / d phi = perp(R s) = (-(R s)_y, (R s)_x), as rows qx, -(R s)_y, qy, (R s)_x
            T = np.array([
                c * inv, -s * inv, (x - gx0) * inv,
                s * inv, c * inv, (y - gy0) * inv,
                c, -s, x,
                -s, -c, 0.0,
                s, c, y,
                c, -s, 0.0,
            ]).reshape(6, 3)
            W = np.dot(T, S)
            G = W[:2]
            np.fmax(G, 0.0, out=G)
            np.fmin(G, m.hi_col, out=G)
            cell = np.dot(m.strides, G.astype(np.intp))
            m.table.take(cell, axis=1, out=B[:3])  # n_x, n_y, c of the nearest tangent
            # (r, d r / d phi) = n_x (q_x, -(R s)_y) + n_y (q_y, (R s)_x) - (c, 0): the signed
            # distance r = n . q - c of eq. (1), and d r / d phi = n . perp(R s)
            np.multiply(W[2:4], nx, out=rd)
            np.multiply(W[4:6], ny, out=tmp)
            rd += tmp
            r -= B[2]
            r2 = r * r
            if it == 0:
                inl0 = float(np.count_nonzero(r2 < inlier2)) / n
                if inl0 < p.bump_inliers:
                    # the points do not fit the prediction: the robot was pushed or slipped more
                    # than the odometry model allows. Widen the prior and the robust kernel.
                    bumped = True
                    f = 1.0 - inl0 / p.bump_inliers
                    sb, sp = (f * p.bump_sigma_xy) ** 2, (f * p.bump_sigma_phi) ** 2
                    Pi = _inv_sym3(P[0] + sb, P[1], P[2], P[3] + sb, P[4], P[5] + sp)
                    iterations = p.fit_iterations_bumped
            kk = max(k2, (p.bump_cauchy_scale * 0.6**it) ** 2) if bumped else k2
            np.add(r2, kk, out=w)
            np.divide(kk, w, out=w)  # Cauchy weights: rho(d) = k^2/2 log(1 + d^2/k^2)
            H = np.dot(B * w, B.T).tolist()
            Hx, Hy, Hp = H[0], H[1], H[5]
            sw = H[3][3]
            scale = info * min(1.0, p.max_effective_points / sw) if sw > 0.0 else 0.0
            # the information matrix A = J^T W J scale + P^-1, and the gradient b of E
            Ai = _inv_sym3(
                Hx[0] * scale + Pi[0], Hx[1] * scale + Pi[1], Hx[5] * scale + Pi[2],
                Hy[1] * scale + Pi[3], Hy[5] * scale + Pi[4], Hp[5] * scale + Pi[5],
            )  # fmt: skip
            d0, d1, d2 = x - x0, y - y0, (phi - phi0 + math.pi) % _TWO_PI - math.pi  # wrapped
            b0 = Hx[4] * scale + Pi[0] * d0 + Pi[1] * d1 + Pi[2] * d2
            b1 = Hy[4] * scale + Pi[1] * d0 + Pi[3] * d1 + Pi[4] * d2
            b2 = Hp[4] * scale + Pi[2] * d0 + Pi[4] * d1 + Pi[5] * d2
            s0 = -(Ai[0] * b0 + Ai[1] * b1 + Ai[2] * b2)
            s1 = -(Ai[1] * b0 + Ai[3] * b1 + Ai[4] * b2)
            s2 = -(Ai[2] * b0 + Ai[4] * b1 + Ai[5] * b2)
            x += s0
            y += s1
            phi = (phi + s2 + math.pi) % _TWO_PI - math.pi  # wrapped
            it += 1
            if abs(s0) + abs(s1) < 0.005 and abs(s2) < 0.002 and (not bumped or it >= 3):
                break
        self._P = Ai  # the inverse of the curvature of E at the last step
        # quality: the share of points that fit the model (residuals of the last step)
        if it == 1:
            inl = inl0  # the same residuals
        else:
            inl = float(np.count_nonzero(r2 < inlier2)) / n if r2 is not None else 0.0
        self.last_fit_points, self.last_fit_inliers = n, inl
        a = p.quality_smoothing
        self._quality = (1.0 - a) * self._quality + a * inl
        if self._lost and self._quality > p.found_above and self._hold_lost_since is None:
            self._lost = False
            log.info("pose found again (quality %.2f)", self._quality)
        elif not self._lost and self._quality < p.lost_below:
            self._lost = True
            log.warning("pose lost (quality %.2f)", self._quality)
        return x, y, phi

    def _apply_correction(self, tc: float, xc: float, yc: float, phic: float, xf: float, yf: float, phif: float) -> None:
        """Move the pose track from time tc on rigidly so that its pose at tc becomes the fit."""
        dphi = _wrap(phif - phic)
        c, s = math.cos(dphi), math.sin(dphi)
        pi = math.pi
        for e in reversed(self._hist):
            if e[0] < tc:
                break
            ex, ey = e[1] - xc, e[2] - yc
            e[1], e[2], e[3] = xf + c * ex - s * ey, yf + s * ex + c * ey, (e[3] + dphi + pi) % _TWO_PI - pi  # wrapped
        ex, ey = self._x - xc, self._y - yc
        self._x, self._y, self._phi = xf + c * ex - s * ey, yf + s * ex + c * ey, _wrap(self._phi + dphi)

    # --- ball -------------------------------------------------------------------------------------
    def _ball_update(self, tc: float, px: float, py: float, c: float, s: float, bx: float, by: float, bz: float | None, conf: float) -> None:
        p = self.params
        zx, zy = px + c * bx - s * by, py + s * bx + c * by
        d = math.hypot(bx, by)
        # measurement covariance: range noise along the line of sight, bearing noise across it.
        # (The pose's own error is left out: it changes slowly, so it shifts the whole track
        # rather than adding noise from frame to frame, and would only make the filter sluggish.)
        sr = p.ball_range_noise_base + p.ball_range_noise_quad * d * d
        st2 = (p.ball_bearing_noise * d) ** 2
        if d > 1e-6:
            ux, uy = (zx - px) / d, (zy - py) / d
        else:
            ux, uy = 1.0, 0.0
        k = (sr * sr - st2) / max(conf, 0.1)
        st2 /= max(conf, 0.1)
        R = (st2 + k * ux * ux, k * ux * uy, k * ux * uy, st2 + k * uy * uy)
        self._bz = BALL.radius if bz is None else bz
        pend = self._b_pending
        new_track = self._bx is None or tc - self._b_seen > p.ball_track_timeout
        # does the held-back sighting confirm this one? A kicked ball may be fast; a ball that is
        # found anew is rarely, and two false balls seldom agree in time and place
        speed = p.ball_new_track_speed if new_track else p.ball_restart_speed
        agrees = (
            pend is not None
            and 0.0 < tc - pend[2] <= p.ball_confirm_window
            and math.hypot(zx - pend[0], zy - pend[1]) <= speed * (tc - pend[2]) + 3.0 * sr + 0.1
        )
        if new_track:
            # no current track: start one only when two sightings agree (a lone false ball is no ball)
            if agrees:
                self._ball_restart(tc, zx, zy, R, pend)  # type: ignore[arg-type]
            else:
                self._b_pending = (zx, zy, tc)
            return
        # prediction of the linear ball motion b(t) = b0 + v t (eq. (2)): F = [[I, dt I], [0, I]],
        # with white acceleration noise for friction, bumps and dribbling
        dt = tc - self._bt
        if dt < 0.0:
            dt = 0.0
        x, y, vx, vy = self._bx
        x, y = x + vx * dt, y + vy * dt
        n0, n1 = zx - x, zy - y
        A, B, C, Si, m2 = self._ball_predict(dt, R, n0, n1, p.ball_accel_noise)
        # a misfit where the ball may touch a robot: a touch, most likely - the velocity may
        # have changed at once (`ball_contact_accel_noise`)
        if m2 > p.ball_contact_gate and self._ball_at_robot(tc, x, y, px, py):
            A, B, C, Si, m2 = self._ball_predict(dt, R, n0, n1, p.ball_contact_accel_noise)
        # a sighting the vision is unsure of (a jump, a first sighting) must fit tightly
        if m2 > (p.ball_gate if conf >= 1.0 else p.ball_gate_unsure):
            # does not fit: kick, collision or a false ball. Restart from the latest two sightings
            # if the previous misfit agrees with this one, otherwise hold this one back.
            if agrees:
                self._ball_restart(tc, zx, zy, R, pend)  # type: ignore[arg-type]
            else:
                self._b_pending = (zx, zy, tc)
                self.ball_held_back += 1
            return
        Kt = _mul2(A, Si)  # gain: position rows ...
        Kb = _mul2(_t2(B), Si)  # ... and velocity rows
        self._bx = [
            x + Kt[0] * n0 + Kt[1] * n1,
            y + Kt[2] * n0 + Kt[3] * n1,
            vx + Kb[0] * n0 + Kb[1] * n1,
            vy + Kb[2] * n0 + Kb[3] * n1,
        ]
        KA, KB, KbB = _mul2(Kt, A), _mul2(Kt, B), _mul2(Kb, B)
        self._bA = (A[0] - KA[0], A[1] - KA[1], A[2] - KA[2], A[3] - KA[3])
        self._bB = (B[0] - KB[0], B[1] - KB[1], B[2] - KB[2], B[3] - KB[3])
        self._bC = (C[0] - KbB[0], C[1] - KbB[1], C[2] - KbB[2], C[3] - KbB[3])
        self._bt = tc
        self._b_seen = tc
        self._b_conf = conf
        self._b_pending = None

    def _ball_predict(self, dt: float, R: _M2, n0: float, n1: float, accel_noise: float) -> tuple[_M2, _M2, _M2, _M2, float]:
        """The track's covariance predicted `dt` ahead with white acceleration noise of
        `accel_noise` (blocks A, B, C), the inverse innovation covariance with the sighting's `R`
        and the innovation's (n0, n1) squared Mahalanobis distance."""
        (a0, a1, a2, a3), (b0, b1, b2, b3), (c0, c1, c2, c3) = self._bA, self._bB, self._bC
        q = accel_noise * accel_noise
        dt2 = dt * dt
        q11, q12, q22 = q * dt2 * dt2 / 4.0, q * dt2 * dt / 2.0, q * dt2
        # F P F^T + Q blockwise: A + dt (B + B^T) + dt^2 C + Q11, B + dt C + Q12, C + Q22
        A = (
            a0 + dt * (b0 + b0) + dt2 * c0 + q11,
            a1 + dt * (b1 + b2) + dt2 * c1,
            a2 + dt * (b2 + b1) + dt2 * c2,
            a3 + dt * (b3 + b3) + dt2 * c3 + q11,
        )
        B = (b0 + dt * c0 + q12, b1 + dt * c1, b2 + dt * c2, b3 + dt * c3 + q12)
        C = (c0 + q22, c1, c2, c3 + q22)
        Si = _inv2((A[0] + R[0], A[1] + R[1], A[2] + R[2], A[3] + R[3]))
        m2 = n0 * (Si[0] * n0 + Si[1] * n1) + n1 * (Si[2] * n0 + Si[3] * n1)
        return A, B, C, Si, m2

    def _ball_at_robot(self, tc: float, x: float, y: float, px: float, py: float) -> bool:
        """Whether the ball at (x, y) may touch a robot about capture time `tc`: this one at
        (px, py), or an obstacle track (predicted to `tc`), within `ball_contact_distance`."""
        lim = self.params.ball_contact_distance
        lim2 = lim * lim
        if (x - px) ** 2 + (y - py) ** 2 < lim2:
            return True
        for tr in self._tracks:
            dt = tc - tr.t
            ox, oy = tr.x + tr.vx * dt, tr.y + tr.vy * dt
            if (x - ox) ** 2 + (y - oy) ** 2 < lim2:
                return True
        return False

    def _possession_update(self, bx: float, by: float) -> None:
        p = self.params
        lateral = abs(by) <= bx * math.tan(p.possession_half_angle)
        far = p.possession_keep if self._possession else p.possession_far
        self._possession = lateral and p.possession_near <= bx <= far

    def _ball_restart(self, tc: float, zx: float, zy: float, R: _M2, pend: tuple[float, float, float]) -> None:
        """Start the track anew from the latest two sightings (paper 4.2.2). The velocity of
        their difference is shrunk towards zero by its noise (a ridge estimate with the prior
        velocity spread `ball_restart_sigma_v`): far, noisy sightings do not make a fast ball."""
        p = self.params
        dt = tc - pend[2]
        s0 = p.ball_restart_sigma_v**2
        nx, ny = 2.0 * R[0] / (dt * dt), 2.0 * R[3] / (dt * dt)  # variance of the difference velocity
        vx, vy = (zx - pend[0]) / dt * s0 / (s0 + nx), (zy - pend[1]) / dt * s0 / (s0 + ny)
        sp = math.hypot(vx, vy)
        vmax = p.ball_restart_speed
        if sp > vmax:
            vx, vy = vx * vmax / sp, vy * vmax / sp
        self._bx = [zx, zy, vx, vy]
        self._bA = R
        self._bB = (0.0, 0.0, 0.0, 0.0)
        self._bC = (s0 * nx / (s0 + nx), 0.0, 0.0, s0 * ny / (s0 + ny))
        self._bt = self._b_seen = tc
        self._b_conf = 1.0
        self._b_pending = None
        self.ball_restarts += 1

    # --- obstacles ----------------------------------------------------------------------------
    def _obstacles_update(self, tc: float, px: float, py: float, c: float, s: float, obs: VisualObservation) -> None:
        p = self.params
        tracks = self._tracks
        if not obs.obstacles:
            if tracks:
                self._tracks = [tr for tr in tracks if tc - tr.t <= p.obstacle_timeout]
            return
        # every track predicted to the capture time, (x, y, track), those not yet matched in
        # the order of the tracks; nearest neighbour within the gate (the first of equals)
        free = [(tr.x + tr.vx * (tc - tr.t), tr.y + tr.vy * (tc - tr.t), tr) for tr in tracks]
        gate2 = p.obstacle_gate * p.obstacle_gate
        r_min, r_max = p.obstacle_min_radius, p.obstacle_max_radius
        alpha, beta = p.obstacle_alpha, p.obstacle_beta
        for o in obs.obstacles:
            ox, oy = o.x, o.y
            wx, wy = px + c * ox - s * oy, py + s * ox + c * oy
            rad = o.width / 2.0
            if rad < r_min:
                rad = r_min
            if rad > r_max:
                rad = r_max
            best, bd = None, gate2
            for cand in free:
                dx, dy = cand[0] - wx, cand[1] - wy
                d2 = dx * dx + dy * dy
                if d2 < bd:
                    best, bd = cand, d2
            if best is None:
                tracks.append(_Track(wx, wy, 0.0, 0.0, tc, rad, 1))
                continue
            free.remove(best)
            qx, qy, tr = best
            dt = tc - tr.t
            if dt > 1e-6:
                ex, ey = wx - qx, wy - qy
                vx, vy = tr.vx, tr.vy
                tr.x += vx * dt + alpha * ex
                tr.y += vy * dt + alpha * ey
                vx += beta * ex / dt
                vy += beta * ey / dt
                sp = math.hypot(vx, vy)
                if sp > 4.0:  # no robot is that fast: a mismatch, not a motion
                    vx, vy = vx * 4.0 / sp, vy * 4.0 / sp
                tr.vx, tr.vy = vx, vy
            tr.t = tc
            if tr.hits <= 1 or rad > tr.radius:
                tr.radius = rad
            tr.hits += 1
        self._tracks = [tr for tr in tracks if tc - tr.t <= p.obstacle_timeout]

    # --- the belief ---------------------------------------------------------------------------
    def belief(self, time: float) -> WorldBelief:
        p = self.params
        now = self._t if self._t is not None else time
        tp = time + self.latency  # the moment the decision takes effect
        h = min(max(tp - now, 0.0), p.max_prediction)
        # own motion: the commanded velocity, reached with a first-order lag (paper 4.3)
        v0x, v0y, w0 = self._odo
        if self._cmd is not None and time - self._cmd_t <= p.command_timeout:
            cx, cy, cw = self._cmd
        else:
            cx, cy, cw = v0x, v0y, w0
        x, y, phi, vx, vy, om = own_motion(self._x, self._y, self._phi, (v0x, v0y, w0), (cx, cy, cw), h, p.prediction_steps, p.motion_lag, p.max_accel)
        phi = _wrap(phi)
        c, s = math.cos(phi), math.sin(phi)
        tvx, tvy = c * vx - s * vy, s * vx + c * vy

        ball, possession = self._ball_belief(time, tp, now, x, y, phi, tvx, tvy, om)

        obstacles = []
        min_hits = p.obstacle_min_hits
        for tr in self._tracks:
            if tr.hits >= min_hits:
                ht = tp - tr.t  # constant velocity, for half a second at most
                if ht > 0.5:
                    ht = 0.5
                obstacles.append(ObstacleBelief(tr.x + tr.vx * ht, tr.y + tr.vy * ht, tr.vx, tr.vy, tr.radius))
        teammates = predict_teammates(self._team, self.number, tp)
        sxx, syy = self._P[0], self._P[3]
        quality = max(0.0, min(1.0, self._quality)) * max(0.0, 1.0 - math.sqrt(sxx + syy))
        return WorldBelief(
            time=tp,
            x=x,
            y=y,
            phi=phi,
            vx=tvx,
            vy=tvy,
            omega=om,
            pose_quality=quality,
            lost=self._lost,
            ball=ball,
            obstacles=tuple(obstacles),
            teammates=teammates,
            ball_possession=possession,
            line_points_world=self._line_world,
        )

    def _roll(self, x: float, y: float, vx: float, vy: float, dt: float) -> tuple[float, float, float, float]:
        return roll(x, y, vx, vy, dt, self.params.ball_rolling_decel)

    def _ball_belief(
        self, time: float, tp: float, now: float, rx: float, ry: float, rphi: float, rvx: float, rvy: float, rom: float
    ) -> tuple[BallBelief, bool]:
        """The ball at `tp`; ages and confidences as of `time`; possession from the sighting
        relative to the latest sensor data (`now`)."""
        p = self.params
        own_age = time - self._b_seen
        team = self._team
        team_age = math.inf
        if team.ball is not None:
            team_age = team.ball_age + (time - team.received_time if team.received_time is not None else 0.0)
        rel = self._b_rel
        possession = self._possession and rel is not None and now - rel[2] <= p.possession_max_age
        if self._bx is not None and (own_age <= p.ball_own_timeout or (own_age <= p.ball_forget and own_age <= team_age)):
            bx, by, bvx, bvy = self._bx
            if possession:  # the ball moves with the robot (an interaction, paper 4.3)
                fx, fy = rel[0], rel[1]  # type: ignore[index]
                c2, s2 = math.cos(rphi), math.sin(rphi)
                x, y = rx + c2 * fx - s2 * fy, ry + s2 * fx + c2 * fy
                vx, vy = rvx - rom * (s2 * fx + c2 * fy), rvy + rom * (c2 * fx - s2 * fy)
            else:
                x, y, vx, vy = self._roll(bx, by, bvx, bvy, tp - self._bt)
            conf = self._b_conf * math.exp(-max(own_age, 0.0) / p.ball_confidence_tau)
            return BallBelief(x, y, self._bz, vx, vy, 0.0, conf, max(own_age, 0.0), "own"), possession
        if team.ball is not None and math.isfinite(team_age):
            tx, ty, tvx, tvy = team.ball
            x, y, vx, vy = self._roll(tx, ty, tvx, tvy, team_age + (tp - time))
            conf = p.team_ball_confidence * math.exp(-team_age / p.ball_confidence_tau)
            return BallBelief(x, y, BALL.radius, vx, vy, 0.0, conf, team_age, "team"), False
        if self._bx is not None:  # an old own ball: remembered, but not believed
            return BallBelief(self._bx[0], self._bx[1], BALL.radius, 0.0, 0.0, 0.0, 0.0, own_age, "none"), False
        return BallBelief(0.0, 0.0, BALL.radius, 0.0, 0.0, 0.0, 0.0, math.inf, "none"), False

    # --- for monitoring -----------------------------------------------------------------------
    @property
    def pose_covariance(self) -> np.ndarray:
        a, b, c, d, e, f = self._P
        return np.array([[a, b, c], [b, d, e], [c, e, f]])


def time_update(cycles: int = 1500, seed: int = 0) -> tuple[float, float]:
    """Mean CPU seconds of one `update` and of one `belief` while driving a circle with the
    detections camera and vision (their time is not included)."""
    from robot_agent.drivers.camera_model import DetectionCamera
    from robot_agent.vision.detections import DetectionVision
    from shared.simlink import CameraTruth

    cam = DetectionCamera(np.random.default_rng(seed))
    vis = DetectionVision()
    inputs = []
    for i in range(cycles):
        t = i / 30.0
        a = 0.4 * t
        pose = (3.0 * math.cos(a), 3.0 * math.sin(a), _wrap(a + math.pi / 2))
        robots = ((2.0, 1.0, 0.0), (-2.0, -1.0, 0.0), (0.0, 3.0, 0.0), (4.0, -2.0, 0.0))
        obs = vis.process(cam.capture(CameraTruth(t - 0.05, pose, (1.0, 0.5, BALL.radius), robots)))
        inputs.append((Odometry(t, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 1.2, 0.0, 0.4), obs))
    wm = SimpleWorldModel()
    wm.reset_pose(3.0, 0.0, math.pi / 2)
    team = TeamInfo()
    tu = tb = 0.0
    for odo, obs in inputs:
        t0 = time.process_time()
        wm.update(odo, obs, team)
        t1 = time.process_time()
        wm.belief(odo.time)
        tb += time.process_time() - t1
        tu += t1 - t0
    return tu / cycles, tb / cycles


if __name__ == "__main__":
    u, b = time_update()
    print(f"SimpleWorldModel.update: {u * 1e3:.3f} ms, belief: {b * 1e3:.3f} ms per cycle")
