"""`tribots bench robustness --quick` end to end on small, short games: one JSON object with an
entry per scenario and the goals judged."""

import json
import subprocess
import sys

import pytest

from bench.robustness import two_goalkeepers_s

pytestmark = pytest.mark.integration


def test_two_goalkeepers_are_counted_only_while_they_overlap():
    logs = [[(0.0, "goalkeeper"), (10.0, "defender")], [(0.0, "attacker"), (8.0, "goalkeeper")], [(0.0, "supporter")]]
    assert two_goalkeepers_s(logs, 20.0) == pytest.approx(2.0)
    assert two_goalkeepers_s([[(0.0, "goalkeeper")], [(5.0, "goalkeeper")]], 20.0) == pytest.approx(15.0)


def test_bench_robustness_quick():
    proc = subprocess.run(
        [sys.executable, "-m", "tribots.cli", "bench", "robustness", "--quick", "--duration", "20", "--team-size", "2", "--json"],
        capture_output=True, text=True, timeout=900,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    r = json.loads(proc.stdout)
    sc = r["scenarios"]
    assert [(s["loss"], s["delay_ms"], s["outage_s"]) for s in sc] == [(0.0, 0.0, 0.0), (0.3, 0.0, 0.0), (0.3, 300.0, 0.0), (0.0, 0.0, 10.0)]
    for s in sc:
        for k in ("goal_difference", "two_goalkeeper_s", "stopped_robot_s", "window_stopped_robot_s", "window_longest_stop_s", "start_latency_s_p50", "start_latency_s_p99", "role_changes_per_min",
                  "dropouts_per_min"):
            assert s[k] is not None, (k, s)
    perfect, delayed = sc[0], sc[2]
    # (how soon a START arrives also depends on how busy the machine is: only bounds that load
    # cannot break are checked)
    assert perfect["start_missing"] == 0 and perfect["start_latency_s_p50"] >= 0.0
    assert delayed["start_latency_s_p50"] >= 0.25  # the 300 ms delay shows
    # the outage cuts every robot off for 10 s: the coach takes each for gone; on a perfect link never
    assert sc[3]["dropouts_per_min"] > 0 and perfect["dropouts_per_min"] == 0
    assert set(r["goals"]) >= {"goal_difference_at_30pct_300ms_within_1_of_perfect", "outage_no_two_goalkeepers"}


def test_stops_are_counted_within_the_window_only():
    from bench.robustness import window_stops

    stops = {"blue.1": [[5.0, 12.0], [30.0, 31.0]], "blue.2": [[14.0, 16.0]], "yellow.1": [[10.0, 20.0]]}
    assert window_stops(stops, "blue", 10.0, 15.0) == (3.0, 2.0)  # 2 s of robot 1, 1 s of robot 2
    assert window_stops(stops, "blue", 40.0, 50.0) == (0.0, 0.0)
