"""Smoke runs of `bench/localization.py` (tiny sizes) and of the Figure 7 plot."""

import argparse
import json
import math
import time

import cv2

from bench.localization import add_arguments, run_localization_bench
from bench.plot_localization import plot_localization_error


def test_localization_bench_runs_with_tiny_sizes():
    ap = argparse.ArgumentParser()
    add_arguments(ap)
    args = ap.parse_args(["--seed", "1", "--duration", "2", "--kidnaps", "2", "--settle", "0.5", "--kidnap-window", "1", "--pf-particles", "100", "--wrong-pose-trials", "2"])
    t0 = time.perf_counter()
    rep = run_localization_bench(args)
    assert time.perf_counter() - t0 < 20.0
    json.dumps(rep)  # JSON-able
    assert rep["frames"] == 60 + 2 * (15 + 30) and rep["particles"] == 100
    for name in ("line", "particle"):
        r = rep[name]
        for key in ("update_ms_p50", "update_ms_p99", "error_m_mean", "error_m_p95", "heading_error_deg_mean"):
            assert r[key] is not None and math.isfinite(r[key]) and r[key] >= 0.0, (name, key)
        assert 0.0 <= r["relocalization_success"] <= r["relocalization_success_mod_symmetry"] <= 1.0
        assert r["error_m_mean"] < 0.3  # tracking from the true start pose works at all
    assert set(rep["goals"]) >= {"update_ms_p50", "error_m_mean", "relocalization_success"}
    assert rep["goals"]["error_m_mean"]["goal"] == "<= 0.08"
    assert rep["dense_frames"]["points_p50"] >= 80
    wp = rep["wrong_pose"]
    assert wp["trials"] == 2
    for model in ("tribots", "simple"):
        assert 0.0 <= wp[model]["centre_turn_found_share"] <= 1.0 and 0.0 <= wp[model]["wheel_spin_kept_share"] <= 1.0


def test_add_arguments_leaves_an_existing_seed_option():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seed", type=int, default=7)
    add_arguments(ap)
    a = ap.parse_args([])
    assert a.seed == 7 and a.kidnaps >= 1 and a.duration > 0


def test_figure_7_is_written(tmp_path):
    out = plot_localization_error(tmp_path / "fig7.png", seed=0)
    img = cv2.imread(out["path"])
    assert img is not None and img.shape[0] > 300 and img.shape[1] > 600
    (x, y, phi), (tx, ty, tphi) = out["minimum"], out["true_pose"]
    assert math.hypot(x - tx, y - ty) < 0.1
