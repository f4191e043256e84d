"""The root of the strategy and the behaviour component that runs it.

The root is a highest priority first arbitrator over the referee's phases, then normal play:

    TribotsStrategy (highest priority first)
     |-- Stopped          the referee stopped the game: park or stand still
     |-- GameOver         the game ended: stand still
     |-- OwnSetPlay       kick-off, free kick, goal kick, corner, kick-in, penalty of the team
     |-- OpponentSetPlay  the same of the opponent (until taken)
     |-- DropBall         a drop ball is prepared
     |-- NormalPlay       the game runs: goalkeeper, captain, receiver, the roles
     `-- HoldPosition     the last resort (the pose lost: turn to find the lines)

`TribotsStrategy` builds a fresh `PlaySituation` each cycle (the belief, the context, the live
strategy parameters, the team memory of messages) and steps the `BehaviorTree` once.
"""

from __future__ import annotations

import logging
import math
from dataclasses import fields, replace
from typing import Any

from robot_agent.behavior.framework import BehaviorTree, PriorityArbitrator
from robot_agent.behavior.skills.situation import clip
from robot_agent.behavior.strategy.common import Play
from robot_agent.behavior.strategy.params import StrategyParams, TeamStrategy
from robot_agent.behavior.strategy.roles import make_normal_play
from robot_agent.behavior.strategy.set_plays import make_drop_ball, make_game_over, make_opponent_set_play, make_own_set_play, make_stopped
from robot_agent.behavior.strategy.situation import PlaySituation
from robot_agent.behavior.strategy.team import TeamMemory
from robot_agent.behavior.strategy.trace import DecisionTrace
from robot_agent.interfaces import STOP, BehaviorComponent, DriveCommand, GameContext, WorldBelief

__all__ = ["AimMemory", "HoldPosition", "TribotsStrategy", "make_strategy"]

log = logging.getLogger(__name__)


class HoldPosition(Play):
    """The last resort, always applicable: with the pose lost, turn slowly on the spot so that
    the camera finds the lines again; else stand."""

    def invocation(self, s: PlaySituation) -> bool:
        return True

    def output(self, s: PlaySituation) -> DriveCommand:
        if not s.pose_known:
            return DriveCommand(0.0, 0.0, 0.8, "none", 0.0, False)
        return DriveCommand(0.0, 0.0, 0.0, "none", 0.0, False)


def make_strategy(params: StrategyParams | None = None) -> PriorityArbitrator[PlaySituation, DriveCommand]:
    """The whole tree (see the package docstring)."""
    p = params or StrategyParams()
    return PriorityArbitrator([
        make_stopped(),
        make_game_over(),
        make_own_set_play(p),
        make_opponent_set_play(p),
        make_drop_ball(p),
        make_normal_play(p),
        HoldPosition("HoldPosition"),
    ], name="TribotsStrategy")


class AimMemory:
    """The goal aim chosen last (`PlaySituation.goal_aim` keeps it unless another is clearly
    better)."""

    def __init__(self) -> None:
        self.aim_y: float | None = None


def _params(params: StrategyParams | dict[str, Any] | None) -> StrategyParams:
    if params is None:
        return StrategyParams()
    if isinstance(params, StrategyParams):
        return params
    names = {f.name for f in fields(StrategyParams)}
    unknown = set(params) - names
    if unknown:
        raise ValueError(f"unknown strategy parameters: {', '.join(sorted(unknown))}")
    return replace(StrategyParams(), **params)


class TribotsStrategy(BehaviorComponent):
    """The strategy of the Brainstormers Tribots on the behaviour framework (paper 5), as the
    behaviour component "tribots". ``debug=True`` checks the contracts of 5.1.3 every cycle."""

    def __init__(self, team: str = "blue", number: int = 1, params: StrategyParams | dict[str, Any] | None = None,
                 debug: bool = False) -> None:
        self.team = team
        self.number = number
        self.params = _params(params)
        self.tree: BehaviorTree[PlaySituation, DriveCommand] = BehaviorTree(make_strategy(self.params), debug=debug)
        self.memory = TeamMemory(number, self.params.pass_announce_time)
        self.aim = AimMemory()
        self._last_time: float | None = None
        self._commanded: tuple[float, float, float] | None = None  # team frame, the last command
        self.last_situation: PlaySituation | None = None
        self._trace = DecisionTrace.from_environment(team, number)  # for tuning; off by default

    def situation(self, belief: WorldBelief, context: GameContext) -> PlaySituation:
        """This cycle's situation (and the team memory updated with its messages)."""
        t = belief.time
        dt = 1.0 / 30.0 if self._last_time is None else clip(t - self._last_time, 0.005, 0.1)
        self.memory.update(t, context.messages)
        if self._last_time is not None and t - self._last_time > 0.5:
            self._commanded = None  # a pause: start from the believed motion
        s = PlaySituation(belief, context, dt=dt, min_ball_confidence=self.params.min_ball_confidence,
                          commanded=self._commanded, params=self.params, team=TeamStrategy.from_context(context.strategy),
                          memory=self.memory, aim_memory=self.aim)
        if s.announced_pass_stopped:
            self.memory.forget_pass()  # before anything asks for the pass this cycle
        return s

    def decide(self, belief: WorldBelief, context: GameContext) -> DriveCommand:
        s = self.situation(belief, context)
        self._last_time = belief.time
        self.last_situation = s
        if self._trace is not None:
            self._trace.before(belief, context)
        cmd = self.tree.step(s)
        if self._trace is not None:
            self._trace.after(belief, context, s.phase, self.tree.last_record, cmd)
        if cmd is None:
            cmd = STOP
        # the acceleration limits of the next cycle act on this command (team frame)
        c, sn = math.cos(belief.phi), math.sin(belief.phi)
        self._commanded = (c * cmd.vx - sn * cmd.vy, sn * cmd.vx + c * cmd.vy, cmd.omega)
        return cmd

    def intention_path(self) -> list[str]:
        r = self.tree.last_record
        return list(r.intentions) if r is not None else []

    def behavior_tree(self) -> BehaviorTree[PlaySituation, DriveCommand]:
        return self.tree
