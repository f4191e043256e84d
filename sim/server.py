"""The simulator process (`tribots sim`): owns the field's truth and stands in for every robot's
hardware (motor board, wheel encoders, camera) and for the referee.

Per step of 1/30 s:
1. apply the motor commands whose actuator latency has elapsed;
2. advance the physics, let the automatic referee look at it, send its commands over the RefBox
   server;
3. send every robot its sensor frame: encoder readings and camera truth from `latency` ago, in
   the robot's team frame;
4. send the truth of the whole field to the coaches that subscribed (the monitor stream).

Real time: steps follow the wall clock. Lock-step: the next step starts as soon as every robot
has answered the last frame, or after `step_timeout_s`, so a lost datagram cannot stall the game.
At the end (duration reached) the referee ends the game and the simulator runs on for a second of
grace, so that the last commands reach everyone, then writes its result file (with the game
statistics of `sim/stats.py`) and exits.
"""

from __future__ import annotations

import asyncio
import json
import logging
import math
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from shared.config import TribotsConfig
from shared.process import RealtimeScheduling, on_stop_signal
from shared.formation import start_pose
from shared.geometry import BALL, TEAMS, team_sign, to_team_frame
from shared.simlink import MonitorFrame, MotorCommand, RobotTruth
from shared.transport import Address, SecureEndpoint, open_endpoint
from shared.wire import Datagram, Kind, WireError, key_bytes
from sim.physics import Physics, RobotCommand
from sim.referee import Referee, RefereeView, RobotPos
from sim.refbox import RefBoxServer
from sim.stats import GameStats

log = logging.getLogger(__name__)

GRACE_S = 1.5  # simulated seconds after the end for the last messages to arrive
REPLAY_S = 8.0  # s of the field kept for a goal's replay ...
REPLAY_HZ = 10.0  # ... at this rate


@dataclass
class RobotSlot:
    team: str
    number: int
    index: int
    addr: Address | None = None
    answered_step: int = -2
    commands: deque = field(default_factory=deque)  # (apply_time, RobotCommand)
    commands_received: int = 0


class SimEndpoint(SecureEndpoint):
    def __init__(self, server: "SimServer", key: bytes) -> None:
        super().__init__(key, sender_id=0, clock=server.clock_now)
        self.server = server

    def on_datagram(self, dg: Datagram, addr: Address) -> None:
        if dg.kind == Kind.MOTOR_COMMAND:
            cmd = MotorCommand.from_dict(dg.payload)
            if dg.sender != (0 if cmd.team == "blue" else 16) + cmd.number:
                raise ValueError(f"sender id {dg.sender} does not drive {cmd.team} {cmd.number}")
            self.server.on_motor_command(cmd, addr)
        elif dg.kind == Kind.MONITOR_SUBSCRIBE:
            self.server.on_subscribe(dg.payload, addr)
        else:
            raise ValueError(f"unexpected datagram kind {dg.kind}")


class SimServer:
    def __init__(self, cfg: TribotsConfig, result_path: str | None = None) -> None:
        self.cfg = cfg
        g = cfg.game
        self.mode = g.mode
        self.dt = cfg.sim.step_s
        self.rng = np.random.default_rng(g.seed)
        self.slots: list[RobotSlot] = []
        for team in TEAMS:
            for n in range(1, g.team_size + 1):
                self.slots.append(RobotSlot(team, n, len(self.slots)))
        self.by_id = {(s.team, s.number): s for s in self.slots}
        self.physics = Physics(len(self.slots), rng=self.rng)
        half = g.half_length_s
        if g.duration_s > 0:
            half = min(half, g.duration_s / 2.0)
        self.referee = Referee(half_length=half, duration=g.duration_s, delay=cfg.sim.set_piece_delay_s, break_s=cfg.sim.half_time_break_s)
        self.refbox = RefBoxServer(cfg.sim.host, cfg.sim.refbox_port)
        self.stats = GameStats([s.team for s in self.slots], in_play=not cfg.sim.auto_referee, numbers=[s.number for s in self.slots],
                               referee_awards_goals=cfg.sim.auto_referee)
        self._still_s = np.zeros(len(self.slots))  # how long each robot has stood still
        # per robot (slot index): intervals [from, to] of simulated time in which it stood still
        # (after its first second) while the ball was in play
        self.stops: list[list[list[float]]] = [[] for _ in self.slots]
        self.endpoint = SimEndpoint(self, key_bytes(cfg.sim.key))
        self.subscribers: dict[Address, float] = {}
        # lock-step: per coach (its monitor address), the newest truth frame it has handled and
        # when (wall) it said so; the sim does not run more than `lockstep_coach_slack_s` ahead
        self.coach_handled: dict[Address, tuple[float, float]] = {}
        self.coach_waits = 0  # steps on which the sim waited for a coach
        self.scheduling = RealtimeScheduling(cfg.sim.realtime_priority if self.mode == "realtime" else 0, "simulator")
        if self.mode != "realtime":
            self.scheduling.reason = "lock-step: no deadlines"
        self.late_steps = 0  # real time: steps that began more than a step late
        self.monitor_sent_t = -math.inf  # time of the newest truth frame sent
        self.step = 0
        self.t = 0.0
        self.result_path = result_path
        self.stop_requested = False
        self.history: deque = deque(maxlen=64)  # per step: snapshot of truth for latencies
        # the last `REPLAY_S` of the field at `REPLAY_HZ` (ball, robots), attached to each goal
        # as it is logged (`goals[].replay`): what led to it, drawn by `tribots plot goals`
        self._replay_every = max(1, round(1.0 / (REPLAY_HZ * self.dt)))
        self._replay: deque = deque(maxlen=int(REPLAY_S * REPLAY_HZ) + 1)
        self._waiting: asyncio.Future | None = None  # lock-step: resolved when every robot answered
        self.timeouts = 0
        # steps the simulator may run ahead of the slowest robot (see `_needed_step`)
        self.lookahead = max(0, min(cfg.sim.lockstep_lookahead, math.ceil(cfg.sim.actuator_latency_s / self.dt - 1e-6)))
        self.ball_path = 0.0
        self.robot_path = np.zeros(len(self.slots))
        self.wall_start = 0.0
        self.wall_elapsed = 0.0
        self.cpu_start = 0.0
        self.started = False
        self._place_all_at_start()

    def clock_now(self) -> float:
        return self.t

    # -- set-up ------------------------------------------------------------------------------------
    def _place_all_at_start(self) -> None:
        second = self.referee.second_half
        for s in self.slots:
            x, y, phi = start_pose(s.number)
            gx, gy, gphi = to_team_frame(team_sign(s.team, second), x, y, phi)
            self.physics.place_robot(s.index, gx, gy, gphi)
        self.physics.place_ball(0.0, 0.0)

    def on_motor_command(self, cmd: MotorCommand, addr: Address) -> None:
        slot = self.by_id.get((cmd.team, cmd.number))
        if slot is None:
            raise ValueError(f"no robot {cmd.team} {cmd.number} in this game")
        slot.addr = addr
        if cmd.step < 0:
            return  # hello
        slot.commands_received += 1
        rc = RobotCommand(mode=cmd.mode, wheels=cmd.wheels, kick=cmd.kick, kick_speed=cmd.kick_speed, dribbler=cmd.dribbler)
        if self.mode == "lockstep":
            # the robot took no simulated time to answer frame `step`: the command acts one
            # actuator latency after that frame, however late (in wall time) it arrived
            apply_at = min(cmd.step, self.step) * self.dt + self.cfg.sim.actuator_latency_s
            slot.commands.append((apply_at, rc))
            if len(slot.commands) > 1 and slot.commands[-2][0] > apply_at:  # reordered on the way
                slot.commands = deque(sorted(slot.commands, key=lambda c: c[0]))
        else:
            slot.commands.append((self.t + self.cfg.sim.actuator_latency_s, rc))
        if cmd.step > slot.answered_step:
            slot.answered_step = cmd.step
        if self.mode == "lockstep" and self._waiting is not None and not self._waiting.done():
            if self._all_answered(self._needed_step()):
                self._waiting.set_result(None)

    def _needed_step(self) -> int:
        """Lock-step: the newest frame whose answers the next step may apply. A command answering
        frame k acts from the first step at or after t_k + actuator latency, so the step from t_s
        needs only the answers up to frame s - ceil(latency / dt); the simulator computes that many steps while the robots think (pipelining;
        the game is the same as with no lookahead, since no command acts earlier than it would)."""
        return self.step - self.lookahead

    def _replay_frame(self) -> tuple:
        p = self.physics
        return (round(self.t, 3), round(float(p.ball_pos[0]), 3), round(float(p.ball_pos[1]), 3),
                [(round(float(x), 3), round(float(y), 3), round(float(phi), 3)) for x, y, phi in p.pose[:, :3].tolist()])

    def replay(self) -> dict:
        """The field over the last `REPLAY_S` (truth, field frame): times, ball positions and each
        robot's poses ("blue.1": [[x, y, phi], ...]), one entry per frame."""
        frames = list(self._replay)
        return {
            "t": [f[0] for f in frames],
            "ball": [[f[1], f[2]] for f in frames],
            "robots": {f"{s.team}.{s.number}": [list(f[3][s.index]) for f in frames] for s in self.slots},
        }

    @property
    def stopped_robot_s(self) -> dict[str, float]:
        """Per team: robot seconds stood still (after the first) while the ball was in play."""
        out = {t: 0.0 for t in TEAMS}
        for slot, intervals in zip(self.slots, self.stops):
            out[slot.team] += sum(b - a for a, b in intervals)
        return out

    def _robots_answered(self, step: int) -> bool:
        return all(s.answered_step >= step for s in self.slots if s.addr is not None)

    def _all_answered(self, step: int) -> bool:
        return self._robots_answered(step) and self._coaches_in_step()

    def _coaches_in_step(self) -> bool:
        """Lock-step: every coach that reports the truth frames it handled (and did so within the
        last wall second: a coach that stopped does not hold the game up) is at most
        `lockstep_coach_slack_s` behind. Without this a coach that the operating system runs
        late falls behind in simulated time, and what it relays (referee commands, roles, the
        team's ball) arrives later the busier the machine is."""
        if not self.coach_handled:
            return True
        # (never more than the newest frame sent: a coach cannot have handled what it never got)
        behind = min(self.t - self.cfg.sim.lockstep_coach_slack_s, self.monitor_sent_t)
        wall = time.monotonic()
        return all(t >= behind or wall - at > 1.0 for t, at in self.coach_handled.values())

    def on_subscribe(self, payload: object, addr: Address) -> None:
        """A coach's subscription to the truth stream, sent once a second; in lock-step also
        after each truth frame it handled, with that frame's time `t`."""
        now = time.monotonic()
        self.subscribers[addr] = now
        if self.mode != "lockstep":
            return
        t = payload.get("t") if isinstance(payload, dict) else None
        if type(t) not in (int, float) or not math.isfinite(t):
            # a new subscriber has handled no frame yet (one that never reports is waited for
            # a wall second, then no longer)
            self.coach_handled.setdefault(addr, (-math.inf, now))
            return
        self.coach_handled[addr] = (float(t), now)
        if self._waiting is not None and not self._waiting.done() and self._all_answered(self._needed_step()):
            self._waiting.set_result(None)

    # -- the step ----------------------------------------------------------------------------------
    def _apply_commands(self) -> None:
        for s in self.slots:
            cmd = None
            while s.commands and s.commands[0][0] <= self.t + 1e-9:
                cmd = s.commands.popleft()[1]
            if cmd is not None:
                self.physics.set_command(s.index, cmd)

    def _snapshot(self) -> dict:
        p = self.physics
        return {
            "t": self.t,
            "pose": p.pose.copy(),
            "vel": p.vel.copy(),
            "ball": p.ball_pos.copy(),
            "ball_vel": p.ball_vel.copy(),
            "angle": p.wheel_angle.copy(),
            "speed": p.mean_wheel_speed.copy(),
            "current": p.current.copy(),
            "voltage": p.voltage.copy(),
        }

    def _past(self, latency: float) -> dict:
        k = int(round(latency / self.dt))
        k = min(k, len(self.history) - 1)
        return self.history[-1 - k]

    def _referee_view(self) -> RefereeView:
        p = self.physics
        lt = p.last_touch
        poses = p.pose.tolist()
        return RefereeView(
            time=self.t,
            ball=tuple(p.ball_pos.tolist()),
            ball_speed=float(np.hypot(p.ball_vel[0], p.ball_vel[1])),
            robots=[RobotPos(s.team, poses[s.index][0], poses[s.index][1], s.number) for s in self.slots],
            last_touch_team=None if lt is None else self.slots[lt].team,
        )

    def _referee(self, events: list) -> None:
        acts = self.referee.step(self._referee_view(), events)
        if acts.place_robots_at_start:
            self._place_all_at_start()
        if acts.place_ball is not None:
            self.physics.place_ball(*acts.place_ball)
            self._ball_spot = acts.place_ball
        if acts.freeze_ball and getattr(self, "_ball_spot", None) is not None:
            self.physics.place_ball(*self._ball_spot)
        for c in acts.commands:
            self.refbox.broadcast(c.command, c.team)

    def _send_frames(self) -> None:
        """Every robot's SensorFrame (the wire form of `SensorFrame.to_dict`), vectorised: team
        frames, latencies and rounding for all robots at once."""
        cam = self._past(self.cfg.sim.camera_latency_s)
        enc = self._past(self.cfg.sim.encoder_latency_s)
        second = self.referee.second_half
        enabled = self.physics.enabled
        b = cam["ball"]
        cam_t, enc_t = float(cam["t"]), float(enc["t"])
        by_sign = {}
        for sign in (1.0, -1.0):
            p = cam["pose"].copy()
            if sign < 0:
                p[:, :2] *= -1.0
                p[:, 2] = (p[:, 2] + 2.0 * np.pi) % (2.0 * np.pi) - np.pi
            poses = np.round(p, 4).tolist()
            head = [round(sign * float(b[0]), 4), round(sign * float(b[1]), 4), round(float(b[2]) + BALL.radius, 4)]
            flat: list[float] = []  # every enabled robot's pose, and where robot i's starts in it
            at = {}
            for j, pj in enumerate(poses):
                if enabled[j]:
                    at[j] = len(flat)
                    flat += pj
            by_sign[sign] = (poses, head, flat, at)
        readings = np.concatenate(
            (np.round(enc["angle"], 6), np.round(enc["speed"], 4), np.round(enc["current"], 4), np.round(enc["voltage"], 4)), axis=1
        ).tolist()
        for s in self.slots:
            if s.addr is None:
                continue
            i = s.index
            sign = team_sign(s.team, second)
            poses, head, flat, at = by_sign[sign]
            k = at.get(i)
            others = flat if k is None else flat[:k] + flat[k + 3 :]
            # the blue goal is at global x = -9; in the team frame the own goal is at x = -9
            frame = {"step": self.step, "v": [self.t, enc_t, *readings[i]], "cam": [cam_t, *poses[i], *head, *others], "g": 1 if sign > 0 else -1}
            self.endpoint.send_to(self.endpoint.pack(Kind.SENSOR_FRAME, frame), s.addr)

    def monitor_frame(self) -> MonitorFrame:
        p = self.physics
        robots = tuple(
            RobotTruth(s.team, s.number, *(float(v) for v in p.pose[s.index]), *(float(v) for v in p.vel[s.index]))
            for s in self.slots
        )
        return MonitorFrame(
            step=self.step,
            time=self.t,
            ball=(float(p.ball_pos[0]), float(p.ball_pos[1]), float(p.ball_pos[2]) + BALL.radius, *(float(v) for v in p.ball_vel)),  # type: ignore[arg-type]
            robots=robots,
            score=dict(self.referee.score),
            second_half=self.referee.second_half,
            referee=self.referee.last_command,
            phase=self.referee.phase,
        )

    def monitor_wire(self) -> dict:
        """The wire form of `monitor_frame().to_dict()`, rounded for all robots at once."""
        p = self.physics
        rows = np.round(np.concatenate((p.pose, p.vel), axis=1), 4).tolist()
        b = p.ball_pos
        ball = np.round([b[0], b[1], b[2] + BALL.radius, *p.ball_vel], 4).tolist()
        return {
            "step": self.step,
            "time": self.t,
            "ball": ball,
            "robots": [[s.team, s.number, *rows[s.index]] for s in self.slots],
            "score": dict(self.referee.score),
            "second_half": self.referee.second_half,
            "referee": self.referee.last_command,
            "phase": self.referee.phase,
        }

    def _send_monitor(self) -> None:
        if not self.subscribers:
            return
        try:
            data = self.endpoint.pack(Kind.MONITOR_FRAME, self.monitor_wire())
        except WireError as e:  # a field too crowded for one datagram: skip this frame
            log.warning("monitor frame not sent: %s", e)
            return
        for addr in list(self.subscribers):
            self.endpoint.send_to(data, addr)
        self.monitor_sent_t = self.t

    def advance(self) -> None:
        """One step of the whole simulation (also used directly by tests and benchmarks)."""
        self._apply_commands()
        prev_ball = self.physics.ball_pos[:2].copy()
        prev_pose = self.physics.pose[:, :2].copy()
        events = self.physics.step(self.dt)
        self.step += 1
        self.t = self.step * self.dt
        goal_step = any(e.kind == "goal" for e in events)
        if goal_step or self.step % self._replay_every == 0:  # before the referee places the ball afresh
            self._replay.append(self._replay_frame())
        self.ball_path += float(np.hypot(*(self.physics.ball_pos[:2] - prev_ball)))
        self.robot_path += np.hypot(*(self.physics.pose[:, :2] - prev_pose).T)
        n_cmds, second_half = len(self.referee.log), self.referee.second_half
        if self.cfg.sim.auto_referee:
            self._referee(events)
        p = self.physics
        n_goals = len(self.stats.goals)
        self.stats.step(self.t, self.dt, events, p.ball_holders(),
                        self.referee.log[n_cmds:], p.ball_vel, second_half, p.ball_pos)
        if len(self.stats.goals) > n_goals:
            self.stats.goals[-1]["replay"] = self.replay()
        if self.stats.in_play:  # robots standing still (a second and more) while the ball is in play
            v = p.vel
            still = (np.hypot(v[:, 0], v[:, 1]) < 0.03) & (np.abs(v[:, 2]) < 0.05) & p.enabled
            self._still_s = np.where(still, self._still_s + self.dt, 0.0)
            for i in np.nonzero(self._still_s > 1.0)[0].tolist():
                iv = self.stops[i]
                if iv and abs(iv[-1][1] - (self.t - self.dt)) < 1e-9:  # still standing since the last step
                    iv[-1][1] = self.t
                else:
                    iv.append([self.t - self.dt, self.t])
        self.history.append(self._snapshot())

    # -- running -----------------------------------------------------------------------------------
    async def _wait_for_players(self) -> None:
        deadline = time.monotonic() + self.cfg.sim.start_timeout_s
        while time.monotonic() < deadline and not self.stop_requested:
            robots_ok = all(s.addr is not None for s in self.slots)
            coaches_ok = not self.cfg.sim.auto_referee or self.refbox.teams_connected() >= set(TEAMS)
            if robots_ok and coaches_ok:
                return
            await asyncio.sleep(0.05)
        missing = [f"{s.team}{s.number}" for s in self.slots if s.addr is None]
        log.warning("starting without %s; coaches: %s", missing or "nobody", sorted(self.refbox.teams_connected()))

    async def run(self) -> dict:
        await self.refbox.start()
        transport, addr = await open_endpoint(self.endpoint, self.cfg.sim.host, self.cfg.sim.port)
        log.info("simulator on udp %s:%d, mode %s", addr[0], addr[1], self.mode)
        self.history.append(self._snapshot())
        await self._wait_for_players()
        if self.mode == "realtime":
            self.scheduling.start()  # the world does not wait for the robots (see RealtimeScheduling)
        self.started = True
        self.wall_start = time.monotonic()
        self.cpu_start = time.process_time()
        duration = self.cfg.game.duration_s
        end_t = None
        next_wall = time.monotonic()
        monitor_every = max(1, int(round(1.0 / (self.cfg.sim.monitor_hz * self.dt))))
        try:
            while not self.stop_requested:
                self.advance()
                self._send_frames()
                if self.step % monitor_every == 0:
                    self._send_monitor()
                ended = self.referee.phase == "ended" if self.cfg.sim.auto_referee else self.t >= duration
                if duration > 0 and end_t is None and ended:
                    end_t = self.t
                if end_t is not None and self.t >= end_t + GRACE_S:
                    break
                if self.mode == "lockstep":
                    coaches_ok = self._coaches_in_step()
                    if not (coaches_ok and self._robots_answered(self._needed_step())):
                        if not coaches_ok:
                            self.coach_waits += 1
                        self._waiting = asyncio.get_running_loop().create_future()
                        done, _ = await asyncio.wait((self._waiting,), timeout=self.cfg.sim.step_timeout_s)
                        if not done:
                            self.timeouts += 1
                        self._waiting = None
                    else:
                        await asyncio.sleep(0)
                else:
                    next_wall += self.dt
                    delay = next_wall - time.monotonic()
                    self.late_steps += delay < -self.dt
                    self.scheduling.note_cycle(delay < -self.dt)
                    if delay > 0:
                        await asyncio.sleep(delay)
                    elif delay < -1.0:
                        next_wall = time.monotonic()  # fell far behind: do not try to catch up
        finally:
            self.wall_elapsed = time.monotonic() - self.wall_start
            result = self.result()
            if self.result_path:
                Path(self.result_path).write_text(json.dumps(result, indent=1))
            transport.close()
            await self.refbox.close()
        return result

    def result(self) -> dict:
        return {
            "score": dict(self.referee.score),
            "duration_s": round(min(self.t, self.cfg.game.duration_s) if self.cfg.game.duration_s > 0 else self.t, 3),
            "simulated_s": round(self.t, 3),
            "wall_s": round(self.wall_elapsed, 3),
            "cpu_s_playing": round(time.process_time() - self.cpu_start, 3) if self.started else None,
            "speedup": round(self.t / self.wall_elapsed, 2) if self.wall_elapsed > 0 else None,
            "mode": self.mode,
            "seed": self.cfg.game.seed,
            "steps": self.step,
            "step_timeouts": self.timeouts,
            "coach_waits": self.coach_waits,
            "late_steps": self.late_steps,
            "scheduling": self.scheduling.summary(),
            "referee_commands": [c.as_dict() for c in self.referee.log],
            "ball_path_m": round(self.ball_path, 3),
            "robot_path_m": {f"{s.team}.{s.number}": round(float(self.robot_path[s.index]), 3) for s in self.slots},
            "robot_commands_received": {f"{s.team}.{s.number}": s.commands_received for s in self.slots},
            "rejected": {"total": self.endpoint.rejected.total, "by_reason": self.endpoint.rejected.by_reason},
            "stats": self.stats.as_dict(),
            "legality": self.referee.legality,
            "stopped_robot_s": {t: round(v, 2) for t, v in self.stopped_robot_s.items()},
            "robot_stops": {f"{sl.team}.{sl.number}": [[round(a, 3), round(b, 3)] for a, b in iv] for sl, iv in zip(self.slots, self.stops)},
        }

    def request_stop(self) -> None:
        self.stop_requested = True
        if self._waiting is not None and not self._waiting.done():
            self._waiting.set_result(None)


async def main_async(cfg: TribotsConfig, result_path: str | None) -> dict:
    server = SimServer(cfg, result_path)
    on_stop_signal(server.request_stop)
    return await server.run()

