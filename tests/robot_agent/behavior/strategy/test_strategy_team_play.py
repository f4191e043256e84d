"""Team play of the Tribots strategy (paper 5.2, 5.3): the captain announces a pass, the receiver
prepares, the others keep off; the watcher of an opponent set play tells when it was taken."""

import math

from strategy_helpers import ball, belief, context, decide, holding, mate, referee, towards

from robot_agent.behavior.strategy import TeamMemory, TribotsStrategy
from robot_agent.behavior.strategy.team import PASS_OFF, SET_PLAY_TAKEN, pass_message


def _captain_with_a_mate_ahead(readiness=0.8):
    """Robot 2 holds the ball at (-2, 0) facing the goal, an opponent in front blocks its
    dribbling; team-mate 3 stands free at (2, 2.5)."""
    bel = holding(-2.0, 0.0, 0.0, obstacles=[(-0.6, 0.0)], mates=[mate(3, 2.0, 2.5, "supporter")])
    return bel, context("attacker", number=2, strategy={"pass_readiness": readiness})


def test_captain_announces_a_pass_to_all():
    bel, ctx = _captain_with_a_mate_ahead()
    cmd, path, _ = decide(bel, ctx)
    assert path[-2:] == ["PlayPass", "AnnouncePass"]
    assert ctx.outbox == [("all", pass_message(3, 2.0, 2.5))]
    assert cmd.dribbler and cmd.kick == "none"  # turning with the ball towards the receiver


def test_after_the_announcement_the_captain_kicks_the_pass():
    bel, ctx = _captain_with_a_mate_ahead()
    _, _, strat = decide(bel, ctx)
    phi = math.atan2(2.5, 4.0)
    bel2 = holding(-2.0, 0.0, phi, obstacles=[(-0.6, 0.0)], mates=[mate(3, 2.0, 2.5, "supporter")], t=10.03)
    ctx.outbox.clear()
    cmd, path, _ = decide(bel2, ctx, strat)
    assert path[-2:] == ["PlayPass", "KickPass"]
    assert cmd.kick in ("flat", "chip") and 1.5 <= cmd.kick_speed <= 7.0
    assert ctx.outbox == []  # announced once


def test_a_pass_not_played_is_called_off():
    bel, ctx = _captain_with_a_mate_ahead()
    _, _, strat = decide(bel, ctx)
    ctx.outbox.clear()
    lost = belief(-2.0, 0.0, 0.0, b=ball(-1.0, -1.0), mates=[mate(3, 2.0, 2.5, "supporter")], t=10.03)
    _, path, _ = decide(lost, ctx, strat)
    assert "PlayPass" not in path
    assert ctx.outbox == [("all", PASS_OFF)]


def test_a_mate_reported_late_is_not_marked_by_its_own_obstacle():
    """Team-mate 3's report is 0.8 s old (a coach's news in games is 0.33 s old in the median,
    0.9 s in the 90th percentile): it has moved on, and the obstacle the captain sees is 0.8 m
    from the place reported. That obstacle is the team-mate, not an opponent marking it: the
    pass is announced. The same obstacle beside a fresh report is an opponent that marks it."""
    from dataclasses import replace

    from robot_agent.interfaces import ObstacleBelief

    for age, passes in ((0.8, True), (0.1, False)):
        m = replace(mate(3, 2.0, 2.5, "supporter"), age=age)
        bel = holding(-2.0, 0.0, 0.0, obstacles=[(-0.6, 0.0)])
        bel = replace(bel, obstacles=bel.obstacles + (ObstacleBelief(2.7, 2.9, 0.0, 0.0, 0.25),), teammates=(m,))
        ctx = context("attacker", number=2, strategy={"pass_readiness": 0.8})
        _, path, strat = decide(bel, ctx)
        opponents = strat.last_situation.opponents
        assert ((2.7, 2.9, 0.25) in opponents) is not passes
        assert (path[-2:] == ["PlayPass", "AnnouncePass"]) is passes, (age, path)


def test_pass_readiness_zero_never_passes():
    bel, ctx = _captain_with_a_mate_ahead(readiness=0.0)
    _, path, _ = decide(bel, ctx)
    assert "PlayPass" not in path and ctx.outbox == []


def test_receiver_stops_at_the_announced_point_facing_the_ball():
    bel = belief(1.0, 2.0, phi=0.0, b=ball(-1.6, 0.0), mates=[mate(2, -2.0, 0.0, "attacker", possession=True)])
    ctx = context("supporter", number=3, messages=[(2, pass_message(3, 2.0, 2.5))])
    cmd, path, _ = decide(bel, ctx)
    assert path[-2:] == ["ReceivePass", "WaitForPass"]
    assert towards(bel, cmd, 2.0, 2.5)
    to_ball = math.atan2(0.0 - 2.0, -1.6 - 1.0)  # behind it, on the right
    assert cmd.omega * to_ball > 0.0  # turning to the ball


def test_receiver_intercepts_the_rolling_pass():
    strat = TribotsStrategy("blue", 3, debug=True)
    ctx = context("supporter", number=3, messages=[(2, pass_message(3, 2.0, 2.5))])
    decide(belief(2.0, 2.5, b=ball(-1.6, 0.0), mates=[mate(2, -2.0, 0.0, "attacker", possession=True)]), ctx, strat)
    ctx.messages = []
    rolling = belief(2.0, 2.5, phi=math.pi + math.atan2(2.5, 3.0), b=ball(-0.5, 0.4, 2.4, 1.6), mates=[mate(2, -2.0, 0.0, "attacker")], t=10.5)
    _, path, _ = decide(rolling, ctx, strat)
    assert path[-2:] == ["ReceivePass", "InterceptPass"]


def test_receiver_stands_and_lets_the_arriving_pass_roll_into_its_fingers():
    """The ball half a metre in front, rolling in at 2.5 m/s (the belief, predicted ahead, has
    it past the robot's meet point): the receiver brakes to a stand facing it, dribbler on,
    instead of driving on into it (it bounced off the body at 2 m/s)."""
    strat = TribotsStrategy("blue", 3, debug=True)
    ctx = context("supporter", number=3, messages=[(2, pass_message(3, 2.0, 2.5))])
    decide(belief(2.0, 2.5, b=ball(-1.6, 0.0), mates=[mate(2, -2.0, 0.0, "attacker", possession=True)]), ctx, strat)
    ctx.messages = []
    arriving = belief(2.0, 2.5, phi=math.pi, b=ball(1.5, 2.5, 2.5, 0.0), mates=[mate(2, -2.0, 0.0, "attacker")], t=10.8, v=(-0.6, 0.0, 0.0))
    cmd, path, _ = decide(arriving, ctx, strat)
    assert path[-2:] == ["ReceivePass", "TakePass"]
    assert cmd.dribbler and cmd.kick == "none"
    assert cmd.vx < 0.6 * 0.8  # braking (robot frame: it faces the ball, -x in the team frame)
    # the ball's way 0.2 m to the robot's left (facing it): it steps there, sideways only
    aside = belief(2.0, 2.5, phi=math.pi, b=ball(1.5, 2.3, 2.5, 0.0), mates=[mate(2, -2.0, 0.0, "attacker")], t=10.85)
    cmd, path, _ = decide(aside, ctx, strat)
    assert path[-1] == "TakePass" and cmd.vy > 0.1  # to its left, onto the way
    # a pass that has come to a stop short of the receiver is not waited for: the announcement
    # is over and the receiver plays its role
    stopped = belief(2.0, 2.5, phi=math.pi, b=ball(1.3, 2.5, 0.1, 0.0), mates=[mate(2, -2.0, 0.0, "attacker")], t=10.9)
    _, path, _ = decide(stopped, ctx, strat)
    assert "ReceivePass" not in path and strat.memory.announced_pass is None


def test_an_attacker_goes_for_the_pass_that_stopped_short_of_it():
    """The goal kick of a tournament game (session 26): the pass to the attacker stopped 0.7 m
    short; the attacker went on waiting at its point until an opponent took the ball."""
    strat = TribotsStrategy("blue", 2, debug=True)
    ctx = context("attacker", number=2, messages=[(4, pass_message(2, 6.0, 1.5))])
    decide(belief(6.0, 1.5, b=ball(8.0, 1.0), mates=[mate(4, 8.4, 1.1, "defender_left", possession=True)]), ctx, strat)
    ctx.messages = []
    stopped = belief(6.0, 0.8, phi=-0.5, b=ball(5.8, 0.1), mates=[mate(4, 7.5, 1.4, "defender_left")], t=11.5)
    _, path, _ = decide(stopped, ctx, strat)
    assert "GoForBall" in path, path


def test_a_pass_still_in_the_senders_mouth_or_rolling_is_waited_for():
    """The announcement holds while the ball is at the sender (the kick is to come) and while it
    rolls; only a played ball that has stopped ends it."""
    strat = TribotsStrategy("blue", 3, debug=True)
    ctx = context("supporter", number=3, messages=[(2, pass_message(3, 2.0, 2.5))])
    decide(belief(1.0, 2.0, b=ball(-1.7, 0.0), mates=[mate(2, -2.0, 0.0, "attacker", possession=True)]), ctx, strat)
    ctx.messages = []
    # a second later the sender still holds the ball at rest (the coach's possession flag lost)
    _, path, _ = decide(belief(1.5, 2.3, b=ball(-1.7, 0.0), mates=[mate(2, -2.0, 0.0, "attacker")], t=11.0), ctx, strat)
    assert path[-2:] == ["ReceivePass", "WaitForPass"]
    # rolling towards the receiver, slowly, away from the sender
    _, path, _ = decide(belief(1.8, 2.4, b=ball(0.0, 1.2, 0.8, 0.5), mates=[mate(2, -2.0, 0.0, "attacker")], t=11.5), ctx, strat)
    assert "ReceivePass" in path and strat.memory.announced_pass is not None


def test_others_keep_off_the_pass_line():
    # robot 4 stands on the line from the ball (-1.6, 0) to the receiver at (2, 2.5)
    bel = belief(0.2, 1.25, b=ball(-1.6, 0.0), mates=[mate(2, -2.0, 0.0, "attacker", possession=True), mate(3, 2.0, 2.5)])
    ctx = context("supporter", number=4, messages=[(2, pass_message(3, 2.0, 2.5))])
    cmd, path, _ = decide(bel, ctx)
    assert path[-1] == "KeepOffPassLine"
    vx, vy = cmd.vx, cmd.vy
    # sideways off the line (the line's normal is (-2.5, 3.6)/|.|)
    nx, ny = -2.5, 3.6
    assert abs(vx * nx + vy * ny) / math.hypot(nx, ny) > 0.5 * math.hypot(vx, vy)


def test_team_memory_forgets_old_and_called_off_passes():
    m = TeamMemory(3, pass_valid=2.0)
    m.update(1.0, [(2, pass_message(3, 1.0, 1.0))])
    assert m.pass_to_me() is not None and m.pass_to_other() is None
    m.update(3.5, [])
    assert m.pass_to_me() is None
    m.update(4.0, [(2, pass_message(4, 1.0, 1.0))])
    assert m.pass_to_other() is not None
    m.update(4.1, [(2, PASS_OFF)])
    assert m.announced_pass is None
    m.update(4.2, [(2, "pass x y z"), (5, "")])  # malformed: ignored
    assert m.announced_pass is None


def test_watcher_stands_where_it_sees_the_ball_and_tells_when_taken():
    """5.3: an opponent free kick; the watcher (the attacker) keeps the distance with a free line
    of sight; when the ball has moved after START it tells the team."""
    bx, by = 2.0, 1.0
    blocker = (bx - 1.0, by)  # an opponent between the ball and the own goal
    strat = TribotsStrategy("blue", 2, debug=True)
    ref = referee(("FREEKICK", "opponent"))
    ctx = context("attacker", number=2, ref=ref)
    bel = belief(-1.0, 1.0, b=ball(bx, by), obstacles=[blocker, (bx + 0.5, by)])
    cmd, path, _ = decide(bel, ctx, strat)
    assert path[-2:] == ["OpponentSetPlay", "WatchSetPlay"]
    from robot_agent.behavior.framework import walk

    watcher = next(b for b in walk(strat.behavior_tree().root) if b.name == "WatchSetPlay")
    px, py = watcher.place
    assert math.hypot(px - bx, py - by) >= 2.0  # the legal distance
    # its line of sight to the ball passes no obstacle
    from robot_agent.behavior.strategy.perception import _sees

    assert _sees(strat.last_situation, px, py, (bx, by))
    # START, then the ball moves: "setplay_taken" to all
    ref.on_command("START", "both", 10.0)
    decide(belief(px, py, b=ball(bx, by), t=10.1), ctx, strat)
    assert ctx.outbox == []
    decide(belief(px, py, b=ball(bx + 0.5, by), t=10.2), ctx, strat)
    assert ctx.outbox == [("all", SET_PLAY_TAKEN)]
    # and it plays on at once
    _, path, _ = decide(belief(px, py, b=ball(bx + 0.6, by), t=10.3), ctx, strat)
    assert "NormalPlay" in path


def test_team_mates_play_on_when_told_the_set_play_was_taken():
    ref = referee(("CORNER", "opponent"), "START")
    bel = belief(-6.0, 1.0, b=ball(-8.75, 5.75), mates=[mate(2, -5.0, 3.0, "attacker")])
    _, path, strat = decide(bel, context("defender_left", number=4, ref=ref))
    assert "OpponentSetPlay" in path
    _, path, _ = decide(bel, context("defender_left", number=4, ref=ref, messages=[(2, SET_PLAY_TAKEN)]), strat)
    assert "NormalPlay" in path


def test_captain_shoots_at_an_open_corner_from_far_rather_than_dribble_on():
    """7.5 m out, the keeper on the left post: the right corner is open (the keeper cannot get
    there in time); the way ahead is free, yet it shoots."""
    from strategy_helpers import context, decide, holding

    from shared.geometry import FIELD

    hl = FIELD.half_length
    phi = math.atan2(-0.7 - 0.0, hl - 1.5)
    bel = holding(1.5, 0.0, phi, obstacles=[(hl - 0.3, 0.9)])
    cmd, path, _ = decide(bel, context("attacker"))
    assert path[-1] in ("ShootAtOpenCorner", "ShootNow")
    assert cmd.kick == "flat"


def test_no_pass_an_opponent_can_step_into():
    """The line to the team-mate is clear, but an opponent 0.8 m beside it halfway gets there
    before the ball: no pass (most passes were lost to such opponents)."""
    from robot_agent.behavior.strategy.ball_play import choose_receiver, pass_interceptable

    free = holding(-2.0, 0.0, 0.0, obstacles=[(-0.6, 0.0)], mates=[mate(3, 2.0, 2.5, "supporter")])
    _, _, strat = decide(free, context("attacker", number=2, strategy={"pass_readiness": 0.8}))
    assert choose_receiver(strat.last_situation) is not None
    # an opponent beside the way, 2.5 m out
    blocked = holding(-2.0, 0.0, 0.0, obstacles=[(-0.6, 0.0), (0.4, 0.6)], mates=[mate(3, 2.0, 2.5, "supporter")])
    _, _, strat = decide(blocked, context("attacker", number=2, strategy={"pass_readiness": 0.8}))
    s = strat.last_situation
    assert s.clear_line(s.mouth, (2.0, 2.5), end_margin=0.6)
    assert pass_interceptable(s, s.mouth, (2.0, 2.5))
    assert choose_receiver(s) is None
