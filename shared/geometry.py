"""Field, ball and robot dimensions shared by every process (MSL rules of 2007/2008, paper 2.2).

Coordinates: metres and radians. Two frames are used:

- the *global* frame of the simulator and the dashboard: origin at the centre spot, x along the
  length (blue's own goal at x = -9 in the first half), y across, counter-clockwise angles;
- the *team* frame of a team's robots and its coach: the same field, seen so that the team's own
  goal is always at x = -length/2. For the team defending the -x goal it equals the global frame,
  for the other it is the global frame rotated by 180 degrees (the field is point-symmetric, so a
  robot cannot tell the difference; only the start pose it is given matters).

`FieldGeometry.lines()` returns the white markings as segments and arcs; the simulator's camera
model, the world model's localization map and the dashboard all draw from it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Segment:
    """A straight white line, from (x0, y0) to (x1, y1)."""

    x0: float
    y0: float
    x1: float
    y1: float


@dataclass(frozen=True)
class Arc:
    """A white circular line around (cx, cy) with radius r, from angle a0 to a1 (counter-clockwise)."""

    cx: float
    cy: float
    r: float
    a0: float
    a1: float


@dataclass(frozen=True)
class FieldGeometry:
    """Dimensions of an MSL field. Defaults: the 18 x 12 m field of the paper's time."""

    length: float = 18.0
    width: float = 12.0
    line_width: float = 0.125
    centre_circle_radius: float = 2.0
    goal_area_depth: float = 0.75
    goal_area_width: float = 3.5
    penalty_area_depth: float = 2.25
    penalty_area_width: float = 6.5
    penalty_mark_distance: float = 3.0
    corner_arc_radius: float = 0.75
    goal_width: float = 2.0  # inner width, between the posts
    goal_height: float = 1.0
    goal_depth: float = 0.5
    post_radius: float = 0.0625
    border: float = 1.0  # safety area beyond the lines, closed by a wall

    @property
    def half_length(self) -> float:
        return self.length / 2.0

    @property
    def half_width(self) -> float:
        return self.width / 2.0

    def lines(self) -> tuple[list[Segment], list[Arc]]:
        """All white field markings (line centres), in either frame (the field is symmetric)."""
        hl, hw = self.half_length, self.half_width
        segs = [
            Segment(-hl, -hw, hl, -hw),
            Segment(-hl, hw, hl, hw),
            Segment(-hl, -hw, -hl, hw),
            Segment(hl, -hw, hl, hw),
            Segment(0.0, -hw, 0.0, hw),
        ]
        for s in (-1.0, 1.0):
            x = s * hl
            ga, pa = self.goal_area_width / 2.0, self.penalty_area_width / 2.0
            xg = x - s * self.goal_area_depth
            xp = x - s * self.penalty_area_depth
            segs += [
                Segment(x, -ga, xg, -ga),
                Segment(x, ga, xg, ga),
                Segment(xg, -ga, xg, ga),
                Segment(x, -pa, xp, -pa),
                Segment(x, pa, xp, pa),
                Segment(xp, -pa, xp, pa),
            ]
        r = self.corner_arc_radius
        arcs = [
            Arc(0.0, 0.0, self.centre_circle_radius, 0.0, 2.0 * math.pi),
            Arc(-hl, -hw, r, 0.0, math.pi / 2),
            Arc(hl, -hw, r, math.pi / 2, math.pi),
            Arc(hl, hw, r, math.pi, 1.5 * math.pi),
            Arc(-hl, hw, r, 1.5 * math.pi, 2.0 * math.pi),
        ]
        return segs, arcs

    def posts(self) -> list[tuple[float, float]]:
        """Centres of the four goal posts."""
        hl, g = self.half_length, self.goal_width / 2.0 + self.post_radius
        return [(-hl, -g), (-hl, g), (hl, -g), (hl, g)]

    def in_field(self, x: float, y: float, margin: float = 0.0) -> bool:
        return abs(x) <= self.half_length + margin and abs(y) <= self.half_width + margin


@dataclass(frozen=True)
class BallSpec:
    radius: float = 0.11  # FIFA size 5: 22 cm diameter
    mass: float = 0.45


@dataclass(frozen=True)
class RobotSpec:
    """Body of a Tribots-like robot: round, 3 omni wheels, kicker at the front (paper fig. 2)."""

    radius: float = 0.25
    height: float = 0.80
    mass: float = 30.0
    wheel_radius: float = 0.04
    wheel_distance: float = 0.20  # from the centre to each wheel's contact point
    # Wheel positions as angles from the robot's heading (counter-clockwise). The drive axis of
    # wheel i is perpendicular to its position vector.
    wheel_angles: tuple[float, float, float] = field(
        default=(math.radians(60.0), math.radians(180.0), math.radians(300.0))
    )
    max_speed: float = 3.0
    max_kick_speed: float = 7.0
    # the ball rests against the front at this distance from the centre when it is "in the mouth"
    mouth_distance: float = 0.25 + 0.11 - 0.03
    mouth_half_angle: float = math.radians(22.0)
    camera_height: float = 0.72  # focal point of the omnidirectional camera above the floor


FIELD = FieldGeometry()
BALL = BallSpec()
ROBOT = RobotSpec()

TEAMS = ("blue", "yellow")


def other_team(team: str) -> str:
    return "yellow" if team == "blue" else "blue"


def team_sign(team: str, second_half: bool) -> float:
    """+1 if `team` defends the -x goal of the global frame, -1 otherwise.

    Blue defends -x in the first half; the teams change ends at half time.
    """
    s = 1.0 if team == "blue" else -1.0
    return -s if second_half else s


def own_goal_colour(team: str, second_half: bool) -> str:
    """The colour of the goal `team` defends: the MSL goals of the paper's time were coloured, the
    blue one at global x = -9 and the yellow one at +9."""
    return "blue" if team_sign(team, second_half) > 0 else "yellow"


def to_team_frame(sign: float, x: float, y: float, phi: float) -> tuple[float, float, float]:
    """Global pose -> team pose (and back: the map is its own inverse)."""
    if sign > 0:
        return x, y, phi
    return -x, -y, wrap_angle(phi + math.pi)


def wrap_angle(a: float) -> float:
    """Angle in [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi
