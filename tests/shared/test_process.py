"""Real-time priority for the periodic loops (`shared.process.RealtimeScheduling`)."""

from __future__ import annotations

import os
import threading

import pytest

from shared.process import RealtimeScheduling


class _Sched:
    """Stands in for the kernel: records the policies asked for, or refuses them."""

    def __init__(self, refuse: bool = False) -> None:
        self.calls: list[tuple[int, int]] = []
        self.refuse = refuse

    def __call__(self, pid: int, policy: int, param: os.sched_param) -> None:
        if self.refuse and policy & ~getattr(os, "SCHED_RESET_ON_FORK", 0) == os.SCHED_FIFO:
            raise PermissionError(1, "Operation not permitted")
        self.calls.append((policy & ~getattr(os, "SCHED_RESET_ON_FORK", 0), param.sched_priority))


def test_off_and_refused_leave_normal_scheduling(monkeypatch):
    k = _Sched(refuse=True)
    monkeypatch.setattr(os, "sched_setscheduler", k)
    off = RealtimeScheduling(0, "robot blue 1")
    assert off.start() is None and off.summary() == {"requested": 0, "priority": None, "dropped": False, "reason": "off"}
    refused = RealtimeScheduling(10, "robot blue 1")
    assert refused.start() is None and refused.priority is None
    assert "not permitted" in refused.reason and "CAP_SYS_NICE" in refused.reason
    for _ in range(40):
        refused.note_cycle(True)  # nothing to drop
    assert k.calls == [] and not refused.dropped


def test_a_loop_that_misses_half_its_deadlines_drops_the_priority(monkeypatch):
    k = _Sched()
    monkeypatch.setattr(os, "sched_setscheduler", k)
    s = RealtimeScheduling(10, "robot blue 2", window=30, max_misses=15)
    assert s.start() == 10 and k.calls == [(os.SCHED_FIFO, 10)]
    # misses spread out (one in three) never reach half of a window
    for i in range(300):
        s.note_cycle(i % 3 == 0)
    assert s.priority == 10 and not s.dropped
    # then a run of overruns: the fifteenth miss within 30 cycles goes back to normal
    n = 0
    while s.priority is not None:
        s.note_cycle(True)
        n += 1
    assert n <= 15 and s.dropped and "15 of 30" in s.reason
    assert k.calls[-1] == (os.SCHED_OTHER, 0)
    s.note_cycle(True)  # for good: nothing more happens
    assert len(k.calls) == 2 and s.summary()["priority"] is None


def test_the_real_kernel_runs_the_thread_at_that_priority():
    """On this host, where permitted (root, CAP_SYS_NICE): the calling thread runs SCHED_FIFO,
    and back to normal at stop. In a thread of its own, so the test runner is never changed."""
    seen: dict = {}

    def body() -> None:
        s = RealtimeScheduling(3, "test")
        seen["got"] = s.start()
        seen["policy"] = os.sched_getscheduler(0) & ~getattr(os, "SCHED_RESET_ON_FORK", 0)
        s.stop()
        seen["after"] = os.sched_getscheduler(0)
        seen["reason"] = s.reason

    t = threading.Thread(target=body)
    t.start()
    t.join(5.0)
    if seen["got"] is None:
        assert "not permitted" in seen["reason"]
        pytest.skip("real-time priority is not permitted on this host: " + seen["reason"])
    assert seen["got"] == 3 and seen["policy"] == os.SCHED_FIFO and seen["after"] == os.SCHED_OTHER
