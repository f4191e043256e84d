"""Smoke runs of the world-model benches (`tribots bench ball`, `tribots bench stuck`) and of the
figure-8 plot, with tiny sizes."""

import argparse
import json

import cv2

from bench.ball import add_arguments as ball_arguments
from bench.ball import run_ball_bench
from bench.plot_velocity import plot_velocity
from bench.stuck import add_arguments as stuck_arguments
from bench.stuck import run_stuck_bench


def _args(add, argv):
    ap = argparse.ArgumentParser()
    add(ap)
    return ap.parse_args(argv)


def test_ball_bench_smoke():
    out = run_ball_bench(_args(ball_arguments, ["--kick-trials", "2", "--chip-trials", "2", "--seed", "3"]))
    json.dumps(out)  # JSON-serialisable
    k = out["kicks"]
    assert k["trials"] == 2 and k["with_check"]["events"] >= 2
    assert k["without_check"]["restarts_per_trial"] == 0.0
    assert k["simple_world_model"]["events"] == k["with_check"]["events"]  # the games' filter on the same kicks
    assert k["simple_world_model_no_contact_noise"]["events"] == k["with_check"]["events"]
    c = out["chip_kicks_3d"]
    assert c["compared_frames"] > 10 and c["share_monocular"] > 0.0 and c["share_binocular"] > 0.0
    assert set(c["position_error_m"]) == {"ecm_mixed", "binocular_only"}


def test_stuck_bench_smoke():
    out = run_stuck_bench(_args(stuck_arguments, ["--trials", "1", "--duration", "2.5"]))
    json.dumps(out)
    assert set(out["scenarios"]) == {"wall", "robot_block", "pushed", "free_driving"}
    assert out["scenarios"]["wall"]["truth_events"] == 1
    assert out["scenarios"]["free_driving"]["false_detections"] == 0


def test_plot_velocity_writes_a_png(tmp_path):
    path = tmp_path / "fig8.png"
    out = plot_velocity(path, seed=1)
    img = cv2.imread(str(path))
    assert img is not None and img.shape == (560, 960, 3)
    assert out["odometry_minus_true_max_m_s"] > 0.3  # slippage while accelerating
    assert abs(out["odometry_minus_true_mean_steady_m_s"]) < 0.05
