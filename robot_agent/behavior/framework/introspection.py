"""Introspection of a behaviour tree (paper 5.1.5, Figure 10): what each cycle decided, and an
ASCII picture of the whole tree with the active path marked.

- `CycleRecord`: after a cycle, the chain of intentions from the root and the gains and losses
  of control in it, in call order (the tree's outer behaviours gain before their options, and
  lose after them).
- `render_tree`: the tree, one behaviour a line, marked as in Figure 10:

      [*] in control, continuing     [+] gained control in this cycle (light green)
      [-] lost control in this cycle (dark red)   [ ] uninvolved (white)

  For example, situation (d) of Figure 10::

      [*] AttackerStrategy (highest priority first)
       |-- [*] WingAttack (sequence)
       |   |-- [ ] DribbleAlongTouchLine
       |   |-- [-] TurnToMiddle {interruptible}
       |   `-- [+] Kick
       |-- [ ] ApproachBall
       `-- [ ] Patrol
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from robot_agent.behavior.framework.arbitrators import Arbitrator
from robot_agent.behavior.framework.behavior import Behavior
from robot_agent.behavior.framework.contracts import ControlEvent

__all__ = ["CycleRecord", "LEGEND", "active_path", "render_tree", "walk"]

LEGEND = "[*] intention  [+] gained control  [-] lost control  [ ] uninvolved"


def walk(root: Behavior[Any, Any]) -> Iterator[Behavior[Any, Any]]:
    """All behaviours of the tree, depth first, the root first."""
    yield root
    for child in root.children:
        yield from walk(child)


def active_path(root: Behavior[Any, Any], root_in_control: bool) -> tuple[Behavior[Any, Any], ...]:
    """The chain of intentions from the root: the root (if in control), its intention, the
    intention of that, ... down to a leaf."""
    if not root_in_control:
        return ()
    path: list[Behavior[Any, Any]] = [root]
    node: Behavior[Any, Any] = root
    while isinstance(node, Arbitrator) and node.intention is not None:
        node = node.intention
        path.append(node)
    return tuple(path)


@dataclass(frozen=True)
class CycleRecord:
    """What one cycle of a `BehaviorTree` decided."""

    cycle: int
    path: tuple[Behavior[Any, Any], ...]  # the root first; empty if the root is not in control
    events: tuple[ControlEvent, ...]  # gains and losses of control, in call order

    @property
    def intentions(self) -> tuple[str, ...]:
        """Names along the chain of intentions, the root first."""
        return tuple(b.name for b in self.path)

    @property
    def gained(self) -> tuple[str, ...]:
        """Names of the behaviours that gained control in this cycle, in call order."""
        return tuple(e.name for e in self.events if e.kind == "gain")

    @property
    def lost(self) -> tuple[str, ...]:
        """Names of the behaviours that lost control in this cycle, in call order."""
        return tuple(e.name for e in self.events if e.kind == "lose")

    @property
    def leaf(self) -> str | None:
        """The name of the behaviour whose command is executed, or None."""
        return self.path[-1].name if self.path else None

    def summary(self) -> str:
        """One line, e.g. ``"7: AttackerStrategy > WingAttack > Kick  -TurnToMiddle +Kick"``."""
        chain = " > ".join(self.intentions) if self.path else "(no intention)"
        changes = " ".join(str(e) for e in self.events)
        return f"{self.cycle}: {chain}" + (f"  {changes}" if changes else "")

    def to_dict(self) -> dict[str, Any]:
        """Plain data for logs (JSON)."""
        return {"cycle": self.cycle, "intentions": list(self.intentions),
                "gained": list(self.gained), "lost": list(self.lost),
                "events": [[e.kind, e.name] for e in self.events]}


def _marker(behavior: Behavior[Any, Any], record: CycleRecord | None) -> str:
    if record is None:
        return "[ ]"
    on_path = any(b is behavior for b in record.path)
    gained = any(e.behavior is behavior and e.kind == "gain" for e in record.events)
    lost = any(e.behavior is behavior and e.kind == "lose" for e in record.events)
    if on_path:
        return "[+]" if gained else "[*]"
    return "[-]" if lost else "[ ]"


def _line(behavior: Behavior[Any, Any], label: str, record: CycleRecord | None,
          situation: Any, show_conditions: bool) -> str:
    text = f"{_marker(behavior, record)} {behavior.name}"
    kind = behavior.describe()
    if kind:
        text += f" ({kind})"
    if label:
        text += f" {{{label}}}"
    if show_conditions:
        invocation = "I" if behavior.invocation(situation) else "i"
        commitment = "C" if behavior.commitment(situation) else "c"
        text += f"  {invocation}{commitment}"
    return text


def render_tree(root: Behavior[Any, Any], record: CycleRecord | None = None, *,
                situation: Any = None, show_conditions: bool = False,
                legend: bool = False) -> str:
    """The tree as ASCII text, one behaviour a line, the active path and the changes of
    ``record`` marked (no marks without a record). With ``show_conditions`` (and a
    ``situation``) each line ends with the conditions at that situation: ``I``/``i`` for
    invocation true/false, ``C``/``c`` for commitment. With ``legend`` a last line explains the
    marks."""
    lines: list[str] = []

    def visit(node: Behavior[Any, Any], label: str, prefix: str, connector: str) -> None:
        lines.append(prefix + connector + _line(node, label, record, situation, show_conditions))
        children: Sequence[Behavior[Any, Any]] = node.children
        if not children:
            return
        if connector:
            child_prefix = prefix + (" |  " if connector == " |-- " else "    ")
        else:
            child_prefix = prefix
        for index, child in enumerate(children):
            child_label = node.option_label(index) if isinstance(node, Arbitrator) else ""
            last = index == len(children) - 1
            visit(child, child_label, child_prefix, " `-- " if last else " |-- ")

    visit(root, "", "", "")
    if legend:
        lines.append(LEGEND)
    return "\n".join(lines)
