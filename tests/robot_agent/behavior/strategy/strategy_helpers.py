"""Helpers for the situation tests of the Tribots strategy: a world state and a game context
built from a few numbers, and one debug-mode decision of a fresh (or a given) strategy."""

from __future__ import annotations

import math

from robot_agent.behavior.strategy import TribotsStrategy
from robot_agent.interfaces import BallBelief, GameContext, ObstacleBelief, TeammateInfo, WorldBelief
from robot_agent.referee_state import RefereeState
from shared.geometry import BALL, ROBOT

NO_BALL = BallBelief(0.0, 0.0, BALL.radius, 0.0, 0.0, 0.0, 0.0, 0.1, "none")


def ball(x, y, vx=0.0, vy=0.0):
    return BallBelief(x, y, BALL.radius, vx, vy, 0.0, 0.9, 0.05, "own")


def mate(number, x, y, role="supporter", possession=False):
    return TeammateInfo(number, x, y, 0.0, 0.0, 0.0, role, possession, 0.1)


def belief(x=0.0, y=0.0, phi=0.0, b=NO_BALL, obstacles=(), mates=(), possession=False, t=10.0, v=(0.0, 0.0, 0.0)):
    """The robot at (x, y, phi); obstacles (x, y) of radius 0.25; team-mates are also obstacles
    (as the world model sees them)."""
    obs = [ObstacleBelief(ox, oy, 0.0, 0.0, 0.25) for ox, oy in obstacles]
    obs += [ObstacleBelief(m.x, m.y, 0.0, 0.0, 0.25) for m in mates]
    return WorldBelief(t, x, y, phi, v[0], v[1], v[2], 1.0, False, b, tuple(obs), tuple(mates), possession)


def holding(x=0.0, y=0.0, phi=0.0, **kw):
    """The robot with the ball in its mouth."""
    c, s = math.cos(phi), math.sin(phi)
    return belief(x, y, phi, b=ball(x + ROBOT.mouth_distance * c, y + ROBOT.mouth_distance * s), possession=True, **kw)


def referee(*commands, t=9.9):
    """A referee state after the commands, each "COMMAND" (both) or ("COMMAND", target)."""
    r = RefereeState()
    r.on_command("FIRST_HALF", "both", t)
    for c in commands:
        cmd, target = (c, "both") if isinstance(c, str) else c
        r.on_command(cmd, target, t)
    return r


def running():
    return referee("START")


def context(role="attacker", number=2, ref=None, messages=(), strategy=None):
    return GameContext("blue", number, role=role, referee=ref if ref is not None else running(),
                       messages=list(messages), strategy=dict(strategy or {}))


def decide(bel, ctx, strategy=None):
    """One debug-mode decision (contracts checked): (command, intentions, strategy)."""
    strategy = strategy or TribotsStrategy("blue", ctx.number, debug=True)
    cmd = strategy.decide(bel, ctx)
    return cmd, strategy.intention_path(), strategy


def team_velocity(bel, cmd):
    c, s = math.cos(bel.phi), math.sin(bel.phi)
    return (c * cmd.vx - s * cmd.vy, s * cmd.vx + c * cmd.vy)


def towards(bel, cmd, x, y):
    """The command's team-frame velocity points towards (x, y) (cosine > 0.5)."""
    vx, vy = team_velocity(bel, cmd)
    dx, dy = x - bel.x, y - bel.y
    n = math.hypot(vx, vy) * math.hypot(dx, dy)
    return n > 1e-9 and (vx * dx + vy * dy) / n > 0.5
