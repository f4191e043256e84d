"""Live control of the impairment of the team's coach-robot links, and their health (issue 5,
"Impairment, live"; paper 3.2: the team must play on through delays and outages, so users break
the network on purpose while the game runs).

Each robot's link has two directions, each impaired on its sending side (`shared.impairment`):

- *down* (coach to robot) in the coach's own `LinkEndpoint`: a change is in force at once;
- *up* (robot to coach) in the robot process. The coach keeps the impairment it wants with a
  version number and pushes it reliably to the robot (`LinkImpairmentMsg`: the whole
  impairment and any running cut, so that every push says everything); the robot applies it
  and reports the version it applied with each state (`LoopStatsMsg.up_impairment_version`).
  While the two differ and no push is on its way, the coach pushes again every `REPUSH_S`
  (a restarted robot begins from its configuration file, version 0).

"Outage now for S seconds" is a cut on the link's clock from now. For the up direction the
robot is told the cut as a window on the shared clock (simulation time in lock-step mode), so
that a push that arrives late cuts only what is left of the window. Caveat: an outage of both
directions cuts the down direction at once, after sending the up cut; if that one datagram is
lost, the robot learns of the cut only after the down outage, when the window has passed (the
view's `applied` says whether the robot has it).

Every change is appended to `changes` with the coach's time and its source, and logged.
Methods raise `LookupError` for a robot that is not in the team, `LinkControlError` when a
change cannot be made now; nothing is changed then.
"""

from __future__ import annotations

import logging
import math
from typing import TYPE_CHECKING, Literal

from dashboard.models import LinkChange, LinkImpairmentView
from shared.impairment import ImpairmentConfig
from shared.messages import LinkImpairmentMsg, dump

if TYPE_CHECKING:
    from coach_server.server import CoachServer

log = logging.getLogger(__name__)

Direction = Literal["up", "down"]
Directions = Literal["both", "up", "down"]
REPUSH_S = 2.0  # seconds (coach clock) between pushes while the robot reports another version
MAX_CHANGES = 10_000  # entries kept in the log of changes


class LinkControlError(RuntimeError):
    """A change that cannot be made now (the reason is the message)."""


def _directions(direction: Directions) -> tuple[Direction, ...]:
    return ("up", "down") if direction == "both" else (direction,)


class LinkControl:
    """The impairments of one coach's links: read, changed, pushed, logged."""

    def __init__(self, coach: CoachServer) -> None:
        self.coach = coach
        cfg, team = coach.cfg, coach.team
        self.up: dict[int, ImpairmentConfig] = {n: cfg.link_impairment(team, n, "up") for n in coach.numbers}
        self.version: dict[tuple[int, Direction], int] = {(n, d): 0 for n in coach.numbers for d in ("up", "down")}
        self.up_cut: dict[int, tuple[float, float]] = {}  # robot -> (start on the shared clock, seconds)
        self.pushed_at: dict[int, float] = {}
        self.pushes = 0
        self.changes: list[LinkChange] = []

    # -- reading -----------------------------------------------------------------------------------
    def _robot(self, robot: int) -> None:
        if robot not in self.coach.robots:
            ns = self.coach.numbers
            raise LookupError(f"robot {robot} is not in team {self.coach.team} (robots {ns[0]}-{ns[-1]})")

    def config(self, robot: int, direction: Direction) -> ImpairmentConfig:
        self._robot(robot)
        if direction == "up":
            return self.up[robot]
        return self.coach.link.peers[robot].impairment.config

    def applied_version(self, robot: int, direction: Direction) -> int:
        """The version in force: down, the coach's; up, the one the robot reported last (0 before
        it reported any)."""
        if direction == "down":
            return self.version[(robot, "down")]
        state = self.coach.robots[robot].state
        return state.stats.up_impairment_version if state is not None and state.stats is not None else 0

    def outage_remaining(self, robot: int, direction: Direction) -> float:
        link = self.coach.link
        if direction == "down":
            return link.peers[robot].impairment.outage_remaining(link.link_time())
        left = 0.0
        cut = self.up_cut.get(robot)
        now = link.shared_time()
        if cut is not None and now is not None:
            left = max(0.0, cut[0] + cut[1] - now)
        c = self.up[robot]  # a configured outage, on the robot's link clock (simulation time in lock-step)
        if c.outage_start_s is not None:
            t = link.link_time()
            if c.outage_start_s <= t < c.outage_start_s + c.outage_s:
                left = max(left, c.outage_start_s + c.outage_s - t)
        return left

    def view(self, robot: int, direction: Direction) -> LinkImpairmentView:
        cfg = self.config(robot, direction)
        version = self.version[(robot, direction)]
        applied = self.applied_version(robot, direction)
        return LinkImpairmentView(robot=robot, direction=direction, impairment=cfg, version=version,
                                  applied=applied == version, applied_version=applied,
                                  outage_remaining_s=round(self.outage_remaining(robot, direction), 3))

    # -- changing ----------------------------------------------------------------------------------
    def set(self, robot: int, direction: Direction, config: ImpairmentConfig, source: str) -> LinkImpairmentView:
        """Replace the impairment of one direction of one link."""
        self._robot(robot)
        self._apply(robot, direction, config)
        self._log(LinkChange(time=self.coach.link.link_time(), source=source, robot=robot, direction=direction,
                             kind="impairment", impairment=config))
        return self.view(robot, direction)

    def set_all(self, config: ImpairmentConfig, direction: Directions, source: str) -> list[LinkImpairmentView]:
        """Replace the impairment of every link of the team (one or both directions)."""
        for n in self.coach.numbers:
            for d in _directions(direction):
                self._apply(n, d, config)
        self._log(LinkChange(time=self.coach.link.link_time(), source=source, robot=None, direction=direction,
                             kind="impairment", impairment=config))
        return [self.view(n, d) for n in self.coach.numbers for d in _directions(direction)]

    def outage(self, robot: int, seconds: float, direction: Directions, source: str) -> list[LinkImpairmentView]:
        """Cut one robot's link now for `seconds` (a running cut of that direction is replaced)."""
        self._robot(robot)
        dirs = _directions(direction)
        link = self.coach.link
        start = link.shared_time()
        if "up" in dirs and start is None:
            raise LinkControlError("the coach's clock has no simulation time yet (the game has not begun): "
                                   "the robot cannot be told when the outage starts")
        if "up" in dirs:  # first the push, while the down direction still carries it
            assert start is not None
            self.up_cut[robot] = (start, seconds)
            self.version[(robot, "up")] += 1
            self._push(robot)
        if "down" in dirs:
            link.cut(robot, seconds)
            self.version[(robot, "down")] += 1
        self._log(LinkChange(time=self.coach.link.link_time(), source=source, robot=robot, direction=direction,
                             kind="outage", seconds=seconds))
        return [self.view(robot, d) for d in dirs]

    def _apply(self, robot: int, direction: Direction, config: ImpairmentConfig) -> None:
        self.version[(robot, direction)] += 1
        if direction == "down":
            self.coach.link.peers[robot].impairment.configure(config)
        else:
            self.up[robot] = config
            self._push(robot)

    def _push(self, robot: int) -> None:
        cut = self.up_cut.get(robot)
        now = self.coach.link.shared_time()
        if cut is not None and now is not None and cut[0] + cut[1] <= now:
            cut = None  # over: no need to tell a restarted robot
        msg = LinkImpairmentMsg(version=self.version[(robot, "up")], impairment=self.up[robot],
                                cut_start=cut[0] if cut else None, cut_s=cut[1] if cut else 0.0)
        self.coach.link.send_reliable(robot, "link_impairment", dump(msg))
        self.pushed_at[robot] = self.coach.clock()
        self.pushes += 1

    def maintain(self) -> None:
        """Push the up impairment again to robots that report another version than the coach's
        and have no push on its way (they restarted, or the coach did); at the coach's exchange."""
        now = self.coach.clock()
        for n in self.coach.numbers:
            rec = self.coach.robots[n]
            if rec.state is None or not self.coach.active(n):
                continue
            if self.applied_version(n, "up") == self.version[(n, "up")]:
                continue
            if now - self.pushed_at.get(n, -math.inf) < REPUSH_S:
                continue
            if any(p.type == "link_impairment" for p in self.coach.link.peers[n].unacked.values()):
                continue
            self._push(n)

    def _log(self, change: LinkChange) -> None:
        self.changes.append(change)
        del self.changes[:-MAX_CHANGES]
        what = (change.impairment.model_dump(exclude_defaults=True) or "perfect") if change.impairment else f"{change.seconds:g} s"
        log.info("link %s: robot %s %s %s by %s at %.3f", change.kind, "all" if change.robot is None else change.robot,
                 change.direction, what, change.source, change.time)
