"""Ball skills: get the ball from behind relative to a target (`ApproachBall`), intercept a
rolling ball (`InterceptBall`), dribble towards a point keeping the ball (`Dribble`) and turn with
the ball (`TurnWithBall`).

The dribbling fingers hold the ball with little force (paper 2.2; ~2.7 m/s^2 on the ball): with
the ball the robot drives forward only, accelerates and turns gently, and turns about a point in
front of it. `dribble_command` and `turn_with_ball_command` are the pure commands the kick skills
reuse while aiming.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from robot_agent.behavior.framework import Behavior
from robot_agent.behavior.skills.motion import HeadingSpec, MotionParams, TargetSpec, avoid_direction, drive, resolve
from robot_agent.behavior.skills.situation import OPPONENT_GOAL, Point, Situation, clip, wrap
from robot_agent.interfaces import DriveCommand
from shared.geometry import FIELD, ROBOT

__all__ = [
    "ApproachBall",
    "ApproachParams",
    "Dribble",
    "DribbleParams",
    "InterceptBall",
    "InterceptParams",
    "TurnWithBall",
    "TurnWithBallParams",
    "dribble_command",
    "meet_point",
    "turn_with_ball_command",
]


# ----------------------------------------------------------------------------------------------
# ApproachBall
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ApproachParams:
    behind_distance: float = 0.55  # m: radius of the way round the ball
    lane_width: float = 0.08  # m: the lane behind the ball in which the robot takes it is this wide at the mouth ...
    lane_angle: float = math.radians(22.0)  # ... and widens by this angle
    lane_keep_width: float = 0.2  # m: once taking (hysteresis), this wide ...
    lane_keep_angle: float = math.radians(45.0)  # ... widening by this angle
    lookahead: float = 0.6  # m: taking, it steers to the line through the ball this far ahead
    contact_speed: float = 1.0  # m/s at the ball
    take_accel: float = 2.0  # m/s^2 braking towards the ball
    circle_step: float = math.radians(45.0)  # going round: at least this far ahead on the circle
    circle_speed: float = 1.6  # m/s going round close to the ball
    turn_distance: float = 1.0  # m: closer, face the way the ball is to go, else face the ball
    dribbler_distance: float = 1.5  # m: the dribbler runs this close to the ball
    watch_distance: float = 2.0  # m: out of control, the lane memory is kept only this close to the ball
    # taking a ball at rest, the robot does not close in while the ball lies more than
    # `align_width` beside the mouth's axis: it brakes to stop `align_gap` short of the contact
    # and steps sideways onto the line first (None: never; for a set piece, which has the time)
    align_width: float | None = None  # m
    align_gap: float = 0.12  # m between the ball and the mouth where it waits
    motion: MotionParams = field(default_factory=MotionParams)


class ApproachBall(Behavior[Situation, DriveCommand]):
    """Get the ball into the mouth so that it can be played towards `target` (default: the
    opponent goal centre): on a curve round the ball to behind it (the ball is an obstacle on the
    way), then along the line through the ball facing the target.

    invocation and commitment: pose and ball known, the ball not in the mouth.
    Memory: whether the robot is taking the ball (in the lane behind it), with hysteresis,
    updated in `transition`: in control always, out of control only within `watch_distance` of
    the ball (farther it is forgotten); and whether it steps sideways to the line before the
    contact (`ApproachParams.align_width`), updated in `output`. A strategy's tree holds several approaches with a
    target that costs a shot's geometry (the goal aim); every robot paid for each of them every
    cycle, for a memory that matters only once the robot takes the ball."""

    def __init__(self, target: TargetSpec = OPPONENT_GOAL, params: ApproachParams = ApproachParams(), name: str | None = None) -> None:
        super().__init__(name)
        self.target = target
        self.params = params
        self.taking = False
        self.aligning = False  # stepping sideways to the line before the contact (`align_width`)
        self._in_control = False

    def invocation(self, s: Situation) -> bool:
        return s.pose_known and s.ball_known and not s.ball_in_mouth

    def gain_control(self, s: Situation) -> None:
        self._in_control = True
        self.taking = self._in_lane(s, self.taking)
        self.aligning = False

    def lose_control(self, s: Situation) -> None:
        self._in_control = False
        self.taking = False
        self.aligning = False

    def transition(self, s: Situation) -> None:
        if s.ball_known and (self._in_control or s.ball_distance < self.params.watch_distance):
            self.taking = self._in_lane(s, self.taking)
        elif not self._in_control:
            self.taking = False

    def _geometry(self, s: Situation) -> tuple[float, float, float, float, float]:
        """(gx, gy): unit way ball -> target; along: how far behind the ball the robot is;
        across: how far to the side; dist: robot - ball."""
        bx, by = s.ball
        tx, ty = resolve(self.target, s)
        gx, gy = tx - bx, ty - by
        gn = math.hypot(gx, gy) or 1.0
        gx, gy = gx / gn, gy / gn
        rx, ry = s.belief.x - bx, s.belief.y - by
        return gx, gy, -(rx * gx + ry * gy), rx * gy - ry * gx, math.hypot(rx, ry)

    def _in_lane(self, s: Situation, taking: bool) -> bool:
        p = self.params
        md = ROBOT.mouth_distance
        _, _, along, across, _ = self._geometry(s)
        if taking:
            lane = p.lane_keep_width + max(along - md, 0.0) * math.tan(p.lane_keep_angle)
            return along > 0.5 * md and abs(across) < lane
        lane = p.lane_width + (along - md) * math.tan(p.lane_angle)
        return along > 0.8 * md and abs(across) < lane

    def output(self, s: Situation) -> DriveCommand:
        p = self.params
        bx, by = s.ball
        gx, gy, along, across, dist = self._geometry(s)
        heading_g = math.atan2(gy, gx)
        dribbler = dist < p.dribbler_distance
        md = ROBOT.mouth_distance
        if self.taking:
            contact, stop_at = p.contact_speed, md
            if p.align_width is not None and s.ball_speed < 0.3:
                beside = s.ball_rel[1]  # the ball beside the mouth's axis
                self.aligning = abs(beside) > (0.5 if self.aligning else 1.0) * p.align_width
                if self.aligning:
                    # the mouth's edge would meet the ball, and the body's side push it away:
                    # brake to stop `align_gap` short of it, on the line through it, facing the
                    # target, until the ball lies within half the width of the axis
                    hold = md + p.align_gap
                    if along < hold + 0.1:
                        return drive(s, (bx - gx * hold, by - gy * hold), heading_g, p.motion, speed_limit=0.6, omega_limit=1.5,
                                     dribbler=dribbler)
                    contact, stop_at = 0.0, hold
            # a point on the line through the ball, `lookahead` ahead of the robot
            k = along - p.lookahead
            T = (bx - gx * k, by - gy * k)
            away = max(s.belief.ball.vx * gx + s.belief.ball.vy * gy, 0.0)  # catch up with a ball rolling away
            limit = math.sqrt(contact**2 + 2.0 * p.take_accel * max(along - stop_at, 0.0)) + away
            omega_limit = 1.5 if along < md + 0.4 else None
            return drive(s, T, heading_g, p.motion, speed_limit=limit, cruise=True, omega_limit=omega_limit, dribbler=dribbler)
        self.aligning = False
        # round the ball: to the tangent point of a circle about it, at least `circle_step` ahead
        R = p.behind_distance
        Rt = clip(0.5 * dist, R, 1.2)
        delta = math.atan2(across, along)  # 0: behind the ball, +-pi: in front of it
        tangent = math.acos(Rt / dist) if dist > Rt else 0.0
        rest = max(abs(delta) - max(tangent, p.circle_step), 0.0)
        a = math.atan2(-gy, -gx) + (rest if delta >= 0.0 else -rest)
        r_t = Rt if rest > 0.0 else max(R, 0.8 * Rt)
        T = (bx + r_t * math.cos(a), by + r_t * math.sin(a))
        limit = p.motion.max_speed if dist > 1.3 else min(p.motion.max_speed, p.circle_speed + s.ball_speed)
        heading = s.direction_to(bx, by) if dist > p.turn_distance else heading_g
        return drive(s, T, heading, p.motion, speed_limit=limit, cruise=rest > 0.0, avoid_ball=True, dribbler=dribbler)


# ----------------------------------------------------------------------------------------------
# InterceptBall
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class InterceptParams:
    min_ball_speed: float = 0.5  # m/s: slower, the ball counts as lying (approach it instead)
    keep_ball_speed: float = 0.3  # m/s: the commitment holds while the ball rolls this fast
    rolling_decel: float = 0.4  # m/s^2 of rolling friction
    meet_speed: float = 2.0  # m/s the robot makes on average on its way
    reach: float = 0.4  # m: the robot takes the ball this far from its centre
    latency: float = 0.15  # s before the robot starts moving
    dribbler_distance: float = 1.5
    motion: MotionParams = field(default_factory=MotionParams)


def meet_point(s: Situation, p: InterceptParams = InterceptParams()) -> tuple[float, float, float]:
    """When and where the robot can meet the ball: a rolling ball (slowing down by
    `rolling_decel`) at the first point of its way the robot reaches in time (at `meet_speed` on
    average), else where it stops; kept on the field. Returns (time, x, y)."""
    b = s.belief
    ball = b.ball
    bx, by = ball.x, ball.y
    sp = math.hypot(ball.vx, ball.vy)
    t = 0.0
    if sp > 0.05:
        ux, uy = ball.vx / sp, ball.vy / sp
        a = p.rolling_decel
        t_stop = sp / a
        x0, y0 = ball.x - b.x, ball.y - b.y

        def late(t: float) -> float:  # > 0: the robot is not there yet when the ball is
            r = sp * t - 0.5 * a * t * t
            d = math.hypot(x0 + ux * r, y0 + uy * r) - p.reach
            return max(d, 0.0) / p.meet_speed + p.latency - t

        lo = 0.0
        for _ in range(40):
            t = min(lo + 0.25, t_stop)
            if late(t) <= 0.0 or t >= t_stop:
                break
            lo = t
        if late(t) <= 0.0:  # refine the crossing
            hi = t
            for _ in range(6):
                mid = 0.5 * (lo + hi)
                if late(mid) <= 0.0:
                    hi = mid
                else:
                    lo = mid
            t = hi
        r = sp * t - 0.5 * a * t * t
        bx, by = ball.x + ux * r, ball.y + uy * r
    hl, hw = FIELD.half_length + 0.2, FIELD.half_width + 0.2
    return t, clip(bx, -hl, hl), clip(by, -hw, hw)


class InterceptBall(Behavior[Situation, DriveCommand]):
    """Go to where a rolling ball can be met (`meet_point`), facing the ball, dribbler on.

    invocation: pose and ball known, the ball not in the mouth and rolling at least
    `min_ball_speed`. commitment: the same with `keep_ball_speed`."""

    def __init__(self, params: InterceptParams = InterceptParams(), name: str | None = None) -> None:
        super().__init__(name)
        self.params = params

    def _ok(self, s: Situation, speed: float) -> bool:
        return s.pose_known and s.ball_known and not s.ball_in_mouth and s.ball_speed >= speed

    def invocation(self, s: Situation) -> bool:
        return self._ok(s, self.params.min_ball_speed)

    def commitment(self, s: Situation) -> bool:
        return self._ok(s, self.params.keep_ball_speed)

    def output(self, s: Situation) -> DriveCommand:
        p = self.params
        _, mx, my = meet_point(s, p)
        bx, by = s.ball
        heading = s.direction_to(bx, by) if s.ball_distance > 0.1 else s.heading
        return drive(s, (mx, my), heading, p.motion, dribbler=s.ball_distance < p.dribbler_distance)


# ----------------------------------------------------------------------------------------------
# Dribble
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class DribbleParams:
    speed: float = 1.6  # m/s with the ball
    accel: float = 2.0  # m/s^2 (braking harder lets the ball roll off)
    omega: float = 1.5  # rad/s
    alpha: float = 3.0  # rad/s^2
    k_phi: float = 3.5
    brake_accel: float = 1.5  # m/s^2 braking into the target
    # m in front of the centre: the robot turns about this point (`sim.physics`: taken at
    # 1.2-1.6 m/s towards a target behind, braking and turning about its centre at 1.5 rad/s,
    # the robot swept the ball out of the mouth within 0.7 s; turning about this point, it keeps it)
    pivot_distance: float = 0.15
    tolerance: float = 0.3  # m: arrived (invocation false) ...
    finish: float = 0.5  # ... the commitment holds until within this fraction of it
    clearance: float = 0.25  # m kept from obstacles (steering round them)


def dribble_command(s: Situation, target: Point, p: DribbleParams = DribbleParams()) -> DriveCommand:
    """Forward only towards `target` with the ball: the robot steers (turns) towards the way to
    the target round the obstacles and drives the slower the more that way deviates from its
    heading (cos^2); gentle acceleration and turning, about a point `pivot_distance` in front
    of the centre; dribbler on."""
    b = s.belief
    ex, ey = target[0] - b.x, target[1] - b.y
    dist = math.hypot(ex, ey)
    if dist < 1e-6:
        return turn_with_ball_command(s, b.phi, TurnWithBallParams(omega=p.omega, alpha=p.alpha, k_phi=p.k_phi, pivot_distance=p.pivot_distance))
    dx, dy = avoid_direction(b.x, b.y, ex / dist, ey / dist, dist, s.obstacles, p.clearance)
    err = wrap(math.atan2(dy, dx) - b.phi)
    k = max(0.0, math.cos(err))
    v = min(p.speed, math.sqrt(2.0 * p.brake_accel * dist)) * k * k
    rvx0, rvy0, rom0 = s.motion_reference()
    v_now, _ = s.vector_to_robot(rvx0, rvy0)
    v = clip(v, v_now - p.accel * s.dt, v_now + p.accel * s.dt)
    v = max(v, 0.0)
    om = clip(p.k_phi * err, -p.omega, p.omega)
    if not (abs(om) < abs(rom0) and om * rom0 >= 0.0):
        om = clip(om, rom0 - p.alpha * s.dt, rom0 + p.alpha * s.dt)
    return DriveCommand(v, -om * p.pivot_distance, om, "none", 0.0, True)


class Dribble(Behavior[Situation, DriveCommand]):
    """Dribble the ball towards a team-frame point (`dribble_command`).

    invocation: pose known, ball in the mouth, farther than `tolerance` from the target.
    commitment: the same within `finish` * `tolerance`."""

    def __init__(self, target: TargetSpec, params: DribbleParams = DribbleParams(), name: str | None = None) -> None:
        super().__init__(name)
        self.target = target
        self.params = params

    def _ok(self, s: Situation, tol: float) -> bool:
        return s.pose_known and s.ball_in_mouth and s.distance_to(*resolve(self.target, s)) > tol

    def invocation(self, s: Situation) -> bool:
        return self._ok(s, self.params.tolerance)

    def commitment(self, s: Situation) -> bool:
        return self._ok(s, self.params.tolerance * self.params.finish)

    def output(self, s: Situation) -> DriveCommand:
        return dribble_command(s, resolve(self.target, s), self.params)


# ----------------------------------------------------------------------------------------------
# TurnWithBall
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TurnWithBallParams:
    omega: float = 1.5  # rad/s
    alpha: float = 3.0  # rad/s^2
    k_phi: float = 3.5
    pivot_distance: float = 0.15  # m in front of the centre: the robot turns about this point
    # m/s^2: the forward motion the robot comes with is braked this gently. The fingers hold the
    # ball against some 2.7 m/s^2: a robot that stops dead from 1 m/s as it turns loses the ball
    # (`sim.physics`: a ball taken at 0.9-1.5 m/s rolls out of the mouth; braked at 2 m/s^2 it stays)
    brake_accel: float = 2.0
    tolerance: float = math.radians(6.0)  # invocation: the heading error exceeds this ...
    finish: float = 0.5  # ... commitment: exceeds this fraction of it


def turn_with_ball_command(s: Situation, heading: float, p: TurnWithBallParams = TurnWithBallParams()) -> DriveCommand:
    """Turn to `heading` with the ball in the mouth: limited turn rate and acceleration, about a
    point `pivot_distance` in front (the robot moves sideways against the turn), dribbler on;
    forward motion the robot still has is braked at `brake_accel`."""
    b = s.belief
    om = clip(p.k_phi * wrap(heading - b.phi), -p.omega, p.omega)
    rvx0, rvy0, rom0 = s.motion_reference()
    if not (abs(om) < abs(rom0) and om * rom0 >= 0.0):
        om = clip(om, rom0 - p.alpha * s.dt, rom0 + p.alpha * s.dt)
    forward = max(s.vector_to_robot(rvx0, rvy0)[0] - p.brake_accel * s.dt, 0.0)
    return DriveCommand(forward, -om * p.pivot_distance, om, "none", 0.0, True)


class TurnWithBall(Behavior[Situation, DriveCommand]):
    """Turn on the spot with the ball to a team-frame heading or to face a point (give one).

    invocation: pose known, ball in the mouth, heading error > `tolerance`; commitment: the same
    with `finish` * `tolerance`."""

    def __init__(self, heading: HeadingSpec = None, point: TargetSpec | None = None, params: TurnWithBallParams = TurnWithBallParams(), name: str | None = None) -> None:
        super().__init__(name)
        if (heading is None) == (point is None):
            raise ValueError("TurnWithBall needs a heading or a point")
        self.heading = heading
        self.point = point
        self.params = params

    def desired_heading(self, s: Situation) -> float:
        if self.point is not None:
            return s.direction_to(*resolve(self.point, s))
        h = resolve(self.heading, s)
        return s.heading if h is None else h

    def _ok(self, s: Situation, tol: float) -> bool:
        return s.pose_known and s.ball_in_mouth and abs(s.heading_error(self.desired_heading(s))) > tol

    def invocation(self, s: Situation) -> bool:
        return self._ok(s, self.params.tolerance)

    def commitment(self, s: Situation) -> bool:
        return self._ok(s, self.params.tolerance * self.params.finish)

    def output(self, s: Situation) -> DriveCommand:
        return turn_with_ball_command(s, self.desired_heading(s), self.params)
