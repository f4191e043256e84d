"""Figure 10 of the paper, replayed situation by situation on the attacker of Figure 9: which
options became intentions (gained) and which lost the status (lost) in each situation."""

import pytest

from robot_agent.behavior.examples.attacker import AttackerSituation as S
from robot_agent.behavior.examples.attacker import make_attacker_strategy
from robot_agent.behavior.framework import BehaviorTree

ROOT, WING = "AttackerStrategy", "WingAttack"

# (label, situation, chain of intentions, gained, lost)
FIGURE_10 = [
    ("before (a): patrolling", S(), (ROOT, "Patrol"), (ROOT, "Patrol"), ()),
    ("before (a): still no ball", S(), (ROOT, "Patrol"), (), ()),
    ("(a) the ball is perceived", S(ball_known=True),
     (ROOT, "ApproachBall"), ("ApproachBall",), ("Patrol",)),
    ("(a) approaching", S(ball_known=True), (ROOT, "ApproachBall"), (), ()),
    ("(b) the robot reaches the ball", S(ball_known=True, ball_possessed=True),
     (ROOT, WING, "DribbleAlongTouchLine"), (WING, "DribbleAlongTouchLine"), ("ApproachBall",)),
    ("(b) dribbling", S(ball_known=True, ball_possessed=True),
     (ROOT, WING, "DribbleAlongTouchLine"), (), ()),
    # a passing line opens while dribbling: DribbleAlongTouchLine is not interruptible
    ("(b) dribbling, a pass line", S(ball_known=True, ball_possessed=True, free_kick_line=True),
     (ROOT, WING, "DribbleAlongTouchLine"), (), ()),
    ("(c) the point in the opponent half", S(ball_known=True, ball_possessed=True,
                                              dribble_point_reached=True),
     (ROOT, WING, "TurnToMiddle"), ("TurnToMiddle",), ("DribbleAlongTouchLine",)),
    ("(c) turning", S(ball_known=True, ball_possessed=True, dribble_point_reached=True),
     (ROOT, WING, "TurnToMiddle"), (), ()),
    ("(d) a good passing position", S(ball_known=True, ball_possessed=True,
                                      dribble_point_reached=True, free_kick_line=True),
     (ROOT, WING, "Kick"), ("Kick",), ("TurnToMiddle",)),
    ("(d) kicking", S(ball_known=True, ball_possessed=True, dribble_point_reached=True,
                      facing_middle=True, free_kick_line=True),
     (ROOT, WING, "Kick"), (), ()),
    # (e) after the kick the ball is gone (and out of sight): Patrol again
    ("(e) kicked", S(), (ROOT, "Patrol"), ("Patrol",), ("Kick", WING)),
]


def test_figure_10_course():
    tree = BehaviorTree(make_attacker_strategy(), debug=True)
    for label, situation, chain, gained, lost in FIGURE_10:
        command = tree.step(situation)
        record = tree.last_record
        assert record.intentions == chain, label
        assert record.gained == gained, label
        assert record.lost == lost, label
        assert command is not None
        if chain[-1] == "Kick":
            assert command.kick == "flat", label
        else:
            assert command.kick == "none", label


def test_e_with_the_ball_in_sight_approaches_it():
    tree = BehaviorTree(make_attacker_strategy(), debug=True)
    for _, situation, *_ in FIGURE_10[:-1]:
        tree.step(situation)
    tree.step(S(ball_known=True))
    assert tree.last_record.intentions == (ROOT, "ApproachBall")
    assert tree.last_record.lost == ("Kick", WING)


def test_turn_not_interruptible_finishes_before_the_kick():
    """Without interruptible TurnToMiddle (eq. 9 instead of 12) the pass line of (d) does not
    end the turn; the kick starts once the robot faces the middle."""
    tree = BehaviorTree(make_attacker_strategy(turn_interruptible=False), debug=True)
    for _, situation, *_ in FIGURE_10[:9]:
        tree.step(situation)
    d = dict(ball_known=True, ball_possessed=True, dribble_point_reached=True, free_kick_line=True)
    tree.step(S(**d))
    assert tree.last_record.intentions == (ROOT, WING, "TurnToMiddle")
    tree.step(S(**d, facing_middle=True))
    assert tree.last_record.intentions == (ROOT, WING, "Kick")
    assert tree.last_record.lost == ("TurnToMiddle",)


@pytest.mark.parametrize("cut", range(1, len(FIGURE_10)))
def test_losing_the_ball_anywhere_falls_back_by_priority(cut):
    tree = BehaviorTree(make_attacker_strategy(), debug=True)
    for _, situation, *_ in FIGURE_10[:cut]:
        tree.step(situation)
    tree.step(S(ball_known=True))
    assert tree.last_record.intentions == (ROOT, "ApproachBall")
