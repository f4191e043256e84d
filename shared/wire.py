"""The datagram format every UDP link speaks (robot <-> coach, drivers <-> sim, sim -> coach).

Layout (network byte order), at most `MAX_DATAGRAM` bytes:

    magic  b"TB"   2 bytes
    version        1 byte   (WIRE_VERSION)
    kind           1 byte   (what the payload is, see Kind)
    sender         2 bytes  (sender id on this link)
    boot           4 bytes  (random per process start: lets a restarted sender begin at seq 0)
    seq            4 bytes  (per sender and boot, +1 for every datagram)
    timestamp      8 bytes  (float64, the sender's clock: simulation time in lock-step)
    payload length 2 bytes
    payload        n bytes  (JSON, UTF-8)
    tag           16 bytes  (HMAC-SHA256 over everything before it, keyed by the link's secret)

`decode` raises `WireError` with a short reason for anything malformed, oversized, of another
version or with a wrong tag. Replay protection (`ReplayWindow`) is per sender: a datagram whose
(boot, seq) was seen, or that is older than the window, is refused.
"""

from __future__ import annotations

import hashlib
import hmac
import struct
from enum import IntEnum
from typing import Any, NamedTuple

import orjson

MAGIC = b"TB"
WIRE_VERSION = 1
MAX_DATAGRAM = 1400
TAG_LEN = 16
_HEADER = struct.Struct("!2sBBHIIdH")
HEADER_LEN = _HEADER.size
MAX_PAYLOAD = MAX_DATAGRAM - HEADER_LEN - TAG_LEN


class Kind(IntEnum):
    SENSOR_FRAME = 1  # sim -> drivers
    MOTOR_COMMAND = 2  # drivers -> sim
    MONITOR_FRAME = 3  # sim -> coach (truth)
    MONITOR_SUBSCRIBE = 4  # coach -> sim
    COACH_LINK = 10  # robot <-> coach envelope (reliable + latest-value messages, acks)


class WireError(ValueError):
    """A datagram that must be dropped; `reason` is one word for counting."""

    def __init__(self, reason: str, detail: str = "") -> None:
        super().__init__(f"{reason}: {detail}" if detail else reason)
        self.reason = reason


class Datagram(NamedTuple):
    """A decoded datagram (a named tuple: three times cheaper to make than a frozen dataclass,
    and every process decodes dozens of them a step)."""

    kind: int
    sender: int
    boot: int
    seq: int
    timestamp: float
    payload: Any  # decoded JSON


_KEYED: dict[bytes, Any] = {}  # per key: an HMAC-SHA256 object with the key set, to copy


def _tag(key: bytes, msg: bytes) -> bytes:
    """HMAC-SHA256 of `msg`, cut to `TAG_LEN`, from a copy of the keyed HMAC object made once
    per key (`hmac.digest` sets the key up anew on every call)."""
    base = _KEYED.get(key)
    if base is None:
        base = _KEYED[key] = hmac.new(key, digestmod=hashlib.sha256)
    h = base.copy()
    h.update(msg)
    return h.digest()[:TAG_LEN]


def key_bytes(secret: str | bytes) -> bytes:
    return secret.encode() if isinstance(secret, str) else secret


def encode(kind: int, sender: int, boot: int, seq: int, timestamp: float, payload: Any, key: bytes) -> bytes:
    return encode_body(kind, sender, boot, seq, timestamp, orjson.dumps(payload), key)


def encode_body(kind: int, sender: int, boot: int, seq: int, timestamp: float, body: bytes, key: bytes) -> bytes:
    """`encode` of a payload already serialised (`orjson.dumps`)."""
    if len(body) > MAX_PAYLOAD:
        raise WireError("oversized", f"payload of {len(body)} bytes > {MAX_PAYLOAD}")
    head = _HEADER.pack(MAGIC, WIRE_VERSION, int(kind), sender, boot & 0xFFFFFFFF, seq & 0xFFFFFFFF, timestamp, len(body))
    msg = head + body
    return msg + _tag(key, msg)


def payload_size(payload: Any) -> int:
    return len(orjson.dumps(payload))


def decode(data: bytes, key: bytes) -> Datagram:
    n = len(data)
    if n > MAX_DATAGRAM:
        raise WireError("oversized", f"{n} bytes")
    if n < HEADER_LEN + TAG_LEN:
        raise WireError("malformed", f"only {n} bytes")
    try:
        magic, version, kind, sender, boot, seq, ts, plen = _HEADER.unpack_from(data)
    except struct.error as e:  # pragma: no cover - length checked above
        raise WireError("malformed", str(e)) from None
    if magic != MAGIC:
        raise WireError("malformed", "bad magic")
    if version != WIRE_VERSION:
        raise WireError("version", f"version {version}")
    if HEADER_LEN + plen + TAG_LEN != n:
        raise WireError("malformed", "length mismatch")
    msg, tag = data[:-TAG_LEN], data[-TAG_LEN:]
    if not hmac.compare_digest(_tag(key, msg), tag):
        raise WireError("forged", "bad tag")
    try:
        payload = orjson.loads(msg[HEADER_LEN:])
    except orjson.JSONDecodeError as e:
        raise WireError("malformed", f"payload: {e}") from None
    if ts != ts:  # NaN
        raise WireError("malformed", "timestamp")
    return Datagram(kind, sender, boot, seq, ts, payload)


class ReplayWindow:
    """Sliding window of accepted sequence numbers for one sender (as in IPsec, RFC 4303).

    A new `boot` id resets the window only if the datagram is not older than the newest accepted
    one (a replayed datagram of an earlier boot is refused as "replayed").
    """

    def __init__(self, size: int = 256) -> None:
        self.size = size
        self.boot: int | None = None
        self.top = -1
        self.bits = 0  # bit i set: seq top - i seen
        self.last_time = float("-inf")

    def check(self, boot: int, seq: int, timestamp: float) -> str | None:
        """Return None if the datagram is fresh (and record it), else a rejection reason."""
        if self.boot != boot:
            if self.boot is not None and timestamp < self.last_time:
                return "replayed"
            self.boot, self.top, self.bits = boot, seq, 1
            self.last_time = timestamp
            return None
        if seq > self.top:
            shift = seq - self.top
            self.bits = ((self.bits << shift) | 1) & ((1 << self.size) - 1) if shift < self.size else 1
            self.top = seq
            self.last_time = max(self.last_time, timestamp)
            return None
        off = self.top - seq
        if off >= self.size:
            return "stale"
        if self.bits >> off & 1:
            return "replayed"
        self.bits |= 1 << off
        return None
