"""What every process of the system does the same way at start-up."""

from __future__ import annotations

import asyncio
import logging
import os
import signal
from collections import deque
from typing import Callable

log = logging.getLogger(__name__)


def on_stop_signal(stop: Callable[[], None]) -> None:
    """Call `stop` on SIGINT (Ctrl-C) or SIGTERM (the game launcher), so that the process ends its
    loop, writes its statistics and exits cleanly."""
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGINT, signal.SIGTERM):
        try:
            loop.add_signal_handler(sig, stop)
        except (NotImplementedError, RuntimeError):  # pragma: no cover - not on the main thread, Windows
            pass


class RealtimeScheduling:
    """Real-time priority for a process's periodic loop, where the host permits it.

    A game on one host runs ten robots, each of which stands for a computer of its own; under the
    normal scheduler their cycles share the cores in small slices, so that a few cycles that are
    due together all finish late (and the machine's other work, a browser, a second game, takes
    its share of their period). At a SCHED_FIFO priority a cycle, once started, runs to its end
    and only other real-time loops come first: the robots' cycles finish in turn, on time, and
    the rest of the host gets what they leave. It needs root, CAP_SYS_NICE or an RLIMIT_RTPRIO;
    without, the loop runs at normal priority and `priority` stays None (`reason` says why).

    A loop that cannot keep its period would hold a core at that priority: `note_cycle` counts
    the misses of the last `window` cycles, and at `max_misses` of them the process goes back to
    normal scheduling for good (`dropped`), with a warning in the log."""

    def __init__(self, priority: int, name: str, window: int = 30, max_misses: int = 15) -> None:
        self.requested = priority
        self.name = name
        self.priority: int | None = None
        self.reason = "off" if priority <= 0 else ""
        self.dropped = False
        self._recent: deque[bool] = deque(maxlen=window)
        self._misses = 0
        self.max_misses = max_misses

    def start(self) -> int | None:
        """Switch the calling thread (the process's loop) to SCHED_FIFO at the priority asked for;
        children forked later start at normal priority."""
        if self.requested <= 0:
            return None
        if not hasattr(os, "sched_setscheduler"):  # pragma: no cover - not on Linux
            self.reason = "no sched_setscheduler on this system"
            return None
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO | getattr(os, "SCHED_RESET_ON_FORK", 0), os.sched_param(self.requested))
        except (PermissionError, OSError) as e:
            self.reason = f"not permitted here ({e.strerror or e}): needs root, CAP_SYS_NICE or an RLIMIT_RTPRIO"
            log.info("%s runs at normal priority: real-time priority %s", self.name, self.reason)
            return None
        self.priority = self.requested
        log.info("%s runs at real-time priority %d (SCHED_FIFO)", self.name, self.priority)
        return self.priority

    def note_cycle(self, missed: bool) -> None:
        """One cycle of the loop, and whether it missed its deadline."""
        if self.priority is None:
            return
        rec = self._recent
        if len(rec) == rec.maxlen and rec[0]:
            self._misses -= 1
        rec.append(missed)
        self._misses += missed
        if self._misses >= self.max_misses:
            self.stop()
            self.dropped = True
            self.reason = f"dropped: {self.max_misses} of {rec.maxlen} cycles missed their deadline"
            log.warning("%s goes back to normal priority: its loop cannot keep its period (%s)", self.name, self.reason)

    def stop(self) -> None:
        """Back to normal scheduling."""
        if self.priority is None:
            return
        try:
            os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
        except OSError:  # pragma: no cover - lowering one's own priority is always permitted
            pass
        self.priority = None

    def summary(self) -> dict:
        return {"requested": self.requested, "priority": self.priority, "dropped": self.dropped, "reason": self.reason}
