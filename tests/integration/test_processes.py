"""Each process on its own, as on a team's own machines: a coach for real robots (no simulator)
serving its dashboard and API, stopped by SIGTERM with exit code 0 and its statistics written."""

import json
import signal
import socket
import subprocess
import sys
import time
import urllib.request

import pytest

pytestmark = pytest.mark.integration


def free_port(kind=socket.SOCK_STREAM):
    with socket.socket(socket.AF_INET, kind) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_coach_without_simulator(tmp_path):
    http, udp, refbox = free_port(), free_port(socket.SOCK_DGRAM), free_port()
    stats = tmp_path / "coach.json"
    proc = subprocess.Popen(
        [sys.executable, "-m", "tribots.cli", "coach", "--team", "yellow", "--no-sim", "--port", str(udp),
         "--http-port", str(http), "--viser-port", str(free_port()), "--refbox", f"127.0.0.1:{refbox}",
         "--team-size", "3", "--stats", str(stats)],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )
    try:
        body = None
        for _ in range(300):
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{http}/api/state", timeout=1) as r:
                    body = json.loads(r.read())
                break
            except OSError:
                time.sleep(0.1)
        assert body is not None, "the coach's API did not come up"
        assert body["team"] == "yellow" and body["truth"] is None and body["robots"] == []
        assert len(body["links"]) == 6
        with urllib.request.urlopen(f"http://127.0.0.1:{http}/openapi.json", timeout=2) as r:
            assert "/api/state" in json.loads(r.read())["paths"]
    finally:
        proc.send_signal(signal.SIGTERM)
        out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 0, out
    s = json.loads(stats.read_text())
    assert s["team"] == "yellow" and set(s["robots"]) == {"1", "2", "3"}
