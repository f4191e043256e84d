"""The impairment layer on every coach-robot link (paper 3.2: delays of 50 ms to more than 1 s,
occasional breakdowns). One `Impairment` sits on the sending side of each link direction and
works on the link's clock (`shared.transport.LinkEndpoint.link_time`: simulation time in
lock-step mode, the sending process's clock in real time), so that delays, outages and rates
are simulated seconds in lock-step runs. Every random draw comes from the impairment's own
seeded generator, so a link with the same seed and the same traffic behaves the same.

A datagram handed to `submit(now, data)` goes through these stages, in this order:

1. **Outage**: inside a cut the link carries nothing (counted in `outage_dropped`). A cut is
   either configured, ``[outage_start_s, outage_start_s + outage_s)`` on the link's clock, or
   ordered while running with `cut(now, seconds)` ("outage now for S seconds").
2. **Rate limit**: a token bucket per limit, ``rate_pps`` datagrams per second and/or
   ``rate_bytes_s`` bytes per second, each bucket ``rate_burst_s`` seconds of its rate deep (at
   least one datagram, at least one datagram's bytes). A datagram that finds a bucket short is
   dropped and counted in `rate_limited`, apart from the losses; it takes no tokens.
3. **Loss**: Gilbert-Elliott. A good and a bad state, ``burst_p`` = P(good -> bad) and
   ``burst_r`` = P(bad -> good), drawn once per datagram; in the good state a datagram is lost
   with probability ``loss`` (independent loss; with ``burst_p = 0`` that is all there is), in
   the bad state with ``burst_loss``. Mean burst length 1 / burst_r datagrams, long-run share of
   the bad state burst_p / (burst_p + burst_r).
4. **Duplication**: with probability ``duplicate`` the datagram is sent twice; each copy draws
   its own delay (so a copy may come before the original).
5. **Delay**: ``delay_ms`` plus a jitter of standard deviation ``jitter_ms`` from
   ``jitter_distribution``, the total truncated at zero:

   - ``"normal"`` (default): delay + N(0, jitter_ms^2); symmetric around the delay;
   - ``"uniform"``: uniform on [delay - sqrt(3) jitter_ms, delay + sqrt(3) jitter_ms];
   - ``"exponential"``: delay + Exp(mean jitter_ms): never earlier than the delay, a long tail
     (a queue in front of the radio).

   Datagrams whose delays cross are delivered out of order.
6. **Reordering**: with probability ``reorder`` a copy is held back by a further ``reorder_ms``
   so that the datagrams sent after it within that time overtake it.

`dropped` counts the datagrams the impairment lost on purpose (stages 1 and 3); the rate limit's
drops are counted apart in `rate_limited`. Delayed datagrams come out of `due(now)`, which the
owner calls from its timer; a datagram already in flight is not affected by a later cut or
configuration change (as on a real network).
"""

from __future__ import annotations

import heapq
import math
import random
from dataclasses import dataclass
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

JitterDistribution = Literal["normal", "uniform", "exponential"]
SQRT3 = math.sqrt(3.0)


class ImpairmentConfig(BaseModel):
    """How one direction of one link is impaired. All fields have the values of a perfect link
    as defaults; a config is replaced as a whole (`Impairment.configure`)."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)

    loss: float = Field(0.0, ge=0.0, le=1.0, description="independent loss probability (in the good state)")
    burst_p: float = Field(0.0, ge=0.0, le=1.0, description="Gilbert-Elliott P(good -> bad) per datagram")
    burst_r: float = Field(1.0, ge=0.0, le=1.0, description="Gilbert-Elliott P(bad -> good) per datagram")
    burst_loss: float = Field(1.0, ge=0.0, le=1.0, description="loss probability in the bad state")
    delay_ms: float = Field(0.0, ge=0.0, le=10_000.0, description="mean one-way delay added, ms")
    jitter_ms: float = Field(0.0, ge=0.0, le=10_000.0, description="standard deviation of the jitter, ms")
    jitter_distribution: JitterDistribution = Field(
        "normal", description="normal: delay + N(0, jitter); uniform: delay +- sqrt(3) jitter; exponential: delay + Exp(mean jitter)"
    )
    duplicate: float = Field(0.0, ge=0.0, le=1.0, description="probability that a datagram is sent twice")
    reorder: float = Field(0.0, ge=0.0, le=1.0, description="probability that a datagram is held back by reorder_ms")
    reorder_ms: float = Field(100.0, ge=0.0, le=10_000.0, description="extra delay of a held-back datagram, ms")
    outage_start_s: float | None = Field(None, ge=0.0, description="link-clock time at which the link is cut")
    outage_s: float = Field(0.0, ge=0.0, le=3600.0, description="length of that outage, s")
    rate_pps: float | None = Field(None, gt=0.0, le=1e6, description="rate limit, datagrams per second (None: none)")
    rate_bytes_s: float | None = Field(None, gt=0.0, le=1e9, description="rate limit, bytes per second (None: none)")
    rate_burst_s: float = Field(0.2, gt=0.0, le=60.0, description="token-bucket depth, in seconds of the rate")

    def is_perfect(self) -> bool:
        return (
            self.loss == 0.0
            and (self.burst_p == 0.0 or self.burst_loss == 0.0)
            and self.delay_ms == 0.0
            and self.jitter_ms == 0.0
            and self.duplicate == 0.0
            and (self.reorder == 0.0 or self.reorder_ms == 0.0)
            and (self.outage_start_s is None or self.outage_s == 0.0)
            and self.rate_pps is None
            and self.rate_bytes_s is None
        )


@dataclass
class ImpairmentStats:
    submitted: int = 0
    dropped: int = 0  # lost on purpose: outage_dropped + lost
    lost: int = 0  # by the loss model (independent or bursty)
    outage_dropped: int = 0
    rate_limited: int = 0  # dropped by the rate limit (not in `dropped`)
    duplicated: int = 0
    reordered: int = 0  # copies held back by reorder_ms
    delayed: int = 0  # copies queued for later (delay, jitter or reordering)


class _Bucket:
    """A token bucket: `rate` tokens a second, at most `depth` (full at the first datagram)."""

    def __init__(self) -> None:
        self.tokens = 0.0
        self.at: float | None = None

    def refill(self, now: float, rate: float, depth: float) -> float:
        if self.at is None:
            self.tokens, self.at = depth, now
        elif now > self.at:
            self.tokens, self.at = min(depth, self.tokens + (now - self.at) * rate), now
        else:
            self.tokens = min(self.tokens, depth)  # the depth may have been configured smaller
        return self.tokens


class Impairment:
    """One direction of one link. `submit` a datagram, put what it returns on the wire now and
    what `due` returns later; `configure` replaces the configuration (the random stream, the
    Gilbert-Elliott state, the token buckets and a running cut go on); `cut` starts an outage."""

    def __init__(self, config: ImpairmentConfig | None = None, seed: int = 0) -> None:
        self.config = config or ImpairmentConfig()
        self.rng = random.Random(seed)
        self.bad = False
        self.queue: list[tuple[float, int, bytes]] = []
        self._n = 0
        self.stats = ImpairmentStats()
        self.cut_start = math.inf  # a cut ordered while running: [cut_start, cut_end)
        self.cut_end = -math.inf
        self._pps = _Bucket()
        self._bps = _Bucket()

    def configure(self, config: ImpairmentConfig) -> None:
        self.config = config

    def cut(self, start: float, seconds: float) -> None:
        """Cut the link for `seconds` from `start` (link-clock time; usually now). Replaces a
        previous cut; ``seconds = 0`` ends one."""
        self.cut_start, self.cut_end = start, start + max(0.0, seconds)

    def in_outage(self, now: float) -> bool:
        c = self.config
        if self.cut_start <= now < self.cut_end:
            return True
        return c.outage_start_s is not None and c.outage_start_s <= now < c.outage_start_s + c.outage_s

    def outage_remaining(self, now: float) -> float:
        """Seconds until the link carries again (0 when it does now)."""
        c = self.config
        end = 0.0
        if self.cut_start <= now < self.cut_end:
            end = self.cut_end
        if c.outage_start_s is not None and c.outage_start_s <= now < c.outage_start_s + c.outage_s:
            end = max(end, c.outage_start_s + c.outage_s)
        return max(0.0, end - now)

    def _rate_ok(self, now: float, size: int) -> bool:
        """Both buckets are asked first, then both charged: a datagram that one refuses costs
        neither."""
        c = self.config
        need: list[tuple[_Bucket, float]] = []
        if c.rate_pps is not None:
            need.append((self._pps, 1.0))
            if self._pps.refill(now, c.rate_pps, max(1.0, c.rate_pps * c.rate_burst_s)) + 1e-9 < 1.0:
                return False
        if c.rate_bytes_s is not None:
            need.append((self._bps, float(size)))
            if self._bps.refill(now, c.rate_bytes_s, max(float(size), c.rate_bytes_s * c.rate_burst_s)) + 1e-9 < size:
                return False
        for bucket, cost in need:
            bucket.tokens -= cost
        return True

    def _lost(self) -> bool:
        c = self.config
        if c.burst_p > 0.0 or self.bad:
            if self.bad:
                if self.rng.random() < c.burst_r:
                    self.bad = False
            elif self.rng.random() < c.burst_p:
                self.bad = True
        p = c.burst_loss if self.bad else c.loss
        return p > 0.0 and self.rng.random() < p

    def _delay_s(self) -> float:
        c = self.config
        d = c.delay_ms
        j = c.jitter_ms
        if j > 0.0:
            if c.jitter_distribution == "normal":
                d = self.rng.gauss(d, j)
            elif c.jitter_distribution == "uniform":
                d += self.rng.uniform(-SQRT3 * j, SQRT3 * j)
            else:  # exponential
                d += self.rng.expovariate(1.0 / j)
        if c.reorder > 0.0 and self.rng.random() < c.reorder:
            self.stats.reordered += 1
            d = max(0.0, d) + c.reorder_ms
        return max(0.0, d) / 1000.0

    def submit(self, now: float, data: bytes) -> list[bytes]:
        """Hand a datagram to the link; returns those to put on the wire now (the rest later, from
        `due`)."""
        st = self.stats
        st.submitted += 1
        c = self.config
        if self.in_outage(now):
            st.dropped += 1
            st.outage_dropped += 1
            return []
        if (c.rate_pps is not None or c.rate_bytes_s is not None) and not self._rate_ok(now, len(data)):
            st.rate_limited += 1
            return []
        if self._lost():
            st.dropped += 1
            st.lost += 1
            return []
        copies = 1
        if c.duplicate > 0.0 and self.rng.random() < c.duplicate:
            copies = 2
            st.duplicated += 1
        out: list[bytes] = []
        for _ in range(copies):
            d = self._delay_s()
            if d <= 0.0:
                out.append(data)
            else:
                st.delayed += 1
                self._n += 1
                heapq.heappush(self.queue, (now + d, self._n, data))
        return out

    def due(self, now: float) -> list[bytes]:
        out: list[bytes] = []
        q = self.queue
        while q and q[0][0] <= now:
            out.append(heapq.heappop(q)[2])
        return out
