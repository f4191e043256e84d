"""The automatic referee of the simulator: the game's course as an MSL referee would run it
(paper 2.2): first and second half, kick-off, goals and score, kick-in (THROWIN), goal kick,
corner, drop ball, end of the game. It watches the physics (ball crossings, who touched the ball
last, where the robots stand) and issues RefBox commands; the simulator's RefBox server sends
them to both coaches.

Every command is appended to `log` with its simulation time: the game's record, and what the
report compares each robot's received commands against.

Set pieces: after a set-piece command the ball is placed and START follows once every robot
stands legally (at kick-off: each team in its own half, the defenders outside the centre circle;
otherwise: the defending team at least `distance` from the ball) and at least `delay` seconds
passed, or after `max_wait` seconds at most. A ball that does not move for `stuck_s` in play is
dropped (DROP_BALL). Halves last `half_length`; at half time the teams change ends and people
put the robots on their start spots.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

from shared.geometry import FIELD, FieldGeometry, other_team, team_sign

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class RefCommand:
    time: float
    command: str
    team: str | None  # None: for both teams

    def as_dict(self) -> dict[str, object]:
        return {"time": round(self.time, 3), "command": self.command, "team": self.team}


@dataclass
class RobotPos:
    team: str
    x: float
    y: float
    number: int = 0


@dataclass
class RefereeView:
    """What the referee looks at each step (global frame)."""

    time: float
    ball: tuple[float, float, float]
    ball_speed: float
    robots: list[RobotPos]
    last_touch_team: str | None


@dataclass
class RefereeActions:
    commands: list[RefCommand] = field(default_factory=list)
    place_ball: tuple[float, float] | None = None
    place_robots_at_start: bool = False  # people carry the robots to their spots (half time)
    freeze_ball: bool = False  # hold the ball still (between a set-piece command and START)


class Referee:
    def __init__(
        self,
        half_length: float,
        duration: float,
        field: FieldGeometry = FIELD,
        delay: float = 2.0,
        max_wait: float = 10.0,
        distance: float = 2.0,
        stuck_s: float = 15.0,
        break_s: float = 2.0,
    ) -> None:
        self.field = field
        self.half_length = half_length
        self.duration = duration  # 0: no end
        self.delay = delay
        self.max_wait = max_wait
        self.distance = distance
        self.stuck_s = stuck_s
        # half time: HALF_TIME; after break_s / 2 people carry the robots to their spots of the
        # second half (the robots have heard HALF_TIME by then and stand still); after break_s
        # SECOND_HALF and the kick-off. The break does not count towards the game's duration.
        self.break_s = break_s
        self._break_since: float | None = None
        # every set piece's START: how many, how many forced after max_wait with robots out of
        # place, and whose (issue 4: every referee command leads to legal play)
        # and, for each forced start, when, which set piece and the robots out of place (`forced`)
        self.legality: dict = {
            "set_pieces": 0, "forced_starts": 0, "offences": {"blue": 0, "yellow": 0}, "by_kind": {}, "wait_s_max": 0.0, "forced": [],
        }
        self._carried = False
        self.log: list[RefCommand] = []
        self.score = {"blue": 0, "yellow": 0}
        self.second_half = False
        self.phase = "pre_game"  # pre_game, set_piece, running, half_time, ended
        self.set_piece: str | None = None
        self.set_piece_team: str | None = None
        self.set_piece_since = 0.0
        self.last_command = ""
        self.kickoff_team = "blue"
        self._still_since = 0.0
        self._still_pos: tuple[float, float] = (0.0, 0.0)
        self._half_done = False

    # ------------------------------------------------------------------------------------------
    def _cmd(self, acts: RefereeActions, t: float, command: str, team: str | None = None) -> None:
        c = RefCommand(t, command, team)
        self.log.append(c)
        acts.commands.append(c)
        self.last_command = command
        log.info("referee %.2f s: %s%s", t, command, f" ({team})" if team else "")

    def _start_set_piece(self, acts: RefereeActions, t: float, kind: str, team: str | None, ball: tuple[float, float]) -> None:
        self.phase = "set_piece"
        self.set_piece, self.set_piece_team, self.set_piece_since = kind, team, t
        acts.place_ball = ball
        self._cmd(acts, t, kind, team)

    def defending_side(self, team: str) -> int:
        """-1 if `team` defends the x = -9 goal line of the global frame now, else +1."""
        return -1 if team_sign(team, self.second_half) > 0 else 1

    def team_of_side(self, side: int) -> str:
        return "blue" if self.defending_side("blue") == side else "yellow"

    def _count_start(self, view: RefereeView, kind: str | None, offenders: set[str], waited: float) -> None:
        """The legality of a set piece at its START: legal, or forced after max_wait with the
        teams still out of place."""
        lg = self.legality
        lg["set_pieces"] += 1
        lg["by_kind"][kind or "?"] = lg["by_kind"].get(kind or "?", 0) + 1
        if offenders:
            lg["forced_starts"] += 1
            for team in offenders:
                lg["offences"][team] += 1
            robots = [
                {"team": r.team, "number": r.number, "x": round(r.x, 2), "y": round(r.y, 2)}
                for r in view.robots if self._robot_offends(r, view.ball[0], view.ball[1])
            ]
            lg["forced"].append({"t": round(view.time, 2), "kind": kind, "team": self.set_piece_team, "ball": [round(view.ball[0], 2), round(view.ball[1], 2)], "robots": robots})
        lg["wait_s_max"] = round(max(lg["wait_s_max"], waited), 3)

    def _half_time(self, acts: RefereeActions, t: float) -> RefereeActions:
        since = self._break_since if self._break_since is not None else t
        if not self._carried and t >= since + 0.5 * self.break_s:
            self._carried = True
            self.second_half = True  # the ends are changed as the robots are carried
            acts.place_robots_at_start = True
        if t >= since + self.break_s:
            self._cmd(acts, t, "SECOND_HALF")
            self._start_set_piece(acts, t, "KICKOFF", "yellow", (0.0, 0.0))
        return acts

    # ------------------------------------------------------------------------------------------
    def step(self, view: RefereeView, events: list) -> RefereeActions:
        acts = RefereeActions()
        t = view.time
        if self.phase == "ended":
            return acts
        if self.phase == "pre_game":
            self._cmd(acts, t, "FIRST_HALF")
            self.kickoff_team = "blue"
            self._start_set_piece(acts, t, "KICKOFF", "blue", (0.0, 0.0))
            return acts
        if self.phase == "half_time":
            return self._half_time(acts, t)
        played = t - (self.break_s if self._half_done else 0.0)
        if self.duration > 0 and played >= self.duration:
            self._cmd(acts, t, "STOP")
            self._cmd(acts, t, "END_GAME")
            self.phase = "ended"
            return acts
        if not self._half_done and t >= self.half_length and (self.duration == 0 or self.duration > self.half_length):
            self._half_done = True
            self._cmd(acts, t, "STOP")
            self._cmd(acts, t, "HALF_TIME")
            self.phase = "half_time"
            self._break_since = t
            self._carried = False
            return self._half_time(acts, t)  # with no break: carried, and the second half starts, at once
        if self.phase == "set_piece":
            acts.freeze_ball = True
            waited = t - self.set_piece_since
            offenders = self._offenders(view) if waited >= self.delay else set()
            if waited >= self.delay and (not offenders or waited >= self.max_wait):
                self._count_start(view, self.set_piece, offenders, waited)
                self.phase = "running"
                self._still_since, self._still_pos = t, (view.ball[0], view.ball[1])
                self._cmd(acts, t, "START")
            return acts
        # running: goals and balls out of the field
        for e in events:
            if e.kind == "goal":
                conceding = self.team_of_side(e.side)
                scorer = other_team(conceding)
                self.score[scorer] += 1
                self._cmd(acts, t, "STOP")
                self._cmd(acts, t, "GOAL", scorer)
                self._start_set_piece(acts, t, "KICKOFF", conceding, (0.0, 0.0))
                return acts
            if e.kind == "out":
                self._cmd(acts, t, "STOP")
                self._ball_out(acts, t, e, view.last_touch_team)
                return acts
        # drop ball when the ball is stuck
        bx, by = view.ball[0], view.ball[1]
        if math.hypot(bx - self._still_pos[0], by - self._still_pos[1]) > 0.5:
            self._still_since, self._still_pos = t, (bx, by)
        elif t - self._still_since >= self.stuck_s:
            self._cmd(acts, t, "STOP")
            x = max(-self.field.half_length + 1.0, min(self.field.half_length - 1.0, bx))
            y = max(-self.field.half_width + 1.0, min(self.field.half_width - 1.0, by))
            self._start_set_piece(acts, t, "DROP_BALL", None, (x, y))
        return acts

    def _ball_out(self, acts: RefereeActions, t: float, e, last_touch: str | None) -> None:
        hl, hw = self.field.half_length, self.field.half_width
        if e.side == 0:  # over a touch line: kick-in for the team that did not touch it last
            team = other_team(last_touch) if last_touch else "blue"
            x = max(-hl + 0.5, min(hl - 0.5, e.x))
            y = math.copysign(hw - 0.25, e.y)
            self._start_set_piece(acts, t, "THROWIN", team, (x, y))
            return
        defender = self.team_of_side(e.side)
        attacker = other_team(defender)
        if last_touch == defender:
            x, y = e.side * (hl - 0.25), math.copysign(hw - 0.25, e.y)
            self._start_set_piece(acts, t, "CORNER", attacker, (x, y))
        else:
            x, y = e.side * (hl - 1.0), math.copysign(1.0, e.y if e.y != 0 else 1.0)
            self._start_set_piece(acts, t, "GOALKICK", defender, (x, y))

    def _legal(self, view: RefereeView) -> bool:
        return not self._offenders(view)

    def _offenders(self, view: RefereeView) -> set[str]:
        """The teams with a robot where the rules of the set piece do not allow it."""
        bx, by = view.ball[0], view.ball[1]
        return {r.team for r in view.robots if self._robot_offends(r, bx, by)}

    def _robot_offends(self, r: RobotPos, bx: float, by: float) -> bool:
        """Whether robot `r` stands where the rules of the current set piece do not allow it."""
        if self.set_piece == "KICKOFF":
            own_side = self.defending_side(r.team)
            if r.x * own_side < -0.3:  # deep in the other half
                return True
            return r.team != self.set_piece_team and math.hypot(r.x, r.y) < self.field.centre_circle_radius - 0.2
        if self.set_piece_team is not None and r.team != self.set_piece_team:
            return math.hypot(r.x - bx, r.y - by) < self.distance - 0.2
        return self.set_piece == "DROP_BALL" and math.hypot(r.x - bx, r.y - by) < 0.8
