"""The control and communication component (paper 3.1): the perception-action loop of one
robot, 30 times a second, with a fixed period and per-component time accounting.

Each cycle:  drivers.read -> vision.process -> world_model.update/belief -> behavior.decide
-> drivers.write; then the coach link's timers and, 5-7 times a second, the robot's state to
the coach (with, for a behaviour built on the behaviour framework, what its tree did since the
previous state, see `robot_agent.coach_link.TreeReporter`; the tree's structure goes at start,
when it changes, and when the coach asks). Messages from the coach are taken from the link's
inbox at the start of a cycle; nothing waits for the network.

Real time: cycles start on a fixed 33 ms grid of the wall clock and use the newest sensor frame;
a cycle whose computation (wall time) exceeds the period, or that starts so late that it ends
after its period, is a deadline miss. Lock-step: a cycle runs for every sensor frame (the
simulator waits for the answer), on simulation time; a cycle whose computation exceeds the period
is a miss. (Compute time is wall time in both modes: reading a CPU clock is a system call here,
at which a busy machine preempts the process.)
"""

from __future__ import annotations

import asyncio
import bisect
import gc
import json
import logging
import math
import time
from array import array
from pathlib import Path
from typing import Any

import numpy as np

from robot_agent import components
from robot_agent.coach_link import CoachClient, TreeReporter, ball_msg
from robot_agent.drivers.sim_driver import SimDrivers
from robot_agent.interfaces import STOP, DriveCommand, GameContext, WorldBelief
from robot_agent.referee_state import RefereeState
from robot_agent.role_fallback import fallback_role
from shared.clock import make_clock
from shared.config import TribotsConfig
from shared.process import RealtimeScheduling, on_stop_signal
from shared.formation import start_pose
from shared.geometry import own_goal_colour, wrap_angle
from shared.messages import BehaviorActivityMsg, LoopStatsMsg, RobotStateMsg, dump
from shared.wire import MAX_PAYLOAD, payload_size

log = logging.getLogger(__name__)

ASSUME_ON_BALL_SILENCE_S = 1.0  # s of coach silence after which a ball in play stands for a lost START

COMPONENTS = ("drivers", "vision", "world_model", "behavior", "communication")
# the state message's JSON must leave room in a datagram for the link's envelope around it
STATE_PAYLOAD_BUDGET = MAX_PAYLOAD - 110


def default_role(number: int) -> str:
    """The role a robot plays before the coach has said anything."""
    return {1: "goalkeeper", 2: "attacker", 3: "defender_left", 4: "defender_right"}.get(number, "supporter")


def _percentile(v: list[float], q: float) -> float:
    """Linear-interpolation percentile (numpy's default) of a short sorted list, in plain Python:
    for the few hundred recent cycles in a state message this is ten times cheaper than numpy."""
    if not v:
        return 0.0
    h = (len(v) - 1) * q / 100.0
    lo = int(h)
    return v[lo] if lo + 1 >= len(v) else v[lo] + (h - lo) * (v[lo + 1] - v[lo])


def fit_state(msg: RobotStateMsg, budget: int = STATE_PAYLOAD_BUDGET) -> tuple[RobotStateMsg, dict[str, Any]]:
    """The state message and its JSON payload, made to fit in one datagram: a long intention
    path and a busy behaviour tree can make it too large. The sample of white points gives way
    first (halved until it fits), then the tree's lists of changes (flagged as truncated)."""
    payload = dump(msg)
    while payload_size(payload) > budget:
        if msg.line_points:
            msg = msg.model_copy(update={"line_points": msg.line_points[: len(msg.line_points) // 2]})
        elif msg.tree is not None and (msg.tree.g or msg.tree.l):
            t = msg.tree
            msg = msg.model_copy(update={"tree": t.model_copy(update={"g": t.g[: len(t.g) // 2], "l": t.l[: len(t.l) // 2], "x": True})})
        elif msg.tree is not None:
            msg = msg.model_copy(update={"tree": None})
        else:
            break  # nothing left to give way: the link will refuse it and count it
        payload = dump(msg)
    return msg, payload


class CycleStats:
    """Compute time per cycle and per component, and deadline misses. Times are kept in
    compact arrays of doubles (8 bytes a cycle and series: an hour of play is 5 MB)."""

    RECENT = 300  # cycles in the figures of a state message (10 s)

    def __init__(self, period: float) -> None:
        self.period = period
        self.cycles = 0
        self.misses = 0
        self.compute_ms = array("d")
        # the newest RECENT of compute_ms, kept sorted: cheaper than a sort for every state message
        self._recent_sorted: list[float] = []
        self.component_ms: dict[str, array] = {c: array("d") for c in COMPONENTS}
        self._series = [self.component_ms[c] for c in COMPONENTS]
        # the behaviour's decision in CPU time besides its wall time: on a host shared by many
        # processes the wall time of a step also holds the time others ran; the CPU time is the
        # decision's own cost (reading the CPU clock costs 2 us here: done for this one step)
        self.behavior_cpu_ms = array("d")
        # when the misses happened (host's monotonic clock, s): misses of many robots at one
        # moment are the host stalling, a robot's own misses are its cycles overrunning
        self.miss_at = array("d")

    MISS_TIMES_KEPT = 5000

    def record(self, total_s: float, parts: tuple[float, ...], late_s: float = 0.0, behavior_cpu_s: float | None = None, at: float | None = None) -> None:
        """`parts`: seconds spent in each of `COMPONENTS`, in that order; `behavior_cpu_s`: CPU
        seconds of the behaviour's step; `at`: when the cycle started (monotonic clock)."""
        self.cycles += 1
        if behavior_cpu_s is not None:
            self.behavior_cpu_ms.append(behavior_cpu_s * 1000.0)
        ms = total_s * 1000.0
        recent = self._recent_sorted
        if len(recent) == self.RECENT:
            del recent[bisect.bisect_left(recent, self.compute_ms[-self.RECENT])]
        bisect.insort(recent, ms)
        self.compute_ms.append(ms)
        for series, v in zip(self._series, parts):
            series.append(v * 1000.0)
        if total_s > self.period or late_s + total_s > self.period:
            self.misses += 1
            if at is not None and len(self.miss_at) < self.MISS_TIMES_KEPT:
                self.miss_at.append(at)

    @staticmethod
    def pct(xs: Any, q: float) -> float:
        return float(np.percentile(np.frombuffer(xs, dtype=np.float64) if isinstance(xs, array) else xs, q)) if len(xs) else 0.0

    def summary(self) -> dict[str, Any]:
        return {
            "cycles": self.cycles,
            "deadline_misses": self.misses,
            "compute_ms_p50": round(self.pct(self.compute_ms, 50), 4),
            "compute_ms_p99": round(self.pct(self.compute_ms, 99), 4),
            "components_ms": {
                k: {"p50": round(self.pct(v, 50), 4), "p99": round(self.pct(v, 99), 4)} for k, v in self.component_ms.items()
            },
            "behavior_cpu_ms": {"p50": round(self.pct(self.behavior_cpu_ms, 50), 4), "p99": round(self.pct(self.behavior_cpu_ms, 99), 4)},
            "miss_at": [round(t, 4) for t in self.miss_at],
        }

    def message(self, link: dict[str, int], realtime_priority: int | None = None) -> LoopStatsMsg:
        recent = self._recent_sorted
        return LoopStatsMsg(
            cycles=self.cycles,
            deadline_misses=self.misses,
            compute_ms_p50=round(_percentile(recent, 50), 3),
            compute_ms_p99=round(_percentile(recent, 99), 3),
            realtime_priority=realtime_priority,
            **link,
        )


def _release_free_memory() -> None:
    """Hand the memory that building the components needed only for a moment (image maps,
    textures, distance transforms: some 100 MB of temporaries) back to the system; glibc keeps
    freed memory otherwise, and ten robots would hold a gigabyte they do not use."""
    try:
        import ctypes

        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):  # not glibc: nothing to do
        pass
    # what exists now (modules, maps, tables) lives as long as the process: out of the garbage
    # collector's sight, so that its full collections during play walk only what play creates
    gc.collect()
    gc.freeze()


class RobotAgent:
    def __init__(self, cfg: TribotsConfig, team: str, number: int, stats_path: str | None = None) -> None:
        self.cfg, self.team, self.number = cfg, team, number
        self.mode = cfg.game.mode
        self.clock = make_clock(self.mode)
        rc = cfg.robot
        self.period = rc.period_s
        seed = cfg.game.seed * 1000 + (0 if team == "blue" else 100) + number
        rng = np.random.default_rng(seed)
        kw = rc.components

        def build(kind: str, name: str, **extra: Any) -> Any:
            return components.create(kind, name, **{**extra, **kw.get(kind, {})})

        self.camera = build("camera", rc.camera, rng=rng, number=number)
        self.vision = build("vision", rc.vision)
        self.world_model = build("world_model", rc.world_model, rng=np.random.default_rng(seed + 7), number=number)
        tc = cfg.team(team)
        self.behavior = build("behavior", tc.behavior or rc.behavior, team=team, number=number)
        self.drivers = SimDrivers(team, number, (cfg.sim.host, cfg.sim.port), cfg.sim.key, self.camera, self.clock)
        self.coach = CoachClient(
            number, (tc.coach_host, tc.coach_port), tc.key, self.clock, cfg.link_impairment(team, number, "up"), seed=seed
        )
        self.referee = RefereeState()
        self.context = GameContext(team=team, number=number, role=default_role(number), referee=self.referee)
        self.coach_role = self.context.role  # the role the coach gave last (or the default)
        self.role_fallback_cycles = 0  # cycles played by the fallback rule while the coach was silent
        self.role_log: list[tuple[float, str]] = []  # (game time, role) at each change of the role played
        self._logged_role: str | None = None
        self.referee_heard: list[tuple[int, str, float]] = []  # (index, command, game time) as each arrived
        self._game_time = 0.0  # the simulator's time of the frame being processed (the logs' time base)
        self.stats = CycleStats(self.period)
        self.stats_path = stats_path
        self.stop_requested = False
        self.last_state_sent = -math.inf
        self.last_command: DriveCommand = STOP
        self.last_belief: WorldBelief | None = None
        self.cpu_at_first_frame: float | None = None
        self.last_frame_wall = 0.0
        self.cycle_errors = 0
        self.tree_reporter = TreeReporter()
        self._tree_errors = 0
        self.scheduling = RealtimeScheduling(rc.realtime_priority if self.mode == "realtime" else 0, f"robot {team} {number}")
        if self.mode != "realtime":
            self.scheduling.reason = "lock-step: no deadlines"
        self.reset_pose()
        self.world_model.note_own_goal(own_goal_colour(team, second_half=False))
        _release_free_memory()

    def reset_pose(self) -> None:
        self.world_model.reset_pose(*start_pose(self.number))

    # -- one cycle ---------------------------------------------------------------------------------
    def _take_coach_messages(self) -> None:
        refs, texts, role = self.coach.poll()
        now = self.clock()
        for r in refs:
            if len(self.referee_heard) < 10_000:
                self.referee_heard.append((r.index, r.command, round(self._game_time, 3)))
            self.referee.on_command(r.command, r.target, now)
            if r.command == "SECOND_HALF":
                self.reset_pose()  # people carried the robot to its start spot
                self.world_model.note_own_goal(own_goal_colour(self.team, second_half=True))
        if role is not None:
            self.coach_role = role.role
        heard = self.coach.link.peers[0].last_heard
        team = self.coach.team
        silent = now - heard if heard is not None else 0.0
        if silent > self.cfg.robot.role_fallback_s:
            # the coach has been silent for long: the rule every robot computes alike (5.2)
            mates = [(m.number, m.role) for m in team.mates] if team is not None else []
            self.context.role = fallback_role(self.number, self.coach_role, mates)
            self.role_fallback_cycles += 1
        else:
            self.context.role = self.coach_role
        # a set piece's START that cannot arrive: waited long with the coach silent, or the ball
        # (held still until START) is in play already and the coach has been quiet for a while
        if (silent > self.cfg.robot.role_fallback_s and self.referee.time_in_phase(now) > self.cfg.robot.assume_start_s) or (
            silent > ASSUME_ON_BALL_SILENCE_S and self.referee.ball_moved_before_start
        ):
            self.referee.assume_start(now)
        if self.context.role != self._logged_role and len(self.role_log) < 10_000:
            self._logged_role = self.context.role
            self.role_log.append((round(self._game_time, 3), self.context.role))
        self.context.orders = [t.text for t in texts]
        self.context.messages = [(t.sender, t.text) for t in texts]
        self.context.strategy = self.coach.strategy
        self.context.captain = team.captain if team is not None else None

    def cycle(self, frame: Any, late_s: float = 0.0) -> None:
        pc = time.perf_counter
        t0 = pc()
        self._game_time = frame.time
        self._take_coach_messages()
        t1 = pc()
        data = self.drivers.read(frame)
        t2 = pc()
        obs = self.vision.process(data.image) if data.image is not None else None
        t3 = pc()
        team_info = self.coach.team_info()
        self.world_model.update(data.odometry, obs, team_info)
        belief = self.world_model.belief(data.time + self.cfg.robot.prediction_s)
        self.referee.update(data.time, belief.ball)
        t4 = pc()
        c4 = time.process_time()
        cmd = self.behavior.decide(belief, self.context)
        c5 = time.process_time()
        t5 = pc()
        self.drivers.write(cmd, data.step)
        self.world_model.note_command(cmd, data.time)
        t6 = pc()
        if self.context.outbox:
            for to, text in self.context.outbox[:8]:  # a runaway behaviour cannot flood the link
                self.coach.send_text(to, text[:200])
            self.context.outbox.clear()
        self.tree_reporter.observe()  # the behaviour tree's gains and losses of this cycle
        self.last_command, self.last_belief = cmd, belief
        now = self.clock()
        # (five 1/30 s cycles make 1/6 s; on a lossy uplink more often, see CoachClient.state_hz)
        if now - self.last_state_sent >= 1.0 / self.coach.state_hz(self.cfg.robot.exchange_hz) - 1e-6:
            self.last_state_sent = now
            # the coach gets the picture of now, not the one predicted for the decision
            self._send_state(data.time, self.world_model.belief(data.time))
        self.coach.tick()
        t7 = pc()
        # in the order of COMPONENTS
        self.stats.record(t7 - t0, ((t2 - t1) + (t6 - t5), t3 - t2, t4 - t3, t5 - t4, (t1 - t0) + (t7 - t6)), late_s, c5 - c4, t0 - late_s)

    def _tree_activity(self) -> BehaviorActivityMsg | None:
        """The behaviour tree's activity for the state message; first its structure to the
        coach if the tree is new or of another shape (reliable), or if the coach asked for it.
        A failure here costs the introspection, never the state message."""
        reporter = self.tree_reporter
        try:
            if reporter.attach(self.behavior.behavior_tree()) and reporter.structure is not None:
                self.coach.send_tree(reporter.structure)
            elif self.coach.tree_requested:
                if reporter.structure is not None:
                    self.coach.send_tree(reporter.structure, reliable=False)
                self.coach.tree_requested = False
            return reporter.take_activity()
        except Exception:
            self._tree_errors += 1
            if self._tree_errors <= 3:
                log.exception("behaviour tree introspection failed")
            return None

    def _send_state(self, t: float, b: WorldBelief) -> None:
        pts: list[tuple[float, float]] = []
        lp = b.line_points_world
        if lp is not None and len(lp):
            step = max(1, len(lp) // 40)
            pts = [(round(x, 2), round(y, 2)) for x, y in lp[::step][:40].tolist()]
        clip = lambda v, m: max(-m, min(m, float(v)))  # noqa: E731
        msg = RobotStateMsg(
            number=self.number,
            time=t,
            x=clip(b.x, 49.0),
            y=clip(b.y, 49.0),
            phi=wrap_angle(b.phi),
            vx=clip(b.vx, 19.0),
            vy=clip(b.vy, 19.0),
            omega=clip(b.omega, 49.0),
            pose_quality=min(1.0, max(0.0, b.pose_quality)),
            lost=b.lost,
            ball=ball_msg(b.ball),
            ball_seen=b.ball.source == "own",
            ball_possession=b.ball_possession,
            role=self.context.role,
            behavior="/".join(self.behavior.intention_path())[:160],
            stuck=b.stuck,
            referee_received=len(self.coach.referee),
            stats=self.stats.message(self._link_counts(), self.scheduling.priority),
            line_points=pts,
            tree=self._tree_activity(),
            strategy_version=self.coach.strategy_version,
        )
        self.coach.send_state(*fit_state(msg))

    # -- running -----------------------------------------------------------------------------------
    async def run(self) -> dict[str, Any]:
        await self.drivers.start()
        await self.coach.start()
        self._send_state(0.0, self.world_model.belief(0.0))
        try:
            if self.mode == "lockstep":
                await self._run_lockstep()
            else:
                await self._run_realtime()
        finally:
            # what the coach sent after the last frame (the game's last referee commands, as the
            # simulator exits) is in the link's inbox but no cycle took it: take it, so that the
            # robot's record of referee commands shows all that reached it
            self.coach.poll()
            summary = self.summary()
            if self.stats_path:
                Path(self.stats_path).write_text(json.dumps(summary, indent=1))
            self.drivers.close()
            self.coach.close()
        return summary

    def _first_frame(self) -> None:
        if self.cpu_at_first_frame is None:
            self.cpu_at_first_frame = time.process_time()

    def _lockstep_frame(self, frame: Any) -> None:
        """Lock-step: a cycle for every frame, run straight from the socket callback."""
        if self.stop_requested:
            return
        self._first_frame()
        self.last_frame_wall = time.monotonic()
        try:
            self.cycle(frame)
        except Exception:  # a bug in a component must not kill the robot: stop, log, go on
            self.cycle_errors += 1
            if self.cycle_errors <= 5:
                log.exception("cycle %d failed", frame.step)
            self.drivers.write(STOP, frame.step)

    async def _run_lockstep(self) -> None:
        self.drivers.on_frame = self._lockstep_frame
        while not self.stop_requested:
            await asyncio.sleep(0.05)
            if time.monotonic() - self.last_frame_wall > 0.05:
                self.coach.tick()  # the simulator is paused or gone: keep the link's timers going

    def cycle_phase(self) -> float:
        """Where in the period this robot's cycles start, on the host's monotonic clock: the
        robots of a game spread their cycles evenly over the period, as far as their numbers go,
        instead of starting them at chance moments that may coincide on a shared host (a
        simulated game). A robot on its own computer is indifferent to its phase."""
        slots = 2 * max(1, self.cfg.game.team_size)
        slot = (2 * (self.number - 1) + (self.team == "yellow")) % slots
        return slot / slots * self.period

    async def _run_realtime(self) -> None:
        self.scheduling.start()  # the cycles run to their end once started (see RealtimeScheduling)
        now = time.monotonic()
        first = math.floor(now / self.period) * self.period + self.cycle_phase()
        next_t = (first if first >= now else first + self.period) - self.period
        while not self.stop_requested:
            next_t += self.period
            delay = next_t - time.monotonic()
            if delay > 0:
                await asyncio.sleep(delay)
            late = max(0.0, -delay)
            if late > self.period:  # skip the cycles we cannot make up for, keeping the phase
                next_t += math.floor(late / self.period) * self.period
            frame = self.drivers.take()
            if frame is None:
                self.coach.tick()
                continue
            self._first_frame()
            misses = self.stats.misses
            try:
                self.cycle(frame, late)
            except Exception:  # a bug in a component must not kill the robot: stop, log, go on
                self.cycle_errors += 1
                if self.cycle_errors <= 5:
                    log.exception("cycle %d failed", frame.step)
                self.drivers.write(STOP, frame.step)
            self.scheduling.note_cycle(self.stats.misses > misses)

    def _link_counts(self) -> dict[str, Any]:
        return self.coach.link_counts()

    def summary(self) -> dict[str, Any]:
        return {
            "team": self.team,
            "number": self.number,
            **self.stats.summary(),
            "frames": self.drivers.frames,
            "cpu_s_playing": round(time.process_time() - self.cpu_at_first_frame, 3) if self.cpu_at_first_frame is not None else None,
            "frames_skipped": self.drivers.frames_skipped,
            "cycle_errors": self.cycle_errors,
            "referee_received": [m.index for m in self.coach.referee],
            "referee_commands": [m.command for m in self.coach.referee],
            "role": self.context.role,
            "role_log": self.role_log,
            "referee_heard": self.referee_heard,
            "role_fallback_cycles": self.role_fallback_cycles,
            "assumed_starts": self.referee.assumed_starts,
            **self.coach.link_summary(),
            "sim_link_rejected": self.drivers.endpoint.rejected.total,
            "scheduling": self.scheduling.summary(),
        }

    def request_stop(self) -> None:
        self.stop_requested = True


async def main_async(cfg: TribotsConfig, team: str, number: int, stats_path: str | None) -> dict[str, Any]:
    agent = RobotAgent(cfg, team, number, stats_path)
    on_stop_signal(agent.request_stop)
    return await agent.run()
