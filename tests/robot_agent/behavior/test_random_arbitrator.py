"""Random arbitration, eq. (8): a committed intention is kept; otherwise an invocable option is
drawn with probability proportional to its weight."""

import random

import numpy as np
import pytest

from robot_agent.behavior.framework import BehaviorTree, RandomArbitrator
from robot_agent.behavior.framework.testing import DummyBehavior


def test_committed_intention_is_kept():
    log = []
    options = [DummyBehavior(name, invocable=True, committed=True, log=log) for name in "ABC"]
    arbitrator = RandomArbitrator(options, rng=random.Random(3))
    tree = BehaviorTree(arbitrator, debug=True)
    first = tree.step(None)
    assert log == [("gain", first)]
    for _ in range(50):  # every option invocable, the intention committed: no new draw
        assert tree.step(None) == first
    assert log == [("gain", first)]


def test_only_invocable_options_are_drawn():
    options = [DummyBehavior(name) for name in "ABC"]
    options[1].set(True, False)
    tree = BehaviorTree(RandomArbitrator(options, weights=[5, 1, 5]), debug=True)
    assert {tree.step(None) for _ in range(100)} == {"B"}


def test_frequencies_proportional_to_weights_among_invocable():
    options = [DummyBehavior(name) for name in "ABC"]
    options[0].set(True, False)  # never committed: a new draw every cycle
    options[2].set(True, False)  # B is not invocable: P(A) = 1/7, P(C) = 6/7
    tree = BehaviorTree(RandomArbitrator(options, weights=[1.0, 3.0, 6.0], rng=random.Random(7)),
                        debug=True)
    n = 4000
    counts = {"A": 0, "B": 0, "C": 0}
    for _ in range(n):
        counts[tree.step(None)] += 1
    assert counts["B"] == 0
    expected = n / 7.0
    sigma = (n * (1 / 7) * (6 / 7)) ** 0.5
    assert abs(counts["A"] - expected) < 4 * sigma


def test_restart_or_switch_calls_when_previous_not_committed():
    log = []
    options = [DummyBehavior(name, invocable=True, committed=False, log=log) for name in "AB"]
    tree = BehaviorTree(RandomArbitrator(options, rng=random.Random(0)), debug=True)
    previous = tree.step(None)
    for _ in range(20):
        log.clear()
        current = tree.step(None)
        assert log == [("lose", previous), ("gain", current)]  # restarted or switched
        previous = current


def test_same_seed_same_choices_and_numpy_generator():
    def run(rng):
        options = [DummyBehavior(name, invocable=True) for name in "ABCD"]
        tree = BehaviorTree(RandomArbitrator(options, rng=rng))
        return [tree.step(None) for _ in range(30)]

    assert run(random.Random(11)) == run(random.Random(11))
    choices = run(np.random.default_rng(5))
    assert set(choices) <= set("ABCD") and len(set(choices)) > 1


@pytest.mark.parametrize("weights", [[1.0], [1.0, 0.0], [1.0, -1.0], [1.0, float("nan")]])
def test_weights_must_be_positive_one_per_option(weights):
    with pytest.raises(ValueError):
        RandomArbitrator([DummyBehavior("A"), DummyBehavior("B")], weights=weights)
