"""Set plays of the Tribots strategy, own and opponent, in situations: which behaviour is chosen
and what command comes out."""

import math

import pytest
from strategy_helpers import ball, belief, context, decide, holding, mate, referee, towards

from shared.geometry import FIELD


def test_stopped_stands_still_dribbler_off():
    cmd, path, _ = decide(belief(1.0, 1.0, b=ball(2.0, 1.0)), context(ref=referee("STOP")))
    assert path[-2:] == ["Stopped", "StandStill"]
    assert (cmd.vx, cmd.vy, cmd.omega, cmd.kick, cmd.dribbler) == (0.0, 0.0, 0.0, "none", False)


def test_park_drives_off_the_field():
    bel = belief(-2.0, -3.0, b=ball(0.0, 0.0))
    cmd, path, _ = decide(bel, context(ref=referee("PARK")))
    assert path[-2:] == ["Stopped", "Park"]
    assert towards(bel, cmd, -1.0 - 1.2, -FIELD.half_width - 0.6)


def test_game_over_stands_still():
    cmd, path, _ = decide(belief(b=ball(1.0, 0.0)), context(ref=referee("END_GAME")))
    assert path[-1] == "StandStillAfterGame" and cmd.vx == cmd.vy == cmd.omega == 0.0


# --- own set plays -----------------------------------------------------------------------------


@pytest.mark.parametrize("command", ["FREEKICK", "GOALKICK", "CORNER", "THROWIN"])
def test_own_set_piece_taker_goes_behind_the_ball(command):
    bel = belief(0.0, 0.0, b=ball(3.0, -5.75))
    cmd, path, _ = decide(bel, context("attacker", ref=referee((command, "own"))))
    assert path[-2:] == ["OwnSetPlay", "PrepareSetPiece"]
    assert towards(bel, cmd, 3.0, -5.75)


def test_own_set_piece_others_keep_out_of_the_takers_way():
    bel = belief(2.5, -5.0, b=ball(3.0, -5.75), mates=[mate(3, 0.0, 0.0, "attacker")])
    cmd, path, strat = decide(bel, context("supporter", number=4, ref=referee(("THROWIN", "own"))))
    assert path[-1] == "SupportSetPlay"
    s = strat.last_situation
    assert math.hypot(bel.x - 3.0, bel.y + 5.75) < 2.0 and not towards(bel, cmd, 3.0, -5.75)
    assert s is not None and not s.taker


def test_own_kickoff_others_stay_in_the_own_half():
    bel = belief(-3.0, 2.0, b=ball(0.0, 0.0), mates=[mate(3, -0.5, 0.0, "attacker")])
    cmd, path, _ = decide(bel, context("defender_left", number=4, ref=referee(("KICKOFF", "own"))))
    assert path[-1] == "KickoffPosition"
    assert towards(bel, cmd, -4.0, 2.0)


def test_own_set_piece_after_start_the_taker_takes_the_ball():
    bel = belief(2.5, -5.75, phi=0.0, b=ball(3.0, -5.75))
    cmd, path, _ = decide(bel, context("attacker", ref=referee(("THROWIN", "own"), "START")))
    assert path[-3:] == ["TakeOwnSetPiece", "TakeSetPiece", "GetSetPieceBall"]
    assert cmd.dribbler


def test_own_set_piece_with_the_ball_it_is_played_once_aimed():
    ref = referee(("FREEKICK", "own"), "START")
    # the ball in the mouth, facing a corner of the goal from 4 m: a shot
    bel = holding(5.0, 0.0, math.atan2(0.6, FIELD.half_length - 5.0))
    cmd, path, strat = decide(bel, context("attacker", ref=ref))
    assert path[-1] == "PlaySetPiece"
    assert cmd.kick == "flat" and cmd.kick_speed == pytest.approx(7.0)
    # then: the taker does not touch the ball again (double touch)
    after = belief(5.0, 0.0, 0.0, b=ball(6.5, 0.0, 5.0, 0.0), t=10.1)
    cmd2, path2, _ = decide(after, context("attacker", ref=ref), strat)
    assert path2[-1] == "WaitAfterSetPiece" and cmd2.kick == "none"


def test_own_set_piece_ball_released_before_the_set_piece_time_runs_out():
    ref = referee(("FREEKICK", "own"), "START", t=0.0)
    bel = holding(-2.0, 1.0, 2.0, t=5.0)  # 5 s after START, facing the own half's side
    cmd, path, _ = decide(bel, context("attacker", ref=ref))
    assert path[-1] == "ReleaseBall"
    assert cmd.kick == "flat"


def test_own_penalty_keeps_the_chosen_corner():
    ref = referee(("PENALTY", "own"), "START")
    keeper_right = [(FIELD.half_length - 0.3, -0.4)]
    bel = belief(5.4, 0.0, 0.0, b=ball(6.0, 0.0), obstacles=keeper_right)
    _, path, strat = decide(bel, context("attacker", ref=ref))
    assert path[-2:] == ["PenaltyKick", "ShootLeftCorner"]
    # the keeper moves to the left: the choice stays (finish plan, eq. 7)
    bel2 = belief(5.45, 0.0, 0.0, b=ball(6.0, 0.0), obstacles=[(FIELD.half_length - 0.3, 0.5)], t=10.03)
    _, path2, _ = decide(bel2, context("attacker", ref=ref), strat)
    assert path2[-1] == "ShootLeftCorner"
    # a fresh decision with the keeper on the left would choose the right corner
    _, path3, _ = decide(bel2, context("attacker", ref=ref))
    assert path3[-1] == "ShootRightCorner"


def test_own_penalty_with_the_ball_shoots_at_the_corner():
    ref = referee(("PENALTY", "own"), "START")
    phi = math.atan2(0.7, FIELD.half_length - 6.0)
    bel = holding(6.0, 0.0, phi, obstacles=[(FIELD.half_length - 0.3, -0.4)])
    cmd, path, _ = decide(bel, context("attacker", ref=ref))
    assert path[-1] == "ShootLeftCorner" and cmd.kick == "flat" and cmd.kick_speed == pytest.approx(7.0)


def test_penalty_others_wait_behind_the_ball():
    ref = referee(("PENALTY", "own"))
    bel = belief(5.0, 2.0, b=ball(6.0, 0.0), mates=[mate(3, 5.5, 0.0, "attacker")])
    cmd, path, _ = decide(bel, context("supporter", number=4, ref=ref))
    assert path[-1] == "PenaltyPosition"
    assert towards(bel, cmd, 2.0, bel.y)


# --- opponent set plays -------------------------------------------------------------------------


@pytest.mark.parametrize("command", ["FREEKICK", "GOALKICK", "CORNER", "THROWIN"])
def test_opponent_set_piece_keeps_the_distance(command):
    bx, by = -3.0, 0.0
    bel = belief(-2.0, 0.5, b=ball(bx, by), mates=[mate(3, 2.0, 2.0, "attacker")])
    cmd, path, _ = decide(bel, context("defender_left", number=4, ref=referee((command, "opponent"))))
    assert path[-2:] == ["OpponentSetPlay", "KeepDistance"]
    # it stands 1.1 m from the ball: it must get out to 2 m + margin
    assert not towards(bel, cmd, bx, by)


def test_opponent_set_piece_position_is_outside_the_circle():
    from robot_agent.behavior.strategy.common import keep_outside

    x, y = keep_outside(-2.0, 0.5, (-3.0, 0.0, 2.4))
    assert math.hypot(x + 3.0, y) == pytest.approx(2.4)


def test_opponent_kickoff_defence_in_the_own_half_out_of_the_circle():
    bel = belief(-1.0, 0.5, b=ball(0.0, 0.0), mates=[mate(3, -3.0, 0.0, "attacker")])
    cmd, path, _ = decide(bel, context("supporter", number=4, ref=referee(("KICKOFF", "opponent"))))
    assert path[-1] == "KickoffDefence"
    assert not towards(bel, cmd, 0.0, 0.0)


def test_opponent_penalty_keeper_on_the_goal_line():
    bel = belief(-8.0, 0.5, phi=0.0, b=ball(-6.0, 0.0))
    cmd, path, _ = decide(bel, context("goalkeeper", number=1, ref=referee(("PENALTY", "opponent"))))
    assert path[-1] == "KeepGoalAtOpponentSetPlay"
    assert towards(bel, cmd, -FIELD.half_length + 0.25, 0.0)


def test_drop_ball_contest_outside_the_distance():
    bel = belief(2.0, 1.5, b=ball(1.0, 1.0))
    cmd, path, strat = decide(bel, context("attacker", ref=referee("DROP_BALL")))
    assert path[-1] == "DropBallContest"
    # its place: behind the ball on the way from the own goal, outside 1 m (+ margin)
    s = strat.last_situation
    assert s.keep_off[2] >= 1.0
    assert towards(bel, cmd, 1.0 - 1.4, 1.0)


def test_drop_ball_others_take_positions():
    bel = belief(-3.0, -2.0, b=ball(1.0, 1.0), mates=[mate(3, 0.5, 1.0, "attacker")])
    _, path, _ = decide(bel, context("defender_right", number=4, ref=referee("DROP_BALL")))
    assert path[-1] == "DropBallPosition"


def test_drop_ball_after_start_the_game_runs():
    bel = belief(0.0, 1.0, b=ball(1.0, 1.0))
    _, path, _ = decide(bel, context("attacker", ref=referee("DROP_BALL", "START")))
    assert "NormalPlay" in path
