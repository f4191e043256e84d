"""Introspection: the record of a cycle (chain of intentions, gains and losses) and the ASCII
rendering of the tree with the active path marked."""

import logging
import random

from robot_agent.behavior.examples.attacker import AttackerSituation as S
from robot_agent.behavior.examples.attacker import make_attacker_strategy
from robot_agent.behavior.framework import (
    LEGEND,
    BehaviorTree,
    PriorityArbitrator,
    RandomArbitrator,
    render_tree,
    walk,
)
from robot_agent.behavior.framework.testing import DummyBehavior

BALL = dict(ball_known=True, ball_possessed=True)
BEFORE_D = [S(), S(ball_known=True), S(**BALL), S(**BALL, dribble_point_reached=True)]
D = S(**BALL, dribble_point_reached=True, free_kick_line=True)

FIGURE_10_D = """\
[*] AttackerStrategy (highest priority first)
 |-- [*] WingAttack (sequence)
 |   |-- [ ] DribbleAlongTouchLine
 |   |-- [-] TurnToMiddle {interruptible}
 |   `-- [+] Kick
 |-- [ ] ApproachBall
 `-- [ ] Patrol"""


def tree_at_d():
    tree = BehaviorTree(make_attacker_strategy(), debug=True)
    for situation in BEFORE_D:
        tree.step(situation)
    tree.step(D)
    return tree


def test_render_figure_10_d():
    tree = tree_at_d()
    assert tree.render(legend=False) == FIGURE_10_D
    assert tree.render().endswith("\n" + LEGEND)


def test_render_without_record_marks_nothing():
    text = render_tree(make_attacker_strategy())
    assert "[*]" not in text and "[+]" not in text and "[-]" not in text
    assert text.count("[ ]") == 7


def test_render_marks_gained_root_and_lost_subtree():
    tree = tree_at_d()
    tree.step(S())  # (e)
    lines = tree.render(legend=False).splitlines()
    assert lines[0].startswith("[*] AttackerStrategy")
    assert lines[1] == " |-- [-] WingAttack (sequence)"
    assert lines[4] == " |   `-- [-] Kick"
    assert lines[6] == " `-- [+] Patrol"
    fresh = BehaviorTree(make_attacker_strategy())
    fresh.step(S())
    assert fresh.render(legend=False).splitlines()[0].startswith("[+] AttackerStrategy")


def test_render_with_conditions():
    tree = tree_at_d()
    lines = tree.render(situation=D, show_conditions=True, legend=False).splitlines()
    assert lines[2].endswith("DribbleAlongTouchLine  ic")
    assert lines[4].endswith("Kick  IC")
    assert lines[6].endswith("Patrol  IC")


def test_render_random_weights():
    tree = RandomArbitrator([DummyBehavior("Left"), DummyBehavior("Right")], weights=[1, 3],
                            rng=random.Random(0), name="Penalty")
    assert render_tree(tree).splitlines() == [
        "[ ] Penalty (random)", " |-- [ ] Left {p=0.25}", " `-- [ ] Right {p=0.75}"]


def test_cycle_record_fields_summary_and_dict():
    tree = tree_at_d()
    record = tree.last_record
    assert record.cycle == 5
    assert record.intentions == ("AttackerStrategy", "WingAttack", "Kick")
    assert record.leaf == "Kick"
    assert [str(e) for e in record.events] == ["-TurnToMiddle", "+Kick"]
    assert record.summary() == "5: AttackerStrategy > WingAttack > Kick  -TurnToMiddle +Kick"
    assert record.to_dict() == {
        "cycle": 5, "intentions": ["AttackerStrategy", "WingAttack", "Kick"],
        "gained": ["Kick"], "lost": ["TurnToMiddle"],
        "events": [["lose", "TurnToMiddle"], ["gain", "Kick"]]}


def test_record_when_the_root_is_not_in_control():
    option = DummyBehavior("A")
    tree = BehaviorTree(PriorityArbitrator([option], name="Root"))
    assert tree.step(None) is None
    assert tree.last_record.path == () and tree.last_record.leaf is None
    assert tree.last_record.summary() == "1: (no intention)"
    option.set(True, True)
    tree.step(None)
    tree.stop(None)
    assert tree.last_record.lost == ("A", "Root") and not tree.in_control


def test_listener_and_logging(caplog):
    records = []
    tree = BehaviorTree(make_attacker_strategy(), listener=records.append)
    with caplog.at_level(logging.DEBUG, logger="robot_agent.behavior.framework.tree"):
        tree.step(S(ball_known=True))
    assert [r.intentions for r in records] == [("AttackerStrategy", "ApproachBall")]
    assert "AttackerStrategy > ApproachBall" in caplog.text


def test_walk_visits_the_whole_tree_depth_first():
    names = [b.name for b in walk(make_attacker_strategy())]
    assert names == ["AttackerStrategy", "WingAttack", "DribbleAlongTouchLine", "TurnToMiddle",
                     "Kick", "ApproachBall", "Patrol"]
