"""What every process of the system does the same way at start-up."""

from __future__ import annotations

import asyncio
import signal
from typing import Callable


def on_stop_signal(stop: Callable[[], None]) -> None:
    """Call `stop` on SIGINT (Ctrl-C) or SIGTERM (the game launcher), so that the process ends its
    loop, writes its statistics and exits cleanly."""
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGINT, signal.SIGTERM):
        try:
            loop.add_signal_handler(sig, stop)
        except (NotImplementedError, RuntimeError):  # pragma: no cover - not on the main thread, Windows
            pass
