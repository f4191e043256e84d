"""Defence skills: block the way from the ball to the own goal (`Block`) and mark an opponent on
its goal side (`Mark`)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from robot_agent.behavior.framework import Behavior
from robot_agent.behavior.skills.motion import MotionParams, drive
from robot_agent.behavior.skills.situation import OWN_GOAL, Point, Situation
from robot_agent.interfaces import DriveCommand

__all__ = ["Block", "BlockParams", "Mark", "MarkParams", "block_point", "mark_point", "opponent_to_mark"]


@dataclass(frozen=True)
class BlockParams:
    distance: float = 2.6  # m from the own goal centre along the line to the ball ...
    fraction: float | None = None  # ... or this fraction of the way to the ball (at least `distance`)
    max_distance: float = 8.0
    keep_from_ball: float = 0.8  # m: never closer to the ball than this (along the line)
    min_distance: float = 0.5  # m from the goal centre
    offset: float = 0.0  # m to the left (+) of the line goal -> ball, for a pair of blockers
    motion: MotionParams = field(default_factory=MotionParams)


def block_point(s: Situation, p: BlockParams = BlockParams()) -> Point:
    """On the line own goal centre -> ball, `distance` (or `fraction` of the way) out, not beyond
    `keep_from_ball` before the ball, shifted sideways by `offset`."""
    gx, gy = OWN_GOAL
    bx, by = s.ball
    dx, dy = bx - gx, by - gy
    d = math.hypot(dx, dy) or 1.0
    ux, uy = dx / d, dy / d
    r = p.distance if p.fraction is None else max(p.fraction * d, p.distance)
    r = min(r, p.max_distance, d - p.keep_from_ball)
    r = max(r, p.min_distance)
    return (gx + ux * r - uy * p.offset, gy + uy * r + ux * p.offset)


class Block(Behavior[Situation, DriveCommand]):
    """Stand on the line between the ball and the own goal (`block_point`), facing the ball; the
    ball is an obstacle on the way there.

    invocation and commitment: pose and ball known."""

    def __init__(self, params: BlockParams = BlockParams(), name: str | None = None) -> None:
        super().__init__(name)
        self.params = params

    def invocation(self, s: Situation) -> bool:
        return s.pose_known and s.ball_known

    def output(self, s: Situation) -> DriveCommand:
        bx, by = s.ball
        return drive(s, block_point(s, self.params), s.direction_to(bx, by), self.params.motion, avoid_ball=True)


@dataclass(frozen=True)
class MarkParams:
    distance: float = 0.9  # m from the opponent towards the own goal centre
    max_x: float = 0.0  # only opponents up to this x (default: in the own half)
    skip_at_ball: float = 1.2  # m: not the opponent this close to the ball (someone else plays it)
    motion: MotionParams = field(default_factory=MotionParams)


def opponent_to_mark(s: Situation, p: MarkParams = MarkParams()) -> Point | None:
    """The opponent nearest to the own goal with x <= `max_x`, not the one at the ball."""
    gx, gy = OWN_GOAL
    best = None
    for ox, oy, _ in s.opponents:
        if ox > p.max_x:
            continue
        if s.ball_known and math.hypot(ox - s.ball[0], oy - s.ball[1]) < p.skip_at_ball:
            continue
        d = math.hypot(ox - gx, oy - gy)
        if best is None or d < best[0]:
            best = (d, (ox, oy))
    return None if best is None else best[1]


def mark_point(opponent: Point, p: MarkParams = MarkParams()) -> Point:
    """`distance` from the opponent on the way to the own goal centre."""
    gx, gy = OWN_GOAL
    ox, oy = opponent
    d = math.hypot(gx - ox, gy - oy) or 1.0
    k = min(p.distance, d)
    return (ox + (gx - ox) / d * k, oy + (gy - oy) / d * k)


class Mark(Behavior[Situation, DriveCommand]):
    """Stand goal side of an opponent (`mark_point`), facing the ball (the opponent if the ball
    is unknown). The opponent is chosen by `select` (default `opponent_to_mark`).

    invocation and commitment: pose known and an opponent to mark."""

    def __init__(self, params: MarkParams = MarkParams(), select: Callable[[Situation], Point | None] | None = None, name: str | None = None) -> None:
        super().__init__(name)
        self.params = params
        self.select = select if select is not None else (lambda s: opponent_to_mark(s, self.params))

    def invocation(self, s: Situation) -> bool:
        return s.pose_known and self.select(s) is not None

    def output(self, s: Situation) -> DriveCommand:
        opp = self.select(s)
        assert opp is not None
        look = s.ball if s.ball_known else opp
        # the marked opponent is the target's neighbour, not an obstacle to go round there
        return drive(s, mark_point(opp, self.params), s.direction_to(*look), self.params.motion)
