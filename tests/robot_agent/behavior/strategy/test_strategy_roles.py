"""Roles of normal play and the 5.3 behaviours of the Tribots strategy in situations; a role
change is followed at once; strategy parameters change decisions."""

import math

import pytest
from strategy_helpers import NO_BALL, ball, belief, context, decide, holding, mate, towards

from robot_agent.behavior.strategy import TribotsStrategy
from robot_agent.behavior.strategy.formation import block_place
from robot_agent.behavior.strategy.roles import LeaveBallToKeeper
from shared.geometry import FIELD, ROBOT


def test_goalkeeper_keeps_the_goal_on_the_way_to_the_ball():
    bel = belief(-8.4, 1.0, phi=math.atan2(-1.0, 3.4), b=ball(-5.0, 0.0))
    cmd, path, _ = decide(bel, context("goalkeeper", number=1))
    assert path[-2:] == ["Goalkeeper", "KeepGoal"]
    assert towards(bel, cmd, -8.4, 0.0)


def test_goalkeeper_saves_a_shot():
    bel = belief(-8.4, 0.0, b=ball(-4.0, 0.0, -5.0, -0.6))
    cmd, path, _ = decide(bel, context("goalkeeper", number=1))
    assert path[-1] == "SaveShot"
    assert cmd.vy < 0.0  # to where the ball crosses its line


def test_goalkeeper_turns_to_the_ball_for_both_cameras():
    """5.3: the ball 90 degrees to the left: the keeper turns left so that the perspective
    camera sees it as well."""
    bel = belief(-8.4, 0.0, phi=0.0, b=ball(-8.0, 3.0))
    cmd, path, _ = decide(bel, context("goalkeeper", number=1))
    assert path[-1] == "FaceBallForStereo"
    assert cmd.omega > 0.0 and abs(cmd.vx) < 0.2 and abs(cmd.vy) < 0.2


def test_goalkeeper_scans_left_and_right_without_the_ball():
    """5.3: turning left and right so that the ball is not hidden in a dead angle."""
    strat = TribotsStrategy("blue", 1, debug=True)
    headings = []
    for k in range(4):
        t = 10.0 + k * 1.0  # a quarter of the scan period apart
        bel = belief(-8.4, 0.0, phi=0.0, b=NO_BALL, t=t)
        cmd, path, _ = decide(bel, context("goalkeeper", number=1), strat)
        assert path[-1] == "ScanForBall"
        headings.append(cmd.omega)
    assert max(headings) > 0.0 > min(headings)


@pytest.mark.parametrize("role", ["attacker", "supporter", "defender_left", "defender_right", "defender"])
def test_field_players_spread_out_when_nobody_knows_the_ball(role):
    """5.3: every field role has its own spot, and turns to look for the ball."""
    from robot_agent.behavior.strategy.perception import SPREAD

    bel = belief(0.0, 0.0, b=NO_BALL)
    cmd, path, _ = decide(bel, context(role, number=3))
    assert path[-1] == "SpreadOut"
    assert cmd.omega > 0.0
    spot = SPREAD[role]
    assert towards(bel, cmd, *spot)


def test_spread_spots_cover_the_field():
    from robot_agent.behavior.strategy.perception import SPREAD

    xs = sorted(x for x, _ in SPREAD.values())
    assert xs[0] < -3.0 and xs[-1] > 2.0


def test_attacker_goes_for_the_ball():
    bel = belief(-2.0, 0.0, b=ball(1.0, 0.5))
    cmd, path, _ = decide(bel, context("attacker"))
    assert path[-3:-1] == ["Attacker", "GoForBall"]
    assert towards(bel, cmd, 1.0, 0.5) or math.hypot(cmd.vx, cmd.vy) > 0.0


def test_attacker_shoots_on_contact_near_the_goal():
    bel = belief(5.0, 0.0, 0.0, b=ball(5.45, 0.0))
    _, path, _ = decide(bel, context("attacker"))
    assert path[-1] == "ShootOnContact"


def test_attacker_kicks_the_ball_past_a_contesting_opponent():
    bel = belief(-3.0, 0.0, 0.0, b=ball(-2.5, 0.0), obstacles=[(-2.0, 0.1)])
    _, path, _ = decide(bel, context("attacker"))
    assert path[-1] == "KickPastOpponent"


def test_attacker_does_not_take_the_ball_from_the_captain():
    bel = belief(2.0, 2.0, b=ball(1.0, 0.0), mates=[mate(3, 0.7, 0.0, "supporter", possession=True)])
    cmd, path, _ = decide(bel, context("attacker"))
    assert path[-1] == "OfferForPass"


def test_captain_shoots_when_the_heading_scores():
    # the keeper on its goal line at the far side: no chip drops in behind it, the flat shot at
    # the open side beats it
    bel = holding(5.0, 0.0, math.atan2(0.6, FIELD.half_length - 5.0), obstacles=[(FIELD.half_length - 0.3, -0.4)])
    cmd, path, _ = decide(bel, context("attacker"))
    assert path[-2:] == ["Captain", "ShootNow"]
    assert cmd.kick == "flat" and cmd.kick_speed == pytest.approx(7.0)


def test_captain_chips_over_the_keeper_in_front_of_its_goal():
    # 3.5 m out facing the goal, the keeper on the line of the shot 0.6 m out: a flat shot
    # meets it, a chip drops behind it
    hl = FIELD.half_length
    bel = holding(hl - 3.5 - ROBOT.mouth_distance, 0.2, 0.0, obstacles=[(hl - 0.6, 0.15)])
    cmd, path, _ = decide(bel, context("attacker"))
    assert path[-2:] == ["Captain", "ChipOverKeeper"]
    assert cmd.kick == "chip" and 5.5 < cmd.kick_speed <= 7.0


def test_captain_turns_to_chip_when_facing_past_the_goal():
    # facing the touch line 3.8 m out: it turns with the ball towards the goal (right turn)
    hl = FIELD.half_length
    bel = holding(hl - 3.8, 0.5, 1.2, obstacles=[(hl - 0.6, 0.1)])
    cmd, path, _ = decide(bel, context("attacker", strategy={"pass_readiness": 0.0}))
    assert path[-2:] == ["Captain", "TurnToChip"]
    assert cmd.kick == "none" and cmd.dribbler and cmd.omega < 0.0


def test_captain_dribbles_on_while_the_way_is_free():
    bel = holding(-4.0, 1.0, 0.0, mates=[mate(3, 1.0, 2.5, "supporter")])
    cmd, path, _ = decide(bel, context("attacker", strategy={"pass_readiness": 1.0}))
    assert path[-2:] == ["Captain", "DribbleOnFreeWay"] and cmd.dribbler and cmd.vx >= 0.0 and cmd.kick == "none"


def test_captain_dribbles_towards_the_goal_from_far():
    # an opponent 2 m ahead (not pressing): the way is not free, but there is nothing better
    bel = holding(-4.0, 1.0, 0.0, obstacles=[(-2.6, 1.0)])
    cmd, path, _ = decide(bel, context("attacker", strategy={"pass_readiness": 0.0}))
    assert path[-1] == "DribbleTowardsGoal" and cmd.dribbler and cmd.vx >= 0.0


def test_captain_clears_the_ball_in_the_own_danger_zone():
    bel = holding(-7.0, 1.0, 0.0)
    cmd, path, _ = decide(bel, context("defender_left", number=4))
    assert path[-1] == "ClearBall"
    assert cmd.kick == "flat"


def test_supporter_supports_ahead_and_across():
    bel = belief(-1.0, -3.0, b=ball(-2.0, 2.0), mates=[mate(3, -2.5, 2.0, "attacker")])
    _, path, _ = decide(bel, context("supporter", number=4))
    assert path[-1] == "Support"


def test_supporter_waits_for_rebounds_in_the_opponent_half():
    bel = belief(4.0, -2.0, b=ball(3.0, 2.0), mates=[mate(3, 2.5, 2.0, "attacker")])
    _, path, _ = decide(bel, context("supporter", number=4))
    assert path[-1] == "WaitForRebound"


def test_two_supporters_take_different_places():
    """The offensive formation has two supporters: the first across from the ball (for rebounds
    by the goal once the ball is in the opponent half), the second (the higher number) on the
    ball's side, behind the ball for the second ball (5 m out from the goal line at most), or farther up the field
    as an outlet while the ball is in the own half."""
    from robot_agent.behavior.strategy.formation import second_supporter, support_place

    for b in (ball(6.5, 1.0), ball(3.0, 2.0), ball(-3.0, 2.0)):
        places = {}
        for me, other in ((3, 5), (5, 3)):
            bel = belief(0.0, 0.0, b=b, mates=[mate(2, b.x - 0.5, b.y, "attacker"), mate(other, 1.0, -1.0, "supporter")])
            s = TribotsStrategy("blue", me).situation(bel, context("supporter", number=me))
            assert second_supporter(s) == (me == 5)
            places[me] = support_place(s)
        (x1, y1), (x2, y2) = places[3], places[5]
        assert y1 * b.y < 0.0 < y2 * b.y, places  # across from the ball, and on its side
        assert math.hypot(x1 - x2, y1 - y2) > 3.0, places
        if b.x > 0.0:  # behind the ball for the second ball, outside the penalty area
            assert x2 < b.x and x2 <= FIELD.half_length - FIELD.penalty_area_depth, places
        else:  # an outlet ahead of the ball
            assert x2 > b.x + 3.0, places


def test_defender_blocks_the_line_to_the_goal():
    bel = belief(-6.0, 0.0, b=ball(-1.0, 1.0), mates=[mate(3, -1.5, 1.0, "attacker")])
    _, path, _ = decide(bel, context("defender_left", number=4))
    assert path[-1] == "BlockShotLine"


def test_defender_marks_an_opponent_on_the_other_side():
    bel = belief(-6.0, 1.0, b=ball(-3.0, -3.0), obstacles=[(-5.0, 2.5)], mates=[mate(3, -3.5, -3.0, "attacker")])
    cmd, path, _ = decide(bel, context("defender_left", number=4))
    assert path[-1] == "MarkOpponent"


def test_defender_clears_a_ball_in_the_danger_zone():
    bel = belief(-6.0, 0.0, b=ball(-6.5, 1.0), mates=[mate(3, -2.0, 1.0, "attacker")])
    _, path, _ = decide(bel, context("defender_right", number=4))
    assert path[-1] == "ClearDanger"


def test_unknown_role_plays_as_a_defender():
    bel = belief(-6.0, 0.0, b=ball(-1.0, 1.0), mates=[mate(3, -1.5, 1.0, "attacker")])
    _, path, _ = decide(bel, context("libero", number=4))
    assert "Defender" in path


def test_a_role_change_is_followed_at_once():
    strat = TribotsStrategy("blue", 4, debug=True)
    bel = belief(-6.0, 0.0, b=ball(-1.0, 1.0), mates=[mate(3, -1.5, 1.0, "attacker")])
    _, path, _ = decide(bel, context("defender_left", number=4), strat)
    assert "Defender" in path
    _, path, _ = decide(bel, context("attacker", number=4), strat)
    assert "Attacker" in path
    record = strat.behavior_tree().last_record
    assert "Defender" in record.lost and "Attacker" in record.gained


def test_defensive_line_holds_the_defenders_back():
    from robot_agent.behavior.strategy.params import TeamStrategy
    from robot_agent.behavior.strategy.situation import PlaySituation
    from robot_agent.interfaces import GameContext

    bel = belief(-5.0, 0.0, b=ball(4.0, 0.0))
    deep = PlaySituation(bel, GameContext("blue", 4), team=TeamStrategy(defensive_line=-5.0))
    high = PlaySituation(bel, GameContext("blue", 4), team=TeamStrategy(defensive_line=0.0))
    assert block_place(deep, 4.0, 0.0, 1.0)[0] <= -5.0 + 1e-9
    assert block_place(high, 4.0, 0.0, 1.0)[0] > -5.0


def test_aggressiveness_makes_the_supporter_press():
    opp_ball = dict(b=ball(-2.0, 0.0), obstacles=[(-1.6, 0.0)], mates=[mate(3, -3.0, 0.0, "attacker")])
    bel = belief(-4.5, 1.5, **opp_ball)
    _, calm, _ = decide(bel, context("supporter", number=4, strategy={"aggressiveness": 0.2}))
    _, eager, _ = decide(bel, context("supporter", number=4, strategy={"aggressiveness": 1.0}))
    assert calm[-1] != "PressBall" and eager[-1] == "PressBall"


def _lay_off_situation(robot=(4.3, 2.0), phi=0.0, t=10.0):
    """The ball at (5, 2), two opponents wall off the goal from it; the supporter stands free
    at (7, -1) with a clear shot."""
    return belief(robot[0], robot[1], phi, b=ball(5.0, 2.0), obstacles=[(6.5, 1.5), (6.5, 1.0)],
                  mates=[mate(3, 7.0, -1.0, "supporter")], t=t)


def test_attacker_without_a_shot_lays_the_ball_off_to_a_mate_with_one():
    bel = _lay_off_situation()
    _, path, _ = decide(bel, context("attacker"))
    assert path[-3:] == ["Attacker", "GoForBall", "LayOffToScorer"]


def test_lay_off_is_kicked_on_contact_dosed_to_the_mate():
    from shared.geometry import ROBOT

    a = math.atan2(-1.0 - 2.0, 7.0 - 5.0)
    d = ROBOT.mouth_distance + 0.12  # just short of the mouth
    bel = _lay_off_situation(robot=(5.0 - d * math.cos(a), 2.0 - d * math.sin(a)), phi=a)
    cmd, path, _ = decide(bel, context("attacker"))
    assert path[-1] == "LayOffToScorer"
    assert cmd.kick == "flat"
    assert 1.5 < cmd.kick_speed < 3.0  # arrives slowly, 3.6 m away


def test_no_lay_off_without_a_mate_near_the_goal():
    bel = belief(4.3, 2.0, 0.0, b=ball(5.0, 2.0), obstacles=[(6.5, 1.5), (6.5, 1.0)],
                 mates=[mate(3, 1.0, -1.0, "supporter")])
    _, path, _ = decide(bel, context("attacker"))
    assert path[-1] != "LayOffToScorer"


def test_supporter_pushes_up_for_rebounds_while_a_mate_dribbles_in_the_opponent_half():
    bel = belief(0.0, -2.0, b=ball(3.0, 1.0), mates=[mate(3, 2.7, 1.0, "attacker", possession=True)])
    cmd, path, _ = decide(bel, context("supporter", number=4))
    assert path[-1] == "WaitForRebound"
    assert towards(bel, cmd, FIELD.half_length - 2.8, -1.8)  # up the field, the far side


def test_supporter_offers_for_a_pass_while_a_mate_has_the_ball_in_the_own_half():
    bel = belief(-3.0, -2.0, b=ball(-2.0, 1.0), mates=[mate(3, -2.3, 1.0, "attacker", possession=True)])
    _, path, _ = decide(bel, context("supporter", number=4))
    assert path[-1] == "OfferForPass"


def test_attacker_keeps_a_contested_ball_when_the_way_to_the_goal_is_open():
    # the opponent at the ball stands beside it, not in the way to the goal: take the ball
    bel = belief(-3.0, 0.0, 0.0, b=ball(-2.5, 0.0), obstacles=[(-2.5, 0.8)])
    _, path, _ = decide(bel, context("attacker"))
    assert path[-1] == "TakeBallToGoal"


def test_defender_goal_side_of_an_opponents_ball_in_the_own_half_tackles():
    """An opponent dribbles at (-3, 0.5) towards the own goal; the defender is 1.5 m goal side
    of the ball, the nearest defender: it goes for the ball head-on."""
    bel = belief(-4.5, 0.3, phi=0.0, b=ball(-3.0, 0.5, -1.5, 0.0), obstacles=[(-2.6, 0.5)],
                 mates=[mate(3, -1.0, 1.0, "attacker"), mate(5, -6.0, -2.0, "defender_right")])
    cmd, path, _ = decide(bel, context("defender_left", number=4))
    assert "Tackle" in path
    assert towards(bel, cmd, -3.0, 0.5)


def test_defender_does_not_tackle_from_the_wrong_side_or_far():
    # the defender is up the field of the ball: it does not chase it from behind
    bel = belief(-1.5, 0.5, b=ball(-3.0, 0.5, -1.5, 0.0), obstacles=[(-2.6, 0.5)], mates=[mate(3, -1.0, 1.0, "attacker")])
    _, path, _ = decide(bel, context("defender_left", number=4))
    assert "Tackle" not in path
    # another defender is nearer to the ball
    bel = belief(-6.5, 0.3, b=ball(-3.0, 0.5, -1.5, 0.0), obstacles=[(-2.6, 0.5)],
                 mates=[mate(3, -1.0, 1.0, "attacker"), mate(5, -4.0, 0.0, "defender_right")])
    _, path, _ = decide(bel, context("defender_left", number=4))
    assert "Tackle" not in path


def test_goalkeeper_goes_to_the_post_a_slow_ball_from_far_rolls_to():
    """A slow ball from 8 m that will still reach the goal, at the left post: the keeper moves
    there (on the line to the ball it would stand near the centre); one that stops short of the
    line leaves it keeping the goal."""
    # 7.8 m from the keeper's line, 2.65 m/s: it would roll 8.8 m at 0.4 m/s^2 and crosses the
    # line at y = +0.8
    reach = belief(-8.4, 0.0, b=ball(-0.6, -1.4, -2.55, 0.72))
    cmd, path, _ = decide(reach, context("goalkeeper", number=1))
    assert path[-1] == "SaveShot"
    assert cmd.vy > 0.0
    short = belief(-8.4, 0.0, b=ball(-0.6, -1.4, -1.5, 0.42))  # stops after 3 m
    _, path, _ = decide(short, context("goalkeeper", number=1))
    assert path[-1] != "SaveShot"


def test_goalkeeper_saving_brakes_late():
    """0.4 m from where a shot crosses its line, at 1.3 m/s: the keeper speeds up (it brakes at
    4 m/s^2, late; braking at the 2 m/s^2 of its positioning it would hold 1.26 m/s)."""
    bel = belief(-8.4, 0.4, b=ball(-4.0, 0.0, -6.0, 1.09), v=(0.0, 1.3, 0.0))  # crosses at y = +0.8
    cmd, path, _ = decide(bel, context("goalkeeper", number=1))
    assert path[-1] == "SaveShot"
    assert cmd.vy > 1.35


def test_goalkeeper_goes_to_where_a_ball_rolling_across_the_goal_crosses_its_line():
    """A slow ball from beside the goal near the goal line (as in a tournament goal, from
    (-7.2, 3.5)), rolling across the goal mouth with little x velocity (0.28 m/s, under the
    0.3 m/s a save once needed): the keeper, at the near post on the line to the ball, moves to
    where the ball crosses its line; a ball rolling away from the goal line leaves it keeping
    the goal."""
    across = belief(-8.73, 0.53, b=ball(-8.0, 2.0, -0.28, -1.5))  # crosses x = -8.4 at y = -0.14
    cmd, path, _ = decide(across, context("goalkeeper", number=1))
    assert path[-1] == "SaveShot"
    assert towards(across, cmd, -8.4, -0.14)
    away = belief(-8.73, 0.53, b=ball(-8.0, 2.0, 0.2, -1.5))
    _, path, _ = decide(away, context("goalkeeper", number=1))
    assert path[-1] != "SaveShot"


def test_goalkeeper_meets_a_ball_already_inside_its_line_on_the_last_line():
    """A ball between the keeper's line and the goal line rolling into the goal: the keeper goes
    to where it crosses the line just in front of the goal line."""
    bel = belief(-8.4, 0.8, b=ball(-8.5, 2.0, -0.3, -1.5))  # crosses x = -8.7 at y = +1.0
    cmd, path, _ = decide(bel, context("goalkeeper", number=1))
    assert path[-1] == "SaveShot"
    assert towards(bel, cmd, -8.7, 1.0)


def test_goalkeeper_lets_a_ball_coming_steeply_across_the_mouth_wide_of_the_far_post_pass():
    """A ball from the right coming across the goal mouth that crosses the keeper's line in
    front of the goal (y = +0.88) but the goal line wide of the far post (y = +1.6): no save (a
    keeper that went for it there deflected such balls in, in a tournament game and in the
    keeper_wide drill); the same ball a little flatter goes in (y = +0.7) and is saved."""
    wide = belief(-8.4, 0.0, b=ball(-6.0, -2.0, -2.0, 2.4))
    _, path, _ = decide(wide, context("goalkeeper", number=1))
    assert path[-1] != "SaveShot"
    inside = belief(-8.4, 0.0, b=ball(-6.0, -2.0, -2.0, 1.8))
    cmd, path, _ = decide(inside, context("goalkeeper", number=1))
    assert path[-1] == "SaveShot"
    assert cmd.vy > 0.0


def test_a_field_player_behind_a_ball_rolling_into_the_own_goal_leaves_it_to_the_keeper():
    """A traced game: a slow kick-in from the halfway line rolls into the own goal; the attacker
    chasing it from up the field would catch it up in front of the goal and push it in. It runs
    beside the ball's way instead, level with it and out of its reach; without a keeper in the
    team, or goal side of the ball, it plays the ball."""
    b = ball(-6.96, 1.84, -1.79, -1.5)  # crosses the goal line at y = +0.13
    keeper = mate(1, -8.4, 0.5, "goalkeeper")
    bel = belief(-5.33, 1.32, phi=-2.66, b=b, mates=[keeper, mate(4, -6.6, 3.0, "defender_left")])
    cmd, path, strat = decide(bel, context("attacker", number=2))
    assert path[-1] == "LeaveBallToKeeper"
    assert cmd.kick == "none"
    x, y, _ = LeaveBallToKeeper().place(strat.last_situation)
    rx, ry = x - b.x, y - b.y  # beside the ball's way, on the robot's side (above it)
    assert abs(rx * b.vy - ry * b.vx) / math.hypot(b.vx, b.vy) > 1.0 and y > 0.8
    alone = belief(-5.33, 1.32, phi=-2.66, b=b, mates=[mate(4, -6.6, 3.0, "defender_left")])
    _, path, _ = decide(alone, context("attacker", number=2))
    assert "LeaveBallToKeeper" not in path
    goal_side = belief(-7.6, 1.6, phi=0.5, b=b, mates=[keeper])
    _, path, _ = decide(goal_side, context("defender_left", number=4))
    assert "LeaveBallToKeeper" not in path
    wide = belief(-5.33, 1.32, phi=-2.66, b=ball(-6.96, 1.84, -1.79, 1.5), mates=[keeper])  # rolls past the post
    _, path, _ = decide(wide, context("attacker", number=2))
    assert "LeaveBallToKeeper" not in path


@pytest.mark.parametrize("opponent", [(-7.3, 1.6), (-8.0, 0.9)])
def test_a_ball_an_opponent_dribbles_or_will_reach_is_contested_not_left_to_the_keeper(opponent):
    """The same ball with an opponent at it (dribbling towards the goal) or on its way to the
    goal: the field players behind it go on contesting it."""
    b = ball(-6.96, 1.84, -1.79, -1.5)
    keeper = mate(1, -8.4, 0.5, "goalkeeper")
    bel = belief(-5.33, 1.32, phi=-2.66, b=b, obstacles=[opponent], mates=[keeper])
    _, path, _ = decide(bel, context("attacker", number=2))
    assert "LeaveBallToKeeper" not in path


def test_goalkeeper_covers_the_near_post_from_a_ball_beside_the_goal_on_the_goal_line():
    """A ball beside the goal near the goal line (an opponent corner played along the line): the
    keeper stands at the near post, its body covering it, not at the end of its arc 0.25 m
    short of it; a ball in front of the goal keeps it on the arc."""
    from robot_agent.behavior.strategy.formation import NEAR_POST_Y, keeper_place

    bel = belief(-8.75, 0.54, phi=math.pi / 2, b=ball(-8.7, 3.5))
    cmd, path, strat = decide(bel, context("goalkeeper", number=1))
    assert path[-1] in ("KeepGoal", "FaceBallForStereo")
    x, y = keeper_place(strat.last_situation, -8.7, 3.5)
    assert y + ROBOT.radius >= FIELD.goal_width / 2.0 - 0.05 and y == pytest.approx(NEAR_POST_Y, abs=0.1)
    assert x > -FIELD.half_length + ROBOT.radius
    x, y = keeper_place(strat.last_situation, -5.0, 1.0)
    assert math.hypot(x + FIELD.half_length, y) == pytest.approx(strat.params.keeper_radius)


# --- where and when the captain shoots ---------------------------------------------------------


def _shot_ok(bel):
    from robot_agent.behavior.strategy.attack import shot_ok

    _, _, strat = decide(bel, context("attacker"))
    s = strat.last_situation
    return shot_ok(s, 7.0, 10.0)


def _shooter(d, yc, **kw):
    """The robot holding the ball `d` m from the opponent goal line (the mouth), facing so that
    a shot crosses the line at `yc`."""
    hl, md = FIELD.half_length, ROBOT.mouth_distance
    x = hl - d - md
    h = 0.0
    for _ in range(20):
        h = math.atan2(yc - md * math.sin(h), hl - x - md * math.cos(h))
    return holding(x, 0.0, h, **kw)


def test_close_in_a_shot_that_just_misses_the_keepers_body_is_not_taken_one_past_it_is():
    keeper = (FIELD.half_length - 0.5, 0.0)
    # 0.43 m beside the keeper's centre where it passes it (0.07 m beside its body): it gets there in time
    assert not _shot_ok(_shooter(3.5, 0.5, obstacles=[keeper]))
    assert _shot_ok(_shooter(3.5, 0.68, obstacles=[keeper]))


def test_from_6_m_a_shot_the_keeper_reaches_is_not_taken():
    """Against the simple play's keeper (`beats_keeper` on 300 shots, session 23) a shot the
    keeper reaches 0.2 s or more before the ball scored 4 times in 63; one it reaches less
    than 0.1 s before, 6 times in 12. At full aggressiveness the team still took
    those the keeper reaches 0.3 s before the ball; now up to `SHOT_TIME_MARGIN` and
    `AGGRESSIVE_TIME_MARGIN` (the default team is fully aggressive)."""
    from robot_agent.behavior.skills.kicks import beats_keeper
    from robot_agent.behavior.strategy.attack import AGGRESSIVE_TIME_MARGIN, SHOT_TIME_MARGIN

    hl = FIELD.half_length
    start, aim = (hl - 6.0, 0.0), (hl, 0.6)

    def keeper_at(margin):  # on its line, where it gets to the ball's way `margin` s too late
        lo, hi = -0.6, 0.55  # the margin shrinks as the keeper stands nearer to the way (higher y)
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if beats_keeper(start, aim, 7.0, (hl - 0.6, mid)) < margin else (mid, hi)
        assert beats_keeper(start, aim, 7.0, (hl - 0.6, lo)) == pytest.approx(margin, abs=0.01)
        return (hl - 0.6, lo)

    assert SHOT_TIME_MARGIN - AGGRESSIVE_TIME_MARGIN > -0.2
    assert not _shot_ok(_shooter(6.0, 0.6, obstacles=[keeper_at(-0.25)]))
    assert _shot_ok(_shooter(6.0, 0.6, obstacles=[keeper_at(SHOT_TIME_MARGIN + 0.05)]))


def test_the_open_corner_chosen_is_kept_while_turning_to_it():
    """6.5 m out on the goal's axis facing the centre, the keeper a little to the left: the right
    corner is open (the keeper reaches it 0.08 s after the ball), and the captain turns with the
    ball to it. A cycle later the keeper has stepped towards it and a shot there passes it by 0.0 s
    only, less than a fresh choice asks (`_OPEN_CORNER`: 0.05): the turn goes on to the same
    corner (`KEEP_AIM_MARGIN`); a captain that had not chosen it does not start it."""
    from robot_agent.behavior.skills.kicks import beats_keeper
    from robot_agent.behavior.strategy.ball_play import _OPEN_CORNER, KEEP_AIM_MARGIN

    hl, md = FIELD.half_length, ROBOT.mouth_distance
    start, aim = (hl - 6.5, 0.0), (hl, -0.7)

    def keeper_at(margin):
        lo, hi = -0.2, 0.9
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if beats_keeper(start, aim, 7.0, (hl - 0.6, mid), _OPEN_CORNER) < margin else (lo, mid)
        return (hl - 0.6, hi)

    assert _OPEN_CORNER.min_margin - KEEP_AIM_MARGIN < 0.0 < _OPEN_CORNER.min_margin
    x = hl - 6.5 - md
    strat = TribotsStrategy("blue", 2, debug=True)
    ctx = context("attacker")
    cmd, path, _ = decide(holding(x, 0.0, 0.0, obstacles=[keeper_at(0.08)]), ctx, strat)
    assert path[-1] == "ShootAtOpenCorner" and cmd.omega < 0.0 and cmd.kick == "none"
    later = holding(x, 0.0, -0.03, obstacles=[keeper_at(0.0)], t=10.1)
    cmd, path, _ = decide(later, ctx, strat)
    assert path[-1] == "ShootAtOpenCorner" and cmd.omega < 0.0
    _, path, _ = decide(later, ctx)
    assert path[-1] != "ShootAtOpenCorner"


def test_from_beyond_3_m_a_shot_through_a_defender_is_not_taken():
    keeper = (FIELD.half_length - 0.5, -0.5)  # at the other post: the shot beats it
    assert _shot_ok(_shooter(5.0, 0.6, obstacles=[keeper]))
    assert not _shot_ok(_shooter(5.0, 0.6, obstacles=[keeper, (FIELD.half_length - 2.5, 0.3)]))


def test_a_far_shot_needs_a_crossing_farther_inside_the_post():
    from robot_agent.behavior.strategy.attack import shot_window

    assert _shot_ok(_shooter(3.0, 0.68))
    assert shot_window(3.0) > 0.68 > shot_window(9.0) > 0.5


def test_the_goal_aim_avoids_a_defender_in_the_way():
    hl = FIELD.half_length
    bel = holding(hl - 6.0 - ROBOT.mouth_distance, 0.0, 0.0)
    _, _, strat = decide(bel, context("attacker"))
    free_aim = strat.last_situation.goal_aim
    bel = holding(hl - 6.0 - ROBOT.mouth_distance, 0.0, 0.0, obstacles=[(hl - 3.0, free_aim[1] * 0.5)])
    _, _, strat = decide(bel, context("attacker"))
    assert strat.last_situation.goal_aim[1] * free_aim[1] < 0.0  # the other side of the goal


def test_the_goal_aim_keeps_away_from_a_defender_who_can_step_into_the_way():
    hl = FIELD.half_length
    x0 = hl - 6.0 - ROBOT.mouth_distance
    bel = holding(x0, 0.0, 0.0)
    _, _, strat = decide(bel, context("attacker"))
    free_aim = strat.last_situation.goal_aim
    # 2 m out, 0.5 m outside the way to that aim: clear of it, but a step away from it
    mx = x0 + ROBOT.mouth_distance
    u = 2.0 / math.hypot(hl - mx, free_aim[1])
    dx, dy = mx + u * (hl - mx), u * free_aim[1]
    side = 0.5 * math.copysign(1.0, free_aim[1])
    bel = holding(x0, 0.0, 0.0, obstacles=[(dx, dy + side)])
    _, _, strat = decide(bel, context("attacker"))
    s = strat.last_situation
    assert s.clear_line(s.mouth, free_aim)  # the old way is still clear ...
    assert s.goal_aim[1] * free_aim[1] < 0.0  # ... but the shot goes to the other side of the goal
