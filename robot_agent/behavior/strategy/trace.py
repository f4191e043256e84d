"""A trace of the strategy's decisions for tuning (off by default): with the environment variable
``TRIBOTS_STRATEGY_TRACE=<directory>`` each robot writes ``<team>-<number>.trace`` (one line every
5th cycle and at every kick: time, role, phase, the active leaf, pose, ball, possession, kick;
``SLOW`` lines for decisions over 2 ms) and ``<team>-<number>.pickle`` (every 3rd cycle's
(belief, context), for replaying recorded situations, e.g. to time the decision)."""

from __future__ import annotations

import copy
import os
import pickle
import time
from typing import IO, Any

__all__ = ["DecisionTrace"]


class DecisionTrace:
    def __init__(self, directory: str, team: str, number: int) -> None:
        os.makedirs(directory, exist_ok=True)
        self._lines: IO[str] = open(os.path.join(directory, f"{team}-{number}.trace"), "w")
        self._record: IO[bytes] = open(os.path.join(directory, f"{team}-{number}.pickle"), "wb")
        self._cycles = 0
        self._t0 = 0.0

    @classmethod
    def from_environment(cls, team: str, number: int) -> DecisionTrace | None:
        directory = os.environ.get("TRIBOTS_STRATEGY_TRACE")
        return cls(directory, team, number) if directory else None

    def before(self, belief: Any, context: Any) -> None:
        self._cycles += 1
        if self._cycles % 3 == 0:
            ctx = copy.copy(context)
            ctx.referee = copy.deepcopy(context.referee)
            ctx.outbox = []
            pickle.dump((belief, ctx), self._record)
        self._t0 = time.perf_counter()

    def after(self, belief: Any, context: Any, phase: str, record: Any, cmd: Any) -> None:
        ms = (time.perf_counter() - self._t0) * 1e3
        if ms > 2.0:
            self._lines.write(f"SLOW {ms:.1f} ms {record.summary() if record else ''}\n")
        if record is not None and (self._cycles % 5 == 0 or cmd is not None and cmd.kick != "none"):
            b = belief.ball
            self._lines.write(
                f"{belief.time:.2f} {context.role} {phase} {record.leaf} {belief.x:.2f} {belief.y:.2f} {belief.phi:.2f} "
                f"ball {b.x:.2f} {b.y:.2f} {b.vx:.2f} {b.vy:.2f} {b.source} poss {int(belief.ball_possession)} "
                f"kick {cmd.kick if cmd else '-'} {cmd.kick_speed if cmd else 0:.1f}\n")
