"""The team's strategy parameters in the coach (paper 5.2): held, changed live through the REST
API (validated whole, nothing half-applied), pushed reliably to every robot, pushed again to a
robot that reports another version (it restarted, or joined late), and every change recorded
with its time and source for the game log.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from shared.messages import StrategyMsg, dump
from shared.strategy import StrategyParameters

if TYPE_CHECKING:  # pragma: no cover
    from coach_server.server import CoachServer

log = logging.getLogger(__name__)

REPUSH_AFTER_S = 1.0  # a robot that still reports another version gets the strategy again after this


@dataclass(frozen=True)
class StrategyChange:
    time: float  # coach clock
    source: str
    version: int
    changes: dict[str, Any]  # name -> [old, new]


def _diff(old: StrategyParameters, new: StrategyParameters) -> dict[str, list[Any]]:
    """name -> [old, new] of the parameters that differ."""
    return {k: [getattr(old, k), v] for k, v in new.model_dump().items() if getattr(old, k) != v}


class StrategyControl:
    def __init__(self, coach: "CoachServer", initial: StrategyParameters | None = None, source: str = "configuration") -> None:
        self.coach = coach
        self.params = StrategyParameters()
        self.version = 0  # 0: the defaults every robot starts with; nothing to push
        self.changes: list[StrategyChange] = []
        self.pushes = 0
        self._pushed_at: dict[int, float] = {}
        if initial is not None and initial != self.params:  # the team starts with other parameters: version 1
            diff = _diff(self.params, initial)
            self.params, self.version = initial, 1
            self.changes.append(StrategyChange(coach.clock(), source, 1, diff))

    def view(self) -> dict[str, Any]:
        return {"version": self.version, "parameters": self.params.model_dump(), "changes": [c.__dict__ for c in self.changes]}

    def change(self, values: dict[str, Any], source: str) -> dict[str, Any]:
        """Apply `values` (validated whole: raises pydantic.ValidationError and changes nothing)."""
        new = self.params.changed(**values)
        diff = _diff(self.params, new)
        if diff:
            self.params = new
            self.version += 1
            self.changes.append(StrategyChange(self.coach.clock(), source, self.version, diff))
            log.info("strategy v%d by %s: %s", self.version, source, ", ".join(f"{k} {a} -> {b}" for k, (a, b) in diff.items()))
            self.coach.on_strategy(self.params)
            self._pushed_at.clear()
            self.maintain(force=True)
        return self.view()

    def maintain(self, force: bool = False) -> None:
        """Push the strategy to every robot whose state reports another version (reliable)."""
        if self.version == 0:
            return
        now = self.coach.clock()
        data = None
        for n in self.coach.numbers:
            r = self.coach.robots[n]
            has = r.state.strategy_version if r.state is not None else -1
            if has == self.version:
                continue
            if not force and now - self._pushed_at.get(n, -1e9) < REPUSH_AFTER_S:
                continue
            if data is None:
                data = dump(StrategyMsg(params=self.params.as_params(), version=self.version))
            self.coach.link.send_reliable(n, "strategy", data)
            self._pushed_at[n] = now
            self.pushes += 1
