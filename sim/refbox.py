"""The simulator's referee as an MSL RefBox server (protocol: `../shared/msl/REFBOX.md`).

Coaches connect over TCP (port 28097 by default). Each connection is given a team address in
WELCOME, in the order of connection, as the RefBox does on loopback. A connection is bound to a
team (blue or yellow) by the `teamName` of the first world state it sends; only then do
team-specific commands reach it with its own address as `targetTeam` (the opponent's commands
with the opponent's address). Broken or misbehaving clients are logged and dropped; the server
goes on.
"""

from __future__ import annotations

import asyncio
import logging

from shared.refbox_protocol import LOOPBACK_TEAM_ADDRESSES, NulFramer, encode_msg, parse_msg

log = logging.getLogger(__name__)


class _Client:
    def __init__(self, writer: asyncio.StreamWriter, address: str) -> None:
        self.writer = writer
        self.address = address
        self.team: str | None = None
        self.worldstates = 0


class RefBoxServer:
    def __init__(self, host: str = "127.0.0.1", port: int = 28097) -> None:
        self.host, self.port = host, port
        self.clients: list[_Client] = []
        self.server: asyncio.base_events.Server | None = None
        self.rejected = 0
        self._connections = 0
        self._handlers: set[asyncio.Task] = set()

    async def start(self) -> int:
        self.server = await asyncio.start_server(self._handle, self.host, self.port)
        self.port = self.server.sockets[0].getsockname()[1]
        log.info("RefBox server on %s:%d", self.host, self.port)
        return self.port

    def teams_connected(self) -> set[str]:
        return {c.team for c in self.clients if c.team}

    def address_of(self, team: str) -> str | None:
        for c in self.clients:
            if c.team == team:
                return c.address
        return None

    async def _handle(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        task = asyncio.current_task()
        if task is not None:
            self._handlers.add(task)
        try:
            await self._serve(reader, writer)
        except asyncio.CancelledError:
            pass
        finally:
            if task is not None:
                self._handlers.discard(task)

    async def _serve(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        i = self._connections
        self._connections += 1
        address = LOOPBACK_TEAM_ADDRESSES[i] if i < len(LOOPBACK_TEAM_ADDRESSES) else f"{LOOPBACK_TEAM_ADDRESSES[0]}:{i}"
        client = _Client(writer, address)
        self.clients.append(client)
        peer = writer.get_extra_info("peername")
        log.info("RefBox client %s connected as %s", peer, address)
        writer.write(encode_msg({"command": "WELCOME", "targetTeam": address}))
        framer = NulFramer()
        try:
            while True:
                data = await reader.read(65536)
                if not data:
                    break
                for raw in framer.feed(data):
                    try:
                        msg = parse_msg(raw)
                        if msg.get("type") != "worldstate":
                            raise ValueError(f"type {msg.get('type')!r} is not worldstate")
                        name = msg.get("teamName")
                        if client.team is None and name in ("blue", "yellow"):
                            client.team = name
                            log.info("RefBox client %s is team %s", address, name)
                        client.worldstates += 1
                    except ValueError as e:
                        self.rejected += 1
                        log.warning("RefBox: dropped a message from %s: %s", address, e)
        except (ConnectionError, asyncio.IncompleteReadError) as e:
            log.info("RefBox client %s: %s", address, e)
        finally:
            self.clients.remove(client)
            writer.close()

    def broadcast(self, command: str, team: str | None, robot_id: int | None = None) -> None:
        """Send a command to every client. `team` None: for both teams."""
        target = "" if team is None else (self.address_of(team) or team)
        msg: dict[str, object] = {"command": command, "targetTeam": target}
        if robot_id is not None:
            msg["robotID"] = robot_id
        data = encode_msg(msg)
        for c in list(self.clients):
            if c.team is None and team is not None:
                continue  # not yet identified: it cannot tell own from opponent
            try:
                c.writer.write(data)
            except (ConnectionError, RuntimeError) as e:
                log.warning("RefBox: send to %s failed: %s", c.address, e)

    async def close(self) -> None:
        for c in list(self.clients):
            c.writer.close()
        for t in list(self._handlers):
            t.cancel()
        if self._handlers:
            await asyncio.gather(*self._handlers, return_exceptions=True)
        if self.server is not None:
            self.server.close()
            await self.server.wait_closed()
