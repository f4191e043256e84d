"""Building blocks shared by the strategy's modules: guarded arbitrators (a role or a referee
phase as the precondition of a whole subtree), the base of positioning behaviours, standing
still, and the geometry of legal targets (out of the own goal area, out of a keep-off circle,
the ball played forward past the opponents).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable

from robot_agent.behavior.framework import Behavior, OptionConditions, PriorityArbitrator
from robot_agent.behavior.skills import MotionParams, drive
from robot_agent.behavior.skills.situation import Point, clip, wrap
from robot_agent.behavior.strategy.situation import PlaySituation
from robot_agent.interfaces import DriveCommand
from shared.geometry import FIELD, ROBOT

__all__ = [
    "HARD_X",
    "Guarded",
    "Play",
    "Position",
    "StandStill",
    "clear_direction",
    "clear_kick",
    "dosed_kick",
    "free_direction",
    "kick_command",
    "keep_outside",
    "legal_target",
    "set_play_target",
]

_HL, _HW = FIELD.half_length, FIELD.half_width

Play = Behavior[PlaySituation, DriveCommand]


class Guarded(PriorityArbitrator[PlaySituation, DriveCommand]):
    """A highest priority first arbitrator over a subtree that applies only while `guard(s)`
    holds: a role ("the role subtree's invocation is the role") or a referee phase.

        invoc(s)  = guard(s) and OR_o invoc_o(s)                       (5), guarded
        commit(s) = guard(s) and (OR_o invoc_o(s) or commit_{i_{t-1}}(s))  (6), guarded

    The guard is asked first, so a subtree that does not apply costs one test. Inside the
    subtree the selection is eq. (4) unchanged; when the guard becomes false the parent takes
    control from the subtree at once (a role change is followed in the same cycle)."""

    def __init__(self, guard: Callable[[PlaySituation], bool], options: Iterable[Play], name: str, when: str = "") -> None:
        super().__init__(options, name)
        self.guard = guard
        self.when = when

    def describe(self) -> str:
        return f"{self.kind}{', when ' + self.when if self.when else ''}"

    def invocation(self, s: PlaySituation) -> bool:
        return self.guard(s) and super().invocation(s)

    def commitment(self, s: PlaySituation) -> bool:
        return self.guard(s) and super().commitment(s)

    def commitment_rule(self, conditions: OptionConditions[PlaySituation, DriveCommand]) -> bool:
        return super().commitment_rule(conditions)


class StandStill(Play):
    """Stand still, dribbler off (the referee stopped the game). Always applicable within its
    parent's guard."""

    def invocation(self, s: PlaySituation) -> bool:
        return True

    def output(self, s: PlaySituation) -> DriveCommand:
        return DriveCommand(0.0, 0.0, 0.0, "none", 0.0, False)


def opponent_nearest_own_goal(s: PlaySituation, key: str, keep: Callable[[float, float], bool]) -> Point | None:
    """The opponent nearest to the own goal centre among those `keep(x, y)` accepts, once a cycle
    (cached in the situation under `key`); None if none."""
    return s.once(key, _nearest_own_goal, s, keep)


def _nearest_own_goal(s: PlaySituation, keep: Callable[[float, float], bool]) -> Point | None:
    best = None
    for ox, oy, _ in s.opponents:
        if keep(ox, oy):
            g = (ox + FIELD.half_length) ** 2 + oy**2
            if best is None or g < best[0]:
                best = (g, (ox, oy))
    return None if best is None else best[1]


def legal_target(s: PlaySituation, x: float, y: float, keeper: bool = False) -> Point:
    """A target on the field (within the margin), for field players out of the own goal area."""
    m = s.params.motion.field_margin
    x = clip(x, -_HL - m, _HL + m)
    y = clip(y, -_HW - m, _HW + m)
    if not keeper:
        gax = -_HL + FIELD.goal_area_depth + ROBOT.radius + 0.1
        gay = FIELD.goal_area_width / 2.0 + ROBOT.radius + 0.1
        if x < gax and abs(y) < gay:
            if gax - x < gay - abs(y):
                x = gax
            else:
                y = math.copysign(gay, y if y != 0.0 else 1.0)
    return (x, y)


def keep_outside(x: float, y: float, circle: tuple[float, float, float] | None) -> Point:
    """A point inside the circle (cx, cy, r) moves to the nearest point of the circle that is
    on the field (the circle may reach beyond the lines near a corner or a touch line)."""
    if circle is None:
        return (x, y)
    cx, cy, r = circle
    dx, dy = x - cx, y - cy
    d = math.hypot(dx, dy)
    if d >= r:
        return (x, y)
    a0 = math.atan2(dy, dx) if d > 1e-6 else math.atan2(-cy, -_HL - cx)
    step = math.radians(15.0)
    for k in range(13):  # 0, +15, -15, +30, ... degrees away from the direct way out
        a = a0 + step * ((k + 1) // 2) * (1 if k % 2 else -1)
        nx, ny = cx + r * math.cos(a), cy + r * math.sin(a)
        if FIELD.in_field(nx, ny, 0.2):
            return (nx, ny)
    return (cx + r * math.cos(a0), cy + r * math.sin(a0))


def _set_play_legal(s: PlaySituation, x: float, y: float, keep: tuple[float, float, float]) -> bool:
    """(x, y) keeps the set play's distance (out of the circle), is in front of the own goal
    line, and at a kick-off in the own half with a margin (the referee's 0.3 m less 0.4)."""
    cx, cy, r = keep
    if (x - cx) ** 2 + (y - cy) ** 2 < (r - 1e-3) ** 2:
        return False
    if x < -_HL + 0.2:
        return False
    return not (s.set_piece == "kickoff" and x > -0.1)


def set_play_target(s: PlaySituation, x: float, y: float, keep: tuple[float, float, float], keeper: bool = False) -> Point:
    """Where a robot stands at a set play it must keep the distance at: (x, y) moved out of
    the keep-off circle `keep` (`keep_outside`) and made legal (`legal_target`). Making it legal
    can move it back into the circle (a drop ball in front of the own goal area: the place
    behind the ball lies in the goal area, which a field player leaves towards the ball), so if
    it is not outside then, the nearest legal point on a slightly larger circle is taken, going
    round from the wanted direction. The referee forces a START after 10 s with the offender
    counted (issue 4): a robot must never want a place where the rules forbid it."""
    tx, ty = legal_target(s, *keep_outside(x, y, keep), keeper)
    if _set_play_legal(s, tx, ty, keep):
        return (tx, ty)
    cx, cy, r = keep
    r += 0.1
    dx, dy = x - cx, y - cy
    base = math.atan2(dy, dx) if dx * dx + dy * dy > 1e-6 else math.atan2(-cy, -cx if s.set_piece == "kickoff" else -_HL - cx)
    step = math.radians(15.0)
    for k in range(1, 25):
        a = base + step * (k // 2) * (1 if k % 2 else -1)
        px, py = legal_target(s, cx + r * math.cos(a), cy + r * math.sin(a), keeper)
        if FIELD.in_field(px, py, 0.2) and _set_play_legal(s, px, py, keep):
            return (px, py)
    return (tx, ty)


HARD_X = -3.0  # m: a ball played away from an opponent short of this (deep in the own half) is played hard and far

_FREE_TURNS = tuple(math.radians(a) for a in (0.0, 25.0, -25.0, 50.0, -50.0, 75.0, -75.0))


def free_direction(s: PlaySituation, x0: float, y0: float, base: float, prefer: float, length: float = 2.5,
                   block: tuple[float, float] | None = None) -> tuple[float, float] | None:
    """A direction to play the ball forward from (x0, y0) past the obstacles: `base` turned by
    up to 75 degrees, not backwards, a clear way for `length` and room on the field; of those
    the nearest to `prefer`. `block` (speed, margin): the ball at that speed also passes every
    opponent beside the way at least `margin` s before it can step into it
    (`PlaySituation.block_margin`): a ball played past an opponent a metre away is in its reach.
    Returns the direction and a kick speed at which the ball stops on the field, or None."""
    best = None
    decel = s.params.rolling_decel
    for k in _FREE_TURNS:
        a = base + k
        c, sn = math.cos(a), math.sin(a)
        if c < 0.15:
            continue
        room = (_HL - x0) / c if c > 1e-6 else math.inf
        if sn > 1e-6:
            room = min(room, (_HW - y0) / sn)
        elif sn < -1e-6:
            room = min(room, (-_HW - y0) / sn)
        room -= 0.3
        if room < length:
            continue
        cost = abs(wrap(a - prefer)) + 0.3 * abs(k)
        if best is not None and cost >= best[0]:
            continue  # no better than the way found: the obstacles need not be asked
        end = (x0 + c * length, y0 + sn * length)
        if not s.clear_line((x0, y0), end):
            continue
        if block is not None and s.block_margin((x0, y0), end, block[0]) < block[1]:
            continue
        best = (cost, a, math.sqrt(2.0 * decel * max(room - 0.5, 0.0)))
    return (best[1], best[2]) if best is not None else None


_CLEAR_TURNS = tuple(math.radians(a) for a in range(-70, 71, 10))


def exit_x(x0: float, y0: float, a: float) -> float:
    """Where (in x) a ball rolling from (x0, y0) along `a` leaves the field, if it rolls on."""
    c, sn = math.cos(a), math.sin(a)
    t = (_HL - x0) / c if c > 1e-6 else math.inf
    if sn > 1e-6:
        t = min(t, (_HW - y0) / sn)
    elif sn < -1e-6:
        t = min(t, (-_HW - y0) / sn)
    return x0 + c * t


def towards_own_goal(x: float, y: float, ux: float, uy: float) -> bool:
    """Whether a ball played from (x, y) along the unit direction (ux, uy) heads for the own
    goal (its line within a metre of the posts)."""
    if ux > -0.05:
        return False
    return abs(y + uy / ux * (-_HL - x)) < FIELD.goal_width / 2.0 + 1.0


def clear_direction(s: PlaySituation, x0: float, y0: float, prefer: float, length: float = 3.0) -> float | None:
    """A direction to clear the ball from (x0, y0) hard, far up the field: up to 70 degrees off
    straight ahead, a clear way for `length`, and if the ball rolls out, out far in the opponent
    half (over their goal line or a touch line near it, never in the own half); of those the one
    that goes out farthest up the field, then the one nearest to `prefer`. None: no such way."""
    best = None
    for k in _CLEAR_TURNS:
        c, sn = math.cos(k), math.sin(k)
        ex = exit_x(x0, y0, k)
        if ex < 2.0:
            continue
        if not s.clear_line((x0, y0), (x0 + c * length, y0 + sn * length)):
            continue
        cost = -min(ex, _HL - 2.0) + 2.0 * abs(wrap(k - prefer))
        if best is None or cost < best[0]:
            best = (cost, k)
    return None if best is None else best[1]


def dosed_kick(s: PlaySituation, heading: float, speed: float) -> float:
    """A kick speed along `heading` from the mouth at most `speed` at which the ball stops on the
    field (rolling friction); the robot's own motion, which the ball keeps, counted. Towards the
    opponent goal mouth the ball may run into the goal."""
    b = s.belief
    c, sn = math.cos(heading), math.sin(heading)
    x0, y0 = b.x + ROBOT.mouth_distance * c, b.y + ROBOT.mouth_distance * sn
    room = (_HL - x0) / c if c > 1e-6 else ((-_HL - x0) / c if c < -1e-6 else math.inf)
    if c > 1e-6 and abs(y0 + sn * room) < FIELD.goal_width / 2.0:
        room = math.inf  # into the goal
    if sn > 1e-6:
        room = min(room, (_HW - y0) / sn)
    elif sn < -1e-6:
        room = min(room, (-_HW - y0) / sn)
    v = min(speed, math.sqrt(2.0 * s.params.rolling_decel * max(room - 0.8, 0.0)))
    return max(v - (b.vx * c + b.vy * sn), 0.3)


def clear_kick(s: PlaySituation, heading: float, speed: float) -> float:
    """The kick speed of a clearance along `heading`: hard (at least 4.5 m/s, so that it passes
    the opponents), dosed only to roll out no farther than needed; the robot's motion counted."""
    b = s.belief
    c, sn = math.cos(heading), math.sin(heading)
    x0, y0 = b.x + ROBOT.mouth_distance * c, b.y + ROBOT.mouth_distance * sn
    ex = exit_x(x0, y0, heading)
    room = math.hypot(ex - x0, (ex - x0) * math.tan(heading)) if c > 1e-6 else 0.0
    v = min(speed, max(4.5, math.sqrt(2.0 * s.params.rolling_decel * room)))
    return max(v - (b.vx * c + b.vy * sn), 0.3)


KICK_CREEP = 0.4  # m/s forward while kicking: the ball comes into the kicker's reach


def kick_command(s: PlaySituation, kind: str, speed: float) -> DriveCommand:
    """Kick now: keep moving forward (at least `KICK_CREEP`) so that a ball resting a few cm in
    front of the kicker plate comes into its reach (the kick is armed for one step and fires only
    with the ball in the mouth), no turning, dribbler off."""
    vx, _ = s.vector_to_robot(s.belief.vx, s.belief.vy)
    return DriveCommand(max(vx, KICK_CREEP), 0.0, 0.0, kind, speed, False)


class Position(Play):
    """Go to a place of the formation and hold it, facing where `place` says; around the
    obstacles (and the ball, and a set play's keep-off circle). Subclasses give `applies`
    (the precondition, cheap) and `place` (asked in `output` only).

    invocation and commitment: the pose is known and `applies`."""

    avoid_ball = True
    keeper = False  # may enter the own goal area
    search_turn = False  # heading None: keep turning (searching)

    def applies(self, s: PlaySituation) -> bool:
        return True

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        raise NotImplementedError

    def invocation(self, s: PlaySituation) -> bool:
        return s.pose_known and self.applies(s)

    def motion(self, s: PlaySituation) -> MotionParams:
        """The driving limits: the goalkeeper's or the field players'."""
        return s.params.keeper_motion if self.keeper else s.params.motion

    def output(self, s: PlaySituation) -> DriveCommand:
        x, y, h = self.place(s)
        keep = s.keep_off
        if keep is not None and not (s.own_set_piece and s.taker):
            x, y = set_play_target(s, x, y, keep, self.keeper)
            extra: tuple[tuple[float, float, float], ...] = ((keep[0], keep[1], max(keep[2] - ROBOT.radius - 0.25, 0.1)),)
        else:
            extra = ()
        x, y = legal_target(s, x, y, self.keeper)
        cmd = drive(s, (x, y), h, self.motion(s), avoid_ball=self.avoid_ball, extra_obstacles=extra)
        if h is None and self.search_turn:
            cmd = DriveCommand(cmd.vx, cmd.vy, s.params.search_omega, cmd.kick, cmd.kick_speed, cmd.dribbler)
        return cmd
