"""The situation the skills decide upon: the world belief and the game context of one cycle, with
the few derived facts every skill asks for (the ball relative to the robot, whether it is in the
mouth, the goals, the opponents).

All positions are in the team frame (own goal at x = -9, opponent goal at x = +9) unless a name
says "rel" (robot frame: x forward, y left).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from robot_agent.interfaces import GameContext, TeammateInfo, WorldBelief
from shared.geometry import FIELD, ROBOT

__all__ = ["Situation", "OWN_GOAL", "OPPONENT_GOAL", "wrap", "clip"]

OWN_GOAL = (-FIELD.half_length, 0.0)
OPPONENT_GOAL = (FIELD.half_length, 0.0)

Point = tuple[float, float]


def wrap(a: float) -> float:
    """Angle in [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def clip(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else hi if v > hi else v


@dataclass(frozen=True, eq=False)
class Situation:
    """One cycle's input of the skills. `dt` is the cycle time the acceleration limits use.

    `min_ball_confidence`: below this the ball counts as unknown. `teammate_radius`: an obstacle
    this close to a team-mate's reported position is that team-mate, not an opponent.
    `commanded`: the team-frame velocity (vx, vy, omega) commanded in the previous cycle, if the
    user keeps it; the acceleration limits of the motion skills then act on it rather than on
    the believed velocity (which lags the command by the latencies, so that limits against it
    accelerate more slowly than the limit says). None: the believed velocity."""

    belief: WorldBelief
    context: GameContext
    dt: float = 1.0 / 30.0
    min_ball_confidence: float = 0.05
    teammate_radius: float = 0.5
    commanded: tuple[float, float, float] | None = None

    # -- the robot -----------------------------------------------------------------------------
    @property
    def position(self) -> Point:
        return (self.belief.x, self.belief.y)

    @property
    def heading(self) -> float:
        return self.belief.phi

    @property
    def pose_known(self) -> bool:
        return not self.belief.lost

    def to_robot(self, x: float, y: float) -> Point:
        """A team-frame point in the robot frame."""
        b = self.belief
        c, s = math.cos(b.phi), math.sin(b.phi)
        dx, dy = x - b.x, y - b.y
        return (c * dx + s * dy, -s * dx + c * dy)

    def vector_to_robot(self, vx: float, vy: float) -> Point:
        """A team-frame vector (a velocity) in the robot frame."""
        c, s = math.cos(self.belief.phi), math.sin(self.belief.phi)
        return (c * vx + s * vy, -s * vx + c * vy)

    def distance_to(self, x: float, y: float) -> float:
        return math.hypot(x - self.belief.x, y - self.belief.y)

    def direction_to(self, x: float, y: float) -> float:
        """Team-frame angle of the way from the robot to (x, y)."""
        return math.atan2(y - self.belief.y, x - self.belief.x)

    def motion_reference(self) -> tuple[float, float, float]:
        """The team-frame velocity (vx, vy, omega) the acceleration limits act on: `commanded`
        if given, else the believed velocity."""
        if self.commanded is not None:
            return self.commanded
        b = self.belief
        return (b.vx, b.vy, b.omega)

    def heading_error(self, heading: float) -> float:
        """How far the robot must turn (counter-clockwise positive) to face `heading`."""
        return wrap(heading - self.belief.phi)

    # -- the ball ------------------------------------------------------------------------------
    @property
    def ball_known(self) -> bool:
        ball = self.belief.ball
        return ball.source != "none" and ball.confidence >= self.min_ball_confidence

    @property
    def ball(self) -> Point:
        return (self.belief.ball.x, self.belief.ball.y)

    @property
    def ball_velocity(self) -> Point:
        return (self.belief.ball.vx, self.belief.ball.vy)

    @property
    def ball_speed(self) -> float:
        return math.hypot(self.belief.ball.vx, self.belief.ball.vy)

    @property
    def ball_rel(self) -> Point:
        """The ball in the robot frame."""
        return self.to_robot(*self.ball)

    @property
    def ball_distance(self) -> float:
        return self.distance_to(*self.ball)

    @property
    def ball_bearing(self) -> float:
        """Robot-frame angle of the ball (0: straight ahead)."""
        rx, ry = self.ball_rel
        return math.atan2(ry, rx)

    @property
    def ball_in_mouth(self) -> bool:
        """The world model says the robot has the ball, or the believed ball lies in the mouth
        (in front of the kicker, within a few cm of where it rests there)."""
        if self.belief.ball_possession:
            return True
        if not self.ball_known:
            return False
        rx, ry = self.ball_rel
        return rx > 0.0 and self.ball_distance < ROBOT.mouth_distance + 0.06 and abs(math.atan2(ry, rx)) < ROBOT.mouth_half_angle

    @property
    def mouth(self) -> Point:
        """Team-frame point where a ball in the mouth rests."""
        b = self.belief
        return (b.x + ROBOT.mouth_distance * math.cos(b.phi), b.y + ROBOT.mouth_distance * math.sin(b.phi))

    # -- the others ----------------------------------------------------------------------------
    @property
    def own_goal(self) -> Point:
        return OWN_GOAL

    @property
    def opponent_goal(self) -> Point:
        return OPPONENT_GOAL

    @property
    def obstacles(self) -> list[tuple[float, float, float]]:
        """All obstacles (team-mates and opponents) as (x, y, radius)."""
        return [(o.x, o.y, o.radius) for o in self.belief.obstacles]

    @property
    def opponents(self) -> list[tuple[float, float, float]]:
        """The obstacles that are not at a team-mate's reported position."""
        mates = [(m.x, m.y) for m in self.belief.teammates if m.number != self.context.number]
        lim = self.teammate_radius**2
        return [
            (o.x, o.y, o.radius)
            for o in self.belief.obstacles
            if all((o.x - mx) ** 2 + (o.y - my) ** 2 > lim for mx, my in mates)
        ]

    def teammate(self, number: int) -> TeammateInfo | None:
        for m in self.belief.teammates:
            if m.number == number:
                return m
        return None
