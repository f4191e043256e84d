"""Highest priority first arbitration, eqs. (3)-(6): a table of cycles, each setting the dummy
options' conditions and expecting the intention and the gain/lose calls in order."""

import pytest

from robot_agent.behavior.framework import BehaviorTree, PriorityArbitrator
from robot_agent.behavior.framework.testing import DummyBehavior


def make(log):
    options = [DummyBehavior(name, log=log) for name in "ABC"]  # A has the highest priority
    return options, PriorityArbitrator(options, name="P")


# (conditions {option: (invocation, commitment)}, expected intention, expected calls)
COURSE = [
    # nothing invocable: the arbitrator is not invocable (eq. 5), nothing happens
    ({}, None, []),
    # the lowest option alone is applicable
    ({"C": (True, True)}, "C", [("gain", "C")]),
    # C stays while committed even without its invocation (eq. 3, second set)
    ({"C": (False, True)}, "C", []),
    # B becomes invocable: it has priority over C and interrupts it (eq. 4)
    ({"B": (True, True), "C": (True, True)}, "B", [("lose", "C"), ("gain", "B")]),
    # B committed only, C invocable: B (in A_t by commitment) still has priority
    ({"B": (False, True), "C": (True, True)}, "B", []),
    # A invocable: interrupts B
    ({"A": (True, True), "B": (True, True)}, "A", [("lose", "B"), ("gain", "A")]),
    # A ends; B's commitment is not enough, B is not the previous intention: C by invocation
    ({"B": (False, True), "C": (True, False)}, "C", [("lose", "A"), ("gain", "C")]),
    # C is applicable through its invocation only: it is restarted (lose, then gain)
    ({"C": (True, False)}, "C", [("lose", "C"), ("gain", "C")]),
    # nothing applicable: the arbitrator's commitment (eq. 6) is false, it loses control
    ({"C": (False, False)}, None, [("lose", "C")]),
]


def test_priority_course_of_intentions_and_calls():
    log = []
    options, arbitrator = make(log)
    by_name = {o.name: o for o in options}
    tree = BehaviorTree(arbitrator, debug=True)
    for cycle, (conditions, intention, calls) in enumerate(COURSE, start=1):
        for option in options:
            option.set(*conditions.get(option.name, (False, False)))
        log.clear()
        command = tree.step(None)
        assert command == intention, f"cycle {cycle}"
        assert (arbitrator.intention.name if arbitrator.intention else None) == intention
        assert log == calls, f"cycle {cycle}"
        # every option got its transition, active or not
        assert all(o.transitions == cycle for o in by_name.values())


def generic_conditions_hold(arbitrator, options, previous):
    invocation = any(o.invocable for o in options)  # eq. (5)
    committed_before = previous is not None and previous.committed
    assert arbitrator.invocation(None) == invocation
    assert arbitrator.commitment(None) == (invocation or committed_before)  # eq. (6)


@pytest.mark.parametrize("cycle", range(len(COURSE)))
def test_generic_conditions_at_every_cycle(cycle):
    log = []
    options, arbitrator = make(log)
    tree = BehaviorTree(arbitrator, debug=True)
    for conditions, _, _ in COURSE[:cycle]:
        for option in options:
            option.set(*conditions.get(option.name, (False, False)))
        tree.step(None)
    conditions = COURSE[cycle][0]
    for option in options:
        option.set(*conditions.get(option.name, (False, False)))
    previous = arbitrator.intention
    arbitrator.transition(None)  # a cycle's transition, as a parent would call it
    generic_conditions_hold(arbitrator, options, previous)
    if arbitrator.active:  # after transition: an intention exactly when committed
        assert (arbitrator.intention is not None) == arbitrator.commitment(None)


def test_options_gain_after_the_arbitrator_and_lose_before_it():
    log = []
    options, arbitrator = make(log)
    tree = BehaviorTree(arbitrator)
    options[1].set(True, True)
    tree.step(None)
    assert tree.last_record.gained == ("P", "B")
    options[1].set(False, False)
    tree.step(None)
    assert tree.last_record.lost == ("B", "P")
    assert tree.step(None) is None and not tree.in_control


def test_losing_control_forgets_the_intention():
    log = []
    options, arbitrator = make(log)
    arbitrator.transition(None)
    options[2].set(True, True)
    arbitrator.transition(None)
    arbitrator.gain_control(None)
    assert arbitrator.intention is options[2]
    arbitrator.lose_control(None)
    assert arbitrator.intention is None and not arbitrator.active
    assert log == [("gain", "C"), ("lose", "C")]


def test_needs_options():
    with pytest.raises(ValueError):
        PriorityArbitrator([])
