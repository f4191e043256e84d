"""The root driver: the generic decision loop of paper 5.1.2 (algorithm 1) run over a behaviour
tree, one ``step`` per cycle of the perception-action loop.

Each ``step(s)``:

1. calls ``transition(s)`` on the root (which forwards it to the whole tree, and in which every
   arbitrator in control selects its intention, 5.1.3);
2. treats the root as the only option of an implicit arbitrator: an inactive root gains control
   when its invocation is true; an active root goes on while its commitment is true, is
   restarted (loses and gains control) when only its invocation is true, and loses control
   otherwise;
3. returns the root's output, or None when the root is not in control;
4. records a `CycleRecord` (``last_record``), passes it to the ``listener`` if one is given, and
   logs it at DEBUG level.

``debug=True`` checks the contracts of 5.1.3 (see `contracts`) and raises `ContractViolation`.
The tree's structure is checked once at construction: no behaviour may appear twice (it would
get two transitions a cycle) and there may be no cycles.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from typing import Any, Generic

from robot_agent.behavior.framework.behavior import Behavior, CommandT, SituationT
from robot_agent.behavior.framework.contracts import (
    CycleMonitor,
    call_gain_control,
    call_lose_control,
    call_output,
    call_transition,
    monitoring,
)
from robot_agent.behavior.framework.introspection import CycleRecord, active_path, render_tree, walk

__all__ = ["BehaviorTree", "check_structure"]

logger = logging.getLogger(__name__)


def check_structure(root: Behavior[Any, Any]) -> None:
    """Raise ValueError if a behaviour appears twice in the tree or the tree has a cycle."""
    seen: dict[int, Behavior[Any, Any]] = {}

    def visit(node: Behavior[Any, Any], stack: tuple[int, ...]) -> None:
        if id(node) in stack:
            raise ValueError(f"behaviour {node.name!r} contains itself (a cycle in the tree)")
        if id(node) in seen:
            raise ValueError(
                f"behaviour {node.name!r} appears twice in the tree; it would get two "
                "transitions a cycle. Use a separate instance for each place.")
        seen[id(node)] = node
        for child in node.children:
            visit(child, stack + (id(node),))

    visit(root, ())


class BehaviorTree(Generic[SituationT, CommandT]):
    """Runs ``root`` once a cycle. ``step(s)`` returns the command, or None when the root is not
    in control (its invocation false, or its commitment and invocation false)."""

    def __init__(self, root: Behavior[SituationT, CommandT], *, debug: bool = False,
                 listener: Callable[[CycleRecord], None] | None = None) -> None:
        check_structure(root)
        self.root = root
        self.debug = debug
        self.listener = listener
        self._monitor = CycleMonitor(debug=debug)
        self._in_control = False
        self.last_record: CycleRecord | None = None

    @property
    def cycle(self) -> int:
        """The number of steps run."""
        return self._monitor.cycle

    @property
    def in_control(self) -> bool:
        """True while the root is in control."""
        return self._in_control

    def step(self, situation: SituationT) -> CommandT | None:
        """One cycle of the decision loop; see the module docstring."""
        monitor = self._monitor
        with monitoring(monitor):
            monitor.begin_cycle()
            call_transition(self.root, situation)
            if self._in_control:
                if not self.root.commitment(situation):
                    self._in_control = False
                    call_lose_control(self.root, situation)
                    if self.root.invocation(situation):  # restart
                        call_gain_control(self.root, situation)
                        self._in_control = True
            elif self.root.invocation(situation):
                call_gain_control(self.root, situation)
                self._in_control = True
            command = call_output(self.root, situation) if self._in_control else None
            monitor.check_transitions(walk(self.root))
        record = CycleRecord(cycle=monitor.cycle, path=active_path(self.root, self._in_control),
                             events=tuple(monitor.events))
        self.last_record = record
        if logger.isEnabledFor(logging.DEBUG):
            logger.debug("behaviour cycle %s", record.summary(), extra={"behavior": record.to_dict()})
        if self.listener is not None:
            self.listener(record)
        return command

    def stop(self, situation: SituationT) -> None:
        """Take control from the root (e.g. when the game stops), so that the next ``step``
        starts afresh. Recorded as a cycle of its own without transition."""
        if not self._in_control:
            return
        with monitoring(self._monitor):
            self._monitor.begin_cycle()
            self._in_control = False
            call_lose_control(self.root, situation)
        self.last_record = CycleRecord(cycle=self._monitor.cycle, path=(),
                                       events=tuple(self._monitor.events))

    def render(self, *, situation: SituationT | None = None, show_conditions: bool = False,
               legend: bool = True) -> str:
        """`render_tree` of the root with the marks of the last cycle."""
        return render_tree(self.root, self.last_record, situation=situation,
                           show_conditions=show_conditions, legend=legend)
