import struct

import pytest

from shared.wire import HEADER_LEN, MAX_DATAGRAM, Kind, ReplayWindow, WireError, decode, encode

KEY = b"k" * 16


def test_round_trip():
    data = encode(Kind.COACH_LINK, 3, 77, 5, 1.25, {"a": [1, 2]}, KEY)
    dg = decode(data, KEY)
    assert (dg.kind, dg.sender, dg.boot, dg.seq, dg.timestamp, dg.payload) == (Kind.COACH_LINK, 3, 77, 5, 1.25, {"a": [1, 2]})
    assert len(data) <= MAX_DATAGRAM


@pytest.mark.parametrize(
    "mangle,reason",
    [
        (lambda d: d[:10], "malformed"),
        (lambda d: d + b"x" * 2000, "oversized"),
        (lambda d: b"XX" + d[2:], "malformed"),
        (lambda d: d[:2] + b"\x09" + d[3:], "version"),
        (lambda d: d[:-1] + bytes([d[-1] ^ 1]), "forged"),
        (lambda d: d[:HEADER_LEN] + b"[" + d[HEADER_LEN + 1 :], "forged"),
        (lambda d: d[:-20] + d[-16:], "malformed"),
    ],
)
def test_bad_datagrams_are_refused_with_a_reason(mangle, reason):
    data = encode(Kind.COACH_LINK, 1, 1, 1, 0.0, {"x": 1}, KEY)
    with pytest.raises(WireError) as e:
        decode(mangle(data), KEY)
    assert e.value.reason == reason


def test_other_key_is_forged():
    data = encode(Kind.COACH_LINK, 1, 1, 1, 0.0, {}, KEY)
    with pytest.raises(WireError) as e:
        decode(data, b"other")
    assert e.value.reason == "forged"


def test_valid_tag_but_bad_json_is_malformed():
    import hashlib
    import hmac

    body = b"{not json"
    head = struct.pack("!2sBBHIIdH", b"TB", 1, 10, 1, 1, 1, 0.0, len(body))
    msg = head + body
    data = msg + hmac.new(KEY, msg, hashlib.sha256).digest()[:16]
    with pytest.raises(WireError) as e:
        decode(data, KEY)
    assert e.value.reason == "malformed"


def test_oversized_payload_refused_at_encode():
    with pytest.raises(WireError):
        encode(Kind.COACH_LINK, 1, 1, 1, 0.0, {"x": "y" * 2000}, KEY)


def test_replay_window():
    w = ReplayWindow(size=8)
    assert w.check(1, 1, 0.0) is None
    assert w.check(1, 1, 0.0) == "replayed"
    assert w.check(1, 3, 0.1) is None
    assert w.check(1, 2, 0.1) is None  # late but inside the window
    assert w.check(1, 2, 0.1) == "replayed"
    assert w.check(1, 20, 0.2) is None
    assert w.check(1, 5, 0.2) == "stale"
    # a restarted sender (new boot) starts again at 1
    assert w.check(2, 1, 0.3) is None
    # an old boot's datagram replayed later is refused
    assert w.check(1, 21, 0.1) == "replayed"


@pytest.mark.parametrize("key_len", [0, 16, 64, 65, 200])
def test_tag_is_hmac_sha256(key_len):
    import hmac
    import os

    from shared.wire import TAG_LEN, _tag

    key = os.urandom(key_len)
    for n in (0, 55, 64, 1400):
        msg = os.urandom(n)
        assert _tag(key, msg) == hmac.digest(key, msg, "sha256")[:TAG_LEN]
