"""The simple attacker of paper 5.1.5 (Figure 9), built on the behaviour framework:

    AttackerStrategy (highest priority first)
     |-- WingAttack (sequence)
     |   |-- DribbleAlongTouchLine    not interruptible
     |   |-- TurnToMiddle             interruptible
     |   `-- Kick
     |-- ApproachBall
     `-- Patrol

The situation is reduced to the facts the paper's conditions speak of (`AttackerSituation`),
and each behaviour owns its conditions (5.1.2):

=====================  =======================================  ===============================
behaviour              invocation                               commitment
=====================  =======================================  ===============================
Patrol                 always                                   always
ApproachBall           the ball position is known               the ball position is known
DribbleAlongTouchLine  ball possessed, dribble point not yet    same (false on reaching the
                       reached                                  point in the opponent half)
TurnToMiddle           ball possessed, not yet facing middle    same
Kick                   ball possessed, free kick line (a        ball possessed (false once the
                       promising pass)                          ball has been kicked)
=====================  =======================================  ===============================

WingAttack can be invoked when DribbleAlongTouchLine can (eq. (10)); TurnToMiddle is
interruptible, so Kick's invocation ends it (eq. (12)): only the kick knows when a pass is
promising. The course of Figure 10 is replayed in
``tests/robot_agent/behavior/test_figure10_replay.py``.

The commands are symbolic `DriveCommand`s: the situation has no positions, so they only show
which way each behaviour drives. This is an example of the framework, not a strategy to play.
"""

from __future__ import annotations

from dataclasses import dataclass

from robot_agent.behavior.framework import Behavior, PriorityArbitrator, SequenceArbitrator, Stage
from robot_agent.interfaces import DriveCommand

__all__ = [
    "ApproachBall",
    "AttackerSituation",
    "DribbleAlongTouchLine",
    "Kick",
    "Patrol",
    "TurnToMiddle",
    "make_attacker_strategy",
]


@dataclass(frozen=True)
class AttackerSituation:
    """What the attacker's conditions look at."""

    ball_known: bool = False  # the ball position is known (seen, or told by a team-mate)
    ball_possessed: bool = False  # the ball is at the robot's dribbling device
    dribble_point_reached: bool = False  # the point in the opponent half where dribbling along
    # the touch line stops being promising
    facing_middle: bool = False  # the robot faces the middle of the field
    free_kick_line: bool = False  # a promising pass (or shot) from where the robot is


class AttackerBehavior(Behavior[AttackerSituation, DriveCommand]):
    """Base of the example's leaves: a name, nothing else."""


class Patrol(AttackerBehavior):
    """Go into the own half and wait. Always applicable: the fallback of the strategy."""

    def invocation(self, situation: AttackerSituation) -> bool:
        return True

    def output(self, situation: AttackerSituation) -> DriveCommand:
        return DriveCommand(vx=-0.5)


class ApproachBall(AttackerBehavior):
    """Approach the ball, provided its position is known."""

    def invocation(self, situation: AttackerSituation) -> bool:
        return situation.ball_known

    def output(self, situation: AttackerSituation) -> DriveCommand:
        return DriveCommand(vx=1.5)


class DribbleAlongTouchLine(AttackerBehavior):
    """Dribble the ball along the touch line into the opponent half, up to a certain point."""

    def invocation(self, situation: AttackerSituation) -> bool:
        return situation.ball_possessed and not situation.dribble_point_reached

    def output(self, situation: AttackerSituation) -> DriveCommand:
        return DriveCommand(vx=1.0)


class TurnToMiddle(AttackerBehavior):
    """Turn with the ball towards the middle of the field."""

    def invocation(self, situation: AttackerSituation) -> bool:
        return situation.ball_possessed and not situation.facing_middle

    def output(self, situation: AttackerSituation) -> DriveCommand:
        return DriveCommand(vx=0.3, omega=1.5)


class Kick(AttackerBehavior):
    """Kick (pass) the ball when there is a promising line; goes on until the ball has left."""

    def invocation(self, situation: AttackerSituation) -> bool:
        return situation.ball_possessed and situation.free_kick_line

    def commitment(self, situation: AttackerSituation) -> bool:
        return situation.ball_possessed

    def output(self, situation: AttackerSituation) -> DriveCommand:
        return DriveCommand(vx=0.5, kick="flat", kick_speed=5.0)


def make_attacker_strategy(turn_interruptible: bool = True) -> PriorityArbitrator[
        AttackerSituation, DriveCommand]:
    """The tree of Figure 9. ``turn_interruptible=False`` gives the variant in which the turn
    is finished before the kick may start (to see what eq. (12) changes)."""
    wing_attack = SequenceArbitrator[AttackerSituation, DriveCommand](
        [Stage(DribbleAlongTouchLine(), interruptible=False),
         Stage(TurnToMiddle(), interruptible=turn_interruptible),
         Stage(Kick())],
        name="WingAttack")
    return PriorityArbitrator[AttackerSituation, DriveCommand](
        [wing_attack, ApproachBall(), Patrol()], name="AttackerStrategy")


def figure10_course() -> list[tuple[str, AttackerSituation]]:
    """The situations of Figure 10 in order: patrolling, the ball perceived (a), reached (b),
    the dribble point (c), a passing line (d), after the kick (e)."""
    S = AttackerSituation
    return [
        ("patrolling", S()),
        ("(a) the ball is perceived", S(ball_known=True)),
        ("(b) the robot reaches the ball", S(ball_known=True, ball_possessed=True)),
        ("(b) a pass line while dribbling", S(ball_known=True, ball_possessed=True, free_kick_line=True)),
        ("(c) the point in the opponent half", S(ball_known=True, ball_possessed=True, dribble_point_reached=True)),
        ("(d) a good passing position", S(ball_known=True, ball_possessed=True, dribble_point_reached=True, free_kick_line=True)),
        ("(e) kicked", S()),
    ]
