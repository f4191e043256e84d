"""The contracts of paper 5.1.3, checked, and the record of gains and losses of control.

Composite behaviours (the arbitrators of `arbitrators`, the root driver `BehaviorTree`, and any
composite a user writes) call their options only through the four functions of this module:

    call_transition(option, s)   instead of option.transition(s)
                                 (call_transitions for all options at once)
    call_gain_control(option, s) instead of option.gain_control(s)
    call_lose_control(option, s) instead of option.lose_control(s)
    call_output(option, s)       instead of option.output(s)

Outside a `BehaviorTree.step` they are plain calls. Inside one they report to the tree's
`CycleMonitor` (found through a context variable, so that trees may even be nested inside
behaviours), which records every gain and loss of control for introspection and, in debug mode,
raises `ContractViolation` naming the behaviour when

- ``gain_control`` is called on a behaviour already in control (no ``lose_control`` since);
- ``lose_control`` is called on a behaviour not in control;
- ``output`` is called on a behaviour not in control, or outside its domain: it gained control
  in this cycle but its invocation is false, or it was in control before but its commitment is
  false;
- a behaviour of the tree did not get its ``transition`` in a cycle (a composite that does not
  forward ``transition`` to every option);
- an active arbitrator's own selection disagrees with its generic commitment condition (checked
  by `arbitrators.Arbitrator`).

Violations that cost nothing to detect raise always, debug mode or not: an arbitrator asked for
``output`` without an intention, or made to ``gain_control`` while none of its options can be
invoked.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass
from typing import Any, Literal, TypeVar

from robot_agent.behavior.framework.behavior import Behavior

__all__ = [
    "ContractViolation",
    "ControlEvent",
    "CycleMonitor",
    "call_gain_control",
    "call_lose_control",
    "call_output",
    "call_transition",
    "call_transitions",
    "current_monitor",
    "has_own_transition",
    "monitoring",
]

S = TypeVar("S")
C = TypeVar("C")


class ContractViolation(RuntimeError):
    """A promise of paper 5.1.3 was broken. ``behavior_name`` names the behaviour concerned."""

    def __init__(self, behavior_name: str, message: str) -> None:
        super().__init__(f"behaviour {behavior_name!r}: {message}")
        self.behavior_name = behavior_name


@dataclass(frozen=True)
class ControlEvent:
    """One change of control in a cycle: ``kind`` is "gain" or "lose"."""

    kind: Literal["gain", "lose"]
    behavior: Behavior[Any, Any]

    @property
    def name(self) -> str:
        return self.behavior.name

    def __str__(self) -> str:
        return ("+" if self.kind == "gain" else "-") + self.name


class CycleMonitor:
    """Watches one behaviour tree: which behaviours are in control, since which cycle, which
    got their transition, and the gains and losses of the present cycle."""

    def __init__(self, debug: bool = False) -> None:
        self.debug = debug
        self.cycle = 0
        self.events: list[ControlEvent] = []
        self._in_control: dict[int, int] = {}  # id(behaviour) -> cycle in which it gained
        self._transitioned: dict[int, int] = {}  # id(behaviour) -> last cycle of transition

    def begin_cycle(self) -> None:
        self.cycle += 1
        self.events = []

    def in_control(self, behavior: Behavior[Any, Any]) -> bool:
        return id(behavior) in self._in_control

    # -- reports from the call_* functions -------------------------------------------------
    def on_transition(self, behavior: Behavior[Any, Any]) -> None:
        self._transitioned[id(behavior)] = self.cycle

    def on_gain(self, behavior: Behavior[Any, Any]) -> None:
        if self.debug and id(behavior) in self._in_control:
            raise ContractViolation(
                behavior.name, "gain_control() called while already in control "
                "(no lose_control() since the last gain_control())")
        self._in_control[id(behavior)] = self.cycle
        self.events.append(ControlEvent("gain", behavior))

    def on_lose(self, behavior: Behavior[Any, Any]) -> None:
        if self.debug and id(behavior) not in self._in_control:
            raise ContractViolation(
                behavior.name, "lose_control() called while not in control "
                "(no gain_control() before it)")
        self._in_control.pop(id(behavior), None)

    def record_lose(self, behavior: Behavior[Any, Any]) -> None:
        self.events.append(ControlEvent("lose", behavior))

    def check_output(self, behavior: Behavior[S, C], situation: S) -> None:
        """Debug mode: ``output`` may be asked only inside the domain (5.1.3)."""
        if not self.debug:
            return
        gained = self._in_control.get(id(behavior))
        if gained is None:
            raise ContractViolation(
                behavior.name, "output() called while not in control (no gain_control())")
        if self._transitioned.get(id(behavior)) != self.cycle:
            raise ContractViolation(
                behavior.name, f"output() called in cycle {self.cycle} before transition()")
        if gained == self.cycle:
            if not behavior.invocation(situation):
                raise ContractViolation(
                    behavior.name, "output() called outside the domain: it gained control in "
                    "this cycle but its invocation condition is false")
        elif not behavior.commitment(situation):
            raise ContractViolation(
                behavior.name, "output() called outside the domain: it was in control before "
                "but its commitment condition is false")

    def check_transitions(self, behaviors: Iterable[Behavior[Any, Any]]) -> None:
        """Debug mode: every behaviour of the tree got its transition in this cycle."""
        if not self.debug:
            return
        for behavior in behaviors:
            if self._transitioned.get(id(behavior)) != self.cycle:
                raise ContractViolation(
                    behavior.name, f"transition() was not called in cycle {self.cycle} "
                    "(a composite must forward transition() to every option, active or not)")


_MONITOR: ContextVar[CycleMonitor | None] = ContextVar("tribots_behavior_monitor", default=None)


def current_monitor() -> CycleMonitor | None:
    """The monitor of the tree whose cycle is running, or None outside `BehaviorTree.step`."""
    return _MONITOR.get()


@contextmanager
def monitoring(monitor: CycleMonitor) -> Iterator[CycleMonitor]:
    """Make ``monitor`` the current one for the calls inside the ``with`` block."""
    token = _MONITOR.set(monitor)
    try:
        yield monitor
    finally:
        _MONITOR.reset(token)


def call_transition(option: Behavior[S, C], situation: S) -> None:
    """``option.transition(situation)``, reported to the current monitor in debug mode (only
    the debug checks ask which behaviours had their transition; a tree calls this for each of
    its behaviours every cycle)."""
    monitor = _MONITOR.get()
    if monitor is not None and monitor.debug:
        monitor.on_transition(option)
    option.transition(situation)


def has_own_transition(option: Behavior[Any, Any]) -> bool:
    """False if ``option.transition`` is `Behavior`'s, which does nothing: outside debug mode a
    composite may leave it uncalled (`call_transitions`)."""
    return type(option).transition is not Behavior.transition or "transition" in vars(option)


def call_transitions(options: Iterable[Behavior[S, C]], stateful: Iterable[Behavior[S, C]], situation: S) -> None:
    """`call_transition` for every one of ``options``; outside debug mode only for ``stateful``,
    those of them with a transition of their own (`has_own_transition`): the others' does
    nothing, and a tree of a hundred behaviours would pay for the calls every cycle."""
    monitor = _MONITOR.get()
    if monitor is not None and monitor.debug:
        for option in options:
            monitor.on_transition(option)
            option.transition(situation)
    else:
        for option in stateful:
            option.transition(situation)


def call_gain_control(option: Behavior[S, C], situation: S) -> None:
    """``option.gain_control(situation)``, reported (before the call, so that an option's own
    gains, made inside its gain_control, come after it)."""
    monitor = _MONITOR.get()
    if monitor is not None:
        monitor.on_gain(option)
    option.gain_control(situation)


def call_lose_control(option: Behavior[S, C], situation: S) -> None:
    """``option.lose_control(situation)``, checked before the call and recorded after it, so
    that an option's own losses, made inside its lose_control, come before it."""
    monitor = _MONITOR.get()
    if monitor is not None:
        monitor.on_lose(option)
    option.lose_control(situation)
    if monitor is not None:
        monitor.record_lose(option)


def call_output(option: Behavior[S, C], situation: S) -> C:
    """``option.output(situation)``, checked against the domain in debug mode."""
    monitor = _MONITOR.get()
    if monitor is not None:
        monitor.check_output(option, situation)
    return option.output(situation)
