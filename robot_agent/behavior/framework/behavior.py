"""The behaviour interface of paper section 5.1.3: a behaviour is a partial, possibly randomized
finite state machine from situations to commands.

A behaviour has six hooks and a name:

- ``invocation(s)``: may the behaviour be *started* in situation ``s``?
- ``commitment(s)``: may the behaviour, *already active*, go on in ``s``?
- ``transition(s)``: the (total, possibly randomized) state transition; updates internal memory.
- ``output(s)``: the (partial) output function; a command, asked only inside the domain.
- ``gain_control(s)`` / ``lose_control(s)``: told when the behaviour becomes active / inactive.

The *domain* of a behaviour is given by its two conditions. In the sense of design by contract
(paper 5.1.3) the *user* of a behaviour (an arbitrator, or `BehaviorTree` for the root) promises:

1. to call ``transition(s)`` once in every cycle, whether the behaviour is active or not, and
   before asking its conditions, ``gain_control`` or ``output`` in that cycle;
2. to call ``gain_control(s)`` immediately before the behaviour becomes active (only when its
   invocation is true), and ``lose_control(s)`` immediately after it became inactive; the two
   alternate, starting with ``gain_control``;
3. to call ``output(s)`` only while the behaviour is active.

The *behaviour* promises in return that ``output(s)`` gives a reasonable command whenever

- its invocation condition is true and it was inactive before (it gained control this cycle), or
- its commitment condition is true and it was active before.

A behaviour that is active but whose commitment became false is not continued: its user lets it
lose control (and may start it afresh with ``gain_control`` when its invocation is true).

The conditions must be free of side effects (they may be asked several times a cycle, and at
any time by introspection); memory is updated in ``transition`` only. There are no trigger or
termination conditions: a trigger is expressed by the invocation, a termination by the
commitment (5.1.3).

`robot_agent.behavior.framework.contracts` checks these promises in debug mode.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import Generic, TypeVar

SituationT = TypeVar("SituationT")
CommandT = TypeVar("CommandT")

__all__ = ["Behavior", "CommandT", "SituationT"]


class Behavior(ABC, Generic[SituationT, CommandT]):
    """A building block of a strategy (paper 5.1.2-5.1.3). Subclass it and override
    `invocation` and `output`; override `commitment`, `transition`, `gain_control` and
    `lose_control` when the defaults do not fit. Subclasses that define ``__init__`` must call
    ``super().__init__(name)``.

    Defaults: ``commitment`` is the invocation (go on while it could be started),
    ``transition``, ``gain_control`` and ``lose_control`` do nothing.
    """

    def __init__(self, name: str | None = None) -> None:
        self.name: str = name if name is not None else type(self).__name__

    # -- the domain ------------------------------------------------------------------------
    @abstractmethod
    def invocation(self, situation: SituationT) -> bool:
        """True if the behaviour may become active in ``situation`` (and would then give a
        reasonable command). Free of side effects."""

    def commitment(self, situation: SituationT) -> bool:
        """True if the behaviour, active in the previous cycle, can continue in ``situation``.
        Free of side effects. Default: the invocation condition."""
        return self.invocation(situation)

    # -- the state machine -----------------------------------------------------------------
    def transition(self, situation: SituationT) -> None:
        """State transition: called every cycle, active or not, before the conditions of that
        cycle are asked. May update internal memory and draw random numbers."""

    @abstractmethod
    def output(self, situation: SituationT) -> CommandT:
        """The command for ``situation``. Called only while active and inside the domain (see
        the module docstring); outside it the result is undefined."""

    def gain_control(self, situation: SituationT) -> None:
        """Called immediately before the behaviour becomes active (its invocation is true)."""

    def lose_control(self, situation: SituationT) -> None:
        """Called immediately after the behaviour became inactive. ``output`` will not be
        called again before the next ``gain_control``."""

    # -- structure, for introspection ------------------------------------------------------
    @property
    def children(self) -> Sequence[Behavior[SituationT, CommandT]]:
        """The options of a composite behaviour; empty for a leaf."""
        return ()

    def describe(self) -> str:
        """A short label of the kind of behaviour for the tree rendering ('' for leaves)."""
        return ""

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name!r}>"
