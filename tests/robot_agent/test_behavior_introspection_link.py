"""Behaviour-tree introspection on the robot's side of the coach link (paper 5.1.5, Figure 10):
the tree's structure as messages (cut into parts that each fit a datagram, put together again in
any order), the activity of each state message (active path, gained and lost options since the
previous one), and the control loop sending both, driven by a small behaviour component that
runs the Figure 9 attacker through the situations of Figure 10."""

from __future__ import annotations

import random

import pytest

from robot_agent import components
from robot_agent.behavior.examples.attacker import AttackerSituation, figure10_course, make_attacker_strategy
from robot_agent.behavior.framework import (
    LEGEND,
    BehaviorTree,
    FinishPlanArbitrator,
    PriorityArbitrator,
    RandomArbitrator,
    SequenceArbitrator,
    Stage,
    render_tree,
)
from robot_agent.behavior.framework.introspection import TreeStructure
from robot_agent.behavior.framework.testing import DummyBehavior
from robot_agent.coach_link import TreeReporter, behavior_structure
from robot_agent.interfaces import STOP, BehaviorComponent, DriveCommand, GameContext, WorldBelief
from robot_agent.loop import STATE_PAYLOAD_BUDGET, RobotAgent, fit_state
from shared.config import TribotsConfig
from shared.messages import (
    MAX_CHANGES,
    TREE_LEGEND,
    BallMsg,
    BehaviorActivityMsg,
    BehaviorStructure,
    BehaviorTreeMsg,
    BehaviorTreeRequestMsg,
    LoopStatsMsg,
    RobotStateMsg,
    dump,
    parse,
)
from shared.simlink import CameraTruth, SensorFrame
from shared.transport import LinkEndpoint, Message
from shared.wire import MAX_DATAGRAM, decode, key_bytes
from tribots.cli import main as cli_main

ROOT, WING = "AttackerStrategy", "WingAttack"
NAMES = [ROOT, WING, "DribbleAlongTouchLine", "TurnToMiddle", "Kick", "ApproachBall", "Patrol"]


class Figure10Behavior(BehaviorComponent):
    """A behaviour component running the Figure 9 attacker: each decision steps the tree with
    the next situation of Figure 10 (``per_situation`` cycles each, then the last one)."""

    def __init__(self, team: str = "blue", number: int = 2, per_situation: int = 5) -> None:
        self.tree = BehaviorTree(make_attacker_strategy(), debug=True)
        self.course = [s for _, s in figure10_course()]
        self.per_situation = per_situation
        self.decisions = 0

    def decide(self, belief: WorldBelief, context: GameContext) -> DriveCommand:
        k = min(self.decisions // self.per_situation, len(self.course) - 1)
        self.decisions += 1
        command = self.tree.step(self.course[k])
        return command if command is not None else STOP

    def intention_path(self) -> list[str]:
        record = self.tree.last_record
        return list(record.intentions) if record is not None else []

    def behavior_tree(self) -> BehaviorTree:
        return self.tree


def big_tree(nodes_wanted: int = 100, seed: int = 1) -> PriorityArbitrator:
    """A tree of about ``nodes_wanted`` behaviours with 30-character names, of every kind."""
    rng = random.Random(seed)
    count = [0]

    def name() -> str:
        count[0] += 1
        return f"Behaviour{count[0]:03d}".ljust(30, "x")

    def subtree(depth: int):
        if depth == 0 or count[0] > nodes_wanted - 4:
            return DummyBehavior(name())
        options = [subtree(depth - 1) for _ in range(3)]
        kind = rng.randrange(4)
        if kind == 0:
            return PriorityArbitrator(options, name=name())
        if kind == 1:
            return FinishPlanArbitrator(options, name=name())
        if kind == 2:
            return RandomArbitrator(options, weights=[1.0, 2.0, 1.0], name=name())
        return SequenceArbitrator([Stage(options[0], interruptible=True), Stage(options[1], skippable=True),
                                   options[2]], name=name())

    return PriorityArbitrator([subtree(3) for _ in range(4)], name=name())


# -- the structure ---------------------------------------------------------------------------


def test_structure_of_figure_9():
    structure = behavior_structure(TreeStructure.of(make_attacker_strategy()))
    assert [n.n for n in structure.nodes] == NAMES
    assert [n.p for n in structure.nodes] == [-1, 0, 1, 1, 1, 0, 0]
    assert [n.k for n in structure.nodes] == ["priority", "sequence", "leaf", "leaf", "leaf", "leaf", "leaf"]
    assert [n.interruptible for n in structure.nodes] == [False, False, False, True, False, False, False]
    assert structure.depths() == [0, 1, 2, 2, 2, 1, 1]
    # the same shape gives the same version; another shape (TurnToMiddle not interruptible) another
    again = behavior_structure(TreeStructure.of(make_attacker_strategy()))
    other = behavior_structure(TreeStructure.of(make_attacker_strategy(turn_interruptible=False)))
    assert again.version == structure.version != other.version
    assert len(structure.version) == 12


def test_structure_indices_follow_the_tree_object():
    strategy = make_attacker_strategy()
    layout = TreeStructure.of(strategy)
    wing = strategy.options[0]
    assert layout.index(strategy) == 0 and layout.index(wing) == 1 and layout.index(wing.options[2]) == 4
    assert layout.index(make_attacker_strategy()) is None  # another tree of the same shape
    assert layout.indices([strategy, wing, DummyBehavior("stranger")]) == (0, 1)


def test_labels_and_descriptions_travel_when_not_the_usual_ones():
    class Odd(DummyBehavior):
        def describe(self) -> str:
            return "learned (NFQ)"

    random_choice = RandomArbitrator([DummyBehavior("a"), Odd("b")], weights=[1.0, 3.0], name="Pick")
    seq = SequenceArbitrator([Stage(DummyBehavior("c"), interruptible=True, skippable=True), random_choice], name="Seq")
    structure = behavior_structure(TreeStructure.of(seq))
    wire = {n.n: dump(n) for n in structure.nodes}
    assert wire["c"] == {"n": "c", "p": 0, "f": 3}  # the flags alone give the label
    assert wire["a"] == {"n": "a", "p": 2, "o": "p=0.25"}
    assert wire["b"] == {"n": "b", "p": 2, "d": "learned (NFQ)", "o": "p=0.75"}
    assert wire["Pick"] == {"n": "Pick", "p": 0, "k": "random"}
    assert structure.render() == render_tree(seq)


def test_round_trip_through_the_message_parser():
    structure = behavior_structure(TreeStructure.of(big_tree()))
    parts = structure.parts()
    parsed = [parse("behavior_tree", dump(p)) for p in parts]
    assert all(isinstance(p, BehaviorTreeMsg) for p in parsed)
    again = BehaviorStructure.from_parts(parsed)  # type: ignore[arg-type]
    assert again == structure and again.version == structure.version
    activity = BehaviorActivityMsg(v=structure.version, c=17, n=5, a=[0, 1, 3], g=[3], l=[2], x=False)
    state = RobotStateMsg(number=2, time=1.0, x=0.0, y=0.0, phi=0.0, pose_quality=1.0, tree=activity)
    assert parse("robot_state", dump(state)) == state
    # an old robot's state (no tree) still parses, and states without a tree carry no key
    plain = dump(RobotStateMsg(number=2, time=1.0, x=0.0, y=0.0, phi=0.0, pose_quality=1.0))
    assert "tree" not in plain and parse("robot_state", plain).tree is None  # type: ignore[attr-defined]
    assert parse("behavior_tree_request", {"have": structure.version}) == BehaviorTreeRequestMsg(have=structure.version)


@pytest.mark.parametrize("bad", [
    {"v": "0" * 12, "part": 2, "parts": 2, "start": 0, "total": 1, "nodes": [{"n": "a", "p": -1}]},  # part >= parts
    {"v": "0" * 12, "part": 0, "parts": 1, "start": 3, "total": 3, "nodes": [{"n": "a", "p": -1}]},  # beyond total
    {"v": "xyz", "part": 0, "parts": 1, "start": 0, "total": 1, "nodes": [{"n": "a", "p": -1}]},
    {"v": "0" * 12, "part": 0, "parts": 1, "start": 0, "total": 1, "nodes": [{"n": "a", "p": -1, "k": "<b>"}]},
])
def test_malformed_parts_are_refused(bad):
    with pytest.raises(ValueError):
        parse("behavior_tree", bad)


def test_a_structure_must_be_a_tree():
    with pytest.raises(ValueError, match="root"):
        BehaviorStructure.model_validate({"nodes": [{"n": "a", "p": 0}]})
    with pytest.raises(ValueError, match="before"):
        BehaviorStructure.model_validate({"nodes": [{"n": "a", "p": -1}, {"n": "b", "p": 1}]})


def test_a_hundred_nodes_go_in_parts_that_each_fit_a_datagram():
    structure = behavior_structure(TreeStructure.of(big_tree(100)))
    assert 95 <= len(structure.nodes) <= 110 and max(len(n.n) for n in structure.nodes) == 30
    # through a real link endpoint (reliable, with its envelope), onto a recording socket
    sent: list[bytes] = []

    class Socket:
        def sendto(self, data: bytes, addr: object) -> None:
            sent.append(data)

        def is_closing(self) -> bool:
            return False

    key = key_bytes("k")
    link = LinkEndpoint(key, 2, lambda: 0.0)
    link.transport = Socket()  # type: ignore[assignment]
    link.add_peer(0, ("127.0.0.1", 9))
    for part in structure.parts():
        link.send_reliable(0, "behavior_tree", dump(part))
    assert 4 <= len(sent) <= 8
    assert all(len(d) <= MAX_DATAGRAM for d in sent), [len(d) for d in sent]
    parts = [parse(typ, payload) for d in sent for _, typ, payload in decode(d, key).payload["r"]]
    assert BehaviorStructure.from_parts(parts) == structure  # type: ignore[arg-type]


def test_reassembly_in_any_order_with_repetitions_and_losses():
    structure = behavior_structure(TreeStructure.of(big_tree(100)))
    parts = structure.parts()
    rng = random.Random(4)
    for _ in range(5):
        shuffled = parts + rng.sample(parts, 3)  # some twice
        rng.shuffle(shuffled)
        assert BehaviorStructure.from_parts(shuffled) == structure
    with pytest.raises(ValueError, match="missing"):
        BehaviorStructure.from_parts(parts[:2] + parts[3:])
    # parts of another version (the tree changed) do not mix with these
    other = behavior_structure(TreeStructure.of(big_tree(100, seed=2))).parts()
    assert other[0].v != parts[0].v
    with pytest.raises(ValueError, match="different"):
        BehaviorStructure.from_parts(parts[:-1] + other[-1:])
    # a part whose nodes were changed does not give the version it carries
    forged = parts[1].model_copy(update={"nodes": [parts[1].nodes[0].model_copy(update={"n": "Other"}), *parts[1].nodes[1:]]})
    with pytest.raises(ValueError, match="version"):
        BehaviorStructure.from_parts([parts[0], forged, *parts[2:]])


def test_the_shared_rendering_is_the_frameworks():
    """The coach renders from the structure and the node indices what `render_tree` renders
    from the live tree: the same text in every situation of Figure 10."""
    tree = BehaviorTree(make_attacker_strategy(), debug=True)
    layout = TreeStructure.of(tree.root)
    structure = behavior_structure(layout)
    assert structure.render() == render_tree(tree.root)
    assert TREE_LEGEND == LEGEND
    for _, situation in figure10_course():
        tree.step(situation)
        record = tree.last_record
        assert record is not None
        gained = layout.indices(e.behavior for e in record.events if e.kind == "gain")
        lost = layout.indices(e.behavior for e in record.events if e.kind == "lose")
        assert structure.render(layout.indices(record.path), gained, lost, legend=True) == tree.render()
    big = big_tree(100)
    assert behavior_structure(TreeStructure.of(big)).render() == render_tree(big)


# -- the activity ----------------------------------------------------------------------------


def test_reporter_collects_the_changes_between_two_state_messages():
    component = Figure10Behavior(per_situation=1)
    reporter = TreeReporter()
    assert reporter.take_activity() is None  # no tree yet
    assert reporter.attach(component.behavior_tree()) is True
    assert reporter.attach(component.behavior_tree()) is False  # the same tree: nothing to send
    version = reporter.structure.version  # type: ignore[union-attr]
    first = reporter.take_activity()
    assert first == BehaviorActivityMsg(v=version, c=0, n=0)  # not yet run
    component.decide(None, None)  # type: ignore[arg-type]  patrolling
    reporter.observe()
    a = reporter.take_activity()
    assert a is not None and (a.c, a.n, a.a, a.g, a.l) == (1, 1, [0, 6], [0, 6], [])
    for _ in range(5):  # (a) to (d): ApproachBall, WingAttack/Dribble (twice), TurnToMiddle, Kick
        component.decide(None, None)  # type: ignore[arg-type]
        reporter.observe()
        reporter.observe()  # a second look at the same cycle changes nothing
    a = reporter.take_activity()
    assert a is not None
    assert [NAMES[i] for i in a.a] == [ROOT, WING, "Kick"]
    assert [NAMES[i] for i in a.g] == ["ApproachBall", WING, "DribbleAlongTouchLine", "TurnToMiddle", "Kick"]
    assert [NAMES[i] for i in a.l] == ["Patrol", "ApproachBall", "DribbleAlongTouchLine", "TurnToMiddle"]
    assert (a.c, a.n, a.x) == (6, 5, False)
    # nothing happened since: the same path, no changes
    a = reporter.take_activity()
    assert a is not None and (a.n, a.g, a.l) == (0, [], []) and [NAMES[i] for i in a.a] == [ROOT, WING, "Kick"]
    component.decide(None, None)  # type: ignore[arg-type]  (e): kicked, patrol again
    a = reporter.take_activity()  # observes the newest cycle itself
    assert a is not None and [NAMES[i] for i in a.l] == ["Kick", WING] and [NAMES[i] for i in a.g] == ["Patrol"]


def test_reporter_bounds_the_changes():
    leaves = [DummyBehavior(f"leaf{i}", invocable=True, committed=False) for i in range(60)]
    tree = BehaviorTree(RandomArbitrator(leaves, rng=random.Random(1), name="R"))
    reporter = TreeReporter()
    reporter.attach(tree)
    for _ in range(200):  # every cycle another leaf (commitment false: drawn anew)
        tree.step(None)
        reporter.observe()
    a = reporter.take_activity()
    assert a is not None and len(a.g) == MAX_CHANGES and len(a.l) == MAX_CHANGES and a.x


def test_a_new_tree_of_the_same_shape_is_not_sent_again():
    reporter = TreeReporter()
    assert reporter.attach(BehaviorTree(make_attacker_strategy())) is True
    assert reporter.attach(BehaviorTree(make_attacker_strategy())) is False  # same version
    assert reporter.attach(BehaviorTree(make_attacker_strategy(turn_interruptible=False))) is True
    assert reporter.attach(None) is True and reporter.take_activity() is None


# -- the control loop ------------------------------------------------------------------------


def frame(step):
    t = step / 30.0
    return SensorFrame(step, t, t, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                       CameraTruth(t, (-1.5, 0.0, 0.0), (1.0, 0.0, 0.11), ((-8.5, 0.0, 0.0),)))


def make_agent(behavior: BehaviorComponent | None = None, cfg: TribotsConfig | None = None) -> RobotAgent:
    agent = RobotAgent(cfg or TribotsConfig(), "blue", 2)
    if behavior is not None:
        agent.behavior = behavior
    sent: list[tuple[bytes, object]] = []

    class Recorder:
        def sendto(self, data: bytes, addr: object) -> None:
            sent.append((data, addr))

        def is_closing(self) -> bool:
            return False

    agent.drivers.endpoint.transport = Recorder()  # type: ignore[assignment]
    agent.coach.link.transport = Recorder()  # type: ignore[assignment]
    agent.coach.link.peers[0].addr = ("127.0.0.1", 9)
    agent.sent = sent  # type: ignore[attr-defined]
    return agent


def uplink(agent: RobotAgent) -> list[tuple[str, str, dict]]:
    """(delivery, type, payload) of everything the robot sent to the coach, in order; reliable
    messages once (the first transmission)."""
    key = key_bytes(agent.cfg.team("blue").key)
    out, seen = [], set()
    for data, addr in agent.sent:  # type: ignore[attr-defined]
        if addr != ("127.0.0.1", 9):
            continue
        env = decode(data, key).payload
        for rid, typ, payload in env["r"]:
            if rid not in seen:
                seen.add(rid)
                out.append(("reliable", typ, payload))
        for channel, _, typ, payload in env["l"]:
            out.append((f"latest:{channel}", typ, payload))
    return out


_NOW = [0.0]


@pytest.fixture(autouse=True)
def still_wall_clock(monkeypatch):
    """The robots' wall clock moves only as `run_cycles` says: a slow or busy machine cannot
    stretch a second (and change how many states it holds)."""
    import shared.clock

    _NOW[0] = shared.clock.time.monotonic()
    monkeypatch.setattr(shared.clock.time, "monotonic", lambda: _NOW[0])


def run_cycles(agent: RobotAgent, first: int, count: int) -> None:
    for k in range(first, first + count):
        _NOW[0] += 1 / 30  # real time passes: 30 cycles a second
        agent.cycle(frame(k))


def test_loop_sends_the_structure_at_start_and_the_activity_with_every_state():
    agent = make_agent(Figure10Behavior(per_situation=5))
    agent._send_state(0.0, agent.world_model.belief(0.0))  # as run() does at start
    run_cycles(agent, 1, 60)  # two seconds: the whole course of Figure 10
    messages = uplink(agent)
    trees = [p for d, t, p in messages if t == "behavior_tree"]
    states = [parse(t, p) for d, t, p in messages if t == "robot_state"]
    assert messages[0][:2] == ("reliable", "behavior_tree")  # before the first state
    assert len(trees) == 1
    structure = BehaviorStructure.from_parts([parse("behavior_tree", p) for p in trees])  # type: ignore[list-item]
    assert [n.n for n in structure.nodes] == NAMES
    assert 12 <= len(states) <= 14  # 6 a second
    activities = [s.tree for s in states]  # type: ignore[attr-defined]
    assert all(a is not None and a.v == structure.version for a in activities)
    rest = agent.tree_reporter.take_activity()  # the cycles after the last state sent
    assert rest is not None and sum(a.n for a in activities) + rest.n == 60  # every cycle counted once
    # every change of control of the course arrives, in the state after the cycle it happened in
    gained = [structure.nodes[i].n for a in activities for i in a.g]
    lost = [structure.nodes[i].n for a in activities for i in a.l]
    assert gained == [ROOT, "Patrol", "ApproachBall", WING, "DribbleAlongTouchLine", "TurnToMiddle", "Kick", "Patrol"]
    assert lost == ["Patrol", "ApproachBall", "DribbleAlongTouchLine", "TurnToMiddle", "Kick", WING]
    # the intention path string is still there, and agrees with the indices
    last = states[-1]
    assert last.behavior == "AttackerStrategy/Patrol"  # type: ignore[attr-defined]
    assert [structure.nodes[i].n for i in last.tree.a] == [ROOT, "Patrol"]  # type: ignore[attr-defined]


def test_loop_answers_the_coachs_request_latest_value():
    agent = make_agent(Figure10Behavior())
    agent._send_state(0.0, agent.world_model.belief(0.0))
    run_cycles(agent, 1, 10)
    before = len([m for m in uplink(agent) if m[1] == "behavior_tree"])
    agent.coach.link.inbox.append(Message(0, "behavior_tree_request", dump(BehaviorTreeRequestMsg()), False, 0.0))
    run_cycles(agent, 11, 10)
    answers = [m for m in uplink(agent) if m[1] == "behavior_tree"][before:]
    assert [d for d, _, _ in answers] == ["latest:tree0"]
    assert not agent.coach.tree_requested
    run_cycles(agent, 21, 10)
    assert len([m for m in uplink(agent) if m[1] == "behavior_tree"]) == before + 1  # once per request


def test_a_robot_without_a_tree_sends_none():
    cfg = TribotsConfig()
    cfg.robot.behavior = "simple_play"  # the spine's play: not built on the framework
    agent = make_agent(cfg=cfg)
    assert agent.behavior.behavior_tree() is None
    agent._send_state(0.0, agent.world_model.belief(0.0))
    run_cycles(agent, 1, 10)
    agent.coach.link.inbox.append(Message(0, "behavior_tree_request", {}, False, 0.0))
    run_cycles(agent, 11, 10)
    messages = uplink(agent)
    assert not [m for m in messages if m[1] == "behavior_tree"]
    states = [p for _, t, p in messages if t == "robot_state"]
    assert states and all("tree" not in p for p in states)
    assert not agent.coach.tree_requested


class Broken(Figure10Behavior):
    def behavior_tree(self):
        raise RuntimeError("no tree today")


class NotATree(Figure10Behavior):
    def behavior_tree(self):
        return self.tree.root  # the root behaviour, not the BehaviorTree


@pytest.mark.parametrize("component", [Broken, NotATree])
def test_a_failing_tree_costs_the_introspection_not_the_state(component):
    agent = make_agent(component())
    run_cycles(agent, 1, 10)
    states = [p for _, t, p in uplink(agent) if t == "robot_state"]
    assert states and all("tree" not in p for p in states)
    assert agent.cycle_errors == 0 and agent._tree_errors >= 1


def test_a_full_state_still_fits_a_datagram():
    """A long intention path, a full sample of white points, link figures and a busy tree: the
    white points give way first, then the tree's lists of changes."""
    activity = BehaviorActivityMsg(v="0123456789ab", c=10**8, n=99, a=list(range(100, 116)),
                                   g=list(range(200, 200 + MAX_CHANGES)), l=list(range(300, 300 + MAX_CHANGES)))
    msg = RobotStateMsg(
        number=5, time=12345.678901, x=-7.123456789, y=5.98765432, phi=-3.1234567, vx=1.23456789, vy=-2.3456789,
        omega=4.5678901, pose_quality=0.87654321, ball=BallMsg(x=-5.4321, y=3.2101, z=0.11, vx=-3.21, vy=2.34, confidence=0.8765, age=0.123),
        ball_seen=True, role="defender_right", behavior="/".join(["SomeLongBehaviourName"] * 7)[:160],
        stats=LoopStatsMsg(cycles=10**7, deadline_misses=12345, compute_ms_p50=12.345, compute_ms_p99=33.333,
                           up_sent=10**7, up_dropped=10**5, up_retransmitted=10**5, down_delivered=10**7, down_rejected=10**3),
        line_points=[(-8.75, -5.25)] * 40, tree=activity)
    fitted, payload = fit_state(msg)
    from shared.wire import payload_size

    assert payload_size(payload) <= STATE_PAYLOAD_BUDGET
    assert fitted.tree is not None and fitted.tree.a == activity.a  # the path is kept
    small = msg.model_copy(update={"line_points": [], "tree": BehaviorActivityMsg(v="0123456789ab", c=1, a=[0, 1])})
    assert fit_state(small)[0] == small  # what fits is left alone


# -- tribots behaviors --tree --behavior NAME --------------------------------------------------


def test_cli_renders_a_registered_components_tree(capsys, monkeypatch):
    monkeypatch.setitem(components.REGISTRY["behavior"], "figure10_test", f"{__name__}:Figure10Behavior")
    assert cli_main(["behaviors", "--tree", "--behavior", "figure10_test"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("[ ] AttackerStrategy (highest priority first)") and "TurnToMiddle {interruptible}" in out
    assert out.rstrip().endswith(LEGEND)
    assert cli_main(["behaviors", "--tree", "--behavior", "simple_play"]) == 1
    assert "has no behaviour tree" in capsys.readouterr().err
    assert cli_main(["behaviors", "--tree", "--behavior", "no_such_thing"]) == 2
    err = capsys.readouterr().err
    assert "no behaviour component named 'no_such_thing'" in err and "simple_play" in err


def test_figure10_behavior_plays_the_course():
    component = Figure10Behavior(per_situation=1)
    commands = [component.decide(None, None) for _ in figure10_course()]  # type: ignore[arg-type]
    assert [c.kick for c in commands].count("flat") == 1
    assert component.intention_path() == [ROOT, "Patrol"]
    assert isinstance(component.course[0], AttackerSituation)
