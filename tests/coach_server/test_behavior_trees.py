"""The coach's side of behaviour-tree introspection (paper 5.1.5, Figure 10): it puts each
robot's tree structure together from its parts (any order, repetitions, losses, a changed
version), keeps the activity of every state, asks for a structure it lacks, and serves both at
GET /api/robots/{n}/behavior (404 with the reason when there is none); the WebSocket snapshot
carries the activity only. Last, a robot and a coach over loopback UDP, the coach restarting."""

from __future__ import annotations

import asyncio
import random

import pytest
from fastapi.testclient import TestClient

from coach_server.server import TREE_ASK_AFTER_S, CoachServer, TreeAssembler
from dashboard.app import create_app
from dashboard.models import BehaviorTreeView, TeamSnapshot
from robot_agent.behavior.examples.attacker import figure10_course, make_attacker_strategy
from robot_agent.behavior.framework import BehaviorTree, PriorityArbitrator, SequenceArbitrator, Stage
from robot_agent.behavior.framework.introspection import TreeStructure
from robot_agent.behavior.framework.testing import DummyBehavior
from robot_agent.coach_link import TreeReporter, behavior_structure
from shared.config import TribotsConfig
from shared.messages import BehaviorStructure, RobotStateMsg, dump
from shared.transport import Message

FIGURE_10_D = """\
[*] AttackerStrategy (highest priority first)
 |-- [*] WingAttack (sequence)
 |   |-- [ ] DribbleAlongTouchLine
 |   |-- [-] TurnToMiddle {interruptible}
 |   `-- [+] Kick
 |-- [ ] ApproachBall
 `-- [ ] Patrol
[*] intention  [+] gained control  [-] lost control  [ ] uninvolved"""
NAMES = ["AttackerStrategy", "WingAttack", "DribbleAlongTouchLine", "TurnToMiddle", "Kick", "ApproachBall", "Patrol"]


def coach(team_size: int = 3) -> CoachServer:
    d = TribotsConfig().model_dump()
    d["game"]["team_size"] = team_size
    return CoachServer(TribotsConfig.model_validate(d), "blue", use_sim=False, dashboard=False)


def feed(c: CoachServer, peer: int, typ: str, payload: dict, reliable: bool = False) -> None:
    c.link.inbox.append(Message(peer, typ, payload, reliable, 0.0))


class AttackerRobot:
    """A robot's side without the rest of the robot: the Figure 9 tree, stepped through the
    situations of Figure 10, and what it would tell the coach."""

    def __init__(self, number: int) -> None:
        self.number = number
        self.tree = BehaviorTree(make_attacker_strategy(), debug=True)
        self.reporter = TreeReporter()
        self.reporter.attach(self.tree)
        self.course = [s for _, s in figure10_course()]

    def parts(self) -> list[dict]:
        assert self.reporter.structure is not None
        return [dump(p) for p in self.reporter.structure.parts()]

    def step(self, k: int) -> None:
        self.tree.step(self.course[k])
        self.reporter.observe()

    def state(self) -> dict:
        path = "/".join(self.tree.last_record.intentions) if self.tree.last_record else ""
        return dump(RobotStateMsg(number=self.number, time=1.0, x=-3.0, y=0.0, phi=0.0, pose_quality=0.9,
                                  behavior=path, tree=self.reporter.take_activity()))


def big_structure(seed: int) -> BehaviorStructure:
    rng = random.Random(seed)
    leaves = [DummyBehavior(f"Leaf{seed}_{i:02d}".ljust(30, "x")) for i in range(90)]
    groups = [SequenceArbitrator([Stage(x, interruptible=rng.random() < 0.5) for x in leaves[i:i + 9]], name=f"Seq{i:02d}")
              for i in range(0, 90, 9)]
    return behavior_structure(TreeStructure.of(PriorityArbitrator(groups, name="Root")))


# -- reassembly ------------------------------------------------------------------------------


def test_assembler_in_order_reversed_shuffled_repeated():
    structure = big_structure(1)
    parts = structure.parts()
    assert len(parts) >= 4
    for order in (parts, parts[::-1], random.Random(3).sample(parts + parts[:2], len(parts) + 2)):
        a = TreeAssembler()
        results = [a.add(p) for p in order]
        completed = [r for r in results if r is not None]
        assert completed == [structure]  # once, at the part that completed it
        assert a.get(structure.version) == structure and a.progress(structure.version) == (len(parts), len(parts))


def test_assembler_with_a_lost_part_waits_for_it():
    structure = big_structure(1)
    parts = structure.parts()
    a = TreeAssembler()
    for p in parts[:1] + parts[2:]:
        assert a.add(p) is None
    assert a.get(structure.version) is None
    assert a.progress(structure.version) == (len(parts) - 1, len(parts))
    assert a.add(parts[1]) == structure  # the lost part came again (e.g. the answer to a request)


def test_assembler_with_a_changed_version_midway():
    old, new = big_structure(1), big_structure(2)
    assert old.version != new.version
    a = TreeAssembler()
    po, pn = old.parts(), new.parts()
    # the robot changed its tree while the old parts were under way: both interleaved
    order = [po[0], pn[0], po[1], pn[1]] + pn[2:] + po[2:]
    done = [r.version for r in (a.add(p) for p in order) if r is not None]
    assert done == [new.version, old.version]
    assert a.get(new.version) == new and a.get(old.version) == old
    # only a few versions are kept
    for seed in range(3, 3 + TreeAssembler.KEEP):
        for p in big_structure(seed).parts():
            a.add(p)
    assert a.get(old.version) is None and len(a.complete) == TreeAssembler.KEEP


def test_assembler_drops_parts_that_do_not_make_their_version():
    structure = big_structure(1)
    parts = structure.parts()
    bad = parts[0].model_copy(update={"nodes": [parts[0].nodes[0], *parts[0].nodes[1:-1],
                                                parts[0].nodes[-1].model_copy(update={"n": "Changed"})]})
    a = TreeAssembler()
    assert [a.add(p) for p in [bad, *parts[1:]]] == [None] * len(parts)
    assert a.get(structure.version) is None and a.rejected == len(parts)
    assert a.add(parts[0]) is None  # a fresh start needs all parts again
    for p in parts[1:]:
        a.add(p)
    assert a.get(structure.version) == structure


# -- the coach's view ------------------------------------------------------------------------


def test_coach_keeps_structure_and_activity_and_serves_them():
    c = coach()
    robot = AttackerRobot(2)
    for p in robot.parts():
        feed(c, 2, "behavior_tree", p, reliable=True)
    for k in range(5):  # patrolling .. (c)
        robot.step(k)
    feed(c, 2, "robot_state", robot.state())
    c.exchange()
    first = c.behavior_tree(2)
    assert first.cycles == 5 and first.gained_names[:2] == ["AttackerStrategy", "Patrol"]
    robot.step(5)  # (d)
    feed(c, 2, "robot_state", robot.state())
    feed(c, 1, "robot_state", dump(RobotStateMsg(number=1, time=1.0, x=-8.0, y=0.0, phi=0.0, pose_quality=0.9)))
    c.exchange()
    view = c.behavior_tree(2)
    assert view.complete and [n.name for n in view.nodes] == NAMES
    assert [n.depth for n in view.nodes] == [0, 1, 2, 2, 2, 1, 1]
    assert view.nodes[3].interruptible and view.nodes[3].label == "interruptible"
    assert view.nodes[0].description == "highest priority first"
    assert view.intentions == ["AttackerStrategy", "WingAttack", "Kick"]
    assert (view.gained_names, view.lost_names, view.cycles) == (["Kick"], ["TurnToMiddle"], 1)
    assert view.text == FIGURE_10_D  # as the robot's own render_tree shows situation (d)
    # the snapshot carries the activity, as indices, and no structure
    robots = {r.number: r for r in c.snapshot().robots}
    assert robots[1].tree is None
    t = robots[2].tree
    assert t is not None and t.known and t.version == view.version and t.active == [0, 1, 4]
    # reasons for no tree
    with pytest.raises(LookupError, match="not in team blue"):
        c.behavior_tree(7)
    with pytest.raises(LookupError, match="not been heard"):
        c.behavior_tree(3)
    with pytest.raises(LookupError, match="no behaviour tree"):
        c.behavior_tree(1)


def test_coach_asks_for_a_missing_structure_until_it_has_it():
    c = coach()
    robot = AttackerRobot(2)
    robot.step(0)
    feed(c, 2, "robot_state", robot.state())  # the parts were lost (or the coach restarted)
    c.exchange()
    view = c.behavior_tree(2)
    assert not view.complete and view.nodes == [] and view.parts_total == 0 and view.intentions == []
    assert c.robots[2].tree_requests == 0  # not at once: the parts may be on their way
    c.clock.t0 -= TREE_ASK_AFTER_S + 0.1
    feed(c, 2, "robot_state", robot.state())
    c.exchange()
    assert c.robots[2].tree_requests == 1
    typ, payload = c.link.peers[2].latest_out["tree_request"]
    assert typ == "behavior_tree_request" and payload == {}
    c.exchange()
    assert c.robots[2].tree_requests == 1  # not every exchange
    for p in robot.parts():
        feed(c, 2, "behavior_tree", p)
    c.clock.t0 -= 5.0
    feed(c, 2, "robot_state", robot.state())
    c.exchange()
    assert c.robots[2].tree_requests == 1 and c.behavior_tree(2).complete


def test_rest_endpoint_and_websocket():
    c = coach()
    robot = AttackerRobot(2)
    for p in robot.parts():
        feed(c, 2, "behavior_tree", p)
    for k in range(4):
        robot.step(k)
    feed(c, 2, "robot_state", robot.state())
    feed(c, 1, "robot_state", dump(RobotStateMsg(number=1, time=1.0, x=-8.0, y=0.0, phi=0.0, pose_quality=0.9)))
    c.exchange()
    with TestClient(create_app(c)) as client:
        r = client.get("/api/robots/2/behavior")
        assert r.status_code == 200
        view = BehaviorTreeView.model_validate(r.json())
        assert view.complete and view.intentions == ["AttackerStrategy", "WingAttack", "DribbleAlongTouchLine"]
        assert view.text.endswith("[*] intention  [+] gained control  [-] lost control  [ ] uninvolved")
        for n, reason in ((1, "no behaviour tree"), (3, "not been heard"), (9, "not in team")):
            r = client.get(f"/api/robots/{n}/behavior")
            assert r.status_code == 404 and reason in r.json()["detail"], (n, r.json())
        assert client.get("/api/robots/two/behavior").status_code == 422
        assert "/api/robots/{number}/behavior" in client.get("/openapi.json").json()["paths"]
        with client.websocket_connect("/ws") as ws:
            frame = ws.receive_json()
        snap = TeamSnapshot.model_validate(frame)
        r2 = next(r for r in snap.robots if r.number == 2)
        assert r2.tree is not None and r2.tree.active == [0, 1, 2] and r2.tree.version == view.version
        raw = next(r for r in frame["robots"] if r["number"] == 2)["tree"]
        assert set(raw) == {"version", "known", "cycle", "cycles", "active", "gained", "lost", "truncated"}
        assert next(r for r in frame["robots"] if r["number"] == 1)["tree"] is None


def test_endpoint_without_a_source_that_has_trees():
    class Plain:
        def snapshot(self):
            return coach().snapshot()

    with TestClient(create_app(Plain())) as client:
        r = client.get("/api/robots/1/behavior")
        assert r.status_code == 404 and "no behaviour trees" in r.json()["detail"]


# -- over loopback UDP, with a coach that restarts ----------------------------------------------


async def test_structure_reaches_the_coach_and_a_restarted_one():
    """A robot agent and a coach on loopback: the structure goes reliably at start. The coach
    restarts on the same port: it no longer follows the robot's reliable stream, so it asks, and
    the robot's latest-value answer gives it the structure again."""
    from robot_agent.loop import RobotAgent
    from shared.transport import open_endpoint

    d = TribotsConfig().model_dump()
    d["game"]["team_size"] = 2
    cfg = TribotsConfig.model_validate(d)

    class Component:
        def __init__(self) -> None:
            self.robot = AttackerRobot(2)
            self.k = 0

        def decide(self, belief, context):
            self.robot.tree.step(self.robot.course[min(self.k // 3, 6)])
            self.k += 1
            from robot_agent.interfaces import STOP

            return STOP

        def intention_path(self):
            r = self.robot.tree.last_record
            return list(r.intentions) if r else []

        def behavior_tree(self):
            return self.robot.tree

    async def start_coach(port: int) -> tuple[CoachServer, object, int]:
        c = CoachServer(cfg, "blue", use_sim=False, dashboard=False)
        transport, addr = await open_endpoint(c.link, "127.0.0.1", port)
        return c, transport, addr[1]

    agent = RobotAgent(cfg, "blue", 2)
    agent.behavior = Component()  # type: ignore[assignment]
    c, transport, port = await start_coach(0)
    agent.coach.link.peers[0].addr = ("127.0.0.1", port)
    robot_transport, _ = await open_endpoint(agent.coach.link, "127.0.0.1", 0)

    async def play(coach_: CoachServer, seconds: float) -> None:
        """The robot's states and the coach's exchanges, without the robot's cycle (no sim):
        the tree is stepped as the behaviour would, the state sent at 6 Hz."""
        for _ in range(int(seconds * 10)):
            agent._take_coach_messages()
            agent.behavior.decide(None, agent.context)  # type: ignore[arg-type]
            agent.tree_reporter.observe()
            agent._send_state(0.0, agent.world_model.belief(0.0))
            agent.coach.tick()
            await asyncio.sleep(0.05)
            coach_.exchange()
            coach_.link.tick()
            await asyncio.sleep(0.05)

    try:
        await play(c, 0.5)
        view = c.behavior_tree(2)
        assert view.complete and [n.name for n in view.nodes] == NAMES
        assert c.robots[2].tree_requests == 0  # the reliable parts at start were enough
        transport.close()  # the coach restarts (same port, new boot, nothing remembered)
        await asyncio.sleep(0.05)
        c, transport, _ = await start_coach(port)
        c.clock.t0 -= 10.0  # its clock runs; the robot is heard at once
        await play(c, 0.3)
        assert not c.behavior_tree(2).complete
        c.clock.t0 -= TREE_ASK_AFTER_S + 0.1
        await play(c, 1.0)
        view = c.behavior_tree(2)
        assert c.robots[2].tree_requests >= 1
        assert view.complete and [n.name for n in view.nodes] == NAMES
        assert view.intentions[0] == "AttackerStrategy"
    finally:
        transport.close()
        robot_transport.close()
