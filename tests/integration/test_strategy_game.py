"""The full strategy in a real game (issue 4): `tribots game --headless --mode lockstep` with the
Tribots strategy against the spine's simple play. Every referee command reaches every robot,
the strategy's team is never the reason a set piece had to be started by force (robots out of
place after the referee's longest wait), it plays its own set plays within the 7 s the rules
give, and its robots play (move, no cycle fails)."""

import json
import subprocess
import sys

import pytest

pytestmark = pytest.mark.integration


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    d = tmp_path_factory.mktemp("strategy")
    path = d / "report.json"
    proc = subprocess.run(
        [sys.executable, "-m", "tribots.cli", "game", "--headless", "--mode", "lockstep", "--duration", "120",
         "--team-size", "5", "--seed", "8", "--pipeline", "detections", "--blue-behavior", "tribots",
         "--yellow-behavior", "simple_play", "--report", str(path), "--run-dir", str(d / "run")],
        capture_output=True, text=True, timeout=900,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return json.loads(path.read_text()), d / "run"


def test_every_referee_command_reached_every_robot(report):
    r, _ = report
    assert r["behaviors"] == {"blue": "tribots", "yellow": "simple_play"}
    n = len(r["referee_commands"])
    kinds = {c["command"] for c in r["referee_commands"]}
    assert {"FIRST_HALF", "KICKOFF", "START", "STOP", "HALF_TIME", "SECOND_HALF"} <= kinds, kinds
    for rob in r["robots"]:
        assert rob["referee_commands_received"] == n and rob["referee_commands_missing"] == [], rob


def test_the_strategy_never_holds_up_a_set_piece(report):
    r, run = report
    lg = r["legality"]
    assert lg["set_pieces"] >= 3, lg  # the kick-offs of both halves and what the game brought
    # on failure: when, which set piece, who stood where, and whether a robot was lost then
    lost = {n: rob["pose_error_episodes"] for n, rob in json.loads((run / "coach-blue.json").read_text())["robots"].items()}
    assert lg["offences"]["blue"] == 0, {"forced": lg["forced"], "pose_error_episodes": lost}


def test_the_strategy_plays_its_set_plays_in_time_and_its_robots_play(report):
    r, run = report
    blue = r["stats"]["teams"]["blue"]
    assert blue["set_plays"] >= 1 and blue["set_plays_executed"] >= 0.6 * blue["set_plays"], blue
    for rob in r["robots"]:
        if rob["team"] == "blue":
            assert rob["path_m"] > (1.0 if rob["role"] == "goalkeeper" else 10.0), rob
            stats = json.loads((run / f"robot-blue-{rob['number']}.json").read_text())
            assert stats["cycle_errors"] == 0
