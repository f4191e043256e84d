"""`tribots bench drills`: the skills that decide games, trained on the training ground - a few
robots, one situation, many seeded trials - instead of in whole games, whose goals are too few
to tell a skill's change from chance (a tournament of 10 games resolves about a goal a game).

Every robot runs the whole robot pipeline of a lock-step game in-process: the detections camera
and vision, the simple world model and a behaviour component (by name, as in a game), its
commands acting one actuator latency (2 steps) later and its camera seeing the field one camera
latency (50 ms) ago, in its team frame. Blue, the team under test, attacks +x; yellow is the
opponent, mirrored into its own team frame. The referee state is "running". There is no coach:
a robot knows its role, its team-mates only as the obstacles it sees. Blue gets the team's ball
as a coach relays it from team-mates who watch the play (`TEAM_BALL_HZ`, `TEAM_BALL_AGE_S` old,
`TEAM_BALL_NOISE_M`): a keeper sees a ball only up to 6 m itself.

Drills (each trial seeded by (seed, drill, trial); the behaviours compared see the same trials):

- ``keeper_shot``: blue's goalkeeper against a hard shot (5-8.5 m/s) from 3-9 m out, within 60
  degrees of the goal's axis, aimed inside the posts; an opponent stands behind the ball. The
  keeper has 1.5 s to take its place against the ball at rest. Saved: no goal within 4 s.
- ``keeper_roll``: the same against a slow ball (1.5-4 m/s, fast enough to get there) rolled
  into the goal mouth from the wing near the goal line (2-5 m to the side, up to 2.5 m out).
- ``finish``: blue's attacker 0.6-1.5 m from a ball at rest 3-10 m from the opponent goal,
  against yellow's goalkeeper and 0-2 yellow defenders (`--opponent`, default simple_play)
  between the ball and the goal. Scored: a goal by blue within 10 s.
- ``defend``: the other way round - yellow's attacker (`--opponent`) against blue's goalkeeper
  and 1-2 blue defenders (the behaviour under test). Held: no goal by yellow within 10 s.

For each behaviour (`--behaviors`, default tribots and simple_play): the share of trials saved
(scored), with the time to the goal for `finish`.
"""

from __future__ import annotations

import argparse
import math
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robot_agent import components
from robot_agent.drivers.camera_model import DetectionCamera
from robot_agent.interfaces import DriveCommand, GameContext, Odometry, TeamInfo
from robot_agent.referee_state import RefereeState
from robot_agent.vision.detections import DetectionVision
from robot_agent.world_model.simple import SimpleWorldModel
from shared.geometry import BALL, FIELD
from robot_agent.drivers.sim_driver import MAX_WHEEL_SPEED
from shared.kinematics import KINEMATICS
from shared.simlink import CameraTruth
from sim.physics import Physics, RobotCommand

DT = 1.0 / 30.0
CAMERA_STEPS = 2  # camera latency 50 ms, as the simulator rounds it
ACTUATOR_STEPS = 2  # 67 ms
PREDICTION_S = 0.1  # the robot loop's belief prediction
_HL, _HW = FIELD.half_length, FIELD.half_width
TEAM_BALL_HZ = 6.0  # the coach's exchange rate
TEAM_BALL_AGE_S = 0.15  # s: a team-mate's sighting, through the coach
TEAM_BALL_NOISE_M = 0.05  # m per coordinate (velocity: 0.1 m/s)
DRILLS = ("keeper_shot", "keeper_roll", "finish", "defend")
TRACE: list | None = None  # set to a list: the next trials append their frames to it (debugging)


@dataclass
class Player:
    """One robot's pipeline: camera, vision, world model, behaviour (None: stands still)."""

    index: int
    team: str
    number: int
    role: str
    behavior: Any
    camera: DetectionCamera
    vision: DetectionVision
    model: SimpleWorldModel
    context: GameContext
    commands: deque = field(default_factory=deque)

    @property
    def sign(self) -> float:  # field frame -> team frame
        return 1.0 if self.team == "blue" else -1.0


class Ground:
    """The training ground: physics, the players, the frames and latencies of a game."""

    def __init__(self, seed: tuple[int, ...]) -> None:
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.players: list[Player] = []
        self._poses: list[tuple[float, float, float]] = []  # each player's start (field frame)
        self.physics: Physics | None = None
        self.history: deque = deque(maxlen=CAMERA_STEPS + 1)
        self.t = 0.0
        self.trace: list | None = TRACE
        self.team_ball: TeamInfo = TeamInfo()
        self._team_rng = np.random.default_rng((*seed, 77))
        self._team_every = max(1, round(1.0 / (TEAM_BALL_HZ * DT)))
        self._steps = 0

    def add(self, team: str, number: int, role: str, behavior: str | None, pose: tuple[float, float, float]) -> Player:
        i = len(self.players)
        ctx = GameContext(team=team, number=number, role=role, referee=RefereeState())
        ctx.referee.on_command("START", "both", 0.0)
        beh = components.create("behavior", behavior, team=team, number=number) if behavior else None
        p = Player(i, team, number, role, beh, DetectionCamera(np.random.default_rng((*self.seed, i, 1))), DetectionVision(),
                   SimpleWorldModel(latency=CAMERA_STEPS * DT), ctx)
        p.model.note_own_goal("blue" if team == "blue" else "yellow")
        x, y, phi = pose
        s = p.sign
        p.model.reset_pose(s * x, s * y, phi if s > 0 else phi + math.pi)
        self.players.append(p)
        self._poses.append(pose)
        return p

    def build(self) -> Physics:
        self.physics = Physics(len(self.players), rng=np.random.default_rng((*self.seed, 99)))
        for p, (x, y, phi) in zip(self.players, self._poses):
            self.physics.place_robot(p.index, x, y, phi)
        self.physics.place_ball(0.0, 0.0)
        return self.physics

    def _snapshot(self) -> tuple:
        ph = self.physics
        return (self.t, ph.pose.copy(), ph.ball_pos.copy())

    def step(self) -> list:
        """Decide every player on the current frame, apply the due commands, advance the physics."""
        ph = self.physics
        self.history.append(self._snapshot())
        cam_t, poses, ball = self.history[0]
        if self._steps % self._team_every == 0:  # blue's team ball, as the coach relays it
            n = self._team_rng.normal(size=4)
            bv = ph.ball_vel
            self.team_ball = TeamInfo(received_time=self.t, ball=(float(ball[0]) + TEAM_BALL_NOISE_M * n[0], float(ball[1]) + TEAM_BALL_NOISE_M * n[1],
                                                                float(bv[0]) + 0.1 * n[2], float(bv[1]) + 0.1 * n[3]),
                                      ball_age=TEAM_BALL_AGE_S)
        self._steps += 1
        for p in self.players:
            if p.behavior is None:
                continue
            s = p.sign
            own = poses[p.index]
            others = tuple(_team_pose(q, s) for j, q in enumerate(poses) if j != p.index)
            truth = CameraTruth(cam_t, _team_pose(own, s), (s * float(ball[0]), s * float(ball[1]), float(ball[2]) + BALL.radius), others,
                                own_goal_blue=p.team == "blue")
            obs = p.vision.process(p.camera.capture(truth))
            vx, vy, om = KINEMATICS.forward(ph.mean_wheel_speed[p.index])
            team = self.team_ball if p.team == "blue" else TeamInfo()
            p.model.update(Odometry(self.t, tuple(ph.mean_wheel_speed[p.index]), tuple(ph.current[p.index]), vx, vy, om), obs, team)
            belief = p.model.belief(self.t + PREDICTION_S)
            p.context.referee.update(self.t, belief.ball)
            cmd: DriveCommand = p.behavior.decide(belief, p.context)
            p.context.outbox.clear()
            p.model.note_command(cmd, self.t)
            lvx, lvy, lom = KINEMATICS.limit(cmd.vx, cmd.vy, cmd.omega, MAX_WHEEL_SPEED)
            p.commands.append(RobotCommand(wheels=tuple(KINEMATICS.inverse(lvx, lvy, lom)), kick=cmd.kick,
                                           kick_speed=min(max(cmd.kick_speed, 0.0), 7.0), dribbler=cmd.dribbler))
            if len(p.commands) > ACTUATOR_STEPS:
                ph.set_command(p.index, p.commands.popleft())
        events = ph.step(DT)
        self.t += DT
        if self.trace is not None:
            self.trace.append((round(self.t, 3), ph.ball_pos[:2].tolist(), ph.pose.tolist()))
        return events

    def replay(self) -> dict[str, Any]:
        """The trace (`trace` set to a list before the trial) in the form of a goal's replay
        (`tribots.replay.draw_goal`)."""
        tr = self.trace or []
        return {"t": [f[0] for f in tr], "ball": [f[1] for f in tr],
                "robots": {f"{p.team}.{p.number}": [f[2][p.index] for f in tr] for p in self.players}}


def _team_pose(q: Any, sign: float) -> tuple[float, float, float]:
    """A field-frame pose in the team frame of `sign` (+1 blue, -1 yellow)."""
    x, y, phi = float(q[0]), float(q[1]), float(q[2])
    return (x, y, phi) if sign > 0 else (-x, -y, math.remainder(phi + math.pi, 2 * math.pi))


def _play_out(g: Ground, seconds: float) -> tuple[float, float | None]:
    """Step until a goal or the ball out, at most `seconds`: (time taken, x sign of the goal
    the ball went into; None: no goal)."""
    for i in range(int(seconds / DT)):
        events = g.step()
        side = _goal_side(events)
        if side is not None or any(e.kind == "out" for e in events):
            return (i + 1) * DT, side
    return seconds, None


def _goal_side(events: list) -> float | None:
    for e in events:
        if e.kind == "goal":
            return 1.0 if e.x > 0.0 else -1.0
    return None


def keeper_trial(behavior: str, seed: int, trial: int, kind: str) -> bool:
    """One shot at blue's keeper; True: saved."""
    rng = np.random.default_rng((seed, DRILLS.index(kind), trial))
    if kind == "keeper_shot":
        d, a = rng.uniform(3.0, 9.0), rng.uniform(-math.radians(60), math.radians(60))
        ox, oy = -_HL + d * math.cos(a), d * math.sin(a)
        aim, speed = rng.uniform(-0.85, 0.85), rng.uniform(5.0, 8.5)
    else:
        ox, oy = -_HL + rng.uniform(0.3, 2.5), rng.choice([-1.0, 1.0]) * rng.uniform(2.0, 5.0)
        aim = rng.uniform(-0.85, 0.85)
        way = math.hypot(-_HL - ox, aim - oy)
        speed = rng.uniform(max(1.5, math.sqrt(2 * 0.4 * way) + 0.3), 4.0)
    g = Ground((seed, DRILLS.index(kind), trial))
    g.add("blue", 1, "goalkeeper", behavior, (-_HL + 0.6, 0.0, 0.0))
    ux, uy = -_HL - ox, aim - oy
    n = math.hypot(ux, uy)
    ux, uy = ux / n, uy / n
    g.add("yellow", 2, "attacker", None, (ox - 0.45 * ux, oy - 0.45 * uy, math.atan2(uy, ux)))
    ph = g.build()
    ph.place_ball(ox, oy)
    for _ in range(int(1.5 / DT)):
        g.step()
        ph.place_ball(ox, oy)  # held at rest until the shot
    ph.place_ball(ox, oy, vx=speed * ux, vy=speed * uy)
    return _play_out(g, 4.0)[1] is None


def finish_trial(behavior: str, opponent: str, seed: int, trial: int) -> float | None:
    """One attack of blue's attacker; the seconds to the goal, None: no goal in 10 s."""
    rng = np.random.default_rng((seed, 2, trial))
    d, a = rng.uniform(3.0, 10.0), rng.uniform(-math.radians(70), math.radians(70))
    bx, by = _HL - d * math.cos(a), d * math.sin(a)
    by = float(np.clip(by, -_HW + 0.5, _HW - 0.5))
    g = Ground((seed, 2, trial))
    r, ang = rng.uniform(0.6, 1.5), rng.uniform(-math.pi, math.pi)
    g.add("blue", 2, "attacker", behavior, (bx + r * math.cos(ang), by + r * math.sin(ang), float(rng.uniform(-math.pi, math.pi))))
    g.add("yellow", 1, "goalkeeper", opponent, (_HL - 0.6, 0.0, math.pi))
    for k in range(int(rng.integers(0, 3))):
        u = rng.uniform(0.3, 0.8)
        x, y = bx + u * (_HL - bx) + rng.uniform(-0.8, 0.8), by * (1 - u) + rng.uniform(-1.0, 1.0)
        g.add("yellow", 3 + k, "defender_left" if k == 0 else "defender_right", opponent, (min(x, _HL - 1.0), y, math.pi))
    g.build().place_ball(bx, by)
    t, side = _play_out(g, 10.0)
    return t if side is not None and side > 0 else None


def defend_trial(behavior: str, opponent: str, seed: int, trial: int) -> bool:
    """One attack of yellow's attacker on blue's goal; True: no goal in 10 s."""
    rng = np.random.default_rng((seed, 3, trial))
    d, a = rng.uniform(3.0, 10.0), rng.uniform(-math.radians(70), math.radians(70))
    bx, by = -_HL + d * math.cos(a), float(np.clip(d * math.sin(a), -_HW + 0.5, _HW - 0.5))
    g = Ground((seed, 3, trial))
    g.add("blue", 1, "goalkeeper", behavior, (-_HL + 0.6, 0.0, 0.0))
    for k in range(1 + int(rng.integers(0, 2))):
        u = rng.uniform(0.3, 0.8)
        x, y = bx + u * (-_HL - bx) + rng.uniform(-0.8, 0.8), by * (1 - u) + rng.uniform(-1.0, 1.0)
        g.add("blue", 4 + k, "defender_left" if k == 0 else "defender_right", behavior, (max(x, -_HL + 1.0), y, 0.0))
    r, ang = rng.uniform(0.6, 1.5), rng.uniform(-math.pi, math.pi)
    g.add("yellow", 2, "attacker", opponent, (bx + r * math.cos(ang), by + r * math.sin(ang), float(rng.uniform(-math.pi, math.pi))))
    g.build().place_ball(bx, by)
    side = _play_out(g, 10.0)[1]
    return side is None or side > 0


def run(behaviors: list[str], opponent: str, trials: int, seed: int, drills: tuple[str, ...] = DRILLS) -> dict[str, Any]:
    out: dict[str, Any] = {"trials": trials, "seed": seed, "opponent": opponent, "behaviors": {}}
    for b in behaviors:
        res: dict[str, Any] = {}
        for kind in drills:
            t0 = time.perf_counter()
            if kind == "finish":
                times = [finish_trial(b, opponent, seed, k) for k in range(trials)]
                ok = [x for x in times if x is not None]
                res[kind] = {"scored": round(len(ok) / trials, 3), "seconds_median": round(float(np.median(ok)), 2) if ok else None}
            elif kind == "defend":
                res[kind] = {"held": round(sum(defend_trial(b, opponent, seed, k) for k in range(trials)) / trials, 3)}
            else:
                saved = [keeper_trial(b, seed, k, kind) for k in range(trials)]
                res[kind] = {"saved": round(sum(saved) / trials, 3)}
            res[kind]["wall_s"] = round(time.perf_counter() - t0, 1)
        out["behaviors"][b] = res
    return out


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--trials", type=int, default=100, help="trials per drill (default 100)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--behaviors", nargs="+", default=["tribots", "simple_play"], help="behaviour components under test (blue)")
    p.add_argument("--opponent", default="simple_play", help="the behaviour of yellow's keeper and defenders in `finish`, its attacker in `defend`")
    p.add_argument("--drills", nargs="+", choices=DRILLS, default=list(DRILLS))


def run_drills_bench(a: argparse.Namespace) -> dict[str, Any]:
    return run(a.behaviors, a.opponent, a.trials, a.seed, tuple(a.drills))
