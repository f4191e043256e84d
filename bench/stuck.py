"""`tribots bench stuck`: the stuck detector (paper 4.2) on scripted pushes and blocks (JSON).

The simulator physics (`sim.physics.Physics`) runs in-process at 30 Hz. The subject robot's
odometry is the forward kinematics of its mean wheel speeds over the frame (as the simulator's
encoders report them); its self-localization poses are the true pose plus white noise (2 cm,
0.01 rad per frame: about the frame-to-frame jitter of a line-based localization; correlated
errors and relocalization jumps are not modelled), fed to `EgomotionEstimator`; the detector is
`StuckDetector` with the commanded velocity. Scenarios, `--trials` of each, seeded:

- `wall`: drive forward (1 to 2.5 m/s) into the side wall from 0.5 to 1.5 m away;
- `robot_block`: drive forward (1 to 2 m/s) into a robot coming the other way at the same
  speed: head on, they stall (a robot merely standing in the way is shoved aside at about half
  the speed, which is not being stuck);
- `pushed`: stand still while another robot drives into the subject's side at 1.5 to 2.5 m/s
  and keeps pushing;
- `free_driving`: the negatives: hard steps of the command every 0.5 to 1 s (up to 2.5 m/s in
  any direction and 3 rad/s) in the open field; the wheels slip on every step.

Ground truth per frame: the subject touches a wall or the other robot (within 2 cm) and its
odometry disagrees with its true velocity by more than 0.5 m/s (or 1.5 rad/s). A truth event is
a run of such frames of at least 0.5 s (gaps under 0.2 s bridged); shorter runs are reported but
not counted (the detector by design needs 0.5 s). Event recall: truth events with a detection
between their start and 0.3 s after their end; detection delay: from the start of the truth
event to the first detection. Event precision: detection runs that overlap a truth run (of any
length, widened by 0.3 s). Per-time precision and recall over all frames, and recall over the
truth frames later than 1 s after the start of their event (the 0.5 s the rule waits plus the
excluded acceleration at the impact). `without_acceleration_exclusion` scores the same runs
with the detector's exclusion of acceleration intervals switched off.
"""

from __future__ import annotations

import argparse
import math
import time
from typing import Any

import numpy as np

from robot_agent.world_model.egomotion import EgomotionEstimator
from robot_agent.world_model.stuck import StuckDetector, StuckParams
from shared.geometry import FIELD, ROBOT
from shared.kinematics import KINEMATICS
from sim.physics import Physics, RobotCommand

DT = 1.0 / 30.0
SCENARIOS = ("wall", "robot_block", "pushed", "free_driving")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--trials", type=int, default=10, help="runs of each scenario")
    parser.add_argument("--duration", type=float, default=4.0, help="simulated seconds per run")
    parser.add_argument("--json", action="store_true", help="print only the JSON")


def _cmd(ph: Physics, i: int, vx: float, vy: float, om: float) -> None:
    ph.set_command(i, RobotCommand(wheels=KINEMATICS.inverse(vx, vy, om)))


def _script(kind: str, rng: np.random.Generator, ph: Physics):
    """Place the robots; return a function frame -> None that sets the commands, and the
    subject's commanded velocity as a function of the frame."""
    wall_y = FIELD.half_width + FIELD.border - ROBOT.radius
    if kind == "wall":
        d, v = rng.uniform(0.5, 1.5), rng.uniform(1.0, 2.5)
        ph.place_robot(0, rng.uniform(-5.0, 5.0), wall_y - d, math.pi / 2)
        ph.place_robot(1, 0.0, -3.0, 0.0)
        ph.enabled[1] = False
        return lambda f: (v, 0.0, 0.0) if f >= 9 else (0.0, 0.0, 0.0), None
    if kind == "robot_block":
        d, v = rng.uniform(0.6, 1.2), rng.uniform(1.0, 2.0)
        x0, y0, phi = rng.uniform(-4.0, 4.0), rng.uniform(-3.0, 3.0), rng.uniform(-math.pi, math.pi)
        ph.place_robot(0, x0, y0, phi)
        gap = 2.0 * ROBOT.radius + d
        lat = rng.uniform(-0.1, 0.1)
        c, s = math.cos(phi), math.sin(phi)
        ph.place_robot(1, x0 + gap * c - lat * s, y0 + gap * s + lat * c, phi + math.pi)
        go = lambda f: (v, 0.0, 0.0) if f >= 9 else (0.0, 0.0, 0.0)  # noqa: E731
        return go, go
    if kind == "pushed":
        d, v = rng.uniform(0.5, 1.0), rng.uniform(1.5, 2.5)
        x0, y0, phi = rng.uniform(-4.0, 4.0), rng.uniform(-3.0, 3.0), rng.uniform(-math.pi, math.pi)
        ph.place_robot(0, x0, y0, phi)
        side = phi + float(rng.choice([-1.0, 1.0])) * math.pi / 2
        gap = 2.0 * ROBOT.radius + d
        ph.place_robot(1, x0 + gap * math.cos(side), y0 + gap * math.sin(side), side + math.pi)
        return lambda f: (0.0, 0.0, 0.0), lambda f: (v, 0.0, 0.0) if f >= 9 else (0.0, 0.0, 0.0)
    # free driving: hard steps of the command, steered back towards the centre when far out
    ph.place_robot(0, rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-math.pi, math.pi))
    ph.place_robot(1, 0.0, -5.5, 0.0)
    ph.enabled[1] = False
    steps: dict[int, tuple[float, float, float]] = {}
    state = {"cmd": (0.0, 0.0, 0.0), "next": 0}

    def subject(f: int) -> tuple[float, float, float]:
        if f >= state["next"]:
            x, y, phi = ph.pose[0].tolist()
            sp = rng.uniform(0.5, 2.5)
            a = rng.uniform(-math.pi, math.pi) if math.hypot(x, y) < 3.0 else math.atan2(-y, -x) + rng.uniform(-0.7, 0.7)
            rel = a - phi
            state["cmd"] = (sp * math.cos(rel), sp * math.sin(rel), rng.uniform(-3.0, 3.0) if rng.random() < 0.5 else 0.0)
            state["next"] = f + int(rng.uniform(0.5, 1.0) / DT)
            steps[f] = state["cmd"]
        return state["cmd"]

    return subject, None


def _contact(ph: Physics, other_enabled: bool) -> bool:
    x, y, _ = ph.pose[0].tolist()
    r = ROBOT.radius
    if abs(y) > FIELD.half_width + FIELD.border - r - 0.02 or abs(x) > FIELD.half_length + FIELD.border - r - 0.02:
        return True
    if other_enabled:
        ox, oy, _ = ph.pose[1].tolist()
        return math.hypot(x - ox, y - oy) < 2.0 * r + 0.02
    return False


def _runs(mask: np.ndarray, bridge: int = 0) -> list[tuple[int, int]]:
    """[start, end) index runs of True, gaps of at most `bridge` frames bridged."""
    runs: list[list[int]] = []
    for i in np.nonzero(mask)[0].tolist():
        if runs and i - runs[-1][1] <= bridge:
            runs[-1][1] = i + 1
        else:
            runs.append([i, i + 1])
    return [(a, b) for a, b in runs]


def _trial(kind: str, seed: int, duration: float, params: StuckParams = StuckParams()) -> dict[str, Any]:
    rng = np.random.default_rng(seed)
    ph = Physics(2, rng=np.random.default_rng(seed + 1))
    subject, other = _script(kind, rng, ph)
    ego, det = EgomotionEstimator(), StuckDetector(params)
    truth, detected = [], []
    for f in range(int(duration / DT)):
        cmd = subject(f)
        _cmd(ph, 0, *cmd)
        if other is not None:
            _cmd(ph, 1, *other(f))
        ph.step()
        t = ph.time
        ox, oy, oom = KINEMATICS.forward(ph.mean_wheel_speed[0])
        tx, ty, tom = ph.robot_velocity(0)
        x, y, phi = ph.pose[0].tolist()
        ego.add(t, x + 0.02 * rng.standard_normal(), y + 0.02 * rng.standard_normal(), phi + 0.01 * rng.standard_normal())
        e = ego.estimate()
        stuck = False
        if e is not None:
            stuck = det.update(t, ox, oy, oom, e.vx, e.vy, e.omega, commanded=cmd)
        detected.append(stuck)
        disagree = math.hypot(ox - tx, oy - ty) > 0.5 or abs(oom - tom) > 1.5
        truth.append(disagree and _contact(ph, bool(ph.enabled[1])))
    return {"truth": np.array(truth), "detected": np.array(detected)}


def _score(results: list[dict[str, Any]]) -> dict[str, Any]:
    min_len, bridge, slack = int(round(0.5 / DT)), int(round(0.2 / DT)), int(round(0.3 / DT))
    tp = fp = fn = 0
    late_truth = late_hit = 0
    n_truth = n_detected_events = n_det_runs = n_det_true = n_short = 0
    delays: list[float] = []
    for r in results:
        tr, de = r["truth"], r["detected"]
        tp += int((tr & de).sum())
        fp += int((~tr & de).sum())
        fn += int((tr & ~de).sum())
        truth_runs = _runs(tr, bridge)
        long_runs = [(a, b) for a, b in truth_runs if b - a >= min_len]
        n_short += len(truth_runs) - len(long_runs)
        for a, b in long_runs:
            n_truth += 1
            late = np.arange(a, b) >= a + int(round(1.0 / DT))
            late_truth += int(late.sum())
            late_hit += int((de[a:b] & late).sum())
            hit = np.nonzero(de[a : min(b + slack, len(de))])[0]
            if len(hit):
                n_detected_events += 1
                delays.append(float(hit[0]) * DT)
        widened = np.zeros(len(tr), dtype=bool)
        for a, b in truth_runs:
            widened[max(a - slack, 0) : b + slack] = True
        for a, b in _runs(de):
            n_det_runs += 1
            n_det_true += bool(widened[a:b].any())
    out: dict[str, Any] = {
        "truth_events": n_truth,
        "short_truth_runs_ignored": n_short,
        "detected_events": n_detected_events,
        "event_recall": round(n_detected_events / n_truth, 3) if n_truth else None,
        "detections": n_det_runs,
        "event_precision": round(n_det_true / n_det_runs, 3) if n_det_runs else None,
        "false_detections": n_det_runs - n_det_true,
        "time_precision": round(tp / (tp + fp), 3) if tp + fp else None,
        "time_recall": round(tp / (tp + fn), 3) if tp + fn else None,
        "time_recall_after_1_s": round(late_hit / late_truth, 3) if late_truth else None,
        "false_positive_s": round(fp * DT, 2),
    }
    if delays:
        d = np.array(delays)
        out["delay_s"] = {"mean": round(float(d.mean()), 3), "median": round(float(np.median(d)), 3), "max": round(float(d.max()), 3)}
    return out


def run_stuck_bench(args: argparse.Namespace) -> dict[str, Any]:
    """All scenarios; see the module docstring."""
    t0 = time.monotonic()

    def seed(k: int, i: int) -> int:
        return args.seed * 100003 + 1000 * k + 2 * i

    per = {kind: [_trial(kind, seed(k, i), args.duration) for i in range(args.trials)] for k, kind in enumerate(SCENARIOS)}
    everything = [r for rs in per.values() for r in rs]
    # the same runs with the acceleration intervals not excluded: what the exclusion is for
    off = StuckParams(accel_threshold=math.inf, alpha_threshold=math.inf)
    ablation = [_trial(kind, seed(k, i), args.duration, off) for k, kind in enumerate(SCENARIOS) for i in range(args.trials)]
    return {
        "seed": args.seed,
        "trials_per_scenario": args.trials,
        "duration_s": args.duration,
        "overall": _score(everything),
        "scenarios": {kind: _score(rs) for kind, rs in per.items()},
        "without_acceleration_exclusion": _score(ablation),
        "wall_s": round(time.monotonic() - t0, 2),
    }


if __name__ == "__main__":
    import json

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_arguments(ap)
    a = ap.parse_args()
    print(json.dumps(run_stuck_bench(a), indent=None if a.json else 1))
