"""Framing and vocabulary of the MSL RefBox protocol (`../shared/msl/REFBOX.md`): every message
is one JSON object followed by a NUL byte, on a TCP stream where one read may carry several
messages or part of one."""

from __future__ import annotations

from typing import Any

import orjson

REFBOX_PORT = 28097
MAX_MESSAGE = 1 << 16  # a longer unterminated message is garbage: drop it

BOTH_TEAMS = frozenset({
    "START", "STOP", "DROP_BALL", "PARK", "FIRST_HALF", "SECOND_HALF", "FIRST_HALF_OVERTIME",
    "SECOND_HALF_OVERTIME", "HALF_TIME", "END_GAME", "END_PART", "GAMEOVER", "RESET",
    "TESTMODE_ON", "TESTMODE_OFF",
})
ONE_TEAM = frozenset({
    "WELCOME", "KICKOFF", "FREEKICK", "GOALKICK", "THROWIN", "CORNER", "PENALTY", "GOAL",
    "SUBGOAL", "REPAIR", "REPAIR_END", "YELLOW_CARD", "DOUBLE_YELLOW", "RED_CARD",
})
ONE_ROBOT = frozenset({"SUBSTITUTION", "IS_ALIVE"})
ALL_COMMANDS = BOTH_TEAMS | ONE_TEAM | ONE_ROBOT

# loopback team addresses, as the RefBox hands them out (first and second connection)
LOOPBACK_TEAM_ADDRESSES = ("224.16.32.127", "224.16.32.127:1")


def encode_msg(obj: dict[str, Any]) -> bytes:
    return orjson.dumps(obj) + b"\0"


class NulFramer:
    """Collects bytes and yields complete NUL-terminated messages as raw bytes."""

    def __init__(self) -> None:
        self.buf = bytearray()
        self.overflows = 0

    def feed(self, data: bytes) -> list[bytes]:
        self.buf += data
        out: list[bytes] = []
        while True:
            i = self.buf.find(b"\0")
            if i < 0:
                break
            out.append(bytes(self.buf[:i]))
            del self.buf[: i + 1]
        if len(self.buf) > MAX_MESSAGE:
            self.overflows += 1
            self.buf.clear()
        return out


def parse_msg(raw: bytes) -> dict[str, Any]:
    """Decode one message; raises ValueError saying why it is not one."""
    try:
        obj = orjson.loads(raw)
    except orjson.JSONDecodeError as e:
        raise ValueError(f"not JSON: {e}") from None
    if not isinstance(obj, dict):
        raise ValueError("not a JSON object")
    return obj
