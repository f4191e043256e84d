"""`tribots plot goals`: every goal of a game's or a tournament's report drawn from its replay."""

import json

import cv2
import numpy as np

from tribots.cli import main
from tribots.replay import SCALE, draw_goal


def _goal(t=30.0, frames=81):
    ts = [round(t - 8.0 + 0.1 * i, 3) for i in range(frames)]
    ball = [[5.0 + 4.5 * i / (frames - 1), 0.2] for i in range(frames)]  # rolls into the +x goal
    robot = [[4.6 + 0.5 * i / (frames - 1), 0.2, 0.0] for i in range(frames)]
    return {"time": t, "team": "blue", "by_team": "blue", "by_number": 2, "own_goal": False,
            "kick": {"team": "blue", "number": 2, "x": 5.0, "y": 0.2, "before_s": 1.2}, "restart": {"command": None},
            "replay": {"t": ts, "ball": ball, "robots": {"blue.2": robot, "yellow.1": [[8.4, -0.5, 3.1]] * frames}}}


def test_a_goal_is_drawn_with_the_balls_way_and_the_robots(tmp_path):
    img = draw_goal(_goal(), "title")
    assert img.shape[1] == 20 * SCALE and img.ndim == 3
    red = (img[:, :, 2] > 200) & (img[:, :, 1] < 60) & (img[:, :, 0] < 60)
    ys, xs = np.nonzero(red)
    assert xs.min() < 15 * SCALE < xs.max()  # the ball's way runs from x = 5 m towards the goal
    blue = (img[:, :, 0] > 200) & (img[:, :, 1] > 100) & (img[:, :, 1] < 180) & (img[:, :, 2] < 60)
    assert blue.sum() > 50  # the blue robot


def test_cli_draws_every_goal_of_a_tournament_report(tmp_path, capsys):
    report = {"reports": [{"seed": 1, "stats": {"goals": [_goal(30.0), _goal(90.0)]}},
                          {"seed": 2, "stats": {"goals": [{"time": 5.0, "team": "yellow"}]}}]}  # an old report: no replay
    path = tmp_path / "t.json"
    path.write_text(json.dumps(report))
    assert main(["plot", "goals", "--report", str(path), "--out", str(tmp_path / "png"), "--seconds", "3"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [(g["game"], g["goal"]) for g in out["goals"]] == [(0, 0), (0, 1)] and out["without_replay"] == 1
    assert "goal for blue; last touch blue 2; kick blue 2 at (5.0, 0.2) 1.2 s before" in out["goals"][0]["goal_line"]
    for g in out["goals"]:
        assert cv2.imread(g["png"]) is not None
    assert main(["plot", "goals", "--report", str(path), "--out", str(tmp_path / "one"), "--game", "1"]) == 0
    assert json.loads(capsys.readouterr().out)["goals"] == []


def test_cli_rejects_a_missing_or_bad_report_with_a_clear_error(tmp_path, capsys):
    assert main(["plot", "goals"]) == 2
    assert "--report REPORT is needed" in capsys.readouterr().err
    assert main(["plot", "goals", "--report", str(tmp_path / "none.json")]) == 2
    assert "cannot read the report" in capsys.readouterr().err
    bad = tmp_path / "bad.json"
    bad.write_text("[1, 2]")
    assert main(["plot", "goals", "--report", str(bad)]) == 2
    assert "not a game or tournament report" in capsys.readouterr().err
    one = tmp_path / "one.json"
    one.write_text(json.dumps({"seed": 3, "stats": {"goals": []}}))
    assert main(["plot", "goals", "--report", str(one), "--game", "4"]) == 2
    assert "--game 4: the report has games 0..0" in capsys.readouterr().err
