"""Clocks for timers. In real time a process runs on the wall clock; in lock-step mode on the
simulation time it last received, so that 5-7 Hz exchanges, retransmission timers and "silent
for a second" mean simulated seconds.

`FollowClock` follows the times fed to it by `update` and, if none arrives for `grace` wall
seconds (the simulator paused or ended), goes on at wall speed so that timers still fire. It
never runs backwards.
"""

from __future__ import annotations

import time


class WallClock:
    def __init__(self) -> None:
        self.t0 = time.monotonic()

    def __call__(self) -> float:
        return time.monotonic() - self.t0

    def update(self, t: float) -> None:  # real time ignores simulation stamps
        pass


class FollowClock:
    def __init__(self, grace: float = 0.5) -> None:
        self.grace = grace
        self.base: float | None = None
        self.wall_at = time.monotonic()
        self.offset = 0.0
        self.last = 0.0

    def update(self, t: float) -> None:
        if self.base is None:
            # the first simulation time: keep monotonic if the clock already ran before the game
            self.offset = max(0.0, self.last - t)
        self.base = t
        self.wall_at = time.monotonic()

    def __call__(self) -> float:
        wall = time.monotonic() - self.wall_at
        if self.base is None:
            t = wall
        else:
            t = self.base + self.offset + max(0.0, wall - self.grace)
        if t < self.last:
            t = self.last
        self.last = t
        return t


def make_clock(mode: str) -> WallClock | FollowClock:
    return FollowClock() if mode == "lockstep" else WallClock()
