"""Clearances and escapes deep in the own half go hard and far up the field, so that a ball that
rolls out goes out in the opponent half (never over the own goal line or a touch line in the
own half); farther up, a pressed captain plays the ball forward on a way the opponents cannot
step into; pressed near the opponent goal it shoots rather than losing the ball."""

import math

import pytest
from strategy_helpers import ball, belief, context, decide, holding, mate

from robot_agent.behavior.strategy.ball_play import EscapePressure
from robot_agent.behavior.strategy.common import clear_direction, exit_x, free_direction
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


def test_pressed_deep_in_the_own_half_the_captain_plays_the_ball_far():
    bel = holding(-4.5, 2.0, 0.0, obstacles=[(-3.6, 2.1)])
    ctx = context("attacker", strategy={"pass_readiness": 0.0})
    cmd, path, _ = decide(bel, ctx)
    assert path[-1] == "EscapePressure"
    assert cmd.kick == "flat" and cmd.kick_speed >= 4.5 or cmd.kick == "none"
    heading, speed = EscapePressure().direction(PlaySituation(bel, ctx))
    assert speed < 0.0 and math.cos(heading) > 0.3  # hard (`clear_kick`), up the field


def test_pressed_in_midfield_the_captain_plays_the_ball_past_the_presser_out_of_its_reach():
    # short of `HARD_X` the ball went hard and far to the opponents; here it is played forward
    # on a way the presser 0.9 m ahead, a little to the left, cannot step into
    bel = holding(-2.0, 2.0, 0.0, obstacles=[(-1.1, 2.1)])
    ctx = context("attacker", strategy={"pass_readiness": 0.0})
    cmd, path, _ = decide(bel, ctx)
    assert path[-1] == "EscapePressure"
    heading, speed = EscapePressure().direction(PlaySituation(bel, ctx))
    assert 0.0 < speed <= PlaySituation(bel, ctx).params.forward_kick_speed
    assert heading < -math.radians(45.0) and math.cos(heading) > 0.15  # away from the presser, still forward


def test_a_free_way_forward_passes_the_opponents_out_of_their_reach():
    # an opponent 1 m ahead, 0.3 m to the left: the nearest way 25 degrees right is clear of
    # its body but within its reach at 3.5 m/s (`block_margin`); with the margin asked, 50
    bel = holding(0.0, 0.0, 0.0, obstacles=[(1.0, 0.3)])
    s = PlaySituation(bel, context("attacker"))
    mx, my = s.mouth
    near, _ = free_direction(s, mx, my, 0.0, 0.0)
    far, _ = free_direction(s, mx, my, 0.0, 0.0, block=(3.5, 0.0))
    assert math.degrees(near) == pytest.approx(-25.0) and math.degrees(far) == pytest.approx(-50.0)
    assert s.block_margin((mx, my), (mx + 2.5 * math.cos(near), my + 2.5 * math.sin(near)), 3.5) < 0.0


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
