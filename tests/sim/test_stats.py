"""Game statistics on synthetic event sequences: passes completed and intercepted, shots, balls
out, possession, set plays executed and not executed."""

from dataclasses import dataclass

import pytest

from sim.referee import RefCommand
from sim.stats import GameStats

DT = 0.1
TEAMS = ["blue", "blue", "yellow", "yellow"]  # robot index -> team
B1, B2, Y1, Y2 = range(4)


@dataclass
class Ev:
    kind: str
    time: float
    robot: int | None = None
    x: float = 0.0
    y: float = 0.0


class Game:
    """Drives a GameStats step by step: `at(t, events, holders, commands, vel)`."""

    def __init__(self, **kw):
        self.stats = GameStats(TEAMS, **kw)
        self.t = 0.0

    def at(self, t, events=(), holders=(), commands=(), vel=(0.0, 0.0), second_half=False, ball=None):
        while self.t + DT < t - 1e-9:  # empty steps up to t
            self.t += DT
            self.stats.step(self.t, DT, [], holders, [], vel, second_half, ball)
        self.t = t
        cmds = [RefCommand(t, c, team) for c, team in commands]
        self.stats.step(t, DT, list(events), holders, cmds, vel, second_half, ball)
        return self

    def start(self, t=0.0, team="blue", kind="KICKOFF"):
        return self.at(t, commands=[(kind, team)]).at(t + 1.0, commands=[("START", None)])

    def team(self, name):
        return self.stats.as_dict()["teams"][name]


def test_pass_completed_by_a_team_mate():
    g = Game().start()
    g.at(2.0, [Ev("kick", 2.0, B1, x=-2.0, y=0.0)], vel=(0.0, 3.0))  # sideways: not a shot
    g.at(3.5, [Ev("touch", 3.5, B2)])
    b = g.team("blue")
    assert (b["kicks"], b["passes_tried"], b["passes_completed"], b["shots"]) == (1, 1, 1, 0)


def test_pass_intercepted_by_an_opponent():
    g = Game().start()
    g.at(2.0, [Ev("kick", 2.0, B1)], vel=(0.0, 3.0))
    g.at(2.5, [Ev("touch", 2.5, Y1)])
    g.at(3.0, [Ev("touch", 3.0, B2)])  # too late: the opponent had it first
    b = g.team("blue")
    assert (b["passes_tried"], b["passes_completed"], b["passes_intercepted"]) == (1, 0, 1)


def test_a_team_mate_too_late_or_the_kicker_itself_does_not_complete_a_pass():
    g = Game().start()
    g.at(2.0, [Ev("kick", 2.0, B1)], vel=(0.0, 3.0))
    g.at(7.0, [Ev("touch", 7.0, B2)])  # after the 4 s window
    g.at(8.0, [Ev("kick", 8.0, B2)], vel=(0.0, 3.0))
    g.at(9.0, [Ev("touch", 9.0, B2)])  # the kicker runs after its own ball
    b = g.team("blue")
    assert (b["passes_tried"], b["passes_completed"], b["passes_intercepted"]) == (2, 0, 0)


def test_a_pass_into_touch_fails_even_if_a_team_mate_touches_the_ball_later():
    g = Game().start()
    g.at(2.0, [Ev("kick", 2.0, B1)], vel=(0.0, 3.0))
    g.at(3.0, [Ev("out", 3.0, B1)], commands=[("STOP", None), ("THROWIN", "yellow")])
    g.at(3.2, [Ev("touch", 3.2, B2)])  # the ball is not in play
    b = g.team("blue")
    assert (b["passes_tried"], b["passes_completed"]) == (1, 0)


def test_a_kick_at_the_goal_is_a_shot_not_a_pass():
    g = Game().start()
    # blue attacks +x in the first half: from (5, 1) towards (9, 0.2), inside the posts
    g.at(2.0, [Ev("kick", 2.0, B1, x=5.0, y=1.0)], vel=(6.0, -1.2))
    g.at(2.5, [Ev("touch", 2.5, B2)])
    b = g.team("blue")
    assert (b["kicks"], b["shots"], b["passes_tried"], b["passes_completed"]) == (1, 1, 0, 0)


@pytest.mark.parametrize(
    ("x", "y", "vel", "second_half", "shot"),
    [
        (5.0, 0.0, (6.0, 0.0), False, True),  # straight at the goal
        (5.0, 0.0, (-6.0, 0.0), False, False),  # at the own goal
        (5.0, 0.0, (6.0, 2.0), False, False),  # wide of the post
        (7.0, 0.0, (2.0, 0.5), False, True),  # y = 1.0 at the line: inside the 0.25 m margin
        (-5.0, 0.0, (6.0, 0.0), False, False),  # 14 m away: a clearance
        (-5.0, 0.0, (-6.0, 0.0), True, True),  # second half: blue attacks -x
        (5.0, 0.0, (0.0, 3.0), False, False),  # sideways
        (0.5, 0.0, (2.5, 0.0), False, False),  # at the goal but too soft: rolls 7.8 m of 8.5
        (0.5, 0.0, (2.7, 0.0), False, True),  # rolls 9.1 m
    ],
)
def test_shot_definition(x, y, vel, second_half, shot):
    assert GameStats(TEAMS).is_shot("blue", x, y, vel, second_half) is shot


def test_possession_by_mouth_then_last_touch_and_nobody_in_a_duel():
    g = Game().start()  # in play from t = 1; `holders` hold for every step up to the given time
    g.at(3.0, [Ev("touch", 3.0, B1)], holders=[B1])  # blue has the ball in the mouth: 1.0 .. 3.0
    g.at(4.0, [Ev("touch", 4.0, Y1)], holders=[B1, Y1])  # a duel: nobody
    g.at(6.0, holders=[])  # loose ball: yellow touched it last
    g.at(7.0, [Ev("out", 7.0, Y1)], commands=[("STOP", None), ("THROWIN", "blue")])  # still yellow's
    g.at(9.0)  # out of play: nobody
    b, y = g.team("blue"), g.team("yellow")
    assert b["possession_s"] == pytest.approx(2.0)
    assert y["possession_s"] == pytest.approx(3.0)
    assert (b["possession"], y["possession"]) == (pytest.approx(0.4), pytest.approx(0.6))
    assert g.stats.as_dict()["in_play_s"] == pytest.approx(6.0)


def test_no_possession_before_the_first_touch_and_shares_are_zero_without_any():
    g = Game().start()
    g.at(3.0)
    assert g.team("blue")["possession"] == 0.0 and g.team("yellow")["possession"] == 0.0


def test_set_play_executed_by_the_team_within_the_set_piece_time():
    g = Game().start(team="blue", kind="KICKOFF")  # START at 1.0
    g.at(3.0, [Ev("kick", 3.0, B1)], vel=(0.0, 2.0))
    b = g.team("blue")
    assert (b["set_plays"], b["set_plays_executed"]) == (1, 1)
    assert g.team("yellow")["set_plays"] == 0


def test_set_play_not_executed_when_the_opponent_plays_the_ball_first():
    g = Game().start(team="yellow", kind="CORNER")
    g.at(2.0, [Ev("touch", 2.0, B1)])
    g.at(2.5, [Ev("kick", 2.5, Y1)], vel=(0.0, 2.0))
    y = g.team("yellow")
    assert (y["set_plays"], y["set_plays_executed"]) == (1, 0)


def test_set_play_not_executed_after_the_set_piece_time():
    g = Game().start(team="blue", kind="GOALKICK")  # START at 1.0
    g.at(8.5, [Ev("touch", 8.5, B1)])  # 7.5 s later
    b = g.team("blue")
    assert (b["set_plays"], b["set_plays_executed"]) == (1, 0)


def test_set_play_not_executed_when_play_stops_first_and_a_drop_ball_belongs_to_nobody():
    g = Game().start(team="blue", kind="THROWIN")
    g.at(2.0, commands=[("STOP", None), ("DROP_BALL", None)])
    g.at(3.0, commands=[("START", None)])
    g.at(4.0, [Ev("touch", 4.0, B1)])
    b, y = g.team("blue"), g.team("yellow")
    assert (b["set_plays"], b["set_plays_executed"]) == (1, 0)
    assert y["set_plays"] == 0


def test_events_out_of_play_are_ignored():
    g = Game()
    g.at(0.5, [Ev("kick", 0.5, B1)], holders=[B1], vel=(0.0, 2.0))  # before any START
    g.at(1.0, commands=[("KICKOFF", "blue")])
    g.at(1.5, [Ev("touch", 1.5, B1)], holders=[B1])  # during the set piece
    b = g.team("blue")
    assert b["kicks"] == 0 and b["possession_s"] == 0.0


def test_without_a_referee_the_ball_is_in_play_from_the_start():
    g = Game(in_play=True)
    g.at(0.1, [Ev("kick", 0.1, Y1)], vel=(0.0, 2.0))
    g.at(0.5, [Ev("touch", 0.5, Y2)])
    y = g.team("yellow")
    assert (y["kicks"], y["passes_completed"]) == (1, 1)
    assert y["possession"] == 1.0


def test_goals_logged_with_scorer_last_kick_and_restart():
    g = Game().start(0.0, "yellow", "CORNER")  # yellow's corner, START at 1 s
    g.at(3.0, [Ev("kick", 3.0, Y2, x=-5.0, y=1.0)], vel=(-6.0, 0.0))
    g.at(3.5, [Ev("touch", 3.5, B1)])  # deflected by a blue robot into its own goal
    g.at(4.0, [Ev("goal", 4.0, B1, x=-9.0, y=0.3)], commands=[("STOP", None), ("GOAL", "yellow"), ("KICKOFF", "blue")])
    g.at(5.0, commands=[("START", None)])
    g.at(9.0, [Ev("kick", 9.0, B2, x=6.0, y=0.0)], vel=(7.0, 0.0))
    g.at(9.5, [Ev("goal", 9.5, B2, x=9.0, y=-0.2)], commands=[("STOP", None)])
    first, second = g.stats.as_dict()["goals"]
    assert (first["team"], first["by_team"], first["by_number"], first["own_goal"]) == ("yellow", "blue", 1, True)
    assert first["kick"] == {"team": "yellow", "number": 2, "x": -5.0, "y": 1.0, "before_s": 1.0}
    assert first["restart"] == {"command": "CORNER", "team": "yellow", "before_s": 3.0}
    assert (second["team"], second["by_team"], second["by_number"], second["own_goal"]) == ("blue", "blue", 2, False)
    assert second["kick"]["before_s"] == 0.5 and second["restart"] == {"command": "KICKOFF", "team": "blue", "before_s": 4.5}


def test_with_a_referee_a_goal_is_logged_only_as_the_referee_awards_it():
    """The log agrees with the referee's score: a ball that crosses the goal line in the step at
    which the game ends (the referee stops it instead of awarding a goal) is no goal."""
    g = Game(referee_awards_goals=True).start(0.0, "blue", "KICKOFF")
    g.at(3.0, [Ev("kick", 3.0, B2, x=6.0, y=0.0)], vel=(7.0, 0.0))
    g.at(3.5, [Ev("goal", 3.5, B2, x=9.0, y=0.1)], commands=[("STOP", None), ("GOAL", "blue"), ("KICKOFF", "yellow")])
    g.at(5.0, commands=[("START", None)])
    g.at(8.0, [Ev("kick", 8.0, B2, x=6.0, y=0.0)], vel=(7.0, 0.0))
    g.at(8.5, [Ev("goal", 8.5, B2, x=9.0, y=0.1)], commands=[("STOP", None), ("END_GAME", None)])
    g.at(9.0, commands=[("GOAL", "blue")])  # a GOAL without a crossing in its step logs nothing
    (goal,) = g.stats.as_dict()["goals"]
    assert (goal["time"], goal["team"], goal["kick"]["before_s"]) == (3.5, "blue", 0.5)
    # without a referee, the crossing is the goal
    free = Game(in_play=True)
    free.at(1.0, [Ev("goal", 1.0, Y1, x=-9.0, y=0.0)])
    assert [x["team"] for x in free.stats.as_dict()["goals"]] == ["yellow"]


def test_goals_after_half_time_go_to_the_team_attacking_that_goal():
    g = Game().start(0.0, "blue", "KICKOFF")
    g.at(2.0, [Ev("goal", 2.0, Y1, x=9.0, y=0.0)], second_half=True)  # blue defends +x after half time
    (goal,) = g.stats.as_dict()["goals"]
    assert (goal["team"], goal["by_team"], goal["own_goal"], goal["kick"]) == ("yellow", "yellow", False, None)


def test_territory_counts_the_ball_in_the_attacking_half_and_third_while_in_play():
    g = Game()
    g.at(1.0, ball=(6.0, 0.0))  # not in play yet: not counted
    g.start(1.0)  # START at 2 s
    g.at(3.0, ball=(4.0, 0.0))  # blue's attacking half, its attacking third from 3 m
    g.at(4.0, ball=(-1.0, 0.0))
    blue, yellow = g.team("blue"), g.team("yellow")
    assert blue["attacking_half_s"] == pytest.approx(1.0) and blue["attacking_third_s"] == pytest.approx(1.0)
    assert yellow["attacking_half_s"] == pytest.approx(1.0) and yellow["attacking_third_s"] == 0.0
    assert blue["territory"] == pytest.approx(0.5)
    g.at(5.0, ball=(-1.0, 0.0), second_half=True)  # ends changed: -x is blue's attacking half
    assert g.team("blue")["territory"] == pytest.approx(2.0 / 3.0, abs=1e-3)


def _running_server(team_size, duration_s):
    """A lock-step simulator with its referee, advanced until the game runs."""
    from shared.config import TribotsConfig
    from sim.server import SimServer

    d = TribotsConfig().model_dump()
    d["game"].update(team_size=team_size, mode="lockstep", duration_s=duration_s, seed=5)
    d["sim"].update(port=0, refbox_port=0, auto_referee=True)
    server = SimServer(TribotsConfig.model_validate(d))
    while server.referee.phase != "running":
        server.advance()
    return server


def test_the_simulator_feeds_its_statistics_into_the_result():
    from sim.physics import RobotCommand

    server = _running_server(1, 60.0)
    p = server.physics
    p.place_robot(0, 2.0, -3.0, 0.0)  # blue attacks +x: a shot from (2.3, -3) would miss the goal
    p.place_ball(2.0 + p.robot.mouth_distance + 0.01, -3.0)
    for _ in range(5):
        server.advance()
    p.set_command(0, RobotCommand(kick="flat", kick_speed=3.0))
    for _ in range(5):
        server.advance()
    blue = server.result()["stats"]["teams"]["blue"]
    assert (blue["kicks"], blue["passes_tried"], blue["shots"], blue["set_plays"]) == (1, 1, 0, 1)
    assert blue["possession"] == 1.0


def test_shot_log_says_how_each_shot_ended():
    """Each shot's flight ends in a goal (deflected or not), at the first touch (stopped by an
    opponent, a team-mate, the shooter), out, with a stop of play or after the flight time."""
    g = Game(referee_awards_goals=True).start(0.0, "blue", "KICKOFF")
    shot = dict(vel=(7.0, 0.0))
    g.at(2.0, [Ev("kick", 2.0, B1, x=5.0, y=0.0)], **shot)
    g.at(2.3, [Ev("touch", 2.3, Y1)])  # the keeper stops it ...
    g.at(2.6, [Ev("kick", 2.6, Y1, x=8.5, y=0.0)], vel=(-5.0, 0.0))  # ... and clears: the flight ends
    g.at(3.0, [Ev("kick", 3.0, B2, x=6.0, y=1.0)], **shot)
    g.at(3.2, [Ev("touch", 3.2, Y2)])  # deflected in: a goal all the same
    g.at(3.4, [Ev("goal", 3.4, Y2, x=9.0, y=0.3)], commands=[("STOP", None), ("GOAL", "blue"), ("KICKOFF", "yellow")])
    g.at(4.0, commands=[("START", None)])
    g.at(5.0, [Ev("kick", 5.0, B2, x=3.0, y=0.0)], **shot)
    g.at(5.5, [Ev("touch", 5.5, B1)])  # a team-mate touches it first (a goal now would still be the shot's)
    g.at(8.0, [Ev("kick", 8.0, B1, x=4.0, y=0.0)], **shot)
    g.at(9.0, [Ev("out", 9.0, None, x=9.0, y=0.8)], commands=[("STOP", None), ("GOALKICK", "yellow")])
    g.at(10.0, commands=[("START", None)])
    g.at(11.0, [Ev("kick", 11.0, B1, x=-2.0, y=0.0)], **shot)  # 11 m out: nothing happens in 3 s
    g.at(15.0, [Ev("touch", 15.0, Y1)])
    g.at(16.0, [Ev("kick", 16.0, B2, x=4.0, y=0.0)], **shot)
    g.at(16.5, commands=[("STOP", None), ("FREEKICK", "yellow")])
    g.at(17.0, commands=[("START", None)])
    g.at(18.0, [Ev("kick", 18.0, B1, x=5.0, y=0.0)], **shot)
    g.at(18.4, [Ev("touch", 18.4, B1)])  # the ball bounced back to the shooter
    g.at(18.6, [Ev("goal", 18.6, B1, x=9.0, y=0.0)], commands=[("STOP", None), ("END_GAME", None)])  # not awarded
    d = g.stats.as_dict()
    log = [(x["time"], x["number"], x["distance"], x["outcome"]) for x in d["shots"]]
    assert log == [(2.0, 1, 4.0, "stopped"), (3.0, 2, pytest.approx(3.162, abs=1e-3), "goal"), (5.0, 2, 6.0, "mate"),
                   (8.0, 1, 5.0, "out"), (11.0, 1, 11.0, "missed"), (16.0, 2, 5.0, "play stopped"), (18.0, 1, 4.0, "shooter")]
    assert d["shots"][0]["by_number"] == 1 and "by_number" not in d["shots"][1]
    assert d["shots"][0]["speed"] == 7.0 and d["shots"][0]["team"] == "blue"
    assert d["teams"]["blue"]["shot_outcomes"] == {"stopped": 1, "goal": 1, "mate": 1, "out": 1, "missed": 1, "play stopped": 1, "shooter": 1}
    assert d["teams"]["blue"]["shots"] == len(d["shots"]) and d["teams"]["yellow"]["shot_outcomes"] == {}


def test_each_goal_carries_a_replay_of_the_field_before_it():
    from shared.geometry import FIELD
    from sim.physics import RobotCommand
    from sim.server import REPLAY_HZ, REPLAY_S

    server = _running_server(2, 120.0)
    for _ in range(int(10.0 / server.dt)):  # more than the replay keeps
        server.advance()
    p = server.physics
    p.place_robot(0, 6.0, 0.5, 0.0)  # blue 1 attacks +x
    p.place_ball(6.0 + p.robot.mouth_distance + 0.01, 0.5)
    server.advance()
    p.set_command(0, RobotCommand(kick="flat", kick_speed=7.0))
    for _ in range(60):
        server.advance()
    (goal,) = server.result()["stats"]["goals"]
    r = goal["replay"]
    assert set(r["robots"]) == {"blue.1", "blue.2", "yellow.1", "yellow.2"}
    assert len(r["t"]) == len(r["ball"]) == len(r["robots"]["blue.1"]) == int(REPLAY_S * REPLAY_HZ) + 1
    assert 0.0 <= r["t"][-1] - goal["time"] < server.dt  # the last frame is the goal's step ...
    assert r["ball"][-1][0] > FIELD.half_length  # ... with the ball in the goal, not placed afresh
    assert r["t"][-1] - r["t"][0] == pytest.approx(REPLAY_S, abs=0.15)
    x, y, phi = r["robots"]["blue.1"][-1]
    assert (x, y) == pytest.approx((6.0, 0.5), abs=0.05)  # the shooter, where it kicked
