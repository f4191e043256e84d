"""The impairment model stage by stage (shared/impairment.py): statistics over many datagrams
with fixed seeds, within tolerances; then the hooks in the transport (link clock, counters,
one-way latency)."""

from __future__ import annotations

import asyncio
import math
import statistics

import pytest
from pydantic import ValidationError

from shared.clock import FollowClock
from shared.impairment import Impairment, ImpairmentConfig
from shared.transport import LinkEndpoint, clock_bases, open_endpoint

N = 20_000
DT = 0.001  # one datagram a millisecond


def run(cfg: ImpairmentConfig, n: int = N, dt: float = DT, seed: int = 7, size: int = 4) -> tuple[Impairment, list[tuple[float, int]]]:
    """Submit datagrams 0..n-1 every `dt`; (arrival time, number) of everything that came out."""
    imp = Impairment(cfg, seed=seed)
    out: list[tuple[float, int]] = []
    for i in range(n):
        t = i * dt
        data = i.to_bytes(4, "big") + bytes(size - 4)
        out += [(t, int.from_bytes(d[:4], "big")) for d in imp.submit(t, data)]
        out += [(t, int.from_bytes(d[:4], "big")) for d in imp.due(t)]
    i = n
    while imp.queue:  # the timer goes on until the last delayed datagram is out
        t = i * dt
        out += [(t, int.from_bytes(d[:4], "big")) for d in imp.due(t)]
        i += 1
    return imp, out


def delays(out: list[tuple[float, int]], dt: float = DT) -> list[float]:
    return [t - i * dt for t, i in out]


# -- loss --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("p", [0.05, 0.3, 0.7])
def test_independent_loss_has_its_rate(p: float) -> None:
    imp, out = run(ImpairmentConfig(loss=p))
    share = imp.stats.dropped / N
    assert abs(share - p) < 4 * math.sqrt(p * (1 - p) / N)
    assert imp.stats.lost == imp.stats.dropped and len(out) == N - imp.stats.dropped


def test_gilbert_elliott_bad_share_and_burst_length() -> None:
    p, r = 0.01, 0.1  # bad state 1/11 of the time, bursts of 10 datagrams on average
    imp, out = run(ImpairmentConfig(burst_p=p, burst_r=r, burst_loss=1.0), n=100_000)
    got = {i for _, i in out}
    lost = [i not in got for i in range(100_000)]
    runs = sum(1 for i in range(100_000) if lost[i] and (i == 0 or not lost[i - 1]))
    share = sum(lost) / 100_000
    assert abs(share - p / (p + r)) < 0.02, share
    assert 7.0 < sum(lost) / runs < 13.0  # mean run length 1 / r


def test_gilbert_elliott_good_state_loses_at_loss() -> None:
    imp, _ = run(ImpairmentConfig(loss=0.1, burst_p=0.0))
    assert abs(imp.stats.dropped / N - 0.1) < 0.01
    imp, _ = run(ImpairmentConfig(loss=0.0, burst_p=0.05, burst_r=0.05, burst_loss=0.5))
    assert abs(imp.stats.dropped / N - 0.25) < 0.04  # half the time bad, half lost there


# -- delay and jitter --------------------------------------------------------------------------------


@pytest.mark.parametrize("dist", ["normal", "uniform", "exponential"])
def test_jitter_distributions_have_their_mean_and_deviation(dist: str) -> None:
    _, out = run(ImpairmentConfig(delay_ms=200.0, jitter_ms=30.0, jitter_distribution=dist))
    d = [x * 1000.0 for x in delays(out)]
    assert len(d) == N
    mean, sd = statistics.fmean(d), statistics.pstdev(d)
    expected_mean = 230.0 if dist == "exponential" else 200.0
    # the owner's timer quantises to 1 ms here
    assert abs(mean - expected_mean) < 2.0, mean
    assert abs(sd - 30.0) < 2.0, sd
    if dist == "uniform":
        assert min(d) >= 200.0 - math.sqrt(3) * 30.0 - 1.0 and max(d) <= 200.0 + math.sqrt(3) * 30.0 + 1.0
    if dist == "exponential":
        assert min(d) >= 200.0 - 1e-6  # never earlier than the delay
        assert statistics.median(d) < mean  # the long tail


def test_delay_is_truncated_at_zero() -> None:
    _, out = run(ImpairmentConfig(delay_ms=0.0, jitter_ms=20.0))
    d = delays(out)
    assert min(d) >= 0.0
    assert sum(1 for x in d if x == 0.0) > 0.4 * N  # half the normal draws are below zero


def test_constant_delay_keeps_the_order() -> None:
    _, out = run(ImpairmentConfig(delay_ms=50.0))
    assert [i for _, i in out] == list(range(N))
    assert all(abs(x - 0.05) < 1.5e-3 for x in delays(out))


# -- duplication and reordering ---------------------------------------------------------------------


def test_duplication_rate() -> None:
    imp, out = run(ImpairmentConfig(duplicate=0.2))
    assert abs(imp.stats.duplicated / N - 0.2) < 0.015
    assert len(out) == N + imp.stats.duplicated


def test_reordering_holds_back_a_share_and_later_ones_overtake() -> None:
    imp, out = run(ImpairmentConfig(reorder=0.1, reorder_ms=20.0))
    assert abs(imp.stats.reordered / N - 0.1) < 0.01
    order = [i for _, i in out]
    assert sorted(order) == list(range(N))
    # a held-back datagram arrives 20 ms late: about 20 later ones overtake it
    late = [x for x in delays(out) if x > 0.01]
    assert len(late) == imp.stats.reordered and all(abs(x - 0.02) < 1.5e-3 for x in late)
    overtaken = sum(1 for a, b in zip(order, order[1:]) if b < a)
    assert overtaken == pytest.approx(imp.stats.reordered, rel=0.15)


# -- outages ------------------------------------------------------------------------------------------


def test_configured_outage_cuts_its_window() -> None:
    imp, out = run(ImpairmentConfig(outage_start_s=1.0, outage_s=2.5), n=5000)
    got = {i for _, i in out}
    assert got == set(range(1000)) | set(range(3500, 5000))
    assert imp.stats.outage_dropped == 2500 == imp.stats.dropped


def test_outage_now_for_seconds() -> None:
    imp = Impairment(ImpairmentConfig(), seed=1)
    assert imp.submit(10.0, b"a") == [b"a"]
    imp.cut(10.0, 5.0)  # "outage now for 5 s" at t = 10
    assert imp.in_outage(10.0) and imp.outage_remaining(12.0) == pytest.approx(3.0)
    assert imp.submit(12.0, b"b") == [] and imp.submit(14.999, b"c") == []
    assert imp.submit(15.0, b"d") == [b"d"] and imp.outage_remaining(15.0) == 0.0
    imp.cut(20.0, 5.0)
    imp.cut(21.0, 0.0)  # ended early
    assert imp.submit(21.0, b"e") == [b"e"]
    assert imp.stats.outage_dropped == 2


def test_datagrams_in_flight_survive_a_cut() -> None:
    imp = Impairment(ImpairmentConfig(delay_ms=100.0), seed=1)
    assert imp.submit(0.0, b"x") == []
    imp.cut(0.01, 1.0)
    assert imp.due(0.1) == [b"x"]


# -- rate limit ---------------------------------------------------------------------------------------


def test_rate_limit_in_datagrams_per_second() -> None:
    # 1000 offered a second for 10 s through 50/s with a bucket of 0.2 s (10 datagrams)
    imp, out = run(ImpairmentConfig(rate_pps=50.0, rate_burst_s=0.2), n=10_000)
    assert len(out) == pytest.approx(50 * 10 + 10, abs=2)
    assert imp.stats.rate_limited == 10_000 - len(out)
    assert imp.stats.dropped == 0  # counted apart from the losses


def test_rate_limit_in_bytes_per_second() -> None:
    # 100-byte datagrams every ms (100 kB/s offered) through 20 kB/s
    imp, out = run(ImpairmentConfig(rate_bytes_s=20_000.0, rate_burst_s=0.1), n=5000, size=100)
    assert len(out) == pytest.approx(5 * 200 + 20, abs=2)
    assert imp.stats.rate_limited == 5000 - len(out)


def test_rate_limit_below_the_offered_load_passes_everything() -> None:
    imp, out = run(ImpairmentConfig(rate_pps=2000.0, rate_bytes_s=1e6), n=3000, size=200)
    assert len(out) == 3000 and imp.stats.rate_limited == 0


def test_a_datagram_refused_by_one_bucket_costs_the_other_nothing() -> None:
    imp = Impairment(ImpairmentConfig(rate_pps=1.0, rate_bytes_s=100.0, rate_burst_s=1.0), seed=1)
    assert imp.submit(0.0, bytes(100)) != []  # both buckets full: 1 datagram, 100 bytes
    assert imp.submit(0.5, bytes(10)) == []  # no datagram token yet: the byte bucket keeps its 50
    assert imp.submit(1.0, bytes(100)) != []  # a datagram token again, and 100 bytes
    assert imp.stats.rate_limited == 1


# -- seeding and configuration ----------------------------------------------------------------------


def test_seeded_and_reproducible() -> None:
    cfg = ImpairmentConfig(loss=0.2, burst_p=0.01, burst_r=0.3, delay_ms=40, jitter_ms=15, duplicate=0.05, reorder=0.05)
    a = run(cfg, n=5000, seed=11)[1]
    b = run(cfg, n=5000, seed=11)[1]
    c = run(cfg, n=5000, seed=12)[1]
    assert a == b and a != c


def test_configure_replaces_the_whole_config_and_keeps_the_stream() -> None:
    imp = Impairment(ImpairmentConfig(loss=1.0), seed=3)
    assert imp.submit(0.0, b"a") == []
    imp.configure(ImpairmentConfig(delay_ms=10.0))
    assert imp.submit(0.0, b"b") == [] and imp.due(0.01) == [b"b"]
    assert imp.config.loss == 0.0


@pytest.mark.parametrize(
    "bad",
    [{"loss": 1.5}, {"loss": -0.1}, {"jitter_distribution": "pareto"}, {"loss": "0.5"}, {"rate_pps": 0.0},
     {"delay_ms": float("nan")}, {"colour": "red"}, {"outage_s": 4000.0}],
)
def test_invalid_configurations_are_refused(bad: dict) -> None:
    with pytest.raises(ValidationError):
        ImpairmentConfig(**bad)


# -- the hooks in the transport --------------------------------------------------------------------


def test_link_clock_is_simulation_time_in_lockstep() -> None:
    clock = FollowClock()
    clock.last = 7.5  # the process ran 7.5 s before the game
    clock.update(0.0)
    ep = LinkEndpoint(b"k", 0, clock)
    assert clock() >= 7.5
    assert ep.link_time() == pytest.approx(0.0, abs=0.05)
    assert clock_bases(clock)[1] == pytest.approx(-clock.offset)


class FakeClock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


async def test_counters_and_one_way_latency_on_a_link() -> None:
    clock = FakeClock()
    coach = LinkEndpoint(b"k", 0, clock, accepted_senders=range(1, 16), seed=1)
    robot = LinkEndpoint(b"k", 3, clock, accepted_senders=range(0, 1), seed=2)
    ct, caddr = await open_endpoint(coach, "127.0.0.1", 0)
    rt, _ = await open_endpoint(robot, "127.0.0.1", 0)
    try:
        robot.add_peer(0, caddr, ImpairmentConfig(delay_ms=120.0, loss=0.2, rate_pps=20.0, rate_burst_s=0.1))
        for _ in range(300):  # 100 datagrams a second for 3 s through 20/s
            robot.send_latest(0, "state", "robot_state", {"t": clock.t})
            clock.t += 0.01
            robot.tick()
            await asyncio.sleep(0.0005)
        for _ in range(30):
            clock.t += 0.01
            robot.tick()
            await asyncio.sleep(0.002)
        c = robot.peers[0].counters
        assert c.sent == 300
        assert c.rate_limited > 200 and 0 < c.dropped_by_impairment < c.sent - c.rate_limited
        link = coach.peers[3]
        assert link.counters.delivered == c.sent - c.rate_limited - c.dropped_by_impairment
        assert link.latency.ms(0.5) == pytest.approx(120.0, abs=11.0)  # the delay, plus up to one tick
        assert link.latency.ms(0.99, whole_run=True) <= 135.0
    finally:
        ct.close()
        rt.close()
