"""`PlaySituation`: the skills' `Situation` with the facts of a whole game that the strategy's
conditions ask for, each computed at most once a cycle (`shared.lazy.cached_property` on a fresh
situation per cycle): the referee phase as the team sees it, the role, the opponents and
obstacles, where this robot meets the ball, whether it is the team's nearest field player, the
captain's announcements, the keep-off circle of a set play, the goal aim, ...

Conditions of behaviours must be cheap (they are asked several times a cycle by the arbitrators
above them), so they read these cached facts rather than computing geometry themselves.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, TypeVar

from robot_agent.behavior.skills import InterceptParams, meet_point
from robot_agent.behavior.skills.kicks import ShootParams, beats_keeper, inside_posts, opponent_keeper
from robot_agent.behavior.skills.situation import Point, Situation, clip
from robot_agent.behavior.strategy.params import StrategyParams, TeamStrategy
from robot_agent.behavior.strategy.team import PassAnnouncement, TeamMemory
from robot_agent.interfaces import TeammateInfo
from shared.geometry import BALL, FIELD, ROBOT
from shared.lazy import cached_property

T = TypeVar("T")

__all__ = ["PlaySituation", "FIELD_ROLES", "ROLES", "DEFAULT_PARAMS", "shot_window"]

FIELD_ROLES = ("attacker", "supporter", "defender_left", "defender_right", "defender")
ROLES = ("goalkeeper",) + FIELD_ROLES

DEFAULT_PARAMS = StrategyParams()
_HL, _HW = FIELD.half_length, FIELD.half_width
_GOAL_AIMS = (0.6, -0.6, 0.3, -0.3, 0.0)  # m from the goal centre, scaled down for far shots
BLOCK_SPEED = 2.0  # m/s a field opponent steps sideways into a shot's way (`PlaySituation.block_margin`)
BLOCK_CAP = 1.0  # s: a margin this large is as good as any
AIM_TOLERANCE = math.tan(math.radians(1.5))  # the heading's error at a shot (the simple world model's is 1-2 degrees), per m to the goal
SHOT_MARGIN = 0.08  # m inside the posts (and the ball) a shot is predicted to cross the goal line at least
AIM_MARGIN = 0.18  # m: the outer goal aims lie inside the posts by `SHOT_MARGIN` and 0.1 m to spare


def shot_window(d: float, margin: float = SHOT_MARGIN) -> float:
    """How far from the goal centre a shot from `d` m may be predicted to cross the goal line:
    inside the posts by the ball, `margin` and what the heading's error (`AIM_TOLERANCE`, the
    world model's and the kicker's) makes of the way there."""
    return inside_posts(margin) - AIM_TOLERANCE * d


BALL_INTO_GOAL_MARGIN = 0.3  # m beyond the posts
DEEP_SET_PIECE_X = -4.0  # m (team frame): an own free kick or kick-in short of this is a defender's
# an announced pass is over once played and stopped (`PlaySituation.announced_pass_stopped`): the
# ball slower than this ...
PASS_STOPPED_SPEED = 0.3  # m/s
PASS_AWAY_FROM_SENDER = 1.0  # m ... and this far from the sender's reported place
PASS_MIN_AGE = 0.3  # s since the announcement (the sender's place is relayed with some delay)
# a team-mate's report older than this claims its own obstacle farther than `teammate_radius`
# (`PlaySituation.opponents`): by this much a second more, up to the most
MATE_CLAIM_AGE, MATE_CLAIM_SPEED, MATE_CLAIM_MAX = 0.2, 1.0, 1.2


def rule_ball_spot(set_piece: str | None, own: bool, last: Point) -> Point:
    """Where the rules put the ball for a set piece after it went out near `last` (team frame):
    a kick-in on the touch line where it went out, a corner at the corner of that side (at the
    opponent goal for an own corner), a goal kick in the goal area of the team taking it; else
    `last`."""
    x, y = last
    sy = 1.0 if y >= 0.0 else -1.0
    if set_piece == "throwin":
        return (max(-_HL + 0.5, min(_HL - 0.5, x)), sy * (_HW - 0.25))
    if set_piece == "corner":
        return ((1.0 if own else -1.0) * (_HL - 0.25), sy * (_HW - 0.25))
    if set_piece == "goalkick":
        return ((-1.0 if own else 1.0) * (_HL - 1.0), sy * 1.0)
    return last


@dataclass(frozen=True, eq=False)
class PlaySituation(Situation):
    """One cycle's input of the strategy. `memory` is the robot's `TeamMemory` (None: no
    messages); `team` the live strategy parameters; `aim_memory` the goal aim chosen before (so
    that the aim does not flip between two equal corners)."""

    params: StrategyParams = DEFAULT_PARAMS
    team: TeamStrategy = field(default_factory=TeamStrategy)
    memory: TeamMemory | None = None
    aim_memory: Any = None

    def once(self, key: Any, compute: Callable[..., T], *args: Any) -> T:
        """`compute(*args)`, once a cycle: kept in this situation under `key` (a fact that
        several behaviours, or one behaviour's several conditions, ask for in a cycle)."""
        d = self.__dict__
        if key in d:
            return d[key]
        out = d[key] = compute(*args)
        return out

    # -- the game -----------------------------------------------------------------------------
    @property
    def time(self) -> float:
        return self.belief.time

    @cached_property
    def referee_phase(self) -> str:
        """The referee phase as the robot's `RefereeState` says ("running" without one)."""
        ref = self.context.referee
        return "running" if ref is None else ref.phase

    @cached_property
    def phase(self) -> str:
        """The phase the team plays in: the referee phase, except that an opponent set play a
        team-mate saw taken (``setplay_taken``) runs already (paper 5.3)."""
        ph = self.referee_phase
        if ph == "set_piece" and not self.own_set_piece and self.memory is not None:
            taken = self.memory.set_play_taken_at
            ref = self.context.referee
            since = ref.phase_since if ref is not None else 0.0
            if taken is not None and taken >= since - 0.05:
                return "running"
        return ph

    @cached_property
    def set_piece(self) -> str | None:
        ref = self.context.referee
        return None if ref is None else ref.set_piece

    @cached_property
    def own_set_piece(self) -> bool:
        ref = self.context.referee
        return bool(ref is not None and ref.own_set_piece)

    @cached_property
    def last_command(self) -> str | None:
        ref = self.context.referee
        return None if ref is None else ref.last_command

    @cached_property
    def set_piece_elapsed(self) -> float:
        """Seconds since START of the set piece being taken (0 before)."""
        ref = self.context.referee
        if ref is None or ref.set_piece_start_time is None or self.referee_phase != "set_piece":
            return 0.0
        return max(0.0, self.time - ref.set_piece_start_time)

    @cached_property
    def role(self) -> str:
        r = self.context.role
        return r if r in ROLES else "defender"

    @cached_property
    def side(self) -> float:
        """+1 for the left defender, -1 for the right, 0 otherwise."""
        return {"defender_left": 1.0, "defender_right": -1.0}.get(self.role, 0.0)

    # -- the others ---------------------------------------------------------------------------
    @cached_property
    def obstacles(self) -> list[tuple[float, float, float]]:  # type: ignore[override]
        """Believed obstacles, and team-mates at their reported places not already among them."""
        out = [(o.x, o.y, o.radius) for o in self.belief.obstacles]
        for m in self.mates:
            if all((m.x - x) ** 2 + (m.y - y) ** 2 > 0.16 for x, y, _ in out):
                out.append((m.x, m.y, ROBOT.radius))
        return out

    @cached_property
    def opponents(self) -> list[tuple[float, float, float]]:  # type: ignore[override]
        """Believed obstacles that are not team-mates: none within `teammate_radius` of a
        team-mate's reported place (carried on to now, `predict_teammates`), and none that a
        team-mate with an old report claims: its nearest obstacle within a radius that grows
        with the report's age (`MATE_CLAIM_SPEED` from `MATE_CLAIM_AGE` on, at most
        `MATE_CLAIM_MAX`), if it has none within `teammate_radius`. In games the coach's news
        of a team-mate is 0.33 s old in the median and 0.9 s in the 90th percentile (session 28,
        a traced game), and a team-mate turning or braking meanwhile is 0.5-1 m from the place
        predicted: its own obstacle was taken for an opponent beside it, that marked it and
        blocked the lines to it."""
        obs = self.belief.obstacles
        lim = self.teammate_radius**2
        mates = self.mates
        keep = [all((o.x - m.x) ** 2 + (o.y - m.y) ** 2 > lim for m in mates) for o in obs]
        for m in mates:
            r = min(self.teammate_radius + MATE_CLAIM_SPEED * max(m.age - MATE_CLAIM_AGE, 0.0), MATE_CLAIM_MAX)
            if r <= self.teammate_radius:
                continue
            best, bd = -1, r * r
            for i, o in enumerate(obs):
                d2 = (o.x - m.x) ** 2 + (o.y - m.y) ** 2
                if d2 <= lim:
                    best = -1
                    break  # it has its obstacle
                if keep[i] and d2 < bd:
                    best, bd = i, d2
            if best >= 0:
                keep[best] = False
        return [(o.x, o.y, o.radius) for o, k in zip(obs, keep) if k]

    @cached_property
    def mates(self) -> list[TeammateInfo]:
        """The other robots of the team (as the coach last told)."""
        return [m for m in self.belief.teammates if m.number != self.context.number]

    @cached_property
    def field_mates(self) -> list[TeammateInfo]:
        return [m for m in self.mates if m.role != "goalkeeper"]

    # -- the ball -----------------------------------------------------------------------------
    @cached_property
    def ball_known(self) -> bool:  # type: ignore[override]
        ball = self.belief.ball
        return ball.source != "none" and ball.confidence >= self.min_ball_confidence

    @cached_property
    def ball_in_mouth(self) -> bool:  # type: ignore[override]
        return Situation.ball_in_mouth.fget(self)  # type: ignore[attr-defined]

    @cached_property
    def ball_speed(self) -> float:  # type: ignore[override]
        return math.hypot(self.belief.ball.vx, self.belief.ball.vy)

    @cached_property
    def ball_distance(self) -> float:  # type: ignore[override]
        return self.distance_to(self.belief.ball.x, self.belief.ball.y)

    @cached_property
    def meet(self) -> tuple[float, float, float]:
        """(time, x, y) at which this robot meets the ball (`meet_point`)."""
        p = self.params
        return meet_point(self, InterceptParams(rolling_decel=p.rolling_decel, meet_speed=p.meet_speed))

    def meet_time_of(self, x: float, y: float) -> float:
        """Rough time a robot at (x, y) needs to the ball (straight, at `meet_speed`)."""
        bx, by = self.ball
        return max(math.hypot(bx - x, by - y) - 0.4, 0.0) / self.params.meet_speed

    @cached_property
    def my_ball_time(self) -> float:
        t, mx, my = self.meet
        return max(t, max(math.hypot(mx - self.belief.x, my - self.belief.y) - 0.4, 0.0) / self.params.meet_speed)

    @cached_property
    def nearest_to_ball(self) -> bool:
        """No field-playing team-mate is (clearly) nearer to the ball than this robot."""
        if not self.ball_known:
            return False
        bx, by = self.ball
        mine = self.ball_distance
        for m in self.field_mates:
            d = math.hypot(m.x - bx, m.y - by)
            if d < mine - 0.05 or (abs(d - mine) <= 0.05 and m.number < self.context.number):
                return False
        return True

    @cached_property
    def ball_rolling_to_me(self) -> bool:
        """The ball rolls towards this robot and will pass it within reach."""
        if not self.ball_known:
            return False
        ball = self.belief.ball
        sp = self.ball_speed
        if sp < 0.6:
            return False
        rx, ry = self.belief.x - ball.x, self.belief.y - ball.y
        along = (rx * ball.vx + ry * ball.vy) / sp
        if along <= 0.0 or along > sp * sp / (2.0 * self.params.rolling_decel) + 0.3:
            return False
        return abs(rx * ball.vy - ry * ball.vx) / sp < 0.9

    @cached_property
    def own_goal_line_y(self) -> float | None:
        """Where the believed ball's line crosses the own goal line (y), if the ball is known and
        comes nearer to it; None otherwise."""
        if not self.ball_known:
            return None
        ball = self.belief.ball
        if ball.vx > -0.05:
            return None
        return ball.y + ball.vy / ball.vx * (-_HL - ball.x)

    @cached_property
    def ball_into_own_goal(self) -> bool:
        """The ball rolls into the own goal mouth (its line within `BALL_INTO_GOAL_MARGIN` of the
        posts), slowing down on the carpet (`rolling_decel`) and still reaching the goal line."""
        if not self.ball_known:
            return False
        ball = self.belief.ball
        if ball.vx > -0.05 or ball.x < -_HL:
            return False
        v = self.ball_speed
        if v < 0.25:
            return False
        if v * v < 2.0 * self.params.rolling_decel * (-_HL - ball.x) * v / ball.vx:
            return False  # stops short of the line
        return abs(self.own_goal_line_y) < FIELD.goal_width / 2.0 + BALL_INTO_GOAL_MARGIN  # type: ignore[arg-type]

    @cached_property
    def first_at_ball(self) -> bool:
        """This robot meets the ball sooner than every field-playing team-mate (the attacker by
        `first_margin`)."""
        if not self.ball_known:
            return False
        mine = self.my_ball_time
        for m in self.field_mates:
            theirs = self.meet_time_of(m.x, m.y)
            margin = self.params.first_margin if m.role == "attacker" else 0.0
            if theirs < mine + margin:
                return False
        return True

    @cached_property
    def mate_with_ball(self) -> TeammateInfo | None:
        """A team-mate that has the ball (the captain, if not this robot)."""
        me = self.context.number
        cap = self.context.captain
        for m in self.mates:
            if m.ball_possession or (cap is not None and cap != me and m.number == cap):
                return m
        return None

    @cached_property
    def opponent_at_ball(self) -> bool:
        """An opponent within `contest_distance` of the ball."""
        if not self.ball_known:
            return False
        bx, by = self.ball
        c = self.params.contest_distance
        return any((ox - bx) ** 2 + (oy - by) ** 2 < (c + r) ** 2 for ox, oy, r in self.opponents)

    @cached_property
    def pressed(self) -> bool:
        """An opponent within `pressure_distance` of this robot."""
        x, y = self.belief.x, self.belief.y
        d = self.params.pressure_distance
        return any((ox - x) ** 2 + (oy - y) ** 2 < (d + r) ** 2 for ox, oy, r in self.opponents)

    @cached_property
    def goal_distance(self) -> float:
        """Of the ball (the mouth when holding it) to the opponent goal centre."""
        bx, by = self.mouth if self.ball_in_mouth else self.ball
        return math.hypot(_HL - bx, by)

    @cached_property
    def goal_aim(self) -> Point:
        """Where on the opponent goal line to shoot from the ball: of the aims whose way is clear
        of the field players (`clear_line`, the keeper not counted) the one the keeper reaches
        latest (`beats_keeper`); with none clear, the one the keeper reaches latest. The previous
        choice is kept unless another is clearly better (or it is blocked and another is not)."""
        x0, y0 = self.mouth if self.ball_in_mouth else self.ball
        keeper = opponent_keeper(self, ShootParams())
        speed = self.team.kick_speed
        best, best_y, prev, mem_y = (False, -math.inf), 0.0, (False, -math.inf), None
        mem = self.aim_memory
        # the outer aims as far out as a shot from here may go, less 0.1 m
        side = clip(shot_window(math.hypot(_HL - x0, y0), AIM_MARGIN), 0.25, _GOAL_AIMS[0])
        aims = tuple(a * side / _GOAL_AIMS[0] for a in _GOAL_AIMS)
        for ay in aims:
            margin = min(beats_keeper((x0, y0), (_HL, ay), speed, keeper), self.block_margin((x0, y0), (_HL, ay), speed, keeper))
            m = (self.clear_line((x0, y0), (_HL, ay), skip=keeper), margin)
            if m > best:
                best, best_y = m, ay
            if mem is not None and mem.aim_y is not None and abs(ay - mem.aim_y) < 0.1:
                prev, mem_y = m, ay
        if mem is not None:
            if mem_y is not None and prev[0] == best[0] and prev[1] > best[1] - 0.05:
                best_y = mem_y
            mem.aim_y = best_y
        return (_HL, best_y)

    def block_margin(self, start: Point, end: Point, speed: float, skip: Point | None = None) -> float:
        """How much sooner (s) the ball of a shot at `speed` from `start` to `end` passes each
        opponent beside its way than that opponent can step into it (`BLOCK_SPEED`, reaching
        with its body); the least over the opponents (the one at `skip`, the keeper, not
        counted), capped at 1 s. The shot logs showed half of the shots stopped by field players:
        a defender tracking the line to the goal steps into a way that was clear when the shot
        was chosen."""
        x0, y0 = start
        dx, dy = end[0] - x0, end[1] - y0
        ln = math.hypot(dx, dy)
        if ln < 1e-6 or speed <= 0.0:
            return BLOCK_CAP
        ux, uy = dx / ln, dy / ln
        out = BLOCK_CAP
        for ox, oy, r in self.opponents:
            if skip is not None and (ox - skip[0]) ** 2 + (oy - skip[1]) ** 2 < 0.09:
                continue
            along = (ox - x0) * ux + (oy - y0) * uy
            if along <= 0.0 or along > ln:
                continue
            side = abs((ox - x0) * uy - (oy - y0) * ux)
            out = min(out, max(side - r - BALL.radius, 0.0) / BLOCK_SPEED - along / speed)
        return out

    # -- team play ----------------------------------------------------------------------------
    @cached_property
    def announced_pass_stopped(self) -> bool:
        """The announced pass has been played and its ball has stopped (short of the receiver, or
        stopped by someone): in open play, the ball known, slower than `PASS_STOPPED_SPEED` and
        `PASS_AWAY_FROM_SENDER` from the sender's reported place. The announcement is then over
        (`TribotsStrategy` forgets it): in a tournament (session 26) a goal kick's pass stopped
        0.7 m short of its receiver, which went on waiting at its point (`WaitForPass` while the
        ball is farther than `receive_distance`) while two team-mates kept off the pass line
        round the ball, for 1.5 s, until an opponent took it and scored from 3 m."""
        a = None if self.memory is None else self.memory.announced_pass
        if a is None or self.phase != "running" or not self.ball_known or self.ball_speed >= PASS_STOPPED_SPEED:
            return False
        if self.time - a.time < PASS_MIN_AGE or a.sender == self.context.number:
            return False
        sender = self.teammate(a.sender)
        if sender is None:
            return False
        bx, by = self.ball
        return math.hypot(sender.x - bx, sender.y - by) > PASS_AWAY_FROM_SENDER

    @cached_property
    def pass_to_me(self) -> PassAnnouncement | None:
        return None if self.memory is None else self.memory.pass_to_me()

    @cached_property
    def pass_to_other(self) -> PassAnnouncement | None:
        return None if self.memory is None else self.memory.pass_to_other()

    # -- set plays ----------------------------------------------------------------------------
    @cached_property
    def set_piece_ball(self) -> Point:
        """Where the ball of the set piece is: the centre at kick-off, else the believed ball,
        else where it was at START, else where the rules place it (`rule_ball_spot`) from the
        last believed ball (the ball is carried there while nobody sees it)."""
        if self.set_piece == "kickoff":
            return (0.0, 0.0)
        if self.ball_known:
            return self.ball
        ref = self.context.referee
        if ref is not None and ref.ball_at_set_piece is not None:
            return ref.ball_at_set_piece
        return rule_ball_spot(self.set_piece, self.own_set_piece, self.ball)

    @cached_property
    def keep_off(self) -> tuple[float, float, float] | None:
        """The circle around the ball this robot must stay out of at a set play, or None."""
        if self.referee_phase not in ("pre_set_piece", "set_piece"):
            return None
        sp = self.set_piece
        bx, by = self.set_piece_ball
        p = self.params
        m = p.distance_margin
        if sp == "dropball":
            return (bx, by, p.dropball_distance + p.dropball_margin)
        if self.own_set_piece:
            return None
        if sp == "kickoff":
            return (0.0, 0.0, FIELD.centre_circle_radius + m)
        if sp == "penalty":
            if self.role == "goalkeeper":
                return None  # the keeper stands on its goal line
            return (bx, by, max(self.team.set_piece_distance, p.penalty_distance) + m)
        return (bx, by, self.team.set_piece_distance + m)

    @cached_property
    def deep_taker_role(self) -> str | None:
        """The role that takes an own goal kick, or a free kick or kick-in short of
        `DEEP_SET_PIECE_X` (deep in the own half): the defender of the ball's side, else the
        other one, else "defender", so that the attacker stays up the field for the ball played
        forward instead of running back 10 m to take it (and leaving nobody there). None: not
        such a set piece, or no defender in the team as this robot knows it (the attacker takes
        it). The roles are the coach's, so the team agrees on the taker without positions."""
        if not self.own_set_piece or self.set_piece not in ("goalkick", "freekick", "throwin"):
            return None
        bx, by = self.set_piece_ball
        if self.set_piece != "goalkick" and bx > DEEP_SET_PIECE_X:
            return None
        roles = {self.role, *(m.role for m in self.mates)}
        near, far = ("defender_left", "defender_right") if by >= 0.0 else ("defender_right", "defender_left")
        return next((r for r in (near, far, "defender") if r in roles), None)

    @cached_property
    def taker(self) -> bool:
        """Whether this robot takes the own set piece: deep in the own half the defender of
        `deep_taker_role`; else the attacker, or if the team has none, the field player nearest
        to the ball. Without news of the team-mates the coach's roles are assumed to include an
        attacker."""
        role = self.role
        if role == "goalkeeper":
            return False
        deep = self.deep_taker_role
        if deep is not None:
            return role == deep
        if role == "attacker":
            return True
        mates = self.mates
        if not mates or any(m.role == "attacker" for m in mates):
            return False
        bx, by = self.set_piece_ball
        mine = math.hypot(self.belief.x - bx, self.belief.y - by)
        for m in self.field_mates:
            d = math.hypot(m.x - bx, m.y - by)
            if d < mine or (d == mine and m.number < self.context.number):
                return False
        return True

    @cached_property
    def watcher(self) -> bool:
        """Whether this robot watches the ball at an opponent set play (5.3): the attacker, or
        if the team has none, the field player nearest to the ball."""
        role = self.role
        if role == "attacker":
            return True
        if role == "goalkeeper":
            return False
        if not self.mates or any(m.role == "attacker" for m in self.mates):
            return False
        bx, by = self.set_piece_ball
        mine = math.hypot(self.belief.x - bx, self.belief.y - by)
        return all(math.hypot(m.x - bx, m.y - by) > mine for m in self.field_mates)

    # -- geometry helpers ---------------------------------------------------------------------
    def clear_line(self, start: Point, end: Point, end_margin: float = 0.0, skip: Point | None = None) -> bool:
        """No obstacle within reach of the ball's way start -> end (those within `end_margin`
        of the end and one at `skip` do not count)."""
        x0, y0 = start
        dx, dy = end[0] - x0, end[1] - y0
        ln2 = dx * dx + dy * dy
        if ln2 < 1e-9:
            return True
        reach = BALL.radius + 0.05
        for ox, oy, r in self.obstacles:
            u = ((ox - x0) * dx + (oy - y0) * dy) / ln2
            if u <= 0.0 or u > 1.0:
                continue
            if end_margin > 0.0 and (ox - end[0]) ** 2 + (oy - end[1]) ** 2 < end_margin * end_margin:
                continue
            if skip is not None and (ox - skip[0]) ** 2 + (oy - skip[1]) ** 2 < 0.09:
                continue
            if (x0 + u * dx - ox) ** 2 + (y0 + u * dy - oy) ** 2 < (r + reach) ** 2:
                return False
        return True

    def face(self, x: float, y: float) -> float:
        """Heading that faces (x, y) (the present heading if there)."""
        b = self.belief
        return math.atan2(y - b.y, x - b.x) if (x - b.x) ** 2 + (y - b.y) ** 2 > 1e-6 else b.phi
