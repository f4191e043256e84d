"""The robot's side of the coach link (paper 3.2, 5.2): what it tells the coach and what it
takes from it. Nothing here waits for the network: received messages sit in the link's inbox
until the control loop calls `poll`, and sends go out at once without blocking.

The robot goes on playing on its own when the coach is silent: it keeps its last role, its last
referee state, and drops team information that has grown old.
"""

from __future__ import annotations

import logging
from typing import Any, Callable

from robot_agent.interfaces import TeamInfo, TeammateInfo
from shared.impairment import ImpairmentConfig
from shared.messages import BallMsg, RefereeMsg, RobotStateMsg, RoleMsg, StrategyMsg, TeamStateMsg, TextMsg, dump, parse
from shared.transport import Address, LinkEndpoint, open_endpoint
from shared.wire import key_bytes

log = logging.getLogger(__name__)

COACH = 0


class CoachClient:
    def __init__(
        self,
        number: int,
        coach_addr: Address,
        key: str,
        clock: Callable[[], float],
        impairment: ImpairmentConfig | None = None,
        seed: int = 0,
        host: str = "127.0.0.1",
    ) -> None:
        self.number = number
        self.coach_addr = coach_addr
        self.clock = clock
        self.host = host
        self.link = LinkEndpoint(key_bytes(key), number, clock, accepted_senders=range(0, 1), seed=seed)
        self.link.add_peer(COACH, coach_addr, impairment)
        self.role: RoleMsg | None = None
        self.team: TeamStateMsg | None = None
        self.team_received: float | None = None
        self.strategy: dict[str, Any] = {}
        self.referee: list[RefereeMsg] = []
        self.texts: list[TextMsg] = []
        self.malformed = 0
        self._transport = None

    async def start(self) -> None:
        self._transport, addr = await open_endpoint(self.link, self.host, 0)
        log.info("robot %d coach link on udp %s:%d -> %s:%d", self.number, addr[0], addr[1], *self.coach_addr)

    def poll(self) -> tuple[list[RefereeMsg], list[TextMsg], RoleMsg | None]:
        """Take what arrived since the last call: new referee commands and texts, and a new role."""
        refs: list[RefereeMsg] = []
        texts: list[TextMsg] = []
        new_role = None
        inbox = self.link.inbox
        while inbox:
            m = inbox.popleft()
            try:
                msg = parse(m.type, m.payload)
            except ValueError as e:
                self.malformed += 1
                log.warning("robot %d: dropped a %r message from the coach: %s", self.number, m.type, e)
                continue
            if isinstance(msg, RefereeMsg):
                refs.append(msg)
                self.referee.append(msg)
            elif isinstance(msg, RoleMsg):
                if self.role is None or msg.epoch >= self.role.epoch:
                    self.role = new_role = msg
            elif isinstance(msg, TeamStateMsg):
                self.team, self.team_received = msg, self.clock()
            elif isinstance(msg, StrategyMsg):
                self.strategy.update(msg.params)
            elif isinstance(msg, TextMsg):
                texts.append(msg)
                self.texts.append(msg)
                del self.texts[:-50]
            else:
                log.warning("robot %d: unexpected %s from the coach", self.number, m.type)
        return refs, texts, new_role

    def team_info(self, max_age: float = 2.0) -> TeamInfo:
        """Team facts from the coach, if not older than `max_age` seconds of the robot's clock."""
        t = self.team
        if t is None or self.team_received is None:
            return TeamInfo()
        age = self.clock() - self.team_received
        if age > max_age:
            return TeamInfo()
        mates = tuple(
            TeammateInfo(m.number, m.x, m.y, m.phi, m.vx, m.vy, m.role, m.ball_possession, m.age + age)
            for m in t.mates
            if m.number != self.number
        )
        ball = None if t.ball is None else (t.ball.x, t.ball.y, t.ball.vx, t.ball.vy)
        return TeamInfo(self.team_received, mates, ball, (t.ball.age + age) if t.ball else float("inf"), t.captain)

    def send_state(self, state: RobotStateMsg) -> None:
        self.link.send_latest(COACH, "state", "robot_state", dump(state))

    def send_text(self, to: str | int, text: str) -> None:
        self.link.send_reliable(COACH, "text", dump(TextMsg(sender=self.number, to=to, text=text)))

    def tick(self) -> None:
        self.link.tick()

    def close(self) -> None:
        if self._transport is not None:
            self._transport.close()


def ball_msg(b: Any) -> BallMsg | None:
    """BallBelief -> BallMsg (None when the robot knows nothing)."""
    if b is None or b.source == "none":
        return None
    clip = lambda v, m: max(-m, min(m, float(v)))  # noqa: E731
    return BallMsg(
        x=clip(b.x, 49.0), y=clip(b.y, 49.0), z=clip(b.z, 19.0), vx=clip(b.vx, 49.0), vy=clip(b.vy, 49.0),
        confidence=min(1.0, max(0.0, b.confidence)), age=min(max(b.age, 0.0), 1e5),
    )
