"""The simulator process's step protocol with fake drivers on loopback: lock-step waits for the
answers, sensor frames carry latency and the team frame, commands take effect after the actuator
latency, and bad datagrams are counted, not raised."""

import asyncio
import math
import socket

import pytest

from shared.config import TribotsConfig
from shared.kinematics import KINEMATICS
from shared.simlink import MotorCommand, SensorFrame
from shared.transport import SecureEndpoint, open_endpoint
from shared.wire import Kind, encode, key_bytes
from sim.server import SimServer


class FakeDrivers(SecureEndpoint):
    def __init__(self, team, number, key, sim_addr, forward=0.0):
        super().__init__(key, (0 if team == "blue" else 16) + number, lambda: 0.0, accepted_senders=range(0, 1))
        self.team, self.number, self.sim_addr, self.forward = team, number, sim_addr, forward
        self.frames = []

    def on_datagram(self, dg, addr):
        f = SensorFrame.from_dict(dg.payload)
        self.frames.append(f)
        self.answer(f.step)

    def answer(self, step):
        wheels = KINEMATICS.inverse(self.forward, 0.0, 0.0)
        cmd = MotorCommand(self.team, self.number, step, "speed", wheels)
        self.send_to(self.pack(Kind.MOTOR_COMMAND, cmd.to_dict()), self.sim_addr)


def config(mode="lockstep", duration=2.0):
    cfg = TribotsConfig()
    d = cfg.model_dump()
    d["game"].update(team_size=1, mode=mode, duration_s=duration, seed=5)
    d["sim"].update(port=0, refbox_port=0, auto_referee=False, start_timeout_s=10.0)
    return TribotsConfig.model_validate(d)


async def start_server(cfg):
    """The simulator running on a free port: (server, its task, its address)."""
    server = SimServer(cfg)
    task = asyncio.create_task(server.run())
    for _ in range(200):
        if server.endpoint.transport is not None:
            break
        await asyncio.sleep(0.01)
    return server, task, server.endpoint.transport.get_extra_info("sockname")[:2]


async def open_fakes(cfg, sim_addr, forward):
    """Fake drivers of robot 1 of each team, said hello: (fakes, their transports)."""
    fakes = [FakeDrivers(t, 1, key_bytes(cfg.sim.key), sim_addr, forward) for t in ("blue", "yellow")]
    transports = []
    for f in fakes:
        tr, _ = await open_endpoint(f, "127.0.0.1", 0)
        transports.append(tr)
        f.answer(-1)  # hello
    return fakes, transports


async def run_with_fakes(cfg, forward=1.0):
    server, task, sim_addr = await start_server(cfg)
    fakes, transports = await open_fakes(cfg, sim_addr, forward)
    # a stranger sends garbage and a forged command
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.sendto(b"garbage" * 5, sim_addr)
    s.sendto(encode(Kind.MOTOR_COMMAND, 1, 1, 1, 0.0, MotorCommand("blue", 1, 0).to_dict(), b"wrong"), sim_addr)
    s.close()
    result = await asyncio.wait_for(task, 60)
    for tr in transports:
        tr.close()
    return server, fakes, result


async def test_lockstep_steps_with_the_answers_and_ends():
    cfg = config()
    server, fakes, result = await run_with_fakes(cfg)
    steps = result["steps"]
    assert steps >= int(2.0 / cfg.sim.step_s)
    for f in fakes:
        got = [fr.step for fr in f.frames]
        assert got == sorted(got) and len(got) >= steps - 2
    assert result["step_timeouts"] <= 2
    assert result["rejected"]["total"] == 2


async def test_frames_carry_latency_and_the_team_frame():
    cfg = config()
    server, fakes, result = await run_with_fakes(cfg, forward=1.0)
    blue, yellow = fakes
    f = blue.frames[-1]
    # the blue goal is behind blue in the first half, the yellow one behind yellow
    assert f.camera.own_goal_blue is True and yellow.frames[-1].camera.own_goal_blue is False
    assert f.time - f.camera.capture_time == pytest.approx(cfg.sim.camera_latency_s, abs=cfg.sim.step_s)
    assert f.time - f.encoder_time == pytest.approx(cfg.sim.encoder_latency_s, abs=cfg.sim.step_s)
    # both robots drove forward, towards the opponent: in their own team frames x grew
    for fk in fakes:
        x0 = fk.frames[0].camera.pose[0]
        x1 = fk.frames[-1].camera.pose[0]
        assert x1 - x0 > 0.5
    # the team frames are rotated by 180 degrees against each other: the ball's x flips sign
    # (the ball lies still at the centre, so compare where each sees the other robot)
    yb = yellow.frames[-1].camera
    bb = blue.frames[-1].camera
    assert bb.robots[0][0] == pytest.approx(-yb.pose[0], abs=0.05)
    # the robot accelerates only after the actuator latency
    moving = [fr for fr in blue.frames if abs(fr.wheel_speed[0]) > 1.0]
    assert moving and moving[0].time >= cfg.sim.actuator_latency_s + cfg.sim.encoder_latency_s


class LaggingDrivers(FakeDrivers):
    """Answers frame k only when frame k + lag has arrived, and records how far the simulator
    ran ahead of its answers."""

    def __init__(self, *a, lag, **kw):
        super().__init__(*a, **kw)
        self.lag, self.answered, self.ahead = lag, -1, []

    def on_datagram(self, dg, addr):
        f = SensorFrame.from_dict(dg.payload)
        self.frames.append(f)
        self.ahead.append(f.step - self.answered)
        if len(self.frames) > self.lag:
            self.answered = self.frames[-1 - self.lag].step
            self.answer(self.answered)


def with_lookahead(cfg, n):
    d = cfg.model_dump()
    d["sim"]["lockstep_lookahead"] = n
    return TribotsConfig.model_validate(d)


async def test_lookahead_keeps_the_game_the_same():
    """Commands act one actuator latency after the frame they answer, so the simulator may run
    ahead of the robots by that much: the trajectories are the same as with no lookahead."""
    runs = []
    for n in (0, 3):
        server, fakes, result = await run_with_fakes(with_lookahead(config(duration=1.5), n), forward=1.5)
        assert server.lookahead == n and result["step_timeouts"] <= 2
        runs.append({fr.step: fr.camera.pose for fr in fakes[0].frames})
    common = sorted(set(runs[0]) & set(runs[1]))
    assert len(common) > 30
    assert any(runs[0][k][0] != runs[0][common[0]][0] for k in common)  # it moved
    assert all(runs[0][k] == runs[1][k] for k in common)


async def test_lookahead_lets_slow_answers_through_without_stalling():
    cfg = with_lookahead(config(duration=1.5), 3)
    server = SimServer(cfg)
    task = asyncio.create_task(server.run())
    while server.endpoint.transport is None:
        await asyncio.sleep(0.01)
    sim_addr = server.endpoint.transport.get_extra_info("sockname")[:2]
    key = key_bytes(cfg.sim.key)
    fakes = [LaggingDrivers(t, 1, key, sim_addr, forward=1.0, lag=2) for t in ("blue", "yellow")]
    trs = []
    for f in fakes:
        tr, _ = await open_endpoint(f, "127.0.0.1", 0)
        trs.append(tr)
        f.answer(-1)
    result = await asyncio.wait_for(task, 60)
    for tr in trs:
        tr.close()
    # answering two frames late costs nothing with a lookahead of three ...
    assert result["step_timeouts"] <= 2
    # ... and the simulator never ran more than the lookahead ahead of the newest answer
    for f in fakes:
        assert max(f.ahead[5:]) <= cfg.sim.lockstep_lookahead + 1
    # a lookahead beyond the actuator latency is capped
    d = cfg.model_dump()
    d["sim"].update(actuator_latency_s=0.034, lockstep_lookahead=5)
    assert SimServer(TribotsConfig.model_validate(d)).lookahead == 2


def test_monitor_wire_form_is_the_frame_rounded():
    from shared.simlink import MonitorFrame

    server = SimServer(config())
    server.physics.place_ball(1.23456, -2.5, 0.3, 1.0, 0.5, 2.0)
    for _ in range(3):
        server.advance()
    wire = server.monitor_wire()
    assert wire == server.monitor_frame().to_dict()
    back = MonitorFrame.from_dict(wire)
    assert back.ball[0] == pytest.approx(server.physics.ball_pos[0], abs=1e-4)
    assert [(r.team, r.number) for r in back.robots] == [("blue", 1), ("yellow", 1)]


class LaggingCoach(SecureEndpoint):
    """Subscribes to the truth stream and reports each frame handled `delay` wall seconds after
    it arrived (a coach the operating system runs late); records how far ahead of its newest
    report each frame is."""

    def __init__(self, key, sim_addr, delay):
        super().__init__(key, 40, lambda: 0.0, accepted_senders=range(0, 1))
        self.sim_addr, self.delay = sim_addr, delay
        self.reported, self.ahead = None, []

    def subscribe(self, t=None):
        payload = {"team": "blue"} if t is None else {"team": "blue", "t": t}
        if t is not None:
            self.reported = t
        self.send_to(self.pack(Kind.MONITOR_SUBSCRIBE, payload), self.sim_addr)

    def on_datagram(self, dg, addr):
        from shared.simlink import MonitorFrame

        t = MonitorFrame.from_dict(dg.payload).time
        if self.reported is not None:
            self.ahead.append(t - self.reported)
        asyncio.get_running_loop().call_later(self.delay, self.subscribe, t)


async def test_lockstep_keeps_within_the_slack_of_a_late_coach():
    cfg = config(duration=3.0)
    d = cfg.model_dump()
    d["sim"]["lockstep_coach_slack_s"] = 0.1
    cfg = TribotsConfig.model_validate(d)
    server, task, sim_addr = await start_server(cfg)
    coach = LaggingCoach(key_bytes(cfg.sim.key), sim_addr, delay=0.05)  # 50 ms (wall) late with every report
    ctr, _ = await open_endpoint(coach, "127.0.0.1", 0)
    coach.subscribe()
    _, transports = await open_fakes(cfg, sim_addr, 0.0)
    transports.append(ctr)
    result = await asyncio.wait_for(task, 60)
    for tr in transports:
        tr.close()
    assert result["steps"] >= int(3.0 / cfg.sim.step_s) and result["coach_waits"] > 0
    # the sim waited for the coach: no frame ran more than the slack (and the step it checks
    # before) ahead of what the coach had reported handled; free, at the speed of the fake
    # drivers, it would have run seconds ahead
    assert result["step_timeouts"] == 0
    assert coach.ahead and max(coach.ahead) <= 0.1 + cfg.sim.step_s + 1e-6, max(coach.ahead)


def test_robots_standing_in_play_are_logged_as_intervals_that_add_up_to_the_stopped_time():
    server = SimServer(config(duration=0.0))
    server.stats.in_play = True  # the ball in play; nobody drives
    for _ in range(60):  # two seconds
        server.advance()
    server.stats.in_play = False  # the ball goes out: the stand-still ends here
    server.advance()
    stops = server.result()["robot_stops"]
    assert set(stops) == {"blue.1", "yellow.1"}
    for team in ("blue", "yellow"):
        (a, b), = stops[f"{team}.1"]
        assert a == pytest.approx(1.0 + server.dt, abs=server.dt + 1e-6) and b == pytest.approx(2.0, abs=1e-6)
        assert b - a == pytest.approx(server.stopped_robot_s[team], abs=1e-6)
