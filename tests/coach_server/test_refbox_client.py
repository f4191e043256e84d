"""The coach's RefBox client against the simulator's RefBox server and against a raw server
written here that sends several commands in one segment, one split across segments, garbage,
and drops the connection once."""

import asyncio

from coach_server.refbox_client import RefBoxClient
from shared.refbox_protocol import NulFramer, encode_msg, parse_msg
from sim.refbox import RefBoxServer


def worldstate(team):
    return lambda: {"type": "worldstate", "teamName": team, "intention": "", "robots": [], "balls": [], "obstacles": [], "ageMs": 0}


async def wait_for(cond, timeout=5.0):
    for _ in range(int(timeout / 0.02)):
        if cond():
            return True
        await asyncio.sleep(0.02)
    return False


async def test_sim_refbox_server_and_two_coaches():
    server = RefBoxServer("127.0.0.1", 0)
    port = await server.start()
    got = {"blue": [], "yellow": []}
    clients = [RefBoxClient("127.0.0.1", port, lambda c, t, r, team=team: got[team].append((c, t, r)), worldstate(team)) for team in ("blue", "yellow")]
    try:
        for c in clients:
            c.start()
        assert await wait_for(lambda: server.teams_connected() == {"blue", "yellow"})
        server.broadcast("KICKOFF", "blue")
        server.broadcast("START", None)
        server.broadcast("SUBSTITUTION", "yellow", robot_id=3)
        assert await wait_for(lambda: len(got["blue"]) == 3 and len(got["yellow"]) == 3)
        assert got["blue"] == [("KICKOFF", "own", None), ("START", "both", None), ("SUBSTITUTION", "opponent", 3)]
        assert got["yellow"] == [("KICKOFF", "opponent", None), ("START", "both", None), ("SUBSTITUTION", "own", 3)]
        assert all(c.worldstates_sent > 0 for c in clients)
    finally:
        for c in clients:
            await c.stop()
        await server.close()


async def test_framing_garbage_and_reconnect():
    connections = []
    received = []

    async def handle(reader, writer):
        connections.append(writer)
        framer = NulFramer()
        if len(connections) == 1:
            writer.write(encode_msg({"command": "WELCOME", "targetTeam": "224.16.32.127"}))
            # two commands in one segment, then one split in the middle
            writer.write(encode_msg({"command": "FREEKICK", "targetTeam": "224.16.32.127"}) + encode_msg({"command": "STOP", "targetTeam": ""}))
            whole = encode_msg({"command": "CORNER", "targetTeam": "224.16.32.127:1"})
            writer.write(whole[:7])
            await writer.drain()
            await asyncio.sleep(0.05)
            writer.write(whole[7:])
            writer.write(b"this is not json\0")
            writer.write(encode_msg({"command": "DANCE", "targetTeam": ""}))
            writer.write(encode_msg({"command": "START", "targetTeam": "", "robotID": "x"}))
            await writer.drain()
            await asyncio.sleep(0.2)
            data = await reader.read(65536)
            received.extend(parse_msg(m) for m in framer.feed(data))
            writer.close()  # drop the connection once
            return
        writer.write(encode_msg({"command": "WELCOME", "targetTeam": "224.16.32.127"}))
        writer.write(encode_msg({"command": "START", "targetTeam": ""}))
        await writer.drain()
        await asyncio.sleep(1.0)
        writer.close()

    server = await asyncio.start_server(handle, "127.0.0.1", 0)
    port = server.sockets[0].getsockname()[1]
    got = []
    client = RefBoxClient("127.0.0.1", port, lambda c, t, r: got.append((c, t)), worldstate("blue"))
    try:
        client.start()
        assert await wait_for(lambda: len(got) >= 4)
        assert got[:4] == [("FREEKICK", "own"), ("STOP", "both"), ("CORNER", "opponent"), ("START", "both")]
        assert client.rejected == 3
        assert client.connections == 2
        assert received and received[0]["type"] == "worldstate"
    finally:
        await client.stop()
        server.close()
        await server.wait_closed()


async def test_every_command_of_the_protocol_reaches_the_coach_with_its_target():
    """Every command of REFBOX.md, for our team, the other one and both, and the per-robot ones
    with a robotID, in one burst (many per TCP segment)."""
    from shared.refbox_protocol import ALL_COMMANDS, BOTH_TEAMS, ONE_ROBOT

    ours, theirs = "224.16.32.127", "224.16.32.127:1"
    sent = []
    for cmd in sorted(ALL_COMMANDS - {"WELCOME"}):
        if cmd in BOTH_TEAMS:
            sent.append(({"command": cmd, "targetTeam": ""}, (cmd, "both", None)))
        elif cmd in ONE_ROBOT:
            sent.append(({"command": cmd, "targetTeam": ours, "robotID": 4}, (cmd, "own", 4)))
            sent.append(({"command": cmd, "targetTeam": theirs, "robotID": 2}, (cmd, "opponent", 2)))
        else:
            sent.append(({"command": cmd, "targetTeam": ours}, (cmd, "own", None)))
            sent.append(({"command": cmd, "targetTeam": theirs}, (cmd, "opponent", None)))

    async def handle(reader, writer):
        writer.write(encode_msg({"command": "WELCOME", "targetTeam": ours}) + b"".join(encode_msg(m) for m, _ in sent))
        await writer.drain()
        await asyncio.sleep(2.0)
        writer.close()

    server = await asyncio.start_server(handle, "127.0.0.1", 0)
    port = server.sockets[0].getsockname()[1]
    got = []
    client = RefBoxClient("127.0.0.1", port, lambda c, t, r: got.append((c, t, r)), worldstate("blue"))
    try:
        client.start()
        assert await wait_for(lambda: len(got) >= len(sent))
        assert got == [want for _, want in sent]
        assert client.rejected == 0 and client.own_address == ours
    finally:
        await client.stop()
        server.close()
        await server.wait_closed()


async def test_fuzzed_refbox_stream_is_counted_and_the_commands_between_get_through():
    """Random bytes, truncated and bit-flipped JSON, a huge unterminated message: each framed
    piece that is not a command is counted and logged; the real commands in between arrive."""
    import random

    rng = random.Random(5)
    good = [encode_msg({"command": c, "targetTeam": ""}) for c in ("STOP", "START", "DROP_BALL", "START")]
    junk = []
    for i in range(60):
        k = i % 4
        if k == 0:
            junk.append(rng.randbytes(rng.randint(1, 200)).replace(b"\0", b"") + b"\0")
        elif k == 1:
            m = encode_msg({"command": "KICKOFF", "targetTeam": ""})
            junk.append(m[: rng.randint(1, len(m) - 2)] + b"\0")
        elif k == 2:  # a bit flipped in the command's name: no command of the protocol
            m = bytearray(encode_msg({"command": "CORNER", "targetTeam": ""})[:-1])
            at = m.index(b"CORNER") + rng.randrange(6)
            m[at] ^= 1 << rng.randrange(5)
            junk.append(bytes(m).replace(b"\0", b"") + b"\0")
        else:
            junk.append(b"[1, 2, 3]\0")

    async def handle(reader, writer):
        writer.write(encode_msg({"command": "WELCOME", "targetTeam": "224.16.32.127"}))
        for i, g in enumerate(good):
            writer.write(b"".join(junk[i * 15:(i + 1) * 15]) + g)
            await writer.drain()
            await asyncio.sleep(0.02)
        writer.write(b"{" + b"x" * 70000)  # never terminated: dropped by the framer, not kept
        await writer.drain()
        await asyncio.sleep(1.0)
        writer.close()

    server = await asyncio.start_server(handle, "127.0.0.1", 0)
    port = server.sockets[0].getsockname()[1]
    got = []
    client = RefBoxClient("127.0.0.1", port, lambda c, t, r: got.append(c), worldstate("blue"))
    try:
        client.start()
        assert await wait_for(lambda: len(got) >= 4)
        await asyncio.sleep(0.3)
        assert got == ["STOP", "START", "DROP_BALL", "START"]
        assert client.rejected == len(junk)
    finally:
        await client.stop()
        server.close()
        await server.wait_closed()
