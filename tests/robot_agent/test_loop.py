"""The perception-action loop of one robot, one cycle at a time, with the drivers' and coach
link's sockets replaced by recorders: components are chosen by name, every component's time is
measured, a motor command goes out per frame, the state goes to the coach at the exchange rate,
and referee commands from the coach reach the referee state."""

import pytest

from robot_agent import components
from robot_agent.loop import RobotAgent
from shared.config import TribotsConfig
from shared.messages import RefereeMsg, RoleMsg, dump
from shared.simlink import CameraTruth, MotorCommand, SensorFrame
from shared.transport import Message
from shared.wire import decode, key_bytes


def frame(step, pose=(-1.5, 0.0, 0.0)):
    t = step / 30.0
    return SensorFrame(step, t, t, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                       CameraTruth(t, pose, (1.0, 0.0, 0.11), ((-8.5, 0.0, 0.0), (3.0, 2.0, 3.1))))


@pytest.fixture
def agent():
    a = RobotAgent(TribotsConfig(), "blue", 2)
    sent = []

    class Rec:
        def sendto(self, data, addr):
            sent.append((data, addr))

        def is_closing(self):
            return False

    a.drivers.endpoint.transport = Rec()
    a.coach.link.transport = Rec()
    a.sent = sent
    return a


def motor_commands(a):
    key = key_bytes(a.cfg.sim.key)
    out = []
    for data, addr in a.sent:
        if addr == (a.cfg.sim.host, a.cfg.sim.port):
            out.append(MotorCommand.from_dict(decode(data, key).payload))
    return out


def test_components_are_chosen_by_name():
    assert "detections" in components.names("vision")
    with pytest.raises(KeyError, match="no vision implementation named 'nope'"):
        components.create("vision", "nope")


def test_a_cycle_per_frame_with_timing(agent):
    for k in range(1, 31):
        agent.cycle(frame(k))
    cmds = motor_commands(agent)
    assert [c.step for c in cmds] == list(range(1, 31))
    assert agent.stats.cycles == 30
    assert all(len(v) == 30 for v in agent.stats.component_ms.values())
    s = agent.summary()
    assert s["cycles"] == 30 and s["compute_ms_p50"] > 0
    # the decision's CPU time besides its wall time, cycle by cycle: never more than the wall
    cpu, wall = agent.stats.behavior_cpu_ms, agent.stats.component_ms["behavior"]
    assert len(cpu) == 30 and all(0.0 <= c <= w + 0.05 for c, w in zip(cpu, wall))
    assert 0.0 < s["behavior_cpu_ms"]["p50"] <= s["behavior_cpu_ms"]["p99"]


def test_state_goes_to_the_coach_at_the_exchange_rate(agent, monkeypatch):
    import shared.clock

    now = [shared.clock.time.monotonic()]
    # the wall clock stands still but for the 1/30 s each cycle advances it: a slow or busy
    # machine cannot stretch the second
    monkeypatch.setattr(shared.clock.time, "monotonic", lambda: now[0])
    agent.coach.link.peers[0].addr = ("127.0.0.1", 9)
    for k in range(1, 31):
        now[0] += 1 / 30  # a real-time second passes over 30 cycles
        agent.cycle(frame(k))
    key = key_bytes(agent.cfg.team("blue").key)
    states = [d for d, addr in agent.sent if addr == ("127.0.0.1", 9)
              if any(typ == "robot_state" for _, _, typ, _ in decode(d, key).payload["l"])]
    assert 5 <= len(states) <= 7  # 5-7 Hz (paper 3.2); the behaviour tree's structure goes besides


def test_referee_and_role_from_the_coach(agent):
    link = agent.coach.link
    link.inbox.append(Message(0, "referee", dump(RefereeMsg(index=0, command="STOP", target="both")), True, 0.0))
    link.inbox.append(Message(0, "role", dump(RoleMsg(role="defender_left", epoch=3)), True, 0.0))
    link.inbox.append(Message(0, "referee", {"index": "zero"}, True, 0.0))  # malformed: counted, dropped
    agent.cycle(frame(1))
    assert agent.referee.phase == "stopped"
    assert agent.context.role == "defender_left"
    assert agent.coach.malformed == 1
    cmd = motor_commands(agent)[-1]
    assert cmd.wheels == (0.0, 0.0, 0.0)  # stopped robots stand still


def test_stats_percentiles_match_numpy():
    import numpy as np

    from robot_agent.loop import COMPONENTS, CycleStats, _percentile

    rng = np.random.default_rng(3)
    xs = rng.exponential(1.0, 257).tolist()
    for q in (0, 1, 50, 99, 100):
        assert abs(_percentile(sorted(xs), q) - float(np.percentile(xs, q))) < 1e-12
    assert _percentile([], 50) == 0.0 and _percentile([2.0], 99) == 2.0
    st = CycleStats(1 / 30)
    for i, x in enumerate(xs):
        st.record(x / 1000.0, tuple(x / 1000.0 / len(COMPONENTS) for _ in COMPONENTS), late_s=0.05 if i == 0 else 0.0, at=100.0 + i / 30)
    s = st.summary()
    assert s["cycles"] == 257 and s["deadline_misses"] == 1 + sum(x > 1000 / 30 for x in xs)
    # when the misses were: the late first cycle, then those that overran
    assert s["miss_at"] == [round(100.0 + i / 30, 4) for i, x in enumerate(xs) if i == 0 or x > 1000 / 30]
    assert abs(s["compute_ms_p99"] - float(np.percentile(xs, 99))) < 1e-3
    assert abs(s["components_ms"]["vision"]["p50"] - float(np.percentile(xs, 50)) / len(COMPONENTS)) < 1e-3
    m = st.message({"up_sent": 1, "up_dropped": 0, "up_retransmitted": 0, "down_delivered": 2, "down_rejected": 0})
    assert abs(m.compute_ms_p50 - float(np.percentile(xs[-300:], 50))) < 1e-3


def test_a_silent_coach_leaves_the_role_then_the_fallback_rule_decides(agent, monkeypatch):
    """Robot 2 was made goalkeeper, but the coach's last team state says robot 1 keeps the goal
    too (one of them missed a change): while the coach is silent robot 2 keeps its role; after
    role_fallback_s both follow the rule (the lower number keeps the goal); the coach's next
    word counts again at once."""
    import shared.clock
    from shared.messages import MateMsg, TeamStateMsg

    now = [shared.clock.time.monotonic()]
    monkeypatch.setattr(shared.clock.time, "monotonic", lambda: now[0])
    link = agent.coach.link
    team = TeamStateMsg(time=0.0, mates=[MateMsg(number=1, x=-8, y=0, phi=0, role="goalkeeper", age=0.0),
                                         MateMsg(number=3, x=-4, y=0, phi=0, role="attacker", age=0.0)])

    def from_coach(*msgs):
        for typ, payload, reliable in msgs:
            link.inbox.append(Message(0, typ, payload, reliable, 0.0))
        link.peers[0].last_heard = agent.clock()

    from_coach(("role", dump(RoleMsg(role="goalkeeper", epoch=2)), True), ("team_state", dump(team), False))
    agent.cycle(frame(1))
    assert agent.context.role == "goalkeeper"
    for k in range(2, 60):  # two seconds of silence: the last role stands
        now[0] += 1 / 30
        agent.cycle(frame(k))
    assert agent.context.role == "goalkeeper" and agent.role_fallback_cycles == 0
    for k in range(60, 100):  # past role_fallback_s (3 s): robot 1 keeps the goal, robot 2 defends
        now[0] += 1 / 30
        agent.cycle(frame(k))
    assert agent.context.role == "defender" and agent.role_fallback_cycles > 0
    now[0] += 1 / 30
    from_coach(("team_state", dump(team), False))  # the coach speaks again: its role counts
    agent.cycle(frame(100))
    assert agent.context.role == "goalkeeper"


def test_strategy_parameters_from_the_coach_reach_the_behaviour_and_their_version_goes_back(agent):
    from shared.messages import StrategyMsg, parse

    link = agent.coach.link
    link.peers[0].addr = ("127.0.0.1", 9)
    params = {"pass_readiness": 0.9, "aggressiveness": 0.2, "defensive_line": -4.0, "set_piece_distance": 2.5,
              "kick_speed": 6.0, "formation": "defensive"}
    link.inbox.append(Message(0, "strategy", dump(StrategyMsg(params=params, version=3)), True, 0.0))
    agent.cycle(frame(1))
    assert agent.context.strategy == params
    key = key_bytes(agent.cfg.team("blue").key)
    states = [parse(t, p) for d, a in agent.sent if a == ("127.0.0.1", 9) for _, _, t, p in decode(d, key).payload["l"] if t == "robot_state"]
    assert states and states[-1].strategy_version == 3


def test_with_the_coach_silent_a_set_piece_without_start_is_played_on(agent, monkeypatch):
    import shared.clock

    now = [shared.clock.time.monotonic()]
    monkeypatch.setattr(shared.clock.time, "monotonic", lambda: now[0])
    link = agent.coach.link
    link.inbox.append(Message(0, "referee", dump(RefereeMsg(index=0, command="THROWIN", target="own")), True, 0.0))
    link.peers[0].last_heard = agent.clock()
    agent.cycle(frame(1))
    assert agent.referee.phase == "pre_set_piece"
    for k in range(2, 150):  # five seconds: the START may still come
        now[0] += 1 / 30
        agent.cycle(frame(k))
    assert agent.referee.phase == "pre_set_piece"
    for k in range(150, 200):  # past assume_start_s (6 s) with the coach silent: play on
        now[0] += 1 / 30
        agent.cycle(frame(k))
    assert agent.referee.phase in ("set_piece", "running") and agent.summary()["assumed_starts"] == 1


def test_state_message_percentiles_cover_the_recent_cycles():
    import numpy as np

    from robot_agent.loop import COMPONENTS, CycleStats

    xs = np.random.default_rng(4).exponential(1.0, 2 * CycleStats.RECENT + 17).tolist()
    st = CycleStats(1 / 30)
    for x in xs:
        st.record(x / 1000.0, tuple(0.0 for _ in COMPONENTS))
    m = st.message({})
    recent = xs[-CycleStats.RECENT :]
    assert abs(m.compute_ms_p50 - float(np.percentile(recent, 50))) < 1e-3
    assert abs(m.compute_ms_p99 - float(np.percentile(recent, 99))) < 1e-3


def test_robots_of_a_game_spread_their_cycles_over_the_period():
    cfg = TribotsConfig()
    phases = sorted(RobotAgent(cfg, team, n).cycle_phase() for team in ("blue", "yellow") for n in range(1, cfg.game.team_size + 1))
    period = cfg.robot.period_s
    gaps = [b - a for a, b in zip(phases, phases[1:])] + [phases[0] + period - phases[-1]]
    assert len(phases) == 2 * cfg.game.team_size
    assert min(gaps) == pytest.approx(period / len(phases))
    assert max(gaps) == pytest.approx(period / len(phases))


def test_real_time_cycles_start_on_the_robots_phase_and_keep_it_after_an_overrun(agent, monkeypatch):
    import asyncio

    import robot_agent.loop as loop_mod

    clock = [1000.0123]  # a fake monotonic clock that sleeping advances exactly
    starts = []

    async def sleep(d):
        clock[0] += d

    def take():
        starts.append(clock[0])
        if len(starts) == 3:
            clock[0] += 2.5 * agent.period  # a cycle that overran its period twice over
        if len(starts) == 6:
            agent.request_stop()
        return None

    monkeypatch.setattr(loop_mod.time, "monotonic", lambda: clock[0])
    monkeypatch.setattr(loop_mod.asyncio, "sleep", sleep)
    monkeypatch.setattr(agent.drivers, "take", take)
    monkeypatch.setattr(agent.coach, "tick", lambda: None)
    asyncio.run(agent._run_realtime())
    phase, period = agent.cycle_phase(), agent.period
    assert phase > 0.0  # blue 2 is not the first slot
    assert starts[0] >= 1000.0123
    on_phase = [(t - phase) / period == pytest.approx(round((t - phase) / period), abs=1e-6) for t in starts]
    # the cycle after the overrun starts at once, late, on the newest frame; the next is back
    # on the robot's phase, the cycles the overrun covered skipped
    assert on_phase == [True, True, True, False, True, True]
    steps = [(b - a) / period for a, b in zip(starts, starts[1:])]
    assert steps == pytest.approx([1.0, 1.0, 2.5, 0.5, 1.0])
