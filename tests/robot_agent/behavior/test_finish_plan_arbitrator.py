"""Finish plan arbitration, eq. (7): the intention is kept while its commitment holds; only then
the highest priority applicable option is chosen."""

from robot_agent.behavior.framework import BehaviorTree, FinishPlanArbitrator, PriorityArbitrator
from robot_agent.behavior.framework.testing import DummyBehavior

COURSE = [
    ({"C": (True, True)}, "C", [("gain", "C")]),
    # A and B invocable, C committed: no interruption (eq. 7, first case)
    ({"A": (True, True), "B": (True, True), "C": (False, True)}, "C", []),
    # C's commitment ends: the highest priority applicable option (eq. 7, otherwise)
    ({"A": (False, False), "B": (True, True), "C": (True, False)}, "B", [("lose", "C"), ("gain", "B")]),
    # A invocable, B committed: B goes on
    ({"A": (True, True), "B": (True, True)}, "B", []),
    # B invocable but not committed, B still has a higher priority than C: restarted
    ({"B": (True, False), "C": (True, True)}, "B", [("lose", "B"), ("gain", "B")]),
    # B ends, A can start
    ({"A": (True, True)}, "A", [("lose", "B"), ("gain", "A")]),
    ({}, None, [("lose", "A")]),
]


def test_finish_plan_course():
    log = []
    options = [DummyBehavior(name, log=log) for name in "ABC"]
    arbitrator = FinishPlanArbitrator(options, name="F")
    tree = BehaviorTree(arbitrator, debug=True)
    for cycle, (conditions, intention, calls) in enumerate(COURSE, start=1):
        for option in options:
            option.set(*conditions.get(option.name, (False, False)))
        log.clear()
        assert tree.step(None) == intention, f"cycle {cycle}"
        assert log == calls, f"cycle {cycle}"


def test_generic_conditions_are_those_of_priority():
    options = [DummyBehavior(name) for name in "AB"]
    arbitrator = FinishPlanArbitrator(options)
    tree = BehaviorTree(arbitrator, debug=True)
    options[1].set(True, True)
    tree.step(None)
    options[1].set(False, True)
    arbitrator.transition(None)
    assert not arbitrator.invocation(None)  # eq. (5)
    assert arbitrator.commitment(None)  # eq. (6): commit of i_{t-1}


def test_interrupted_by_its_parent_it_starts_afresh():
    """The referee interrupts the penalty kick (5.1.4): the finish plan arbitrator loses control
    with its intention, and next time chooses anew by priority."""
    log = []
    left, right = DummyBehavior("KickLeft", log=log), DummyBehavior("KickRight", log=log)
    penalty = FinishPlanArbitrator([left, right], name="Penalty")
    referee = DummyBehavior("RefereeStop", log=log)
    root = PriorityArbitrator([referee, penalty], name="Root")
    tree = BehaviorTree(root, debug=True)
    right.set(True, True)
    assert tree.step(None) == "KickRight"
    left.set(True, True)
    assert tree.step(None) == "KickRight"  # the plan is finished
    referee.set(True, True)
    log.clear()
    assert tree.step(None) == "RefereeStop"
    assert log == [("lose", "KickRight"), ("gain", "RefereeStop")]
    assert tree.last_record.lost == ("KickRight", "Penalty")
    assert penalty.intention is None
    referee.set(False, False)
    assert tree.step(None) == "KickLeft"  # afresh: the highest priority option
