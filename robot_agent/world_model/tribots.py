"""The paper's world model (4.2, 4.3), world model component "tribots": the estimators of this
package put together behind the `WorldModel` interface.

- Self-localization (4.2.1): `LineLocalizer` (eq. (1) minimised from the Kalman prediction,
  curvature as reliability, lost flag, global relocalization). It runs at the camera's capture
  time: the odometry of the wheel encoders is buffered, the localizer is advanced through it up
  to the capture time of each image and corrected with the image's white points; the pose of
  now is the localizer's pose carried forward by the odometry since then (the camera's latency,
  4.3). Egomotion (4.2.3): `EgomotionEstimator` over the localizer's poses; stuck detection:
  `StuckDetector` comparing odometry with egomotion.
- Ball (4.2.2): `BallEstimator` (windowed regression of eq. (2) with the kick/collision
  consistency check) over the own sightings in the team frame; on a robot with the stereo pair,
  while the ball flies, `Ball3DEstimator` over binocular and monocular sightings (ECM). Without
  own sightings for a while: the team's ball from the coach.
- Other robots (4.2.3): `ObstacleTracker` (constant velocity, optimal data association).
- Prediction (4.3): `belief(t)` predicts everything to t + latency, the moment the decision
  takes effect: the own pose with the last commanded velocity reached through a first-order lag
  of the drive, the ball with constant velocity slowed by rolling friction (a ball in the
  robot's mouth moves with the robot), the other robots with constant velocity.
"""

from __future__ import annotations

import logging
import math
from collections import deque
from dataclasses import dataclass, field, fields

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
from robot_agent.world_model.prediction import own_motion, predict_teammates, roll
from robot_agent.world_model.ball import Ball3DEstimator, Ball3DParams, BallEstimator, BallParams, range_sigma
from robot_agent.world_model.egomotion import EgomotionEstimator
from robot_agent.world_model.localization import LineLocalizer, LocalizationParams, wrap
from robot_agent.world_model.obstacles import ObstacleTracker
from robot_agent.world_model.stuck import StuckDetector
from shared.geometry import BALL, FIELD, ROBOT, FieldGeometry

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class TribotsWorldModelParams:
    localization: dict = field(default_factory=dict)  # overrides of LocalizationParams
    odometry_buffer: float = 1.0  # s of encoder readings kept for delayed images
    max_lag: float = 0.3  # s: the localizer follows the odometry at most this far behind
    ball_sigma_scale: float = 1.0  # on the range-dependent noise of a sighting
    unsure_sigma_factor: float = 2.5  # a sighting the vision is unsure of counts less
    ball_own_timeout: float = 0.5  # s without own sighting before the team's ball is preferred
    ball_confidence_tau: float = 1.5
    ball_forget: float = 8.0
    team_ball_confidence: float = 0.7
    ball_rolling_decel: float = 0.4  # m/s^2
    flight_window: float = 1.5  # s: a binocular sighting above the floor this recent: 3D estimate
    flight_min_height: float = 2.0 * BALL.radius  # m: the centre higher than this is flying
    stereo_camera: tuple[float, float, float] = (0.20, 0.0, 0.45)  # robot frame, of the goalkeeper's second camera
    motion_lag: float = 0.12  # s
    max_accel: float = 3.5  # m/s^2: the translation's change (the wheels' traction)
    command_timeout: float = 0.5
    prediction_steps: int = 4
    max_prediction: float = 1.0
    obstacle_max_prediction: float = 0.5
    possession_near: float = ROBOT.mouth_distance - 0.05
    possession_far: float = ROBOT.mouth_distance + 0.05
    possession_keep: float = ROBOT.mouth_distance + 0.08
    possession_half_angle: float = ROBOT.mouth_half_angle
    possession_max_age: float = 0.2


class TribotsWorldModel(WorldModel):
    def __init__(
        self,
        rng: np.random.Generator | None = None,
        latency: float = 0.0,
        params: TribotsWorldModelParams | dict | None = None,
        number: int | None = None,
        field: FieldGeometry = FIELD,
    ) -> None:
        if isinstance(params, dict):
            known = {f.name for f in fields(TribotsWorldModelParams)}
            bad = set(params) - known
            if bad:
                raise ValueError(f"unknown world model parameters: {sorted(bad)}")
            params = TribotsWorldModelParams(**params)
        self.params = p = params or TribotsWorldModelParams()
        self.latency = latency
        self.number = number
        self.loc = LineLocalizer(LocalizationParams(**p.localization) if p.localization else LocalizationParams(), rng=rng, field=field)
        self.ball2d = BallEstimator(BallParams())
        self.ball3d = Ball3DEstimator(Ball3DParams())
        self.ego = EgomotionEstimator()
        self.stuck = StuckDetector()
        self.obstacles = ObstacleTracker()
        self._odo: deque[tuple[float, float, float, float]] = deque()  # t, vx, vy, omega (robot frame)
        self._fed = -math.inf  # time up to which the localizer has had the odometry
        self._t: float | None = None
        self._x = self._y = self._phi = 0.0
        self._v = (0.0, 0.0, 0.0)
        self._team = TeamInfo()
        self._cmd: tuple[float, float, float] | None = None
        self._cmd_t = -math.inf
        self._reset_time = -math.inf
        self._line_world: np.ndarray | None = None
        self._b_seen = -math.inf
        self._b_conf = 1.0
        self._b_rel: tuple[float, float, float] | None = None
        self._possession = False
        self._flying_until = -math.inf
        self._own_goal: str | None = None
        self.reset_pose(0.0, 0.0, 0.0)

    # ------------------------------------------------------------------------------------------
    def reset_pose(self, x: float, y: float, phi: float) -> None:
        self.loc.reset(x, y, phi)
        self._x, self._y, self._phi = float(x), float(y), wrap(float(phi))
        self._odo.clear()
        self._fed = self._t if self._t is not None else -math.inf
        if self._t is not None:
            self.loc.predict(self._t, 0.0, 0.0, 0.0)
        self.ego.reset()
        self.obstacles.reset()
        self._reset_time = self._t if self._t is not None else -math.inf

    def note_own_goal(self, colour: str) -> None:
        self._own_goal = colour

    def note_command(self, command: DriveCommand, time: float) -> None:
        self._cmd = (command.vx, command.vy, command.omega)
        self._cmd_t = time

    # ------------------------------------------------------------------------------------------
    def _feed(self, until: float) -> None:
        """Advance the localizer through the buffered odometry up to time `until`."""
        loc = self.loc
        for t, vx, vy, om in self._odo:
            if t <= self._fed:
                continue
            if t > until:
                loc.predict(until, vx, vy, om)  # part of this reading's interval
                self._fed = until
                return
            loc.predict(t, vx, vy, om)
            self._fed = t
        if until > self._fed and self._odo:
            _, vx, vy, om = self._odo[-1]
            loc.predict(until, vx, vy, om)
            self._fed = until

    def update(self, odometry: Odometry, observation: VisualObservation | None, team: TeamInfo) -> None:
        p = self.params
        t = odometry.time
        self._team = team
        if self._t is not None and t <= self._t:
            t = self._t  # no going back in time
        else:
            self._odo.append((t, odometry.vx, odometry.vy, odometry.omega))
        self._t = t
        self._v = (odometry.vx, odometry.vy, odometry.omega)
        while self._odo and self._odo[0][0] < t - p.odometry_buffer:
            self._odo.popleft()
        if self._fed == -math.inf:
            self.loc.predict(t, 0.0, 0.0, 0.0)
            self._fed = t
        if observation is not None and observation.capture_time > self._reset_time:
            tc = observation.capture_time
            if tc > self._fed:
                self._feed(tc)
            tc = max(tc, self._fed) if tc < self._fed - 1e-9 else tc
            self._observe(tc, observation)
        if t - self._fed > p.max_lag:  # no images for a while: follow the odometry
            self._feed(t - p.max_lag)
        self._carry_forward(t)
        ego = self.ego.estimate(t)
        if ego is not None:
            self.stuck.update(t, odometry.vx, odometry.vy, odometry.omega, ego.vx, ego.vy, ego.omega, commanded=self._cmd)

    def _observe(self, tc: float, obs: VisualObservation) -> None:
        loc = self.loc
        pts = obs.line_points
        goals = [(g.colour == self._own_goal, g.bearing) for g in obs.goals] if self._own_goal and obs.goals else None
        if len(pts) or goals:
            loc.correct(tc, pts, goals)
        x, y, phi = loc.pose
        if not loc.lost and not loc.searching:
            self.ego.add(tc, x, y, phi)
        c, s = math.cos(phi), math.sin(phi)
        if len(pts):
            self._line_world = np.column_stack([x + c * pts[:, 0] - s * pts[:, 1], y + s * pts[:, 0] + c * pts[:, 1]])
        if obs.balls:
            self._ball_update(tc, x, y, c, s, obs.balls[0])
        self.obstacles.update(tc, [(x + c * o.x - s * o.y, y + s * o.x + c * o.y, o.width) for o in obs.obstacles])

    def _carry_forward(self, t: float) -> None:
        """The pose of now: the localizer's, moved on by the odometry it has not had yet."""
        x, y, phi = self.loc.pose
        last = self._fed
        for tt, vx, vy, om in self._odo:
            if tt <= last:
                continue
            dt = tt - last
            ph = phi + 0.5 * om * dt
            c, s = math.cos(ph), math.sin(ph)
            x += (c * vx - s * vy) * dt
            y += (s * vx + c * vy) * dt
            phi += om * dt
            last = tt
        self._x, self._y, self._phi = x, y, wrap(phi)

    # --- ball ---------------------------------------------------------------------------------
    def _ball_update(self, tc: float, x: float, y: float, c: float, s: float, b) -> None:
        p = self.params
        d = math.hypot(b.x, b.y)
        sigma = range_sigma(d) * p.ball_sigma_scale * (1.0 if b.confidence >= 1.0 else p.unsure_sigma_factor)
        wx, wy = x + c * b.x - s * b.y, y + s * b.x + c * b.y
        if b.z is not None:
            self.ball3d.add_bino(tc, wx, wy, b.z, sigma)
            if b.z > p.flight_min_height:
                self._flying_until = tc + p.flight_window
        elif self._flying_until > tc:
            cx, cy, cz = p.stereo_camera
            self.ball3d.add_mono_ground(tc, wx, wy, x + c * cx - s * cy, y + s * cx + c * cy, ROBOT.camera_height, 0.02)
        if b.z is None or b.z <= p.flight_min_height:
            self.ball2d.add(tc, wx, wy, sigma)
        self._b_seen = tc
        self._b_conf = b.confidence
        if b.confidence >= 1.0:
            self._b_rel = (b.x, b.y, tc)
            lateral = abs(b.y) <= b.x * math.tan(p.possession_half_angle)
            far = p.possession_keep if self._possession else p.possession_far
            self._possession = lateral and p.possession_near <= b.x <= far

    def _roll(self, x: float, y: float, vx: float, vy: float, dt: float) -> tuple[float, float, float, float]:
        return roll(x, y, vx, vy, dt, self.params.ball_rolling_decel)

    def _ball_belief(self, time: float, tp: float, rx: float, ry: float, rphi: float, rvx: float, rvy: float, rom: float) -> tuple[BallBelief, bool]:
        p = self.params
        own_age = time - self._b_seen
        team = self._team
        team_age = math.inf
        if team.ball is not None:
            team_age = team.ball_age + (time - team.received_time if team.received_time is not None else 0.0)
        rel = self._b_rel
        now = self._t if self._t is not None else time
        possession = self._possession and rel is not None and now - rel[2] <= p.possession_max_age
        est = self.ball2d.estimate(tp)
        if est is not None and (own_age <= p.ball_own_timeout or (own_age <= p.ball_forget and own_age <= team_age)):
            conf = self._b_conf * math.exp(-max(own_age, 0.0) / p.ball_confidence_tau)
            if possession:  # the ball moves with the robot (an interaction, 4.3)
                fx, fy = rel[0], rel[1]  # type: ignore[index]
                c2, s2 = math.cos(rphi), math.sin(rphi)
                return BallBelief(rx + c2 * fx - s2 * fy, ry + s2 * fx + c2 * fy, BALL.radius,
                                  rvx - rom * (s2 * fx + c2 * fy), rvy + rom * (c2 * fx - s2 * fy), 0.0, conf, max(own_age, 0.0), "own"), True
            if self._flying_until > now:
                e3 = self.ball3d.estimate(tp)
                if e3 is not None:
                    return BallBelief(e3.x, e3.y, max(e3.z, BALL.radius), e3.vx, e3.vy, e3.vz, conf, max(own_age, 0.0), "own"), False
            x0, y0, vx, vy = self.ball2d.estimate(self._b_seen)  # type: ignore[misc]
            x, y, vx, vy = self._roll(x0, y0, vx, vy, tp - self._b_seen)
            return BallBelief(x, y, BALL.radius, vx, vy, 0.0, conf, max(own_age, 0.0), "own"), False
        if team.ball is not None and math.isfinite(team_age):
            tx, ty, tvx, tvy = team.ball
            x, y, vx, vy = self._roll(tx, ty, tvx, tvy, team_age + (tp - time))
            conf = p.team_ball_confidence * math.exp(-team_age / p.ball_confidence_tau)
            return BallBelief(x, y, BALL.radius, vx, vy, 0.0, conf, team_age, "team"), False
        if est is not None:
            return BallBelief(est[0], est[1], BALL.radius, 0.0, 0.0, 0.0, 0.0, own_age, "none"), False
        return BallBelief(0.0, 0.0, BALL.radius, 0.0, 0.0, 0.0, 0.0, math.inf, "none"), False

    # --- the belief ---------------------------------------------------------------------------
    def belief(self, time: float) -> WorldBelief:
        p = self.params
        now = self._t if self._t is not None else time
        tp = time + self.latency
        h = min(max(tp - now, 0.0), p.max_prediction)
        v0x, v0y, w0 = self._v
        if self._cmd is not None and time - self._cmd_t <= p.command_timeout:
            cx, cy, cw = self._cmd
        else:
            cx, cy, cw = v0x, v0y, w0
        x, y, phi, vx, vy, om = own_motion(self._x, self._y, self._phi, (v0x, v0y, w0), (cx, cy, cw), h, p.prediction_steps, p.motion_lag, p.max_accel)
        phi = wrap(phi)
        c, s = math.cos(phi), math.sin(phi)
        tvx, tvy = c * vx - s * vy, s * vx + c * vy
        ball, possession = self._ball_belief(time, tp, x, y, phi, tvx, tvy, om)
        obstacles = tuple(
            ObstacleBelief(o.x, o.y, o.vx, o.vy, o.radius) for o in self.obstacles.tracks(min(tp, now + p.obstacle_max_prediction))
        )
        teammates = predict_teammates(self._team, self.number, tp)
        P = self.loc.covariance
        quality = max(0.0, min(1.0, self.loc.quality)) * max(0.0, 1.0 - math.sqrt(max(P[0, 0] + P[1, 1], 0.0)))
        return WorldBelief(
            time=tp, x=x, y=y, phi=phi, vx=tvx, vy=tvy, omega=om,
            pose_quality=quality, lost=self.loc.lost, ball=ball, obstacles=obstacles, teammates=teammates,
            ball_possession=possession, stuck=self.stuck.stuck, line_points_world=self._line_world,
        )  # fmt: skip
