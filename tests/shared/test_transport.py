"""Reliable and latest-value delivery over loopback UDP, with the impairment layer in between."""

import asyncio
import socket

from shared.impairment import ImpairmentConfig
from shared.transport import LinkEndpoint, open_endpoint
from shared.wire import Kind, encode

KEY = b"team-key"


class FakeClock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


async def pair(imp_up=None, imp_down=None):
    clock = FakeClock()
    coach = LinkEndpoint(KEY, 0, clock, accepted_senders=range(1, 16), seed=1)
    robot = LinkEndpoint(KEY, 3, clock, accepted_senders=range(0, 1), seed=2)
    ct, caddr = await open_endpoint(coach, "127.0.0.1", 0)
    rt, raddr = await open_endpoint(robot, "127.0.0.1", 0)
    robot.add_peer(0, caddr, imp_up)
    coach.add_peer(3, None, imp_down)
    return clock, coach, robot, (ct, rt), raddr


async def run_for(clock, eps, seconds, dt=0.01):
    for _ in range(int(seconds / dt)):
        clock.t += dt
        for e in eps:
            e.tick()
        await asyncio.sleep(0.001)


async def test_reliable_exactly_once_in_order_under_loss_duplication_reordering():
    bad = ImpairmentConfig(loss=0.3, duplicate=0.2, delay_ms=40, jitter_ms=30)
    clock, coach, robot, ts, _ = await pair(bad, bad)
    try:
        robot.send_latest(0, "state", "robot_state", {"hello": 1})  # the coach learns the address
        await run_for(clock, [coach, robot], 0.3)
        handles = []
        for i in range(60):
            handles.append(coach.send_reliable(3, "referee", {"i": i}))
            await run_for(clock, [coach, robot], 0.02)
        await run_for(clock, [coach, robot], 3.0)
        got = [m.payload["i"] for m in robot.inbox if m.type == "referee"]
        assert got == list(range(60))
        assert all(h.acked for h in handles)  # each message's record says it arrived
        c = coach.peers[3].counters
        assert c.retransmitted > 0 and c.dropped_by_impairment > 0
        assert not coach.peers[3].unacked
    finally:
        for t in ts:
            t.close()


async def test_reliable_queued_until_peer_is_heard():
    clock, coach, robot, ts, _ = await pair()
    try:
        coach.send_reliable(3, "referee", {"i": 0})
        await run_for(clock, [coach, robot], 0.2)
        assert not robot.inbox
        robot.send_latest(0, "state", "robot_state", {})
        await run_for(clock, [coach, robot], 0.3)
        assert [m.payload for m in robot.inbox] == [{"i": 0}]
    finally:
        for t in ts:
            t.close()


async def test_latest_value_never_goes_back():
    clock, coach, robot, ts, _ = await pair(ImpairmentConfig(delay_ms=50, jitter_ms=40))
    try:
        for i in range(100):
            robot.send_latest(0, "state", "robot_state", {"i": i})
            await run_for(clock, [coach, robot], 0.01)
        await run_for(clock, [coach, robot], 1.0)
        got = [m.payload["i"] for m in coach.inbox]
        assert got == sorted(got) and len(set(got)) == len(got)
        assert coach.peers[3].counters.latest_superseded > 0
        assert robot.peers[0].counters.retransmitted == 0
    finally:
        for t in ts:
            t.close()


async def test_forged_replayed_malformed_are_counted_not_raised():
    clock, coach, robot, ts, raddr = await pair()
    try:
        robot.send_latest(0, "state", "robot_state", {"i": 1})
        await run_for(clock, [coach, robot], 0.1)
        caddr = robot.peers[0].addr
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        good = encode(Kind.COACH_LINK, 3, 5, 1, 0.0, {"l": [["state", 1, "robot_state", {}]]}, KEY)
        s.sendto(good, caddr)
        s.sendto(good, caddr)  # replay
        s.sendto(encode(Kind.COACH_LINK, 3, 5, 2, 0.0, {}, b"wrong-key"), caddr)  # forged
        s.sendto(b"\x00" * 30, caddr)  # garbage
        s.sendto(encode(Kind.COACH_LINK, 3, 5, 3, 0.0, {"r": "nonsense"}, KEY), caddr)  # bad envelope
        s.sendto(encode(Kind.COACH_LINK, 99, 5, 1, 0.0, {}, KEY), caddr)  # not a robot of the team
        s.close()
        await run_for(clock, [coach, robot], 0.2)
        r = coach.rejected.by_reason
        assert r.get("replayed") == 1 and r.get("forged") == 1 and r.get("malformed") == 2 and r.get("unknown_sender") == 1
        # and the link still works
        robot.send_latest(0, "state", "robot_state", {"i": 2})
        await run_for(clock, [coach, robot], 0.1)
        assert coach.inbox[-1].payload == {"i": 2}
    finally:
        for t in ts:
            t.close()


async def test_large_batches_are_split_into_datagrams():
    clock, coach, robot, ts, _ = await pair()
    try:
        robot.send_latest(0, "state", "robot_state", {})
        await run_for(clock, [coach, robot], 0.1)
        for i in range(40):
            coach.send_reliable(3, "text", {"text": "x" * 100, "i": i}, flush=False)
        coach.flush(3)
        await run_for(clock, [coach, robot], 0.5)
        assert [m.payload["i"] for m in robot.inbox] == list(range(40))
        assert coach.peers[3].counters.sent >= 4
    finally:
        for t in ts:
            t.close()


async def test_a_restarted_coach_gets_the_robots_reliable_messages_again():
    """The robot's reliable ids went on from where the old coach acked them; the new coach
    answers ids numbered for its predecessor, the robot learns the new boot and numbers what it
    still owes afresh from 0."""
    clock, coach, robot, ts, raddr = await pair()
    try:
        for i in range(5):
            robot.send_reliable(0, "text", {"i": i})
        await run_for(clock, [coach, robot], 0.3)
        assert [m.payload["i"] for m in coach.inbox] == list(range(5))
        caddr = ts[0].get_extra_info("sockname")
        ts[0].close()  # the coach process ends ...
        await asyncio.sleep(0.05)
        coach2 = LinkEndpoint(KEY, 0, clock, accepted_senders=range(1, 16), seed=1)
        ct2, _ = await open_endpoint(coach2, "127.0.0.1", caddr[1])  # ... and starts again on its port
        coach2.add_peer(3, None)
        ts = (ct2, ts[1])
        for i in range(5, 9):
            robot.send_reliable(0, "text", {"i": i})
            await run_for(clock, [coach2, robot], 0.05)
        await run_for(clock, [coach2, robot], 1.0)
        assert [m.payload["i"] for m in coach2.inbox if m.type == "text"] == [5, 6, 7, 8]
        assert robot.peers[0].counters.peer_restarts == 1 and coach2.peers[3].counters.reliable_stale > 0
        assert not robot.peers[0].unacked
    finally:
        for t in ts:
            t.close()


async def test_a_restarted_robot_gets_the_coachs_reliable_messages_again():
    clock, coach, robot, ts, raddr = await pair()
    try:
        robot.send_latest(0, "state", "robot_state", {})
        await run_for(clock, [coach, robot], 0.2)
        for i in range(4):
            coach.send_reliable(3, "referee", {"i": i})
        await run_for(clock, [coach, robot], 0.3)
        assert [m.payload["i"] for m in robot.inbox] == list(range(4))
        ts[1].close()  # the robot restarts on the same port
        await asyncio.sleep(0.05)
        robot2 = LinkEndpoint(KEY, 3, clock, accepted_senders=range(0, 1), seed=2)
        rt2, _ = await open_endpoint(robot2, "127.0.0.1", raddr[1])
        robot2.add_peer(0, ts[0].get_extra_info("sockname"))
        ts = (ts[0], rt2)
        # numbered 4 for the robot that was: the new one answers, the coach numbers it afresh
        coach.send_reliable(3, "referee", {"i": 4})
        await run_for(clock, [coach, robot2], 0.3)
        coach.send_reliable(3, "referee", {"i": 5})
        await run_for(clock, [coach, robot2], 1.0)
        assert [m.payload["i"] for m in robot2.inbox if m.type == "referee"] == [4, 5]
        assert coach.peers[3].counters.peer_restarts == 1
    finally:
        for t in ts:
            t.close()


async def test_urgent_reliable_messages_arrive_soon_under_loss():
    """A message sent with a short first timeout (the coach's referee commands) reaches the
    robot within a few tenths of a second at 30 % loss in both directions (seeded)."""
    lossy = ImpairmentConfig(loss=0.3)
    clock, coach, robot, ts, _ = await pair(lossy, lossy)
    try:
        robot.send_latest(0, "state", "robot_state", {})
        await run_for(clock, [coach, robot], 0.3)
        while not coach.peers[3].addr:  # the coach has heard the robot (its first state may be lost)
            robot.send_latest(0, "state", "robot_state", {})
            await run_for(clock, [coach, robot], 0.1)
        delays = []
        for i in range(40):
            before = len(robot.inbox)
            sent = clock.t
            coach.send_reliable(3, "referee", {"i": i}, rto=0.03)
            while len(robot.inbox) == before and clock.t - sent < 3.0:
                await run_for(clock, [coach, robot], 0.01)
            delays.append(clock.t - sent)
            await run_for(clock, [coach, robot], 0.2)
        delays.sort()
        assert delays[int(0.95 * len(delays))] < 0.3, delays
    finally:
        for t in ts:
            t.close()


async def test_the_receiver_measures_the_senders_loss_from_gaps_in_its_numbers():
    # 40 % loss and 30 % duplicates on the way up: the coach's estimate of the robot's loss
    # follows what the impairment dropped, and duplicates (refused by the replay window) do not
    # count as arrivals
    clock, coach, robot, ts, _ = await pair(ImpairmentConfig(loss=0.4, duplicate=0.3), None)
    try:
        for i in range(200):
            robot.send_latest(0, "state", "robot_state", {"i": i})
            await run_for(clock, [coach, robot], 0.01, dt=0.01)
        await run_for(clock, [coach, robot], 0.1)
        c = robot.peers[0].counters
        truth = c.dropped_by_impairment / c.sent
        loss = coach.peers[3].rx_loss()
        assert loss is not None and abs(loss - truth) < 0.12 and 0.25 < loss < 0.55, (loss, truth)
    finally:
        for t in ts:
            t.close()


async def test_no_loss_measured_on_a_perfect_link_or_before_enough_datagrams():
    clock, coach, robot, ts, _ = await pair()
    try:
        robot.send_latest(0, "state", "robot_state", {"i": 0})
        await run_for(clock, [coach, robot], 0.05)
        assert coach.peers[3].rx_loss() is None  # too few numbers to say
        for i in range(60):
            robot.send_latest(0, "state", "robot_state", {"i": i})
            await run_for(clock, [coach, robot], 0.01, dt=0.01)
        await run_for(clock, [coach, robot], 0.1)
        assert coach.peers[3].rx_loss() == 0.0
    finally:
        for t in ts:
            t.close()


def test_a_steady_message_is_retransmitted_at_its_first_timeout_before_any_backoff():
    clock = FakeClock()
    coach = LinkEndpoint(KEY, 0, clock, accepted_senders=range(1, 16), seed=1)
    coach.add_peer(3, ("127.0.0.1", 9))  # a peer that never answers (no transport: nothing leaves)
    steady = coach.send_reliable(3, "referee", {"i": 0}, rto=0.03, steady=7)
    plain = coach.send_reliable(3, "role", {"i": 1}, rto=0.03)
    sent = {"steady": [], "plain": []}
    for k in range(1, 41):  # 0.4 s in 10 ms ticks
        clock.t = k * 0.01
        before = (steady.tries, plain.tries)
        coach.tick()
        if steady.tries > before[0]:
            sent["steady"].append(round(clock.t, 2))
        if plain.tries > before[1]:
            sent["plain"].append(round(clock.t, 2))
    # the first retransmission and seven more every 30 ms (nine tries in all), then the backoff
    assert sent["steady"][:8] == [0.03, 0.06, 0.09, 0.12, 0.15, 0.18, 0.21, 0.24] and sent["steady"][8] > 0.28
    # with no steady ones the timeout grows from the first retransmission on
    assert sent["plain"][:3] == [0.03, 0.08, 0.15]


def test_latency_quantiles_follow_the_window():
    import math
    import random

    from shared.transport import LatencyRecord

    rng = random.Random(5)
    rec = LatencyRecord(window=50)
    assert rec.ms_pair(0.5, 0.99) == (None, None)
    for _ in range(300):
        rec.add(rng.choice([0.001, 0.01, 0.1]) * rng.random())
        xs = sorted(rec.recent)
        for q in (0.0, 0.5, 0.99, 1.0):
            assert rec.ms(q) == round(1000.0 * xs[min(len(xs) - 1, max(0, math.ceil(q * len(xs)) - 1))], 2)
    every = sorted(rec.all)
    assert rec.ms(0.5, whole_run=True) == round(1000.0 * every[149], 2)
