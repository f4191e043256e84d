"""Clearances and escapes in the own half go hard and far up the field, so that a ball that
rolls out goes out in the opponent half (never over the own goal line or a touch line in the
own half); pressed near the opponent goal the captain shoots rather than losing the ball."""

import math

from strategy_helpers import ball, belief, context, decide, holding, mate

from robot_agent.behavior.strategy.common import clear_direction, exit_x
from robot_agent.behavior.strategy.situation import PlaySituation
from shared.geometry import FIELD

_HL, _HW = FIELD.half_length, FIELD.half_width


def test_exit_x_of_a_ball_rolling_to_a_touch_line():
    assert exit_x(-6.0, 0.0, 0.0) == _HL
    assert exit_x(-6.0, _HW - 1.0, math.radians(45.0)) == -6.0 + 1.0


def test_clearance_by_the_touch_line_goes_out_in_the_opponent_half():
    bel = holding(-6.5, -_HW + 0.8, 0.0)
    s = PlaySituation(bel, context("defender_right", number=4))
    a = clear_direction(s, -6.0, -_HW + 0.8, 0.0)
    assert a is not None and math.cos(a) > 0.3
    assert exit_x(-6.0, -_HW + 0.8, a) > 2.0


def test_clearance_goes_round_an_opponent_in_the_way():
    bel = holding(-6.5, 0.0, 0.0, obstacles=[(-4.5, 0.0)])
    s = PlaySituation(bel, context("defender_right", number=4))
    a = clear_direction(s, -6.0, 0.0, 0.0)
    assert a is not None and abs(a) > math.radians(5.0)


def test_captain_clears_hard_by_the_touch_line():
    bel = holding(-7.0, -4.0, math.radians(20.0))
    cmd, path, _ = decide(bel, context("defender_right", number=4))
    assert path[-1] == "ClearBall"
    assert cmd.kick == "flat" and cmd.kick_speed >= 4.5


def test_pressed_in_the_own_half_the_captain_plays_the_ball_far():
    bel = holding(-2.0, 2.0, 0.0, obstacles=[(-1.1, 2.1)])
    cmd, path, _ = decide(bel, context("attacker", strategy={"pass_readiness": 0.0}))
    assert path[-1] == "EscapePressure"
    assert cmd.kick == "flat" and cmd.kick_speed >= 4.5 or cmd.kick == "none"


def test_defender_clears_on_contact_hard():
    # behind the ball, facing up the field, the ball at the mouth: the kick on contact is hard
    bel = belief(-6.6, 1.0, 0.0, b=ball(-6.15, 1.0), mates=[mate(3, -2.0, 1.0, "attacker")])
    cmd, path, _ = decide(bel, context("defender_right", number=4))
    assert path[-1] == "ClearDanger"
    assert cmd.kick == "none" or cmd.kick_speed >= 4.0


def test_pressed_near_the_goal_the_captain_shoots():
    # 6 m out, an opponent pressing from the side: a shot at the free corner, not an escape
    bel = holding(_HL - 6.0, 0.0, 0.0, obstacles=[(_HL - 6.0, 0.9), (_HL - 0.5, 0.0)])
    cmd, path, _ = decide(bel, context("attacker", strategy={"pass_readiness": 0.0}))
    assert path[-1] in ("ShootAtGoal", "ShootNow")
