"""The coach computer of one team (`tribots coach`), the hub of the star network (paper 3.2, 5.2).

- Robots talk only to the coach over UDP (`shared.transport.LinkEndpoint`); the coach keeps each
  robot's newest state, tells every robot about its team-mates and the team's ball 5-7 times a
  second (latest-value), assigns roles (reliable) and forwards the captain's and other untyped
  messages.
- It is a client of the RefBox (the simulator's automatic referee or a real MSL RefBox) and
  forwards every command reliably to every robot of the team, also to robots not heard from yet
  (they get the commands once they are), in order.
- When a simulator is attached it subscribes to its truth stream, to show truth on the dashboard
  and to measure each robot's believed pose against it. Nothing of it is sent to the robots.
- It serves the dashboard: REST + WebSocket (FastAPI, uvicorn, in this event loop) and a Viser 3D
  view (its own thread and port).
- Behaviour trees (paper 5.1.5, Figure 10): it puts each robot's tree structure together from
  its parts (`TreeAssembler`), keeps the activity that comes with every state, asks a robot for
  its structure when it does not have the version the robot runs, and serves both
  (`behavior_tree`, GET /api/robots/{n}/behavior); the snapshot carries only the activity.
- Links (issue 5, "Impairment, live"): each robot's link health in the snapshot, the summary and
  GET /api/links (`link_stats`); the impairment of each direction read and changed while the
  game runs, through `coach_server.link_control.LinkControl` (`link_impairment`,
  `set_link_impairment`, `set_links_impairment`, `link_outage`, `link_changes`).
"""

from __future__ import annotations

import asyncio
import bisect
import json
import logging
import hmac
import math
import secrets
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from coach_server.link_control import LinkControl
from coach_server.refbox_client import RefBoxClient
from coach_server.roles import Candidate, OptimalRoleAssigner, TeamSituation
from coach_server.filters import CoachCommands, FilterChain, SenderRate, load_filter
from coach_server.strategy_control import StrategyControl
from dashboard.models import (
    BallView,
    BehaviorActivityView,
    BehaviorNodeView,
    BehaviorTreeView,
    DIRECTION_NAMES,
    LinkChange,
    LinkImpairmentView,
    LinkStats,
    PoseRobot,
    PoseView,
    RefereeEvent,
    RefereeView,
    RobotView,
    TeamSnapshot,
    TruthView,
)
from shared.clock import make_clock
from shared.config import TribotsConfig, configured_api_token
from shared.process import on_stop_signal
from shared.geometry import team_sign, to_team_frame
from shared.impairment import ImpairmentConfig
from shared.link_quality import quiet_limit_s, state_rate_hz
from shared.strategy import StrategyParameters, starting_parameters
from shared.messages import (
    BallMsg,
    BehaviorActivityMsg,
    BehaviorStructure,
    BehaviorTreeMsg,
    BehaviorTreeRequestMsg,
    LinkQualityMsg,
    MateMsg,
    RefereeMsg,
    RobotStateMsg,
    RoleMsg,
    TeamStateMsg,
    TextMsg,
    dump,
    parse,
)
from shared.simlink import MonitorFrame
from shared.transport import Address, LinkEndpoint, SecureEndpoint, open_endpoint
from shared.wire import Datagram, Kind, key_bytes

log = logging.getLogger(__name__)


TREE_ASK_AFTER_S = 1.0  # a robot's tree structure missing this long: ask the robot for it
TREE_ASK_EVERY_S = 2.0  # and again at this interval until it is complete


class TreeAssembler:
    """A robot's behaviour-tree structures, put together from their parts (`BehaviorTreeMsg`),
    which may come in any order, repeated, and of several versions at once. Keeps the parts of
    the newest `KEEP` unfinished versions and the newest `KEEP` complete structures."""

    KEEP = 3

    def __init__(self) -> None:
        self.pending: dict[str, dict[int, BehaviorTreeMsg]] = {}
        self.complete: dict[str, BehaviorStructure] = {}
        self._part_counts: dict[str, int] = {}
        self.rejected = 0  # parts that did not make a consistent structure

    def add(self, part: BehaviorTreeMsg) -> BehaviorStructure | None:
        """Take a part; the structure if this part completed it."""
        if part.v in self.complete:
            self.complete[part.v] = self.complete.pop(part.v)  # the newest used last
            return None
        parts = self.pending.pop(part.v, {})
        self.pending[part.v] = parts
        while len(self.pending) > self.KEEP:
            del self.pending[next(iter(self.pending))]
        parts.setdefault(part.part, part)
        if len(parts) < part.parts:
            return None
        del self.pending[part.v]
        try:
            structure = BehaviorStructure.from_parts(parts.values())
        except ValueError as e:
            self.rejected += len(parts)
            log.warning("behaviour tree %s dropped: %s", part.v, e)
            return None
        self.complete[part.v] = structure
        self._part_counts[part.v] = part.parts
        while len(self.complete) > self.KEEP:
            self._part_counts.pop(next(iter(self.complete)), None)
            del self.complete[next(iter(self.complete))]
        return structure

    def get(self, version: str) -> BehaviorStructure | None:
        return self.complete.get(version)

    def progress(self, version: str) -> tuple[int, int]:
        """(parts received, parts in all) of a version; (0, 0) if none was received."""
        if version in self.complete:
            n = self._part_counts.get(version, 1)
            return n, n
        parts = self.pending.get(version)
        if not parts:
            return 0, 0
        return len(parts), next(iter(parts.values())).parts


REFEREE_RTO_S = 0.03  # referee commands are retransmitted sooner than other reliable messages ...
REFEREE_STEADY = 7  # ... and eight times at that pace before any backoff (at 30 % loss all nine tries fail once in 50,000)
REFEREE_FLUSH_S = 2.0  # s at most a stopping coach goes on retransmitting unacknowledged referee commands ...
REFEREE_FLUSH_MIN_S = 0.05  # ... and at least this long reading what the RefBox sent last


def api_token_for(tc: Any, team: str) -> tuple[str, bool]:
    """The bearer token that REST changes need: the configuration's, else the environment's
    (TRIBOTS_API_TOKEN_BLUE / _YELLOW, then TRIBOTS_API_TOKEN), else a new random one (True: it
    was generated and must be told to the user)."""
    token = configured_api_token(tc.api_token, team)
    return (token, False) if token else (secrets.token_urlsafe(18), True)


def bearer_check(token: str) -> Callable[[Any], None]:
    """`authorize_write` for the dashboard app: "Authorization: Bearer <token>" or 401/403."""
    from fastapi import HTTPException

    expected = token.encode()

    def check(request: Any) -> None:
        auth = request.headers.get("authorization", "")
        scheme, _, given = auth.partition(" ")
        if scheme.lower() != "bearer" or not given:
            raise HTTPException(status_code=401, detail="changes need 'Authorization: Bearer <token>' (the coach printed "
                                "its token at start-up, or see teams.<team>.api_token)", headers={"WWW-Authenticate": "Bearer"})
        if not hmac.compare_digest(given.strip().encode(), expected):
            raise HTTPException(status_code=403, detail="wrong API token")

    return check


POSE_EPISODE_M = 0.5  # m: a belief this far off the truth is an episode of the game's report ...
POSE_EPISODE_GAP_S = 0.5  # s: ... that ends when it is this long within it
POSE_EPISODES_KEPT = 50


@dataclass
class PoseEpisode:
    """A time in which a robot's believed pose was over POSE_EPISODE_M off the truth: when, how
    far at most, where it believed itself and was at the start, and what the robot said of its
    pose meanwhile (quality, lost) and was doing at the start."""

    start: float
    end: float
    max_m: float
    belief: tuple[float, float, float]
    truth: tuple[float, float, float]
    behavior: str
    quality_min: float
    states: int = 1
    lost_states: int = 0

    def note(self, t: float, err: float, quality: float, lost: bool) -> None:
        self.end = t
        self.max_m = max(self.max_m, err)
        self.quality_min = min(self.quality_min, quality)
        self.states += 1
        self.lost_states += int(lost)

    def view(self) -> dict[str, Any]:
        return {
            "t": round(self.start, 2), "duration_s": round(self.end - self.start, 2), "max_m": round(self.max_m, 2),
            "belief": [round(v, 2) for v in self.belief], "truth": [round(v, 2) for v in self.truth],
            "behavior": self.behavior, "quality_min": round(self.quality_min, 2),
            "lost_share": round(self.lost_states / self.states, 2),
        }


@dataclass
class RobotRecord:
    number: int
    state: RobotStateMsg | None = None
    heard: float | None = None  # coach clock of the newest state
    role: str = ""
    malformed: int = 0
    pose_errors: list[float] = field(default_factory=list)
    pose_episodes: list[PoseEpisode] = field(default_factory=list)  # times the belief was far off
    pose_episodes_not_kept: int = 0  # beyond POSE_EPISODES_KEPT: counted only
    ball_errors: list[float] = field(default_factory=list)
    texts_from: int = 0
    trees: TreeAssembler = field(default_factory=TreeAssembler)
    tree_missing_since: float | None = None  # coach clock since the running version is missing
    tree_asked: float = -math.inf  # coach clock of the last request for the structure
    tree_requests: int = 0
    # the uplink as the coach measures it (shared.link_quality): loss, and the silence after
    # which the robot counts as gone; what was last told to the robot, and when
    up_loss: float | None = None
    quiet_limit_s: float | None = None
    quality_told: tuple[float, float] | None = None
    quality_told_at: float = -math.inf
    was_active: bool = False
    role_msg: Any = None  # the reliable record of the last role sent (shared.transport: .acked)
    role_was: str = ""  # the role before that one
    keeper_waiting: bool = False  # assigned the goal, waiting for the old goalkeeper to leave it
    dropouts: int = 0  # times the coach took the robot for gone (it was active at the exchange before)

    @property
    def tree_activity(self) -> BehaviorActivityMsg | None:
        return self.state.tree if self.state is not None else None


def _resolve(fut: asyncio.Future) -> None:
    if not fut.done():
        fut.set_result(None)


class MonitorEndpoint(SecureEndpoint):
    """Receives the simulator's truth stream (subscribing once a second)."""

    def __init__(self, coach: "CoachServer", key: bytes) -> None:
        super().__init__(key, sender_id=40 + (0 if coach.team == "blue" else 1), clock=coach.clock, accepted_senders=range(0, 1))
        self.coach = coach

    def on_datagram(self, dg: Datagram, addr: Address) -> None:
        if dg.kind != Kind.MONITOR_FRAME:
            raise ValueError(f"unexpected datagram kind {dg.kind}")
        self.coach.on_monitor(MonitorFrame.from_dict(dg.payload))


class CoachServer:
    def __init__(self, cfg: TribotsConfig, team: str, stats_path: str | None = None, use_sim: bool = True, dashboard: bool = True) -> None:
        self.cfg, self.team = cfg, team
        self.tc = cfg.team(team)
        self.mode = cfg.game.mode
        self.clock = make_clock(self.mode)
        self.numbers = list(range(1, cfg.game.team_size + 1))
        self.link = LinkEndpoint(key_bytes(self.tc.key), 0, self.clock, accepted_senders=range(1, 16), seed=cfg.game.seed)
        for n in self.numbers:
            self.link.add_peer(n, None, cfg.link_impairment(team, n, "down"))
        self.robots: dict[int, RobotRecord] = {n: RobotRecord(n) for n in self.numbers}
        self.link_control = LinkControl(self)
        behavior = self.tc.behavior or cfg.robot.behavior
        self.strategy = StrategyControl(self, starting_parameters(behavior, self.tc.strategy), source="configuration")
        self.referee_by_hand_log: list[dict[str, Any]] = []
        plugged = []
        for name in cfg.coach.message_filters:
            try:
                plugged.append(load_filter(name))
            except Exception as e:  # a bad plug-in name: said clearly, and the coach goes on without it
                log.error("coach.message_filters: cannot load %r (%s: %s); going on without it", name, type(e).__name__, e)
        self.filters = FilterChain([SenderRate(), CoachCommands(), *plugged])
        self.api_token, self.api_token_generated = api_token_for(self.tc, team)
        self.roles = OptimalRoleAssigner()
        self.on_strategy(self.strategy.params)
        cam = (cfg.robot.components.get("camera") or {}).get("params") or {}
        # robots that carry the goalkeeper's stereo pair (the omni camera's stereo_numbers)
        self.keeper_handovers_waited = 0
        self._first_heard: float | None = None  # coach clock of the first robot state
        self.keeper_cameras = frozenset(cam.get("stereo_numbers", (1,))) if cfg.robot.camera == "omni" else frozenset()
        self.captain: int | None = None
        self.referee_log: list[RefereeMsg] = []
        self.score = {"blue": 0, "yellow": 0}
        self.second_half = False
        self.phase = "stopped"
        self.use_sim = use_sim
        self.dashboard = dashboard
        self.monitor = MonitorEndpoint(self, key_bytes(cfg.sim.key)) if use_sim else None
        self.truth: deque[MonitorFrame] = deque(maxlen=400)
        self.cpu_at_first_truth: float | None = None  # CPU seconds used when the game began
        self._second_half_played = False
        self.truth_times: deque[float] = deque(maxlen=400)
        refbox = self.tc.refbox or f"{cfg.sim.host}:{cfg.sim.refbox_port}"
        host, _, port = refbox.rpartition(":")
        self.refbox = RefBoxClient(host or "127.0.0.1", int(port), self.on_referee, self.worldstate)
        self.stats_path = stats_path
        self.stop_requested = False
        self.http_port: int | None = None
        self.viser_port: int | None = None
        self.viser = None
        self.texts: deque[TextMsg] = deque(maxlen=100)
        self.ball: BallMsg | None = None
        self._stop_event = asyncio.Event()
        # a new truth frame (lock-step: the loop wakes on it, see `_wait_for_truth`)
        self._truth_new = False
        self._truth_waiter: asyncio.Future | None = None

    # -- robots ------------------------------------------------------------------------------------
    def active(self, n: int) -> bool:
        """Heard from within the robot's quiet limit: `coach.inactive_after_s`, longer on a lossy
        uplink (`_measure_links`)."""
        r = self.robots.get(n)
        if r is None or r.heard is None:
            return False
        limit = r.quiet_limit_s if r.quiet_limit_s is not None else self.cfg.coach.inactive_after_s
        return self.clock() - r.heard <= limit

    def _measure_links(self) -> None:
        """Each robot's uplink loss (gaps in its datagram numbers) and latency spread make its
        quiet limit; the robot is told them (latest-value, when they change or every 2 s), so that
        it sends its state more often on a lossy link (`shared.link_quality`)."""
        now = self.clock()
        base = self.cfg.coach.inactive_after_s
        for n in self.numbers:
            rec, link = self.robots[n], self.link.peers[n]
            loss = link.rx_loss()
            p50, p99 = link.latency.ms_pair(0.50, 0.99)
            jitter = (p99 - p50) / 1000.0 if p50 is not None and p99 is not None else 0.0
            hz = state_rate_hz(self.cfg.robot.exchange_hz, loss, base)
            rec.up_loss = loss
            rec.quiet_limit_s = quiet_limit_s(base, loss, hz, jitter, max(base, self.cfg.coach.inactive_after_max_s))
            told = (round(loss or 0.0, 2), round(20.0 * rec.quiet_limit_s) / 20.0)
            if link.addr is not None and (told != rec.quality_told or now - rec.quality_told_at >= 2.0):
                rec.quality_told, rec.quality_told_at = told, now
                msg = LinkQualityMsg(up_loss=told[0], inactive_after_s=base, quiet_limit_s=told[1])
                self.link.send_latest(n, "quality", "link_quality", dump(msg), flush=False)

    def _take_messages(self) -> None:
        inbox = self.link.inbox
        while inbox:
            m = inbox.popleft()
            rec = self.robots.get(m.peer)
            if rec is None:
                log.warning("message from robot %d, which is not in this team of %d", m.peer, len(self.numbers))
                continue
            try:
                msg = parse(m.type, m.payload)
            except ValueError as e:
                rec.malformed += 1
                log.warning("dropped a %r message from robot %d: %s", m.type, m.peer, e)
                continue
            if isinstance(msg, RobotStateMsg):
                if msg.number != m.peer:
                    rec.malformed += 1
                    log.warning("robot %d sent the state of robot %d; dropped", m.peer, msg.number)
                    continue
                rec.state, rec.heard = msg, self.clock()
                self._measure(rec, msg)
            elif isinstance(msg, TextMsg):
                rec.texts_from += 1
                self.relay_text(TextMsg(sender=m.peer, to=msg.to, text=msg.text))
            elif isinstance(msg, BehaviorTreeMsg):
                if rec.trees.add(msg) is not None:
                    log.info("robot %d: behaviour tree %s of %d nodes", m.peer, msg.v, msg.total)
            else:
                rec.malformed += 1
                log.warning("robot %d sent a %s, which robots do not send", m.peer, m.type)

    def relay_text(self, msg: TextMsg) -> None:
        """Untyped messages: through the filter chain (`coach_server.filters`), then to the
        coach, to one robot, or to all (but the sender)."""
        for m in self.filters(msg, self):
            self.texts.append(m)
            if m.to == "coach":
                continue
            targets = self.numbers if m.to == "all" else [m.to] if m.to in self.robots else []
            for n in targets:
                if n != m.sender:
                    self.link.send_reliable(n, "text", dump(m))

    def _fuse_ball(self) -> None:
        """The team's ball: the freshest confident own observation among the active robots."""
        best: tuple[float, BallMsg] | None = None
        now = self.clock()
        for n in self.numbers:
            r = self.robots[n]
            if not self.active(n) or r.state is None or r.state.ball is None:
                continue
            b = r.state.ball
            age = b.age + (now - (r.heard or now))
            score = b.confidence * (1.0 if r.state.ball_seen else 0.3) / (1.0 + age)
            if best is None or score > best[0]:
                best = (score, b.model_copy(update={"age": min(age, 1e5)}))
        self.ball = best[1] if best else None

    def _choose_captain(self) -> None:
        """The robot in ball possession leads; of two claims, the one whose ball is nearer to the
        team's ball (then the lower number) wins, the same way for every party."""
        claims = [
            self.robots[n] for n in self.numbers if self.active(n) and self.robots[n].state and self.robots[n].state.ball_possession
        ]
        if not claims:
            self.captain = None
            return
        b = self.ball

        def key(r: RobotRecord) -> tuple[float, int]:
            s = r.state
            assert s is not None
            d = math.hypot(s.x - b.x, s.y - b.y) if b is not None else 0.0
            return (round(d, 1), r.number)

        self.captain = min(claims, key=key).number

    def _assign_roles(self) -> None:
        """Roles for the robots heard from. At start-up the robots play the roles they compute
        themselves from their numbers (`robot_agent.role_fallback`); the coach takes over once it
        has heard every robot, or `coach.assign_grace_s` after the first, so that a robot whose
        first state is late (a slow link) is not left out of the first assignment, playing its
        own role beside the one the coach gave another."""
        if self.roles.epoch == 0:  # nothing assigned yet
            heard = [self.robots[n].heard for n in self.numbers if self.robots[n].heard is not None]
            if not heard:
                return
            if self._first_heard is None:
                self._first_heard = min(heard)
            if len(heard) < len(self.numbers) and self.clock() - self._first_heard < self.cfg.coach.assign_grace_s:
                return
        active = []
        for n in self.numbers:
            rec = self.robots[n]
            s, now_active = rec.state, self.active(n)
            if rec.was_active and not now_active:
                rec.dropouts += 1
                log.info("robot %d taken for gone: silent for %.2f s", n, self.clock() - (rec.heard or 0.0))
            rec.was_active = now_active
            if s is not None and now_active:
                active.append(Candidate(n, s.x, s.y, stuck=s.stuck, lost=s.lost, keeper_camera=n in self.keeper_cameras))
        team = TeamSituation((self.ball.x, self.ball.y) if self.ball else None, possession=self.captain is not None)
        roles = self.roles.assign(active, team)
        self._send_roles(roles)

    def _send_roles(self, roles: dict[int, str]) -> None:
        """Tell each robot whose role changed its new one (reliable). The goal is handed over:
        the new goalkeeper is told only once the goalkeeper it replaces has acknowledged its new
        role (or is gone), so that two robots are never both goalkeeper longer than a robot takes
        to read its inbox; on a slow link the goal stays empty for that round trip instead
        (`keeper_handovers_waited` counts the handovers that had to wait an exchange or more)."""
        keeper_leaving = any(
            self.active(m) and (rec.role == "goalkeeper" or (rec.role_msg is not None and rec.role_was == "goalkeeper" and not rec.role_msg.acked))
            for m, rec in self.robots.items()
            if roles.get(m) != "goalkeeper"
        )
        for n, role in roles.items():
            rec = self.robots[n]
            if role != "goalkeeper":
                rec.keeper_waiting = False
            if rec.role == role:
                continue
            if role == "goalkeeper" and keeper_leaving:
                if not rec.keeper_waiting:
                    rec.keeper_waiting = True
                    self.keeper_handovers_waited += 1
                continue
            rec.keeper_waiting = False
            rec.role_was, rec.role = rec.role, role
            rec.role_msg = self.link.send_reliable(n, "role", dump(RoleMsg(role=role, epoch=self.roles.epoch)))

    def _send_team_state(self) -> None:
        now = self.clock()
        mates = []
        for n in self.numbers:
            r = self.robots[n]
            if self.active(n) and r.state is not None:
                s = r.state
                mates.append(MateMsg(number=n, x=s.x, y=s.y, phi=s.phi, vx=s.vx, vy=s.vy, role=r.role or s.role,
                                     ball_possession=s.ball_possession, age=max(0.0, now - (r.heard or now))))
        msg = dump(TeamStateMsg(time=now, mates=mates, ball=self.ball, captain=self.captain))
        for n in self.numbers:
            self.link.send_latest(n, "team", "team_state", msg)

    def _ask_for_trees(self) -> None:
        """Ask each active robot whose running tree structure the coach lacks (it restarted, or
        parts were lost) for it, after `TREE_ASK_AFTER_S` and then every `TREE_ASK_EVERY_S`
        (latest-value: the repetition is the retransmission)."""
        now = self.clock()
        for n in self.numbers:
            rec = self.robots[n]
            activity = rec.tree_activity
            if activity is None or not self.active(n) or rec.trees.get(activity.v) is not None:
                rec.tree_missing_since = None
                continue
            if rec.tree_missing_since is None:
                rec.tree_missing_since = now
            if now - rec.tree_missing_since >= TREE_ASK_AFTER_S and now - rec.tree_asked >= TREE_ASK_EVERY_S:
                rec.tree_asked = now
                rec.tree_requests += 1
                have = next(reversed(rec.trees.complete), "")
                self.link.send_latest(n, "tree_request", "behavior_tree_request", dump(BehaviorTreeRequestMsg(have=have)))

    def exchange(self) -> None:
        """One exchange of the coach: 5-7 times a second."""
        self._take_messages()
        self._measure_links()
        self._fuse_ball()
        self._choose_captain()
        self._assign_roles()
        self._send_team_state()
        self._ask_for_trees()
        self.link_control.maintain()
        self.strategy.maintain()

    def send_message(self, to: str | int, text: str, source: str) -> list[dict[str, Any]]:
        """An untyped message from the REST API (sender 0, the coach), through the filters."""
        if isinstance(to, int) and to not in self.robots:
            raise LookupError(f"no robot {to} in team {self.team}")
        before = len(self.texts)
        log.info("message from %s to %s: %s", source, to, text[:120])
        self.relay_text(TextMsg(sender=0, to=to, text=text))  # type: ignore[arg-type]
        return [m.model_dump() for m in list(self.texts)[before:]]

    def messages(self) -> list[dict[str, Any]]:
        return [m.model_dump() for m in self.texts]

    def referee_by_hand(self, command: str, target: str, robot_id: int | None, source: str) -> dict[str, Any]:
        """A referee command given by a person through the API or the dashboard (a training
        game with real robots, or an override): to this team's robots, as the RefBox's are."""
        log.info("referee by hand from %s: %s (%s)", source, command, target)
        self.referee_by_hand_log.append({"time": round(self.clock(), 3), "source": source, "command": command, "target": target})
        self.on_referee(command, target, robot_id)
        return self.referee_log[-1].model_dump()

    def strategy_view(self) -> dict[str, Any]:
        return self.strategy.view()

    def set_strategy(self, values: dict[str, Any], source: str) -> dict[str, Any]:
        return self.strategy.change(values, source)

    def on_strategy(self, params: StrategyParameters) -> None:
        """A new strategy: what the coach itself decides with it (the formation of the roles)."""
        self.roles.formation_style = params.formation
    # -- referee -----------------------------------------------------------------------------------
    def on_referee(self, command: str, target: str, robot_id: int | None) -> None:
        msg = RefereeMsg(index=len(self.referee_log), command=command, target=target, robot_id=robot_id, time=self.clock())
        self.referee_log.append(msg)
        if command == "SECOND_HALF":
            self.second_half = True
        elif command == "GOAL":
            scorer = self.team if target == "own" else ("yellow" if self.team == "blue" else "blue")
            self.score[scorer] += 1
        if command == "START":
            self.phase = "running"
        elif command in ("STOP", "HALF_TIME", "END_GAME", "GAMEOVER"):
            self.phase = "stopped" if command == "STOP" else "ended" if command in ("END_GAME", "GAMEOVER") else "half_time"
        elif command not in ("FIRST_HALF", "SECOND_HALF", "GOAL"):
            self.phase = "set_piece"
        data = dump(msg)
        for n in self.numbers:
            self.link.send_reliable(n, "referee", data, rto=REFEREE_RTO_S, steady=REFEREE_STEADY)
        log.info("referee: %s (%s)", command, target)

    def worldstate(self) -> dict[str, Any]:
        """The team's world state for the RefBox (MSLWMD schema)."""
        robots = []
        now = self.clock()
        for n in self.numbers:
            r = self.robots[n]
            if r.state is None:
                continue
            s = r.state
            robots.append({
                "id": n,
                "pose": [round(s.x, 3), round(s.y, 3), round(s.phi, 3)],
                "targetPose": [round(s.x, 3), round(s.y, 3), round(s.phi, 3)],
                "velocity": [round(s.vx, 3), round(s.vy, 3), round(s.omega, 3)],
                "intention": s.behavior or r.role,
                "batteryLevel": 100.0,
                "ballEngaged": 1 if s.ball_possession else 0,
            })
        balls = []
        if self.ball is not None:
            b = self.ball
            balls.append({"position": [b.x, b.y, b.z], "velocity": [b.vx, b.vy, 0.0], "confidence": b.confidence})
        age = min((now - r.heard for r in self.robots.values() if r.heard is not None), default=0.0)
        return {
            "type": "worldstate",
            "teamName": self.team,
            "intention": "attack" if self.captain is not None else "defend",
            "robots": robots,
            "balls": balls,
            "obstacles": [],
            "ageMs": int(max(0.0, age) * 1000),
        }

    # -- truth -------------------------------------------------------------------------------------
    def on_monitor(self, f: MonitorFrame) -> None:
        if self.cpu_at_first_truth is None:
            self.cpu_at_first_truth = time.process_time()
        if self.truth and f.time <= self.truth[-1].time:
            return
        self.truth.append(f)
        self.truth_times.append(f.time)
        self.clock.update(f.time)
        self._truth_new = True
        w = self._truth_waiter
        if w is not None and not w.done():
            w.set_result(None)

    async def _wait_for_truth(self, timeout: float) -> None:
        """Until a truth frame newer than the last wait's arrives, or `timeout` (wall) passes: a
        future and a timer, not `asyncio.wait_for`, which makes a task of every wait (the loop
        waits once or twice a simulated step)."""
        if not self._truth_new:
            loop = asyncio.get_running_loop()
            fut = self._truth_waiter = loop.create_future()
            timer = loop.call_later(timeout, _resolve, fut)
            try:
                await fut
            finally:
                timer.cancel()
                self._truth_waiter = None
        self._truth_new = False

    def truth_at(self, t: float) -> MonitorFrame | None:
        if not self.truth:
            return None
        times = self.truth_times
        i = bisect.bisect_left(times, t)
        cands = [j for j in (i - 1, i) if 0 <= j < len(times)]
        j = min(cands, key=lambda j: abs(times[j] - t))
        return self.truth[j] if abs(times[j] - t) <= 0.1 else None

    def _truth_between(self, t: float) -> tuple[MonitorFrame, MonitorFrame, float] | None:
        """The two truth frames around time t and the interpolation weight of the later one
        (truth comes at 15 Hz: a robot at 2 m/s moves 13 cm between frames)."""
        times = self.truth_times
        i = bisect.bisect_left(times, t)
        if i == 0 or i >= len(times):
            return None
        t0, t1 = times[i - 1], times[i]
        if t1 - t0 > 0.2 or t1 <= t0:
            return None
        return self.truth[i - 1], self.truth[i], (t - t0) / (t1 - t0)

    def _measure(self, rec: RobotRecord, s: RobotStateMsg) -> None:
        """Belief against truth. Not measured during the half-time break (from the change of ends
        until the referee's START of the second half): people carry the robots then, and the
        simulator moves them before they have heard of it."""
        f = self.truth_at(s.time)
        if f is None:
            return
        if f.second_half and not self._second_half_played:
            if f.referee != "START":  # the break lasts until the second half's START
                return
            self._second_half_played = True
        sign = team_sign(self.team, f.second_half)
        pair = self._truth_between(s.time)
        if pair is not None and pair[0].second_half == pair[1].second_half:
            a, b, w = pair
        else:
            a, b, w = f, f, 0.0
        ra = next((r for r in a.robots if r.team == self.team and r.number == s.number), None)
        rb = next((r for r in b.robots if r.team == self.team and r.number == s.number), None)
        if ra is not None and rb is not None:
            gx, gy = ra.x + w * (rb.x - ra.x), ra.y + w * (rb.y - ra.y)
            err = math.hypot(sign * gx - s.x, sign * gy - s.y)
            rec.pose_errors.append(err)
            if err > POSE_EPISODE_M:
                eps = rec.pose_episodes
                if eps and s.time - eps[-1].end <= POSE_EPISODE_GAP_S:
                    eps[-1].note(s.time, err, s.pose_quality, s.lost)
                elif len(eps) >= POSE_EPISODES_KEPT:
                    rec.pose_episodes_not_kept += 1
                else:
                    tphi = ra.phi + (0.0 if sign > 0 else math.pi)
                    eps.append(PoseEpisode(s.time, s.time, err, (s.x, s.y, s.phi), (sign * gx, sign * gy, math.remainder(tphi, math.tau)),
                                           s.behavior, s.pose_quality, lost_states=int(s.lost)))
        if s.ball is not None and s.ball_seen:
            bx, by = a.ball[0] + w * (b.ball[0] - a.ball[0]), a.ball[1] + w * (b.ball[1] - a.ball[1])
            rec.ball_errors.append(math.hypot(sign * bx - s.ball.x, sign * by - s.ball.y))

    # -- dashboard ---------------------------------------------------------------------------------
    def _sign(self) -> float:
        return team_sign(self.team, self.second_half)

    def snapshot(self) -> TeamSnapshot:
        sign = self._sign()
        now = self.clock()
        latest = self.truth[-1] if self.truth else None
        truth_pose: dict[tuple[str, int], PoseView] = {}
        truth = None
        if latest is not None:
            truth_pose = {(r.team, r.number): PoseView(x=r.x, y=r.y, phi=r.phi) for r in latest.robots}
            b = latest.ball
            truth = TruthView(
                ball=BallView(x=b[0], y=b[1], z=b[2], vx=b[3], vy=b[4], confidence=1.0, source="truth"),
                robots=[PoseRobot(team=r.team, number=r.number, x=r.x, y=r.y, phi=r.phi) for r in latest.robots],
            )
        robots = []
        for n in self.numbers:
            r = self.robots[n]
            s = r.state
            if s is None:
                continue
            x, y, phi = to_team_frame(sign, s.x, s.y, s.phi)
            vx, vy = (s.vx, s.vy) if sign > 0 else (-s.vx, -s.vy)
            bb = None
            if s.ball is not None:
                bx, by = (s.ball.x, s.ball.y) if sign > 0 else (-s.ball.x, -s.ball.y)
                bb = BallView(x=bx, y=by, z=s.ball.z, confidence=s.ball.confidence, source="own" if s.ball_seen else "team")
            st = s.stats
            robots.append(RobotView(
                team=self.team, number=n, role=r.role or s.role, x=x, y=y, phi=phi, vx=vx, vy=vy,
                behavior=s.behavior, captain=self.captain == n, ball_possession=s.ball_possession,
                active=self.active(n), age_s=max(0.0, now - (r.heard or now)), pose_quality=s.pose_quality,
                believed_ball=bb, truth=truth_pose.get((self.team, n)),
                line_points=[(px, py) if sign > 0 else (-px, -py) for px, py in s.line_points],
                cycles=st.cycles if st else 0, deadline_misses=st.deadline_misses if st else 0,
                compute_ms_p50=st.compute_ms_p50 if st else 0.0, compute_ms_p99=st.compute_ms_p99 if st else 0.0,
                realtime_priority=st.realtime_priority if st else None,
                tree=self._activity_view(r),
            ))
        ball = None
        if self.ball is not None:
            b = self.ball
            bx, by = (b.x, b.y) if sign > 0 else (-b.x, -b.y)
            ball = BallView(x=bx, y=by, z=b.z, vx=b.vx * sign, vy=b.vy * sign, confidence=b.confidence, source="team")
        last = self.referee_log[-1] if self.referee_log else None
        score = latest.score if latest is not None else self.score
        return TeamSnapshot(
            team=self.team,
            time=latest.time if latest is not None else now,
            mode=self.mode,
            score=dict(score),
            second_half=self.second_half,
            referee=RefereeView(
                last=last.command if last else "",
                target=last.target if last else "",
                phase=latest.phase if latest is not None else self.phase,
                history=[RefereeEvent(time=m.time, command=m.command, target=m.target) for m in self.referee_log[-50:]],
            ),
            robots=robots,
            ball=ball,
            truth=truth,
            links=self.link_stats(),
        )

    @staticmethod
    def _activity_view(rec: RobotRecord) -> BehaviorActivityView | None:
        a = rec.tree_activity
        if a is None:
            return None
        return BehaviorActivityView(version=a.v, known=rec.trees.get(a.v) is not None, cycle=a.c, cycles=a.n,
                                    active=a.a, gained=a.g, lost=a.l, truncated=a.x)

    def behavior_tree(self, number: int) -> BehaviorTreeView:
        """Robot ``number``'s behaviour tree and its newest activity. Raises LookupError saying
        why there is none: not a robot of this team, not heard from, or its behaviour has no
        tree. While parts of the structure are missing, ``complete`` is false and the nodes are
        empty."""
        rec = self.robots.get(number)
        if rec is None:
            raise LookupError(f"robot {number} is not in team {self.team} (robots {self.numbers[0]}-{self.numbers[-1]})")
        if rec.state is None:
            raise LookupError(f"robot {number} has not been heard from")
        a = rec.tree_activity
        if a is None:
            raise LookupError(f"robot {number} sends no behaviour tree: its behaviour is not built on the behaviour framework")
        structure = rec.trees.get(a.v)
        received, total = rec.trees.progress(a.v)
        view = dict(robot=number, version=a.v, complete=structure is not None, parts_received=received,
                    parts_total=total, cycle=a.c, cycles=a.n, age_s=max(0.0, self.clock() - (rec.heard or 0.0)),
                    active=a.a, gained=a.g, lost=a.l, truncated=a.x)
        if structure is None:
            return BehaviorTreeView(**view)
        nodes = structure.nodes
        size = len(nodes)
        valid = lambda xs: [i for i in xs if i < size]  # noqa: E731
        depths = structure.depths()
        return BehaviorTreeView(
            **view,
            nodes=[BehaviorNodeView(index=i, name=nd.n, kind=nd.k, parent=nd.p, depth=depths[i], description=nd.description,
                                    label=nd.label, interruptible=nd.interruptible, skippable=nd.skippable)
                   for i, nd in enumerate(nodes)],
            intentions=[nodes[i].n for i in valid(a.a)],
            gained_names=[nodes[i].n for i in valid(a.g)],
            lost_names=[nodes[i].n for i in valid(a.l)],
            text=structure.render(a.a, a.g, a.l, legend=True),
        )

    def link_stats(self, whole_run: bool = False) -> list[LinkStats]:
        """Each robot's link, both directions: counters where they are counted (the robot's come
        with its newest state), one-way latency on the receiving side (recent datagrams, or the
        whole run), the age of the newest state, and the impairment in force."""
        out = []
        now = self.clock()
        ctl = self.link_control
        for n in self.numbers:
            link = self.link.peers[n]
            c = link.counters
            rec = self.robots[n]
            addr = f"{link.addr[0]}:{link.addr[1]}" if link.addr else None
            rejected_up = rec.malformed + (self.link.rejected.by_sender.get(addr, 0) if addr else 0)
            # the robot's own counters arrive with its state (so they are as old as that state)
            st = rec.state.stats if rec.state is not None else None
            age = round(max(0.0, now - rec.heard), 3) if rec.heard is not None else None
            common = dict(robot=n, state_age_s=age)
            up_p50, up_p99 = link.latency.ms_pair(0.50, 0.99, whole_run)

            def control(d: str) -> dict[str, Any]:
                view = ctl.view(n, d)  # type: ignore[arg-type]
                return dict(impairment=view.impairment, impairment_version=view.version, impairment_applied=view.applied,
                            outage_remaining_s=view.outage_remaining_s)

            out.append(LinkStats(**common, direction="robot_to_coach", sent=st.up_sent if st else 0, delivered=c.delivered,
                                 loss_measured=round(rec.up_loss, 3) if rec.up_loss is not None else None,
                                 quiet_limit_s=round(rec.quiet_limit_s, 3) if rec.quiet_limit_s is not None else None,
                                 dropped_by_impairment=st.up_dropped if st else 0, rejected=rejected_up,
                                 retransmitted=st.up_retransmitted if st else 0, rate_limited=st.up_rate_limited if st else 0,
                                 latency_ms_p50=up_p50, latency_ms_p99=up_p99,
                                 **control("up")))
            out.append(LinkStats(**common, direction="coach_to_robot", sent=c.sent, delivered=st.down_delivered if st else 0,
                                 dropped_by_impairment=c.dropped_by_impairment, rejected=st.down_rejected if st else 0,
                                 retransmitted=c.retransmitted, rate_limited=c.rate_limited,
                                 latency_ms_p50=st.down_latency_ms_p50 if st else None,
                                 latency_ms_p99=st.down_latency_ms_p99 if st else None, **control("down")))
        return out

    # -- link control (the dashboard's REST API calls these; see coach_server.link_control) --------
    def link_impairment(self, robot: int, direction: str) -> LinkImpairmentView:
        return self.link_control.view(robot, direction)  # type: ignore[arg-type]

    def set_link_impairment(self, robot: int, direction: str, config: ImpairmentConfig, source: str) -> LinkImpairmentView:
        return self.link_control.set(robot, direction, config, source)  # type: ignore[arg-type]

    def set_links_impairment(self, config: ImpairmentConfig, direction: str, source: str) -> list[LinkImpairmentView]:
        return self.link_control.set_all(config, direction, source)  # type: ignore[arg-type]

    def link_outage(self, robot: int, seconds: float, direction: str, source: str) -> list[LinkImpairmentView]:
        return self.link_control.outage(robot, seconds, direction, source)  # type: ignore[arg-type]

    def link_changes(self) -> list[LinkChange]:
        return list(self.link_control.changes)

    # -- running -----------------------------------------------------------------------------------
    async def _serve_http(self) -> None:
        import uvicorn

        from dashboard.app import create_app

        viser_url = f"http://{self.tc.http_host}:{self.viser_port}" if self.viser_port else None
        app = create_app(self, title=f"tribots coach ({self.team})", ws_hz=self.cfg.coach.ws_hz, viser_url=viser_url,
                         authorize_write=bearer_check(self.api_token))
        if self.api_token_generated:
            print(f"coach {self.team}: API token for changes: {self.api_token}  "
                  f"(dashboard: http://{self.tc.http_host}:{self.tc.http_port}/#token={self.api_token})", flush=True)
        config = uvicorn.Config(app, host=self.tc.http_host, port=self.tc.http_port, log_level="warning", lifespan="off")
        server = uvicorn.Server(config)
        server.install_signal_handlers = lambda: None  # type: ignore[method-assign]
        self._http = server
        await server.serve()

    def _start_viser(self) -> None:
        if not self.cfg.coach.viser:
            return
        try:
            from dashboard.viser_view import ViserView

            self.viser = ViserView(self.tc.http_host, self.tc.viser_port, team=self.team)
            self.viser_port = self.viser.start()
        except Exception:
            log.exception("the Viser view could not start; the web dashboard goes on without it")
            self.viser = None

    async def run(self) -> dict[str, Any]:
        transport, addr = await open_endpoint(self.link, self.tc.coach_host, self.tc.coach_port)
        log.info("coach %s on udp %s:%d", self.team, *addr)
        mon_transport = None
        if self.monitor is not None:
            mon_transport, _ = await open_endpoint(self.monitor, "127.0.0.1" if self.cfg.sim.host in ("127.0.0.1", "localhost") else "0.0.0.0", 0)
        http_task = None
        if self.dashboard:
            self._start_viser()
            http_task = asyncio.create_task(self._serve_http())
        self.refbox.start()
        period = 1.0 / self.cfg.coach.exchange_hz
        last_exchange = -math.inf
        last_sub = -math.inf
        last_viser = 0.0
        # lock-step with a simulator: the loop wakes on each truth frame and then tells the sim
        # which frame it has handled (the sim keeps within `sim.lockstep_coach_slack_s` of it)
        in_step = self.monitor is not None and self.mode == "lockstep"
        handled = -math.inf
        try:
            while not self.stop_requested:
                now = self.clock()
                wall = time.monotonic()
                if self.monitor is not None and wall - last_sub >= 1.0:
                    last_sub = wall
                    self.monitor.send_to(self.monitor.pack(Kind.MONITOR_SUBSCRIBE, {"team": self.team}), (self.cfg.sim.host, self.cfg.sim.port))
                if now - last_exchange >= period:
                    last_exchange = now
                    self.exchange()
                else:
                    self._take_messages()
                self.link.tick()
                if self.viser is not None and wall - last_viser >= 0.1 and self.viser.watched:
                    last_viser = wall
                    try:
                        self.viser.update(self.snapshot())
                    except Exception:
                        log.exception("Viser update failed")
                if in_step:
                    if self.truth and self.truth[-1].time > handled:
                        handled = self.truth[-1].time
                        self.monitor.send_to(self.monitor.pack(Kind.MONITOR_SUBSCRIBE, {"team": self.team, "t": handled}),
                                             (self.cfg.sim.host, self.cfg.sim.port))
                    await self._wait_for_truth(0.01)
                else:
                    await asyncio.sleep(0.01)
            await self._flush_referee()
        finally:
            summary = self.summary()
            if self.stats_path:
                Path(self.stats_path).write_text(json.dumps(summary, indent=1))
            await self.refbox.stop()
            if getattr(self, "_http", None) is not None:
                self._http.should_exit = True
            if http_task is not None:
                try:
                    await asyncio.wait_for(http_task, 3.0)
                except (asyncio.TimeoutError, asyncio.CancelledError, Exception):
                    http_task.cancel()
            if self.viser is not None:
                try:
                    self.viser.stop()
                except Exception:
                    log.exception("stopping the Viser view")
            transport.close()
            if mon_transport is not None:
                mon_transport.close()
        return summary

    async def _flush_referee(self, limit: float = REFEREE_FLUSH_S) -> None:
        """Asked to stop: the referee commands the robots have not acknowledged yet are still
        retransmitted (and those the RefBox sent last still read and forwarded), for at most
        `limit` s of wall time. A game ends with STOP and END_GAME sent as the simulator exits;
        stopped at once, the coach took them with it when the one datagram was lost."""
        start = time.monotonic()
        while True:
            self._take_messages()
            self.link.tick()
            waiting = self.link.unacked_peers("referee")
            elapsed = time.monotonic() - start
            if elapsed >= (REFEREE_FLUSH_MIN_S if not waiting else limit):
                break
            await asyncio.sleep(0.01)
        if waiting:
            log.warning("stopping with referee commands not acknowledged by robots %s", waiting)

    def summary(self) -> dict[str, Any]:
        robots = {}
        stats = {(s.robot, s.direction): s for s in self.link_stats(whole_run=True)}
        for n in self.numbers:
            r = self.robots[n]
            pe = np.asarray(r.pose_errors)
            be = np.asarray(r.ball_errors)
            robots[n] = {
                "pose_error_m_mean": round(float(pe.mean()), 4) if pe.size else None,
                "pose_error_m_p95": round(float(np.percentile(pe, 95)), 4) if pe.size else None,
                "pose_error_samples": int(pe.size),
                "pose_error_episodes": [e.view() for e in r.pose_episodes],
                "pose_error_episodes_not_kept": r.pose_episodes_not_kept,
                "ball_error_m_mean": round(float(be.mean()), 4) if be.size else None,
                "ball_error_m_p95": round(float(np.percentile(be, 95)), 4) if be.size else None,
                "role": r.role,
                "dropouts": r.dropouts,
                "up": stats[(n, DIRECTION_NAMES["up"])].model_dump(mode="json"),
                "down": stats[(n, DIRECTION_NAMES["down"])].model_dump(mode="json"),
            }
        return {
            "team": self.team,
            "referee_forwarded": [{"index": m.index, "command": m.command, "target": m.target} for m in self.referee_log],
            "refbox": {"connections": self.refbox.connections, "rejected": self.refbox.rejected, "worldstates_sent": self.refbox.worldstates_sent},
            "rejected": {"total": self.link.rejected.total, "by_reason": self.link.rejected.by_reason},
            "role_epochs": self.roles.epoch,
            "keeper_handovers_waited": self.keeper_handovers_waited,
            "messages": {"passed": self.filters.passed, "dropped": self.filters.dropped, "filter_errors": self.filters.errors},
            "referee_by_hand": self.referee_by_hand_log,
            "strategy": self.strategy.view(),
            "strategy_pushes": self.strategy.pushes,
            "link_changes": [c.model_dump(mode="json", exclude_none=True) for c in self.link_control.changes],
            "link_impairment_pushes": self.link_control.pushes,
            "cpu_s_playing": round(time.process_time() - self.cpu_at_first_truth, 3) if self.cpu_at_first_truth is not None else None,
            "robots": robots,
        }

    def request_stop(self) -> None:
        self.stop_requested = True


async def main_async(cfg: TribotsConfig, team: str, stats_path: str | None, use_sim: bool = True, dashboard: bool = True) -> dict[str, Any]:
    coach = CoachServer(cfg, team, stats_path, use_sim=use_sim, dashboard=dashboard)
    on_stop_signal(coach.request_stop)
    return await coach.run()
