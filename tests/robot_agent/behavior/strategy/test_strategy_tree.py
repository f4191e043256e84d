"""The Tribots strategy as a whole: registered as the behaviour "tribots", its tree renders, and a
debug-mode run over a few hundred varied situations (every referee phase and set piece, every
role, messages, strategy parameters, lost poses, unknown balls) never breaks a contract of 5.1.3
and always gives a finite command."""

import math
import random

import pytest
from strategy_helpers import ball

from robot_agent import components
from robot_agent.behavior.framework import BehaviorTree, walk
from robot_agent.behavior.strategy import TribotsStrategy
from robot_agent.interfaces import STOP, BallBelief, GameContext, ObstacleBelief, TeammateInfo, WorldBelief
from robot_agent.referee_state import RefereeState
from shared.geometry import BALL

ROLES = ["goalkeeper", "attacker", "supporter", "defender_left", "defender_right", "defender", "unknown"]
COMMANDS = [("START", "both"), ("STOP", "both"), ("KICKOFF", "own"), ("KICKOFF", "opponent"), ("FREEKICK", "own"),
            ("FREEKICK", "opponent"), ("GOALKICK", "own"), ("GOALKICK", "opponent"), ("CORNER", "own"),
            ("CORNER", "opponent"), ("THROWIN", "own"), ("THROWIN", "opponent"), ("PENALTY", "own"),
            ("PENALTY", "opponent"), ("DROP_BALL", "both"), ("PARK", "both"), ("END_GAME", "both"), ("FIRST_HALF", "both")]


def test_registered_as_tribots():
    b = components.create("behavior", "tribots", team="yellow", number=3)
    assert isinstance(b, TribotsStrategy)
    assert isinstance(b.behavior_tree(), BehaviorTree)
    assert b.intention_path() == []


def test_the_tree_renders_with_the_active_path():
    from strategy_helpers import belief, context, decide

    _, path, strat = decide(belief(-2.0, 0.0, b=ball(1.0, 0.5)), context("attacker"))
    text = strat.behavior_tree().render()
    assert "TribotsStrategy (highest priority first)" in text
    assert "[+] NormalPlay" in text and "PenaltyKick (finish plan)" in text
    names = [b.name for b in walk(strat.behavior_tree().root)]
    assert len(names) >= 70


def test_unknown_parameters_are_refused():
    with pytest.raises(ValueError):
        TribotsStrategy(params={"no_such_parameter": 1.0})
    assert TribotsStrategy(params={"shoot_distance": 7.0}).params.shoot_distance == 7.0


def _random_situation(rng: random.Random, t: float, number: int, ref: RefereeState):
    x, y, phi = rng.uniform(-9.0, 9.0), rng.uniform(-6.0, 6.0), rng.uniform(-math.pi, math.pi)
    if rng.random() < 0.3:  # the ball at or in the mouth
        bx, by = x + 0.33 * math.cos(phi), y + 0.33 * math.sin(phi)
    else:
        bx, by = rng.uniform(-9.5, 9.5), rng.uniform(-6.5, 6.5)
    source = rng.choice(["own", "own", "team", "none"])
    moving = rng.random() < 0.5
    b = BallBelief(bx, by, BALL.radius, rng.uniform(-4, 4) if moving else 0.0, rng.uniform(-4, 4) if moving else 0.0, 0.0,
                   0.9 if source != "none" else 0.0, 0.1, source)
    obstacles = tuple(ObstacleBelief(rng.uniform(-9, 9), rng.uniform(-6, 6), 0.0, 0.0, 0.25) for _ in range(rng.randint(0, 9)))
    mates = tuple(TeammateInfo(m, rng.uniform(-9, 9), rng.uniform(-6, 6), 0.0, 0.0, 0.0, rng.choice(ROLES), rng.random() < 0.1, 0.2)
                  for m in range(1, 6) if m != number and rng.random() < 0.8)
    bel = WorldBelief(t, x, y, phi, rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), 1.0, rng.random() < 0.03, b,
                      obstacles, mates, rng.random() < 0.2)
    messages = []
    if rng.random() < 0.1:
        messages.append((rng.randint(1, 5), rng.choice([f"pass {number} 1.0 2.0", "pass 3 0 0", "pass_off", "setplay_taken", "x"])))
    strategy = rng.choice([{}, {"pass_readiness": rng.random(), "aggressiveness": rng.random(), "defensive_line": rng.uniform(-6, 2)}])
    ctx = GameContext("blue", number, role=rng.choice(ROLES), referee=ref, messages=messages, strategy=strategy)
    return bel, ctx


def test_debug_run_over_varied_situations_keeps_the_contracts():
    rng = random.Random(4)
    robots = {n: (TribotsStrategy("blue", n, debug=True), RefereeState()) for n in range(1, 6)}
    t = 0.0
    leaves = set()
    for _ in range(600):
        t += 1.0 / 30.0
        n = rng.randint(1, 5)
        strat, ref = robots[n]
        if rng.random() < 0.05:
            ref.on_command(*rng.choice(COMMANDS), t)
        if rng.random() < 0.05:
            ref.on_command("START", "both", t)
        bel, ctx = _random_situation(rng, t, n, ref)
        ref.update(t, bel.ball)
        cmd = strat.decide(bel, ctx)  # raises ContractViolation on a broken promise
        assert all(math.isfinite(v) for v in (cmd.vx, cmd.vy, cmd.omega, cmd.kick_speed))
        assert cmd.kick in ("none", "flat", "chip")
        assert cmd is STOP or strat.intention_path()[0] == "TribotsStrategy"
        leaves.add(strat.intention_path()[-1])
    assert len(leaves) >= 25  # the run visited much of the tree
