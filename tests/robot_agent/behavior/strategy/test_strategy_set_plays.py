"""Set plays of the Tribots strategy, own and opponent, in situations: which behaviour is chosen
and what command comes out."""

import math

import pytest
from strategy_helpers import ball, belief, context, decide, holding, mate, referee, team_velocity, towards

from shared.geometry import FIELD, ROBOT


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
    assert path[-1] == "OfferSetPiecePass"
    s = strat.last_situation
    assert math.hypot(bel.x - 3.0, bel.y + 5.75) < 2.0 and not towards(bel, cmd, 3.0, -5.75)
    assert s is not None and not s.taker


def test_own_set_piece_supporter_offers_itself_where_the_pass_is_free():
    # our kick-in at (0, -5.75); the supporter's place of play lies beyond two opponents that
    # stand for the set piece between it and the ball, so a pass there would be cut out
    from robot_agent.behavior.strategy.ball_play import pass_interceptable
    from robot_agent.behavior.strategy.formation import support_place
    from robot_agent.behavior.strategy.set_plays import OfferSetPiecePass
    bx, by = 0.0, -5.75
    opponents = [(1.6, -3.6), (-0.4, -2.7)]
    bel = belief(1.0, -1.5, b=ball(bx, by), obstacles=opponents, mates=[mate(2, -0.5, -5.9, "attacker")])
    cmd, path, strat = decide(bel, context("supporter", number=3, ref=referee(("THROWIN", "own"))))
    assert path[-1] == "OfferSetPiecePass"
    s = strat.last_situation
    assert pass_interceptable(s, (bx, by), support_place(s))
    x, y, _ = OfferSetPiecePass().place(s)
    assert not pass_interceptable(s, (bx, by), (x, y)) and s.clear_line((bx, by), (x, y), end_margin=0.6)
    assert 2.0 <= math.hypot(x - bx, y - by) <= 6.0 and abs(y) < FIELD.half_width - 0.5
    assert towards(bel, cmd, x, y)


def test_own_set_piece_supporter_looks_at_one_radius_a_cycle_after_its_first_place():
    from robot_agent.behavior.strategy.set_plays import OfferSetPiecePass
    bx, by = 0.0, -5.75
    bel = belief(1.0, -1.5, b=ball(bx, by), obstacles=[(1.6, -3.6), (-0.4, -2.7)], mates=[mate(2, -0.5, -5.9, "attacker")])
    _, path, strat = decide(bel, context("supporter", number=3, ref=referee(("THROWIN", "own"))))
    assert path[-1] == "OfferSetPiecePass"
    s = strat.last_situation
    offer = OfferSetPiecePass()
    asked = []  # the radius of every place scored
    score = offer.score

    def counted(s, x, y):
        asked.append(round(math.hypot(x - bx, y - by), 1))
        return score(s, x, y)

    offer.score = counted
    first = offer.place(s)
    ring = len(OfferSetPiecePass.ANGLES)
    assert len(asked) == len(OfferSetPiecePass.RADII) * ring  # the first place: the whole ring
    seen = set()
    for _ in OfferSetPiecePass.RADII:
        asked.clear()
        assert offer.place(s)[:2] == first[:2]  # nothing better: the place is kept
        assert len(asked) == ring + 1  # one radius, and the kept place
        seen.add(asked[0])
    assert seen == {round(r, 1) for r in OfferSetPiecePass.RADII}  # every radius in turn


def test_own_set_piece_pass_is_announced_and_the_receiver_meets_it():
    ref = referee(("FREEKICK", "own"), "START")
    taker = holding(-1.0, 0.0, 0.0, mates=[mate(3, 2.5, 0.0, "supporter")])
    ctx = context("attacker", ref=ref)
    cmd, path, _ = decide(taker, ctx)
    assert path[-1] == "PlaySetPiece" and cmd.kick == "flat"
    to, text = ctx.outbox[-1]
    words = text.split()
    assert to == "all" and words[:2] == ["pass", "3"] and float(words[2]) == pytest.approx(2.5, abs=0.05)
    # dosed by the distance (3.5 m from the robot) to arrive as `pass_arrive` says: in the own
    # half gently, as before; in the opponent half at PASS_ARRIVE (the receiver's fingers hold a
    # ball of 2-4 m/s)
    from robot_agent.behavior.strategy.set_plays import KICKOFF_ARRIVE, PASS_ARRIVE, pass_arrive

    assert pass_arrive(-1.0)[0] == KICKOFF_ARRIVE < 2.0 <= PASS_ARRIVE == pass_arrive(1.0)[0]
    assert cmd.kick_speed == pytest.approx(math.sqrt(KICKOFF_ARRIVE**2 + 2.0 * 0.4 * 3.5), abs=0.15)
    # the supporter hears it while the set piece is still on: it waits for the ball, not at its place
    bel = belief(2.5, 0.0, math.pi, b=ball(-0.5, 0.0), mates=[mate(2, -1.0, 0.0, "attacker")])
    _, path2, _ = decide(bel, context("supporter", number=3, ref=ref, messages=[(2, text)]))
    assert "ReceivePass" in path2 and path2[-1] in ("WaitForPass", "InterceptPass")


def test_own_set_piece_pass_goes_to_the_mouth_of_the_mate_where_it_stands_now():
    """A pass to a team-mate 3.5 m away is kicked only once the heading sends the ball within
    a few centimetres of the line through the mate (`PASS_LATERAL`): 3 degrees off, 18 cm, it
    met the body beside the mouth and bounced away (corner drill). A mate that has stepped
    since the target was chosen is passed to where it stands now."""
    from robot_agent.behavior.strategy.set_plays import PASS_LATERAL

    ref = referee(("FREEKICK", "own"), "START")
    ctx = context("attacker", ref=ref)
    off = math.radians(3.0)
    cmd, path, strat = decide(holding(-1.0, 0.0, off, mates=[mate(3, 2.5, 0.0)]), ctx)
    assert path[-1] == "PlaySetPiece" and cmd.kick == "none" and cmd.omega < 0.0  # turning onto it
    assert math.tan(off) * 3.5 > 2.0 * PASS_LATERAL
    # the mate stepped 0.3 m aside: the heading at the target chosen does not do, the one at the mate does
    stepped = [mate(3, 2.5, 0.3)]
    cmd, path, strat = decide(holding(-1.0, 0.0, 0.0, mates=stepped, t=10.2), ctx, strat)
    assert path[-1] == "PlaySetPiece" and cmd.kick == "none" and cmd.omega > 0.0
    cmd, path, _ = decide(holding(-1.0, 0.0, math.atan2(0.3, 3.5), mates=stepped, t=10.3), ctx, strat)
    assert path[-1] == "PlaySetPiece" and cmd.kick == "flat"
    words = ctx.outbox[-1][1].split()
    assert words[:2] == ["pass", "3"] and float(words[3]) == pytest.approx(0.3, abs=0.02)


def test_own_kickoff_others_stay_in_the_own_half():
    bel = belief(-3.0, 2.0, b=ball(0.0, 0.0), mates=[mate(3, -0.5, 0.0, "attacker")])
    cmd, path, _ = decide(bel, context("defender_left", number=4, ref=referee(("KICKOFF", "own"))))
    assert path[-1] == "KickoffPosition"
    assert towards(bel, cmd, -4.0, 2.0)


def test_own_set_piece_after_start_the_taker_takes_the_ball():
    bel = belief(2.5, -5.75, phi=0.0, b=ball(3.0, -5.75), mates=[mate(3, 4.5, -3.0)])
    cmd, path, _ = decide(bel, context("attacker", ref=referee(("THROWIN", "own"), "START")))
    assert path[-3:] == ["TakeOwnSetPiece", "TakeSetPiece", "GetSetPieceBall"]
    assert cmd.dribbler


def test_own_kick_in_without_a_free_mate_the_taker_waits_behind_the_ball_until_one_is_free():
    """Kick-in at (3, -5.75), the supporter marked (an opponent between it and the ball): the
    target chosen at START is the space before the ball (nobody there; in the kick-in drill
    such balls were the opponents'). The taker stands behind the ball facing its target, the
    ball untouched, and plans afresh: once the supporter stands free it goes for the ball to
    pass to it. Without a free mate it plays the ball into space `WAIT_FOR_MATE_S` after START."""
    from robot_agent.behavior.framework.introspection import walk
    from robot_agent.behavior.strategy.set_plays import WAIT_FOR_MATE_S, SetPieceMemory, WaitForFreeMate

    bx, by = 3.0, -5.75
    ref = referee(("THROWIN", "own"), "START", t=9.9)
    ctx = context("attacker", ref=ref)
    marked = [mate(3, 4.0, -3.2)]
    opps = [(3.6, -4.3)]
    cmd, path, strat = decide(belief(2.5, -5.75, phi=0.0, b=ball(bx, by), mates=marked, obstacles=opps, t=10.0), ctx)
    assert path[-3:] == ["TakeOwnSetPiece", "TakeSetPiece", "WaitForFreeMate"]
    memory = next(b for b in walk(strat.tree.root) if isinstance(b, WaitForFreeMate)).memory
    assert isinstance(memory, SetPieceMemory) and not memory.standing and memory.target is not None
    assert not cmd.dribbler and cmd.kick == "none"
    tx, ty = memory.target
    bel = strat.last_situation.belief
    # facing the target, the robot goes to its place behind the ball, not into the ball
    assert abs(math.atan2(ty - by, tx - bx) - bel.phi) < 1.0 or cmd.omega != 0.0
    # the opponent has stepped away: planned afresh, the taker goes for the ball to pass to the supporter
    t = 10.0
    for _ in range(10):
        t += 1.0 / 30.0
        cmd, path, strat = decide(belief(2.5, -5.75, phi=0.0, b=ball(bx, by), mates=marked, obstacles=[(6.5, -1.0)], t=t), ctx, strat)
    assert path[-1] == "GetSetPieceBall" and memory.standing and memory.receiver == 3
    assert memory.target == pytest.approx((4.0, -3.2))
    # nobody free all the time: after WAIT_FOR_MATE_S the ball goes where it was to go
    cmd, path, strat = decide(belief(2.5, -5.75, phi=0.0, b=ball(bx, by), mates=marked, obstacles=opps, t=10.0), ctx)
    assert path[-1] == "WaitForFreeMate"
    late = 9.9 + WAIT_FOR_MATE_S + 0.1
    cmd, path, strat = decide(belief(2.5, -5.75, phi=0.0, b=ball(bx, by), mates=marked, obstacles=opps, t=late), ctx, strat)
    memory = next(b for b in walk(strat.tree.root) if isinstance(b, WaitForFreeMate)).memory
    assert path[-1] == "GetSetPieceBall" and not memory.standing


def test_a_deep_kick_in_or_a_free_mate_is_played_at_once():
    """No waiting deep in the own half (the ball is cleared far up the field) nor with a free
    team-mate, nor at a kick-off."""
    ctx = context("defender_right", number=5, ref=referee(("THROWIN", "own"), "START"))
    _, path, _ = decide(belief(-5.5, -5.75, phi=0.0, b=ball(-5.0, -5.75), mates=[mate(2, -1.0, -1.0, "attacker")]), ctx)
    assert path[-1] == "GetSetPieceBall"
    ctx = context("attacker", ref=referee(("THROWIN", "own"), "START"))
    _, path, _ = decide(belief(2.5, -5.75, phi=0.0, b=ball(3.0, -5.75), mates=[mate(3, 4.5, -3.0)]), ctx)
    assert path[-1] == "GetSetPieceBall"


def test_own_set_piece_supporter_after_start_holds_where_the_taker_can_pass_to_it_else_finds_such_a_place():
    """After START the supporter holds the first place where it stands that the taker would
    pass to (the taker chooses a team-mate where it stands), even on the way to its place and
    even if an opponent steps into the way later; standing where the pass would be cut out it
    goes on, to a place the taker passes to, and holds there."""
    from robot_agent.behavior.strategy.set_plays import OfferSetPiecePass

    bx, by = 3.0, -5.75
    taker = [mate(2, 2.5, -5.9, "attacker")]
    after = referee(("THROWIN", "own"), "START")

    def offer_at(x, y, t, obstacles=(), offer=None):
        bel = belief(x, y, b=ball(bx, by), mates=taker, obstacles=obstacles, t=t)
        _, path, strat = decide(bel, context("supporter", number=3, ref=referee(("THROWIN", "own")) if t < 9.95 else after))
        assert path[-1] == "OfferSetPiecePass"
        offer = offer or OfferSetPiecePass()
        return offer, strat.last_situation, offer.place(strat.last_situation)[:2]

    # on its way at START, standing free: it holds where it stands, not its place
    offer, s, place = offer_at(2.0, -2.5, 9.9)
    assert place != pytest.approx((2.0, -2.5), abs=0.3)
    offer, s, held = offer_at(2.0, -2.5, 10.0, offer=offer)
    assert offer.passable(s, 2.0, -2.5) and held == pytest.approx((2.0, -2.5))
    way = [(bx + 0.6 * (2.0 - bx), by + 0.6 * (-2.5 - by))]  # an opponent steps into the way: still held
    offer, s, held = offer_at(2.1, -2.5, 10.1, obstacles=way, offer=offer)
    assert not offer.passable(s, 2.0, -2.5) and held == pytest.approx((2.0, -2.5))
    # standing where the pass would be cut out: it goes to a place the taker would pass to
    offer, s, _ = offer_at(2.0, -2.5, 9.9, obstacles=way)
    moved = None
    for k in range(len(OfferSetPiecePass.RADII)):
        offer, s, p = offer_at(2.0, -2.5, 10.0 + 0.1 * k, obstacles=way, offer=offer)
        assert not offer.passable(s, 2.0, -2.5)
        if offer.passable(s, *p):
            moved = p
            break
    assert moved is not None
    # arrived there, it holds it
    offer, s, held = offer_at(*moved, 10.5, obstacles=way, offer=offer)
    assert held == pytest.approx(moved)


def test_own_set_piece_taker_beside_the_line_steps_onto_it_before_the_contact():
    """After START, close behind the ball but 0.1 m beside its line to the target, the mouth's
    edge would meet the ball and push it away (a nudge: the set piece over without a kick):
    the taker steps sideways onto the line and does not close in; on the line it drives on."""
    from robot_agent.behavior.framework.introspection import walk
    from robot_agent.behavior.strategy.set_plays import GetSetPieceBall

    bx, by = 4.0, -5.75
    ref = referee(("THROWIN", "own"), "START")
    free = [mate(3, 5.5, -3.0)]  # a team-mate to pass to (without one the taker would wait)
    first = belief(3.0, -5.75, phi=0.0, b=ball(bx, by), mates=free)
    _, path, strat = decide(first, context("attacker", ref=ref))
    assert path[-1] == "GetSetPieceBall"
    take = next(b for b in walk(strat.tree.root) if isinstance(b, GetSetPieceBall))
    tx, ty = take.memory.target
    a = math.atan2(ty - by, tx - bx)
    ux, uy, back = math.cos(a), math.sin(a), ROBOT.mouth_distance + 0.12

    def at(side):  # a fresh taker there (it chooses the same target)
        x, y = bx - back * ux - side * uy, by - back * uy + side * ux
        bel = belief(x, y, phi=a, b=ball(bx, by), mates=free)
        cmd, path, strat = decide(bel, context("attacker", ref=ref))
        assert path[-1] == "GetSetPieceBall"
        take = next(b for b in walk(strat.tree.root) if isinstance(b, GetSetPieceBall))
        assert take.memory.target == (tx, ty)
        vx, vy = team_velocity(bel, cmd)
        return vx * ux + vy * uy, -(vx * -uy + vy * ux) * math.copysign(1.0, side)  # (at the ball, to the line)

    forward, to_line = at(0.1)
    assert to_line > 0.1 and abs(forward) < 0.05
    forward, _ = at(0.01)
    assert forward > 0.08  # from rest, in one cycle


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
    # it stands 1.1 m from the ball: it must get out to 2 m + margin, first of all
    assert path[-2:] == ["OpponentSetPlay", "LeaveKeepOff"]
    assert not towards(bel, cmd, bx, by)
    # just outside, it takes its place
    bel = belief(bx + 1.0, 2.7, b=ball(bx, by), mates=[mate(3, 2.0, 2.0, "attacker")])
    _, path, _ = decide(bel, context("defender_left", number=4, ref=referee((command, "opponent"))))
    assert path[-2:] == ["OpponentSetPlay", "KeepDistance"]


def test_opponent_set_piece_position_is_outside_the_circle():
    from robot_agent.behavior.strategy.common import keep_outside

    x, y = keep_outside(-2.0, 0.5, (-3.0, 0.0, 2.4))
    assert math.hypot(x + 3.0, y) == pytest.approx(2.4)


def test_opponent_kickoff_defence_in_the_own_half_out_of_the_circle():
    bel = belief(-1.0, 0.5, b=ball(0.0, 0.0), mates=[mate(3, -3.0, 0.0, "attacker")])
    cmd, path, _ = decide(bel, context("supporter", number=4, ref=referee(("KICKOFF", "opponent"))))
    assert path[-1] == "LeaveKeepOff"  # in the centre circle: out first
    assert not towards(bel, cmd, 0.0, 0.0)
    bel = belief(-3.0, 0.5, b=ball(0.0, 0.0), mates=[mate(3, -3.0, 2.0, "attacker")])
    _, path, _ = decide(bel, context("supporter", number=4, ref=referee(("KICKOFF", "opponent"))))
    assert path[-1] == "KickoffDefence"


def test_inside_the_keep_off_circle_and_blocked_another_way_out_is_tried():
    """Pinned between robots, the way straight out makes no progress: after a second it tries
    the way out further round."""
    bx, by = -3.0, 0.0
    walls = [(-1.9, 0.0), (-2.0, 0.45), (-2.0, -0.45)]  # robots round it on the far side
    ref = referee(("THROWIN", "opponent"))
    bel = belief(-2.4, 0.0, b=ball(bx, by), obstacles=walls, t=10.0)
    cmd, path, strat = decide(bel, context("supporter", number=4, ref=ref))
    assert path[-1] == "LeaveKeepOff"
    for k in range(1, 40):  # it stays where it is
        bel = belief(-2.4, 0.0, b=ball(bx, by), obstacles=walls, t=10.0 + k / 30.0)
        cmd, path, strat = decide(bel, context("supporter", number=4, ref=ref), strat)
    assert path[-1] == "LeaveKeepOff"
    vx, vy = team_velocity(bel, cmd)
    assert abs(vy) > abs(vx)  # another way: round, not straight out through the robots


def test_in_the_centre_circle_at_an_opponent_kickoff_it_leaves_into_the_own_half():
    bel = belief(0.6, 0.3, b=ball(0.0, 0.0))
    cmd, path, _ = decide(bel, context("attacker", ref=referee(("KICKOFF", "opponent"))))
    assert path[-1] == "LeaveKeepOff"
    vx, _ = team_velocity(bel, cmd)
    assert vx < 0.0


@pytest.mark.parametrize("role", ["goalkeeper", "defender_left"])
def test_drop_ball_close_to_a_robot_it_gets_out_first(role):
    bel = belief(-8.3, 0.2, b=ball(-8.0, 0.0))
    cmd, path, _ = decide(bel, context(role, number=1 if role == "goalkeeper" else 4, ref=referee("DROP_BALL")))
    assert path[-1] == "LeaveDropBall"
    assert not towards(bel, cmd, -8.0, 0.0)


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


# --- set plays never want a place the rules forbid ------------------------------------------------


def _situation(bel, ctx):
    _, _, strat = decide(bel, ctx)
    s = strat.last_situation
    assert s is not None
    return s


def test_drop_ball_in_front_of_the_own_goal_the_contest_place_is_legal():
    """Behind the ball on the way from the own goal is in the own goal area: a field player
    leaves that towards the ball, so the place must be taken on the circle elsewhere."""
    from robot_agent.behavior.strategy.common import set_play_target

    bx, by = -FIELD.half_length + 1.0, 0.0
    bel = belief(-6.0, 0.5, b=ball(bx, by))
    s = _situation(bel, context("attacker", ref=referee("DROP_BALL")))
    keep = s.keep_off
    x, y = set_play_target(s, bx - keep[2], by, keep)
    assert math.hypot(x - bx, y - by) >= keep[2] - 1e-3
    gax = -FIELD.half_length + FIELD.goal_area_depth
    assert not (x < gax + 0.25 and abs(y) < FIELD.goal_area_width / 2.0 + 0.25)


def test_drop_ball_in_front_of_the_own_goal_the_keeper_keeps_the_distance_in_front_of_its_line():
    from robot_agent.behavior.strategy.common import set_play_target

    bx, by = -FIELD.half_length + 1.0, 0.2
    bel = belief(-8.4, 0.0, b=ball(bx, by))
    s = _situation(bel, context("goalkeeper", number=1, ref=referee("DROP_BALL")))
    keep = s.keep_off
    x, y = set_play_target(s, -8.4, 0.1, keep, keeper=True)
    assert math.hypot(x - bx, y - by) >= keep[2] - 1e-3 and x >= -FIELD.half_length + 0.2


@pytest.mark.parametrize("bx", [-4.0, 0.0, 4.0])
def test_opponent_set_piece_places_keep_a_margin_beyond_the_distance(bx):
    """The referee counts a robot closer than 1.8 m; the strategy wants at least 2.4 m."""
    from robot_agent.behavior.strategy.common import set_play_target

    by = FIELD.half_width - 0.25
    bel = belief(bx - 0.5, by - 1.0, b=ball(bx, by))
    s = _situation(bel, context("defender_left", number=4, ref=referee(("THROWIN", "opponent"))))
    keep = s.keep_off
    assert keep[2] >= 2.4
    for wx, wy in ((bx, by - 0.5), (bx + 1.0, by), (bx - 0.3, by - 1.9)):
        x, y = set_play_target(s, wx, wy, keep)
        assert math.hypot(x - bx, y - by) >= keep[2] - 1e-3


def test_opponent_kickoff_places_are_in_the_own_half_out_of_the_circle():
    from robot_agent.behavior.strategy.common import set_play_target

    bel = belief(1.0, 0.5, b=ball(0.0, 0.0))
    s = _situation(bel, context("supporter", number=4, ref=referee(("KICKOFF", "opponent"))))
    keep = s.keep_off
    for wx, wy in ((0.5, 0.0), (1.0, 1.0), (-0.2, 2.5), (0.0, -0.1)):
        x, y = set_play_target(s, wx, wy, keep)
        assert math.hypot(x, y) >= keep[2] - 1e-3 and x <= -0.1


def test_own_kickoff_the_taker_does_not_stand_in_the_opponent_half():
    """Every kick-off target (a team-mate) is in the own half: behind the ball would be in the
    opponent half, where the rules allow no robot deeper than 0.3 m."""
    bel = belief(-1.0, 0.0, b=ball(0.0, 0.0), mates=[mate(4, -4.0, 0.3, "defender")])
    _, path, strat = decide(bel, context("attacker", ref=referee(("KICKOFF", "own"))))
    assert path[-1] == "PrepareSetPiece"
    s = strat.last_situation
    from robot_agent.behavior.strategy.set_plays import PrepareSetPiece

    x, _, _ = PrepareSetPiece("p").place(s)
    assert x <= 0.0


def test_unseen_ball_of_a_set_piece_is_where_the_rules_place_it():
    from robot_agent.behavior.strategy.situation import rule_ball_spot

    hl, hw = FIELD.half_length, FIELD.half_width
    assert rule_ball_spot("corner", False, (-9.3, 2.0)) == (-(hl - 0.25), hw - 0.25)
    assert rule_ball_spot("corner", True, (9.3, -2.0)) == (hl - 0.25, -(hw - 0.25))
    assert rule_ball_spot("goalkick", False, (9.2, -1.5)) == (hl - 1.0, -1.0)
    assert rule_ball_spot("throwin", False, (2.0, 6.3)) == (2.0, hw - 0.25)


def test_with_the_pose_lost_inside_the_circle_it_backs_away_from_the_ball_it_sees():
    """A robot that lost its pose next to the ball of an opponent throw-in: the rest of the tree
    would only turn (HoldPosition); it moves away from the ball in its own frame."""
    from dataclasses import replace

    bel = replace(belief(2.0, 0.0, phi=0.0, b=ball(3.0, 0.0)), lost=True)
    cmd, path, _ = decide(bel, context("attacker", ref=referee(("THROWIN", "opponent"))))
    assert path[-1] == "LeaveKeepOff"
    assert cmd.vx < -0.3 and abs(cmd.vy) < 0.1  # the ball ahead: backwards
    # not seeing the ball itself, it cannot tell: it turns to find the lines
    bel = replace(belief(2.0, 0.0, phi=0.0, b=replace(ball(3.0, 0.0), source="team")), lost=True)
    _, path, _ = decide(bel, context("attacker", ref=referee(("THROWIN", "opponent"))))
    assert path[-1] == "HoldPosition"


@pytest.mark.parametrize("target", ["own", "opponent"])
def test_with_the_pose_lost_at_a_kickoff_it_drives_into_the_own_half(target):
    """Lost in the opponent half at a kick-off: the ball it sees on the centre spot and its
    heading say where the halfway line is; it drives towards the own half."""
    from dataclasses import replace

    # heading pi/2 (facing +y of the team frame); the ball 1 m behind-left in the robot frame,
    # i.e. the robot stands at x = +2.5 in the team frame
    phi = math.pi / 2.0
    bel = replace(belief(2.5, -3.0, phi=phi, b=ball(0.0, 0.0)), lost=True)
    cmd, path, _ = decide(bel, context("supporter", number=4, ref=referee(("KICKOFF", target))))
    assert path[-1] in ("LostAtOwnKickoff", "LostAtOpponentKickoff")
    vx, vy = team_velocity(bel, cmd)
    assert vx < -0.9 and abs(vy) < 0.1
    # in the own half it does nothing of the kind (it turns to find the lines)
    bel = replace(belief(-2.5, -3.0, phi=phi, b=ball(0.0, 0.0)), lost=True)
    _, path, _ = decide(bel, context("supporter", number=4, ref=referee(("KICKOFF", target))))
    assert path[-1] == "HoldPosition"


def test_beyond_the_touch_line_behind_a_kick_in_ball_it_gets_out_along_the_line():
    """The attacker followed the ball out over the touch line and stands 1 m behind where the
    kick-in is taken: straight away from the ball is off the field, so it leaves along the line
    into the field, not towards the ball."""
    bx, by = 1.5, FIELD.half_width - 0.25
    bel = belief(bx, by + 1.0, phi=0.0, b=ball(bx, by))
    cmd, path, _ = decide(bel, context("attacker", ref=referee(("THROWIN", "opponent"))))
    assert path[-1] == "LeaveKeepOff"
    vx, vy = team_velocity(bel, cmd)
    assert abs(vx) > abs(vy) or vy > 0.0  # along the line (or out), never at the ball
    assert not towards(bel, cmd, bx, by)


# --- own set pieces deep in the own half: a defender takes them -----------------------------


def _team(*roles_at):
    return [mate(n, x, y, role) for n, (role, x, y) in enumerate(roles_at, start=2)]


def test_own_goal_kick_is_taken_by_the_defender_of_the_balls_side():
    """The ball at the left of the own goal area: the left defender takes it, the attacker
    (even if nearer) does not run back but waits up the field for it."""
    ball_at = (-FIELD.half_length + 1.0, 1.0)
    ref = referee(("GOALKICK", "own"))
    mates = _team(("attacker", -5.0, 0.5), ("defender_right", -6.0, -2.0), ("supporter", 0.0, 2.0))
    bel = belief(-4.0, 2.5, b=ball(*ball_at), mates=mates)
    cmd, path, strat = decide(bel, context("defender_left", number=4, ref=ref))
    assert strat.last_situation.taker and path[-1] == "PrepareSetPiece"
    assert towards(bel, cmd, *ball_at)
    mates = _team(("defender_left", -4.0, 2.5), ("defender_right", -6.0, -2.0), ("supporter", 0.0, 2.0))
    bel = belief(-5.0, 0.5, b=ball(*ball_at), mates=mates)
    cmd, path, strat = decide(bel, context("attacker", number=2, ref=ref))
    assert not strat.last_situation.taker and path[-1] == "SupportSetPlay"
    assert towards(bel, cmd, ball_at[0] + 5.0, 0.5)


def test_deep_kick_in_on_the_right_is_the_right_defenders_else_the_other_defenders():
    ref = referee(("THROWIN", "own"))
    b = ball(-6.0, -FIELD.half_width + 0.25)
    both = _team(("attacker", 0.0, 0.0), ("defender_left", -5.0, 2.0))
    _, _, strat = decide(belief(-6.0, -3.0, b=b, mates=both), context("defender_right", number=5, ref=ref))
    assert strat.last_situation.deep_taker_role == "defender_right" and strat.last_situation.taker
    only_left = _team(("attacker", 0.0, 0.0))  # no right defender in the team
    _, _, strat = decide(belief(-5.0, 2.0, b=b, mates=only_left), context("defender_left", number=4, ref=ref))
    assert strat.last_situation.taker


def test_set_pieces_up_the_field_and_teams_without_defenders_keep_the_attacker_as_taker():
    up = referee(("THROWIN", "own"))
    b = ball(-2.0, FIELD.half_width - 0.25)  # short of the own third: the attacker's
    _, _, strat = decide(belief(0.0, 0.0, b=b, mates=_team(("defender_left", -4.0, 2.0))), context("attacker", ref=up))
    assert strat.last_situation.deep_taker_role is None and strat.last_situation.taker
    goal_kick = referee(("GOALKICK", "own"))
    b = ball(-FIELD.half_length + 1.0, 1.0)
    _, _, strat = decide(belief(-3.0, 0.0, b=b, mates=_team(("supporter", 0.0, 2.0))), context("attacker", ref=goal_kick))
    assert strat.last_situation.taker  # no defender: the attacker takes the goal kick


def test_release_never_plays_the_ball_towards_the_own_goal():
    """The set piece time runs out for a taker deep in the own half: facing the own goal with
    the ball it turns first; up the field of the ball it does not drive into it (that pushes it
    towards the own goal) but keeps on going round it; from the goal side it releases."""
    ref = referee(("FREEKICK", "own"), "START", t=0.0)
    back = holding(-6.0, -1.5, math.pi, t=5.0)
    cmd, path, _ = decide(back, context("defender_right", number=5, ref=ref))
    assert path[-1] == "ReleaseBall" and cmd.kick == "none" and cmd.omega != 0.0
    upfield = belief(-5.2, -1.5, phi=math.pi, b=ball(-6.0, -1.5), t=5.0)
    _, path, _ = decide(upfield, context("defender_right", number=5, ref=ref))
    assert path[-1] == "GetSetPieceBall"
    goal_side = belief(-6.8, -1.5, phi=0.0, b=ball(-6.0, -1.5), t=5.0)
    cmd, path, _ = decide(goal_side, context("defender_right", number=5, ref=ref))
    assert path[-1] == "ReleaseBall" and cmd.kick == "flat"


def test_opponent_kick_in_in_the_own_half_the_supporter_stands_in_the_way_of_the_pass():
    """An opponent kick-in at (-2.6, 5.7) with an opponent waiting in front of the own goal at
    (-6.4, 1.8), another farther off: the supporter goes between the ball and the one nearest
    to the own goal, a metre from it; up the field, or with nobody to pass to, it keeps the
    distance as before."""
    from robot_agent.behavior.strategy.set_plays import MarkSetPlayReceiver

    ref = referee(("THROWIN", "opponent"))
    mates = [mate(1, -8.5, 0.4, "goalkeeper"), mate(2, -0.2, 5.0, "attacker")]
    bel = belief(-3.5, 2.5, b=ball(-2.6, 5.7), obstacles=[(-6.4, 1.8), (-2.5, 6.2), (1.5, 3.0)], mates=mates)
    cmd, path, strat = decide(bel, context("supporter", number=3, ref=ref))
    assert path[-2:] == ["OpponentSetPlay", "MarkSetPlayReceiver"]
    x, y, _ = MarkSetPlayReceiver().place(strat.last_situation)
    assert math.hypot(x + 6.4, y - 1.8) == pytest.approx(1.0)
    assert towards(bel, cmd, x, y)
    up = belief(3.5, 2.5, b=ball(4.6, 5.7), obstacles=[(1.0, 1.8), (4.7, 6.2)], mates=mates)
    _, path, _ = decide(up, context("supporter", number=3, ref=ref))
    assert path[-1] == "KeepDistance"
    alone = belief(-3.5, 2.5, b=ball(-2.6, 5.7), obstacles=[(-2.5, 6.2)], mates=mates)
    _, path, _ = decide(alone, context("supporter", number=3, ref=ref))
    assert path[-1] == "KeepDistance"



# --- where the own set piece is played ---------------------------------------------------------


def _target(bel, ctx):
    from robot_agent.behavior.strategy.set_plays import set_piece_target

    return set_piece_target(_situation(bel, ctx))


def test_a_goal_kick_is_not_passed_to_a_mate_an_opponent_can_reach_but_cleared_far_up_the_field():
    ball_at = (-FIELD.half_length + 1.0, 1.5)
    ref = referee(("GOALKICK", "own"))
    mates = _team(("attacker", -4.0, 4.0), ("defender_right", -6.0, -2.0))
    free = _target(belief(-8.6, 1.2, b=ball(*ball_at), mates=mates), context("defender_left", number=4, ref=ref))
    assert math.hypot(free[0] - (-4.0), free[1] - 4.0) < 1e-6  # the attacker, free, ahead
    # an opponent 1 m off the way to the attacker steps into the pass; the defender behind the
    # ball is no target either: the ball goes far up the field
    opp = (-6.2, 3.4)
    far = _target(belief(-8.6, 1.2, b=ball(*ball_at), mates=mates, obstacles=(opp,)), context("defender_left", number=4, ref=ref))
    assert far[0] > ball_at[0] + 8.0
    assert math.hypot(far[0] - (-6.0), far[1] - (-2.0)) > 1.0


def test_a_deep_kick_in_without_a_free_mate_is_cleared_not_played_into_the_space_before_it():
    ref = referee(("THROWIN", "own"))
    b = ball(-5.0, -FIELD.half_width + 0.25)
    t = _target(belief(-5.5, -5.2, b=b), context("defender_right", number=5, ref=ref))
    assert t[0] > -5.0 + 8.0
    up = ball(2.0, -FIELD.half_width + 0.25)  # up the field: into the space ahead, 4 m
    t = _target(belief(1.5, -5.2, b=up), context("attacker", number=2, ref=ref))
    assert math.hypot(t[0] - 2.0, t[1] - up.y) == pytest.approx(4.0, abs=0.6)


def test_a_set_piece_close_to_the_goal_is_a_shot_only_where_the_goal_is_seen_wide_enough():
    """A free kick 4.5 m straight out is a shot; a corner kick, 5.9 m from the goal centre but
    seeing the goal's mouth under 1 degree, is not (the shot ran along the goal line into the
    keeper)."""
    from robot_agent.behavior.strategy.set_plays import goal_opening

    hl, hw = FIELD.half_length, FIELD.half_width
    assert math.degrees(goal_opening(hl - 0.25, hw - 0.25)) < 2.0 < 12.0 < math.degrees(goal_opening(hl - 4.5, 0.5))
    free = _target(belief(hl - 5.0, 0.5, b=ball(hl - 4.5, 0.5)), context("attacker", number=2, ref=referee(("FREEKICK", "own"))))
    assert free[0] == pytest.approx(hl)
    corner = _target(belief(hl - 0.5, hw - 0.5, b=ball(hl - 0.25, hw - 0.25)), context("attacker", number=2, ref=referee(("CORNER", "own"))))
    assert corner[0] < hl - 0.1  # not the goal


def test_a_kick_in_without_a_free_mate_goes_into_the_space_a_mate_reaches_first():
    """Kick-in at (3, 5.75): the supporter at (4, 3) is marked (an opponent 0.7 m from it, goal
    side), another opponent keeps its 2 m from the ball on the way towards the goal. The ball
    goes into a place the supporter gets to with it and well before the opponents (the taker's
    target), and the supporter is the receiver; with opponents all about, into none."""
    from robot_agent.behavior.strategy.ball_play import OPPONENT_REACTION, OPPONENT_SPEED
    from robot_agent.behavior.strategy.set_plays import SPACE_MARGIN, space_for_mate

    hw = FIELD.half_width
    bx, by = 3.0, hw - 0.25
    ref = referee(("THROWIN", "own"))
    mates = [mate(3, 4.0, 3.0, "supporter")]
    opps = [(4.6, 4.6), (4.5, 2.5)]
    bel = belief(2.6, hw - 0.6, b=ball(bx, by), mates=mates, obstacles=opps)
    s = _situation(bel, context("attacker", number=2, ref=ref))
    space = space_for_mate(s, bx, by, math.atan2(-by, FIELD.half_length - bx))
    assert space is not None and space[1] == 3
    (x, y), _ = space
    t_mate = max(math.hypot(4.0 - x, 3.0 - y) - 0.4, 0.0) / 2.0
    t_opp = min(OPPONENT_REACTION + max(math.hypot(ox - x, oy - y) - 0.4, 0.0) / OPPONENT_SPEED for ox, oy in opps)
    assert t_opp - t_mate > SPACE_MARGIN
    target = _target(bel, context("attacker", number=2, ref=ref))
    assert target == pytest.approx((x, y))  # the taker's choice
    # after START the taker's memory has the supporter as the receiver, the ball to arrive fast
    from robot_agent.behavior.strategy.set_plays import SPACE_ARRIVE, SetPieceMemory

    memory = SetPieceMemory()
    memory.choose_target(_situation(bel, context("attacker", number=2, ref=referee(("THROWIN", "own"), "START"))))
    assert memory.target == pytest.approx((x, y)) and memory.receiver == 3 and memory.arrive == SPACE_ARRIVE
    crowded = belief(2.6, hw - 0.6, b=ball(bx, by), mates=mates, obstacles=opps + [(1.5, 3.5), (2.5, 2.2), (0.5, 4.5)])
    s = _situation(crowded, context("attacker", number=2, ref=ref))
    assert space_for_mate(s, bx, by, math.atan2(-by, FIELD.half_length - bx)) is None
