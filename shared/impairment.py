"""The impairment layer on every coach-robot link (paper 3.2: delays of 50 ms to more than 1 s,
occasional breakdowns): independent and bursty loss, delay with jitter, duplication (and so
reordering), outages. One `Impairment` sits on the sending side of each link direction and works
on the sender's clock, so that in lock-step mode delays are in simulation time.

Bursty loss follows the Gilbert-Elliott model: a good and a bad state, p = P(good -> bad) and
r = P(bad -> good) per datagram, loss probability `loss` in the good state and `burst_loss` in
the bad one. Delay is `delay_ms` plus a normal jitter of standard deviation `jitter_ms`,
truncated at zero; datagrams whose delays cross are delivered out of order.
"""

from __future__ import annotations

import heapq
import random
from dataclasses import dataclass

from pydantic import BaseModel, ConfigDict, Field


class ImpairmentConfig(BaseModel):
    model_config = ConfigDict(extra="forbid")

    loss: float = Field(0.0, ge=0.0, le=1.0, description="independent loss probability (good state)")
    burst_p: float = Field(0.0, ge=0.0, le=1.0, description="Gilbert-Elliott P(good -> bad) per datagram")
    burst_r: float = Field(1.0, ge=0.0, le=1.0, description="Gilbert-Elliott P(bad -> good) per datagram")
    burst_loss: float = Field(1.0, ge=0.0, le=1.0, description="loss probability in the bad state")
    delay_ms: float = Field(0.0, ge=0.0, le=10_000.0)
    jitter_ms: float = Field(0.0, ge=0.0, le=10_000.0, description="standard deviation of a normal jitter")
    duplicate: float = Field(0.0, ge=0.0, le=1.0, description="probability that a datagram is sent twice")
    outage_start_s: float | None = Field(None, ge=0.0, description="clock time at which the link is cut")
    outage_s: float = Field(0.0, ge=0.0, le=3600.0, description="length of the outage")

    def is_perfect(self) -> bool:
        return (
            self.loss == 0.0
            and self.burst_p == 0.0
            and self.delay_ms == 0.0
            and self.jitter_ms == 0.0
            and self.duplicate == 0.0
            and (self.outage_start_s is None or self.outage_s == 0.0)
        )


@dataclass
class ImpairmentStats:
    submitted: int = 0
    dropped: int = 0
    duplicated: int = 0


class Impairment:
    def __init__(self, config: ImpairmentConfig | None = None, seed: int = 0) -> None:
        self.config = config or ImpairmentConfig()
        self.rng = random.Random(seed)
        self.bad = False
        self.queue: list[tuple[float, int, bytes]] = []
        self._n = 0
        self.stats = ImpairmentStats()

    def configure(self, config: ImpairmentConfig) -> None:
        self.config = config

    def _lost(self, now: float) -> bool:
        c = self.config
        if c.outage_start_s is not None and c.outage_start_s <= now < c.outage_start_s + c.outage_s:
            return True
        if c.burst_p > 0.0:
            if self.bad:
                if self.rng.random() < c.burst_r:
                    self.bad = False
            elif self.rng.random() < c.burst_p:
                self.bad = True
        p = c.burst_loss if self.bad else c.loss
        return p > 0.0 and self.rng.random() < p

    def submit(self, now: float, data: bytes) -> list[bytes]:
        """Hand a datagram to the link; returns those to put on the wire now (the rest later, from
        `due`)."""
        self.stats.submitted += 1
        c = self.config
        if self._lost(now):
            self.stats.dropped += 1
            return []
        copies = 1
        if c.duplicate > 0.0 and self.rng.random() < c.duplicate:
            copies = 2
            self.stats.duplicated += 1
        out: list[bytes] = []
        for _ in range(copies):
            d = c.delay_ms
            if c.jitter_ms > 0.0:
                d = max(0.0, self.rng.gauss(d, c.jitter_ms))
            if d <= 0.0:
                out.append(data)
            else:
                self._n += 1
                heapq.heappush(self.queue, (now + d / 1000.0, self._n, data))
        return out

    def due(self, now: float) -> list[bytes]:
        out: list[bytes] = []
        q = self.queue
        while q and q[0][0] <= now:
            out.append(heapq.heappop(q)[2])
        return out
