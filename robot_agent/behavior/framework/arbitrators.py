"""The generic arbitrators of paper section 5.1.4: composite behaviours that select one of their
options, the *intention*, from the options' invocation and commitment conditions alone.

Notation (5.1.4): O the options, i_t the intention at cycle t, s_t the situation, invoc_o and
commit_o the conditions of option o, A_t the applicable options.

An arbitrator is a `Behavior` and is used like one (it can be an option of another arbitrator):

- ``transition(s)`` calls ``transition`` on every option (active or not), then, if the
  arbitrator is itself in control, selects i_t from the options' conditions at s and, when the
  intention changes, calls ``lose_control`` on the old and then ``gain_control`` on the new one.
  An intention that is selected again although its commitment is false (it is applicable only
  through its invocation) is *restarted*: it loses and gains control again, because an active
  behaviour promises a command only while its commitment holds (5.1.3).
- ``gain_control(s)`` selects the first intention (as if there were no previous one) and calls
  its ``gain_control``; ``lose_control(s)`` calls ``lose_control`` on the intention and forgets
  it, so that the arbitrator starts afresh next time (a sequence from its first stage).
- ``output(s)`` is the intention's output.
- ``invocation(s)`` and ``commitment(s)`` are the *generic* conditions of the scheme, computed
  only from the options' conditions (and i_{t-1}). They agree with the selection: after
  ``transition(s)``, an arbitrator in control has an intention exactly when its commitment(s) is
  true (checked in debug mode). Without a previous intention, commitment equals invocation.

Cycle order. The selection is made in ``transition`` as the paper says (5.1.3), so within one
cycle it runs bottom-up: options select before their arbitrator. An arbitrator that its parent
interrupts in the same cycle may therefore have switched its own intention first; the option it
switched to gains and loses control in that cycle without its output being asked. During the
cycle t, after ``transition``, ``previous_intention`` is i_{t-1} and ``intention`` is i_t; the
commitment asked in cycle t refers to i_{t-1} as in eqs. (6) and (11).

New schemes: subclass `Arbitrator` and implement ``invocation_rule``, ``commitment_rule`` and
``select`` over an `OptionConditions`; the scheme never sees the situation itself, so that
arbitrators know nothing about what their options do (5.1.2).
"""

from __future__ import annotations

import math
import random
from abc import abstractmethod
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import ClassVar, Generic, Protocol

from robot_agent.behavior.framework.behavior import Behavior, CommandT, SituationT
from robot_agent.behavior.framework.contracts import (
    ContractViolation,
    call_gain_control,
    call_lose_control,
    call_output,
    call_transitions,
    current_monitor,
    has_own_transition,
)

__all__ = [
    "Arbitrator",
    "FinishPlanArbitrator",
    "OptionConditions",
    "PriorityArbitrator",
    "RandomArbitrator",
    "RandomSource",
    "SequenceArbitrator",
    "Stage",
]


class OptionConditions(Generic[SituationT, CommandT]):
    """The options' conditions at one situation, asked lazily and each at most once, and the
    index of the previous intention i_{t-1} (None if there is none). (Made for every
    arbitrator's every question, a dozen times a cycle: slots, and lists for the memo.)"""

    __slots__ = ("_options", "_situation", "previous", "_invocation", "_commitment")

    def __init__(self, options: Sequence[Behavior[SituationT, CommandT]], situation: SituationT,
                 previous: int | None) -> None:
        self._options = options
        self._situation = situation
        self.previous = previous
        self._invocation: list[bool | None] = [None] * len(options)
        self._commitment: list[bool | None] = [None] * len(options)

    def __len__(self) -> int:
        return len(self._options)

    def invocation(self, index: int) -> bool:
        """invoc_o(s_t) of option ``index``."""
        got = self._invocation[index]
        if got is None:
            got = self._invocation[index] = bool(self._options[index].invocation(self._situation))
        return got

    def commitment(self, index: int) -> bool:
        """commit_o(s_t) of option ``index``."""
        got = self._commitment[index]
        if got is None:
            got = self._commitment[index] = bool(self._options[index].commitment(self._situation))
        return got

    def previous_committed(self) -> bool:
        """commit_{i_{t-1}}(s_t); False without a previous intention."""
        return self.previous is not None and self.commitment(self.previous)

    def any_invocation(self) -> bool:
        """The disjunction of invoc_o(s_t) over all options (asked in order, up to the first
        true one)."""
        memo, options, situation = self._invocation, self._options, self._situation
        for index, got in enumerate(memo):
            if got is None:
                got = memo[index] = bool(options[index].invocation(situation))
            if got:
                return True
        return False

    def applicable(self, index: int) -> bool:
        """o in A_t = {o | invoc_o(s_t)} u {i_{t-1} | commit_{i_{t-1}}(s_t)}."""  # eq. (3)
        return self.invocation(index) or (index == self.previous and self.commitment(index))


class Arbitrator(Behavior[SituationT, CommandT]):
    """Base of the generic arbitrators: options, intention, the forwarding of transition and
    control, and the generic conditions. See the module docstring for the contract."""

    kind: ClassVar[str] = "arbitrator"

    def __init__(self, options: Iterable[Behavior[SituationT, CommandT]],
                 name: str | None = None) -> None:
        super().__init__(name)
        self._options: tuple[Behavior[SituationT, CommandT], ...] = tuple(options)
        if not self._options:
            raise ValueError(f"arbitrator {self.name!r} needs at least one option")
        for option in self._options:
            if not isinstance(option, Behavior):
                raise TypeError(f"arbitrator {self.name!r}: option {option!r} is not a Behavior")
        # the options whose transition does something (an option's transition is a method of
        # its class; one set on the instance later is not seen outside debug mode)
        self._stateful = tuple(o for o in self._options if has_own_transition(o))
        self._intention: int | None = None
        self._previous: int | None = None
        self._active = False

    # -- state -----------------------------------------------------------------------------
    @property
    def options(self) -> tuple[Behavior[SituationT, CommandT], ...]:
        """The options O, in their order (priority order, or the order of the stages)."""
        return self._options

    @property
    def children(self) -> Sequence[Behavior[SituationT, CommandT]]:
        return self._options

    @property
    def intention(self) -> Behavior[SituationT, CommandT] | None:
        """The option now active (i_t), or None."""
        return None if self._intention is None else self._options[self._intention]

    @property
    def intention_index(self) -> int | None:
        return self._intention

    @property
    def previous_intention(self) -> Behavior[SituationT, CommandT] | None:
        """i_{t-1} during cycle t (after ``transition``); None if there was none."""
        return None if self._previous is None else self._options[self._previous]

    @property
    def active(self) -> bool:
        """True between ``gain_control`` and ``lose_control``."""
        return self._active

    def describe(self) -> str:
        return self.kind

    def option_label(self, index: int) -> str:
        """Annotation of option ``index`` for the tree rendering ('' if none)."""
        return ""

    # -- the scheme: pure functions of the options' conditions -----------------------------
    @abstractmethod
    def invocation_rule(self, conditions: OptionConditions[SituationT, CommandT]) -> bool:
        """The generic invocation condition (``conditions.previous`` is None)."""

    @abstractmethod
    def commitment_rule(self, conditions: OptionConditions[SituationT, CommandT]) -> bool:
        """The generic commitment condition, given i_{t-1} = ``conditions.previous``."""

    @abstractmethod
    def select(self, conditions: OptionConditions[SituationT, CommandT]) -> int | None:
        """The index of i_t, or None if no option is applicable. Must return an option whose
        invocation is true, or the previous intention if its commitment is true."""

    # -- Behavior --------------------------------------------------------------------------
    def _conditions(self, situation: SituationT,
                    previous: int | None) -> OptionConditions[SituationT, CommandT]:
        return OptionConditions(self._options, situation, previous)

    def invocation(self, situation: SituationT) -> bool:
        return self.invocation_rule(self._conditions(situation, None))

    def commitment(self, situation: SituationT) -> bool:
        return self.commitment_rule(self._conditions(situation, self._previous))

    def transition(self, situation: SituationT) -> None:
        self._previous = self._intention  # i_{t-1}
        call_transitions(self._options, self._stateful, situation)
        if not self._active:
            return
        conditions = self._conditions(situation, self._previous)
        self._change_intention(self.select(conditions), conditions, situation)
        monitor = current_monitor()
        if monitor is not None and monitor.debug:
            committed = self.commitment_rule(conditions)
            if committed != (self._intention is not None):
                raise ContractViolation(
                    self.name, f"the generic commitment condition ({committed}) disagrees with "
                    f"the selection (intention {self.intention!r})")

    def _change_intention(self, new: int | None,
                          conditions: OptionConditions[SituationT, CommandT],
                          situation: SituationT) -> None:
        old = self._intention
        if old is not None and new == old and conditions.commitment(old):
            return  # the intention goes on
        if old is not None:
            self._intention = None
            call_lose_control(self._options[old], situation)
        if new is not None:
            self._intention = new
            call_gain_control(self._options[new], situation)

    def gain_control(self, situation: SituationT) -> None:
        """Select the first intention, as if there were no previous one, and give it control.
        Subclasses that override this must call ``super().gain_control(situation)``."""
        self._active = True
        self._previous = None
        conditions = self._conditions(situation, None)
        new = self.select(conditions)
        if new is None:
            raise ContractViolation(
                self.name, "gain_control() called while its invocation condition is false "
                "(no option can be invoked)")
        self._intention = new
        call_gain_control(self._options[new], situation)

    def lose_control(self, situation: SituationT) -> None:
        """Take control from the intention and forget it (start afresh next time).
        Subclasses that override this must call ``super().lose_control(situation)``."""
        old = self._intention
        self._intention = None
        self._previous = None
        self._active = False
        if old is not None:
            call_lose_control(self._options[old], situation)

    def output(self, situation: SituationT) -> CommandT:
        if self._intention is None:
            raise ContractViolation(
                self.name, "output() called without an intention (not in control, or its "
                "commitment condition is false)")
        return call_output(self._options[self._intention], situation)


class PriorityArbitrator(Arbitrator[SituationT, CommandT]):
    """Highest priority first arbitration (5.1.4): among the applicable options the first in the
    list. Interrupts the intention as soon as an option before it can be invoked: a highly
    reactive scheme, like the subsumption architecture.

        A_t = {o in O | invoc_o(s_t)} u {i_{t-1} | commit_{i_{t-1}}(s_t)}       (3)
        i_t in A_t with i_t > o for all o in A_t \\ {i_t}                         (4)
        invoc(s_t)  = OR_o invoc_o(s_t)                                         (5)
        commit(s_t) = OR_o invoc_o(s_t) or commit_{i_{t-1}}(s_t)                (6)
    """

    kind = "highest priority first"

    def invocation_rule(self, conditions: OptionConditions[SituationT, CommandT]) -> bool:
        return conditions.any_invocation()  # eq. (5)

    def commitment_rule(self, conditions: OptionConditions[SituationT, CommandT]) -> bool:
        return conditions.any_invocation() or conditions.previous_committed()  # eq. (6)

    def select(self, conditions: OptionConditions[SituationT, CommandT]) -> int | None:
        for index in range(len(conditions)):  # the priority order
            if conditions.applicable(index):  # eq. (3)
                return index  # eq. (4)
        return None


class FinishPlanArbitrator(PriorityArbitrator[SituationT, CommandT]):
    """Finish plan arbitration (5.1.4): priority order like `PriorityArbitrator`, but the
    intention is kept until its own commitment becomes false; options of higher priority do not
    interrupt it. A_t, invoc and commit as in (3), (5), (6).

        i_t = i_{t-1}                         if commit_{i_{t-1}}(s_t)
        i_t > o for all o in A_t \\ {i_t}      otherwise                         (7)

    (The arbitrator itself can still be interrupted by its own parent.)
    """

    kind = "finish plan"

    def select(self, conditions: OptionConditions[SituationT, CommandT]) -> int | None:
        if conditions.previous_committed():
            return conditions.previous  # eq. (7), first case
        return super().select(conditions)  # eq. (7), otherwise (by eq. (4))


class RandomSource(Protocol):
    """Anything with ``random() -> float`` uniform in [0, 1): `random.Random`,
    `numpy.random.Generator`."""

    def random(self) -> float: ...


class RandomArbitrator(Arbitrator[SituationT, CommandT]):
    """Random arbitration (5.1.4): like finish plan, the intention is kept while committed;
    otherwise it is drawn among the options whose invocation is true, with probability
    proportional to the weights p_o > 0. A_t, invoc and commit as in (3), (5), (6).

        i_t = i_{t-1}                                      if commit_{i_{t-1}}(s_t)
        i_t random in A_t with P(i_t = o) ~ p_o            otherwise            (8)

    ``weights`` defaults to equal weights. ``rng`` is any `RandomSource`; the default is
    ``random.Random(0)``, so that runs replay exactly; give each robot its own rng to vary.
    The draw is made only when a choice is needed, once per selection.
    """

    kind = "random"

    def __init__(self, options: Iterable[Behavior[SituationT, CommandT]],
                 weights: Sequence[float] | None = None, rng: RandomSource | None = None,
                 name: str | None = None) -> None:
        super().__init__(options, name)
        if weights is None:
            weights = [1.0] * len(self.options)
        if len(weights) != len(self.options):
            raise ValueError(f"arbitrator {self.name!r}: {len(weights)} weights for "
                             f"{len(self.options)} options")
        for weight in weights:
            if not (math.isfinite(weight) and weight > 0.0):
                raise ValueError(f"arbitrator {self.name!r}: weights must be finite and > 0 "
                                 f"(p_o > 0, 5.1.4), got {list(weights)}")
        self.weights: tuple[float, ...] = tuple(float(w) for w in weights)
        self.rng: RandomSource = rng if rng is not None else random.Random(0)

    def option_label(self, index: int) -> str:
        return f"p={self.weights[index] / sum(self.weights):.2f}"

    def invocation_rule(self, conditions: OptionConditions[SituationT, CommandT]) -> bool:
        return conditions.any_invocation()  # eq. (5)

    def commitment_rule(self, conditions: OptionConditions[SituationT, CommandT]) -> bool:
        return conditions.any_invocation() or conditions.previous_committed()  # eq. (6)

    def select(self, conditions: OptionConditions[SituationT, CommandT]) -> int | None:
        if conditions.previous_committed():
            return conditions.previous  # eq. (8), first case
        candidates = [i for i in range(len(conditions)) if conditions.invocation(i)]
        if not candidates:
            return None
        total = sum(self.weights[i] for i in candidates)
        threshold = self.rng.random() * total  # eq. (8): P(i_t = o) proportional to p_o
        for index in candidates:
            threshold -= self.weights[index]
            if threshold < 0.0:
                return index
        return candidates[-1]  # rounding


@dataclass(frozen=True)
class Stage(Generic[SituationT, CommandT]):
    """One stage of a `SequenceArbitrator`: an option and how the sequence treats it.

    ``interruptible``: the stage ends as soon as the next stage can be invoked, even while its
    own commitment is true (eq. (12)). ``skippable``: the sequence may pass over this stage
    when its invocation is false at the time it would start (see `SequenceArbitrator`)."""

    option: Behavior[SituationT, CommandT]
    interruptible: bool = False
    skippable: bool = False


class SequenceArbitrator(Arbitrator[SituationT, CommandT]):
    """Sequence arbitration (5.1.4): the stages run one after the other, always starting with
    the first. A stage goes on while its commitment is true (and, if it is interruptible, while
    the next stage cannot be invoked); then the next stage becomes the intention if its
    invocation is true, else the sequence stops (its commitment becomes false). Writing k for
    i_{t-1} and k+1 for the stage after it:

        i_t = k     if commit_k(s_t) and not (interruptible(k) and invoc_{k+1}(s_t))
        i_t = k+1   otherwise                                                   (12)
        invoc(s_t)  = invoc_{o_1}(s_t)                                          (10)
        commit(s_t) = commit_k(s_t) or invoc_{k+1}(s_t)                         (11)

    (Without interruptible stages (12) is (9).) One step per cycle: a stage that has just become
    the intention is not ended in the same cycle.

    Skippable stages (5.1.4 leaves their semantics open; this is ours). A skippable stage is
    passed over when the sequence *would otherwise stop* because the stage's invocation is
    false at the moment it is due:

    - when stage k ends (its commitment is false), the new intention is the first stage j > k
      whose invocation is true such that every stage between k and j is skippable; if there is
      none the sequence stops. Hence commit(s_t) = commit_k(s_t) or next(k) exists;
    - at the start, the sequence begins with the first stage j whose invocation is true such
      that every stage before j is skippable. Hence invoc(s_t) = next(before o_1) exists;
    - interruption looks at the immediate next stage only: a skippable stage k+1 never lets a
      later stage interrupt a stage k that is still committed (the sequence would not break);
    - a skipped stage is never started, so it does not gain or lose control.

    Examples, with stages [Dribble, Turn(skippable), Kick]:

    - Dribble ends, Turn can be invoked: Turn (skipping is never preferred).
    - Dribble ends, Turn cannot be invoked (already facing the middle), Kick can: Kick.
    - Dribble ends, neither Turn nor Kick can be invoked: the sequence stops.
    - With Dribble interruptible and still committed, Turn not invocable, Kick invocable:
      Dribble goes on (interruption by Kick would need Turn to be skipped first).
    - With [Turn(skippable), Kick], Turn not invocable and Kick invocable, the sequence can be
      invoked and starts with Kick; with Turn not skippable it cannot be invoked.
    """

    kind = "sequence"

    def __init__(self, stages: Iterable[Stage[SituationT, CommandT] | Behavior[SituationT, CommandT]],
                 name: str | None = None) -> None:
        stage_list: list[Stage[SituationT, CommandT]] = [
            stage if isinstance(stage, Stage) else Stage(stage) for stage in stages]
        super().__init__([stage.option for stage in stage_list], name)
        self.stages: tuple[Stage[SituationT, CommandT], ...] = tuple(stage_list)

    def option_label(self, index: int) -> str:
        stage = self.stages[index]
        return ", ".join(flag for flag, on in (("interruptible", stage.interruptible),
                                                ("skippable", stage.skippable)) if on)

    def next_stage(self, conditions: OptionConditions[SituationT, CommandT],
                   after: int | None) -> int | None:
        """The stage that follows stage ``after`` (None: the start of the sequence) when
        ``after`` ends: the next one whose invocation is true, passing over skippable stages
        only; None if the sequence would stop."""
        index = 0 if after is None else after + 1
        while index < len(self.stages):
            if conditions.invocation(index):
                return index
            if not self.stages[index].skippable:
                return None
            index += 1
        return None

    def invocation_rule(self, conditions: OptionConditions[SituationT, CommandT]) -> bool:
        return self.next_stage(conditions, None) is not None  # eq. (10), with skippable stages

    def commitment_rule(self, conditions: OptionConditions[SituationT, CommandT]) -> bool:
        k = conditions.previous
        if k is None:
            return self.invocation_rule(conditions)
        return conditions.commitment(k) or self.next_stage(conditions, k) is not None  # eq. (11)

    def select(self, conditions: OptionConditions[SituationT, CommandT]) -> int | None:
        k = conditions.previous
        if k is None:
            return self.next_stage(conditions, None)  # the sequence starts with o_1
        if conditions.commitment(k):
            interrupted = (self.stages[k].interruptible and k + 1 < len(self.stages)
                           and conditions.invocation(k + 1))
            return k + 1 if interrupted else k  # eq. (12)
        return self.next_stage(conditions, k)  # eq. (12), otherwise; (9)
