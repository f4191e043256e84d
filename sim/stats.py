"""Game statistics from the simulator's truth (issue 4, "Figures"): possession, kicks, shots,
passes tried and completed, set plays executed, per team.

`GameStats` is fed once per simulation step with the physics events of the step (`touch`,
`kick`, `goal`, `out`; robot indices), which robots have the ball in the mouth and the referee
commands issued in the step. It never looks at the robots' beliefs: these are facts of the game,
the figures of `tribots tournament`.

Definitions (the parameters are attributes of `GameStats`, defaults in brackets):

- **Ball in play**: from a START to the next referee command of any other kind (STOP, a set-piece
  command, GOAL, HALF_TIME, END_GAME, ...). Only events while the ball is in play count. The
  events of a step are taken before the step's commands: the physics moved the ball before the
  referee spoke.
- **Possession** (`possession_s`, `possession`): every step in play is credited to one team or to
  nobody: to team T if robots of T, and only of T, have the ball in the mouth
  (`Physics.ball_in_mouth`); to nobody if robots of both teams have it (a duel); if nobody has it,
  to the team of the robot that touched or kicked the ball last since the last set-piece command
  (nobody before the first touch after START). `possession` is the team's share of the credited
  time, so the two shares add up to 1 (both 0 when no time was credited).
- **Kick**: a `kick` event of one of the team's robots (flat or chip).
- **Shot**: a kick whose ball, going on in a straight line from where it was kicked in the
  direction of its velocity at the end of the step, crosses the goal line of the goal the team
  attacks between the posts widened by `shot_margin_m` [0.25 m] on each side, fast enough to roll
  that far on the carpet (v^2 / (2 `rolling_decel_mps2`) at least the way to the line; the
  physics' rolling deceleration, 0.4 m/s^2), and kicked no farther than `shot_range_m` [12 m] from
  that goal's centre. A kick aimed at the goal from farther away, or too softly to get there, is a
  pass (a clearance or a kick forward, in the field's words).
- **Pass tried**: every kick that is not a shot (clearances and kicks forward included: the
  simulator cannot read intentions).
- **Pass completed**: a pass tried whose ball is next touched or kicked by another robot of the
  same team, within `pass_window_s` [4 s] of the kick, while the ball stays in play. The pass
  fails when an opponent touches the ball first (`passes_intercepted`), when the kicker itself
  touches it first, when the ball goes out or into a goal, when the referee stops play, or when
  the window passes with no touch.
- **Set play**: a set piece awarded to the team (KICKOFF, FREEKICK, GOALKICK, THROWIN, CORNER,
  PENALTY; DROP_BALL belongs to nobody), counted at its START. **Executed**: the first robot to
  touch or kick the ball after the START is of the team, within `set_piece_time_s` [7 s, the MSL
  rule] of the START, before the referee stops play.
- **Territory** (`attacking_half_s`, `attacking_third_s`, `territory`): the time in play the ball
  lies in the half (the third) of the field the team attacks; `territory` is the team's share of
  the two teams' `attacking_half_s`, so the two add up to 1.
- **Shot log** (`shots`, in the order taken): each shot's time, team, shooter, where it was kicked
  (`x`, `y`, and `distance` to the centre of the goal it attacks), the ball's speed, and how it
  ended (`outcome`), decided in its flight: from the kick to the next kick of any robot, the
  ball leaving the field or going in, a stop of play, or `shot_flight_s` [3 s], whichever comes
  first. "goal" if it goes in within the flight (deflected or not); else by the first touch:
  "stopped" (an opponent, `by_number` says which), "mate" (a team-mate of the shooter),
  "shooter" (the shooter itself, e.g. the ball bounced back to it); without a touch, "out" (it
  left the field), "play stopped" (the referee stopped play first) or "missed" (the flight time
  passed; also a flight ended by a kick without a touch before it). Per team, `shot_outcomes`
  counts the outcomes of the finished flights.
- **Goals** (`goals`, in the order scored): each goal's time, the scoring `team`, the robot that
  touched the ball last (`by_team`, `by_number`; `own_goal` when it is of the conceding team), the last
  kick before it (where and when, and by whom), and the restart it came from: the set piece whose
  START put the ball in play and the seconds from that START to the goal. With a referee
  (`referee_awards_goals`) a goal counts when the referee's GOAL command comes in the same step
  as the ball's crossing, so that the log always agrees with the score: a ball that crosses in the
  step at which the half or the game ends is no goal.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass
from dataclasses import field as _field
from typing import Any, Protocol

from shared.geometry import FIELD, TEAMS, FieldGeometry, team_sign
from sim.physics import PhysicsParams

log = logging.getLogger(__name__)

SET_PIECES = frozenset({"KICKOFF", "FREEKICK", "GOALKICK", "THROWIN", "CORNER", "PENALTY"})


class Event(Protocol):  # sim.physics.PhysicsEvent, or a test's stand-in
    kind: str
    time: float
    robot: int | None
    x: float
    y: float


class Command(Protocol):  # sim.referee.RefCommand
    command: str
    team: str | None


@dataclass
class TeamStats:
    possession_s: float = 0.0
    kicks: int = 0
    shots: int = 0
    passes_tried: int = 0
    passes_completed: int = 0
    passes_intercepted: int = 0
    set_plays: int = 0
    set_plays_executed: int = 0
    attacking_half_s: float = 0.0
    attacking_third_s: float = 0.0
    shot_outcomes: dict[str, int] = _field(default_factory=dict)


@dataclass(frozen=True)
class _Pass:
    kicker: int
    team: str
    time: float


@dataclass(frozen=True)
class _SetPlay:
    team: str
    start: float


@dataclass(frozen=True)
class _Kick:
    robot: int
    time: float
    x: float
    y: float


class GameStats:
    """The statistics of one game, fed step by step; see the module docstring for the definitions."""

    def __init__(
        self,
        teams: Sequence[str],
        field: FieldGeometry = FIELD,
        pass_window_s: float = 4.0,
        set_piece_time_s: float = 7.0,
        shot_margin_m: float = 0.25,
        shot_range_m: float = 12.0,
        shot_flight_s: float = 3.0,
        rolling_decel_mps2: float = PhysicsParams().ball_rolling_decel,
        in_play: bool = False,
        numbers: Sequence[int] | None = None,
        referee_awards_goals: bool = False,
    ) -> None:
        """`teams[i]`: the team of robot index i, `numbers[i]` its shirt number (default: its
        place in its team, from 1). `in_play`: whether the ball is in play before any referee
        command (True for a game without a referee). `referee_awards_goals`: a crossing of the
        goal line is logged as a goal only with the referee's GOAL command of the same step."""
        self.teams = list(teams)
        self.numbers = list(numbers) if numbers is not None else [self.teams[:i + 1].count(t) for i, t in enumerate(self.teams)]
        self.field = field
        self.pass_window_s = pass_window_s
        self.set_piece_time_s = set_piece_time_s
        self.shot_margin_m = shot_margin_m
        self.shot_range_m = shot_range_m
        self.shot_flight_s = shot_flight_s
        self.rolling_decel_mps2 = rolling_decel_mps2
        self.in_play = in_play
        self.in_play_s = 0.0
        self.team = {t: TeamStats() for t in TEAMS}
        self.last_touch: int | None = None
        self._pass: _Pass | None = None
        self._awarded: str | None = None  # team of the set piece waiting for its START
        self._set_play: _SetPlay | None = None
        self.goals: list[dict[str, Any]] = []
        self.referee_awards_goals = referee_awards_goals
        self._crossing: dict[str, Any] | None = None  # this step's goal, waiting for the referee's GOAL
        self._last_kick: _Kick | None = None
        self._restart: tuple[str | None, str | None, float | None] = (None, None, None)  # (command, team, START time)
        self._pending: tuple[str | None, str | None] = (None, None)  # the set piece awaiting START
        self.shots: list[dict[str, Any]] = []
        self._shot: tuple[dict[str, Any], int, float] | None = None  # the shot in flight: (log entry, shooter, kick time)

    # -- feeding -----------------------------------------------------------------------------------
    def step(
        self,
        t: float,
        dt: float,
        events: Iterable[Event],
        holders: Iterable[int],
        commands: Iterable[Command],
        ball_velocity: Sequence[float] = (0.0, 0.0),
        second_half: bool = False,
        ball_position: Sequence[float] | None = None,
    ) -> None:
        """One simulation step ending at time `t` and lasting `dt`: its physics events, the robot
        indices that have the ball in the mouth at its end (consumed only while the ball is in
        play, so a lazy generator costs nothing otherwise), the referee commands issued in it,
        the ball's velocity and position at its end (for shots and territory) and which half is
        played."""
        if self.in_play:
            for e in events:
                self._event(e, ball_velocity, second_half)
            self._expire(t)
            self._possession(dt, holders)
            if ball_position is not None:
                self._territory(dt, float(ball_position[0]), second_half)
        for c in commands:
            self._command(c, t)
        if self._crossing is not None:  # a crossing the referee did not award (the half or the game ended)
            self._crossing = None
            self._end_shot("play stopped")

    def _event(self, e: Event, ball_velocity: Sequence[float], second_half: bool) -> None:
        if e.kind in ("goal", "out"):
            if e.kind == "goal":
                self._goal(e, second_half)
            else:
                self._end_shot("out")
            self._end_pass(completed=False)
            return
        if e.kind not in ("touch", "kick") or e.robot is None:
            return
        r = e.robot
        team = self.teams[r]
        sp = self._set_play
        if sp is not None:
            self._set_play = None
            if team == sp.team and e.time - sp.start <= self.set_piece_time_s:
                self.team[team].set_plays_executed += 1
        p = self._pass
        if p is not None:
            if r == p.kicker or e.time - p.time > self.pass_window_s:
                self._end_pass(completed=False)
            else:
                self._end_pass(completed=team == p.team, intercepted=team != p.team)
        self._shot_touched(r, team, e.kind == "kick")
        self.last_touch = r
        if e.kind == "kick":
            self._last_kick = _Kick(r, e.time, e.x, e.y)
            s = self.team[team]
            s.kicks += 1
            shot = self.is_shot(team, e.x, e.y, ball_velocity, second_half)
            log.debug("%s robot %d kicks at (%.2f, %.2f), ball velocity (%.2f, %.2f): %s",
                      team, r, e.x, e.y, ball_velocity[0], ball_velocity[1], "shot" if shot else "pass")
            if shot:
                s.shots += 1
                self._start_shot(r, team, e, ball_velocity, second_half)
            else:
                s.passes_tried += 1
                self._pass = _Pass(r, team, e.time)

    def _goal(self, e: Event, second_half: bool) -> None:
        side = 1.0 if e.x > 0.0 else -1.0  # x sign of the goal the ball went into
        scoring = next(t for t in TEAMS if team_sign(t, second_half) == side)  # the team attacking it
        g: dict[str, Any] = {"time": round(e.time, 3), "team": scoring, "y": round(e.y, 3)}
        r = e.robot
        if r is not None and 0 <= r < len(self.teams):
            g.update(by_team=self.teams[r], by_number=self.numbers[r], own_goal=self.teams[r] != scoring)
        else:
            g.update(by_team=None, by_number=None, own_goal=False)
        k = self._last_kick
        if k is not None:
            g["kick"] = {"team": self.teams[k.robot], "number": self.numbers[k.robot], "x": round(k.x, 3), "y": round(k.y, 3),
                         "before_s": round(e.time - k.time, 3)}
        else:
            g["kick"] = None
        command, team, start = self._restart
        g["restart"] = {"command": command, "team": team, "before_s": None if start is None else round(e.time - start, 3)}
        if self.referee_awards_goals:
            self._crossing = g
        else:
            self.goals.append(g)
            self._end_shot("goal")

    def _start_shot(self, r: int, team: str, e: Event, velocity: Sequence[float], second_half: bool) -> None:
        gx = (1.0 if team_sign(team, second_half) > 0 else -1.0) * self.field.half_length
        shot = {"time": round(e.time, 3), "team": team, "number": self.numbers[r], "x": round(e.x, 3), "y": round(e.y, 3),
                "distance": round(math.hypot(gx - e.x, e.y), 3), "speed": round(math.hypot(velocity[0], velocity[1]), 3),
                "outcome": None}
        self.shots.append(shot)
        self._shot = (shot, r, e.time)

    def _shot_touched(self, r: int, team: str, kick: bool) -> None:
        """A robot touches the ball while a shot flies: the first touch says how the shot ended
        ("stopped", "mate", "shooter") unless the ball still goes in; a kick ends the flight."""
        if self._shot is None:
            return
        shot, shooter, _ = self._shot
        if shot["outcome"] is None:
            if r == shooter:
                shot["outcome"] = "shooter"
            elif team == shot["team"]:
                shot["outcome"] = "mate"
            else:
                shot["outcome"] = "stopped"
                shot["by_number"] = self.numbers[r]
        if kick:
            self._end_shot("missed")

    def _end_shot(self, outcome: str) -> None:
        """The shot's flight ends with `outcome`: a goal overrides the first touch (a deflection
        in); else the first touch stands, and without one `outcome` does."""
        if self._shot is None:
            return
        shot = self._shot[0]
        self._shot = None
        if outcome == "goal":
            shot["outcome"] = "goal"
            shot.pop("by_number", None)
        elif shot["outcome"] is None:
            shot["outcome"] = outcome
        counts = self.team[shot["team"]].shot_outcomes
        counts[shot["outcome"]] = counts.get(shot["outcome"], 0) + 1

    def _territory(self, dt: float, bx: float, second_half: bool) -> None:
        third = self.field.half_length / 3.0
        for name, s in self.team.items():
            x = bx * team_sign(name, second_half)  # > 0: in the half the team attacks
            if x > 0.0:
                s.attacking_half_s += dt
                if x > third:
                    s.attacking_third_s += dt

    def _end_pass(self, completed: bool, intercepted: bool = False) -> None:
        p = self._pass
        if p is None:
            return
        self._pass = None
        if completed:
            self.team[p.team].passes_completed += 1
        elif intercepted:
            self.team[p.team].passes_intercepted += 1

    def _expire(self, t: float) -> None:
        if self._pass is not None and t - self._pass.time > self.pass_window_s:
            self._end_pass(completed=False)
        if self._shot is not None and t - self._shot[2] > self.shot_flight_s:
            self._end_shot("missed")
        if self._set_play is not None and t - self._set_play.start > self.set_piece_time_s:
            self._set_play = None

    def _possession(self, dt: float, holders: Iterable[int]) -> None:
        self.in_play_s += dt
        having = {self.teams[i] for i in holders}
        if len(having) == 1:
            self.team[having.pop()].possession_s += dt
        elif not having and self.last_touch is not None:
            self.team[self.teams[self.last_touch]].possession_s += dt

    def _command(self, c: Command, t: float) -> None:
        if c.command == "GOAL" and self._crossing is not None:
            self.goals.append(self._crossing)
            self._crossing = None
            self._end_shot("goal")
        if c.command == "START":
            self.in_play = True
            self._restart = (*self._pending, t)
            self._pending = (None, None)
            self._last_kick = None
            if self._awarded is not None:
                self.team[self._awarded].set_plays += 1
                self._set_play = _SetPlay(self._awarded, t)
            self._awarded = None
            return
        self.in_play = False
        self._end_pass(completed=False)
        if self._crossing is None:  # else the shot waits for the referee's GOAL of this step
            self._end_shot("play stopped")
        self._set_play = None
        if c.command in SET_PIECES or c.command == "DROP_BALL":
            self._pending = (c.command, c.team if c.command in SET_PIECES else None)
            self.last_touch = None  # the ball is placed afresh
            self._awarded = c.team if c.command in SET_PIECES and c.team in self.team else None

    # -- queries -----------------------------------------------------------------------------------
    def is_shot(self, team: str, x: float, y: float, velocity: Sequence[float], second_half: bool) -> bool:
        """Whether a ball kicked by `team` at (x, y) with `velocity` is a shot (module docstring)."""
        side = 1.0 if team_sign(team, second_half) > 0 else -1.0  # x sign of the goal it attacks
        gx = side * self.field.half_length
        vx, vy = float(velocity[0]), float(velocity[1])
        if vx * side <= 0.0 or math.hypot(gx - x, y) > self.shot_range_m:
            return False
        y_at_line = y + vy * (gx - x) / vx
        if abs(y_at_line) > self.field.goal_width / 2.0 + self.shot_margin_m:
            return False
        way = math.hypot(gx - x, y_at_line - y)
        return vx * vx + vy * vy >= 2.0 * self.rolling_decel_mps2 * way

    def as_dict(self) -> dict[str, Any]:
        """The figures for the simulator's result JSON (`"stats"`)."""
        total = sum(s.possession_s for s in self.team.values())
        ground = sum(s.attacking_half_s for s in self.team.values())
        teams = {}
        for name, s in self.team.items():
            d = asdict(s)
            for k in ("possession_s", "attacking_half_s", "attacking_third_s"):
                d[k] = round(d[k], 3)
            d["possession"] = round(s.possession_s / total, 4) if total > 0 else 0.0
            d["territory"] = round(s.attacking_half_s / ground, 4) if ground > 0 else 0.0
            teams[name] = d
        return {
            "teams": teams,
            "goals": list(self.goals),
            "shots": [{k: v for k, v in shot.items() if not k.startswith("_")} for shot in self.shots],
            "in_play_s": round(self.in_play_s, 3),
            "params": {
                "pass_window_s": self.pass_window_s,
                "set_piece_time_s": self.set_piece_time_s,
                "shot_margin_m": self.shot_margin_m,
                "shot_range_m": self.shot_range_m,
                "shot_flight_s": self.shot_flight_s,
                "rolling_decel_mps2": self.rolling_decel_mps2,
            },
        }
