"""`tribots tournament` as a user runs it: two short lock-step games of real processes on loopback,
checked through its JSON (structure, and that the figures agree with each other)."""

import json
import subprocess
import sys

import pytest

pytestmark = pytest.mark.integration

FIGURES = ("possession", "territory", "passes_tried", "passes_completed", "passes_intercepted", "shots", "kicks", "set_plays", "set_plays_executed")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    d = tmp_path_factory.mktemp("tournament")
    report = d / "tournament.json"
    proc = subprocess.run(
        [sys.executable, "-m", "tribots.cli", "tournament", "--games", "2", "--duration", "20", "--team-size", "2",
         "--seed", "3", "--strategy", "simple_play", "--json", "--report", str(report), "--run-dir", str(d / "run"),
         "--strategy-params", "pass_readiness=0.3", "aggressiveness=0.6"],
        capture_output=True, text=True, timeout=120,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return json.loads(proc.stdout), proc.stderr, json.loads(report.read_text())


def test_stdout_is_one_json_object_and_progress_goes_to_stderr(run):
    result, stderr, _ = run
    assert result["strategy"] == "simple_play" and result["opponent"] == "simple_play"
    assert result["games_requested"] == 2 and result["totals"]["games"] == 2
    assert result["interrupted"] is False and result["failed_games"] == 0
    assert "game 1/2" in stderr and "game 2/2" in stderr


def test_games_alternate_sides_and_seeds(run):
    games = run[0]["games"]
    assert [g["seed"] for g in games] == [3, 4]
    assert [g["strategy_team"] for g in games] == ["blue", "yellow"]
    assert [g["opponent_team"] for g in games] == ["yellow", "blue"]


def test_the_strategy_team_starts_with_its_strategy_parameters(run):
    """Whichever side the strategy plays, its coach starts with --strategy-params; the opponent's
    with the defaults."""
    import tomllib
    from pathlib import Path

    result, _, _ = run
    assert result["strategy_params"] == {"pass_readiness": 0.3, "aggressiveness": 0.6}
    for g in result["games"]:
        cfg = tomllib.loads((Path(g["run_dir"]) / "config.toml").read_text())
        assert cfg["teams"][g["strategy_team"]]["strategy"] == {"pass_readiness": 0.3, "aggressiveness": 0.6}
        assert cfg["teams"][g["opponent_team"]].get("strategy", {}) == {}
        coach = json.loads((Path(g["run_dir"]) / f"coach-{g['strategy_team']}.json").read_text())
        assert coach["strategy"]["version"] == 1


def test_goals_add_up_and_the_mean_goal_difference_is_their_mean(run):
    result = run[0]
    games, tot = result["games"], result["totals"]
    for g in games:
        assert g["goals_for"] == g["score"][g["strategy_team"]]
        assert g["goals_against"] == g["score"][g["opponent_team"]]
        assert g["goal_difference"] == g["goals_for"] - g["goals_against"]
        assert g["result"] == ("win" if g["goal_difference"] > 0 else "loss" if g["goal_difference"] < 0 else "draw")
        assert g["duration_s"] == pytest.approx(20.0, abs=0.1)
        assert g["error"] is None
    mean = sum(g["goal_difference"] for g in games) / len(games)
    assert result["mean_goal_difference"] == pytest.approx(mean)
    assert tot["mean_goal_difference"] == pytest.approx(mean)
    assert tot["wins"] + tot["draws"] + tot["losses"] == 2
    assert tot["goals_for"] == sum(g["goals_for"] for g in games)
    assert tot["goals_against"] == sum(g["goals_against"] for g in games)


def test_figures_are_consistent(run):
    result = run[0]
    games, tot = result["games"], result["totals"]
    for g in games:
        for side in (g, g["opponent"]):
            assert set(FIGURES) <= set(side)
            assert 0.0 <= side["possession"] <= 1.0
            assert side["passes_completed"] + side["passes_intercepted"] <= side["passes_tried"]
            assert side["passes_tried"] + side["shots"] == side["kicks"]
            assert side["set_plays_executed"] <= side["set_plays"]
        if g["territory"] + g["opponent"]["territory"] > 0:
            assert g["territory"] + g["opponent"]["territory"] == pytest.approx(1.0, abs=1e-3)
        assert sum(goal["for"] for goal in g["goals"]) == g["goals_for"]
        assert sum(x["for"] for x in g["shot_log"]) == g["shots"] and sum(not x["for"] for x in g["shot_log"]) == g["opponent"]["shots"]
        assert sum(g["shot_outcomes"].values()) == g["shots"]  # every flight ended, the last one at the end of the game
        assert sum(not goal["for"] for goal in g["goals"]) == g["goals_against"]
        if g["possession"] + g["opponent"]["possession"] > 0:
            assert g["possession"] + g["opponent"]["possession"] == pytest.approx(1.0, abs=1e-3)
        assert g["set_plays"] + g["opponent"]["set_plays"] >= 2  # a kick-off per half
        assert g["wall_s"] > 0 and g["speedup"] > 0
    assert tot["mean_possession"] == pytest.approx(sum(g["possession"] for g in games) / 2, abs=1e-3)
    for k in ("passes_tried", "passes_completed", "shots", "set_plays", "set_plays_executed"):
        assert tot[k] == sum(g[k] for g in games)
    assert tot["passes_completed"] <= tot["passes_tried"]
    assert sum(tot["goals_from"]["for"].values()) == tot["goals_for"]
    assert sum(tot["goals_from"]["against"].values()) == tot["goals_against"]
    assert sum(b["shots"] for b in tot["shots_by_distance"]["for"].values()) == tot["shots"]
    assert sum(tot["shot_outcomes"]["for"].values()) == tot["shots"]
    # simple play against itself: the referee's forced starts, each side's, from the game reports
    reports = run[2]["reports"]
    for g, r in zip(games, reports):
        assert g["set_piece_offences"] == r["legality"]["offences"][g["strategy_team"]]
        assert g["opponent"]["set_piece_offences"] == r["legality"]["offences"][g["opponent_team"]]
        assert g["forced_starts"] == r["legality"]["forced"]
    assert tot["set_piece_offences"] == sum(g["set_piece_offences"] for g in games)
    assert tot["opponent_set_piece_offences"] == sum(g["opponent"]["set_piece_offences"] for g in games)


def test_report_file_holds_every_game_report_with_its_stats(run):
    result, _, report = run
    assert report["games"] == result["games"]
    assert len(report["reports"]) == 2
    for r, g in zip(report["reports"], result["games"]):
        assert r["seed"] == g["seed"] and r["mode"] == "lockstep" and r["team_size"] == 2
        assert r["behaviors"] == {"blue": "simple_play", "yellow": "simple_play"}
        assert set(r["stats"]["teams"]) == {"blue", "yellow"}


def test_goal_origins_from_the_strategys_view():
    from tribots.tournament import goal_view, totals

    log = [
        {"time": 50.0, "team": "blue", "own_goal": False, "kick": {"x": 6.0, "y": 1.0}, "restart": {"command": "CORNER", "team": "blue", "before_s": 4.0}},
        {"time": 90.0, "team": "blue", "own_goal": False, "kick": None, "restart": {"command": "KICKOFF", "team": "blue", "before_s": 30.0}},
        {"time": 95.0, "team": "yellow", "own_goal": True, "kick": None, "restart": {"command": None, "team": None, "before_s": 2.0}},
        # a shot of the scorers deflected by the conceding team, just after the conceding team's goal kick
        {"time": 99.0, "team": "yellow", "own_goal": True, "kick": {"team": "yellow", "x": -6.0, "y": 0.0},
         "restart": {"command": "GOALKICK", "team": "blue", "before_s": 5.0}},
    ]
    views = [goal_view(g, "blue") for g in log]
    # "own": the strategy's set piece, for goals against too (blue's goal kick, yellow scores)
    assert [(v["for"], v["from"]) for v in views] == [(True, "CORNER (own)"), (True, "open play"), (False, "own goal"),
                                                      (False, "GOALKICK (own)")]
    assert (views[0]["kick_x"], views[1]["kick_x"]) == (6.0, None)
    game = {"goal_difference": 1, "result": "win", "goals_for": 2, "goals_against": 1, "possession": 0.5, "territory": 0.6,
            "passes_tried": 0, "passes_completed": 0, "shots": 0, "set_plays": 0, "set_plays_executed": 0,
            "opponent": {"passes_tried": 0, "passes_completed": 0, "shots": 0}, "goals": views}
    tot = totals([game])
    assert tot["goals_from"] == {"for": {"CORNER (own)": 1, "open play": 1}, "against": {"GOALKICK (own)": 1, "own goal": 1}}
    yellow = goal_view(log[3], "yellow")  # the same goal from the scorers' view: the opponent's goal kick
    assert (yellow["for"], yellow["from"]) == (True, "GOALKICK (opponent)")
    assert tot["mean_territory"] == 0.6


def test_shots_by_distance_and_outcome_from_the_strategys_view():
    from tribots.tournament import shot_view, totals

    log = [{"time": 1.0, "team": "blue", "distance": 2.0, "outcome": "goal"}, {"time": 2.0, "team": "blue", "distance": 7.5, "outcome": "stopped"},
           {"time": 3.0, "team": "blue", "distance": 8.9, "outcome": "goal"}, {"time": 4.0, "team": "yellow", "distance": 11.0, "outcome": "out"}]
    views = [shot_view(x, "blue") for x in log]
    assert [(v["for"], v["distance"], v["outcome"]) for v in views] == [(True, 2.0, "goal"), (True, 7.5, "stopped"), (True, 8.9, "goal"),
                                                                          (False, 11.0, "out")]
    game = {"goal_difference": 2, "result": "win", "goals_for": 2, "goals_against": 0, "possession": 0.5, "territory": 0.5,
            "passes_tried": 0, "passes_completed": 0, "shots": 3, "set_plays": 0, "set_plays_executed": 0,
            "shot_outcomes": {"goal": 2, "stopped": 1},
            "opponent": {"passes_tried": 0, "passes_completed": 0, "shots": 1, "shot_outcomes": {"out": 1}}, "goals": [], "shot_log": views}
    tot = totals([game])
    assert tot["shots_by_distance"]["for"] == {"0-3 m": {"shots": 1, "goals": 1}, "3-6 m": {"shots": 0, "goals": 0},
                                               "6-9 m": {"shots": 2, "goals": 1}, "9-12 m": {"shots": 0, "goals": 0}}
    assert tot["shots_by_distance"]["against"]["9-12 m"] == {"shots": 1, "goals": 0}
    assert tot["shot_outcomes"] == {"for": {"goal": 2, "stopped": 1}, "against": {"out": 1}}


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--games", "0"], "--games must be at least 1"),
        (["--strategy", "no_such_strategy"], "no behaviour named 'no_such_strategy'"),
        (["--strategy", "simple_play", "--vs", "nobody"], "no behaviour named 'nobody'"),
        (["--strategy-params", "formation=wedge"], "--strategy-params: formation"),
        (["--strategy-params", "readiness=0.3"], "--strategy-params: readiness"),
        (["--strategy-params", "pass_readiness"], "is not NAME=VALUE"),
    ],
)
def test_bad_arguments_exit_2_with_a_clear_error(args, message):
    proc = subprocess.run([sys.executable, "-m", "tribots.cli", "tournament", *args], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert message in proc.stderr
    assert proc.stdout == ""


def test_a_game_that_fails_before_it_starts_is_tried_again_with_a_fresh_configuration(monkeypatch, tmp_path):
    """Two tournaments side by side: a port `prepare` found free was bound by the other one's
    process first, and the coach could not start ("could not bind to local_addr")."""
    from tribots import tournament

    calls = []

    def fake_play(cfg, run_dir, stopped):
        calls.append((cfg, run_dir.name))
        if len(calls) == 1:
            return {"wall_s": 0.0}, "coach-blue exited with an error; see ..."
        return {"wall_s": 3.0, "score": {"blue": 1, "yellow": 0}}, None

    monkeypatch.setattr(tournament, "play", fake_play)
    configs = iter(["first ports", "fresh ports"])
    report, error, where = tournament.play_game(lambda: next(configs), tmp_path / "game-03", lambda: False)
    assert error is None and report["wall_s"] == 3.0
    assert calls == [("first ports", "game-03"), ("fresh ports", "game-03-retry1")] and where.name == "game-03-retry1"


def test_a_game_that_failed_once_it_ran_is_not_played_again(monkeypatch, tmp_path):
    from tribots import tournament

    calls = []

    def fake_play(cfg, run_dir, stopped):
        calls.append(run_dir.name)
        return {"wall_s": 40.0}, "robot-blue-2 exited with an error; see ..."

    monkeypatch.setattr(tournament, "play", fake_play)
    _, error, where = tournament.play_game(lambda: "cfg", tmp_path / "game-00", lambda: False)
    assert error and calls == ["game-00"] and where.name == "game-00"
    calls.clear()
    monkeypatch.setattr(tournament, "play", lambda cfg, run_dir, stopped: (calls.append(run_dir.name), ({}, "sim failed"))[1])
    _, error, _ = tournament.play_game(lambda: "cfg", tmp_path / "game-01", lambda: False)
    assert error and calls == ["game-01", "game-01-retry1", "game-01-retry2"]  # START_TRIES, then it gives up
