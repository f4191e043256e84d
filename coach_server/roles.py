"""Role assignment by the coach (paper 5.2): every robot gets a role from the situation and the
number of active robots; the coach may change roles as the game goes. A robot silent for more
than a second is inactive and its role goes to another (at the next exchange).

`OptimalRoleAssigner` (below) decides the situation, the formation and the matching of robots to
roles; robots that hear nothing from the coach fall back to `robot_agent.role_fallback`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# ----------------------------------------------------------------------------------------------
# Cost-based optimal assignment (issue 5)
# ----------------------------------------------------------------------------------------------

ROLE_LIMITS: dict[str, tuple[int, int]] = {  # role: (minimum, maximum) robots playing it
    "goalkeeper": (1, 1),
    "attacker": (0, 1),
    "supporter": (0, 2),
    "defender": (0, 1),
    "defender_left": (0, 1),
    "defender_right": (0, 1),
}

# the roles for k active robots, per situation (the first k of these are the formation); every
# list respects ROLE_LIMITS (checked by the tests)
FORMATIONS: dict[str, dict[int, tuple[str, ...]]] = {
    "defence": {
        1: ("goalkeeper",),
        2: ("goalkeeper", "attacker"),
        3: ("goalkeeper", "attacker", "defender"),
        4: ("goalkeeper", "attacker", "defender_left", "defender_right"),
        5: ("goalkeeper", "attacker", "defender_left", "defender_right", "supporter"),
    },
    "attack": {
        1: ("goalkeeper",),
        2: ("goalkeeper", "attacker"),
        3: ("goalkeeper", "attacker", "supporter"),
        4: ("goalkeeper", "attacker", "supporter", "defender"),
        5: ("goalkeeper", "attacker", "supporter", "defender_left", "defender_right"),
    },
}


# five robots in the other formation styles (fewer robots: the balanced ones)
STYLE_FIVE: dict[str, tuple[str, ...]] = {
    "offensive": ("goalkeeper", "attacker", "supporter", "supporter", "defender"),
    "defensive": ("goalkeeper", "attacker", "defender_left", "defender_right", "defender"),
}


def formation_of(situation: str, k: int, style: str = "balanced") -> list[str]:
    """The roles for k active robots: the formation table of the situation, or of the style for
    five; more than five robots: the rest support."""
    if k <= 0:
        return []
    table = FORMATIONS[situation]
    if k == 5 and style in STYLE_FIVE:
        return list(STYLE_FIVE[style])
    if k in table:
        return list(table[k])
    return formation_of(situation, max(table), style) + ["supporter"] * (k - max(table))


@dataclass(frozen=True)
class TeamSituation:
    """What the assignment decides upon besides the robots: the team's ball (team frame, None if
    nobody knows it) and whether a robot of the team has it."""

    ball: tuple[float, float] | None
    possession: bool = False


@dataclass(frozen=True)
class Candidate:
    """An active robot as the assignment sees it."""

    number: int
    x: float
    y: float
    stuck: bool = False
    lost: bool = False  # its self-localization is lost: it knows not where it is
    keeper_camera: bool = False  # it carries the goalkeeper's stereo camera pair


def role_anchor(role: str, ball: tuple[float, float] | None, supporter_index: int = 0) -> tuple[float, float]:
    """Where a robot of this role is wanted now (team frame: own goal at x = -9)."""
    bx, by = ball if ball is not None else (0.0, 0.0)
    if role == "goalkeeper":
        return (-8.4, max(-1.0, min(1.0, 0.15 * by)))
    if role == "attacker":
        return (bx, by)
    if role == "supporter":
        side = 1.0 if supporter_index % 2 == 0 else -1.0
        return (max(-6.0, min(7.0, bx - 1.5)), max(-5.0, min(5.0, by + side * 3.0 * (1.0 if by <= 0 else -1.0))))
    dx = max(-7.5, min(-2.0, 0.5 * (bx - 9.0)))  # between the ball and the own goal, never beyond the centre
    if role == "defender_left":
        return (dx, max(1.0, min(4.0, 0.5 * by + 2.0)))
    if role == "defender_right":
        return (dx, max(-4.0, min(-1.0, 0.5 * by - 2.0)))
    return (dx, max(-3.0, min(3.0, 0.5 * by)))  # defender


class OptimalRoleAssigner:
    """Role assignment of paper 5.2 as an optimal matching (issue 5).

    1. The situation: *attack* while the team has the ball or the ball is beyond
       `attack_x` (team frame), *defence* once it is behind `defend_x` without possession; in
       between the situation stays what it was (hysteresis on where the ball is).
    2. The formation: the roles of `FORMATIONS[situation][k]` for k active robots (more than
       five: the rest support), each role within its `ROLE_LIMITS` (exactly one goalkeeper).
    3. The cost of robot i in role j: the distance from the robot to the role's anchor
       (`role_anchor`); what a robot can do: `keeper_camera_bonus` metres less in goal for the
       robot that carries the goalkeeper's stereo camera pair, `stuck_penalty` more in a field
       role for a stuck or lost robot (twice that as attacker).
    4. Hysteresis: a robot's current role costs `keep_bonus` metres less, so roles change only
       when the new assignment is better by more than that; the goalkeeper keeps the goal by a
       larger `keeper_keep_bonus` (a change in goal is a risk).
    5. The matching is scipy's `linear_sum_assignment` (optimal, Jonker-Volgenant).

    `epoch` increases whenever the assignment changes; `situation` is the last one decided.
    """

    def __init__(
        self,
        attack_x: float = 1.0,
        defend_x: float = -1.0,
        keep_bonus: float = 2.5,
        keeper_keep_bonus: float = 4.0,
        keeper_camera_bonus: float = 3.0,
        stuck_penalty: float = 6.0,
    ) -> None:
        from scipy.optimize import linear_sum_assignment  # the coach has the memory for scipy

        self._lsa = linear_sum_assignment
        self.attack_x, self.defend_x = attack_x, defend_x
        self.keep_bonus, self.keeper_keep_bonus = keep_bonus, keeper_keep_bonus
        self.keeper_camera_bonus, self.stuck_penalty = keeper_camera_bonus, stuck_penalty
        self.roles: dict[int, str] = {}
        self.situation = "defence"
        self.formation_style = "balanced"  # the strategy parameter `formation`
        self.epoch = 0

    def _situation(self, team: TeamSituation) -> str:
        if team.possession:
            return "attack"
        if team.ball is None:
            return self.situation
        if team.ball[0] >= self.attack_x:
            return "attack"
        if team.ball[0] <= self.defend_x:
            return "defence"
        return self.situation

    def formation(self, situation: str, k: int) -> list[str]:
        """The roles for k robots in this situation, in the strategy's formation style."""
        return formation_of(situation, k, self.formation_style)

    def cost(self, c: Candidate, role: str, anchor: tuple[float, float]) -> float:
        d = math.hypot(c.x - anchor[0], c.y - anchor[1])
        if role == "goalkeeper":
            if c.keeper_camera:
                d -= self.keeper_camera_bonus
        elif c.stuck or c.lost:
            d += self.stuck_penalty * (2.0 if role == "attacker" else 1.0)
        if self.roles.get(c.number) == role:
            d -= self.keeper_keep_bonus if role == "goalkeeper" else self.keep_bonus
        return d

    def assign(self, active: list[Candidate], team: TeamSituation) -> dict[int, str]:
        self.situation = self._situation(team)
        robots = sorted(active, key=lambda c: c.number)
        slots = self.formation(self.situation, len(robots))
        roles: dict[int, str] = {}
        if robots:
            anchors, sup = [], 0
            for r in slots:
                anchors.append(role_anchor(r, team.ball, sup))
                sup += r == "supporter"
            cost = np.array([[self.cost(c, r, a) for r, a in zip(slots, anchors)] for c in robots])
            rows, cols = self._lsa(cost)
            roles = {robots[i].number: slots[j] for i, j in zip(rows.tolist(), cols.tolist())}
        if roles != self.roles:
            self.roles = roles
            self.epoch += 1
        return roles
