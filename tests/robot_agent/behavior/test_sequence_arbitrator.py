"""Sequence arbitration, eqs. (9)-(12), and skippable stages (our semantics, see the docstring of
SequenceArbitrator)."""

import pytest

from robot_agent.behavior.framework import BehaviorTree, SequenceArbitrator, Stage
from robot_agent.behavior.framework.testing import DummyBehavior


def build(*flags, log=None):
    """Stages A, B, C, ... with (interruptible, skippable) flags."""
    log = [] if log is None else log
    options = [DummyBehavior(chr(ord("A") + i), log=log) for i in range(len(flags))]
    stages = [Stage(o, interruptible=i, skippable=s) for o, (i, s) in zip(options, flags)]
    return options, SequenceArbitrator(stages, name="Seq"), log


def run(tree, options, log, course):
    for cycle, (conditions, intention, calls) in enumerate(course, start=1):
        for option in options:
            option.set(*conditions.get(option.name, (False, False)))
        log.clear()
        assert tree.step(None) == intention, f"cycle {cycle}"
        assert log == calls, f"cycle {cycle}"


PLAIN = (False, False)
INTERRUPTIBLE = (True, False)
SKIPPABLE = (False, True)


def test_invocation_is_that_of_the_first_stage():
    options, sequence, _ = build(PLAIN, PLAIN)
    options[1].set(True, True)
    assert not sequence.invocation(None)  # eq. (10)
    options[0].set(True, False)
    assert sequence.invocation(None)


def test_stages_follow_their_commitment_eq9():
    options, sequence, log = build(PLAIN, PLAIN, PLAIN)
    run(BehaviorTree(sequence, debug=True), options, log, [
        ({"A": (True, True)}, "A", [("gain", "A")]),
        # B invocable while A committed and A not interruptible: A goes on (eq. 9)
        ({"A": (False, True), "B": (True, True)}, "A", []),
        # A ends, B invocable: B
        ({"A": (False, False), "B": (True, True), "C": (True, True)}, "B", [("lose", "A"), ("gain", "B")]),
        ({"B": (False, True), "C": (True, True)}, "B", []),
        ({"C": (True, True)}, "C", [("lose", "B"), ("gain", "C")]),
        # the last stage ends: the sequence stops
        ({"A": (False, False)}, None, [("lose", "C")]),
    ])


def test_sequence_stops_when_the_next_stage_cannot_be_invoked_eq11():
    options, sequence, log = build(PLAIN, PLAIN)
    tree = BehaviorTree(sequence, debug=True)
    options[0].set(True, True)
    tree.step(None)
    options[0].set(False, False)  # A ends, B cannot be invoked
    sequence.transition(None)
    assert not sequence.commitment(None)  # eq. (11)
    assert sequence.intention is None


def test_interruptible_stage_ends_with_the_next_invocation_eq12():
    options, sequence, log = build(INTERRUPTIBLE, PLAIN, PLAIN)
    run(BehaviorTree(sequence, debug=True), options, log, [
        ({"A": (True, True)}, "A", [("gain", "A")]),
        ({"A": (True, True), "B": (False, True)}, "A", []),
        # A still committed, but interruptible and B invocable (eq. 12)
        ({"A": (True, True), "B": (True, True)}, "B", [("lose", "A"), ("gain", "B")]),
        # B is not interruptible: C's invocation does not end it
        ({"B": (True, True), "C": (True, True)}, "B", []),
    ])


def test_one_step_per_cycle():
    options, sequence, log = build(PLAIN, INTERRUPTIBLE, PLAIN)
    run(BehaviorTree(sequence, debug=True), options, log, [
        ({"A": (True, True)}, "A", [("gain", "A")]),
        # A ends, B starts; C's invocation does not interrupt B in the very same cycle
        ({"B": (True, True), "C": (True, True)}, "B", [("lose", "A"), ("gain", "B")]),
        ({"B": (True, True), "C": (True, True)}, "C", [("lose", "B"), ("gain", "C")]),
    ])


def test_restart_from_the_first_stage_when_it_lost_control():
    options, sequence, log = build(PLAIN, PLAIN)
    tree = BehaviorTree(sequence, debug=True)
    run(tree, options, log, [
        ({"A": (True, True)}, "A", [("gain", "A")]),
        ({"B": (True, True)}, "B", [("lose", "A"), ("gain", "B")]),
        # B ends, the sequence stops, but A can be invoked again: the root restarts the sequence
        ({"A": (True, True)}, "A", [("lose", "B"), ("gain", "A")]),
    ])
    assert tree.last_record.lost == ("B", "Seq")
    assert tree.last_record.gained == ("Seq", "A")


# -- skippable stages: the examples of the docstring, stages [Dribble, Turn(skippable), Kick]

def test_skippable_stage_is_not_skipped_when_it_can_start():
    options, sequence, log = build(PLAIN, SKIPPABLE, PLAIN)
    run(BehaviorTree(sequence, debug=True), options, log, [
        ({"A": (True, True)}, "A", [("gain", "A")]),
        ({"B": (True, True), "C": (True, True)}, "B", [("lose", "A"), ("gain", "B")]),
    ])


def test_skippable_stage_is_skipped_when_the_sequence_would_break():
    options, sequence, log = build(PLAIN, SKIPPABLE, PLAIN)
    run(BehaviorTree(sequence, debug=True), options, log, [
        ({"A": (True, True)}, "A", [("gain", "A")]),
        ({"C": (True, True)}, "C", [("lose", "A"), ("gain", "C")]),  # B never gains control
    ])


def test_sequence_stops_when_nothing_after_the_skippable_stage_can_start():
    options, sequence, log = build(PLAIN, SKIPPABLE, PLAIN)
    tree = BehaviorTree(sequence, debug=True)
    run(tree, options, log, [
        ({"A": (True, True)}, "A", [("gain", "A")]),
        ({}, None, [("lose", "A")]),
    ])


def test_skipping_never_lets_a_later_stage_interrupt():
    options, sequence, log = build(INTERRUPTIBLE, SKIPPABLE, PLAIN)
    run(BehaviorTree(sequence, debug=True), options, log, [
        ({"A": (True, True)}, "A", [("gain", "A")]),
        ({"A": (True, True), "C": (True, True)}, "A", []),  # B not invocable: no interruption
        ({"A": (True, True), "B": (True, True)}, "B", [("lose", "A"), ("gain", "B")]),
    ])


@pytest.mark.parametrize("first_skippable", [True, False])
def test_skippable_first_stage(first_skippable):
    options, sequence, log = build(SKIPPABLE if first_skippable else PLAIN, PLAIN)
    options[1].set(True, True)
    assert sequence.invocation(None) == first_skippable
    if first_skippable:
        tree = BehaviorTree(sequence, debug=True)
        assert tree.step(None) == "B"
        assert log == [("gain", "B")]


def test_skippable_generic_commitment_matches_selection():
    options, sequence, _ = build(PLAIN, SKIPPABLE, SKIPPABLE, PLAIN)
    tree = BehaviorTree(sequence, debug=True)
    options[0].set(True, True)
    tree.step(None)
    options[0].set(False, False)
    options[3].set(True, True)  # A ends, B and C skipped, D
    sequence.transition(None)
    assert sequence.commitment(None)
    assert sequence.intention is options[3]


def test_plain_behaviours_are_plain_stages_and_labels():
    a, b = DummyBehavior("A"), DummyBehavior("B")
    sequence = SequenceArbitrator([a, Stage(b, interruptible=True, skippable=True)])
    assert sequence.options == (a, b)
    assert sequence.stages[0] == Stage(a)
    assert sequence.option_label(1) == "interruptible, skippable"
