"""Arbitrators as options of arbitrators: the generic conditions hold at every level, the active
path is consistent, and interruption passes down the tree."""

import random

import pytest

from robot_agent.behavior.framework import (
    Arbitrator,
    BehaviorTree,
    FinishPlanArbitrator,
    PriorityArbitrator,
    RandomArbitrator,
    SequenceArbitrator,
    Stage,
    walk,
)
from robot_agent.behavior.framework.testing import DummyBehavior


def build_tree(rng):
    """Every kind of arbitrator, nested three deep, with stages of every kind."""
    names = iter(f"L{i}" for i in range(100))

    def leaf():
        return DummyBehavior(next(names))

    inner_sequence = SequenceArbitrator(
        [Stage(leaf(), interruptible=True), Stage(leaf(), skippable=True), Stage(leaf())],
        name="InnerSeq")
    random_choice = RandomArbitrator([leaf(), inner_sequence, leaf()], weights=[1, 2, 3],
                                     rng=random.Random(rng.random()), name="Rand")
    finish = FinishPlanArbitrator([leaf(), random_choice], name="Finish")
    sequence = SequenceArbitrator(
        [Stage(finish, interruptible=True), Stage(leaf(), skippable=True),
         Stage(PriorityArbitrator([leaf(), leaf()], name="InnerPrio"))], name="Seq")
    return PriorityArbitrator([leaf(), sequence, leaf()], name="Root")


def expected_invocation(node):
    """eqs. (5) and (10) (with skippable stages), from the options' own invocation."""
    if isinstance(node, SequenceArbitrator):
        for stage in node.stages:
            if stage.option.invocation(None):
                return True
            if not stage.skippable:
                return False
        return False
    return any(o.invocation(None) for o in node.options)


def expected_commitment(node, previous):
    """eqs. (6) and (11), given the previous intention."""
    if previous is None:
        return expected_invocation(node)
    if isinstance(node, SequenceArbitrator):
        k = node.options.index(previous)
        if previous.commitment(None):
            return True
        for stage in node.stages[k + 1:]:
            if stage.option.invocation(None):
                return True
            if not stage.skippable:
                return False
        return False
    return any(o.invocation(None) for o in node.options) or previous.commitment(None)


@pytest.mark.parametrize("seed", range(6))
def test_generic_conditions_hold_at_every_level(seed):
    rng = random.Random(seed)
    root = build_tree(rng)
    arbitrators = [b for b in walk(root) if isinstance(b, Arbitrator)]
    leaves = [b for b in walk(root) if isinstance(b, DummyBehavior)]
    tree = BehaviorTree(root, debug=True)  # debug: contracts checked at every call
    p_true = rng.uniform(0.2, 0.8)
    for cycle in range(300):
        for leaf in leaves:
            if rng.random() < 0.3:  # conditions change now and then, as in a game
                leaf.set(rng.random() < p_true, rng.random() < p_true)
        previous = {id(a): a.intention for a in arbitrators}
        command = tree.step(None)
        path = tree.last_record.path
        changed = {id(e.behavior) for e in tree.last_record.events}
        for node in arbitrators:
            # i_{t-1}: the intention of the last cycle, unless control changed hands in this one
            before = None if id(node) in changed else previous[id(node)]
            assert node.previous_intention is before, (cycle, node.name)
            assert node.invocation(None) == expected_invocation(node)
            assert node.commitment(None) == expected_commitment(node, before)
            on_path = any(node is b for b in path)
            # only the arbitrators on the active path are in control and have an intention
            assert node.active == on_path, (cycle, node.name)
            assert (node.intention is not None) == on_path, (cycle, node.name)
        if path:
            assert command == path[-1].name and isinstance(path[-1], DummyBehavior)
            for parent, child in zip(path, path[1:]):
                assert parent.intention is child
        else:
            assert command is None and not root.invocation(None)


def test_interruption_passes_down_inner_first():
    log = []
    stop = DummyBehavior("Stop", log=log)
    dribble, kick = DummyBehavior("Dribble", log=log), DummyBehavior("Kick", log=log)
    wing = SequenceArbitrator([dribble, kick], name="Wing")
    tree = BehaviorTree(PriorityArbitrator([stop, wing], name="Root"), debug=True)
    dribble.set(True, True)
    tree.step(None)
    dribble.set(False, False)
    kick.set(True, True)
    tree.step(None)
    assert wing.intention is kick
    stop.set(True, True)
    tree.step(None)
    assert [str(e) for e in tree.last_record.events] == ["-Kick", "-Wing", "+Stop"]
    assert wing.intention is None and not wing.active
    stop.set(False, False)
    dribble.set(True, True)
    tree.step(None)  # the sequence starts afresh from its first stage
    assert [str(e) for e in tree.last_record.events] == ["-Stop", "+Wing", "+Dribble"]


def test_sequence_as_a_stage_of_a_sequence():
    a, b, c = (DummyBehavior(n) for n in "ABC")
    inner = SequenceArbitrator([a, b], name="Inner")
    outer = SequenceArbitrator([inner, c], name="Outer")
    tree = BehaviorTree(outer, debug=True)
    a.set(True, True)
    assert tree.step(None) == "A"
    a.set(False, False)
    b.set(True, True)
    c.set(True, True)  # Inner goes on (B) although C could start: Inner is committed
    assert tree.step(None) == "B"
    b.set(False, False)  # Inner's last stage ends: Inner's commitment is false, C follows
    assert tree.step(None) == "C"
    assert tree.last_record.lost == ("B", "Inner")
    assert tree.last_record.gained == ("C",)


def test_transitions_reach_every_behaviour_every_cycle():
    root = build_tree(random.Random(1))
    tree = BehaviorTree(root)
    for _ in range(7):
        tree.step(None)
    assert all(leaf.transitions == 7 for leaf in walk(root) if isinstance(leaf, DummyBehavior))


def test_bottom_up_selection_within_a_cycle():
    """Selection runs in transition, options before their arbitrator (module docstring of
    arbitrators): a sequence that switches stages in the cycle in which its parent interrupts it
    lets the new stage gain and lose control at once, without asking its output."""
    stop, a, b = DummyBehavior("Stop"), DummyBehavior("A", True, True), DummyBehavior("B")
    wing = SequenceArbitrator([Stage(a, interruptible=True), b], name="Wing")
    tree = BehaviorTree(PriorityArbitrator([stop, wing], name="Root"), debug=True)
    tree.step(None)
    b.set(True, True)
    stop.set(True, True)
    assert tree.step(None) == "Stop"
    assert [str(e) for e in tree.last_record.events] == ["-A", "+B", "-B", "-Wing", "+Stop"]
    assert b.outputs == 0
