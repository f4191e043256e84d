"""The contracts of 5.1.3 in debug mode: output outside the domain, unpaired gain and lose, a
missing transition, an arbitrator whose selection disagrees with its conditions."""

import pytest

from robot_agent.behavior.framework import (
    Arbitrator,
    Behavior,
    BehaviorTree,
    ContractViolation,
    PriorityArbitrator,
    SequenceArbitrator,
    call_gain_control,
    call_lose_control,
    call_output,
    call_transition,
    check_structure,
)
from robot_agent.behavior.framework.testing import DummyBehavior


class IgnoresConditions(Arbitrator):
    """A broken scheme: always the first option, always invocable and committed."""

    def invocation_rule(self, conditions):
        return True

    def commitment_rule(self, conditions):
        return True

    def select(self, conditions):
        return 0


class WrongCommitment(IgnoresConditions):
    """A broken scheme: its commitment says it cannot go on, but it keeps an intention."""

    def commitment_rule(self, conditions):
        return False


class Carrier(Behavior):
    """A hand-written composite with one option, buggy on demand."""

    def __init__(self, option, gain_twice=False, lose_unpaired=False, forward_transition=True):
        super().__init__("Carrier")
        self.option = option
        self.gain_twice = gain_twice
        self.lose_unpaired = lose_unpaired
        self.forward_transition = forward_transition

    @property
    def children(self):
        return (self.option,)

    def invocation(self, situation):
        return True

    def transition(self, situation):
        if self.forward_transition:
            call_transition(self.option, situation)

    def gain_control(self, situation):
        call_gain_control(self.option, situation)
        if self.gain_twice:
            call_gain_control(self.option, situation)

    def lose_control(self, situation):
        call_lose_control(self.option, situation)
        if self.lose_unpaired:
            call_lose_control(self.option, situation)

    def output(self, situation):
        return call_output(self.option, situation)


def test_output_outside_the_domain_at_gain_names_the_behaviour():
    kick = DummyBehavior("Kick", invocable=False)
    tree = BehaviorTree(IgnoresConditions([kick], name="Broken"), debug=True)
    with pytest.raises(ContractViolation, match="'Kick'.*invocation condition is false") as info:
        tree.step(None)
    assert info.value.behavior_name == "Kick"


def test_output_outside_the_domain_when_continuing():
    kick = DummyBehavior("Kick", invocable=True, committed=True)
    tree = BehaviorTree(Carrier(kick), debug=True)
    assert tree.step(None) == "Kick"
    kick.set(True, False)
    with pytest.raises(ContractViolation, match="'Kick'.*commitment condition is false"):
        tree.step(None)


def test_without_debug_the_same_mistakes_pass_silently():
    kick = DummyBehavior("Kick", invocable=False)
    tree = BehaviorTree(IgnoresConditions([kick]), debug=False)
    assert tree.step(None) == "Kick"


def test_gain_twice_raises():
    tree = BehaviorTree(Carrier(DummyBehavior("Dribble", invocable=True), gain_twice=True), debug=True)
    with pytest.raises(ContractViolation, match="'Dribble'.*already in control"):
        tree.step(None)


def test_lose_without_gain_raises():
    option = DummyBehavior("Dribble", invocable=True, committed=True)
    carrier = Carrier(option, lose_unpaired=True)
    root = PriorityArbitrator([DummyBehavior("Stop"), carrier], name="Root")
    tree = BehaviorTree(root, debug=True)
    tree.step(None)
    root.options[0].set(True, True)  # the carrier is interrupted and loses its option twice
    with pytest.raises(ContractViolation, match="'Dribble'.*not in control"):
        tree.step(None)


def test_missing_transition_raises():
    tree = BehaviorTree(Carrier(DummyBehavior("Patrol", invocable=True), forward_transition=False),
                        debug=True)
    with pytest.raises(ContractViolation, match="'Patrol'.*(before transition|transition\\(\\) was not called)"):
        tree.step(None)


def test_arbitrator_selection_must_agree_with_its_commitment():
    tree = BehaviorTree(PriorityArbitrator([WrongCommitment([DummyBehavior("A", True, True)],
                                                           name="Liar")]), debug=True)
    tree.step(None)  # gains control
    with pytest.raises(ContractViolation, match="'Liar'.*disagrees"):
        tree.step(None)


def test_output_without_intention_raises_always():
    sequence = SequenceArbitrator([DummyBehavior("A")], name="Wing")
    with pytest.raises(ContractViolation, match="'Wing'.*without an intention"):
        sequence.output(None)


def test_gain_without_invocable_option_raises_always():
    sequence = SequenceArbitrator([DummyBehavior("A")], name="Wing")
    with pytest.raises(ContractViolation, match="'Wing'.*invocation condition is false"):
        sequence.gain_control(None)


def test_correct_trees_pass_debug_mode():
    a, b = DummyBehavior("A", True, True), DummyBehavior("B", True, True)
    tree = BehaviorTree(SequenceArbitrator([a, Carrier(b)]), debug=True)
    for _ in range(5):
        assert tree.step(None) == "A"
    a.set(False, False)
    assert tree.step(None) == "B"


def test_structure_checks():
    a = DummyBehavior("A")
    with pytest.raises(ValueError, match="'A' appears twice"):
        check_structure(PriorityArbitrator([a, SequenceArbitrator([a])]))
    loop = PriorityArbitrator([DummyBehavior("B")], name="Loop")
    loop._options = (loop,)  # only a bug could build this
    with pytest.raises(ValueError, match="'Loop' contains itself"):
        BehaviorTree(loop)
