"""The coach as a client of an MSL RefBox (`../shared/msl/REFBOX.md`): TCP, NUL-terminated JSON.

It connects (and reconnects with back-off when the connection drops), learns its own team
address from WELCOME, maps every command's `targetTeam` to "own", "opponent" or "both", and
hands commands to a callback. Unknown or malformed messages are logged with their text, counted
and ignored. It sends the team's world state (`worldstate`, MSLWMD schema) at 10 Hz.
"""

from __future__ import annotations

import asyncio
import logging
from typing import Any, Callable

from shared.refbox_protocol import ALL_COMMANDS, NulFramer, encode_msg, parse_msg

log = logging.getLogger(__name__)


class RefBoxClient:
    def __init__(
        self,
        host: str,
        port: int,
        on_command: Callable[[str, str, int | None], None],
        worldstate: Callable[[], dict[str, Any]],
        rate_hz: float = 10.0,
    ) -> None:
        self.host, self.port = host, port
        self.on_command = on_command
        self.worldstate = worldstate
        self.rate_hz = rate_hz
        self.own_address: str | None = None
        self.connected = False
        self.connections = 0
        self.commands = 0
        self.rejected = 0
        self.worldstates_sent = 0
        self._task: asyncio.Task | None = None
        self._stop = False

    def start(self) -> None:
        self._task = asyncio.create_task(self._run())

    async def stop(self) -> None:
        self._stop = True
        if self._task is not None:
            self._task.cancel()
            try:
                await self._task
            except (asyncio.CancelledError, Exception):
                pass

    def target_of(self, target: Any) -> str:
        if target in ("", None):
            return "both"
        return "own" if target == self.own_address else "opponent"

    async def _run(self) -> None:
        backoff = 0.2
        while not self._stop:
            try:
                reader, writer = await asyncio.open_connection(self.host, self.port)
            except OSError as e:
                log.debug("RefBox %s:%d not reachable: %s", self.host, self.port, e)
                await asyncio.sleep(backoff)
                backoff = min(backoff * 2.0, 5.0)
                continue
            backoff = 0.2
            self.connected = True
            self.connections += 1
            log.info("connected to the RefBox at %s:%d", self.host, self.port)
            sender = asyncio.create_task(self._send_worldstate(writer))
            try:
                await self._read(reader)
            except (ConnectionError, asyncio.IncompleteReadError) as e:
                log.warning("RefBox connection lost: %s", e)
            finally:
                self.connected = False
                sender.cancel()
                writer.close()
            if not self._stop:
                log.warning("RefBox connection closed; reconnecting")
                await asyncio.sleep(backoff)

    async def _read(self, reader: asyncio.StreamReader) -> None:
        framer = NulFramer()
        while True:
            data = await reader.read(65536)
            if not data:
                return
            for raw in framer.feed(data):
                self._handle(raw)

    def _handle(self, raw: bytes) -> None:
        try:
            msg = parse_msg(raw)
            command = msg.get("command")
            if not isinstance(command, str) or command not in ALL_COMMANDS:
                raise ValueError(f"unknown command {command!r}")
            robot = msg.get("robotID")
            if robot is not None and (isinstance(robot, bool) or not isinstance(robot, int)):
                raise ValueError(f"robotID {robot!r} is not an integer")
        except ValueError as e:
            self.rejected += 1
            log.warning("RefBox: ignored message %r: %s", raw[:200].decode("utf-8", "replace"), e)
            return
        if command == "WELCOME":
            self.own_address = str(msg.get("targetTeam", ""))
            log.info("RefBox welcomes us as %s", self.own_address)
            return
        self.commands += 1
        self.on_command(command, self.target_of(msg.get("targetTeam")), robot)

    async def _send_worldstate(self, writer: asyncio.StreamWriter) -> None:
        try:
            while True:
                try:
                    writer.write(encode_msg(self.worldstate()))
                    self.worldstates_sent += 1
                    await writer.drain()
                except (ConnectionError, RuntimeError):
                    return
                except Exception:
                    log.exception("could not build the world state")
                await asyncio.sleep(1.0 / self.rate_hz)
        except asyncio.CancelledError:
            pass
