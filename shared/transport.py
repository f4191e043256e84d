"""UDP endpoints with authentication, replay protection and the two delivery kinds of the
coach link (paper 3.2):

- *reliable* ("safe"): acknowledged, retransmitted, delivered exactly once and in order
  (start/stop, referee commands, roles, untyped orders);
- *latest-value* ("unsafe"): per channel the newest value wins; never retransmitted, an older
  value arriving after a newer one is dropped (ball and robot positions).

`SecureEndpoint` is the base: it decodes, authenticates and de-duplicates datagrams and counts
every rejection by reason and sender, never raising past the receive callback. `LinkEndpoint`
adds the coach-link envelope:

    {"ab": boot being acked, "ack": highest in-order reliable id received,
     "r": [[rid, type, payload], ...], "l": [[channel, seq, type, payload], ...],
     "tb": time base of the sender's clock (optional)}

Nothing here blocks: sends go through the link's `Impairment` straight to the socket, received
messages are appended to `inbox`, timers run in `tick(now)`, which the owner calls periodically
(the robot every cycle, the coach at its exchange rate). All times come from the owner's clock, so
lock-step runs work in simulation time.

Time bases. The impairment of a link runs on the *link clock* (`LinkEndpoint.link_time`):
simulation time in lock-step mode (a `FollowClock` without the offset it keeps for the time
before the game), the owner's clock in real time. One-way latency (`PeerLink.latency`) is the
datagram's timestamp to its arrival, both on the *shared clock* (`LinkEndpoint.shared_time`):
simulation time in lock-step, the machine's monotonic clock in real time. A sender puts the
base of its shared clock into every envelope ("tb": shared time = timestamp + tb) so that the
receiver can compare; a sender whose lock-step clock has not seen simulation time yet leaves it
out, and no latency is measured from that datagram.
"""

from __future__ import annotations

import asyncio
import bisect
import logging
import math
import os
import socket
from array import array
from collections import deque
from dataclasses import dataclass, field
from typing import Any, Callable

import orjson

from shared.clock import FollowClock, WallClock
from shared.impairment import Impairment, ImpairmentConfig
from shared.wire import MAX_PAYLOAD, Datagram, Kind, ReplayWindow, WireError, decode, encode, encode_body, payload_size

log = logging.getLogger(__name__)

Address = tuple[str, int]


def new_boot_id() -> int:
    return int.from_bytes(os.urandom(4), "big")


def clock_bases(clock: Callable[[], float]) -> tuple[float, float | None]:
    """(link base, shared base) of an owner's clock: link time = clock() + link base, shared
    time = clock() + shared base (None while a lock-step clock has no simulation time yet).
    Other clocks (tests) are their own link and shared clock."""
    if isinstance(clock, FollowClock):
        return -clock.offset, (-clock.offset if clock.base is not None else None)
    if isinstance(clock, WallClock):
        return 0.0, clock.t0
    return 0.0, 0.0


def tune_socket(sock: socket.socket, size: int = 1 << 20) -> None:
    """Loopback drops bursts with the default buffers: ask for 1 MiB each way."""
    for opt in (socket.SO_RCVBUF, socket.SO_SNDBUF):
        try:
            sock.setsockopt(socket.SOL_SOCKET, opt, size)
        except OSError:  # pragma: no cover - platform limits
            pass


@dataclass
class RejectStats:
    total: int = 0
    by_reason: dict[str, int] = field(default_factory=dict)
    by_sender: dict[str, int] = field(default_factory=dict)

    def add(self, reason: str, sender: str) -> None:
        self.total += 1
        self.by_reason[reason] = self.by_reason.get(reason, 0) + 1
        self.by_sender[sender] = self.by_sender.get(sender, 0) + 1


class SecureEndpoint(asyncio.DatagramProtocol):
    """An authenticated UDP endpoint. Subclasses implement `on_datagram`."""

    def __init__(self, key: bytes, sender_id: int, clock: Callable[[], float], accepted_senders: range | None = None) -> None:
        self.key = key
        self.sender_id = sender_id
        self.clock = clock
        self.boot = new_boot_id()
        self.seq = 0
        self.accepted_senders = accepted_senders
        self.windows: dict[int, ReplayWindow] = {}
        self.rejected = RejectStats()
        self.received = 0
        self.transport: asyncio.DatagramTransport | None = None
        self._log_budget = 20  # rejection log lines before going quiet (counts go on)

    # -- asyncio protocol ------------------------------------------------------------------------
    def connection_made(self, transport: asyncio.BaseTransport) -> None:
        self.transport = transport  # type: ignore[assignment]
        sock = transport.get_extra_info("socket")
        if sock is not None:
            tune_socket(sock)

    def error_received(self, exc: Exception) -> None:  # e.g. ICMP port unreachable on loopback
        log.debug("socket error: %s", exc)

    def datagram_received(self, data: bytes, addr: Address) -> None:
        try:
            dg = decode(data, self.key)
            if self.accepted_senders is not None and dg.sender not in self.accepted_senders:
                raise WireError("unknown_sender", f"sender id {dg.sender}")
            win = self.windows.get(dg.sender)
            if win is None:
                win = self.windows[dg.sender] = ReplayWindow()
            why = win.check(dg.boot, dg.seq, dg.timestamp)
            if why is not None:
                raise WireError(why, f"seq {dg.seq}")
            self.received += 1
            self.on_datagram(dg, addr)
        except WireError as e:
            self.reject(e.reason, addr, str(e))
        except (ValueError, TypeError, KeyError, IndexError) as e:
            self.reject("malformed", addr, f"{type(e).__name__}: {e}")
        except Exception:  # never let a datagram kill the process
            log.exception("error handling a datagram from %s:%s", *addr[:2])
            self.rejected.add("internal", f"{addr[0]}:{addr[1]}")

    def reject(self, reason: str, addr: Address, detail: str) -> None:
        self.rejected.add(reason, f"{addr[0]}:{addr[1]}")
        if self._log_budget > 0:
            self._log_budget -= 1
            log.warning("dropped datagram from %s:%s: %s", addr[0], addr[1], detail)

    def on_datagram(self, dg: Datagram, addr: Address) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    # -- sending ---------------------------------------------------------------------------------
    def pack(self, kind: int, payload: Any, body: bytes | None = None) -> bytes:
        """The next datagram; `body`: the payload's JSON if the caller has it already."""
        self.seq += 1
        if body is not None:
            return encode_body(kind, self.sender_id, self.boot, self.seq, self.clock(), body, self.key)
        return encode(kind, self.sender_id, self.boot, self.seq, self.clock(), payload, self.key)

    def send_to(self, data: bytes, addr: Address) -> None:
        if self.transport is not None and not self.transport.is_closing():
            try:
                self.transport.sendto(data, addr)
            except OSError as e:  # pragma: no cover - e.g. unreachable network
                log.debug("send to %s failed: %s", addr, e)


# ----------------------------------------------------------------------------------------------
# The coach link
# ----------------------------------------------------------------------------------------------


@dataclass
class Message:
    """A message delivered by a link, in order of arrival (reliable ones in sending order)."""

    peer: int
    type: str
    payload: Any
    reliable: bool
    sent_time: float  # sender's clock when the datagram carrying it was sent


@dataclass
class LinkCounters:
    """Per peer: datagrams this side sent and received on the link."""

    sent: int = 0  # datagrams handed to the link (before impairment)
    dropped_by_impairment: int = 0  # lost on purpose: loss model and outages
    rate_limited: int = 0  # dropped by the impairment's rate limit (not in dropped_by_impairment)
    retransmitted: int = 0  # reliable messages sent again
    delivered: int = 0  # datagrams received and accepted from this peer
    reliable_delivered: int = 0
    latest_superseded: int = 0  # latest-value messages dropped because a newer one had arrived
    reliable_stale: int = 0  # reliable messages numbered for an earlier run of this process (answered, not delivered)
    peer_restarts: int = 0  # times the peer came back with a new boot (our pending messages renumbered)


class LatencyRecord:
    """One-way latencies of the datagrams received from a peer, in seconds of the shared clock:
    the newest `window` for live figures (also kept sorted: they are asked for about as often
    as one arrives), and the whole run (up to `keep`) for the summary."""

    def __init__(self, window: int = 512, keep: int = 1_000_000) -> None:
        self.recent: deque[float] = deque(maxlen=window)
        self._recent_sorted: list[float] = []
        self.all = array("f")
        self.keep = keep

    def add(self, seconds: float) -> None:
        ordered = self._recent_sorted
        if len(self.recent) == self.recent.maxlen:
            del ordered[bisect.bisect_left(ordered, self.recent[0])]
        self.recent.append(seconds)
        bisect.insort(ordered, seconds)
        if len(self.all) < self.keep:
            self.all.append(seconds)

    def __len__(self) -> int:
        return len(self.all)

    @staticmethod
    def _ms_of(xs: list[float], q: float) -> float | None:
        """The q-quantile of sorted `xs`, in milliseconds."""
        if not xs:
            return None
        return round(1000.0 * xs[min(len(xs) - 1, max(0, math.ceil(q * len(xs)) - 1))], 2)

    def ms(self, q: float, whole_run: bool = False) -> float | None:
        """The q-quantile (0..1) in milliseconds, of the recent window or the whole run."""
        return self.ms_pair(q, q, whole_run)[0]

    def ms_pair(self, q0: float, q1: float, whole_run: bool = False) -> tuple[float | None, float | None]:
        """Two quantiles (e.g. p50 and p99) in milliseconds (the whole run: from one sort)."""
        xs = sorted(self.all) if whole_run else self._recent_sorted
        return self._ms_of(xs, q0), self._ms_of(xs, q1)


@dataclass
class _Pending:
    rid: int
    type: str
    payload: Any
    last_sent: float = float("-inf")
    tries: int = 0
    rto: float | None = None  # first retransmission timeout of this message (None: the link's RTO)
    steady: int = 0  # this many retransmissions after the first keep the first timeout (no backoff)
    acked: bool = False  # the peer acknowledged it (it is in the peer's inbox)


class PeerLink:
    """State of the link with one peer (one robot, or the coach)."""

    def __init__(self, peer: int, addr: Address | None, impairment: Impairment) -> None:
        self.peer = peer
        self.addr = addr
        self.impairment = impairment
        self.counters = LinkCounters()
        self.next_rid = 0
        self.unacked: dict[int, _Pending] = {}
        self.latest_out: dict[str, tuple[str, Any]] = {}
        self.latest_seq = 0
        # receive side
        self.rx_boot: int | None = None
        self.rx_next = 0
        self.rx_buffer: dict[int, tuple[str, Any]] = {}
        self.rx_latest: dict[str, int] = {}
        self.ack_due = False
        self.last_heard: float | None = None  # clock time of the last accepted datagram
        self.latency = LatencyRecord()
        self.rx_seqs: deque[int] = deque(maxlen=self.LOSS_WINDOW)  # wire sequence numbers of the newest accepted datagrams

    LOSS_WINDOW = 128

    def rx_loss(self, min_span: int = 24) -> float | None:
        """The share of the peer's datagrams that did not arrive, over its newest sequence numbers
        (the peer numbers every datagram it sends us, +1 each; duplicates are refused before this
        and reordering does not change the count). None until `min_span` numbers were spanned.
        Meaningful for a peer whose every datagram comes to us (a robot, seen by its coach)."""
        seqs = self.rx_seqs
        if len(seqs) < 2:
            return None
        span = max(seqs) - min(seqs) + 1
        if span < min_span:
            return None
        return max(0.0, 1.0 - len(seqs) / span)


class LinkEndpoint(SecureEndpoint):
    """One side of the star: the coach (many peers) or a robot (one peer, the coach, id 0)."""

    RTO = 0.08  # first retransmission after 80 ms of the owner's clock
    RTO_MAX = 0.32

    def __init__(
        self,
        key: bytes,
        sender_id: int,
        clock: Callable[[], float],
        accepted_senders: range | None = None,
        seed: int = 0,
        max_inbox: int = 10_000,
    ) -> None:
        super().__init__(key, sender_id, clock, accepted_senders)
        self.peers: dict[int, PeerLink] = {}
        self.inbox: deque[Message] = deque(maxlen=max_inbox)
        self.seed = seed
        self.on_new_address: Callable[[int, Address], None] | None = None

    def add_peer(self, peer: int, addr: Address | None = None, impairment: ImpairmentConfig | None = None) -> PeerLink:
        link = self.peers.get(peer)
        if link is None:
            link = self.peers[peer] = PeerLink(peer, addr, Impairment(impairment, seed=self.seed * 1009 + peer))
        else:
            if addr is not None:
                link.addr = addr
            if impairment is not None:
                link.impairment.configure(impairment)
        return link

    # -- receiving -------------------------------------------------------------------------------
    def on_datagram(self, dg: Datagram, addr: Address) -> None:
        if dg.kind != Kind.COACH_LINK:
            raise WireError("wrong_kind", f"kind {dg.kind}")
        env = dg.payload
        if not isinstance(env, dict):
            raise WireError("malformed", "envelope is not an object")
        rel = env.get("r", [])
        lat = env.get("l", [])
        if not isinstance(rel, list) or not isinstance(lat, list):
            raise WireError("malformed", "r/l are not lists")
        for item in rel:
            if not (isinstance(item, list) and len(item) == 3 and type(item[0]) is int and isinstance(item[1], str)):
                raise WireError("malformed", "reliable item")
        for item in lat:
            if not (isinstance(item, list) and len(item) == 4 and isinstance(item[0], str) and type(item[1]) is int):
                raise WireError("malformed", "latest item")
        link = self.peers.get(dg.sender)
        if link is None:
            link = self.add_peer(dg.sender)
        if link.addr != addr:
            link.addr = addr
            if self.on_new_address is not None:
                self.on_new_address(dg.sender, addr)
        link.counters.delivered += 1
        link.last_heard = now = self.clock()
        tb = env.get("tb")
        if type(tb) in (int, float) and math.isfinite(tb):
            own = clock_bases(self.clock)[1]
            if own is not None:
                link.latency.add(max(0.0, (now + own) - (dg.timestamp + tb)))
        if link.rx_boot != dg.boot:  # the peer (re)started: its reliable ids start afresh
            if link.rx_boot is not None:
                self._renumber(link)  # and what we still owe it is numbered afresh for it
            link.rx_boot, link.rx_next, link.rx_buffer, link.rx_latest = dg.boot, 0, {}, {}
            link.rx_seqs.clear()
        link.rx_seqs.append(dg.seq)
        # acknowledgements of what we sent
        ack, ab = env.get("ack"), env.get("ab")
        if isinstance(ack, int) and ab == self.boot:
            for rid in [r for r in link.unacked if r <= ack]:
                link.unacked.pop(rid).acked = True
        # reliable messages: in order, once. Ids numbered for an earlier run of this process
        # ("ab" names another boot of ours) are not ours to order: answer, so that the peer
        # learns our boot and numbers them afresh
        stale = ab is not None and ab != self.boot
        for rid, typ, payload in rel:
            link.ack_due = True
            if stale:
                link.counters.reliable_stale += 1
                continue
            if link.rx_next <= rid < link.rx_next + 4096 and rid not in link.rx_buffer:
                link.rx_buffer[rid] = (typ, payload)
        while link.rx_next in link.rx_buffer:
            typ, payload = link.rx_buffer.pop(link.rx_next)
            link.rx_next += 1
            link.counters.reliable_delivered += 1
            self.inbox.append(Message(dg.sender, typ, payload, True, dg.timestamp))
        # latest-value messages: newer than what this channel delivered
        for ch, lseq, typ, payload in lat:
            if lseq <= link.rx_latest.get(ch, -1):
                link.counters.latest_superseded += 1
                continue
            link.rx_latest[ch] = lseq
            self.inbox.append(Message(dg.sender, str(typ), payload, False, dg.timestamp))
        if link.ack_due and rel:
            self._flush_link(link)  # acknowledge at once: the sender's timer is short

    @staticmethod
    def _renumber(link: PeerLink) -> None:
        """The peer restarted: it expects reliable ids from 0 again. What it has not acked is
        renumbered from 0, in order, and sent at the next flush."""
        pending = [link.unacked[r] for r in sorted(link.unacked)]
        link.unacked = {}
        for i, p in enumerate(pending):
            p.rid, p.tries, p.last_sent = i, 0, float("-inf")
            link.unacked[i] = p
        link.next_rid = len(pending)
        link.counters.peer_restarts += 1

    # -- sending ---------------------------------------------------------------------------------
    def send_reliable(self, peer: int, typ: str, payload: Any, flush: bool = True, rto: float | None = None, steady: int = 0) -> _Pending:
        """Reliable delivery; `rto`: a shorter first retransmission timeout for a message that
        must arrive soon, and `steady`: that many more retransmissions at that timeout before the
        backoff (a referee command, 7: nine tries within 0.24 s, which at 30 % loss all fail
        once in 50,000).
        Returns the message's record: its `acked` turns True when the peer has acknowledged it."""
        link = self.peers.get(peer) or self.add_peer(peer)
        if payload_size([0, typ, payload]) > MAX_PAYLOAD - 64:
            raise ValueError(f"reliable message {typ} too large for one datagram")
        pending = link.unacked[link.next_rid] = _Pending(link.next_rid, typ, payload, rto=rto, steady=steady)
        link.next_rid += 1
        if flush:
            self._flush_link(link)
        return pending

    def send_latest(self, peer: int, channel: str, typ: str, payload: Any, flush: bool = True) -> None:
        link = self.peers.get(peer) or self.add_peer(peer)
        link.latest_out[channel] = (typ, payload)
        if flush:
            self._flush_link(link)

    def flush(self, peer: int) -> None:
        link = self.peers.get(peer)
        if link is not None:
            self._flush_link(link)

    def _flush_link(self, link: PeerLink, retransmit_only_due: bool = True) -> None:
        if link.addr is None:
            return  # no address yet: keep everything until the peer is heard from
        now = self.clock()
        rel: list[list[Any]] = []
        for p in link.unacked.values():
            rto = min((p.rto or self.RTO) * (1.5 ** max(0, p.tries - 1 - p.steady)), self.RTO_MAX)
            if p.tries == 0 or now - p.last_sent >= rto:
                if p.tries > 0:
                    link.counters.retransmitted += 1
                p.tries += 1
                p.last_sent = now
                rel.append([p.rid, p.type, p.payload])
        lat: list[list[Any]] = []
        for ch, (typ, payload) in link.latest_out.items():
            link.latest_seq += 1
            lat.append([ch, link.latest_seq, typ, payload])
        link.latest_out.clear()
        if not rel and not lat and not link.ack_due:
            return
        link.ack_due = False
        base: dict[str, Any] = {"ab": link.rx_boot, "ack": link.rx_next - 1}
        shared_base = clock_bases(self.clock)[1]
        if shared_base is not None:
            base["tb"] = round(shared_base, 6)  # in the size: every datagram carries it
        # the usual case, all in one datagram: the greedy packing below would not split it (its
        # estimate counts a comma before the first item of each list: two bytes more than this)
        env: dict[str, Any] = {**base, "r": rel, "l": lat}
        body = orjson.dumps(env)
        if len(body) + 2 <= MAX_PAYLOAD:
            self._emit(link, env, now, body)
            return
        # pack greedily into datagrams of at most MAX_PAYLOAD bytes
        items = [("r", x) for x in rel] + [("l", x) for x in lat]
        env = {**base, "r": [], "l": []}
        size = payload_size(env)
        for kind, x in items:
            s = payload_size(x) + 1
            if size + s > MAX_PAYLOAD and (env["r"] or env["l"]):
                self._emit(link, env, now)
                env = {**base, "r": [], "l": []}
                size = payload_size(env)
            env[kind].append(x)
            size += s
        self._emit(link, env, now)

    def _emit(self, link: PeerLink, env: dict[str, Any], now: float, body: bytes | None = None) -> None:
        link_base = clock_bases(self.clock)[0]
        data = self.pack(Kind.COACH_LINK, env, body)
        link.counters.sent += 1
        imp = link.impairment
        dropped, limited = imp.stats.dropped, imp.stats.rate_limited
        for d in imp.submit(now + link_base, data):
            self.send_to(d, link.addr)  # type: ignore[arg-type]
        link.counters.dropped_by_impairment += imp.stats.dropped - dropped
        link.counters.rate_limited += imp.stats.rate_limited - limited

    def link_time(self) -> float:
        """Now on the clock the impairments run on: simulation time in lock-step mode."""
        return self.clock() + clock_bases(self.clock)[0]

    def shared_time(self) -> float | None:
        """Now on the clock that all processes of a game share (None before a lock-step clock
        has seen simulation time)."""
        base = clock_bases(self.clock)[1]
        return None if base is None else self.clock() + base

    def cut(self, peer: int, seconds: float, start_shared: float | None = None) -> None:
        """Cut the link to `peer` for `seconds` from now, or from `start_shared` (shared-clock
        time, e.g. when another process ordered the cut). Datagrams already in flight arrive."""
        link = self.peers.get(peer) or self.add_peer(peer)
        start = self.link_time()
        if start_shared is not None:
            link_base, shared_base = clock_bases(self.clock)
            if shared_base is not None:
                start = start_shared - shared_base + link_base
        link.impairment.cut(start, seconds)

    def tick(self) -> None:
        """Timers: release delayed datagrams, retransmit what is unacknowledged, send due acks."""
        now = self.clock()
        link_now = now + clock_bases(self.clock)[0]
        for link in self.peers.values():
            if link.addr is None:
                continue
            for d in link.impairment.due(link_now):
                self.send_to(d, link.addr)
            if link.unacked or link.ack_due:
                self._flush_link(link)

    def unacked_peers(self, typ: str) -> list[int]:
        """The peers (heard from: with an address) that have not acknowledged a reliable
        message of type `typ` yet."""
        return sorted(p for p, link in self.peers.items() if link.addr is not None and any(m.type == typ for m in link.unacked.values()))

    def counters(self) -> dict[int, LinkCounters]:
        return {p: link.counters for p, link in self.peers.items()}


async def open_endpoint(endpoint: SecureEndpoint, host: str, port: int) -> tuple[asyncio.DatagramTransport, Address]:
    """Bind `endpoint` to (host, port) (port 0: a free one); returns the transport and the address."""
    loop = asyncio.get_running_loop()
    transport, _ = await loop.create_datagram_endpoint(lambda: endpoint, local_addr=(host, port))
    sockname = transport.get_extra_info("sockname")
    return transport, (sockname[0], sockname[1])  # type: ignore[return-value]
