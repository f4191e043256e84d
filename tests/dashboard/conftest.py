"""A fake `DashboardSource` for the dashboard tests: a blue team whose robots move every call."""

from __future__ import annotations

import math
import threading

import pytest

from dashboard.models import (
    BallView,
    LinkStats,
    PoseRobot,
    PoseView,
    RefereeEvent,
    RefereeView,
    RobotView,
    TeamSnapshot,
    TruthView,
)

ROLES = ("goalie", "defender", "supporter", "attacker", "attacker")


class FakeSource:
    """Five blue robots circling their start spots (each call advances 1/15 s), five yellow ones
    in the truth, a ball, referee history and link counters."""

    def __init__(self, team: str = "blue") -> None:
        self.team = team
        self.calls = 0
        self._lock = threading.Lock()

    def snapshot(self) -> TeamSnapshot:
        with self._lock:
            self.calls += 1
            n = self.calls
        t = n / 15.0
        robots: list[RobotView] = []
        truth_robots: list[PoseRobot] = []
        starts = [(-8.2, 0.0), (-5.0, -2.0), (-4.0, 2.5), (-1.5, -1.0), (-1.0, 3.0)]
        for i, ((sx, sy), role) in enumerate(zip(starts, ROLES), start=1):
            a = 0.8 * t + i
            x, y = sx + 0.6 * math.cos(a), sy + 0.6 * math.sin(a)
            phi = math.atan2(math.cos(a), -math.sin(a))
            robots.append(
                RobotView(
                    team=self.team,
                    number=i,
                    role=role,
                    x=x,
                    y=y,
                    phi=phi,
                    vx=-0.48 * math.sin(a),
                    vy=0.48 * math.cos(a),
                    behavior=f"{role}/approach_ball" if i > 1 else "goalie/guard_goal",
                    captain=i == 4,
                    ball_possession=i == 5,
                    active=i != 3,
                    age_s=0.03 if i != 3 else 1.7,
                    pose_quality=0.9 - 0.1 * i,
                    believed_ball=BallView(x=1.0 + 0.05 * i, y=0.4, z=0.11, confidence=0.8, source="own"),
                    truth=PoseView(x=x + 0.08, y=y - 0.05, phi=phi + 0.05),
                    cycles=30 * n,
                    deadline_misses=i - 1,
                    compute_ms_p50=2.0 + 0.1 * i,
                    compute_ms_p99=6.0 + i,
                    realtime_priority=10 if i != 5 else None,  # robot 5 was not permitted one
                )
            )
            truth_robots.append(PoseRobot(team=self.team, number=i, x=x + 0.08, y=y - 0.05, phi=phi + 0.05))
        other = "yellow" if self.team == "blue" else "blue"
        for i, (sx, sy) in enumerate(starts, start=1):
            truth_robots.append(PoseRobot(team=other, number=i, x=-sx, y=-sy + 0.3 * math.sin(t + i), phi=math.pi))
        bx, by = 1.0 + 0.5 * math.sin(t), 0.4
        return TeamSnapshot(
            team=self.team,
            time=12.0 + t,
            mode="play_on",
            score={"blue": 1, "yellow": 0},
            second_half=False,
            referee=RefereeView(
                last="START",
                target="both",
                phase="first_half",
                history=[
                    RefereeEvent(time=0.0, command="KICKOFF", target="own"),
                    RefereeEvent(time=2.0, command="START", target="both"),
                ],
            ),
            robots=robots,
            ball=BallView(x=bx, y=by, z=0.11, vx=0.5 * math.cos(t), vy=0.0, confidence=0.9, source="team"),
            truth=TruthView(
                ball=BallView(x=bx + 0.1, y=by + 0.05, z=0.11, confidence=1.0, source="truth"),
                robots=truth_robots,
            ),
            links=[
                LinkStats(
                    robot=i,
                    direction=d,
                    sent=30 * n,
                    delivered=29 * n,
                    dropped_by_impairment=n,
                    rejected=i - 1,
                    retransmitted=n // 10,
                )
                for i in range(1, 6)
                for d in ("robot_to_coach", "coach_to_robot")
            ],
        )


@pytest.fixture
def fake_source_class() -> type[FakeSource]:
    """The class itself, for tests that derive variants of it."""
    return FakeSource


@pytest.fixture
def fake_source() -> FakeSource:
    return FakeSource()
