"""`tribots bench drills`: the training ground runs the robots' whole pipeline in-process, and its
figures follow the skill: a keeper that stands still saves less than a keeper that plays."""

import json
import math
import subprocess
import sys

import pytest

import bench.drills as drills
from robot_agent import components
from robot_agent.interfaces import STOP, BehaviorComponent

pytestmark = pytest.mark.integration


class StandStill(BehaviorComponent):
    def __init__(self, team: str = "blue", number: int = 1) -> None:
        pass

    def decide(self, belief, context):
        return STOP


components.register("behavior", "stand_still_drill", f"{__name__}:StandStill")


def test_a_keeper_that_plays_saves_more_than_one_that_stands_still():
    trials = 8
    playing = sum(drills.keeper_trial("tribots", 3, k, "keeper_shot") for k in range(trials))
    still = sum(drills.keeper_trial("stand_still_drill", 3, k, "keeper_shot") for k in range(trials))
    assert playing > still, (playing, still)


def test_balls_wide_of_the_post_go_in_off_the_post_or_off_a_keeper_that_goes_for_them():
    """keeper_wide (seed 0): trial 21 goes in off the post past a keeper that stands still (the
    strategy's saves it); trial 23 misses the goal past it, and the strategy's keeper lets it
    pass (before session 27 it went for it at its line and deflected it in)."""
    assert not drills.keeper_trial("stand_still_drill", 0, 21, "keeper_wide")
    assert drills.keeper_trial("tribots", 0, 21, "keeper_wide")
    assert drills.keeper_trial("stand_still_drill", 0, 23, "keeper_wide")
    assert drills.keeper_trial("tribots", 0, 23, "keeper_wide")


def test_keeper_margins_are_banded_and_a_keeper_that_stands_still_lets_the_shots_past_it_in():
    """A keeper that stands still stops no shot that passes it by a margin (it is not in the
    way), and most of those straight at it (one glanced off its side into the goal); the bands
    hold every shot."""
    shots = [drills.keeper_shot("stand_still_drill", 0, k, "keeper_margin") for k in range(10)]
    past = [saved for saved, m in shots if m >= 0.0]
    straight = [saved for saved, m in shots if m == -math.inf]
    assert past and not any(past)
    assert sum(straight) > len(straight) / 2
    bands = drills.margin_bands(shots)
    assert sum(b["shots"] for b in bands.values()) == len(shots)
    assert bands["0 .. inf s"] == {"shots": len(past), "goals": len(past)}
    assert drills.margin_bands([(False, 0.3), (True, -0.15), (True, -math.inf)]) == {
        "straight at it": {"shots": 1, "goals": 0}, "-inf .. -0.2 s": {"shots": 0, "goals": 0},
        "-0.2 .. -0.1 s": {"shots": 1, "goals": 0}, "-0.1 .. 0 s": {"shots": 0, "goals": 0}, "0 .. inf s": {"shots": 1, "goals": 1}}


def test_the_same_trial_gives_the_same_outcome():
    assert [drills.keeper_trial("simple_play", 1, k, "keeper_roll") for k in range(3)] == \
        [drills.keeper_trial("simple_play", 1, k, "keeper_roll") for k in range(3)]


def test_an_attacker_that_stands_still_never_scores():
    assert all(drills.finish_trial("stand_still_drill", "simple_play", 0, k) is None for k in range(2))
    assert all(drills.defend_trial("simple_play", "stand_still_drill", 0, k) for k in range(2))


def test_a_trace_is_a_replay_of_the_trial():
    g = drills.Ground((0, 0))
    g.trace = []
    g.add("blue", 1, "goalkeeper", "tribots", (-8.4, 0.0, 0.0))
    g.build().place_ball(-5.0, 1.0)
    for _ in range(10):
        g.step()
    r = g.replay()
    assert len(r["t"]) == 10 and list(r["robots"]) == ["blue.1"] and r["ball"][0] == pytest.approx([-5.0, 1.0], abs=0.01)


def test_cli_prints_one_json_object():
    proc = subprocess.run([sys.executable, "-m", "tribots.cli", "bench", "drills", "--trials", "2", "--behaviors", "simple_play",
                           "--drills", "keeper_roll", "finish", "defend", "kickin_attack", "pressed", "--json"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    r = json.loads(proc.stdout)
    res = r["behaviors"]["simple_play"]
    assert set(res) == {"keeper_roll", "finish", "defend", "kickin_attack", "pressed"} and r["trials"] == 2
    assert set(res["kickin_attack"]) == {"kept", "goals_for", "goals_against", "kicked", "wall_s"}
    assert 0.0 <= res["pressed"]["kept"] <= 1.0
    assert 0.0 <= res["keeper_roll"]["saved"] <= 1.0 and 0.0 <= res["finish"]["scored"] <= 1.0 and 0.0 <= res["defend"]["held"] <= 1.0


def test_a_team_that_stands_still_at_the_opponents_kick_in_concedes():
    assert not all(drills.kickin_trial("stand_still_drill", "simple_play", 0, k) for k in range(3))


def test_a_team_that_stands_still_at_its_own_kick_in_never_keeps_the_ball():
    runs = [drills.kickin_attack_trial("stand_still_drill", "simple_play", 0, k) for k in range(2)]
    assert not any(r.kept or r.goal_for for r in runs)


def test_the_own_kick_off_is_kept_by_a_team_that_plays_it_and_never_by_one_that_stands():
    """The kick-off drill: a team that stands still never plays the ball (nobody keeps it); the
    strategy passes and a team-mate gets it (trials are seeded: the same each run)."""
    still = [drills.kickoff_trial("stand_still_drill", "simple_play", 0, k) for k in range(2)]
    assert not any(r.kept or r.goal_for for r in still)
    playing = [drills.kickoff_trial("tribots", "simple_play", 0, k) for k in range(2, 5)]
    assert any(r.kept for r in playing) and not any(r.goal_against for r in playing)


def test_at_the_opponents_kick_off_a_team_that_stands_still_concedes_where_the_strategy_holds():
    """The kick-off defence drill: yellow (the simple play) takes the kick-off and kicks it; in
    this seeded trial it scores against a team that stands still and not against the strategy."""
    still = drills.kickoff_trial("stand_still_drill", "simple_play", 0, 5, taking="yellow")
    assert still.kept and still.kicked and still.goal_against and not still.won
    assert not drills.kickoff_trial("tribots", "simple_play", 0, 5, taking="yellow").goal_against


def test_a_kick_in_kept_is_a_team_mate_first_at_the_ball_after_the_taker():
    """The outcome follows the physics' touches: the taker (blue's first at the ball), then
    whoever comes next decides."""
    from sim.physics import PhysicsEvent

    def course(touches, at=1.0):
        judge = drills.KeptJudge(["blue"] * 5 + ["yellow"] * 5, "blue", drills.KICKIN_KEEP_S)  # blue 0-4, yellow 5-9
        for kind, i in touches:
            judge.see([PhysicsEvent(kind, 0.0, robot=i, x=0.0, y=0.0)], at)
        return judge.kept

    assert course([("touch", 1), ("kick", 1), ("touch", 1), ("touch", 2), ("touch", 6)]) is True
    assert course([("kick", 1), ("touch", 6), ("touch", 2)]) is False
    assert course([("touch", 6), ("kick", 1), ("touch", 2)]) is False
    assert course([("kick", 1), ("out", None), ("touch", 2)]) is False
    assert course([("kick", 1), ("touch", 2)], at=drills.KICKIN_KEEP_S + 1.0) is False
    assert course([("kick", 1)]) is None


def test_a_set_piece_is_kicked_when_the_team_kicks_before_the_ball_has_moved_half_a_metre():
    """`KickedJudge`: blue's kick decides it while the ball lies within `SET_PIECE_MOVED_M` of
    its spot; a ball pushed that far first (by the taker's body, or an opponent) is a nudge."""
    from sim.physics import PhysicsEvent

    def course(steps):
        judge = drills.KickedJudge(["blue"] * 5 + ["yellow"] * 5, "blue", (1.0, 5.75))  # blue 0-4, yellow 5-9
        for kind, i, ball in steps:
            judge.see([PhysicsEvent(kind, 0.0, robot=i, x=0.0, y=0.0)] if kind else [], ball)
        return judge.kicked

    moved = (1.0 + drills.SET_PIECE_MOVED_M, 5.75)
    assert course([("touch", 1, (1.1, 5.75)), ("kick", 1, (1.2, 5.75))]) is True  # pushed a little, then kicked
    assert course([("touch", 1, (1.3, 5.75)), (None, None, moved), ("kick", 1, moved)]) is False  # pushed away
    assert course([("touch", 6, moved), ("kick", 1, moved)]) is False  # an opponent first
    assert course([("kick", 6, (1.2, 5.75))]) is None  # an opponent's kick is none of blue's
    assert course([("touch", 1, (1.2, 5.75))]) is None  # undecided


def test_a_late_taker_starts_far_from_the_ball_and_the_start_does_not_wait_for_it():
    """`kickin_late`: blue's taker starts 3.5-7 m from the ball; a team that stands still
    never kicks the set piece, the strategy does in some trials (seeded)."""
    g = drills._kickin_ground(0, drills.DRILLS.index("kickin_late"), 0, "blue", {"blue": "stand_still_drill", "yellow": "simple_play"},
                              (-8.0, 8.0), taker_range=(3.5, 7.0))
    ball, taker = g.physics.ball_pos, g.physics.pose[1]
    assert 3.5 - 1e-6 <= math.hypot(taker[0] - ball[0], taker[1] - ball[1]) <= 7.0 + 1e-6  # it stood still: where it started
    assert g.t < drills.REFEREE_MAX_WAIT_S  # the START came once yellow kept its distance
    still = [drills.kickin_attack_trial("stand_still_drill", "simple_play", 0, k, late=True) for k in range(2)]
    assert not any(r.kicked or r.kept for r in still)
    playing = [drills.kickin_attack_trial("tribots", "simple_play", 0, k, late=True) for k in range(3)]
    assert any(r.kicked for r in playing)


def test_whose_ball_follows_the_last_touch_and_where_it_goes_out():
    from sim.physics import PhysicsEvent

    def course(events, last="blue"):
        judge = drills.RestartJudge(["blue"] * 5 + ["yellow"] * 5, "blue", last=last)  # blue 0-4, yellow 5-9
        for kind, i, side in events:
            judge.see([PhysicsEvent(kind, 0.0, robot=i, side=side, x=0.0, y=0.0)])
        return judge.ours

    assert course([]) is True
    assert course([("touch", 6, 0)]) is False
    assert course([("touch", 6, 0), ("kick", 2, 0)]) is True
    assert course([("kick", 2, 0), ("out", 2, 0)]) is False  # played out: the opponents' kick-in
    assert course([("touch", 7, 0), ("out", 7, 1)]) is True  # out off an opponent: ours
    assert course([("kick", 2, 0), ("goal", 2, 1)]) is True
    assert course([("kick", 2, 0), ("goal", 2, -1)]) is False  # into the own goal
    assert course([("out", 2, 0), ("touch", 2, 0)]) is False  # nothing counts after the ball is out


def test_a_pressed_captain_that_stands_still_loses_the_ball():
    assert not all(drills.pressed_trial("stand_still_drill", "simple_play", 0, k) for k in range(3))


class Chatter(BehaviorComponent):
    """Sends one message a cycle and keeps what it got."""

    def __init__(self, team: str = "blue", number: int = 1) -> None:
        self.number = number
        self.got: list = []
        self.beliefs: list = []

    def decide(self, belief, context):
        self.got.append(list(context.messages))
        self.beliefs.append(belief)
        context.outbox.append(("all", f"hello from {self.number}"))
        return STOP


components.register("behavior", "chatter_drill", f"{__name__}:Chatter")


def test_team_frames_relay_team_mates_and_messages_within_the_team():
    g = drills.Ground((0, 1), team_frames=True)
    a = g.add("blue", 2, "attacker", "chatter_drill", (-2.0, 1.0, 0.0))
    b = g.add("blue", 3, "supporter", "chatter_drill", (-4.0, -2.0, 0.0))
    y = g.add("yellow", 2, "attacker", "chatter_drill", (3.0, 0.0, 3.14))
    g.build().place_ball(0.0, 0.0)
    for _ in range(8):
        g.step()
    assert (3, "hello from 3") in a.behavior.got[-1] and (2, "hello from 2") in b.behavior.got[-1]
    assert not any(text == "hello from 3" for _, text in y.behavior.got[-1])  # not the other team's
    mates = {m.number: m for m in a.behavior.beliefs[-1].teammates}
    assert set(mates) == {3} and mates[3].role == "supporter" and mates[3].x == pytest.approx(-4.0, abs=0.1)
    yellow_mates = y.behavior.beliefs[-1].teammates
    assert yellow_mates == ()  # yellow's only robot: no team-mates (the team frame is its own team's)


def test_the_loose_ball_rolls_in_front_of_the_goal_and_not_into_it_by_itself():
    """`loose`: the ball 1.5-6.5 m from yellow's goal line within 3 m of the axis, rolling at
    1-2.5 m/s on a way that does not end in the goal; blue's attacker 1-3 m from it, a yellow
    defender contesting it 0.6-2 m from it."""
    for k in range(12):
        g = drills._loose_ground("stand_still_drill", "stand_still_drill", 0, k)
        ph = g.physics
        (bx, by, _), (vx, vy, _) = ph.ball_pos.tolist(), ph.ball_vel.tolist()
        assert 2.5 <= bx <= 7.5 and abs(by) <= 3.0 and 1.0 <= math.hypot(vx, vy) <= 2.5
        sp = math.hypot(vx, vy)
        reach = sp * sp / (2.0 * drills.ROLLING_DECEL)
        if vx > 0.0 and (bx + reach * vx / sp) >= 9.0:  # reaches the goal line: beside the goal
            assert abs(by + vy / vx * (9.0 - bx)) > 1.0
        att = next(p for p in g.players if p.team == "blue" and p.role == "attacker")
        opp = next(p for p in g.players if p.team == "yellow" and p.role == "defender_left")
        d = lambda p: math.hypot(ph.pose[p.index][0] - bx, ph.pose[p.index][1] - by)  # noqa: E731
        assert 0.99 <= d(att) <= 3.01 and 0.59 <= d(opp) <= 2.01


def test_a_cross_starts_wide_by_the_goal_line_with_the_supporter_in_front_of_the_goal():
    for k in range(8):
        g = drills._cross_ground("stand_still_drill", "stand_still_drill", 0, k)
        ph = g.physics
        bx, by, _ = ph.ball_pos.tolist()
        assert 7.5 <= bx <= 8.7 and 2.2 <= abs(by) <= 5.0 and ph.ball_vel.tolist() == [0.0, 0.0, 0.0]
        sup = next(p for p in g.players if p.team == "blue" and p.role == "supporter")
        sx, sy = ph.pose[sup.index][0], ph.pose[sup.index][1]
        assert 5.5 <= sx <= 7.0 and abs(sy) <= 2.5 and sy * by <= 0.0  # the far side


def test_a_team_that_stands_still_scores_neither_from_a_loose_ball_nor_from_a_cross():
    loose = [drills.loose_trial("stand_still_drill", "simple_play", 0, k) for k in range(2)]
    cross = [drills.cross_trial("stand_still_drill", "simple_play", 0, k) for k in range(2)]
    assert not any(r.scored for r in loose + cross)
    assert not all(r.ours for r in cross)  # the defence clears the ball lying by its goal line


def test_the_drills_cli_gives_the_loose_ball_and_the_cross():
    proc = subprocess.run([sys.executable, "-m", "tribots.cli", "bench", "drills", "--trials", "1", "--behaviors", "simple_play",
                           "--drills", "loose", "cross", "--json"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    res = json.loads(proc.stdout)["behaviors"]["simple_play"]
    assert set(res) == {"loose", "cross"}
    assert all(set(r) == {"scored", "kept", "conceded", "wall_s"} for r in res.values())


def test_a_counter_attack_scores_against_a_team_that_stands_still_more_than_against_the_strategy():
    """The counter-attack drill: the simple play's dribbler walks through a team that stands
    still and scores in some of these seeded trials; the strategy concedes fewer of the same."""
    still = [drills.counter_trial("stand_still_drill", "simple_play", 0, k).conceded for k in range(6)]
    playing = [drills.counter_trial("tribots", "simple_play", 0, k).conceded for k in range(6)]
    assert sum(still) >= 2 and sum(playing) < sum(still), (still, playing)
