"""Helpers for testing skills in situations: beliefs built from a few numbers, one debug-mode
cycle of a skill, and the geometry the tests check commands with (like
`robot_agent.behavior.framework.testing` for arbitrators)."""

from __future__ import annotations

import math

from robot_agent.behavior.framework import BehaviorTree
from robot_agent.behavior.skills.situation import Situation
from robot_agent.interfaces import BallBelief, GameContext, ObstacleBelief, TeammateInfo, WorldBelief
from shared.geometry import BALL

__all__ = ["NO_BALL", "angle_between", "ball", "mate", "sit", "step", "team_velocity"]


def ball(x, y, vx=0.0, vy=0.0, source="own", conf=0.9):
    return BallBelief(x, y, BALL.radius, vx, vy, 0.0, conf if source != "none" else 0.0, 0.1, source)


NO_BALL = ball(0.0, 0.0, source="none")


def sit(x=0.0, y=0.0, phi=0.0, b=NO_BALL, obstacles=(), mates=(), possession=False, v=(0.0, 0.0, 0.0), lost=False, dt=1.0 / 30.0):
    """A situation: the robot (number 2 of blue) at (x, y, phi) moving with team-frame v = (vx, vy, omega)."""
    obs = tuple(ObstacleBelief(ox, oy, 0.0, 0.0, 0.25) for ox, oy in obstacles)
    bel = WorldBelief(1.0, x, y, phi, v[0], v[1], v[2], 0.0 if lost else 1.0, lost, b, obs, tuple(mates), possession)
    return Situation(bel, GameContext("blue", 2, role="attacker"), dt=dt)


def step(skill, s):
    """One cycle of the skill as the root of a debug-mode tree (contracts checked): its command,
    or None when it is not invocable."""
    return BehaviorTree(skill, debug=True).step(s)


def team_velocity(s, cmd):
    """The command's translation in the team frame."""
    c, sn = math.cos(s.belief.phi), math.sin(s.belief.phi)
    return (c * cmd.vx - sn * cmd.vy, sn * cmd.vx + c * cmd.vy)


def mate(number, x, y):
    return TeammateInfo(number, x, y, 0.0, 0.0, 0.0, "supporter", False, 0.1)


def angle_between(a, b):
    return abs((a - b + math.pi) % (2.0 * math.pi) - math.pi)
