"""The robot's side of the coach link (paper 3.2, 5.2): what it tells the coach and what it
takes from it. Nothing here waits for the network: received messages sit in the link's inbox
until the control loop calls `poll`, and sends go out at once without blocking.

The robot goes on playing on its own when the coach is silent: it keeps its last role, its last
referee state, and drops team information that has grown old.

The impairment of what the robot sends to the coach (the link's "up" direction) is applied
here, on the sending side: from the configuration at start, then as the coach orders
(`LinkImpairmentMsg`, reliable: the whole impairment and any cut, with the coach's version,
which goes back in every state message's `LoopStatsMsg` until the coach sees it). Its counters
(`link_counts`, `link_summary`) are the robot's side of the link's health.

Behaviour-tree introspection (paper 5.1.5): a `TreeReporter` watches the `BehaviorTree` that the
behaviour component runs. It walks the tree once to get its `BehaviorStructure` (sent to the
coach by `CoachClient.send_tree`), then, once a cycle, notes which nodes gained and lost control
(`observe`), and hands the activity since the previous state message to the next one
(`take_activity`).
"""

from __future__ import annotations

import logging
from typing import Any, Callable

from robot_agent.behavior.framework.introspection import CycleRecord, TreeStructure
from robot_agent.interfaces import TeamInfo, TeammateInfo
from shared.impairment import ImpairmentConfig
from shared.link_quality import state_rate_hz
from shared.messages import (
    KIND_DESCRIPTIONS,
    LinkImpairmentMsg,
    LinkQualityMsg,
    MAX_CHANGES,
    MAX_PATH,
    STAGE_INTERRUPTIBLE,
    STAGE_SKIPPABLE,
    BallMsg,
    BehaviorActivityMsg,
    BehaviorNodeMsg,
    BehaviorStructure,
    BehaviorTreeRequestMsg,
    RefereeMsg,
    RobotStateMsg,
    RoleMsg,
    StrategyMsg,
    TeamStateMsg,
    TextMsg,
    dump,
    parse,
)
from shared.transport import Address, LinkEndpoint, open_endpoint
from shared.wire import key_bytes

log = logging.getLogger(__name__)

COACH = 0


class CoachClient:
    def __init__(
        self,
        number: int,
        coach_addr: Address,
        key: str,
        clock: Callable[[], float],
        impairment: ImpairmentConfig | None = None,
        seed: int = 0,
        host: str = "127.0.0.1",
    ) -> None:
        self.number = number
        self.coach_addr = coach_addr
        self.clock = clock
        self.host = host
        self.link = LinkEndpoint(key_bytes(key), number, clock, accepted_senders=range(0, 1), seed=seed)
        self.link.add_peer(COACH, coach_addr, impairment)
        self.role: RoleMsg | None = None
        self.team: TeamStateMsg | None = None
        self.team_received: float | None = None
        self.strategy: dict[str, Any] = {}
        self.strategy_version = 0  # of the coach's strategy parameters last received (0: the defaults)
        self.referee: list[RefereeMsg] = []
        self.texts: list[TextMsg] = []
        self.malformed = 0
        self.tree_requested = False  # the coach asked for the behaviour tree's structure
        self.tree_parts_sent = 0
        self.impairment_version = 0  # of the coach's LinkImpairmentMsg applied (0: the configuration)
        self.quality: LinkQualityMsg | None = None  # the coach's measure of this robot's uplink
        self._transport = None

    async def start(self) -> None:
        self._transport, addr = await open_endpoint(self.link, self.host, 0)
        log.info("robot %d coach link on udp %s:%d -> %s:%d", self.number, addr[0], addr[1], *self.coach_addr)

    def poll(self) -> tuple[list[RefereeMsg], list[TextMsg], RoleMsg | None]:
        """Take what arrived since the last call: new referee commands and texts, and a new role."""
        refs: list[RefereeMsg] = []
        texts: list[TextMsg] = []
        new_role = None
        inbox = self.link.inbox
        while inbox:
            m = inbox.popleft()
            try:
                msg = parse(m.type, m.payload)
            except ValueError as e:
                self.malformed += 1
                log.warning("robot %d: dropped a %r message from the coach: %s", self.number, m.type, e)
                continue
            if isinstance(msg, RefereeMsg):
                refs.append(msg)
                self.referee.append(msg)
            elif isinstance(msg, RoleMsg):
                if self.role is None or msg.epoch >= self.role.epoch:
                    self.role = new_role = msg
            elif isinstance(msg, TeamStateMsg):
                self.team, self.team_received = msg, self.clock()
            elif isinstance(msg, StrategyMsg):
                if msg.version >= self.strategy_version:  # reliable and in order; a restarted coach starts again at 1
                    self.strategy = dict(msg.params)
                self.strategy_version = msg.version
            elif isinstance(msg, TextMsg):
                texts.append(msg)
                self.texts.append(msg)
                del self.texts[:-50]
            elif isinstance(msg, BehaviorTreeRequestMsg):
                self.tree_requested = True
            elif isinstance(msg, LinkImpairmentMsg):
                self.apply_impairment(msg)
            elif isinstance(msg, LinkQualityMsg):
                self.quality = msg
            else:
                log.warning("robot %d: unexpected %s from the coach", self.number, m.type)
        return refs, texts, new_role

    def state_hz(self, base_hz: float) -> float:
        """How often to send the state: `base_hz`, more often on an uplink the coach finds lossy,
        so that a run of lost states does not look like a drop-out (`shared.link_quality`)."""
        q = self.quality
        return base_hz if q is None else state_rate_hz(base_hz, q.up_loss, q.inactive_after_s)

    def apply_impairment(self, msg: LinkImpairmentMsg) -> None:
        """The coach's impairment of this robot's link to it (what the robot sends)."""
        self.link.peers[COACH].impairment.configure(msg.impairment)
        if msg.cut_start is not None:
            self.link.cut(COACH, msg.cut_s, start_shared=msg.cut_start)
        self.impairment_version = msg.version
        log.info("robot %d: up-link impairment version %d: %s%s", self.number, msg.version,
                 msg.impairment.model_dump(exclude_defaults=True) or "perfect",
                 f", cut {msg.cut_s:g} s from {msg.cut_start:.3f}" if msg.cut_start is not None else "")

    def link_counts(self) -> dict[str, Any]:
        """The robot's side of its link, for `LoopStatsMsg` (sent with every state)."""
        link = self.link.peers[COACH]
        c = link.counters
        p50, p99 = link.latency.ms_pair(0.50, 0.99)
        return {
            "up_sent": c.sent,
            "up_dropped": c.dropped_by_impairment,
            "up_retransmitted": c.retransmitted,
            "up_rate_limited": c.rate_limited,
            "up_impairment_version": self.impairment_version,
            "down_delivered": c.delivered,
            "down_rejected": self.link.rejected.total + self.malformed,
            "down_latency_ms_p50": p50,
            "down_latency_ms_p99": p99,
        }

    def link_summary(self) -> dict[str, Any]:
        """The robot's side of its link over the whole run, for its statistics file."""
        link = self.link.peers[COACH]
        c = link.counters
        imp = link.impairment
        p50, p99 = link.latency.ms_pair(0.50, 0.99, whole_run=True)
        return {
            "link_up": {
                "sent": c.sent,
                "dropped_by_impairment": c.dropped_by_impairment,
                "rate_limited": c.rate_limited,
                "retransmitted": c.retransmitted,
                "impairment": imp.config.model_dump(mode="json"),
                "impairment_version": self.impairment_version,
                "impairment_stats": vars(imp.stats).copy(),
            },
            "link_down": {
                "delivered": c.delivered,
                "rejected": self.link.rejected.total + self.malformed,
                "rejected_by_reason": self.link.rejected.by_reason,
                "latency_ms_p50": p50,
                "latency_ms_p99": p99,
                "latency_samples": len(link.latency),
            },
        }

    def team_info(self, max_age: float = 2.0) -> TeamInfo:
        """Team facts from the coach, if not older than `max_age` seconds of the robot's clock."""
        t = self.team
        if t is None or self.team_received is None:
            return TeamInfo()
        age = self.clock() - self.team_received
        if age > max_age:
            return TeamInfo()
        mates = tuple(
            TeammateInfo(m.number, m.x, m.y, m.phi, m.vx, m.vy, m.role, m.ball_possession, m.age + age)
            for m in t.mates
            if m.number != self.number
        )
        ball = None if t.ball is None else (t.ball.x, t.ball.y, t.ball.vx, t.ball.vy)
        return TeamInfo(self.team_received, mates, ball, (t.ball.age + age) if t.ball else float("inf"), t.captain)

    def send_state(self, state: RobotStateMsg, payload: dict[str, Any] | None = None) -> None:
        """Latest-value; ``payload``: ``dump(state)`` if the caller has it already."""
        self.link.send_latest(COACH, "state", "robot_state", payload if payload is not None else dump(state))

    def send_tree(self, structure: BehaviorStructure, reliable: bool = True) -> None:
        """The tree's structure in parts. Reliable at start and when it changed; an answer to
        the coach's request goes latest-value, one channel a part (the coach asks again until
        it has them all, and a coach that restarted no longer follows the robot's reliable
        stream)."""
        for part in structure.parts():
            payload = dump(part)
            if reliable:
                self.link.send_reliable(COACH, "behavior_tree", payload)
            else:
                self.link.send_latest(COACH, f"tree{part.part}", "behavior_tree", payload)
            self.tree_parts_sent += 1
        self.tree_requested = False

    def send_text(self, to: str | int, text: str) -> None:
        self.link.send_reliable(COACH, "text", dump(TextMsg(sender=self.number, to=to, text=text)))

    def tick(self) -> None:
        self.link.tick()

    def close(self) -> None:
        if self._transport is not None:
            self._transport.close()


def ball_msg(b: Any) -> BallMsg | None:
    """BallBelief -> BallMsg (None when the robot knows nothing)."""
    if b is None or b.source == "none":
        return None
    clip = lambda v, m: max(-m, min(m, float(v)))  # noqa: E731
    return BallMsg(
        x=clip(b.x, 49.0), y=clip(b.y, 49.0), z=clip(b.z, 19.0), vx=clip(b.vx, 49.0), vy=clip(b.vy, 49.0),
        confidence=min(1.0, max(0.0, b.confidence)), age=min(max(b.age, 0.0), 1e5),
    )


def behavior_structure(tree: TreeStructure) -> BehaviorStructure:
    """The framework's `TreeStructure` as the message model (names cut to 64 characters,
    descriptions and labels to 120)."""
    nodes = []
    for node in tree.nodes:
        flags = (STAGE_INTERRUPTIBLE if node.interruptible else 0) | (STAGE_SKIPPABLE if node.skippable else 0)
        m = BehaviorNodeMsg(n=node.name[:64] or "?", p=node.parent, k=node.kind, f=flags)
        update: dict[str, str] = {}
        if node.description != KIND_DESCRIPTIONS.get(node.kind, ""):
            update["d"] = node.description[:120]
        if node.label != m.label:
            update["o"] = node.label[:120]
        nodes.append(m.model_copy(update=update) if update else m)
    return BehaviorStructure(nodes=nodes)


class TreeReporter:
    """What the coach is told about a behaviour component's `BehaviorTree`.

    `attach(tree)` at each state message (cheap: the tree is walked only when it is another
    tree than before) returns True when the structure must be sent: a first tree, or one of
    another shape. `observe()` once a cycle after the decision reads the tree's newest
    `CycleRecord`; `take_activity()` gives what happened since the previous call (None without
    a tree) and starts afresh. Changes are kept in order of their first occurrence, at most
    `MAX_CHANGES` each; more set the ``x`` flag."""

    def __init__(self) -> None:
        self.tree: Any = None
        self.layout: TreeStructure | None = None
        self.structure: BehaviorStructure | None = None
        self._last: CycleRecord | None = None
        self._newest: CycleRecord | None = None
        self._cycles = 0
        self._gained: dict[int, None] = {}
        self._lost: dict[int, None] = {}
        self._overflow = False

    def attach(self, tree: Any) -> bool:
        """Follow ``tree`` (a BehaviorTree, or None). True if its structure is new."""
        if tree is self.tree:
            return False
        if tree is None:
            changed = self.structure is not None
            self.tree = self.layout = self.structure = None
            self._last = self._newest = None
            self._reset()
            return changed
        if not hasattr(tree, "last_record"):
            raise TypeError(f"behavior_tree() gave {type(tree).__name__}, not a BehaviorTree")
        layout = TreeStructure.of(tree.root)  # raises before anything changes here
        structure = behavior_structure(layout)
        changed = self.structure is None or structure.version != self.structure.version
        self.tree, self.layout, self.structure = tree, layout, structure
        self._last = self._newest = None
        self._reset()
        return changed

    def _reset(self) -> None:
        self._cycles = 0
        self._gained.clear()
        self._lost.clear()
        self._overflow = False

    def observe(self) -> None:
        """Take the tree's newest cycle, if there is one not yet seen."""
        tree = self.tree
        if tree is None:
            return
        record = tree.last_record
        if record is None or record is self._last:
            return
        self._last = self._newest = record
        self._cycles += 1
        if record.events:
            index = self.layout.index  # type: ignore[union-attr]
            for event in record.events:
                i = index(event.behavior)
                if i is None:
                    continue
                into = self._gained if event.kind == "gain" else self._lost
                if i not in into:
                    if len(into) < MAX_CHANGES:
                        into[i] = None
                    else:
                        self._overflow = True

    def take_activity(self) -> BehaviorActivityMsg | None:
        """The activity since the previous call (observing the newest cycle first)."""
        if self.tree is None or self.structure is None or self.layout is None:
            return None
        self.observe()
        record = self._newest if self._newest is not None else self.tree.last_record
        path = self.layout.indices(record.path)[:MAX_PATH] if record is not None else ()
        msg = BehaviorActivityMsg(v=self.structure.version, c=record.cycle if record is not None else 0, n=self._cycles,
                                  a=list(path), g=list(self._gained), l=list(self._lost), x=self._overflow)
        self._reset()
        return msg
