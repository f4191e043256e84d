"""Fuzzing a running game (issue 5): random, truncated, oversized and bit-flipped datagrams at a
coach, a robot (both its sockets) and the simulator while a lock-step game runs. Nothing
crashes, every datagram is counted as rejected where it arrived, and the game goes on."""

import json
import os
import random
import socket
import subprocess
import sys
import threading
import time
import tomllib

import psutil
import pytest

from shared.wire import Kind, encode, key_bytes

pytestmark = pytest.mark.integration


def garbage(rng: random.Random, key: bytes, n: int) -> list[bytes]:
    """n datagrams of five kinds, none of which can pass: the sender does not know the key."""
    valid_wrong_key = encode(Kind.COACH_LINK, 3, 12345, 1, 1.0, {"r": [], "l": []}, b"not-the-key")
    valid_right_key = encode(Kind.COACH_LINK, 3, 12345, 1, 1.0, {"r": [[0, "text", {"x": 1}]], "l": []}, key)
    out = []
    for i in range(n):
        k = i % 5
        if k == 0:  # random bytes
            out.append(rng.randbytes(rng.randint(1, 600)))
        elif k == 1:  # a truncated datagram
            out.append(valid_wrong_key[: rng.randint(1, len(valid_wrong_key) - 1)])
        elif k == 2:  # oversized
            out.append(b"TB" + rng.randbytes(1500 + rng.randint(0, 500)))
        elif k == 3:  # well formed, signed with another key
            out.append(valid_wrong_key)
        else:  # signed with the team's key, then one bit flipped
            b = bytearray(valid_right_key)
            j = rng.randrange(len(b))
            b[j] ^= 1 << rng.randrange(8)
            out.append(bytes(b))
    return out


def udp_ports(pid: int) -> list[int]:
    return sorted(c.laddr.port for c in psutil.Process(pid).net_connections(kind="udp"))


def test_garbage_at_coach_robot_and_sim_is_counted_and_the_game_goes_on(tmp_path):
    run = tmp_path / "run"
    report_path = tmp_path / "report.json"
    proc = subprocess.Popen(
        [sys.executable, "-m", "tribots.cli", "game", "--headless", "--mode", "lockstep", "--duration", "240",
         "--team-size", "2", "--seed", "7", "--pipeline", "detections", "--http-port", "0",
         "--report", str(report_path), "--run-dir", str(run)],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )
    try:
        deadline = time.monotonic() + 120
        while not (run / "config.toml").exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        cfg = tomllib.loads((run / "config.toml").read_text())
        robot = None
        while robot is None and time.monotonic() < deadline:  # robot 2 of blue, once it has bound its sockets
            for c in psutil.Process(proc.pid).children(recursive=True):
                cmd = c.cmdline()
                if "robot" in cmd and "blue" in cmd and cmd[cmd.index("--number") + 1] == "2" and len(udp_ports(c.pid)) >= 2:
                    robot = c
            time.sleep(0.2)
        assert robot is not None, "robot blue 2 did not start"
        time.sleep(2.0)  # the game is on
        targets = {
            "coach": [cfg["teams"]["blue"]["coach_port"]],
            "robot": udp_ports(robot.pid),
            "sim": [cfg["sim"]["port"]],
        }
        rng = random.Random(11)
        key = key_bytes(cfg["teams"]["blue"]["key"])
        sent = {name: 0 for name in targets}
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)

        def fuzz():
            for name, ports in targets.items():
                for port in ports:
                    for d in garbage(rng, key, 150):
                        s.sendto(d, ("127.0.0.1", port))
                        sent[name] += 1
                        time.sleep(0.002)  # paced: loopback drops bursts

        t = threading.Thread(target=fuzz)
        t.start()
        t.join(timeout=120)
        assert proc.poll() is None, "the game ended before the fuzzing did: make it longer"
        out, _ = proc.communicate(timeout=600)
        assert proc.returncode == 0, out
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    r = json.loads(report_path.read_text())
    coach = json.loads((run / "coach-blue.json").read_text())
    rob = json.loads((run / "robot-blue-2.json").read_text())
    sim = json.loads((run / "sim.json").read_text())
    # every datagram counted as rejected where it arrived (a few may be lost on loopback)
    assert sent["coach"] * 0.97 <= coach["rejected"]["total"] <= sent["coach"]
    robot_rejected = rob["sim_link_rejected"] + rob["link_down"]["rejected"]
    assert sent["robot"] * 0.97 <= robot_rejected <= sent["robot"]
    assert sent["sim"] * 0.97 <= sim["rejected"]["total"] <= sent["sim"]
    for reasons in (coach["rejected"]["by_reason"], sim["rejected"]["by_reason"]):
        assert len(reasons) >= 3, reasons  # counted by what was wrong with them
    # and the game went on: everybody played it to the end, no cycle failed, no command was lost
    assert r["duration_s"] == pytest.approx(240.0, abs=0.1)
    for x in r["robots"]:
        assert x["cycles"] > 3000 and x["referee_commands_missing"] == [], x
    assert rob["cycle_errors"] == 0
