"""Role assignment by the coach (paper 5.2): every robot gets a role from the number of active
robots and the situation; the coach may change roles as the game goes. A robot silent for more
than a second is inactive and its role goes to another.

This is the spine's rule set (later work replaces it with cost-based optimal assignment):
- the goalkeeper is robot 1 if it is active, else the active robot with the lowest number;
- the attacker is the field player nearest to the team's ball, and only changes when another is
  nearer by more than `hysteresis` metres (so that roles do not swap back and forth);
- the remaining robots defend: the two deepest as left and right defender (by their y position,
  +y is left when facing the opponent goal), a third supports; one alone is the defender.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

FIELD_ROLES = ("attacker", "defender_left", "defender_right", "supporter", "supporter")


@dataclass(frozen=True)
class RobotSituation:
    number: int
    x: float
    y: float


class RoleAssigner:
    def __init__(self, hysteresis: float = 1.0) -> None:
        self.hysteresis = hysteresis
        self.roles: dict[int, str] = {}
        self.epoch = 0

    def assign(self, active: list[RobotSituation], ball: tuple[float, float] | None) -> dict[int, str]:
        """Roles for the active robots; `epoch` increases whenever the assignment changes."""
        roles: dict[int, str] = {}
        if active:
            by_number = sorted(active, key=lambda r: r.number)
            keeper = next((r for r in by_number if r.number == 1), by_number[0])
            roles[keeper.number] = "goalkeeper"
            field = [r for r in by_number if r.number != keeper.number]
            if field:
                attacker = self._attacker(field, ball)
                roles[attacker.number] = "attacker"
                rest = sorted((r for r in field if r.number != attacker.number), key=lambda r: (r.x, r.number))
                if len(rest) == 1:
                    roles[rest[0].number] = "defender"
                elif rest:
                    defenders, supporters = rest[:2], rest[2:]
                    left, right = sorted(defenders, key=lambda r: (-r.y, r.number))
                    roles[left.number] = "defender_left"
                    roles[right.number] = "defender_right"
                    for r in supporters:
                        roles[r.number] = "supporter"
        if roles != self.roles:
            self.roles = roles
            self.epoch += 1
        return roles

    def _attacker(self, field: list[RobotSituation], ball: tuple[float, float] | None) -> RobotSituation:
        current = next((r for r in field if self.roles.get(r.number) == "attacker"), None)
        if ball is None:
            return current or min(field, key=lambda r: -r.x)
        dist = {r.number: math.hypot(r.x - ball[0], r.y - ball[1]) for r in field}
        best = min(field, key=lambda r: (dist[r.number], r.number))
        if current is not None and dist[current.number] <= dist[best.number] + self.hysteresis:
            return current
        return best
