"""Introspection of a behaviour tree (paper 5.1.5, Figure 10): what each cycle decided, and an
ASCII picture of the whole tree with the active path marked.

- `CycleRecord`: after a cycle, the chain of intentions from the root and the gains and losses
  of control in it, in call order (the tree's outer behaviours gain before their options, and
  lose after them).
- `TreeStructure` (`TreeNode`s): the shape of a tree as plain data, computed once by walking
  it: every behaviour's name, kind, parent and the stage flags its parent gives it, numbered
  depth first (the root is 0, a parent comes before its options). The robots send it to the
  coach, and their cycles' intentions and changes as node numbers (`TreeStructure.indices`).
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

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from robot_agent.behavior.framework.arbitrators import (
    Arbitrator,
    FinishPlanArbitrator,
    PriorityArbitrator,
    RandomArbitrator,
    SequenceArbitrator,
)
from robot_agent.behavior.framework.behavior import Behavior
from robot_agent.behavior.framework.contracts import ControlEvent

__all__ = ["CycleRecord", "LEGEND", "TreeNode", "TreeStructure", "active_path", "node_kind",
           "render_tree", "walk"]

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


def node_kind(behavior: Behavior[Any, Any]) -> str:
    """A one-word kind for a behaviour: "priority", "finish_plan", "random", "sequence" for the
    generic arbitrators (and their subclasses), "arbitrator" for another scheme, "composite"
    for a behaviour with options that is not an `Arbitrator`, "leaf" for the others."""
    if isinstance(behavior, FinishPlanArbitrator):  # before PriorityArbitrator, its base
        return "finish_plan"
    for cls, kind in ((PriorityArbitrator, "priority"), (RandomArbitrator, "random"),
                      (SequenceArbitrator, "sequence"), (Arbitrator, "arbitrator")):
        if isinstance(behavior, cls):
            return kind
    return "composite" if behavior.children else "leaf"


@dataclass(frozen=True)
class TreeNode:
    """One behaviour of a `TreeStructure`."""

    index: int  # depth-first number: the root is 0, a parent comes before its options
    name: str
    kind: str  # see `node_kind`
    parent: int  # index of the parent; -1 for the root
    depth: int  # 0 for the root
    description: str  # ``behavior.describe()``, as `render_tree` shows it in parentheses
    label: str  # the parent's ``option_label`` for it, as `render_tree` shows it in braces
    interruptible: bool = False  # a stage of a sequence that the next stage may interrupt
    skippable: bool = False  # a stage of a sequence that may be passed over


class TreeStructure:
    """The shape of a behaviour tree, computed once from its root (`of`), and the numbering
    that turns the behaviours of a `CycleRecord` into node indices (`index`, `indices`).

    The numbering holds for this very tree: a structure keeps its root, and a tree built anew
    (even of the same shape) needs a structure of its own."""

    def __init__(self, root: Behavior[Any, Any]) -> None:
        self.root = root
        nodes: list[TreeNode] = []
        self._index: dict[int, int] = {}

        def visit(node: Behavior[Any, Any], parent: Behavior[Any, Any] | None, position: int,
                  parent_index: int, depth: int) -> None:
            index = len(nodes)
            self._index[id(node)] = index
            label, interruptible, skippable = "", False, False
            if isinstance(parent, Arbitrator):
                label = parent.option_label(position)
            if isinstance(parent, SequenceArbitrator):
                stage = parent.stages[position]
                interruptible, skippable = stage.interruptible, stage.skippable
            nodes.append(TreeNode(index, node.name, node_kind(node), parent_index, depth,
                                  node.describe(), label, interruptible, skippable))
            for k, child in enumerate(node.children):
                visit(child, node, k, index, depth + 1)

        visit(root, None, 0, -1, 0)
        self.nodes: tuple[TreeNode, ...] = tuple(nodes)

    @classmethod
    def of(cls, root: Behavior[Any, Any]) -> TreeStructure:
        """Walk the tree under ``root`` once."""
        return cls(root)

    def __len__(self) -> int:
        return len(self.nodes)

    def index(self, behavior: Behavior[Any, Any]) -> int | None:
        """The node index of ``behavior``, or None if it is not part of this tree."""
        return self._index.get(id(behavior))

    def indices(self, behaviors: Iterable[Behavior[Any, Any]]) -> tuple[int, ...]:
        """The node indices of ``behaviors`` (e.g. a record's path), leaving out any that are
        not part of this tree."""
        out = []
        for behavior in behaviors:
            index = self._index.get(id(behavior))
            if index is not None:
                out.append(index)
        return tuple(out)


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
