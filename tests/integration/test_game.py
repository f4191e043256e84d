"""A whole game as a user starts it: `tribots game --headless --mode lockstep --duration 30`,
real processes on loopback, checked through its report."""

import json
import subprocess
import sys

import pytest

pytestmark = pytest.mark.integration


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    d = tmp_path_factory.mktemp("game")
    path = d / "report.json"
    proc = subprocess.run(
        [sys.executable, "-m", "tribots.cli", "game", "--headless", "--mode", "lockstep", "--duration", "30",
         "--seed", "3", "--pipeline", "detections", "--report", str(path), "--run-dir", str(d / "run")],
        capture_output=True, text=True, timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return json.loads(path.read_text()), proc.stdout, d / "run"


def test_report_has_the_promised_fields(report):
    r, _, _ = report
    assert set(r["score"]) == {"blue", "yellow"}
    assert r["duration_s"] == pytest.approx(30.0, abs=0.1)
    assert r["mode"] == "lockstep" and r["seed"] == 3
    assert len(r["robots"]) == 10 and len(r["links"]) == 20
    for rob in r["robots"]:
        for k in ("team", "number", "cycles", "deadline_misses", "compute_ms_p50", "compute_ms_p99", "pose_error_m_mean", "pose_error_m_p95"):
            assert k in rob
    for link in r["links"]:
        for k in ("sent", "delivered", "dropped_by_impairment", "rejected", "retransmitted"):
            assert k in link


def test_robots_and_ball_moved(report):
    r, _, _ = report
    assert r["ball_path_m"] > 1.0
    for rob in r["robots"]:
        assert rob["cycles"] > 600, rob  # ~900 frames in 30 s
        # a goalkeeper holds its line and moves little (0.8-3 m in 20-30 s games); others run
        assert rob["path_m"] > (0.1 if rob["role"] == "goalkeeper" else 2.0), rob


def test_every_referee_command_reached_every_robot(report):
    r, _, _ = report
    cmds = [c["command"] for c in r["referee_commands"]]
    assert cmds[:3] == ["FIRST_HALF", "KICKOFF", "START"]
    assert "END_GAME" in cmds
    for rob in r["robots"]:
        assert rob["referee_commands_missing"] == [], rob
        assert rob["referee_commands_received"] == len(cmds)


def test_nothing_was_rejected(report):
    r, _, _ = report
    for link in r["links"]:
        assert link["rejected"] == 0, link
        assert link["delivered"] > 0, link
    assert r["sim_rejected"]["total"] == 0
    for c in r["coaches"].values():
        assert c["rejected"]["total"] == 0


def test_beliefs_were_measured_against_truth(report):
    r, _, _ = report
    errors = [rob["pose_error_m_mean"] for rob in r["robots"]]
    assert None not in errors
    errors.sort()
    # the spine's simple world model cannot relocalize: a robot knocked far off may stay lost
    # (issue 3 brings global relocalization), so bound the typical robot, not every one
    assert errors[len(errors) // 2] < 0.3, errors


def test_the_game_ran_faster_than_real_time(report):
    r, _, _ = report
    assert r["speedup"] > 1.0
    cpu = r["cpu_ms_per_step"]
    assert all(cpu[k] is not None and cpu[k] > 0.0 for k in ("sim", "robots", "coaches")), cpu


@pytest.fixture(scope="module")
def lossy_report(tmp_path_factory):
    d = tmp_path_factory.mktemp("lossy")
    path = d / "report.json"
    proc = subprocess.run(
        [sys.executable, "-m", "tribots.cli", "game", "--headless", "--mode", "lockstep", "--duration", "20",
         "--team-size", "3", "--seed", "4", "--pipeline", "detections", "--loss", "0.3", "--delay-ms", "100", "--jitter-ms", "25",
         "--report", str(path), "--run-dir", str(d / "run")],
        capture_output=True, text=True, timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return json.loads(path.read_text())


def test_impaired_links_lose_datagrams_but_referee_commands_arrive(lossy_report):
    r = lossy_report
    assert r["impairment"]["loss"] == 0.3
    for link in r["links"]:
        assert link["sent"] > 0
        share = link["dropped_by_impairment"] / link["sent"]
        assert 0.15 < share < 0.45, link  # about 30 % of what was sent
        assert link["rejected"] == 0
    assert sum(link["retransmitted"] for link in r["links"] if link["direction"] == "coach_to_robot") > 0
    n = len(r["referee_commands"])
    for rob in r["robots"]:
        assert rob["referee_commands_missing"] == [], rob
        assert rob["referee_commands_received"] == n
        assert rob["path_m"] > (0.1 if rob["role"] == "goalkeeper" else 2.0), rob  # the robots play on


@pytest.fixture(scope="module")
def paper_report(tmp_path_factory):
    d = tmp_path_factory.mktemp("paper")
    path = d / "report.json"
    proc = subprocess.run(
        [sys.executable, "-m", "tribots.cli", "game", "--headless", "--mode", "lockstep", "--duration", "20",
         "--team-size", "3", "--seed", "5", "--pipeline", "paper", "--report", str(path), "--run-dir", str(d / "run")],
        capture_output=True, text=True, timeout=900,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return json.loads(path.read_text())


def test_paper_pipeline_keeps_every_robot_within_the_localization_goal(paper_report):
    """Rendered images, the image pipeline and the paper's world model in every robot: the mean
    pose error of each robot against the simulator's truth is within the benchmark's goal
    (issue 3: 0.08 m), and the ball is where the field players believe it. The half-time break
    is not measured (the coach leaves it out: the simulator moves the robots before they hear
    of the change of ends)."""
    r = paper_report
    for rob in r["robots"]:
        assert rob["cycles"] > 400 and rob["pose_error_m_mean"] is not None, rob
        assert rob["pose_error_m_mean"] < 0.08, rob
        assert rob["path_m"] > (0.1 if rob["role"] == "goalkeeper" else 2.0), rob
    field = [rob["ball_error_m_mean"] for rob in r["robots"] if rob["role"] != "goalkeeper" and rob["ball_error_m_mean"] is not None]
    assert field and sorted(field)[len(field) // 2] < 0.3, field
    for link in r["links"]:
        assert link["rejected"] == 0


def test_a_game_that_failed_before_it_started_is_played_again_with_fresh_ports(monkeypatch, tmp_path, capsys):
    """`tribots game`: a process that could not bind the port it was given (another socket got
    it first) fails the game before its clock ran; the game is played again with new ports in
    ``<run dir>-retry1``. A game that failed once it ran is not played again."""
    import argparse

    from tribots import game

    prepared, calls = [], []
    monkeypatch.setattr(game, "prepare", lambda cfg, http_port, headless: prepared.append(cfg) or f"ports {len(prepared)}")

    def fake_play(cfg, run_dir, a, stopped):
        calls.append((cfg, run_dir.name))
        if len(calls) == 1:
            return {"wall_s": 0.0, "score": {"blue": 0, "yellow": 0}, "duration_s": 0.0}, "coach-yellow exited with an error; see ..."
        return {"wall_s": 3.0, "score": {"blue": 1, "yellow": 0}, "duration_s": 30.0}, None

    monkeypatch.setattr(game, "_play_once", fake_play)
    a = argparse.Namespace(run_dir=str(tmp_path / "run"), http_port=0, headless=True, report=str(tmp_path / "report.json"))
    assert game.run_game("cfg", a) == 0
    assert calls == [("ports 1", "run"), ("ports 2", "run-retry1")] and prepared == ["cfg", "cfg"]
    assert json.loads((tmp_path / "report.json").read_text())["wall_s"] == 3.0
    assert "final score: blue 1 : 0 yellow" in capsys.readouterr().out

    calls.clear()
    monkeypatch.setattr(game, "_play_once", lambda cfg, run_dir, a, stopped: (calls.append(run_dir.name), (
        {"wall_s": 12.0, "score": {"blue": 0, "yellow": 0}, "duration_s": 12.0}, "robot-blue-2 exited with an error; see ..."))[1])
    assert game.run_game("cfg", a) == 1 and calls == ["run"]
