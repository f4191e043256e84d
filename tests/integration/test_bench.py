"""`tribots bench loop` end to end on a small game: it prints one JSON object with the figures."""

import json
import subprocess
import sys

import pytest

pytestmark = pytest.mark.integration


def test_bench_loop_prints_its_figures():
    proc = subprocess.run(
        [sys.executable, "-m", "tribots.cli", "bench", "loop", "--duration", "4", "--team-size", "1", "--lockstep-runs", "2", "--json"],
        capture_output=True, text=True, timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    r = json.loads(proc.stdout)
    # the default game: the paper's image pipeline, world model and strategy
    assert r["components"] == {"camera": "omni", "vision": "omni", "world_model": "tribots", "behavior": "tribots"}
    rt = r["realtime"]
    assert rt["cycles"] > 60 and 0.0 <= rt["deadline_miss_share"] <= 1.0
    assert 0.0 < rt["behavior_cpu_ms_p99_max"] and all(r["behavior_cpu_ms"]["p99"] > 0 for r in rt["robots"])
    assert rt["processes"]["kinds"]["robot"]["processes"] == 2 and rt["processes"]["total_peak_rss_mib"] > 0
    assert rt["cpu_ms_per_cycle_median"] > 0 and all(v > 0 for v in rt["machine_reference_s"])
    sched = rt["scheduling"]  # real-time priority where the host permits it, the simulator above the robots
    if sched["robots_realtime"]:
        assert sched == {"robots_realtime": 2, "robots_dropped": 0, "robot_priority": 10, "sim_priority": 20, "reasons": []}
    else:
        assert sched["sim_priority"] is None and any("not permitted" in r for r in sched["reasons"])
    assert rt["misses_in_stalls_share"] is None if rt["deadline_misses"] == 0 else 0.0 <= rt["misses_in_stalls_share"] <= 1.0
    ls = r["lockstep"]
    # a figure, not a speed goal: on a busy machine a lock-step game runs slower than real time
    assert len(ls["runs"]) == 2 and ls["speedup_best"] >= ls["speedup_median"] > 0.0
    for run in ls["runs"]:
        assert run["simulated_s"] == pytest.approx(4.0, abs=0.1)
        assert all(v > 0 for v in run["machine_reference_s"])
        assert run["cpu_ms_per_step"]["robots"] > 0


def test_misses_in_stalls_tells_host_stalls_from_a_robot_overrunning():
    from bench.loop import misses_in_stalls

    # four robots: at t = 10.0x all four missed (a stall), robot 3 missed alone twice more
    robots = [{"miss_at": [10.01]}, {"miss_at": [10.02]}, {"miss_at": [10.05, 12.0, 14.0]}, {"miss_at": [10.07]}]
    assert misses_in_stalls(robots) == round(4 / 6, 4)
    assert misses_in_stalls([{"miss_at": [1.0]}, {"miss_at": [3.0]}]) == 1.0  # one of two is half
    assert misses_in_stalls([{"miss_at": []}, {}]) is None


def test_bench_loop_refuses_an_unknown_behaviour():
    proc = subprocess.run([sys.executable, "-m", "tribots.cli", "bench", "loop", "--behavior", "tiki_taka", "--json"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "no behaviour named 'tiki_taka'" in proc.stderr and "simple_play" in proc.stderr
    assert proc.stdout == ""


def test_bench_vision_and_calibrate_run(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "tribots.cli", "bench", "vision", "--scenes", "12", "--json"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    r = json.loads(proc.stdout)
    assert r["frame_ms_p50"] > 0 and r["render_ms_p50"] > 0 and len(r["ball_by_distance"]) == 7
    assert r["line_points_per_image_mean"] > 20 and r["line_point_error_m_median"] < 0.05
    out = tmp_path / "mirror.json"
    proc = subprocess.run([sys.executable, "-m", "tribots.cli", "calibrate", "--out", str(out), "--images", "2"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    rep = json.loads(proc.stdout)
    assert rep["matched"] == rep["markers"] and rep["residual_px_rms"] < 0.5
    from robot_agent.vision.mirror import MirrorModel

    assert abs(MirrorModel.load(out).cx - 323.4) < 0.5
