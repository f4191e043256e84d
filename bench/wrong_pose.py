"""The two ways a robot's pose goes wrong in games without its world model noticing, replayed
offline for both world models ("tribots", the paper's, and "simple"), with the detections camera
and vision and the coloured goals (part of `tribots bench localization`):

1. ``centre_turn``: a robot stands near the centre circle (within 2.5 m of the centre spot, up
   to three robots around it) and its world model starts from the true pose turned 0.6-1.6 rad
   about the centre spot. The circle maps onto itself under such a turn, so the white points fit
   the wrong pose nearly as well: only the few halfway-line points and the goals disagree.
   Measured: the share of trials in which the belief is within 0.2 m after 5 s, and the time by
   which it got there (p95 of the found ones).
2. ``wheel_spin``: the robot stands pushing against a robot in front of it for 3 s; its wheels
   spin and the encoders report 0.5-2 m/s and a turn of up to 1 rad/s that do not happen (the
   simulator's physics does this when traction saturates). Measured: the share of trials in
   which the belief stayed within 0.5 m throughout and ended within 0.2 m 1.5 s after, and the
   worst error's median and p95.

Every trial is seeded by (seed, trial); both models see the same frames.
"""

from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np

from robot_agent.drivers.camera_model import DetectionCamera
from robot_agent.interfaces import Odometry, TeamInfo, WorldModel
from robot_agent.vision.detections import DetectionVision
from robot_agent.world_model.simple import SimpleWorldModel
from robot_agent.world_model.tribots import TribotsWorldModel
from shared.geometry import BALL
from shared.simlink import CameraTruth

DT = 1.0 / 30.0
LATENCY = 0.05  # s, the camera's
FOUND_M = 0.2

MODELS: dict[str, Callable[[], WorldModel]] = {
    "tribots": lambda: TribotsWorldModel(latency=LATENCY),
    "simple": lambda: SimpleWorldModel(latency=LATENCY),
}


def _odometry(t: float, v: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> Odometry:
    return Odometry(t, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), *v)


def _p(values: list[float], q: float) -> float | None:
    return round(float(np.percentile(values, q)), 3) if values else None


def centre_turn(model: str, seed: int, trial: int) -> float | None:
    """Seconds until the belief is within FOUND_M of the truth for good (None: not within 5 s)."""
    rng = np.random.default_rng((seed, trial, 1))
    x, y, phi = (float(v) for v in (rng.uniform(-2.5, 2.5), rng.uniform(-2.5, 2.5), rng.uniform(-math.pi, math.pi)))
    a = float(rng.uniform(0.6, 1.6) * rng.choice([-1.0, 1.0]))
    robots = tuple((x + rng.uniform(-1.5, 1.5), y + rng.uniform(-1.5, 1.5), 0.0) for _ in range(int(rng.integers(0, 4))))
    cam, vis, wm = DetectionCamera(np.random.default_rng((seed, trial, 2))), DetectionVision(), MODELS[model]()
    wm.note_own_goal("blue")
    wm.reset_pose(math.cos(a) * x - math.sin(a) * y, math.sin(a) * x + math.cos(a) * y, phi + a)
    found: float | None = None
    for i in range(150):
        t = (i + 1) * DT
        obs = vis.process(cam.capture(CameraTruth(t - LATENCY, (x, y, phi), (30.0, 0.0, BALL.radius), robots, own_goal_blue=True)))
        wm.update(_odometry(t), obs, TeamInfo())
        b = wm.belief(t)
        ok = math.hypot(b.x - x, b.y - y) < FOUND_M and not b.lost
        found = (found if found is not None else t) if ok else None
    return found


def wheel_spin(model: str, seed: int, trial: int) -> float:
    """The worst position error (m) over the push and the 1.5 s after it; inf if it does not end
    within FOUND_M."""
    rng = np.random.default_rng((seed, trial, 3))
    x, y, phi = (float(v) for v in (rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-math.pi, math.pi)))
    speed, heading, om = float(rng.uniform(0.5, 2.0)), float(rng.uniform(-math.pi, math.pi)), float(rng.uniform(-1.0, 1.0))
    ahead = (x + 0.5 * math.cos(heading), y + 0.5 * math.sin(heading))
    robots = tuple((ahead[0] + rng.uniform(-1, 1), ahead[1] + rng.uniform(-1, 1), 0.0) for _ in range(int(rng.integers(1, 4))))
    cam, vis, wm = DetectionCamera(np.random.default_rng((seed, trial, 4))), DetectionVision(), MODELS[model]()
    wm.note_own_goal("blue")
    wm.reset_pose(x, y, phi)
    spin = (speed * math.cos(heading), speed * math.sin(heading), om)
    worst = 0.0
    for i in range(150):
        t = (i + 1) * DT
        obs = vis.process(cam.capture(CameraTruth(t - LATENCY, (x, y, phi), (30.0, 0.0, BALL.radius), robots, own_goal_blue=True)))
        wm.update(_odometry(t, spin if 15 <= i < 105 else (0.0, 0.0, 0.0)), obs, TeamInfo())
        b = wm.belief(t)
        worst = max(worst, math.hypot(b.x - x, b.y - y))
    return worst if math.hypot(b.x - x, b.y - y) < FOUND_M else math.inf


def run_wrong_pose(seed: int, trials: int) -> dict[str, Any]:
    out: dict[str, Any] = {"trials": trials}
    for model in MODELS:
        times = [centre_turn(model, seed, k) for k in range(trials)]
        found = [t for t in times if t is not None]
        worst = [wheel_spin(model, seed, k) for k in range(trials)]
        kept = [w for w in worst if w < 0.5]
        finite = [w for w in worst if math.isfinite(w)]
        out[model] = {
            "centre_turn_found_share": round(len(found) / trials, 3) if trials else None,
            "centre_turn_found_s_p95": _p(found, 95),
            "wheel_spin_kept_share": round(len(kept) / trials, 3) if trials else None,
            "wheel_spin_worst_m_p50": _p(finite, 50),
            "wheel_spin_worst_m_p95": _p(finite, 95),
            "wheel_spin_not_recovered": len(worst) - len(finite),
        }
    return out
