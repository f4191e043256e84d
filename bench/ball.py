"""`tribots bench ball`: the ball estimators of paper 4.2.2 on simulated kicks (JSON).

Both parts run the simulator physics (`sim.physics.Physics`) in-process at 30 Hz and observe
its ball with noise; everything is seeded.

1. Kicks and deflections (ground plane, `BallEstimator`). A kicker robot holds the ball in its
   mouth, then kicks it flat (1.5 to 4 m/s) towards a standing robot placed in its way with a
   random lateral offset, off which the ball is deflected (its dribbler is off). A third robot,
   the observer (a ghost: it does not collide), 1 to 2 m to the side of the middle of the path,
   sees the ball: polar noise
   with the camera model's sigma_r = 0.01 + 0.008 d^2 and 0.01 rad of bearing, 5 % of the frames
   without a sighting, 1 % of the sightings false (up to 1 m off). Events are the physics'
   `kick` and the deflector's `touch`. Per event: the velocity error in its first 0.3 s, and the
   settling time, the time after the event from which the error stays below
   `--settle-threshold` (0.3 m/s) until the next event (or 1.5 s); an event that never settles
   counts with the whole interval and is counted in `unsettled`. Also reported: the mean error
   outside those first 0.3 s, and the consistency check's restarts and forgotten outliers per
   trial (restarts beyond the two true events are false alarms, mostly from noise).
   Variants: with the consistency check, without it, and with it plus ridge regression.
2. Chip kicks seen by a goalkeeper (3D, `Ball3DEstimator` by ECM vs `BinocularBallEstimator`).
   A field player 3 to 5 m in front of the goal chips the ball (4 to 6.5 m/s, 50 degrees)
   towards the goalkeeper (a ghost at x = -8.4, facing the field). Its omnidirectional camera
   (focal point 0.72 m high) sees the ball up to 6 m and up to 20 degrees above its horizon
   (assumed mirror limit); its perspective camera (0.55 m high, 15 cm ahead) sees +-25 degrees
   sideways and from 10 degrees below to 15 degrees above the horizon, up to 6 m, with 80 %
   detection. When both see the ball the sighting is binocular (the centre with an isotropic
   error of 0.02 + 0.01 d^2), when one does it is monocular (the ray, 0.01 rad of angular noise
   for the omni camera, 0.005 rad for the perspective one). The estimators are reset at the kick
   (an oracle segmentation: bounces are out of the model's scope) and compared during the first
   flight only (until the ball bounces or touches anything; the frame of the bounce is left
   out), from the third frame after the kick,
   on the frames where both give an estimate; `coverage` is the share of evaluated frames with
   an estimate at all.
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from robot_agent.world_model.ball import (
    Ball3DEstimator,
    BallEstimator,
    BallParams,
    BinocularBallEstimator,
    range_sigma,
)
from robot_agent.interfaces import BallObservation, ObstacleObservation, Odometry, TeamInfo, VisualObservation
from robot_agent.world_model.simple import SimpleWorldModel, SimpleWorldModelParams
from shared.geometry import BALL, ROBOT
from sim.physics import Physics, RobotCommand

DT = 1.0 / 30.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--kick-trials", type=int, default=40, help="kick-and-deflection runs (part 1)")
    parser.add_argument("--chip-trials", type=int, default=40, help="chip kicks at the goalkeeper (part 2)")
    parser.add_argument("--settle-threshold", type=float, default=0.3, help="m/s of velocity error for 'settled'")
    parser.add_argument("--json", action="store_true", help="print only the JSON")


def _hold_ball(ph: Physics, i: int) -> None:
    x, y, phi = ph.pose[i].tolist()
    md = ROBOT.mouth_distance
    ph.place_ball(x + md * math.cos(phi), y + md * math.sin(phi))


# ----------------------------------------------------------------------------------------------
# part 1: kicks and deflections in the ground plane


def _kick_trial(rng: np.random.Generator, seed: int) -> dict[str, Any]:
    """One simulated kick and deflection: truth per frame, noisy sightings, event times."""
    ph = Physics(3, rng=np.random.default_rng(seed))
    kx, ky = rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)
    heading = rng.uniform(-math.pi, math.pi)
    ph.place_robot(1, kx, ky, heading)
    c, s = math.cos(heading), math.sin(heading)
    dist = rng.uniform(1.5, 2.2)
    lat = rng.uniform(-0.3, 0.3)
    ph.place_robot(2, kx + dist * c - lat * s, ky + dist * s + lat * c, rng.uniform(-math.pi, math.pi))
    # the observer 1 to 2 m to the side of the middle of the kick's path
    side = float(rng.choice([-1.0, 1.0])) * rng.uniform(1.0, 2.0)
    mid = 0.5 * dist
    ox, oy = kx + mid * c - side * s, ky + mid * s + side * c
    ph.place_robot(0, ox, oy, 0.0)
    ph.enabled[0] = False  # the observer is a ghost
    robots = [(kx, ky), tuple(ph.pose[2][:2].tolist())]
    ph.set_command(2, RobotCommand(dribbler=False))  # the deflector does not catch the ball
    _hold_ball(ph, 1)
    kick_frame = 15
    frames = kick_frame + int(2.5 / DT)
    speed = rng.uniform(1.5, 4.0)
    truth, sightings, events = [], [], []
    for f in range(frames):
        if f == kick_frame:
            ph.set_command(1, RobotCommand(kick="flat", kick_speed=speed))
        elif f == kick_frame + 1:
            ph.set_command(1, RobotCommand())
        for e in ph.step():
            if e.kind == "kick" or (e.kind == "touch" and e.robot == 2):
                events.append(e.time)
        t = ph.time
        bx, by = float(ph.ball_pos[0]), float(ph.ball_pos[1])
        truth.append((t, bx, by, float(ph.ball_vel[0]), float(ph.ball_vel[1])))
        if rng.random() < 0.05:
            sightings.append(None)
            continue
        d = math.hypot(bx - ox, by - oy)
        b = math.atan2(by - oy, bx - ox)
        dm = d + (0.01 + 0.008 * d * d) * rng.standard_normal()
        bm = b + 0.01 * rng.standard_normal()
        mx, my = ox + dm * math.cos(bm), oy + dm * math.sin(bm)
        if rng.random() < 0.01:
            a = rng.uniform(-math.pi, math.pi)
            r = rng.uniform(0.3, 1.0)
            mx, my = mx + r * math.cos(a), my + r * math.sin(a)
        sightings.append((mx, my, range_sigma(max(dm, 0.1))))
    return {"truth": truth, "sightings": sightings, "events": events, "observer": (ox, oy), "robots": robots}


_NO_CONTACT_NOISE = SimpleWorldModelParams(ball_contact_accel_noise=SimpleWorldModelParams().ball_accel_noise)


class _WorldModelBall:
    """The simple world model's ball filter (`SimpleWorldModel`, the games' world model) behind
    the estimator interface of `_evaluate_kicks`, through its public interface: the observer at
    its place, each sighting (and the kicker and the deflector, which it sees as obstacles) a
    camera frame with no line points, its belief's ball the estimate."""

    def __init__(self, trial: dict[str, Any], params: SimpleWorldModelParams) -> None:
        self.model = SimpleWorldModel(params=params)
        self.ox, self.oy = trial["observer"]
        self.model.reset_pose(self.ox, self.oy, 0.0)
        self.obstacles = tuple(ObstacleObservation(rx - self.ox, ry - self.oy, 2.0 * ROBOT.radius) for rx, ry in trial["robots"])

    def add(self, t: float, x: float, y: float, _sigma: float) -> None:
        obs = VisualObservation(t, (BallObservation(x - self.ox, y - self.oy),), np.zeros((0, 2)), self.obstacles)
        self.model.update(Odometry(t, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0, 0.0, 0.0), obs, TeamInfo())

    def estimate(self, t: float) -> tuple[float, float, float, float] | None:
        b = self.model.belief(t).ball
        return None if b.source == "none" else (b.x, b.y, b.vx, b.vy)

    @property
    def restarts(self) -> int:
        return self.model.ball_restarts

    @property
    def outliers(self) -> int:
        return self.model.ball_held_back


def _evaluate_kicks(trials: list[dict[str, Any]], estimator: Callable[[dict[str, Any]], Any], threshold: float) -> dict[str, Any]:
    """The estimator `estimator(trial)` (add, estimate, restarts, outliers) on every trial."""
    settle, early, late, restarts, outliers = [], [], [], [], []
    unsettled = n_events = 0
    for tr in trials:
        est = estimator(tr)
        errs = []
        for (t, _, _, vx, vy), sg in zip(tr["truth"], tr["sightings"]):
            if sg is not None:
                est.add(t, *sg)
            e = est.estimate(t)
            errs.append(math.hypot(e[2] - vx, e[3] - vy) if e is not None else math.nan)
        times = np.array([a[0] for a in tr["truth"]])
        err = np.array(errs)
        restarts.append(est.restarts)
        outliers.append(est.outliers)
        ev = tr["events"]
        # "otherwise": after the first event, except the first 0.3 s after each event
        late_mask = times > ev[0] if ev else np.zeros(len(times), dtype=bool)
        for k, te in enumerate(ev):
            end = min(ev[k + 1] if k + 1 < len(ev) else times[-1] + DT, te + 1.5)
            seg = (times > te) & (times < end)
            late_mask &= ~((times > te) & (times < te + 0.3))
            if not seg.any():
                continue
            n_events += 1
            st, se = times[seg], err[seg]
            early.append(float(np.nanmean(se[st < te + 0.3])) if (st < te + 0.3).any() else math.nan)
            bad = np.nonzero(~(se < threshold))[0]
            if len(bad) == 0:
                settle.append(float(st[0] - te))
            elif bad[-1] + 1 < len(st):
                settle.append(float(st[bad[-1] + 1] - te))
            else:
                settle.append(float(end - te))
                unsettled += 1
        late.extend(err[late_mask].tolist())
    sa = np.array(settle)
    return {
        "events": n_events,
        "settling_time_s": {
            "mean": round(float(sa.mean()), 3),
            "median": round(float(np.median(sa)), 3),
            "p90": round(float(np.percentile(sa, 90)), 3),
        },
        "unsettled": unsettled,
        "velocity_error_first_0_3_s": round(float(np.nanmean(early)), 3),
        "velocity_error_otherwise": round(float(np.nanmean(late)), 3),
        "restarts_per_trial": round(float(np.mean(restarts)), 2),
        "outliers_forgotten_per_trial": round(float(np.mean(outliers)), 2),
    }


def _kick_part(args: argparse.Namespace, rng: np.random.Generator) -> dict[str, Any]:
    trials = [_kick_trial(rng, args.seed * 1000 + k) for k in range(args.kick_trials)]
    n_ev = [len(t["events"]) for t in trials]
    return {
        "trials": args.kick_trials,
        "events_per_trial": round(float(np.mean(n_ev)), 2),
        "with_check": _evaluate_kicks(trials, lambda tr: BallEstimator(BallParams()), args.settle_threshold),
        "without_check": _evaluate_kicks(trials, lambda tr: BallEstimator(BallParams(consistency_check=False)), args.settle_threshold),
        "with_check_and_ridge_0_0005": _evaluate_kicks(trials, lambda tr: BallEstimator(BallParams(ridge=0.0005)), args.settle_threshold),
        # the games' filter, with and without the contact noise (a ball's velocity changes at once at a robot)
        "simple_world_model": _evaluate_kicks(trials, lambda tr: _WorldModelBall(tr, SimpleWorldModelParams()), args.settle_threshold),
        "simple_world_model_no_contact_noise": _evaluate_kicks(trials, lambda tr: _WorldModelBall(tr, _NO_CONTACT_NOISE), args.settle_threshold),
    }


# ----------------------------------------------------------------------------------------------
# part 2: chip kicks seen by a goalkeeper


_OMNI_RANGE, _OMNI_MAX_ELEV = 6.0, math.radians(20.0)
_PERSP_HALF, _PERSP_LOW, _PERSP_HIGH, _PERSP_RANGE = math.radians(25.0), math.radians(-10.0), math.radians(15.0), 6.0
_PERSP_DETECTION = 0.8


def _chip_trial(rng: np.random.Generator, seed: int) -> dict[str, Any]:
    ph = Physics(2, rng=np.random.default_rng(seed))
    gx, gy = -8.4, rng.uniform(-0.5, 0.5)
    ph.place_robot(0, gx, gy, 0.0)
    ph.enabled[0] = False  # the goalkeeper only watches
    kx, ky = gx + rng.uniform(3.0, 5.0), rng.uniform(-1.5, 1.5)
    heading = math.atan2(gy - ky, gx - kx) + rng.normal(0.0, math.radians(5.0))
    ph.place_robot(1, kx, ky, heading)
    _hold_ball(ph, 1)
    omni = np.array([gx, gy, ROBOT.camera_height])
    persp = np.array([gx + 0.15, gy, 0.55])
    ph.set_command(1, RobotCommand(kick="chip", kick_speed=rng.uniform(4.0, 6.5)))
    kicked, t_kick = False, 0.0
    frames = []
    for _ in range(int(2.0 / DT)):
        evs = ph.step()
        if not kicked:
            k = [e for e in evs if e.kind == "kick"]
            if not k:
                continue
            kicked, t_kick = True, k[0].time
            ph.set_command(1, RobotCommand())
        p = ph.ball_pos + np.array([0.0, 0.0, BALL.radius])
        v = ph.ball_vel.copy()
        # gravity only lowers vz: a rise is the first bounce (or a contact): the flight is over
        if any(e.kind != "kick" for e in evs) or ph.ball_pos[2] <= 0.0 or (frames and v[2] > frames[-1][2][2] + 1e-9):
            break
        sees = []
        for cam, kind in ((omni, "omni"), (persp, "persp")):
            d = p - cam
            dist = float(np.linalg.norm(d))
            elev = math.asin(d[2] / dist)
            if kind == "omni":
                ok = dist < _OMNI_RANGE and elev < _OMNI_MAX_ELEV
            else:
                az = math.atan2(d[1], d[0])
                ok = dist < _PERSP_RANGE and abs(az) < _PERSP_HALF and _PERSP_LOW < elev < _PERSP_HIGH and rng.random() < _PERSP_DETECTION
            if ok:
                sees.append((cam, kind, dist))
        obs: tuple[Any, ...] | None = None
        if len(sees) == 2:
            dist = sees[1][2]
            s = 0.02 + 0.01 * dist * dist
            obs = ("bino", *(p + s * rng.standard_normal(3)), s)
        elif len(sees) == 1:
            cam, kind, dist = sees[0]
            sa = 0.01 if kind == "omni" else 0.005
            u = (p - cam) / dist + sa * rng.standard_normal(3)
            obs = ("mono", *cam, *u, sa)
        frames.append((ph.time, p.copy(), v, obs))
    return {"t_kick": t_kick, "frames": frames}


def _chip_part(args: argparse.Namespace, rng: np.random.Generator) -> dict[str, Any]:
    trials = [_chip_trial(rng, args.seed * 1000 + 500 + k) for k in range(args.chip_trials)]
    err = {"ecm": [], "bino": []}
    verr = {"ecm": [], "bino": []}
    covered = {"ecm": 0, "bino": 0}
    n_eval = n_mono = n_bino = n_none = 0
    iters, cpu = [], 0.0
    n_est = 0
    for tr in trials:
        ecm, bino = Ball3DEstimator(), BinocularBallEstimator()
        for k, (t, p, v, obs) in enumerate(tr["frames"]):
            if obs is None:
                n_none += 1
            elif obs[0] == "bino":
                n_bino += 1
                ecm.add_bino(t, *obs[1:])
                bino.add_bino(t, *obs[1:])
            else:
                n_mono += 1
                ecm.add_mono(t, *obs[1:])
                bino.add_mono(t, *obs[1:])
            if k < 2:
                continue
            n_eval += 1
            t0 = time.process_time()
            e1 = ecm.estimate(t)
            cpu += time.process_time() - t0
            n_est += 1
            iters.append(ecm.iterations)
            e2 = bino.estimate(t)
            covered["ecm"] += e1 is not None
            covered["bino"] += e2 is not None
            if e1 is not None and e2 is not None:
                for name, e in (("ecm", e1), ("bino", e2)):
                    err[name].append(float(np.linalg.norm(np.array(e[:3]) - p)))
                    verr[name].append(float(np.linalg.norm(np.array(e[3:]) - v)))

    def stats(a: list[float]) -> dict[str, float]:
        x = np.array(a)
        if len(x) == 0:
            return {}
        return {"mean": round(float(x.mean()), 3), "median": round(float(np.median(x)), 3), "p90": round(float(np.percentile(x, 90)), 3)}

    total = max(n_mono + n_bino + n_none, 1)
    return {
        "trials": args.chip_trials,
        "frames_in_flight": total,
        "share_binocular": round(n_bino / total, 3),
        "share_monocular": round(n_mono / total, 3),
        "share_unseen": round(n_none / total, 3),
        "evaluated_frames": n_eval,
        "compared_frames": len(err["ecm"]),
        "position_error_m": {"ecm_mixed": stats(err["ecm"]), "binocular_only": stats(err["bino"])},
        "velocity_error_m_s": {"ecm_mixed": stats(verr["ecm"]), "binocular_only": stats(verr["bino"])},
        "coverage": {k: round(v / max(n_eval, 1), 3) for k, v in covered.items()},
        "ecm_iterations_mean": round(float(np.mean(iters)), 1) if iters else 0.0,
        "ecm_cpu_ms_per_estimate": round(cpu / max(n_est, 1) * 1e3, 3),
    }


def run_ball_bench(args: argparse.Namespace) -> dict[str, Any]:
    """Both parts; see the module docstring."""
    rng = np.random.default_rng(args.seed)
    t0 = time.monotonic()
    out = {
        "seed": args.seed,
        "settle_threshold_m_s": args.settle_threshold,
        "kicks": _kick_part(args, rng),
        "chip_kicks_3d": _chip_part(args, rng),
    }
    out["wall_s"] = round(time.monotonic() - t0, 2)
    return out


if __name__ == "__main__":
    import json

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_arguments(ap)
    a = ap.parse_args()
    print(json.dumps(run_ball_bench(a), indent=None if a.json else 1))
