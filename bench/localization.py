"""`tribots bench localization`: the paper's self-localization (4.2.1) against a particle filter.

One robot drives a scripted path at up to 3 m/s (turning all the while) through a full game's
clutter: the simulator's physics in-process (`sim.physics.Physics`) with 9 other robots moving
about and the ball somewhere. Its odometry is the forward kinematics of the measured wheel speeds
(`Physics.mean_wheel_speed`), which drifts because the wheels slip. Each 1/30 s frame the
detections camera model (`DetectionCamera`) and its vision (`DetectionVision`) give the white
points, which both localizers get, identically. Camera latency is not modelled: the points are
taken at the frame's time, right after the odometry of that frame (the localizers' contract:
the caller handles the latency).

Measured for `LineLocalizer` (error minimisation + Kalman filter) and `ParticleFilterLocalizer`
side by side, all seeded:

1. tracking for `--duration` s, both started at the true pose: process time of one `correct`
   (p50, p99), position error (mean, p95), heading error (mean); dead reckoning alone for scale;
2. `--kidnaps` times the robot is carried to a random pose (the localizers are not told), after
   `--settle` s of normal driving, and watched for `--kidnap-window` s (always the whole window,
   so that the world does not depend on the localizers): the share re-found within 1 s of simulated time (position
   error < 0.3 m and heading error < 10 degrees, holding for 5 frames), the 95th percentile of
   the time to re-find (null if more than 5 % were not re-found within `--kidnap-window` s), and
   both again modulo the field's point symmetry (the twin pose (-x, -y, phi + pi) counts as
   found). White points alone cannot tell the twins apart and a kidnapped robot's prior says
   nothing, so the strict figures are expected near one half of the modulo-symmetry ones.

3. ``wrong_pose`` (`bench.wrong_pose`, `--wrong-pose-trials` each, 0: skipped): the two ways a
   pose went wrong in games unnoticed, for both whole world models: started turned about the
   centre spot, and wheels spinning against another robot.

Goals (the brief): update_ms_p50 <= 1, error_m_mean <= 0.08, relocalization_success >= 0.95.
"""

from __future__ import annotations

import argparse
import math
import time
from typing import Any, Protocol

import numpy as np

from robot_agent.drivers.camera_model import DetectionCamera
from robot_agent.vision.detections import DetectionVision
from robot_agent.world_model.localization import LineLocalizer, twin, wrap
from robot_agent.world_model.particle_filter import ParticleFilterLocalizer, ParticleFilterParams
from shared.geometry import BALL, FIELD
from shared.kinematics import KINEMATICS
from shared.simlink import CameraTruth
from bench.wrong_pose import run_wrong_pose
from sim.physics import Physics, RobotCommand

DT = 1.0 / 30.0
POS_TOL = 0.3  # m, relocalization success
HEAD_TOL = math.radians(10.0)
FOUND_WITHIN = 1.0  # s
CONFIRM_FRAMES = 5
MAX_SPEED = 3.0
MAX_ACCEL = 3.5  # m/s^2 of the commanded velocity; the wheels slip near the traction limit
MAX_WHEEL = 85.0  # rad/s, a little under the motors' no-load speed
WAYPOINTS = [(7.0, -4.0), (7.0, 4.0), (-7.0, 4.0), (-7.0, -4.0), (0.0, 0.0), (6.0, 1.5), (-6.5, -1.0),
             (-2.0, 4.5), (3.0, -4.5), (8.0, 0.0), (-8.0, 3.0)]


class Localizer(Protocol):
    def reset(self, x: float, y: float, phi: float) -> None: ...
    def predict(self, t: float, vx: float, vy: float, omega: float) -> None: ...
    def correct(self, t: float, points: np.ndarray) -> None: ...
    @property
    def pose(self) -> tuple[float, float, float]: ...
    @property
    def lost(self) -> bool: ...


DEFAULTS = {"seed": 0, "duration": 60.0, "kidnaps": 20, "settle": 1.5, "kidnap_window": 2.0, "pf_particles": ParticleFilterParams().particles,
            "no_goals": False, "wrong_pose_trials": 20}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of `tribots bench localization` (`--seed` only if the caller has none yet)."""
    if "--seed" not in parser._option_string_actions:  # noqa: SLF001 - argparse has no public query
        parser.add_argument("--seed", type=int, default=DEFAULTS["seed"], help="seed of everything random")
    parser.add_argument("--duration", type=float, default=DEFAULTS["duration"], help="seconds of simulated tracking")
    parser.add_argument("--kidnaps", type=int, default=DEFAULTS["kidnaps"], help="number of kidnappings")
    parser.add_argument("--settle", type=float, default=DEFAULTS["settle"], help="s of driving before each kidnapping")
    parser.add_argument("--kidnap-window", type=float, default=DEFAULTS["kidnap_window"], help="s watched after each kidnapping")
    parser.add_argument("--pf-particles", type=int, default=DEFAULTS["pf_particles"], help="particle count of the particle filter")
    parser.add_argument("--wrong-pose-trials", type=int, default=DEFAULTS["wrong_pose_trials"],
                        help="trials of each wrong-pose scenario per world model (0: none)")
    parser.add_argument("--no-goals", action="store_true", help="white points only: do not tell the minimiser where the coloured goals are seen")


class _World:
    """Physics with the driven robot 0, 9 clutter robots and the ball; the scripted drive."""

    def __init__(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)
        self.ph = Physics(10, rng=np.random.default_rng(seed + 1))
        self.cam = DetectionCamera(np.random.default_rng(seed + 2))
        self.vis = DetectionVision()
        self.ph.place_robot(0, -7.0, -3.0, 0.3)
        self.targets: list[tuple[float, float]] = []
        for i in range(1, 10):
            x, y = self._free_spot()
            self.ph.place_robot(i, x, y, float(self.rng.uniform(-math.pi, math.pi)))
            self.targets.append(self._free_spot())
        self.ph.place_ball(float(self.rng.uniform(-4, 4)), float(self.rng.uniform(-3, 3)), vx=0.8, vy=-0.5)
        self.wp = 0
        self.cmd = np.zeros(3)  # commanded global velocity of robot 0 (vx, vy, omega)

    def _free_spot(self, clearance: float = 0.8) -> tuple[float, float]:
        for _ in range(200):
            x, y = float(self.rng.uniform(-8.0, 8.0)), float(self.rng.uniform(-5.0, 5.0))
            if all(math.hypot(x - px, y - py) > clearance for px, py in self.ph.pose[:, :2].tolist()):
                return x, y
        return x, y

    def kidnap(self) -> None:
        x, y = self._free_spot(1.0)
        self.ph.place_robot(0, x, y, float(self.rng.uniform(-math.pi, math.pi)))
        self.cmd[:] = 0.0

    def _drive(self, i: int, wx: float, wy: float, om: float) -> None:
        phi = float(self.ph.pose[i, 2])
        c, s = math.cos(phi), math.sin(phi)
        v = KINEMATICS.limit(c * wx + s * wy, -s * wx + c * wy, om, MAX_WHEEL)
        self.ph.set_command(i, RobotCommand(wheels=KINEMATICS.inverse(*v)))

    def step(self) -> np.ndarray:
        """One frame: commands, physics; returns the white points of the frame's camera image."""
        ph, t = self.ph, self.ph.time
        # the driven robot: to the next waypoint, braking in time, turning all the while
        x, y = ph.pose[0, :2].tolist()
        tx, ty = WAYPOINTS[self.wp % len(WAYPOINTS)]
        d = math.hypot(tx - x, ty - y)
        if d < 0.4:
            self.wp += 1
        sp = min(MAX_SPEED, math.sqrt(2.0 * 2.5 * max(d - 0.2, 0.0)))
        want = np.array([sp * (tx - x) / max(d, 1e-6), sp * (ty - y) / max(d, 1e-6), 1.8 * math.sin(0.35 * t)])
        dv = want[:2] - self.cmd[:2]
        n = float(np.hypot(*dv))
        if n > MAX_ACCEL * DT:
            dv *= MAX_ACCEL * DT / n
        self.cmd[:2] += dv
        self.cmd[2] = want[2]
        self._drive(0, *self.cmd.tolist())
        # clutter: the others stroll to random targets at up to 1.2 m/s
        for i in range(1, 10):
            cx, cy = ph.pose[i, :2].tolist()
            gx, gy = self.targets[i - 1]
            dd = math.hypot(gx - cx, gy - cy)
            if dd < 0.3:
                self.targets[i - 1] = self._free_spot(0.0)
                continue
            v = min(1.2, dd)
            self._drive(i, v * (gx - cx) / dd, v * (gy - cy) / dd, 0.5 * math.sin(0.2 * t + i))
        ph.step(DT)
        bx, by, bz = ph.ball_pos.tolist()
        if abs(bx) > 8.5 or abs(by) > 5.5:
            ph.place_ball(float(self.rng.uniform(-4, 4)), float(self.rng.uniform(-3, 3)), vx=float(self.rng.uniform(-1, 1)), vy=float(self.rng.uniform(-1, 1)))
        pose = tuple(ph.pose[0].tolist())
        others = tuple(tuple(r) for r in ph.pose[1:].tolist())
        truth = CameraTruth(ph.time, pose, (bx, by, bz + BALL.radius), others, own_goal_blue=True)  # team frame = global (blue, 1st half)
        obs = self.vis.process(self.cam.capture(truth))
        self.goals = [(g.colour == "blue", g.bearing) for g in obs.goals]  # (is the own goal, bearing)
        return obs.line_points

    def odometry(self) -> tuple[float, float, float]:
        return KINEMATICS.forward(self.ph.mean_wheel_speed[0])


def _errors(est: tuple[float, float, float], true: tuple[float, float, float]) -> tuple[float, float, float, float]:
    """(position error, heading error, the same modulo the field's symmetry)."""
    e = math.hypot(est[0] - true[0], est[1] - true[1])
    h = abs(wrap(est[2] - true[2]))
    tw = twin(*est)
    e2 = math.hypot(tw[0] - true[0], tw[1] - true[1])
    h2 = abs(wrap(tw[2] - true[2]))
    return e, h, (e if e + h < e2 + h2 else e2), (h if e + h < e2 + h2 else h2)


def _found_time(ok: list[bool]) -> float:
    """Seconds from the kidnapping until the pose was within tolerance for CONFIRM_FRAMES frames
    (the run may end earlier: then the frames seen count), inf if never."""
    n = len(ok)
    for k in range(n):
        if all(ok[k : min(n, k + CONFIRM_FRAMES)]):
            return (k + 1) * DT
    return math.inf


def _p(a: list[float] | np.ndarray, q: float) -> float | None:
    if len(a) == 0:
        return None
    v = float(np.percentile(np.asarray(a, dtype=float), q, method="higher"))  # no interpolation with inf
    return round(v, 4) if math.isfinite(v) else None


def _dense_timing(seed: int, particles: int, frames: int) -> dict[str, Any]:
    """Process time of one `correct` on frames of 100-200 white points (a camera with 160 scan
    rays), at random poses on the field, started 5 cm / 1 degree off, with clutter robots."""
    from robot_agent.drivers.camera_model import CameraModelParams

    rng = np.random.default_rng(seed + 10)
    cam = DetectionCamera(np.random.default_rng(seed + 11), CameraModelParams(line_rays=160))
    vis = DetectionVision()
    locs = {"line": LineLocalizer(rng=np.random.default_rng(seed + 12)),
            "particle": ParticleFilterLocalizer({"particles": particles}, rng=np.random.default_rng(seed + 13))}
    ms: dict[str, list[float]] = {k: [] for k in locs}
    npts: list[int] = []
    for i in range(frames):
        true = (float(rng.uniform(-8, 8)), float(rng.uniform(-5, 5)), float(rng.uniform(-math.pi, math.pi)))
        others = tuple((float(rng.uniform(-8, 8)), float(rng.uniform(-5, 5)), 0.0) for _ in range(9))
        others = tuple(o for o in others if math.hypot(o[0] - true[0], o[1] - true[1]) > 0.6)
        pts = vis.process(cam.capture(CameraTruth(i * DT, true, (0.0, 0.0, BALL.radius), others))).line_points
        npts.append(len(pts))
        for name, loc in locs.items():
            loc.reset(true[0] + 0.05, true[1] - 0.03, true[2] + 0.017)
            loc.predict(i * DT, 0.0, 0.0, 0.0)
            c0 = time.process_time_ns()
            loc.correct(i * DT, pts)
            ms[name].append((time.process_time_ns() - c0) * 1e-6)
    out: dict[str, Any] = {"frames": frames, "points_p50": _p(npts, 50), "points_p5": _p(npts, 5), "points_p95": _p(npts, 95)}
    for name in locs:
        out[f"{name}_update_ms_p50"] = _p(ms[name], 50)
        out[f"{name}_update_ms_p99"] = _p(ms[name], 99)
    return out


def run_localization_bench(args: argparse.Namespace | None = None) -> dict[str, Any]:
    """Run the benchmark (see the module docstring); returns the JSON-able report."""
    opt = {k: getattr(args, k, v) if args is not None else v for k, v in DEFAULTS.items()}
    seed, duration, kidnaps = int(opt["seed"]), float(opt["duration"]), int(opt["kidnaps"])
    settle, window = float(opt["settle"]), float(opt["kidnap_window"])
    use_goals = not bool(opt["no_goals"])
    wrong_trials = int(opt["wrong_pose_trials"])
    world = _World(seed)
    ll = LineLocalizer(rng=np.random.default_rng(seed + 3))
    pf = ParticleFilterLocalizer({"particles": int(opt["pf_particles"])}, rng=np.random.default_rng(seed + 4))
    locs: dict[str, Localizer] = {"line": ll, "particle": pf}
    x0, y0, phi0 = world.ph.pose[0].tolist()
    for loc in locs.values():
        loc.reset(x0, y0, phi0)
    dr = [x0, y0, phi0]  # dead reckoning alone
    ms: dict[str, list[float]] = {k: [] for k in locs}
    ms_lost: dict[str, list[float]] = {k: [] for k in locs}
    err: dict[str, list[tuple[float, float]]] = {k: [] for k in locs}
    lost_frames = {k: 0 for k in locs}
    dr_err: list[float] = []
    npts: list[int] = []
    speeds: list[float] = []
    wall0 = time.perf_counter()

    def frame(track: bool) -> None:
        pts = world.step()
        t = world.ph.time
        odo = world.odometry()
        if track:
            ph = dr[2] + 0.5 * odo[2] * DT
            dr[0] += (math.cos(ph) * odo[0] - math.sin(ph) * odo[1]) * DT
            dr[1] += (math.sin(ph) * odo[0] + math.cos(ph) * odo[1]) * DT
            dr[2] += odo[2] * DT
        npts.append(len(pts))
        for name, loc in locs.items():
            loc.predict(t, *odo)
            was_lost = loc.lost
            c0 = time.process_time_ns()
            if name == "line" and use_goals:
                loc.correct(t, pts, world.goals)
            else:
                loc.correct(t, pts)
            dt_ms = (time.process_time_ns() - c0) * 1e-6
            (ms_lost if (was_lost or loc.lost) else ms)[name].append(dt_ms)
            if not track:
                continue
            lost_frames[name] += loc.lost
        if track:
            true = tuple(world.ph.pose[0].tolist())
            for name, loc in locs.items():
                e, h, _, _ = _errors(loc.pose, true)  # type: ignore[arg-type]
                err[name].append((e, h))
            dr_err.append(math.hypot(dr[0] - true[0], dr[1] - true[1]))
            speeds.append(math.hypot(*world.ph.vel[0, :2].tolist()))

    # 1. tracking
    for _ in range(int(round(duration / DT))):
        frame(track=True)
    # 2. kidnappings
    found: dict[str, list[float]] = {k: [] for k in locs}
    found_mod: dict[str, list[float]] = {k: [] for k in locs}
    for _ in range(kidnaps):
        for _ in range(int(round(settle / DT))):
            frame(track=False)
        world.kidnap()
        ok: dict[str, list[bool]] = {k: [] for k in locs}
        ok_mod: dict[str, list[bool]] = {k: [] for k in locs}
        for _ in range(int(round(window / DT))):
            frame(track=False)
            true = tuple(world.ph.pose[0].tolist())
            for name, loc in locs.items():
                e, h, em, hm = _errors(loc.pose, true)  # type: ignore[arg-type]
                ok[name].append(e < POS_TOL and h < HEAD_TOL and not loc.lost)
                ok_mod[name].append(em < POS_TOL and hm < HEAD_TOL and not loc.lost)
        for name in locs:
            found[name].append(_found_time(ok[name]))
            found_mod[name].append(_found_time(ok_mod[name]))

    def figures(name: str) -> dict[str, Any]:
        e = np.array(err[name]).reshape(-1, 2)
        f, fm = np.array(found[name]), np.array(found_mod[name])
        out: dict[str, Any] = {
            "update_ms_p50": _p(ms[name], 50),
            "update_ms_p99": _p(ms[name], 99),
            "update_ms_p50_while_lost": _p(ms_lost[name], 50),
            "update_ms_max_while_lost": _p(ms_lost[name], 100),
            "error_m_mean": round(float(e[:, 0].mean()), 4) if len(e) else None,
            "error_m_p95": _p(e[:, 0], 95),
            "error_m_max": _p(e[:, 0], 100),
            "heading_error_deg_mean": round(math.degrees(float(e[:, 1].mean())), 3) if len(e) else None,
            "lost_share_while_tracking": round(lost_frames[name] / max(len(e), 1), 4),
            "relocalization_success": round(float(np.mean(f <= FOUND_WITHIN)), 3) if len(f) else None,
            "relocalization_s_p95": _p(f, 95),
            "relocalization_success_mod_symmetry": round(float(np.mean(fm <= FOUND_WITHIN)), 3) if len(fm) else None,
            "relocalization_s_p95_mod_symmetry": _p(fm, 95),
            "relocalization_s_p50_mod_symmetry": _p(fm, 50),
            "relocalized_within_window_mod_symmetry": round(float(np.mean(np.isfinite(fm))), 3) if len(fm) else None,
        }
        return out

    res = {name: figures(name) for name in locs}
    dense = _dense_timing(seed, int(opt["pf_particles"]), frames=max(20, min(300, int(duration * 5))))

    def goal(key: str, op: str, target: float) -> dict[str, Any]:
        g: dict[str, Any] = {"goal": f"{op} {target}"}
        for name in locs:
            v = res[name][key]
            g[name] = v
            g[f"{name}_met"] = v is not None and (v <= target if op == "<=" else v >= target)
        return g

    return {
        "seed": seed,
        "coloured_goals_used": use_goals,
        "duration_s": duration,
        "kidnaps": kidnaps,
        "kidnap_window_s": window,
        "frames": len(npts),
        "points_per_frame_p50": _p(npts, 50),
        "speed_mps_max": round(max(speeds), 2) if speeds else None,
        "speed_mps_mean": round(float(np.mean(speeds)), 2) if speeds else None,
        "dead_reckoning_error_m_mean": round(float(np.mean(dr_err)), 3) if dr_err else None,
        "dead_reckoning_error_m_end": round(dr_err[-1], 3) if dr_err else None,
        "particles": pf.params.particles,
        "dense_frames": dense,
        "line": res["line"],
        "particle": res["particle"],
        "relocalizations": {"line": ll.relocalizations, "particle": pf.relocalizations},
        "wrong_pose": run_wrong_pose(seed, wrong_trials) if wrong_trials > 0 else None,
        "goals": {
            "update_ms_p50": goal("update_ms_p50", "<=", 1.0),
            "error_m_mean": goal("error_m_mean", "<=", 0.08),
            "relocalization_success": goal("relocalization_success", ">=", 0.95),
            "relocalization_success_mod_symmetry": goal("relocalization_success_mod_symmetry", ">=", 0.95),
        },
        "notes": [
            "camera latency not modelled: points are taken at the frame time, after that frame's odometry",
            "update_ms: process time of one correct() while not lost (the *_while_lost figures: cycles with the global search)",
            "relocalization: position error < 0.3 m and heading error < 10 deg for 5 frames, within 1 s of simulated time",
            "strict vs mod_symmetry: white points cannot tell a pose from its twin (-x, -y, phi + pi); after a kidnapping the prior is void, so the strict figure is a coin toss between the twins",
        ],
        "wall_s": round(time.perf_counter() - wall0, 2),
    }


if __name__ == "__main__":
    import json

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(ap)
    print(json.dumps(run_localization_bench(ap.parse_args()), indent=2))
