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
`TEAM_BALL_NOISE_M`): a keeper sees a ball only up to 6 m itself. A ground with `team_frames`
(the kick-in drill) plays the coach for both teams: each robot gets its team-mates' poses,
roles and ball possession and the ball at the same rate and age, and the messages a behaviour
sends (a pass announced, a set play taken) reach its team-mates the next step.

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
- ``kickin_defence``: yellow's kick-in on a touch line of blue's half (x -8..-0.5), five
  against five with team frames: yellow's attacker 1-2.5 m from the ball takes it, its
  supporter 2.5-6 m from it, its defenders in their half; blue's attacker and supporter 2-6 m
  from the ball, its defenders between ball and goal. The referee's THROWIN, START
  `REFEREE_DELAY_S` after blue keeps its distance (at most `REFEREE_MAX_WAIT_S`), as the
  simulator's referee. Held: no goal by yellow within 12 s of the START. About 8 s of CPU a
  trial (ten robots for up to 22 s).
- ``kickin_attack``: blue's own kick-in anywhere on a touch line (x -8..8), the same five
  against five the other way round (blue's attacker takes it; deep in the own half the team's
  rules give it to a defender). Kept: the first robot after the taker to touch the ball is
  blue's, within `KICKIN_KEEP_S` of the START and before the ball goes out; goals either way
  within `KICKIN_HOLD_S` are counted too.
- ``pressed``: blue's attacker with the ball in its mouth in the middle third, yellow's
  attacker pressing it from 0.9-2 m in front, a supporter, a defender and a keeper each, team
  frames. Kept: the ball is still blue's `PRESSED_S` later (last touched by blue and in play,
  out off yellow, or a blue goal). A ball played out gives the opponents the restart, so a
  clearance out in their half counts as lost, though it is a restart far from the own goal:
  the drill measures keeping the ball, not territory.

- ``kickoff``: blue's own kick-off, five against five with team frames, each robot placed within
  1 m of its start spot (`shared.formation.start_pose`, where a half starts; after a goal
  robots stand anywhere, so half the trials scatter them over their half instead); the
  referee's KICKOFF, START once every robot stands where the rules allow (`REFEREE_DELAY_S`
  after, at most `REFEREE_MAX_WAIT_S`). Kept as `kickin_attack` (`KeptJudge`), goals either way
  within `KICKIN_HOLD_S` of the START. Three of the nineteen goals conceded in two tournaments
  (session 17) came from the own kick-off: a pass back to a defender who let it bounce off,
  and the taker running into the rebound towards its own goal.

- ``corner``: blue's corner kick from either corner spot, otherwise as ``kickin_attack`` (the
  same places relative to the ball, the referee's CORNER): kept, goals either way.

- ``kickin_late``: blue's own kick-in as ``kickin_attack``, but its taker is still on its way
  at the START: it starts 3.5-7 m from the ball, and the referee gives the START once yellow
  keeps its distance, whether blue's taker is in place or not (as the simulator's referee).
  In games about a third of the own set pieces start so (session 20's strategy traces), and
  those were the set pieces that ended without a kick: the taker, arriving from afar, bumped
  the ball away with its body or let it bounce out of the mouth.

- ``loose``: a loose ball rolling (1-2.5 m/s, any way but into the goal by itself) in front of
  the opponent goal (1.5-6.5 m from its line, within 3 m of the axis): blue's attacker 1-3 m from
  it, its supporter behind the play; yellow's keeper, a defender 0.6-2 m from the ball
  contesting it, the other between the ball and the goal, its attacker coming back; team
  frames. Scored: a blue goal within `LOOSE_S`; kept, as `pressed`, whose ball it is at the
  end. In games the ball is in this zone some 50 s a game, loose and rolling most of that time
  (rebounds, clearances, passes cut out; session 21's traces), and the attacker seldom met it
  behind it facing the goal.

- ``cross``: blue's attacker on a ball at rest wide by yellow's goal line (0.3-1.5 m from it,
  2.2-5 m beside the goal's axis), where the goal is too narrow to shoot at and the team plays
  the ball back in front of the goal; its supporter waits for it 2-3.5 m out from the goal line
  on the far side of the goal; yellow's keeper in its goal, a defender 1.5-3 m from the ball on
  the goal side, the other in front of the goal; team frames. Scored: a blue goal within
  `CROSS_S`, kept as `loose`.
- ``counter``: yellow's attacker with the ball in its mouth about the halfway line (x -2..3,
  anywhere across), facing blue's goal within 34 degrees, on a counter-attack: blue's
  attacker 1-3 m and its supporter 2-5 m behind it (up the field, where they lost the ball),
  blue's defenders where they stand while the team attacks (x -5.5..-2.5, 0.5-3 m to their
  side), its keeper in goal; yellow's supporter 2.5-5 m ahead of the ball, its defenders in
  their half, its keeper; team frames. Held: no yellow goal within `COUNTER_S`; won, as
  `pressed`, whose ball it is at the end. In the traced tournament games most goals conceded
  in open play came so (session 25): the simple play's attacker (or a defender) dribbled 4-6 m
  through the own half unchallenged - the defenders' block places keep about half the way to
  the goal from the ball, falling back as it comes - and shot from 6-7 m.
- ``kickoff_defence``: yellow's kick-off, otherwise as ``kickoff`` (the same places, the
  referee's KICKOFF for yellow). Held: no yellow goal within `KICKIN_HOLD_S` of the START; won:
  a blue robot was the first after yellow's taker to touch the ball (`KeptJudge.won`). Two of
  the five goals conceded in a tournament (session 25) came 6.5 s after the simple play's
  kick-off: its taker passed sideways to its supporter, who carried the ball into blue's half
  past a robot that never won it, gave it back, and the taker shot from 7 m.
- ``keeper_wide``: balls at the post or wide of it (crossing the goal line 0.95-1.6 m from the
  goal centre, 3-7 m/s, from 2-7 m out, within 60 degrees of the goal's axis), set up as
  ``keeper_shot``: saved, no goal within 4 s. A keeper that stands still concedes only those that
  go in off the post; one that goes for a ball coming steeply across the mouth where it crosses
  the keeper's line, in front of the goal, deflects some that would have missed into the goal
  (a tournament goal, session 27).
- ``keeper_margin``: shots as ``keeper_shot`` (2-9 m out, 6-8.5 m/s), each with the margin by
  which the shooter's model says it passes the keeper (`skills.kicks.beats_keeper`, from where
  the keeper stands at the kick; negative: the keeper gets into the way first): shots and
  goals per margin band (`MARGIN_BANDS`), to set the margins the strategy shoots with
  (`attack.SHOT_TIME_MARGIN`) against a keeper behaviour (``--behaviors``).

The own set pieces (``kickin_attack``, ``kickin_late``, ``kickoff``, ``corner``) also give
``kicked``: the share of trials in which the set piece was played with a kick by blue before
the ball had moved `SET_PIECE_MOVED_M` from its spot (the distance at which the referee takes
the set piece as taken). A set piece that is not kicked was nudged: the taker (or an opponent)
moved the ball without playing it, the set piece is over, and the taker may not touch the
ball again before another robot has.

For each behaviour (`--behaviors`, default tribots and simple_play): the share of trials saved
(scored, held, kept), with the time to the goal for `finish`.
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
from robot_agent.behavior.skills.kicks import beats_keeper
from robot_agent.drivers.camera_model import DetectionCamera
from robot_agent.interfaces import DriveCommand, GameContext, Odometry, TeamInfo, TeammateInfo
from robot_agent.referee_state import RefereeState
from robot_agent.vision.detections import DetectionVision
from robot_agent.world_model.simple import SimpleWorldModel
from shared.formation import start_pose
from shared.geometry import BALL, FIELD, ROBOT
from robot_agent.drivers.sim_driver import MAX_WHEEL_SPEED
from shared.kinematics import KINEMATICS
from shared.simlink import CameraTruth
from sim.physics import Physics, PhysicsParams, RobotCommand

DT = 1.0 / 30.0
CAMERA_STEPS = 2  # camera latency 50 ms, as the simulator rounds it
ACTUATOR_STEPS = 2  # 67 ms
PREDICTION_S = 0.1  # the robot loop's belief prediction
_HL, _HW = FIELD.half_length, FIELD.half_width
TEAM_BALL_HZ = 6.0  # the coach's exchange rate
TEAM_BALL_AGE_S = 0.15  # s: a team-mate's sighting, through the coach
TEAM_BALL_NOISE_M = 0.05  # m per coordinate (velocity: 0.1 m/s)
DRILLS = ("keeper_shot", "keeper_roll", "finish", "defend", "kickin_defence", "kickin_attack", "pressed", "kickoff", "corner",
          "kickin_late", "loose", "cross", "keeper_margin", "counter", "kickoff_defence", "keeper_wide")
KICKIN_HOLD_S = 12.0  # s after START: a goal in this time came from the kick-in
KICKIN_KEEP_S = 8.0  # s after START: the own kick-in kept if a team-mate gets the ball in this time
PRESSED_S = 5.0  # s: the pressed captain's ball is still the team's this long after (`pressed`)
LOOSE_S = 8.0  # s: a goal from the loose ball in this time (`loose`)
CROSS_S = 6.0  # s: a goal from the cross in this time (`cross`)
COUNTER_S = 10.0  # s: a goal from the counter-attack in this time (`counter`)
ROLLING_DECEL = PhysicsParams().ball_rolling_decel  # m/s^2: the physics' rolling friction (0.4)
KICKIN_DISTANCE = 2.0  # m: the rules' distance to the ball at an opponent set piece (the referee allows 0.2 less)
SET_PIECE_MOVED_M = RefereeState().ball_moved  # m the ball moves before a set piece counts as taken (0.5)
REFEREE_DELAY_S, REFEREE_MAX_WAIT_S = 2.0, 10.0  # the simulator's referee: START this long after all are in place, at most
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

    def __init__(self, seed: tuple[int, ...], team_frames: bool = False) -> None:
        self.seed = seed
        # True: both teams get what a coach relays (the team-mates' poses, roles and ball
        # possession, the ball), and the messages a behaviour sends reach its team-mates next step
        self.team_frames = team_frames
        self._team_infos: dict[str, TeamInfo] = {"blue": TeamInfo(), "yellow": TeamInfo()}
        self._mail: list[tuple[Player, str | int, str]] = []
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
                   SimpleWorldModel(latency=CAMERA_STEPS * DT, number=number), ctx)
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
            self.team_ball = TeamInfo(received_time=self.t, ball=_relayed_ball(ball, bv, 1.0, n), ball_age=TEAM_BALL_AGE_S)
            if self.team_frames:  # both teams' coaches, at the same rate
                self._team_infos = {team: self._team_info(team, poses, ball) for team in ("blue", "yellow")}
        self._steps += 1
        mail, self._mail = self._mail, []
        for p in self.players:
            if self.team_frames:
                got = [(q.number, text) for q, to, text in mail if q.team == p.team and q is not p and to in ("all", p.number)]
                p.context.messages = got
                p.context.orders = [text for _, text in got]
            if p.behavior is None:
                continue
            s = p.sign
            own = poses[p.index]
            others = tuple(_team_pose(q, s) for j, q in enumerate(poses) if j != p.index)
            truth = CameraTruth(cam_t, _team_pose(own, s), (s * float(ball[0]), s * float(ball[1]), float(ball[2]) + BALL.radius), others,
                                own_goal_blue=p.team == "blue")
            obs = p.vision.process(p.camera.capture(truth))
            vx, vy, om = KINEMATICS.forward(ph.mean_wheel_speed[p.index])
            if self.team_frames:
                team = self._team_infos[p.team]
            else:
                team = self.team_ball if p.team == "blue" else TeamInfo()
            p.model.update(Odometry(self.t, tuple(ph.mean_wheel_speed[p.index]), tuple(ph.current[p.index]), vx, vy, om), obs, team)
            belief = p.model.belief(self.t + PREDICTION_S)
            p.context.referee.update(self.t, belief.ball)
            cmd: DriveCommand = p.behavior.decide(belief, p.context)
            if self.team_frames:
                self._mail.extend((p, to, text) for to, text in p.context.outbox)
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

    def _team_info(self, team: str, poses: Any, ball: Any) -> TeamInfo:
        """What a coach relays to `team` (team frame): its robots' poses as they measured them
        `TEAM_BALL_AGE_S` ago, their roles and ball possession, and the ball, with noise."""
        ph = self.physics
        s = 1.0 if team == "blue" else -1.0
        n = self._team_rng.normal(size=4)
        bv = ph.ball_vel
        mates = []
        for q in self.players:
            if q.team != team:
                continue
            x, y, phi = _team_pose(poses[q.index], s)
            v = ph.vel[q.index]
            mates.append(TeammateInfo(q.number, x, y, phi, s * float(v[0]), s * float(v[1]), q.role, bool(ph.ball_in_mouth(q.index)),
                                      TEAM_BALL_AGE_S))
        return TeamInfo(received_time=self.t, teammates=tuple(mates), ball=_relayed_ball(ball, bv, s, n), ball_age=TEAM_BALL_AGE_S)

    def replay(self) -> dict[str, Any]:
        """The trace (`trace` set to a list before the trial) in the form of a goal's replay
        (`tribots.replay.draw_goal`)."""
        tr = self.trace or []
        return {"t": [f[0] for f in tr], "ball": [f[1] for f in tr],
                "robots": {f"{p.team}.{p.number}": [f[2][p.index] for f in tr] for p in self.players}}


def _relayed_ball(ball: Any, vel: Any, sign: float, n: Any) -> tuple[float, float, float, float]:
    """The ball as a coach relays it, in the team frame of `sign`, with the noise `n` (4 normals)."""
    return (sign * float(ball[0]) + TEAM_BALL_NOISE_M * n[0], sign * float(ball[1]) + TEAM_BALL_NOISE_M * n[1],
            sign * float(vel[0]) + 0.1 * n[2], sign * float(vel[1]) + 0.1 * n[3])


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
    return keeper_shot(behavior, seed, trial, kind)[0]


MARGIN_BANDS = ((-math.inf, -0.2), (-0.2, -0.1), (-0.1, 0.0), (0.0, math.inf))  # s (`keeper_margin`)


def keeper_shot(behavior: str, seed: int, trial: int, kind: str) -> tuple[bool, float]:
    """One shot at blue's keeper (`keeper_shot`, `keeper_roll`, `keeper_margin`, `keeper_wide`): (saved, the
    shot's `beats_keeper` margin from where the keeper stands at the kick, as the shooter
    reckons it)."""
    rng = np.random.default_rng((seed, DRILLS.index(kind), trial))
    if kind in ("keeper_shot", "keeper_margin", "keeper_wide"):
        near, far = {"keeper_shot": (3.0, 9.0), "keeper_margin": (2.0, 9.0), "keeper_wide": (2.0, 7.0)}[kind]
        d, a = rng.uniform(near, far), rng.uniform(-math.radians(60), math.radians(60))
        ox, oy = -_HL + d * math.cos(a), d * math.sin(a)
        if kind == "keeper_wide":  # at the post or wide of it
            aim, speed = rng.choice([-1.0, 1.0]) * rng.uniform(0.95, 1.6), rng.uniform(3.0, 7.0)
        else:
            aim, speed = rng.uniform(-0.85, 0.85), rng.uniform(5.0 if kind == "keeper_shot" else 6.0, 8.5)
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
    kx, ky = float(ph.pose[0][0]), float(ph.pose[0][1])
    margin = beats_keeper((-ox, -oy), (_HL, -aim), speed, (-kx, -ky))  # in the shooter's team frame
    ph.place_ball(ox, oy, vx=speed * ux, vy=speed * uy)
    return _play_out(g, 4.0)[1] is None, margin


def margin_bands(shots: list[tuple[bool, float]]) -> dict[str, dict[str, int]]:
    """Shots and goals per `beats_keeper` margin band (`MARGIN_BANDS`; "straight at it": -inf)."""
    names = [f"{lo:g} .. {hi:g} s" for lo, hi in MARGIN_BANDS]
    out = {name: {"shots": 0, "goals": 0} for name in ["straight at it", *names]}
    for saved, m in shots:
        band = out["straight at it"] if m == -math.inf else out[next(n for n, (lo, hi) in zip(names, MARGIN_BANDS) if lo <= m < hi)]
        band["shots"] += 1
        band["goals"] += not saved
    return out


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


def _place_near(rng: Any, cx: float, cy: float, r0: float, r1: float, x_range: tuple[float, float], fallback: tuple[float, float],
                base: float = 0.0, spread: float = math.pi) -> tuple[float, float]:
    """A place r0..r1 m from (cx, cy) in a direction `base` +- `spread`, x within `x_range` and
    on the field across (drawn, up to 50 tries); else `fallback`."""
    for _ in range(50):
        r, a = rng.uniform(r0, r1), base + rng.uniform(-spread, spread)
        x, y = cx + r * math.cos(a), cy + r * math.sin(a)
        if x_range[0] <= x <= x_range[1] and abs(y) < _HW - 0.4:
            return float(x), float(y)
    return fallback


def _kickin_ground(seed: int, drill: int, trial: int, taking: str, behaviors: dict[str, str | None], x_range: tuple[float, float],
                   command: str = "THROWIN", taker_range: tuple[float, float] = (1.0, 2.5)) -> Ground:
    """A kick-in of `taking` on a touch line (ball x in `x_range`), five against five with the
    coach's team frames and messages, up to the START: the taker's attacker 1-2.5 m from the
    ball (`taker_range`), its supporter 2.5-6 m, its defenders in its half; the other team's attacker and
    supporter 2-6 m from the ball, its defenders between the ball and its goal; the keepers in
    their goals. The referee's THROWIN (or `command`: a CORNER from the corner spot, x_range
    (8.75, 8.75)), START once the other team keeps its distance (as the
    simulator's referee: `REFEREE_DELAY_S` after, at most `REFEREE_MAX_WAIT_S`), the ball held
    still till then."""
    rng = np.random.default_rng((seed, drill, trial))
    bx, by = float(rng.uniform(*x_range)), float(rng.choice([-1.0, 1.0])) * (_HW - 0.25)
    inward = -math.copysign(1.0, by)
    other = "blue" if taking == "yellow" else "yellow"
    g = Ground((seed, drill, trial), team_frames=True)

    def near(r0: float, r1: float, x0: float, x1: float) -> tuple[float, float]:
        """A place r0..r1 m from the ball, x in x0..x1, on the field."""
        return _place_near(rng, bx, by, r0, r1, (x0, x1), (float(np.clip(bx, x0, x1)), float(by + inward * r0)))

    def heading() -> float:
        return float(rng.uniform(-math.pi, math.pi))

    def goal_x(team: str) -> float:  # the field x of the team's own goal
        return -_HL if team == "blue" else _HL

    def facing(team: str) -> float:  # towards the opponent goal
        return 0.0 if team == "blue" else math.pi

    b = behaviors[taking]
    g.add(taking, 1, "goalkeeper", b, (math.copysign(_HL - 0.6, goal_x(taking)), 0.0, facing(taking)))
    g.add(taking, 2, "attacker", b, (*near(*taker_range, -_HL + 0.5, _HL - 0.5), heading()))
    g.add(taking, 3, "supporter", b, (*near(2.5, 6.0, -_HL + 1.0, _HL - 1.0), heading()))
    for k, role in ((4, "defender_left"), (5, "defender_right")):
        x = math.copysign(float(rng.uniform(1.0, 5.0)), goal_x(taking))
        g.add(taking, k, role, b, (x, float(rng.uniform(-3.0, 3.0)), facing(taking)))
    b = behaviors[other]
    g.add(other, 1, "goalkeeper", b, (math.copysign(_HL - 0.6, goal_x(other)), 0.0, facing(other)))
    g.add(other, 2, "attacker", b, (*near(2.0, 5.0, -_HL + 1.0, _HL - 1.0), heading()))
    g.add(other, 3, "supporter", b, (*near(2.0, 6.0, -_HL + 1.0, _HL - 1.0), heading()))
    for k, role in ((4, "defender_left"), (5, "defender_right")):
        u = rng.uniform(0.3, 0.7)
        g.add(other, k, role, b, (float(bx + u * (goal_x(other) - bx) + rng.uniform(-1.0, 1.0)), float(by * (1 - u) + rng.uniform(-1.5, 1.5)),
                                  facing(other)))
    ph = g.build()
    ph.place_ball(bx, by)
    for p in g.players:
        p.context.referee.on_command(command, "own" if p.team == taking else "opponent", g.t)
    _start_when_legal(g, (bx, by), lambda p: p.team != other
                      or math.hypot(ph.pose[p.index][0] - bx, ph.pose[p.index][1] - by) >= KICKIN_DISTANCE - 0.2)
    return g


def _start_when_legal(g: Ground, ball: tuple[float, float], legal: Any) -> None:
    """The referee's START once every player stands where `legal(player)` allows, for
    `REFEREE_DELAY_S` (at most `REFEREE_MAX_WAIT_S` in all), the ball held still at `ball` till
    then, as the simulator's referee."""
    ph = g.physics
    legal_since: float | None = None
    while g.t < REFEREE_MAX_WAIT_S:
        g.step()
        ph.place_ball(*ball)
        ok = all(legal(p) for p in g.players)
        legal_since = (legal_since if legal_since is not None else g.t) if ok else None
        if legal_since is not None and g.t - legal_since >= REFEREE_DELAY_S:
            break
    for p in g.players:
        p.context.referee.on_command("START", "both", g.t)


def kickin_trial(behavior: str, opponent: str, seed: int, trial: int) -> bool:
    """Yellow's kick-in in blue's half (`_kickin_ground`); True (held): no goal by yellow
    within `KICKIN_HOLD_S` of the START."""
    g = _kickin_ground(seed, 4, trial, "yellow", {"yellow": opponent, "blue": behavior}, (-_HL + 1.0, -0.5))
    for _ in range(int(KICKIN_HOLD_S / DT)):
        side = _goal_side(g.step())
        if side is not None:
            return side > 0
    return True


@dataclass
class KickinAttack:
    """The course of one own kick-in: kept (the first robot other than the taker - blue's first
    at the ball - to touch it is blue's, within `KICKIN_KEEP_S` of the START and before the
    ball goes out), a goal either way within `KICKIN_HOLD_S` of the START, and kicked
    (`KickedJudge`)."""

    kept: bool
    goal_for: bool
    goal_against: bool
    kicked: bool = False
    won: bool = False  # the other team first at the ball after the taker (`KeptJudge.won`)


class KickedJudge:
    """Whether a set piece was played with a kick: True once a robot of `team` kicks before the
    ball has moved `SET_PIECE_MOVED_M` from `spot`; False once it has moved that far first (a
    nudge: a push by the body, a ball bounced out of the mouth, or an opponent's touch).
    `kicked` stays None while undecided."""

    def __init__(self, teams: list[str], team: str, spot: tuple[float, float]) -> None:
        self.teams, self.team, self.spot = teams, team, spot
        self.kicked: bool | None = None

    def see(self, events: list, ball: tuple[float, float]) -> None:
        """The events of a step and where the ball is after it."""
        if self.kicked is not None:
            return
        if any(e.kind == "kick" and e.robot is not None and self.teams[e.robot] == self.team for e in events):
            self.kicked = True
        elif math.hypot(ball[0] - self.spot[0], ball[1] - self.spot[1]) >= SET_PIECE_MOVED_M:
            self.kicked = False


class KeptJudge:
    """Whether the taking team keeps the ball of its set piece, from the physics' touches:
    the taker is the team's first robot at the ball (it may push or dribble it before it
    kicks); the next other robot to touch it decides - kept if it is a team-mate within
    `keep_s` of the START; an opponent first at the ball, or the ball out first, loses it.
    `kept` stays None while undecided."""

    def __init__(self, teams: list[str], team: str, keep_s: float) -> None:
        self.teams, self.team, self.keep_s = teams, team, keep_s
        self.taker: int | None = None
        self.kept: bool | None = None
        self.won = False  # decided by an opponent of `team` at the ball first

    def see(self, events: list, since_start: float) -> None:
        for e in events:
            if self.kept is not None:
                return
            if e.kind == "out":
                self.kept = False
            elif e.kind in ("kick", "touch") and e.robot is not None:
                ours = self.teams[e.robot] == self.team
                if self.taker is None:
                    if ours:
                        self.taker = e.robot
                    else:
                        self.kept, self.won = False, True
                elif e.robot != self.taker:
                    self.kept = ours and since_start <= self.keep_s
                    self.won = not ours


def _play_own_set_piece(g: Ground, team: str = "blue") -> KickinAttack:
    """`team`'s set piece after the START, played out for `KICKIN_HOLD_S` (or until a goal or
    the ball out): kept by `team` (`KeptJudge`), kicked by `team` (`KickedJudge`), goals either
    way (`goal_for`: blue's)."""
    teams = [p.team for p in g.players]
    judge = KeptJudge(teams, team, KICKIN_KEEP_S)
    ball = g.physics.ball_pos
    kicked = KickedJudge(teams, team, (float(ball[0]), float(ball[1])))
    start = g.t
    for _ in range(int(KICKIN_HOLD_S / DT)):
        events = g.step()
        judge.see(events, g.t - start)
        ball = g.physics.ball_pos
        kicked.see(events, (float(ball[0]), float(ball[1])))
        side = _goal_side(events)
        if side is not None:
            return KickinAttack(bool(judge.kept), side > 0, side < 0, bool(kicked.kicked), judge.won)
        if any(e.kind == "out" for e in events):
            break
    return KickinAttack(bool(judge.kept), False, False, bool(kicked.kicked), judge.won)


def kickin_attack_trial(behavior: str, opponent: str, seed: int, trial: int, corner: bool = False, late: bool = False) -> KickinAttack:
    """Blue's own kick-in anywhere on a touch line (`_kickin_ground`), or its corner kick
    (`corner`), played out for `KICKIN_HOLD_S` after the START (or until a goal or the ball out).
    `late`: the taker starts 3.5-7 m from the ball (``kickin_late``)."""
    if late:
        g = _kickin_ground(seed, DRILLS.index("kickin_late"), trial, "blue", {"blue": behavior, "yellow": opponent}, (-_HL + 1.0, _HL - 1.0),
                           taker_range=(3.5, 7.0))
    elif corner:
        spot = _HL - 0.25
        g = _kickin_ground(seed, DRILLS.index("corner"), trial, "blue", {"blue": behavior, "yellow": opponent}, (spot, spot), "CORNER")
    else:
        g = _kickin_ground(seed, 5, trial, "blue", {"blue": behavior, "yellow": opponent}, (-_HL + 1.0, _HL - 1.0))
    return _play_own_set_piece(g)


class RestartJudge:
    """Whose ball it is, from the physics' events: the team of the robot that touched or kicked
    the ball last; a ball out goes to the other team (the referee's kick-in, goal kick or
    corner); a goal ends it. `ours` at any moment: the ball is `team`'s or it scored."""

    def __init__(self, teams: list[str], team: str, last: str | None = None) -> None:
        self.teams, self.team = teams, team
        self.last = last
        self.out = False
        self.goal: int | None = None  # the side of the goal line (+1: the one blue attacks)

    def see(self, events: list) -> None:
        for e in events:
            if self.over:
                return
            if e.kind in ("kick", "touch") and e.robot is not None:
                self.last = self.teams[e.robot]
            elif e.kind == "goal":
                self.goal = e.side
            elif e.kind == "out":
                self.out = True

    @property
    def over(self) -> bool:
        return self.out or self.goal is not None

    @property
    def ours(self) -> bool:
        if self.goal is not None:
            return (self.goal > 0) == (self.team == "blue")
        return (self.last == self.team) != self.out


@dataclass
class OpenPlay:
    """The course of an open-play trial (`pressed`, `loose`, `cross`): scored (a blue goal),
    conceded, and whose ball it is at the end (`RestartJudge.ours`)."""

    scored: bool
    conceded: bool
    ours: bool


def _play_open(g: Ground, seconds: float, last: str | None = None) -> OpenPlay:
    """Play `g` for `seconds` (or until a goal or the ball out), the ball `last`'s to begin with."""
    judge = RestartJudge([p.team for p in g.players], "blue", last=last)
    for _ in range(int(seconds / DT)):
        judge.see(g.step())
        if judge.over:
            break
    return OpenPlay(judge.goal is not None and judge.goal > 0, judge.goal is not None and judge.goal < 0, judge.ours)


def pressed_trial(behavior: str, opponent: str, seed: int, trial: int) -> bool:
    """Blue's attacker with the ball in its mouth in the middle third (x -4..4), facing up the
    field within 57 degrees, yellow's attacker 0.9-2 m in front of it pressing; a supporter
    each 3-6 m away, a defender each, both keepers; team frames. Kept: the ball is blue's
    `PRESSED_S` later (`RestartJudge`: last touched by blue and in play, or out off yellow, or
    a blue goal)."""
    rng = np.random.default_rng((seed, 6, trial))
    x0, y0 = float(rng.uniform(-4.0, 4.0)), float(rng.uniform(-_HW + 1.0, _HW - 1.0))
    phi = float(rng.uniform(-1.0, 1.0))
    g = Ground((seed, 6, trial), team_frames=True)

    def near(r0: float, r1: float, spread: float, base: float) -> tuple[float, float]:
        return _place_near(rng, x0, y0, r0, r1, (-_HL + 1.0, _HL - 1.0), (x0 + r0, y0), base, spread)

    g.add("blue", 1, "goalkeeper", behavior, (-_HL + 0.6, 0.0, 0.0))
    g.add("blue", 2, "attacker", behavior, (x0, y0, phi))
    g.add("blue", 3, "supporter", behavior, (*near(3.0, 6.0, math.pi, 0.0), 0.0))
    g.add("blue", 4, "defender_left", behavior, (-5.0, float(rng.uniform(-2.0, 2.0)), 0.0))
    g.add("yellow", 1, "goalkeeper", opponent, (_HL - 0.6, 0.0, math.pi))
    ox, oy = near(0.9, 2.0, 1.2, phi)
    g.add("yellow", 2, "attacker", opponent, (ox, oy, math.atan2(y0 - oy, x0 - ox)))
    g.add("yellow", 3, "supporter", opponent, (*near(3.0, 6.0, math.pi, 0.0), math.pi))
    g.add("yellow", 4, "defender_left", opponent, (5.0, float(rng.uniform(-2.0, 2.0)), math.pi))
    ph = g.build()
    ph.place_ball(x0 + ROBOT.mouth_distance * math.cos(phi), y0 + ROBOT.mouth_distance * math.sin(phi))
    return _play_open(g, PRESSED_S, last="blue").ours


def kickoff_trial(behavior: str, opponent: str, seed: int, trial: int, taking: str = "blue") -> KickinAttack:
    """A kick-off (module docs), blue's own (``kickoff``) or yellow's (`taking` "yellow",
    ``kickoff_defence``), played out for `KICKIN_HOLD_S` after the START (or until a goal or the
    ball out): kept by the taking team, goals either way."""
    k = DRILLS.index("kickoff" if taking == "blue" else "kickoff_defence")
    rng = np.random.default_rng((seed, k, trial))
    g = Ground((seed, k, trial), team_frames=True)
    scatter = bool(rng.random() < 0.5)
    roles = {1: "goalkeeper", 2: "attacker", 3: "supporter", 4: "defender_left", 5: "defender_right"}
    for team, b in (("blue", behavior), ("yellow", opponent)):
        s = 1.0 if team == "blue" else -1.0
        for n, role in roles.items():
            x, y, phi = start_pose(n)
            if n > 1:
                if scatter:
                    x, y = float(rng.uniform(-_HL + 1.5, -0.5)), float(rng.uniform(-_HW + 0.5, _HW - 0.5))
                else:
                    x, y = x + float(rng.uniform(-1.0, 1.0)), y + float(rng.uniform(-1.0, 1.0))
                phi = float(rng.uniform(-math.pi, math.pi))
            g.add(team, n, role, b, (s * x, s * y, phi if s > 0 else phi + math.pi))
    ph = g.build()
    ph.place_ball(0.0, 0.0)
    for p in g.players:
        p.context.referee.on_command("KICKOFF", "own" if p.team == taking else "opponent", g.t)

    def legal(p: Player) -> bool:  # the simulator referee's rules of a kick-off
        x, y = float(ph.pose[p.index][0]), float(ph.pose[p.index][1])
        if p.sign * x > 0.3:  # deep in the other half
            return False
        return p.team == taking or math.hypot(x, y) >= FIELD.centre_circle_radius - 0.2

    _start_when_legal(g, (0.0, 0.0), legal)
    return _play_own_set_piece(g, taking)


def _loose_ground(behavior: str, opponent: str, seed: int, trial: int) -> Ground:
    """The `loose` drill's ground: the ball rolling, the players in place (module docs)."""
    k = DRILLS.index("loose")
    rng = np.random.default_rng((seed, k, trial))
    bx, by = float(_HL - rng.uniform(1.5, 6.5)), float(rng.uniform(-3.0, 3.0))
    speed = float(rng.uniform(1.0, 2.5))
    reach = speed * speed / (2.0 * ROLLING_DECEL)
    for _ in range(50):  # not into the goal by itself
        a = float(rng.uniform(-math.pi, math.pi))
        ux, uy = math.cos(a), math.sin(a)
        if ux <= 0.0 or abs(by + uy / ux * (_HL - bx)) > FIELD.goal_width / 2.0 + 0.3 or reach * ux < _HL - bx:
            break
    g = Ground((seed, k, trial), team_frames=True)

    def near(r0: float, r1: float, x0: float, x1: float, base: float = 0.0, spread: float = math.pi) -> tuple[float, float]:
        return _place_near(rng, bx, by, r0, r1, (x0, x1), (float(np.clip(bx - r0, x0, x1)), by), base, spread)

    ax, ay = near(1.0, 3.0, -_HL + 1.0, _HL - 0.4)
    g.add("blue", 1, "goalkeeper", behavior, (-_HL + 0.6, 0.0, 0.0))
    g.add("blue", 2, "attacker", behavior, (ax, ay, math.atan2(by - ay, bx - ax) + float(rng.uniform(-1.0, 1.0))))
    g.add("blue", 3, "supporter", behavior, (*near(3.0, 6.0, -_HL + 1.0, bx - 1.0, math.pi, 1.2), 0.0))
    g.add("blue", 4, "defender_left", behavior, (-4.0, float(rng.uniform(-2.0, 2.0)), 0.0))
    g.add("yellow", 1, "goalkeeper", opponent, (_HL - 0.6, 0.0, math.pi))
    dx, dy = near(0.6, 2.0, -_HL + 1.0, _HL - 0.4)
    g.add("yellow", 4, "defender_left", opponent, (dx, dy, math.atan2(by - dy, bx - dx)))
    u = float(rng.uniform(0.3, 0.7))
    g.add("yellow", 5, "defender_right", opponent, (bx + u * (_HL - 0.8 - bx), by * (1 - u) + float(rng.uniform(-1.0, 1.0)), math.pi))
    g.add("yellow", 2, "attacker", opponent, (*near(2.5, 5.0, -_HL + 1.0, bx, math.pi, 1.0), 0.0))
    g.build().place_ball(bx, by, vx=speed * ux, vy=speed * uy)
    return g


def _cross_ground(behavior: str, opponent: str, seed: int, trial: int) -> Ground:
    """The `cross` drill's ground: the ball at rest wide by yellow's goal line (module docs)."""
    k = DRILLS.index("cross")
    rng = np.random.default_rng((seed, k, trial))
    side = float(rng.choice([-1.0, 1.0]))
    bx, by = float(_HL - rng.uniform(0.3, 1.5)), side * float(rng.uniform(2.2, 5.0))
    g = Ground((seed, k, trial), team_frames=True)
    ax, ay = _place_near(rng, bx, by, 0.8, 1.8, (_HL - 4.0, _HL - 0.4), (bx - 1.0, by), math.pi, 1.0)
    g.add("blue", 1, "goalkeeper", behavior, (-_HL + 0.6, 0.0, 0.0))
    g.add("blue", 2, "attacker", behavior, (ax, ay, math.atan2(by - ay, bx - ax)))
    sx, sy = float(_HL - rng.uniform(2.0, 3.5)), -side * float(rng.uniform(0.5, 2.5))
    g.add("blue", 3, "supporter", behavior, (sx, sy, math.atan2(by - sy, bx - sx)))
    g.add("blue", 4, "defender_left", behavior, (-4.0, float(rng.uniform(-2.0, 2.0)), 0.0))
    g.add("yellow", 1, "goalkeeper", opponent, (_HL - 0.6, 0.0, math.pi))
    dx, dy = _place_near(rng, bx, by, 1.5, 3.0, (_HL - 4.0, _HL - 0.4), (bx - 1.5, by - side * 1.0), math.atan2(-by, 0.0), 0.8)
    g.add("yellow", 4, "defender_left", opponent, (dx, dy, math.atan2(by - dy, bx - dx)))
    g.add("yellow", 5, "defender_right", opponent, (float(_HL - rng.uniform(1.5, 3.5)), float(rng.uniform(-1.5, 1.5)), math.pi))
    g.add("yellow", 2, "attacker", opponent, (float(rng.uniform(0.0, 4.0)), float(rng.uniform(-3.0, 3.0)), 0.0))
    g.build().place_ball(bx, by)
    return g


def loose_trial(behavior: str, opponent: str, seed: int, trial: int) -> OpenPlay:
    """A loose ball rolling in front of yellow's goal, played for `LOOSE_S` (module docs)."""
    return _play_open(_loose_ground(behavior, opponent, seed, trial), LOOSE_S)


def cross_trial(behavior: str, opponent: str, seed: int, trial: int) -> OpenPlay:
    """A ball to be played back from yellow's goal line, played for `CROSS_S` (module docs)."""
    return _play_open(_cross_ground(behavior, opponent, seed, trial), CROSS_S)


def counter_trial(behavior: str, opponent: str, seed: int, trial: int) -> OpenPlay:
    """Yellow's attacker dribbling at blue's goal from about the halfway line (module docs),
    played for `COUNTER_S`; `scored` and `conceded` as `loose`, `ours`: blue won the ball."""
    k = DRILLS.index("counter")
    rng = np.random.default_rng((seed, k, trial))
    x0, y0 = float(rng.uniform(-2.0, 3.0)), float(rng.uniform(-_HW + 1.0, _HW - 1.0))
    phi = math.pi + float(rng.uniform(-0.6, 0.6))
    g = Ground((seed, k, trial), team_frames=True)

    def near(r0: float, r1: float, base: float, spread: float, x_range: tuple[float, float]) -> tuple[float, float]:
        return _place_near(rng, x0, y0, r0, r1, x_range, (float(np.clip(x0 + r0 * math.cos(base), *x_range)), y0), base, spread)

    g.add("blue", 1, "goalkeeper", behavior, (-_HL + 0.6, 0.0, 0.0))
    g.add("blue", 2, "attacker", behavior, (*near(1.0, 3.0, 0.0, 1.2, (-_HL + 1.0, _HL - 1.0)), math.pi))
    g.add("blue", 3, "supporter", behavior, (*near(2.0, 5.0, 0.0, 1.5, (-_HL + 1.0, _HL - 1.0)), math.pi))
    for number, role, side in ((4, "defender_left", 1.0), (5, "defender_right", -1.0)):
        g.add("blue", number, role, behavior, (float(rng.uniform(-5.5, -2.5)), side * float(rng.uniform(0.5, 3.0)), 0.0))
    g.add("yellow", 1, "goalkeeper", opponent, (_HL - 0.6, 0.0, math.pi))
    g.add("yellow", 2, "attacker", opponent, (x0, y0, phi))
    g.add("yellow", 3, "supporter", opponent, (*near(2.5, 5.0, math.pi, 1.2, (-_HL + 1.5, _HL - 1.0)), math.pi))
    for number, role in ((4, "defender_left"), (5, "defender_right")):
        g.add("yellow", number, role, opponent, (float(rng.uniform(3.0, 6.0)), float(rng.uniform(-3.0, 3.0)), math.pi))
    g.build().place_ball(x0 + ROBOT.mouth_distance * math.cos(phi), y0 + ROBOT.mouth_distance * math.sin(phi))
    return _play_open(g, COUNTER_S, last="yellow")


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
            elif kind == "kickin_defence":
                res[kind] = {"held": round(sum(kickin_trial(b, opponent, seed, k) for k in range(trials)) / trials, 3)}
            elif kind == "pressed":
                res[kind] = {"kept": round(sum(pressed_trial(b, opponent, seed, k) for k in range(trials)) / trials, 3)}
            elif kind in ("loose", "cross", "counter"):
                trial_fn = {"loose": loose_trial, "cross": cross_trial, "counter": counter_trial}[kind]
                runs = [trial_fn(b, opponent, seed, k) for k in range(trials)]
                res[kind] = {"scored": round(sum(r.scored for r in runs) / trials, 3), "kept": round(sum(r.ours for r in runs) / trials, 3),
                             "conceded": round(sum(r.conceded for r in runs) / trials, 3)}
            elif kind == "kickoff_defence":
                runs = [kickoff_trial(b, opponent, seed, k, taking="yellow") for k in range(trials)]
                res[kind] = {"held": round(sum(not r.goal_against for r in runs) / trials, 3),
                             "won": round(sum(r.won for r in runs) / trials, 3),
                             "goals_for": round(sum(r.goal_for for r in runs) / trials, 3)}
            elif kind in ("kickin_attack", "kickoff", "corner", "kickin_late"):
                if kind == "kickoff":
                    runs = [kickoff_trial(b, opponent, seed, k) for k in range(trials)]
                else:
                    runs = [kickin_attack_trial(b, opponent, seed, k, corner=kind == "corner", late=kind == "kickin_late") for k in range(trials)]
                res[kind] = {"kept": round(sum(r.kept for r in runs) / trials, 3), "goals_for": round(sum(r.goal_for for r in runs) / trials, 3),
                             "goals_against": round(sum(r.goal_against for r in runs) / trials, 3),
                             "kicked": round(sum(r.kicked for r in runs) / trials, 3)}
            elif kind == "keeper_margin":
                shots = [keeper_shot(b, seed, k, kind) for k in range(trials)]
                res[kind] = {"saved": round(sum(saved for saved, _ in shots) / trials, 3), "by_margin": margin_bands(shots)}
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
