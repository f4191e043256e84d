"""`tribots bench robustness`: how the team copes when its network breaks (issue 5; paper 5.2:
every robot makes its own decisions and plays on when communication breaks down).

Lock-step games in which one team (blue) plays over impaired links, both directions of every
robot's link, against the same opponent (yellow, the same behaviour) on a perfect network:

- a sweep of loss {0, 10, 30, 50} % x delay {0, 200, 1000} ms, jitter a quarter of the delay
  (normal), plus the goal's scenario of 30 % loss at 300 ms;
- a 10 s outage of every link of the team at 30 % of the game (in play, before half time).

Per scenario (`scenarios`, means over `--games` games seeded S, S + 1, ...):

- `goal_difference`: blue's goals minus yellow's;
- `two_goalkeeper_s`: seconds in which two or more blue robots played goalkeeper at once (from
  each robot's log of the roles it played, on simulation time);
- `stopped_robot_s`: robot seconds blue robots stood still (beyond their first second of
  standing) while the ball was in play (the simulator's truth);
- `window_stopped_robot_s` and `window_longest_stop_s`: the same within the outage's window
  (from 30 % of the game, 10 s; in every scenario, so that the outage compares with the perfect
  network over the same stretch of play), and the longest any one blue robot stood still in it;
- `start_latency_s_p50/p99`: from each referee START to the moment the last blue robot had it
  (robots log when each referee command arrived); `start_missing`: STARTs some robot never got;
- `role_changes_per_min`: changes of the role blue robots played, per minute of game;
- `dropouts_per_min`: times the coach took a blue robot for gone (silent beyond its quiet limit,
  `shared.link_quality`), per minute: on a lossy link mostly runs of lost states, each of which
  reshuffles the team's roles twice.

Goals (issue 5): at 30 % loss and 300 ms the goal difference within 1 goal of the perfect
network's; during the outage no robot stops and no two robots keep the goalkeeper role; START
reaches every robot within 0.5 s at 30 % loss (p99; judged on the link without added delay,
which every message pays on top).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from shared.config import TribotsConfig, load
from shared.impairment import ImpairmentConfig

TEAM = "blue"  # the team whose network is broken
OUTAGE_AT, OUTAGE_S = 0.3, 10.0  # the outage: from this share of the game, this long


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--games", type=int, default=1, help="games per scenario")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--duration", type=float, default=120.0, help="simulated seconds per game (two halves)")
    p.add_argument("--team-size", type=int, default=5)
    p.add_argument("--behavior", help="both teams' behaviour (default: the configuration's)")
    p.add_argument("--pipeline", choices=("detections", "paper"), default="detections")
    p.add_argument("--quick", action="store_true", help="only the perfect network, the goal's scenario and the outage")
    p.add_argument("--config", help="TOML configuration")
    p.add_argument("--run-dir", help="where the games' logs go (default: a new temporary directory)")


def scenarios(quick: bool) -> list[dict[str, float]]:
    sweep = [{"loss": loss, "delay_ms": d} for loss in (0.0, 0.1, 0.3, 0.5) for d in (0.0, 200.0, 1000.0)]
    goal = {"loss": 0.3, "delay_ms": 300.0}
    out = [{"loss": 0.0, "delay_ms": 0.0}, {"loss": 0.3, "delay_ms": 0.0}, goal] if quick else sweep + [goal]
    return [{**s, "jitter_ms": s["delay_ms"] / 4.0, "outage_s": 0.0} for s in out] + [
        {"loss": 0.0, "delay_ms": 0.0, "jitter_ms": 0.0, "outage_s": OUTAGE_S}]


def game_config(base: TribotsConfig, a: argparse.Namespace, sc: dict[str, float], seed: int) -> TribotsConfig:
    from tribots.cli import PIPELINES
    from tribots.game import prepare

    d = base.model_dump()
    d["game"].update(seed=seed, mode="lockstep", duration_s=a.duration, team_size=a.team_size)
    d["robot"]["camera"], d["robot"]["vision"], d["robot"]["world_model"] = PIPELINES[a.pipeline]
    if a.behavior:
        d["robot"]["behavior"] = a.behavior
        for t in d["teams"].values():
            t["behavior"] = None
    imp = ImpairmentConfig(loss=sc["loss"], delay_ms=sc["delay_ms"], jitter_ms=sc["jitter_ms"])
    if sc["outage_s"] > 0:
        imp = ImpairmentConfig(outage_start_s=round(OUTAGE_AT * a.duration, 3), outage_s=sc["outage_s"])
    links = {}
    for n in range(1, a.team_size + 1):
        for direction in ("up", "down"):
            links[f"{TEAM}.{n}.{direction}"] = imp.model_dump()
    d["impairment_links"] = links
    d["impairment"] = ImpairmentConfig().model_dump()
    return prepare(TribotsConfig.model_validate(d), http_port=0, headless=True)


def two_goalkeepers_s(role_logs: list[list[tuple[float, str]]], end: float) -> float:
    """Seconds in [0, end] in which two or more of these robots played goalkeeper."""
    edges: list[tuple[float, int]] = []
    for log in role_logs:
        keeper_since = None
        for t, role in log:
            if role == "goalkeeper" and keeper_since is None:
                keeper_since = t
            elif role != "goalkeeper" and keeper_since is not None:
                edges += [(keeper_since, 1), (t, -1)]
                keeper_since = None
        if keeper_since is not None:
            edges += [(keeper_since, 1), (end, -1)]
    edges.sort()
    total, count, last = 0.0, 0, 0.0
    for t, step in edges:
        if count >= 2:
            total += t - last
        count += step
        last = t
    return total


def window_stops(stops: dict[str, list[list[float]]], team: str, t0: float, t1: float) -> tuple[float, float]:
    """Robot seconds the team's robots stood still within [t0, t1], and the longest stand-still
    of one robot in it (from the simulator's per-robot intervals)."""
    total, longest = 0.0, 0.0
    for key, intervals in stops.items():
        if not key.startswith(team + "."):
            continue
        for a, b in intervals:
            overlap = min(b, t1) - max(a, t0)
            if overlap > 0:
                total += overlap
                longest = max(longest, overlap)
    return round(total, 3), round(longest, 3)


def measure(report: dict[str, Any], run_dir: Path, duration: float) -> dict[str, Any]:
    robots = []
    for n in range(1, report["team_size"] + 1):
        f = run_dir / f"robot-{TEAM}-{n}.json"
        robots.append(json.loads(f.read_text()) if f.exists() else {})
    starts = [(i, c["time"]) for i, c in enumerate(report["referee_commands"]) if c["command"] == "START"]
    latencies, missing = [], 0
    for i, t in starts:
        got = [next((h[2] for h in r.get("referee_heard", []) if h[0] == i), None) for r in robots]
        if any(g is None for g in got):
            missing += 1
            continue
        latencies.append(max(0.0, max(got) - t))  # type: ignore[type-var]
    logs = [[(float(t), str(role)) for t, role in r.get("role_log", [])] for r in robots]
    changes = sum(max(0, len(log) - 1) for log in logs)
    score = report["score"]
    return {
        "goal_difference": score[TEAM] - score["yellow" if TEAM == "blue" else "blue"],
        "two_goalkeeper_s": round(two_goalkeepers_s(logs, report.get("duration_s") or duration), 3),
        "stopped_robot_s": (report.get("stopped_robot_s") or {}).get(TEAM),
        **dict(zip(("window_stopped_robot_s", "window_longest_stop_s"),
                   window_stops(report.get("robot_stops") or {}, TEAM, OUTAGE_AT * duration, OUTAGE_AT * duration + OUTAGE_S))),
        "start_latency_s": latencies,
        "start_missing": missing,
        "role_changes_per_min": round(changes / max(duration / 60.0, 1e-9), 2),
        "dropouts_per_min": round(sum(r.get("coach_dropouts") or 0 for r in report["robots"] if r["team"] == TEAM) / max(duration / 60.0, 1e-9), 2),
        "score": score,
    }


def run_robustness_bench(a: argparse.Namespace) -> dict[str, Any]:
    from tribots.tournament import play

    base = load(a.config) if a.config else TribotsConfig()
    root = Path(a.run_dir) if a.run_dir else Path(tempfile.mkdtemp(prefix="tribots-robustness-"))
    out = []
    for k, sc in enumerate(scenarios(a.quick)):
        games = []
        for g in range(a.games):
            seed = a.seed + g
            cfg = game_config(base, a, sc, seed)
            run_dir = root / f"s{k:02d}-g{g}"
            print(f"robustness: loss {sc['loss']:.0%}, delay {sc['delay_ms']:.0f} ms, outage {sc['outage_s']:.0f} s, "
                  f"seed {seed}", file=sys.stderr, flush=True)
            report, error = play(cfg, run_dir, lambda: False)
            if error:
                raise RuntimeError(f"a game failed: {error}")
            games.append(measure(report, run_dir, a.duration))
        lat = [x for gm in games for x in gm["start_latency_s"]]
        mean = lambda key: round(float(np.mean([gm[key] for gm in games])), 3) if games else None  # noqa: E731
        out.append({
            **sc,
            "goal_difference": mean("goal_difference"),
            "two_goalkeeper_s": mean("two_goalkeeper_s"),
            "stopped_robot_s": mean("stopped_robot_s"),
            "window_stopped_robot_s": mean("window_stopped_robot_s"),
            "window_longest_stop_s": max(gm["window_longest_stop_s"] for gm in games) if games else None,
            "start_latency_s_p50": round(float(np.percentile(lat, 50)), 3) if lat else None,
            "start_latency_s_p99": round(float(np.percentile(lat, 99)), 3) if lat else None,
            "start_missing": sum(gm["start_missing"] for gm in games),
            "role_changes_per_min": mean("role_changes_per_min"),
            "dropouts_per_min": mean("dropouts_per_min"),
            "scores": [gm["score"] for gm in games],
        })
    perfect = next(s for s in out if s["loss"] == 0 and s["delay_ms"] == 0 and s["outage_s"] == 0)
    goal = next(s for s in out if s["loss"] == 0.3 and s["delay_ms"] == 300 and s["outage_s"] == 0)
    outage = next(s for s in out if s["outage_s"] > 0)
    # START's p99 at 30 % loss: on a link without delay (the delay itself adds to every message)
    at30 = [s for s in out if s["loss"] == 0.3 and s["delay_ms"] == 0 and s["outage_s"] == 0 and s["start_latency_s_p99"] is not None]
    return {
        "benchmark": "robustness",
        "games": a.games, "seed": a.seed, "duration_s": a.duration, "team_size": a.team_size, "pipeline": a.pipeline,
        "behavior": a.behavior or base.robot.behavior,
        "scenarios": out,
        "goals": {
            "goal_difference_at_30pct_300ms_within_1_of_perfect": abs(goal["goal_difference"] - perfect["goal_difference"]) <= 1,
            "outage_no_two_goalkeepers": outage["two_goalkeeper_s"] <= 0.5,
            "outage_no_more_stopped_than_perfect": outage["stopped_robot_s"] <= perfect["stopped_robot_s"] + 1.0,
            # within the outage itself: no more standing than on the perfect network over the same
            # stretch of the game (a second per robot of slack), and no robot stood still throughout
            "outage_window_no_more_stopped_than_perfect": outage["window_stopped_robot_s"] <= perfect["window_stopped_robot_s"] + a.team_size,
            "outage_no_robot_stood_throughout": outage["window_longest_stop_s"] < OUTAGE_S - 1.0,
            "start_p99_at_30pct_loss_no_delay_s": max((s["start_latency_s_p99"] for s in at30), default=None),
        },
        "run_dir": str(root),
    }
