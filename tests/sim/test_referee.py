"""The automatic referee as a table of (situation, event) -> commands."""

from dataclasses import dataclass

import pytest

from sim.referee import Referee, RefereeView, RobotPos


@dataclass
class Ev:
    kind: str
    side: int = 0
    x: float = 0.0
    y: float = 0.0


def view(t, ball=(0.0, 0.0), robots=None, last=None):
    robots = robots if robots is not None else [RobotPos("blue", -3, 0), RobotPos("yellow", 3, 0)]
    return RefereeView(t, (ball[0], ball[1], 0.0), 0.0, robots, last)


def running(duration=0.0):
    r = Referee(half_length=100.0, duration=duration, delay=1.0)
    r.step(view(0.0), [])
    r.step(view(1.5), [])  # START after the kick-off
    assert r.phase == "running"
    return r


def cmds(acts):
    return [(c.command, c.team) for c in acts.commands]


def test_game_starts_with_first_half_and_kickoff_then_start():
    r = Referee(half_length=100.0, duration=0.0, delay=1.0)
    assert cmds(r.step(view(0.0), [])) == [("FIRST_HALF", None), ("KICKOFF", "blue")]
    assert cmds(r.step(view(0.5), [])) == []  # the delay has not passed
    assert cmds(r.step(view(1.1), [])) == [("START", None)]


def test_start_waits_until_robots_stand_legally_at_kickoff():
    r = Referee(half_length=100.0, duration=0.0, delay=1.0, max_wait=5.0)
    r.step(view(0.0), [])
    intruder = [RobotPos("blue", -3, 0), RobotPos("yellow", 0.5, 0.3)]  # yellow in the centre circle
    assert cmds(r.step(view(1.5, robots=intruder), [])) == []
    assert cmds(r.step(view(5.1, robots=intruder), [])) == [("START", None)]  # waited long enough


@pytest.mark.parametrize(
    "event,last,expected,ball",
    [
        (Ev("goal", side=1), "blue", [("STOP", None), ("GOAL", "blue"), ("KICKOFF", "yellow")], (0.0, 0.0)),
        (Ev("goal", side=-1), "yellow", [("STOP", None), ("GOAL", "yellow"), ("KICKOFF", "blue")], (0.0, 0.0)),
        (Ev("out", side=0, x=2.0, y=6.2), "blue", [("STOP", None), ("THROWIN", "yellow")], (2.0, 5.75)),
        (Ev("out", side=0, x=-8.9, y=-6.2), "yellow", [("STOP", None), ("THROWIN", "blue")], (-8.5, -5.75)),
        # over yellow's goal line (x = +9): touched last by yellow -> corner for blue
        (Ev("out", side=1, x=9.2, y=3.0), "yellow", [("STOP", None), ("CORNER", "blue")], (8.75, 5.75)),
        # touched last by blue -> goal kick for yellow
        (Ev("out", side=1, x=9.2, y=-3.0), "blue", [("STOP", None), ("GOALKICK", "yellow")], (8.0, -1.0)),
    ],
)
def test_running_play(event, last, expected, ball):
    r = running()
    acts = r.step(view(5.0, last=last), [event])
    assert cmds(acts) == expected
    assert acts.place_ball == pytest.approx(ball)
    assert r.phase == "set_piece"


def test_score_counts_goals():
    r = running()
    r.step(view(5.0), [Ev("goal", side=1)])
    assert r.score == {"blue": 1, "yellow": 0}


def test_stuck_ball_is_dropped():
    r = running()
    seen = []
    for t in range(2, 19):
        seen += cmds(r.step(view(float(t), ball=(1.0, 1.0)), []))
    assert seen[:2] == [("STOP", None), ("DROP_BALL", None)]


def test_half_time_changes_ends():
    r = Referee(half_length=10.0, duration=20.0, delay=1.0)
    r.step(view(0.0), [])
    r.step(view(1.5), [])
    acts = r.step(view(10.0), [])
    assert cmds(acts) == [("STOP", None), ("HALF_TIME", None)]
    assert not acts.place_robots_at_start and not r.second_half
    # the robots have heard HALF_TIME and stand still when people carry them (half the break)
    assert not r.step(view(10.5), []).place_robots_at_start
    acts = r.step(view(11.0), [])
    assert acts.place_robots_at_start and r.second_half and cmds(acts) == []
    acts = r.step(view(12.0), [])
    assert cmds(acts) == [("SECOND_HALF", None), ("KICKOFF", "yellow")]
    # after the change of ends blue defends the +x goal: a ball into it is yellow's goal
    ends_changed = [RobotPos("blue", 3, 0), RobotPos("yellow", -3, 0)]
    assert cmds(r.step(view(13.5, robots=ends_changed), [])) == [("START", None)]
    r.step(view(14.0, robots=ends_changed), [Ev("goal", side=1)])
    assert r.score == {"blue": 0, "yellow": 1}
    # the break is not part of the game's 20 s: it ends at 22 s
    assert "END_GAME" not in [c for c, _ in cmds(r.step(view(21.9), []))]
    assert "END_GAME" in [c for c, _ in cmds(r.step(view(22.0), []))]


def test_half_time_without_a_break_starts_the_second_half_at_once():
    r = Referee(half_length=10.0, duration=20.0, delay=1.0, break_s=0.0)
    r.step(view(0.0), [])
    acts = r.step(view(10.0), [])
    assert cmds(acts) == [("STOP", None), ("HALF_TIME", None), ("SECOND_HALF", None), ("KICKOFF", "yellow")]
    assert acts.place_robots_at_start and r.second_half


def test_end_of_game():
    r = running(duration=3.0)
    assert cmds(r.step(view(3.0), [])) == [("STOP", None), ("END_GAME", None)]
    assert r.phase == "ended" and cmds(r.step(view(4.0), [])) == []


def test_log_records_every_command_with_time():
    r = running()
    assert [c.command for c in r.log] == ["FIRST_HALF", "KICKOFF", "START"]
    assert r.log[-1].time == 1.5


def test_a_set_piece_forced_after_max_wait_is_counted_against_the_team_out_of_place():
    r = Referee(half_length=100.0, duration=0.0, delay=1.0, max_wait=5.0)
    r.step(view(0.0), [])  # FIRST_HALF, KICKOFF blue
    # yellow stands inside the centre circle at its own kick-off defence: illegal
    inside = [RobotPos("blue", -1.0, 0.0, 2), RobotPos("yellow", 0.5, 0.0, 3)]
    for t in (1.5, 3.0, 4.5):
        assert cmds(r.step(view(t, robots=inside), [])) == []
    assert cmds(r.step(view(5.0, robots=inside), [])) == [("START", None)]
    assert r.legality["set_pieces"] == 1 and r.legality["forced_starts"] == 1
    assert r.legality["offences"] == {"blue": 0, "yellow": 1} and r.legality["by_kind"] == {"KICKOFF": 1}
    # the forced start names the set piece and the robot out of place, not the one in place
    assert r.legality["forced"] == [
        {"t": 5.0, "kind": "KICKOFF", "team": "blue", "ball": [0.0, 0.0], "robots": [{"team": "yellow", "number": 3, "x": 0.5, "y": 0.0}]}
    ]
