"""`tribots bench loop`: the perception-action loop under a full game on this machine.

1. A game of 2 x N robots in real time for `--duration` seconds with everything running: the
   simulator, both coaches with their dashboards, every robot. Measured: per-robot cycle compute
   p50/p99, the share of cycles that missed the 33 ms deadline, and for each kind of process its
   CPU share (CPU seconds per wall second, summed over processes of that kind) and peak resident
   memory, and the peak of all processes together: `total_peak_pss_mib` (proportional set size:
   a page shared by k processes counts 1/k in each, so the sum is the memory they hold
   together) and `total_peak_rss_mib` (the plain sum of RSS, which counts every shared library
   page and the shared memory-mapped field maps once per process: an upper bound).
   `cpu_ms_per_cycle_median`: the robots' CPU time while playing per cycle (the cycle and all
   the process does besides: the network, the timers), the robots' median: what a cycle costs,
   however busy the host. `misses_in_stalls_share`: the share of the misses that fell in a
   tenth of a second in which at least half the robots missed; misses together are the host
   stalling (all processes ran late at once), misses alone a robot overrunning its period.
   `machine_reference_s` as in 2., taken before and after.
2. The same game in lock-step mode, `--lockstep-runs` times: simulated seconds per wall second
   (the speed-up) of each run, their median and best, and CPU milliseconds per simulated step of
   each kind of process. On a shared machine the speed of a core varies from second to second;
   `machine_reference_s` (CPU seconds of a fixed pure-Python loop, min of three, taken before
   and after each run) says how fast this machine was meanwhile.

Goals (issue 2): < 1 % deadline misses, < 1.5 GiB resident for all processes, >= 10x in
lock-step.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import psutil

from shared.config import TribotsConfig, load
from tribots.game import Game, build_report, prepare


def _kind(name: str) -> str:
    return name.split("-")[0]  # sim, coach, robot


def _run(cfg: TribotsConfig, headless: bool, sample: bool) -> tuple[dict[str, Any], dict[str, Any]]:
    run_dir = Path(tempfile.mkdtemp(prefix="tribots-bench-"))
    cfg = prepare(cfg, http_port=0, headless=headless)
    game = Game(cfg, run_dir, headless)
    t0 = time.monotonic()
    sim = game.start()
    handles = {name: psutil.Process(p.pid) for name, p in game.procs}
    cpu: dict[str, float] = {}
    peak_rss: dict[str, int] = {}
    total_peak = total_peak_pss = 0
    rounds = 0
    try:
        while sim.poll() is None:
            total = total_pss = 0
            with_pss = rounds % 4 == 0  # PSS reads /proc/PID/smaps: every other second is enough
            rounds += 1
            for name, h in handles.items():
                try:
                    with h.oneshot():
                        ct = h.cpu_times()
                        if with_pss:
                            m = h.memory_full_info()
                            rss, total_pss = m.rss, total_pss + m.pss
                        else:
                            rss = h.memory_info().rss
                except psutil.Error:
                    continue
                cpu[name] = ct.user + ct.system
                peak_rss[name] = max(peak_rss.get(name, 0), rss)
                total += rss
            total_peak = max(total_peak, total)
            total_peak_pss = max(total_peak_pss, total_pss)
            time.sleep(0.5 if sample else 0.2)
        wall = time.monotonic() - t0
        game.stop(["sim"])
        game.stop()
    finally:
        game.stop(grace=2.0)
    report = build_report(cfg, run_dir)
    kinds: dict[str, dict[str, float]] = {}
    for name in handles:
        k = _kind(name)
        e = kinds.setdefault(k, {"processes": 0, "cpu_share": 0.0, "peak_rss_mib": 0.0})
        e["processes"] += 1
        e["cpu_share"] += cpu.get(name, 0.0) / wall
        e["peak_rss_mib"] = max(e["peak_rss_mib"], peak_rss.get(name, 0) / 2**20)
    for e in kinds.values():
        e["cpu_share"] = round(e["cpu_share"], 3)
        e["peak_rss_mib"] = round(e["peak_rss_mib"], 1)
    # the sum of RSS counts every shared page (libraries, the memory-mapped field maps) once per
    # process; the sum of PSS splits each shared page among its sharers: what all the processes
    # together hold in memory
    proc = {"kinds": kinds, "total_peak_rss_mib": round(total_peak / 2**20, 1), "total_peak_pss_mib": round(total_peak_pss / 2**20, 1),
            "wall_s": round(wall, 2), "run_dir": str(run_dir)}
    return report, proc


def run_loop_bench(a: argparse.Namespace) -> dict[str, Any]:
    base = load(a.config) if getattr(a, "config", None) else TribotsConfig()
    if getattr(a, "pipeline", None) or getattr(a, "behavior", None):
        from tribots.cli import PIPELINES

        b = base.model_dump()
        if a.pipeline:
            b["robot"]["camera"], b["robot"]["vision"], b["robot"]["world_model"] = PIPELINES[a.pipeline]
        if a.behavior:
            b["robot"]["behavior"] = a.behavior
        base = TribotsConfig.model_validate(b)
    d = base.model_dump()
    d["game"].update(team_size=a.team_size, seed=a.seed, mode="realtime", duration_s=a.duration)
    ref0 = machine_reference()
    rt_report, rt_proc = _run(TribotsConfig.model_validate(d), headless=False, sample=True)
    ref1 = machine_reference()
    robots = rt_report["robots"]
    own = _robot_stats(Path(rt_proc["run_dir"]))
    cycles = sum(r["cycles"] for r in robots)
    misses = sum(r["deadline_misses"] for r in robots)
    result: dict[str, Any] = {
        "benchmark": "loop",
        "team_size": a.team_size,
        "duration_s": a.duration,
        "realtime": {
            "cycles": cycles,
            "deadline_misses": misses,
            "deadline_miss_share": round(misses / cycles, 5) if cycles else None,
            "compute_ms_p50_median": round(float(np.median([r["compute_ms_p50"] or 0 for r in robots])), 4),
            "compute_ms_p99_max": round(float(max(r["compute_ms_p99"] or 0 for r in robots)), 4),
            "behavior_ms_p99_max": round(float(max(((r.get("components_ms") or {}).get("behavior") or {}).get("p99", 0) for r in robots)), 4),
            "behavior_cpu_ms_p99_max": round(float(max((r.get("behavior_cpu_ms") or {}).get("p99", 0) for r in robots)), 4),
            "cpu_ms_per_cycle_median": _cpu_per_cycle(robots),
            "misses_in_stalls_share": misses_in_stalls(own),
            "scheduling": _scheduling(own, Path(rt_proc["run_dir"])),
            "machine_reference_s": [ref0, ref1],
            "robots": [
                {k: r.get(k) for k in ("team", "number", "cycles", "deadline_misses", "compute_ms_p50", "compute_ms_p99", "components_ms", "behavior_cpu_ms")}
                for r in robots
            ],
            "processes": rt_proc,
            "score": rt_report["score"],
            "pose_error_m_mean": _mean([r["pose_error_m_mean"] for r in robots]),
        },
        "components": {k: getattr(base.robot, k) for k in ("camera", "vision", "world_model", "behavior")},
        "goals": {"deadline_miss_share_max": 0.01, "total_peak_pss_mib_max": 1536, "lockstep_speedup_min": 10},
    }
    if not a.no_lockstep:
        d["game"].update(mode="lockstep", duration_s=a.lockstep_duration or a.duration)
        runs = []
        for _ in range(max(1, a.lockstep_runs)):
            ref0 = machine_reference()
            ls_report, ls_proc = _run(TribotsConfig.model_validate(d), headless=True, sample=False)
            ref1 = machine_reference()
            runs.append(
                {
                    "simulated_s": ls_report["duration_s"],
                    "wall_s": ls_report["wall_s"],
                    "speedup": ls_report["speedup"],
                    "step_timeouts": ls_report["step_timeouts"],
                    "score": ls_report["score"],
                    "cpu_ms_per_step": ls_report.get("cpu_ms_per_step"),
                    "machine_reference_s": [ref0, ref1],
                    "processes": ls_proc,
                }
            )
        speeds = [r["speedup"] for r in runs if r["speedup"]]
        result["lockstep"] = {
            "speedup_median": round(float(np.median(speeds)), 2) if speeds else None,
            "speedup_best": max(speeds) if speeds else None,
            "runs": runs,
        }
    return result


def machine_reference() -> float:
    """CPU seconds of a fixed pure-Python loop (min of three): how fast a core is right now."""
    best = float("inf")
    for _ in range(3):
        t0 = time.process_time()
        acc = 0
        for i in range(1_000_000):
            acc += i * i % 7
        best = min(best, time.process_time() - t0)
    return round(best, 4)


def _robot_stats(run_dir: Path) -> list[dict[str, Any]]:
    """The robots' own statistics files of a run (with `miss_at`, which the report leaves out)."""
    out = []
    for f in sorted(run_dir.glob("robot-*.json")):
        try:
            out.append(json.loads(f.read_text()))
        except (OSError, ValueError):
            continue
    return out


def _scheduling(own: list[dict[str, Any]], run_dir: Path) -> dict[str, Any]:
    """How the loops were scheduled: robots at real-time priority (and those that dropped it),
    the simulator's priority, and why not where not."""
    sched = [r.get("scheduling") or {} for r in own]
    try:
        sim = json.loads((run_dir / "sim.json").read_text()).get("scheduling") or {}
    except (OSError, ValueError):
        sim = {}
    return {
        "robots_realtime": sum(s.get("priority") is not None for s in sched),
        "robots_dropped": sum(bool(s.get("dropped")) for s in sched),
        "robot_priority": next((s["priority"] for s in sched if s.get("priority") is not None), None),
        "sim_priority": sim.get("priority"),
        "reasons": sorted({s.get("reason") for s in [*sched, sim] if s.get("reason")}),
    }


def _cpu_per_cycle(robots: list[dict[str, Any]]) -> float | None:
    v = [r["cpu_s_playing"] * 1000.0 / r["cycles"] for r in robots if r.get("cpu_s_playing") and r.get("cycles")]
    return round(float(np.median(v)), 3) if v else None


def misses_in_stalls(robots: list[dict[str, Any]], window_s: float = 0.1) -> float | None:
    """The share of the robots' deadline misses (`miss_at`: when, on the host's monotonic clock)
    that fell in a window of `window_s` in which at least half of the robots missed."""
    at = [(t, i) for i, r in enumerate(robots) for t in r.get("miss_at") or ()]
    if not at:
        return None
    who: dict[int, set[int]] = {}
    for t, i in at:
        who.setdefault(int(t // window_s), set()).add(i)
    half = max(1, (len(robots) + 1) // 2)
    return round(sum(len(who[int(t // window_s)]) >= half for t, _ in at) / len(at), 4)


def _mean(xs: list[float | None]) -> float | None:
    v = [x for x in xs if x is not None]
    return round(float(np.mean(v)), 4) if v else None
