"""Motion skills: go to a position around obstacles (`GoTo`), face a heading or a point (`Face`),
and the pure driving function `drive` every other skill builds its command with.

`drive` turns a team-frame target and heading into a robot-frame `DriveCommand`: proportional
approach braking into the target, a tangent detour around the nearest obstacle in the way, turning
with a proportional gain, and speed, acceleration and turn-rate limits. The acceleration limits act
on the difference to the believed velocity (`WorldBelief.vx, vy, omega`), so a skill's output is a
function of the situation alone (no memory of the previous command).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Union

from robot_agent.behavior.framework import Behavior
from robot_agent.behavior.skills.situation import Point, Situation, clip, wrap
from robot_agent.interfaces import DriveCommand
from shared.geometry import BALL, FIELD, ROBOT

__all__ = [
    "Face",
    "FaceParams",
    "GoTo",
    "GoToParams",
    "HeadingSpec",
    "MotionParams",
    "TargetSpec",
    "avoid_direction",
    "drive",
    "resolve",
]

# a target of a skill: a fixed team-frame point, or a function of the situation
TargetSpec = Union[Point, Callable[[Situation], Point]]
# a heading: a fixed team-frame angle, a function of the situation, or None (keep the heading)
HeadingSpec = Union[float, None, Callable[[Situation], "float | None"]]


def resolve(spec, situation: Situation):
    """The value of a target or heading specification in `situation`."""
    return spec(situation) if callable(spec) else spec


@dataclass(frozen=True)
class MotionParams:
    """Driving limits and gains (SI units), as in `SimplePlayParams`."""

    max_speed: float = 2.5  # m/s
    max_accel: float = 3.0  # m/s^2
    max_omega: float = 3.0  # rad/s
    max_alpha: float = 15.0  # rad/s^2
    k_pos: float = 2.5  # 1/s, proportional gain towards the target
    k_phi: float = 3.5  # 1/s, proportional gain of turning
    brake_accel: float = 2.0  # m/s^2 assumed for braking into the target
    clearance: float = 0.2  # m kept between robot bodies when passing an obstacle
    field_margin: float = 0.4  # m beyond the lines a target may lie


def avoid_direction(
    x: float, y: float, dx: float, dy: float, dist: float, obstacles: Iterable[tuple[float, float, float]], clearance: float
) -> tuple[float, float]:
    """Direction of travel from (x, y) along unit (dx, dy) towards a target `dist` away that passes
    the nearest obstacle in the way on the side away from it (the side the path already leans to),
    plus a push away from any obstacle the robot already touches. Obstacles are (x, y, radius)."""
    R = ROBOT.radius
    best = None
    px = py = 0.0
    for ox, oy, r in obstacles:
        rx, ry = ox - x, oy - y
        along = rx * dx + ry * dy
        across = -rx * dy + ry * dx  # > 0: obstacle on the left of the path
        need = r + R + clearance
        d = math.hypot(rx, ry)
        if 1e-6 < d < need:  # too close already: push away
            k = (need - d) / need
            px -= rx / d * k
            py -= ry / d * k
        if along <= 0.0 or along > dist + r or abs(across) >= need:
            continue
        # an obstacle sitting on the target: no detour (the target is beside it)
        if (ox - (x + dx * dist)) ** 2 + (oy - (y + dy * dist)) ** 2 < (r + R * 0.5) ** 2:
            continue
        if best is None or along < best[0]:
            best = (along, ox, oy, need, across)
    ndx, ndy = dx, dy
    if best is not None:
        _, ox, oy, need, across = best
        side = -1.0 if across > 0.0 else 1.0
        wx = ox + side * (-dy) * (need + 0.1)  # waypoint beside the obstacle
        wy = oy + side * dx * (need + 0.1)
        ex, ey = wx - x, wy - y
        en = math.hypot(ex, ey)
        if en > 1e-6:
            ndx, ndy = ex / en, ey / en
    ndx += px
    ndy += py
    n = math.hypot(ndx, ndy)
    return (ndx / n, ndy / n) if n > 1e-6 else (dx, dy)


def drive(
    s: Situation,
    target: Point,
    heading: float | None,
    p: MotionParams = MotionParams(),
    *,
    speed_limit: float | None = None,
    cruise: bool = False,
    avoid: bool = True,
    avoid_ball: bool = False,
    extra_obstacles: Iterable[tuple[float, float, float]] = (),
    omega_limit: float | None = None,
    feed_forward: Point = (0.0, 0.0),
    kick: str = "none",
    kick_speed: float = 0.0,
    dribbler: bool = False,
) -> DriveCommand:
    """The robot-frame command that drives to the team-frame `target` and turns to `heading`
    (None: stop turning). `cruise`: drive at `speed_limit` without braking into the target (the
    target runs ahead). `avoid_ball`: the ball counts as an obstacle (`BALL.radius` + 0.18 m)."""
    b = s.belief
    m = p.field_margin
    tx = clip(target[0], -FIELD.half_length - m, FIELD.half_length + m)
    ty = clip(target[1], -FIELD.half_width - m, FIELD.half_width + m)
    ex, ey = tx - b.x, ty - b.y
    dist = math.hypot(ex, ey)
    limit = p.max_speed if speed_limit is None else min(speed_limit, p.max_speed)
    speed = limit if cruise else min(limit, p.k_pos * dist, math.sqrt(2.0 * p.brake_accel * dist))
    dx, dy = (ex / dist, ey / dist) if dist > 1e-6 else (0.0, 0.0)
    if avoid and speed > 0.0:
        obstacles = list(s.obstacles) + list(extra_obstacles)
        if avoid_ball and s.ball_known:
            obstacles.append((b.ball.x, b.ball.y, BALL.radius + 0.18 - p.clearance))
        if obstacles:
            dx, dy = avoid_direction(b.x, b.y, dx, dy, dist, obstacles, p.clearance)
    vx, vy = dx * speed + feed_forward[0], dy * speed + feed_forward[1]
    v = math.hypot(vx, vy)
    if v > p.max_speed:
        vx, vy = vx * p.max_speed / v, vy * p.max_speed / v
    wmax = p.max_omega if omega_limit is None else min(omega_limit, p.max_omega)
    om = 0.0 if heading is None else clip(p.k_phi * wrap(heading - b.phi), -wmax, wmax)
    # acceleration limits against the believed (or the commanded) motion (team frame)
    rvx0, rvy0, rom0 = s.motion_reference()
    dvx, dvy = vx - rvx0, vy - rvy0
    dv = math.hypot(dvx, dvy)
    amax = p.max_accel * s.dt
    if dv > amax:
        vx, vy = rvx0 + dvx * amax / dv, rvy0 + dvy * amax / dv
    if not (abs(om) < abs(rom0) and om * rom0 >= 0.0):  # slowing a turn is always allowed
        om = clip(om, rom0 - p.max_alpha * s.dt, rom0 + p.max_alpha * s.dt)
    rvx, rvy = s.vector_to_robot(vx, vy)
    return DriveCommand(rvx, rvy, om, kick, kick_speed if kick != "none" else 0.0, dribbler and kick == "none")


# ----------------------------------------------------------------------------------------------
# GoTo
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class GoToParams:
    """`tolerance`/`heading_tolerance`: arrived (invocation false); the commitment holds until
    the robot is within `finish` times these (hysteresis)."""

    tolerance: float = 0.1  # m
    heading_tolerance: float = math.radians(8.0)
    finish: float = 0.5
    avoid_ball: bool = False  # go round the ball as well
    motion: MotionParams = field(default_factory=MotionParams)


class GoTo(Behavior[Situation, DriveCommand]):
    """Drive to a team-frame position around the obstacles, turning to a heading on the way.

    invocation: the pose is known and the robot is not yet at the target (position within
    `tolerance`, heading within `heading_tolerance`). commitment: the pose is known and the robot
    is not yet within `finish` times the tolerances."""

    def __init__(self, target: TargetSpec, heading: HeadingSpec = None, params: GoToParams = GoToParams(), name: str | None = None) -> None:
        super().__init__(name)
        self.target = target
        self.heading = heading
        self.params = params

    def _arrived(self, s: Situation, k: float) -> bool:
        tx, ty = resolve(self.target, s)
        h = resolve(self.heading, s)
        p = self.params
        if s.distance_to(tx, ty) > p.tolerance * k:
            return False
        return h is None or abs(s.heading_error(h)) <= p.heading_tolerance * k

    def invocation(self, s: Situation) -> bool:
        return s.pose_known and not self._arrived(s, 1.0)

    def commitment(self, s: Situation) -> bool:
        return s.pose_known and not self._arrived(s, self.params.finish)

    def output(self, s: Situation) -> DriveCommand:
        return drive(s, resolve(self.target, s), resolve(self.heading, s), self.params.motion, avoid_ball=self.params.avoid_ball)


# ----------------------------------------------------------------------------------------------
# Face
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class FaceParams:
    tolerance: float = math.radians(5.0)  # invocation: the heading error exceeds this
    finish: float = 0.5  # commitment: ... exceeds this fraction of it
    motion: MotionParams = field(default_factory=MotionParams)


class Face(Behavior[Situation, DriveCommand]):
    """Turn on the spot to a team-frame heading, or to face a point (give one of the two; either
    may be a function of the situation). The robot brakes to a stand while turning.

    invocation: pose known, heading error > `tolerance`; commitment: pose known, heading error
    > `finish` * `tolerance`."""

    def __init__(self, heading: HeadingSpec = None, point: TargetSpec | None = None, params: FaceParams = FaceParams(), name: str | None = None) -> None:
        super().__init__(name)
        if (heading is None) == (point is None):
            raise ValueError("Face needs a heading or a point")
        self.heading = heading
        self.point = point
        self.params = params

    def desired_heading(self, s: Situation) -> float | None:
        if self.point is not None:
            px, py = resolve(self.point, s)
            if s.distance_to(px, py) < 1e-6:
                return None
            return s.direction_to(px, py)
        return resolve(self.heading, s)

    def _error(self, s: Situation) -> float:
        h = self.desired_heading(s)
        return 0.0 if h is None else abs(s.heading_error(h))

    def invocation(self, s: Situation) -> bool:
        return s.pose_known and self._error(s) > self.params.tolerance

    def commitment(self, s: Situation) -> bool:
        return s.pose_known and self._error(s) > self.params.tolerance * self.params.finish

    def output(self, s: Situation) -> DriveCommand:
        return drive(s, s.position, self.desired_heading(s), self.params.motion, avoid=False)
