"""The referee situation as one robot sees it (paper 2.2: the MSL referee box; 5.3: set plays).

`RefereeState` follows the MSL RefBox commands the coach forwards (`on_command`) and the ball as
the robot believes it (`update`), and tells the behaviour which phase the game is in:

- "stopped": after STOP, a goal, at the start of a half, at half time, PARK: stand still;
- "pre_set_piece": a set-piece command (KICKOFF, FREEKICK, GOALKICK, THROWIN, CORNER, PENALTY,
  DROP_BALL) came, START has not: take legal positions;
- "set_piece": after START of a set piece: the taker may play the ball, the other team keeps its
  distance, until the ball moved `ball_moved` (0.5 m) or `set_piece_time` (MSL's 7 s) passed;
- "running": normal play;
- "ended": END_GAME or GAMEOVER, until a new half begins.

A dropped ball is for both teams: after its START the game simply runs.

Transitions (command -> phase), whatever the phase before unless noted:

    STOP, PARK, HALF_TIME, END_PART, FIRST_HALF, SECOND_HALF,
    FIRST_HALF_OVERTIME, SECOND_HALF_OVERTIME, RESET, GOAL -> stopped  (not from ended, except
                                                                the start of a half and RESET)
    KICKOFF, FREEKICK, GOALKICK, THROWIN, CORNER, PENALTY   -> pre_set_piece (own: target "own")
    DROP_BALL                                               -> pre_set_piece ("dropball")
    START: pre_set_piece -> set_piece (dropball: running); stopped -> running; else unchanged
    END_GAME, GAMEOVER                                      -> ended
    cards, repair, substitution, welcome, test mode ...     -> unchanged (recorded as last command)

Every accepted command and phase change is appended to `log`.
"""

from __future__ import annotations

import logging
import math
from collections import deque
from typing import Any

log = logging.getLogger(__name__)

PHASES = ("stopped", "pre_set_piece", "set_piece", "running", "ended")

SET_PIECE_COMMANDS = {
    "KICKOFF": "kickoff",
    "FREEKICK": "freekick",
    "GOALKICK": "goalkick",
    "THROWIN": "throwin",
    "CORNER": "corner",
    "PENALTY": "penalty",
    "DROP_BALL": "dropball",
}
STOPPING_COMMANDS = frozenset({
    "STOP", "PARK", "HALF_TIME", "END_PART", "FIRST_HALF", "SECOND_HALF", "FIRST_HALF_OVERTIME",
    "SECOND_HALF_OVERTIME", "RESET", "GOAL",
})
REVIVING_COMMANDS = frozenset({"FIRST_HALF", "SECOND_HALF", "FIRST_HALF_OVERTIME", "SECOND_HALF_OVERTIME", "RESET"})
ENDING_COMMANDS = frozenset({"END_GAME", "GAMEOVER"})
NEUTRAL_COMMANDS = frozenset({
    "WELCOME", "SUBGOAL", "REPAIR", "REPAIR_END", "YELLOW_CARD", "DOUBLE_YELLOW", "RED_CARD",
    "SUBSTITUTION", "IS_ALIVE", "TESTMODE_ON", "TESTMODE_OFF",
})
TARGETS = ("own", "opponent", "both")


class RefereeState:
    """Referee phase, set piece and score as seen by one robot. See the module docstring."""

    def __init__(self, set_piece_time: float = 7.0, ball_moved: float = 0.5, moved_confirmations: int = 3) -> None:
        self.set_piece_time = set_piece_time  # s, MSL: a set piece must be taken within 7 s
        self.ball_moved = ball_moved  # m the ball must move for the set piece to be over
        self.moved_confirmations = moved_confirmations  # successive updates that must agree
        self.pre_start_confirmations = 5  # before any START: sightings of a moved ball (a sixth of a second)
        self._phase = "stopped"
        self._set_piece: str | None = None
        self._own = False
        self._last_command: str | None = None
        self._last_target = "both"
        self._ball_at: tuple[float, float] | None = None
        self._last_ball: tuple[float, float] | None = None
        self._start_time: float | None = None
        self._moved = 0
        # before START: where the (held) ball settled, and successive sightings away from there
        self._pre_ball: tuple[float, float] | None = None
        self._pre_moved = 0
        # the held ball's last sightings before START: the set piece's ball is their median, not
        # one sighting (a robot 5 m away sees it 0.3 m off now and then, and a single such
        # reference ended the set piece for it while the ball lay still)
        self._held: deque[tuple[float, float]] = deque(maxlen=15)
        self.settle_s = 1.0  # s after a set-piece command until the placed ball is taken as settled
        self.assumed_starts = 0  # STARTs assumed because the coach was silent (see assume_start)
        self.goals_own = 0
        self.goals_opponent = 0
        self.half = 0  # 0 before the game, 1, 2 (3, 4: overtime)
        self.phase_since = 0.0
        self.log: deque[tuple[float, str, str, str]] = deque(maxlen=2000)  # time, command, target, phase

    # ------------------------------------------------------------------------------------------
    @property
    def phase(self) -> str:
        return self._phase

    @property
    def set_piece(self) -> str | None:
        """The set piece being prepared or taken ("kickoff", ..., "dropball"), else None."""
        return self._set_piece

    @property
    def own_set_piece(self) -> bool:
        return self._own

    @property
    def last_command(self) -> str | None:
        return self._last_command

    @property
    def last_target(self) -> str:
        return self._last_target

    @property
    def ball_at_set_piece(self) -> tuple[float, float] | None:
        """Where the ball was (team frame) when the set piece started (START)."""
        return self._ball_at

    @property
    def set_piece_start_time(self) -> float | None:
        return self._start_time

    def time_in_phase(self, time: float) -> float:
        return time - self.phase_since

    # ------------------------------------------------------------------------------------------
    def _enter(self, phase: str, time: float) -> None:
        if phase != self._phase:
            log.info("referee phase %s -> %s (%s)", self._phase, phase, self._last_command)
            self._phase = phase
            self.phase_since = time

    def on_command(self, command: str, target: str = "both", time: float = 0.0) -> None:
        """A RefBox command; `target`: "own", "opponent" or "both" (for this robot's team)."""
        cmd = command.upper()
        if target not in TARGETS:
            raise ValueError(f"referee target must be one of {TARGETS}, got {target!r}")
        known = cmd in SET_PIECE_COMMANDS or cmd in STOPPING_COMMANDS or cmd in ENDING_COMMANDS or cmd in NEUTRAL_COMMANDS or cmd == "START"
        if not known:
            log.warning("unknown referee command %r ignored", command)
            return
        self._last_command, self._last_target = cmd, target
        ended = self._phase == "ended"
        if cmd == "GOAL" and not ended:
            if target == "own":
                self.goals_own += 1
            elif target == "opponent":
                self.goals_opponent += 1
        if cmd in ENDING_COMMANDS:
            self._set_piece = None
            self._enter("ended", time)
        elif cmd in STOPPING_COMMANDS:
            if cmd in REVIVING_COMMANDS:
                self.half = {"FIRST_HALF": 1, "SECOND_HALF": 2, "FIRST_HALF_OVERTIME": 3, "SECOND_HALF_OVERTIME": 4}.get(cmd, self.half)
            if not ended or cmd in REVIVING_COMMANDS:
                self._set_piece = None
                self._own = False
                self._enter("stopped", time)
        elif cmd in SET_PIECE_COMMANDS and not ended:
            self._set_piece = SET_PIECE_COMMANDS[cmd]
            self._own = target == "own" and cmd != "DROP_BALL"
            self._ball_at = None
            self._start_time = None
            self._pre_ball, self._pre_moved = None, 0
            self._held.clear()
            self._enter("pre_set_piece", time)
        elif cmd == "START" and not ended:
            if self._phase == "pre_set_piece":
                if self._set_piece == "dropball":
                    self._set_piece = None
                    self._own = False
                    self._enter("running", time)
                else:
                    self._start_time = time
                    self._ball_at = self._held_ball()
                    self._moved = 0
                    self._enter("set_piece", time)
            elif self._phase == "stopped":
                self._enter("running", time)
        self.log.append((time, cmd, target, self._phase))

    def assume_start(self, time: float) -> bool:
        """The robot cannot hear the coach and has waited long for the START of a set piece (the
        referee gives it within seconds): play on as if it came (paper 5.2: robots go on
        playing when communication breaks down). True if it changed the phase."""
        if self._phase != "pre_set_piece":
            return False
        log.warning("no START heard for the %s after %.1f s with the coach silent: playing on", self._set_piece, time - self.phase_since)
        self.on_command("START", "both", time)
        self.assumed_starts += 1
        return True

    @property
    def ball_moved_before_start(self) -> bool:
        """Before the START of a set piece, the ball (which the referee holds still until then)
        moved `ball_moved` from where it had settled, in `pre_start_confirmations` successive
        sightings: the START was given and the set piece taken, and this robot did not hear it
        (`assume_start` then, if the coach is silent)."""
        return self._phase == "pre_set_piece" and self._pre_moved >= self.pre_start_confirmations

    def _held_ball(self) -> tuple[float, float] | None:
        """Where the ball lies at START: the median of its last sightings while held (at least
        3), else the last sighting."""
        if len(self._held) < 3:
            return self._last_ball
        xs = sorted(b[0] for b in self._held)
        ys = sorted(b[1] for b in self._held)
        return (xs[len(xs) // 2], ys[len(ys) // 2])

    def update(self, time: float, ball: Any) -> None:
        """Once a cycle with the believed ball (`BallBelief`, team frame; or None)."""
        known = ball is not None and getattr(ball, "source", "none") != "none"
        if known:
            self._last_ball = (ball.x, ball.y)
        if self._phase == "pre_set_piece" and known and time - self.phase_since >= self.settle_s:
            self._held.append((ball.x, ball.y))
            if self._pre_ball is None:
                self._pre_ball = (ball.x, ball.y)  # placed, and the belief has followed it
            elif math.hypot(ball.x - self._pre_ball[0], ball.y - self._pre_ball[1]) >= self.ball_moved:
                self._pre_moved += 1
            else:
                self._pre_moved = 0
        if self._phase != "set_piece":
            return
        if self._ball_at is None and known:
            self._ball_at = (ball.x, ball.y)
        if known and self._ball_at is not None and math.hypot(ball.x - self._ball_at[0], ball.y - self._ball_at[1]) >= self.ball_moved:
            self._moved += 1
        else:
            self._moved = 0
        timed_out = self._start_time is not None and time - self._start_time >= self.set_piece_time
        if self._moved >= self.moved_confirmations or timed_out:
            log.info("set piece %s over (%s)", self._set_piece, "time" if timed_out else "ball moved")
            self._set_piece = None
            self._own = False
            self._enter("running", time)
            self.log.append((time, "", "both", self._phase))
