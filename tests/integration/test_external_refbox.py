"""`tribots game --refbox HOST:PORT`: both coaches follow an external MSL RefBox (one written here,
speaking the protocol of shared/msl/REFBOX.md) instead of the simulator's referee; the game runs
in real time and every robot hears the RefBox's commands."""

import asyncio
import json
import socket
import subprocess
import sys
import threading
import time

import pytest

from shared.refbox_protocol import NulFramer, encode_msg, parse_msg

pytestmark = pytest.mark.integration

ADDRESSES = ("224.16.32.127", "224.16.32.127:1")


class RefBox:
    """Welcomes the first two clients as the two teams, then sends KICKOFF for the first and START
    to both once both are there; collects the world states they send."""

    def __init__(self) -> None:
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        self.port = s.getsockname()[1]
        s.close()
        self.worldstates: list[dict] = []
        self.writers: list[asyncio.StreamWriter] = []
        self.loop = asyncio.new_event_loop()
        self.thread = threading.Thread(target=self.loop.run_forever, daemon=True)

    async def _handle(self, reader, writer):
        i = len(self.writers)
        self.writers.append(writer)
        writer.write(encode_msg({"command": "WELCOME", "targetTeam": ADDRESSES[min(i, 1)]}))
        await writer.drain()
        framer = NulFramer()
        while True:
            data = await reader.read(65536)
            if not data:
                return
            for raw in framer.feed(data):
                try:
                    self.worldstates.append(parse_msg(raw))
                except ValueError:
                    pass

    async def _serve(self):
        self.server = await asyncio.start_server(self._handle, "127.0.0.1", self.port)

    def start(self):
        self.thread.start()
        asyncio.run_coroutine_threadsafe(self._serve(), self.loop).result(5)
        return self

    def send_all(self, *msgs):
        async def go():
            for w in self.writers:
                for m in msgs:
                    w.write(encode_msg(m))
                await w.drain()

        asyncio.run_coroutine_threadsafe(go(), self.loop).result(5)

    def stop(self):
        async def close():
            self.server.close()
            for w in self.writers:
                w.close()

        asyncio.run_coroutine_threadsafe(close(), self.loop).result(5)
        self.loop.call_soon_threadsafe(self.loop.stop)


def test_a_game_follows_an_external_refbox(tmp_path):
    box = RefBox().start()
    run = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-m", "tribots.cli", "game", "--headless", "--duration", "12", "--team-size", "1", "--seed", "2",
         "--pipeline", "detections", "--refbox", f"127.0.0.1:{box.port}", "--report", str(tmp_path / "r.json"),
         "--run-dir", str(run)],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )
    try:
        deadline = time.monotonic() + 60
        while len(box.writers) < 2 and time.monotonic() < deadline:
            time.sleep(0.1)
        assert len(box.writers) == 2, "both coaches connect to the RefBox"
        time.sleep(2.0)
        box.send_all({"command": "KICKOFF", "targetTeam": ADDRESSES[0]}, {"command": "START", "targetTeam": ""})
        out, _ = proc.communicate(timeout=120)
        assert proc.returncode == 0, out
    finally:
        if proc.poll() is None:
            proc.kill()
        box.stop()
    r = json.loads((tmp_path / "r.json").read_text())
    assert r["mode"] == "realtime" and r["referee_commands"] == []  # the simulator refereed nothing
    for team in ("blue", "yellow"):
        coach = json.loads((run / f"coach-{team}.json").read_text())
        assert coach["refbox"]["connections"] >= 1 and coach["refbox"]["rejected"] == 0
        robot = json.loads((run / f"robot-{team}-1.json").read_text())
        assert robot["referee_commands"][-2:] == ["KICKOFF", "START"], robot["referee_commands"]
    assert any(ws.get("type") == "worldstate" for ws in box.worldstates)
