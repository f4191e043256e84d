"""Where each role stands: the places of the formation as pure functions of the situation, used
by the positioning behaviours of normal play and of set plays alike.

- `keeper_place`: on an arc in front of the own goal centre, on the line to the ball (a ball
  beside the goal near the goal line: at the near post);
- `block_place`: a defender on the line ball -> own goal, offset to its side, never up the
  field beyond the team's ``defensive_line``; with the ball well over on the other side it
  covers its side of the goal;
- `support_place`: the supporter ahead of and across from the ball, waiting for rebounds in
  front of the opponent goal once the ball is in the opponent half; a second supporter (the
  offensive formation) takes the ball's side and the second ball: some 5 m out from the goal line
  when the first waits by the goal, farther up the field as an outlet when the ball is in the
  own half;
- `offer_place`: a field player offering itself for a pass when a team-mate has the ball.
"""

from __future__ import annotations

import math

from robot_agent.behavior.skills.situation import OWN_GOAL, Point, clip
from robot_agent.behavior.strategy.common import keep_outside
from robot_agent.behavior.strategy.situation import PlaySituation
from shared.geometry import FIELD, ROBOT

__all__ = ["block_place", "keeper_place", "offer_place", "second_supporter", "support_place", "support_side"]

_HL, _HW = FIELD.half_length, FIELD.half_width
NEAR_POST_X = ROBOT.radius + 0.05  # m in front of the goal line ...
NEAR_POST_Y = FIELD.goal_width / 2.0 - ROBOT.radius + 0.05  # ... and from the goal centre: the body covers the post


def keeper_place(s: PlaySituation, bx: float, by: float) -> Point:
    """On the arc of `keeper_radius` about the own goal centre, on the way to the ball (at most
    `keeper_max_angle` to the side). A ball wider than that, beside the goal near the goal line,
    draws the keeper along to the near post (`NEAR_POST_X`, `NEAR_POST_Y`), reached with the
    ball level with the goal line: at the arc's end a ball played along the line squeezed past
    the keeper's side at the post (an opponent corner, in a tournament game)."""
    p = s.params
    gx, gy = OWN_GOAL
    raw = math.atan2(by - gy, max(bx - gx, 1e-3))
    a = clip(raw, -p.keeper_max_angle, p.keeper_max_angle)
    x, y = gx + p.keeper_radius * math.cos(a), gy + p.keeper_radius * math.sin(a)
    wide = abs(raw) - p.keeper_max_angle
    if wide > 0.0:
        k = min(wide / (0.5 * math.pi - p.keeper_max_angle), 1.0)
        px, py = gx + NEAR_POST_X, math.copysign(NEAR_POST_Y, raw)
        x, y = x + (px - x) * k, y + (py - y) * k
    return (x, y)


def block_place(s: PlaySituation, bx: float, by: float, side: float) -> Point:
    """On the line ball -> own goal centre, a fraction of the way out, offset to `side` (+1
    left, -1 right, 0 centre); with the ball well over on the other side, the side's defender
    covers its side of the goal deeper. Never beyond the `defensive_line`."""
    p = s.params
    gx, gy = OWN_GOAL
    if side != 0.0 and by * side < -1.0:
        return (gx + p.cover_x, side * p.cover_y)
    dx, dy = bx - gx, by - gy
    d = math.hypot(dx, dy) or 1.0
    ux, uy = dx / d, dy / d
    r = clip(p.defender_fraction * d, p.defender_min, 8.0)
    r = min(r, max(d - 0.8, p.defender_min))  # never beyond the ball
    x = gx + ux * r - uy * side * p.defender_offset
    y = gy + uy * r + ux * side * p.defender_offset
    line = s.team.defensive_line
    if x > line:  # hold the line: slide back along the way to the goal
        k = (line - gx) / max(x - gx, 1e-6)
        x, y = gx + (x - gx) * k, gy + (y - gy) * k
    return (x, y)


def second_supporter(s: PlaySituation) -> bool:
    """Of two supporters, the one with the higher shirt number plays the second's places."""
    if s.role != "supporter":
        return False
    me = s.context.number
    return any(m.role == "supporter" and m.number < me for m in s.field_mates)


def support_side(s: PlaySituation, by: float) -> float:
    """The side of the field the supporter offers itself on: across from the ball (a second
    supporter: the ball's side)."""
    if abs(by) < 0.5:
        side = 1.0 if s.context.number % 2 else -1.0
    else:
        side = -1.0 if by > 0.0 else 1.0
    return -side if second_supporter(s) else side


def support_place(s: PlaySituation) -> Point:
    """Ahead of and across from the ball; with the ball in the opponent half, for rebounds in
    front of the goal on the far side; near the goal, close by the scramble off the shot's line.
    Keeps `support_distance` from the ball."""
    p = s.params
    bx, by = s.ball
    side = support_side(s, by)
    if second_supporter(s):
        if bx > 0.0:  # the second ball: behind the ball, some 5 m out from the goal line at most, on its side
            tx = min(p.rebound_x - 2.6, bx - 1.0)
            ty = clip(side * (p.rebound_y + 1.2), -_HW + 0.8, _HW - 0.8)
        else:  # an outlet up the field
            tx = clip(bx + p.support_ahead + 3.0, -_HL + 3.0, p.rebound_x - 2.6)
            ty = clip(by + side * p.support_side, -_HW + 0.8, _HW - 0.8)
        return keep_outside(tx, ty, (bx, by, p.support_distance))
    if bx > _HL - 5.5:
        gx, gy = _HL - bx, -by
        a = math.atan2(gy, gx) + side * math.radians(55.0)
        tx = min(bx + 2.0 * math.cos(a), _HL - 1.2)
        ty = by + 2.0 * math.sin(a)
    elif bx > 0.0:
        tx, ty = p.rebound_x, side * p.rebound_y
    else:
        tx = clip(bx + p.support_ahead, -_HL + 3.0, p.rebound_x)
        ty = clip(by + side * p.support_side, -_HW + 0.8, _HW - 0.8)
    return keep_outside(tx, ty, (bx, by, p.support_distance))


def offer_place(s: PlaySituation, bx: float, by: float) -> Point:
    """A team-mate has the ball at (bx, by): offer a pass ahead of it, across, 3-4 m away, in
    a lane free of opponents (the first of a few candidates with a clear line)."""
    side = support_side(s, by)
    best = None
    for ahead, across in ((2.5, 2.5), (3.5, 1.0), (1.5, 3.5), (3.0, -1.5)):
        tx = clip(bx + ahead, -_HL + 2.0, _HL - 1.5)
        ty = clip(by + side * across, -_HW + 0.7, _HW - 0.7)
        if s.clear_line((bx, by), (tx, ty), end_margin=0.5):
            best = (tx, ty)
            break
    if best is None:
        best = (clip(bx + 2.5, -_HL + 2.0, _HL - 1.5), clip(by + side * 2.5, -_HW + 0.7, _HW - 0.7))
    return keep_outside(best[0], best[1], (bx, by, 1.8))
