"""The behaviour framework of paper section 5.1, usable on its own by anyone building a robot.

Modules, one concept each:

- `behavior`: the `Behavior` interface and its contract (5.1.3);
- `arbitrators`: the generic arbitrators `PriorityArbitrator` (eqs. 3-6),
  `FinishPlanArbitrator` (eq. 7), `RandomArbitrator` (eq. 8), `SequenceArbitrator` with its
  `Stage`s (eqs. 9-12 and skippable stages), and their base `Arbitrator` (5.1.4);
- `tree`: `BehaviorTree`, the root driver running the decision loop once a cycle (5.1.2);
- `contracts`: the checks of the contracts in debug mode (`ContractViolation`) and the record
  of gains and losses of control;
- `introspection`: `CycleRecord` (the chain of intentions and the changes of a cycle) and
  `render_tree` (ASCII, Figure 10 style);
- `testing`: `DummyBehavior`, a leaf whose conditions a test sets.

A minimal strategy::

    class Patrol(Behavior[Situation, Command]):
        def invocation(self, s): return True
        def output(self, s): return Command(...)

    strategy = PriorityArbitrator([WingAttack(...), ApproachBall(), Patrol()], name="Attacker")
    tree = BehaviorTree(strategy, debug=True)
    command = tree.step(situation)          # once a cycle
    print(tree.render())                    # the tree with the active path marked

The example of 5.1.5 (Figure 9) is `robot_agent.behavior.examples.attacker`.
"""

from robot_agent.behavior.framework.arbitrators import (
    Arbitrator,
    FinishPlanArbitrator,
    OptionConditions,
    PriorityArbitrator,
    RandomArbitrator,
    RandomSource,
    SequenceArbitrator,
    Stage,
)
from robot_agent.behavior.framework.behavior import Behavior
from robot_agent.behavior.framework.contracts import (
    ContractViolation,
    ControlEvent,
    call_gain_control,
    call_lose_control,
    call_output,
    call_transition,
    call_transitions,
)
from robot_agent.behavior.framework.introspection import (
    LEGEND,
    CycleRecord,
    active_path,
    render_tree,
    walk,
)
from robot_agent.behavior.framework.tree import BehaviorTree, check_structure

__all__ = [
    "LEGEND",
    "Arbitrator",
    "Behavior",
    "BehaviorTree",
    "ContractViolation",
    "ControlEvent",
    "CycleRecord",
    "FinishPlanArbitrator",
    "OptionConditions",
    "PriorityArbitrator",
    "RandomArbitrator",
    "RandomSource",
    "SequenceArbitrator",
    "Stage",
    "active_path",
    "call_gain_control",
    "call_lose_control",
    "call_output",
    "call_transition",
    "call_transitions",
    "check_structure",
    "render_tree",
    "walk",
]
