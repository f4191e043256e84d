"""Typed messages of the coach link (paper 3.2): strategy-independent facts as strict pydantic
models, and the untyped string messages that the strategy interprets.

| type          | direction      | delivery      | model            |
| ------------- | -------------- | ------------- | ---------------- |
| robot_state   | robot -> coach | latest-value  | RobotStateMsg    |
| team_state    | coach -> robot | latest-value  | TeamStateMsg     |
| role          | coach -> robot | reliable      | RoleMsg          |
| referee       | coach -> robot | reliable      | RefereeMsg       |
| strategy      | coach -> robot | reliable      | StrategyMsg      |
| text          | both           | reliable      | TextMsg          |
| behavior_tree | robot -> coach | reliable [1]  | BehaviorTreeMsg  |
| behavior_tree_request | coach -> robot | latest-value [2] | BehaviorTreeRequestMsg |
| link_impairment | coach -> robot | reliable [3] | LinkImpairmentMsg |

Behaviour-tree introspection (paper 5.1.5, Figure 10). A robot whose behaviour is built on the
behaviour framework sends the *structure* of its tree once (at start, when it changes, and when
the coach asks), as a `BehaviorStructure` cut into `BehaviorTreeMsg` parts that each fit a
datagram; every part carries the structure's version (a digest of the whole), so the coach can
tell when it has all parts of the current structure. Its `RobotStateMsg` then carries, in
``tree``, a `BehaviorActivityMsg`: the version, the active path as node indices, and the nodes
that gained and lost control since the previous state message. Robots whose behaviour has no
tree send neither.

[1] The parts go reliably at start and when the structure changes; the answer to a request goes
latest-value (one channel a part), because the coach asks again until it has the whole: that
also reaches a coach that restarted and so no longer follows the robot's reliable stream.
[2] The coach repeats its request (every few seconds) until it has the structure.
[3] The impairment of the robot's link to the coach (the "up" direction) lives in the robot,
on the sending side; the coach pushes every change, the robot applies it and reports the version
it applied in its `LoopStatsMsg`; the coach pushes again while the two differ (a restarted robot
starts from its configuration file).

All positions are in the team frame (own goal at x = -9). `parse` turns a (type, payload) pair
into its model or raises `ValueError` saying what is wrong; receivers count and drop those.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Sequence
from typing import Any, Literal

import orjson
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, ValidationError, model_validator

from shared.impairment import ImpairmentConfig


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


Coord = Field(ge=-50.0, le=50.0, allow_inf_nan=False)


class BallMsg(_Strict):
    x: float = Coord
    y: float = Coord
    z: float = Field(0.0, ge=-1.0, le=20.0, allow_inf_nan=False)
    vx: float = Field(0.0, ge=-50.0, le=50.0, allow_inf_nan=False)
    vy: float = Field(0.0, ge=-50.0, le=50.0, allow_inf_nan=False)
    confidence: float = Field(ge=0.0, le=1.0)
    age: float = Field(ge=0.0, le=1e6)


class LoopStatsMsg(_Strict):
    cycles: int = Field(ge=0)
    deadline_misses: int = Field(ge=0)
    compute_ms_p50: float = Field(ge=0.0)
    compute_ms_p99: float = Field(ge=0.0)
    # the robot's side of its coach link: what it sent up, what it received from the coach
    up_sent: int = Field(0, ge=0)
    up_dropped: int = Field(0, ge=0)
    up_retransmitted: int = Field(0, ge=0)
    down_delivered: int = Field(0, ge=0)
    down_rejected: int = Field(0, ge=0)
    up_rate_limited: int = Field(0, ge=0)  # dropped by the up impairment's rate limit
    up_impairment_version: int = Field(0, ge=0)  # of the last `LinkImpairmentMsg` applied (0: the configuration's)
    down_latency_ms_p50: float | None = Field(None, ge=0.0, allow_inf_nan=False)  # coach -> robot, one way
    realtime_priority: int | None = Field(None, ge=1, le=99)  # the loop's SCHED_FIFO priority; None: normal scheduling
    down_latency_ms_p99: float | None = Field(None, ge=0.0, allow_inf_nan=False)


# -- behaviour-tree introspection -----------------------------------------------------------------

MAX_TREE_NODES = 1024  # behaviours in one tree (the paper's team combined 81)
MAX_TREE_PARTS = 64
MAX_PATH = 32  # length of a chain of intentions (the depth of a tree)
MAX_CHANGES = 24  # gained (and lost) nodes in one state message
TREE_PART_BUDGET = 1150  # bytes of JSON per part: with the link's envelope well inside a datagram

# the text `render_tree` shows in parentheses for each kind; a node sends ``d`` only if its
# description differs
KIND_DESCRIPTIONS: dict[str, str] = {
    "priority": "highest priority first",
    "finish_plan": "finish plan",
    "random": "random",
    "sequence": "sequence",
    "arbitrator": "arbitrator",
    "composite": "",
    "leaf": "",
}
TREE_LEGEND = "[*] intention  [+] gained control  [-] lost control  [ ] uninvolved"
STAGE_INTERRUPTIBLE, STAGE_SKIPPABLE = 1, 2


class BehaviorNodeMsg(_Strict):
    """One behaviour of a tree. Short keys: a tree of 100 behaviours must fit a few datagrams.

    ``n`` name; ``p`` index of the parent (-1: the root); ``k`` kind (leaf, priority,
    finish_plan, random, sequence, arbitrator, composite); ``f`` stage flags given by a sequence
    parent (1 interruptible, 2 skippable); ``d`` the description, only if it is not the kind's
    usual one (`KIND_DESCRIPTIONS`); ``o`` the parent's label for this option, only if it is not
    the one the flags give (e.g. "p=0.25" under a random arbitrator)."""

    n: str = Field(min_length=1, max_length=64)
    p: int = Field(ge=-1, lt=MAX_TREE_NODES)
    k: str = Field("leaf", min_length=1, max_length=16, pattern=r"^[a-z_]+$")
    f: int = Field(0, ge=0, le=3)
    d: str | None = Field(None, max_length=120)
    o: str | None = Field(None, max_length=120)

    @property
    def interruptible(self) -> bool:
        return bool(self.f & STAGE_INTERRUPTIBLE)

    @property
    def skippable(self) -> bool:
        return bool(self.f & STAGE_SKIPPABLE)

    @property
    def description(self) -> str:
        return self.d if self.d is not None else KIND_DESCRIPTIONS.get(self.k, "")

    @property
    def label(self) -> str:
        if self.o is not None:
            return self.o
        return ", ".join(flag for flag, on in (("interruptible", self.interruptible),
                                                ("skippable", self.skippable)) if on)


def _node_json(node: BehaviorNodeMsg) -> bytes:
    return orjson.dumps(node.model_dump(mode="json", exclude_defaults=True), option=orjson.OPT_SORT_KEYS)


class BehaviorTreeMsg(_Strict):
    """Part ``part`` of ``parts`` of a robot's tree structure of version ``v``: the nodes
    ``start`` .. ``start + len(nodes) - 1`` of ``total``. Made by `BehaviorStructure.parts`,
    put together by `BehaviorStructure.from_parts`."""

    v: str = Field(pattern=r"^[0-9a-f]{12}$")
    part: int = Field(ge=0, lt=MAX_TREE_PARTS)
    parts: int = Field(ge=1, le=MAX_TREE_PARTS)
    start: int = Field(ge=0, lt=MAX_TREE_NODES)
    total: int = Field(ge=1, le=MAX_TREE_NODES)
    nodes: list[BehaviorNodeMsg] = Field(min_length=1, max_length=MAX_TREE_NODES)

    @model_validator(mode="after")
    def _consistent(self) -> BehaviorTreeMsg:
        if self.part >= self.parts:
            raise ValueError(f"part {self.part} of {self.parts}")
        if self.start + len(self.nodes) > self.total:
            raise ValueError(f"nodes {self.start}..{self.start + len(self.nodes) - 1} of {self.total}")
        return self


class BehaviorTreeRequestMsg(_Strict):
    """The coach asks a robot for its tree structure; ``have`` is the version it has ("" none)."""

    have: str = Field("", pattern=r"^([0-9a-f]{12})?$")


class BehaviorStructure(_Strict):
    """The structure of a behaviour tree: its nodes depth first (the root first, each parent
    before its options). ``version`` is a digest of the nodes: two robots running trees of the
    same shape have the same version."""

    nodes: list[BehaviorNodeMsg] = Field(min_length=1, max_length=MAX_TREE_NODES)
    _version: str = PrivateAttr("")

    @model_validator(mode="after")
    def _a_tree(self) -> BehaviorStructure:
        if self.nodes[0].p != -1:
            raise ValueError("node 0 must be the root (parent -1)")
        for i, node in enumerate(self.nodes[1:], start=1):
            if not 0 <= node.p < i:
                raise ValueError(f"node {i} ({node.n!r}): parent {node.p} must come before it")
        h = hashlib.blake2b(digest_size=6)
        for node in self.nodes:
            h.update(_node_json(node))
            h.update(b"\n")
        self._version = h.hexdigest()
        return self

    @property
    def version(self) -> str:
        """12 hex digits, a digest of the nodes."""
        return self._version

    def parts(self, budget: int = TREE_PART_BUDGET) -> list[BehaviorTreeMsg]:
        """The structure cut into messages of at most about ``budget`` bytes of JSON each (a
        part has at least one node)."""
        groups: list[tuple[int, list[BehaviorNodeMsg]]] = []
        size = budget  # start a new group at once
        for i, node in enumerate(self.nodes):
            s = len(_node_json(node)) + 1
            if size + s > budget and (not groups or groups[-1][1]):
                groups.append((i, []))
                size = 110  # the part's own keys and numbers
            groups[-1][1].append(node)
            size += s
        if len(groups) > MAX_TREE_PARTS:
            raise ValueError(f"a tree of {len(self.nodes)} nodes needs {len(groups)} parts > {MAX_TREE_PARTS}")
        return [BehaviorTreeMsg(v=self.version, part=k, parts=len(groups), start=start, total=len(self.nodes), nodes=nodes)
                for k, (start, nodes) in enumerate(groups)]

    @classmethod
    def from_parts(cls, parts: Iterable[BehaviorTreeMsg]) -> BehaviorStructure:
        """Put a structure together from its parts, in any order and with repetitions. Raises
        ValueError if parts are missing, disagree, or do not give the version they carry."""
        by_part: dict[int, BehaviorTreeMsg] = {}
        for p in parts:
            by_part.setdefault(p.part, p)
        if not by_part:
            raise ValueError("no parts")
        first = next(iter(by_part.values()))
        if any((p.v, p.parts, p.total) != (first.v, first.parts, first.total) for p in by_part.values()):
            raise ValueError("parts of different structures")
        missing = [k for k in range(first.parts) if k not in by_part]
        if missing:
            raise ValueError(f"parts {missing} of {first.parts} missing")
        nodes: list[BehaviorNodeMsg] = []
        for k in range(first.parts):
            p = by_part[k]
            if p.start != len(nodes):
                raise ValueError(f"part {k} starts at node {p.start}, expected {len(nodes)}")
            nodes.extend(p.nodes)
        if len(nodes) != first.total:
            raise ValueError(f"{len(nodes)} nodes, expected {first.total}")
        structure = cls(nodes=nodes)
        if structure.version != first.v:
            raise ValueError(f"the nodes give version {structure.version}, the parts say {first.v}")
        return structure

    def depths(self) -> list[int]:
        depth: list[int] = []
        for node in self.nodes:
            depth.append(0 if node.p < 0 else depth[node.p] + 1)
        return depth

    def children(self) -> list[list[int]]:
        out: list[list[int]] = [[] for _ in self.nodes]
        for i, node in enumerate(self.nodes[1:], start=1):
            out[node.p].append(i)
        return out

    def render(self, active: Sequence[int] = (), gained: Iterable[int] = (), lost: Iterable[int] = (),
               *, legend: bool = False) -> str:
        """The tree as ASCII, one behaviour a line, in the format of the framework's
        `render_tree`: ``[*]`` on the active path, ``[+]`` on it and gained control, ``[-]``
        lost control and off the path, ``[ ]`` uninvolved."""
        on_path, got, gone = set(active), set(gained), set(lost)
        children = self.children()
        lines: list[str] = []

        def visit(i: int, prefix: str, connector: str) -> None:
            node = self.nodes[i]
            mark = ("[+]" if i in got else "[*]") if i in on_path else ("[-]" if i in gone else "[ ]")
            text = f"{mark} {node.n}"
            if node.description:
                text += f" ({node.description})"
            if node.label:
                text += f" {{{node.label}}}"
            lines.append(prefix + connector + text)
            if connector:
                prefix += " |  " if connector == " |-- " else "    "
            kids = children[i]
            for k, child in enumerate(kids):
                visit(child, prefix, " `-- " if k == len(kids) - 1 else " |-- ")

        visit(0, "", "")
        if legend:
            lines.append(TREE_LEGEND)
        return "\n".join(lines)


class BehaviorActivityMsg(_Strict):
    """What a robot's behaviour tree did since its previous state message: ``v`` the version
    of its structure, ``c`` the tree's cycle count at the newest cycle, ``n`` the cycles since
    the previous message, ``a`` the chain of intentions of the newest cycle as node indices
    (the root first; empty when the root is not in control), ``g`` and ``l`` the nodes that
    gained and lost control in any of those cycles (in order of first change), ``x`` true if
    more changed than ``g`` and ``l`` hold."""

    v: str = Field(pattern=r"^[0-9a-f]{12}$")
    c: int = Field(ge=0)
    n: int = Field(0, ge=0)
    a: list[int] = Field(default_factory=list, max_length=MAX_PATH)
    g: list[int] = Field(default_factory=list, max_length=MAX_CHANGES)
    l: list[int] = Field(default_factory=list, max_length=MAX_CHANGES)  # noqa: E741
    x: bool = False

    @model_validator(mode="after")
    def _indices(self) -> BehaviorActivityMsg:
        for i in (*self.a, *self.g, *self.l):
            if not 0 <= i < MAX_TREE_NODES:
                raise ValueError(f"node index {i}")
        return self


class RobotStateMsg(_Strict):
    """A robot's own picture, sent 5-7 times a second."""

    number: int = Field(ge=1, le=15)
    time: float = Field(allow_inf_nan=False)  # robot clock at which the pose holds
    x: float = Coord
    y: float = Coord
    phi: float = Field(ge=-7.0, le=7.0)
    vx: float = Field(0.0, ge=-20.0, le=20.0)
    vy: float = Field(0.0, ge=-20.0, le=20.0)
    omega: float = Field(0.0, ge=-50.0, le=50.0)
    pose_quality: float = Field(ge=0.0, le=1.0)
    lost: bool = False
    ball: BallMsg | None = None  # own ball belief (None: unknown)
    ball_seen: bool = False  # the ball belief comes from its own camera
    ball_possession: bool = False
    role: str = Field("", max_length=32)
    behavior: str = Field("", max_length=160)  # intention path, "a/b/c"
    stuck: bool = False
    referee_received: int = Field(0, ge=0)  # referee messages received so far
    stats: LoopStatsMsg | None = None
    line_points: list[tuple[float, float]] = Field(default_factory=list, max_length=40)  # a sample, team frame
    tree: BehaviorActivityMsg | None = None  # the behaviour tree's activity (None: no tree)
    strategy_version: int = Field(0, ge=0)  # the version of the coach's strategy parameters the robot plays


class MateMsg(_Strict):
    number: int = Field(ge=1, le=15)
    x: float = Coord
    y: float = Coord
    phi: float = Field(ge=-7.0, le=7.0)
    vx: float = 0.0
    vy: float = 0.0
    role: str = Field("", max_length=32)
    ball_possession: bool = False
    age: float = Field(ge=0.0)


class TeamStateMsg(_Strict):
    """The coach's view of the team, sent to every robot 5-7 times a second."""

    time: float
    mates: list[MateMsg] = Field(default_factory=list, max_length=15)
    ball: BallMsg | None = None  # the team's fused ball
    captain: int | None = None


class RoleMsg(_Strict):
    role: str = Field(min_length=1, max_length=32)
    epoch: int = Field(ge=0)  # increases with every assignment of the coach


class RefereeMsg(_Strict):
    index: int = Field(ge=0)  # position of the command in the referee's sequence
    command: str = Field(min_length=1, max_length=32)
    target: Literal["own", "opponent", "both"]
    robot_id: int | None = None
    time: float = 0.0  # coach clock when received from the referee


class StrategyMsg(_Strict):
    """The team's strategy parameters (`shared.strategy.StrategyParameters`), whole."""

    params: dict[str, float | int | bool | str]
    version: int = Field(0, ge=0)  # increases with every change the coach makes


class TextMsg(_Strict):
    """An untyped message: a string for the strategy to interpret (paper 3.2)."""

    sender: int = Field(ge=0, le=15)  # 0: the coach
    to: Literal["coach", "all"] | int
    text: str = Field(max_length=512)


class LinkImpairmentMsg(_Strict):
    """The impairment a robot applies to what it sends to the coach, and optionally a cut of
    that direction: ``cut_s`` seconds from ``cut_start`` on the shared clock (simulation time
    in lock-step mode; see `shared.transport`), so that a late delivery cuts only what is left
    of it. ``cut_s = 0`` with a start ends a running cut."""

    version: int = Field(ge=0)  # the coach's count of changes to this link
    impairment: ImpairmentConfig
    cut_start: float | None = Field(None, allow_inf_nan=False)
    cut_s: float = Field(0.0, ge=0.0, le=3600.0)


class LinkQualityMsg(_Strict):
    """What the coach measures of a robot's uplink, told to the robot (`shared.link_quality`):
    the share of its datagrams lost, the silence after which the coach would take it for gone
    on a perfect link, and the silence it waits for now on this link."""

    up_loss: float = Field(ge=0.0, le=1.0)
    inactive_after_s: float = Field(gt=0.0, le=60.0)
    quiet_limit_s: float = Field(gt=0.0, le=60.0)


MESSAGE_TYPES: dict[str, type[BaseModel]] = {
    "robot_state": RobotStateMsg,
    "team_state": TeamStateMsg,
    "role": RoleMsg,
    "referee": RefereeMsg,
    "strategy": StrategyMsg,
    "text": TextMsg,
    "behavior_tree": BehaviorTreeMsg,
    "behavior_tree_request": BehaviorTreeRequestMsg,
    "link_impairment": LinkImpairmentMsg,
    "link_quality": LinkQualityMsg,
}


def parse(typ: str, payload: Any) -> BaseModel:
    model = MESSAGE_TYPES.get(typ)
    if model is None:
        raise ValueError(f"unknown message type {typ!r}")
    try:
        return model.model_validate(payload)
    except ValidationError as e:
        first = e.errors()[0]
        where = ".".join(str(p) for p in first.get("loc", ()))
        raise ValueError(f"{typ}: {where}: {first.get('msg')}") from None


def dump(msg: BaseModel) -> dict[str, Any]:
    return msg.model_dump(mode="json", exclude_defaults=True)
