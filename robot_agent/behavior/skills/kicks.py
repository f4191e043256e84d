"""Kick skills: a flat pass to a point or a team-mate (`Pass`, strength dosed by the distance, a
chip when an obstacle blocks the flat line), a shot at the goal's free corner (`Shoot`, away from
the keeper and past the obstacles) and a chip kick over an obstacle (`ChipKick`).

Each kick skill has the ball in the mouth: it turns with the ball towards its aim
(`turn_with_ball_command`) and kicks once the heading is within the aim tolerance. The ball leaves
along the heading from the mouth, so the heading to aim with is the direction from the robot's
centre to the aim point. The ball keeps the robot's own motion; passes take it off the kick speed.

The chip model is a ballistic flight at the kicker's elevation (`ChipParams.elevation`, the
simulator's `PhysicsParams.chip_elevation`, 50 degrees), without air drag.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from robot_agent.behavior.framework import Behavior
from robot_agent.behavior.skills.ball import TurnWithBallParams, turn_with_ball_command
from robot_agent.behavior.skills.motion import TargetSpec, resolve
from robot_agent.behavior.skills.situation import OPPONENT_GOAL, Point, Situation, clip
from robot_agent.interfaces import DriveCommand
from shared.geometry import BALL, FIELD, ROBOT

__all__ = [
    "ChipKick",
    "ChipParams",
    "KickPlan",
    "Pass",
    "PassParams",
    "Shoot",
    "ShootParams",
    "beats_keeper",
    "chip_height",
    "chip_speed_for_range",
    "choose_goal_aim",
    "line_blockers",
    "pass_speed",
    "plan_chip",
    "plan_pass",
]

GRAVITY = 9.81


@dataclass(frozen=True)
class KickPlan:
    kind: str  # "flat" or "chip"
    speed: float  # m/s, before the robot's own motion is taken off
    aim: Point  # team-frame point the heading must face


def line_blockers(
    s: Situation, start: Point, end: Point, end_margin: float = 0.0, obstacles: list[tuple[float, float, float]] | None = None
) -> list[tuple[float, tuple[float, float, float]]]:
    """Obstacles within reach of the ball's path start -> end, as (distance along the path,
    obstacle), nearest first. Obstacles within `end_margin` of the end (a receiver) do not count."""
    x0, y0 = start
    dx, dy = end[0] - x0, end[1] - y0
    ln2 = dx * dx + dy * dy
    if ln2 < 1e-9:
        return []
    ln = math.sqrt(ln2)
    out = []
    for ox, oy, r in s.obstacles if obstacles is None else obstacles:
        u = ((ox - x0) * dx + (oy - y0) * dy) / ln2
        if u <= 0.0 or u > 1.0 + r / ln:
            continue
        if end_margin > 0.0 and (ox - end[0]) ** 2 + (oy - end[1]) ** 2 < end_margin**2:
            continue
        if (x0 + u * dx - ox) ** 2 + (y0 + u * dy - oy) ** 2 < (r + BALL.radius + 0.05) ** 2:
            out.append((u * ln, (ox, oy, r)))
    return sorted(out)


def aim_heading_ok(s: Situation, aim: Point, lateral_tolerance: float, max_angle: float) -> bool:
    """Whether the heading sends the ball within `lateral_tolerance` of `aim` (at most
    `max_angle` off)."""
    d = s.distance_to(*aim)
    tol = min(math.atan2(lateral_tolerance, max(d, 1e-6)), max_angle)
    return abs(s.heading_error(s.direction_to(*aim))) <= tol


# ----------------------------------------------------------------------------------------------
# chip kicks
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ChipParams:
    elevation: float = math.radians(50.0)  # of the chip kicker
    max_speed: float = ROBOT.max_kick_speed
    clear_height: float = ROBOT.height + BALL.radius + 0.1  # m the ball passes over an obstacle
    min_range: float = 1.0  # m: a chip lands at least this far
    range_margin: float = 1.05  # the landing distance needed to clear, times this


def chip_speed_for_range(distance: float, p: ChipParams = ChipParams()) -> float:
    """Kick speed of a chip that lands `distance` away (on level ground)."""
    return math.sqrt(GRAVITY * max(distance, 0.0) / math.sin(2.0 * p.elevation))


def chip_height(distance: float, speed: float, p: ChipParams = ChipParams()) -> float:
    """Height of the ball's centre above its start `distance` along a chip of `speed`."""
    c = math.cos(p.elevation)
    return distance * math.tan(p.elevation) - GRAVITY * distance**2 / (2.0 * (speed * c) ** 2)


def plan_chip(s: Situation, start: Point, target: Point, p: ChipParams = ChipParams(), end_margin: float = 0.0) -> float | None:
    """Kick speed of a chip from `start` towards `target` that lands at the target, or as much
    farther as it takes to pass over every obstacle in the way with `clear_height`; None if no
    chip within `max_speed` does (or an obstacle is too close to get over)."""
    d = math.hypot(target[0] - start[0], target[1] - start[1])
    land = max(d, p.min_range)
    tan = math.tan(p.elevation)
    for u, (_, _, r) in line_blockers(s, start, target, end_margin):
        u_near = max(u - r, 1e-3)  # the obstacle's near and far edge
        for uu in (u_near, u + r):
            # h(u) = u tan(el) (1 - u / L) >= H  <=>  L >= u / (1 - H / (u tan(el)))
            k = 1.0 - p.clear_height / (uu * tan)
            if k <= 0.0:
                return None
            land = max(land, uu / k * p.range_margin)
    v = chip_speed_for_range(land, p)
    return v if v <= p.max_speed else None


# ----------------------------------------------------------------------------------------------
# passes
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PassParams:
    arrive_speed: float = 1.2  # m/s the ball has at the receiver
    min_speed: float = 1.5  # m/s
    max_speed: float = 5.0
    rolling_decel: float = 0.4  # m/s^2
    min_distance: float = 0.8  # m: a pass at least this far
    max_distance: float = 9.0
    receiver_margin: float = 0.6  # m: obstacles this close to the target (the receiver) do not block
    lateral_tolerance: float = 0.3  # m at the target by which the heading may miss it ...
    max_angle: float = math.radians(8.0)  # ... at most this far off
    allow_chip: bool = True  # chip over an obstacle blocking the flat line
    chip: ChipParams = field(default_factory=ChipParams)
    turn: TurnWithBallParams = field(default_factory=TurnWithBallParams)


def pass_speed(distance: float, p: PassParams = PassParams()) -> float:
    """Flat kick speed that makes a ball rolling with `rolling_decel` arrive `distance` away at
    `arrive_speed`, within [min_speed, max_speed]."""
    return clip(math.sqrt(p.arrive_speed**2 + 2.0 * p.rolling_decel * max(distance, 0.0)), p.min_speed, p.max_speed)


def plan_pass(s: Situation, target: Point, p: PassParams = PassParams()) -> KickPlan | None:
    """A flat pass if its line from the mouth is clear (but for the receiver), else a chip over
    the obstacle if `allow_chip`, else None."""
    start = s.mouth if s.ball_in_mouth else s.ball
    d = math.hypot(target[0] - start[0], target[1] - start[1])
    if not p.min_distance <= d <= p.max_distance:
        return None
    if not line_blockers(s, start, target, p.receiver_margin):
        return KickPlan("flat", pass_speed(d, p), target)
    if p.allow_chip:
        v = plan_chip(s, start, target, p.chip, p.receiver_margin)
        if v is not None:
            return KickPlan("chip", v, target)
    return None


class _Kick(Behavior[Situation, DriveCommand]):
    """Common to the kick skills: plan, turn with the ball to the aim, kick once aimed.

    Subclasses give `plan(s)`, `turn` params and the aim tolerances."""

    turn: TurnWithBallParams
    lateral_tolerance: float
    max_angle: float
    max_kick: float = ROBOT.max_kick_speed
    dose_motion: bool = True  # take the robot's own motion along the heading off a flat kick

    def plan(self, s: Situation) -> KickPlan | None:
        raise NotImplementedError

    def invocation(self, s: Situation) -> bool:
        return s.pose_known and s.ball_in_mouth and self.plan(s) is not None

    def commitment(self, s: Situation) -> bool:
        return self.invocation(s)

    def output(self, s: Situation) -> DriveCommand:
        plan = self.plan(s)
        assert plan is not None  # inside the domain
        if not aim_heading_ok(s, plan.aim, self.lateral_tolerance, self.max_angle):
            return turn_with_ball_command(s, s.direction_to(*plan.aim), self.turn)
        speed = plan.speed
        if plan.kind == "flat" and self.dose_motion:  # the ball keeps the robot's motion along the heading
            c, sn = math.cos(s.heading), math.sin(s.heading)
            speed -= s.belief.vx * c + s.belief.vy * sn
        speed = clip(speed, 0.3, self.max_kick)
        return DriveCommand(0.0, 0.0, 0.0, plan.kind, speed, False)


class Pass(_Kick):
    """Pass to a team-frame point, or to team-mate `teammate` (its reported position): a flat
    kick dosed by the distance (`pass_speed`), or a chip when an obstacle blocks the flat line
    (`plan_pass`). Turns with the ball until aimed, then kicks.

    invocation and commitment: pose known, ball in the mouth, a pass possible (`plan_pass`; the
    team-mate known)."""

    def __init__(
        self, target: TargetSpec | None = None, teammate: int | None = None, params: PassParams = PassParams(), name: str | None = None
    ) -> None:
        super().__init__(name)
        if (target is None) == (teammate is None):
            raise ValueError("Pass needs a target or a team-mate")
        self.target = target
        self.teammate = teammate
        self.params = params
        self.turn = params.turn
        self.lateral_tolerance = params.lateral_tolerance
        self.max_angle = params.max_angle
        self.max_kick = params.max_speed if not params.allow_chip else max(params.max_speed, params.chip.max_speed)

    def target_point(self, s: Situation) -> Point | None:
        if self.teammate is not None:
            m = s.teammate(self.teammate)
            return None if m is None else (m.x, m.y)
        return resolve(self.target, s)

    def plan(self, s: Situation) -> KickPlan | None:
        t = self.target_point(s)
        return None if t is None else plan_pass(s, t, self.params)


class ChipKick(_Kick):
    """Chip the ball over the obstacle(s) on the flat line to a team-frame point (default: the
    opponent goal centre); it lands at the point or as far beyond as clearing takes.

    invocation and commitment: pose known, ball in the mouth, an obstacle on the flat line from
    the mouth to the target, and a chip that passes over it (`plan_chip`)."""

    def __init__(self, target: TargetSpec = OPPONENT_GOAL, params: ChipParams = ChipParams(),
                 turn: TurnWithBallParams = TurnWithBallParams(), lateral_tolerance: float = 0.3,
                 max_angle: float = math.radians(8.0), name: str | None = None) -> None:
        super().__init__(name)
        self.target = target
        self.params = params
        self.turn = turn
        self.lateral_tolerance = lateral_tolerance
        self.max_angle = max_angle
        self.max_kick = params.max_speed

    def plan(self, s: Situation) -> KickPlan | None:
        t = resolve(self.target, s)
        start = s.mouth
        if not line_blockers(s, start, t):
            return None  # nothing to chip over
        v = plan_chip(s, start, t, self.params)
        return None if v is None else KickPlan("chip", v, t)


# ----------------------------------------------------------------------------------------------
# shots
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ShootParams:
    max_distance: float = 9.0  # m from the goal centre
    kick_speed: float = ROBOT.max_kick_speed
    aims: tuple[float, ...] = (0.7, -0.7, 0.35, -0.35, 0.0)  # m: points on the goal line to aim at
    keeper_reaction: float = 0.3  # s the keeper needs to react ...
    keeper_accel: float = 3.0  # m/s^2 ... and then accelerates so
    keeper_radius: float = 0.6  # m in front of the goal where an unseen keeper is assumed
    min_margin: float = -0.3  # s: an aim the keeper reaches sooner than this is not shot at
    lateral_tolerance: float = 0.2  # m at the goal line by which the heading may miss the aim
    max_angle: float = math.radians(6.0)
    turn: TurnWithBallParams = field(default_factory=TurnWithBallParams)


def opponent_keeper(s: Situation, p: ShootParams = ShootParams()) -> Point:
    """The opponent keeper: an opponent in front of the opponent goal, else where keepers stand
    (on the line from the ball to the goal centre, `keeper_radius` out)."""
    hl = FIELD.half_length
    for ox, oy, _ in s.opponents:
        if ox > hl - 1.5 and abs(oy) < FIELD.goal_width / 2.0 + 0.8:
            return (ox, oy)
    bx, by = s.mouth if s.ball_in_mouth else s.ball
    dx, dy = bx - hl, by
    d = math.hypot(dx, dy) or 1.0
    return (hl + dx / d * p.keeper_radius, dy / d * p.keeper_radius)


def beats_keeper(start: Point, aim: Point, speed: float, keeper: Point, p: ShootParams = ShootParams()) -> float:
    """Seconds by which a ball kicked from `start` towards `aim` at `speed` passes the keeper
    before it can get into the way; negative: the keeper gets there; -inf: straight at it."""
    ux, uy = aim[0] - start[0], aim[1] - start[1]
    n = math.hypot(ux, uy) or 1.0
    ux, uy = ux / n, uy / n
    rx, ry = keeper[0] - start[0], keeper[1] - start[1]
    along = rx * ux + ry * uy
    if along <= 0.0:
        return math.inf
    need = abs(ry * ux - rx * uy) - (ROBOT.radius + BALL.radius)
    if need <= 0.0:
        return -math.inf
    return p.keeper_reaction + math.sqrt(2.0 * need / p.keeper_accel) - along / speed


def choose_goal_aim(s: Situation, p: ShootParams = ShootParams()) -> tuple[Point, float] | None:
    """Of the points `aims` on the opponent goal line, the one a shot from the ball passes the
    keeper by the widest margin (`beats_keeper`) with the line clear of the other obstacles; with
    the margin. None: no aim beats `min_margin` or the ball is farther than `max_distance`."""
    hl = FIELD.half_length
    start = s.mouth if s.ball_in_mouth else s.ball
    if math.hypot(hl - start[0], start[1]) > p.max_distance or start[0] > hl - 0.2:
        return None
    keeper = opponent_keeper(s, p)
    others = [o for o in s.obstacles if (o[0] - keeper[0]) ** 2 + (o[1] - keeper[1]) ** 2 > 0.09]
    best = None
    for ay in p.aims:
        aim = (hl, ay)
        if line_blockers(s, start, aim, obstacles=others):
            continue
        m = beats_keeper(start, aim, p.kick_speed, keeper, p)
        if m >= p.min_margin and (best is None or m > best[1]):
            best = (aim, m)
    return best


class Shoot(_Kick):
    """Shoot at the goal's free corner: the aim `choose_goal_aim` picks (away from the keeper,
    past the obstacles); turns with the ball until aimed, then a flat kick at `kick_speed`.

    invocation and commitment: pose known, ball in the mouth, within `max_distance` of the goal,
    an aim that beats the keeper."""

    def __init__(self, params: ShootParams = ShootParams(), name: str | None = None) -> None:
        super().__init__(name)
        self.params = params
        self.turn = params.turn
        self.lateral_tolerance = params.lateral_tolerance
        self.max_angle = params.max_angle
        self.max_kick = params.kick_speed
        self.dose_motion = False  # a shot goes at full speed

    def plan(self, s: Situation) -> KickPlan | None:
        a = choose_goal_aim(s, self.params)
        if a is None:
            return None
        return KickPlan("flat", self.params.kick_speed, a[0])
