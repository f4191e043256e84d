"""Helpers for testing strategies and arbitrators: a dummy behaviour whose conditions the test
sets cycle by cycle, and which writes every call it receives into a shared log."""

from __future__ import annotations

from typing import Any

from robot_agent.behavior.framework.behavior import Behavior

__all__ = ["DummyBehavior"]


class DummyBehavior(Behavior[Any, str]):
    """A leaf whose ``invocable`` and ``committed`` attributes are its conditions and whose
    output is its name. ``gain_control`` and ``lose_control`` append ``("gain", name)`` and
    ``("lose", name)`` to ``log`` (shared between dummies to see the order of calls);
    ``transitions`` and ``outputs`` count the calls."""

    def __init__(self, name: str, invocable: bool = False, committed: bool = False,
                 log: list[tuple[str, str]] | None = None) -> None:
        super().__init__(name)
        self.invocable = invocable
        self.committed = committed
        self.log: list[tuple[str, str]] = log if log is not None else []
        self.transitions = 0
        self.outputs = 0

    def set(self, invocable: bool, committed: bool) -> None:
        self.invocable = invocable
        self.committed = committed

    def invocation(self, situation: Any) -> bool:
        return self.invocable

    def commitment(self, situation: Any) -> bool:
        return self.committed

    def transition(self, situation: Any) -> None:
        self.transitions += 1

    def output(self, situation: Any) -> str:
        self.outputs += 1
        return self.name

    def gain_control(self, situation: Any) -> None:
        self.log.append(("gain", self.name))

    def lose_control(self, situation: Any) -> None:
        self.log.append(("lose", self.name))
