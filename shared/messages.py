"""Typed messages of the coach link (paper 3.2): strategy-independent facts as strict pydantic
models, and the untyped string messages that the strategy interprets.

| type          | direction      | delivery      | model            |
| ------------- | -------------- | ------------- | ---------------- |
| robot_state   | robot -> coach | latest-value  | RobotStateMsg    |
| team_state    | coach -> robot | latest-value  | TeamStateMsg     |
| role          | coach -> robot | reliable      | RoleMsg          |
| referee       | coach -> robot | reliable      | RefereeMsg       |
| strategy      | coach -> robot | reliable      | StrategyMsg      |
| text          | both           | reliable      | TextMsg          |

All positions are in the team frame (own goal at x = -9). `parse` turns a (type, payload) pair
into its model or raises `ValueError` saying what is wrong; receivers count and drop those.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


Coord = Field(ge=-50.0, le=50.0, allow_inf_nan=False)


class BallMsg(_Strict):
    x: float = Coord
    y: float = Coord
    z: float = Field(0.0, ge=-1.0, le=20.0, allow_inf_nan=False)
    vx: float = Field(0.0, ge=-50.0, le=50.0, allow_inf_nan=False)
    vy: float = Field(0.0, ge=-50.0, le=50.0, allow_inf_nan=False)
    confidence: float = Field(ge=0.0, le=1.0)
    age: float = Field(ge=0.0, le=1e6)


class LoopStatsMsg(_Strict):
    cycles: int = Field(ge=0)
    deadline_misses: int = Field(ge=0)
    compute_ms_p50: float = Field(ge=0.0)
    compute_ms_p99: float = Field(ge=0.0)
    # the robot's side of its coach link: what it sent up, what it received from the coach
    up_sent: int = Field(0, ge=0)
    up_dropped: int = Field(0, ge=0)
    up_retransmitted: int = Field(0, ge=0)
    down_delivered: int = Field(0, ge=0)
    down_rejected: int = Field(0, ge=0)


class RobotStateMsg(_Strict):
    """A robot's own picture, sent 5-7 times a second."""

    number: int = Field(ge=1, le=15)
    time: float = Field(allow_inf_nan=False)  # robot clock at which the pose holds
    x: float = Coord
    y: float = Coord
    phi: float = Field(ge=-7.0, le=7.0)
    vx: float = Field(0.0, ge=-20.0, le=20.0)
    vy: float = Field(0.0, ge=-20.0, le=20.0)
    omega: float = Field(0.0, ge=-50.0, le=50.0)
    pose_quality: float = Field(ge=0.0, le=1.0)
    lost: bool = False
    ball: BallMsg | None = None  # own ball belief (None: unknown)
    ball_seen: bool = False  # the ball belief comes from its own camera
    ball_possession: bool = False
    role: str = Field("", max_length=32)
    behavior: str = Field("", max_length=160)  # intention path, "a/b/c"
    stuck: bool = False
    referee_received: int = Field(0, ge=0)  # referee messages received so far
    stats: LoopStatsMsg | None = None
    line_points: list[tuple[float, float]] = Field(default_factory=list, max_length=40)  # a sample, team frame


class MateMsg(_Strict):
    number: int = Field(ge=1, le=15)
    x: float = Coord
    y: float = Coord
    phi: float = Field(ge=-7.0, le=7.0)
    vx: float = 0.0
    vy: float = 0.0
    role: str = Field("", max_length=32)
    ball_possession: bool = False
    age: float = Field(ge=0.0)


class TeamStateMsg(_Strict):
    """The coach's view of the team, sent to every robot 5-7 times a second."""

    time: float
    mates: list[MateMsg] = Field(default_factory=list, max_length=15)
    ball: BallMsg | None = None  # the team's fused ball
    captain: int | None = None


class RoleMsg(_Strict):
    role: str = Field(min_length=1, max_length=32)
    epoch: int = Field(ge=0)  # increases with every assignment of the coach


class RefereeMsg(_Strict):
    index: int = Field(ge=0)  # position of the command in the referee's sequence
    command: str = Field(min_length=1, max_length=32)
    target: Literal["own", "opponent", "both"]
    robot_id: int | None = None
    time: float = 0.0  # coach clock when received from the referee


class StrategyMsg(_Strict):
    params: dict[str, float | int | bool | str]


class TextMsg(_Strict):
    """An untyped message: a string for the strategy to interpret (paper 3.2)."""

    sender: int = Field(ge=0, le=15)  # 0: the coach
    to: Literal["coach", "all"] | int
    text: str = Field(max_length=512)


MESSAGE_TYPES: dict[str, type[BaseModel]] = {
    "robot_state": RobotStateMsg,
    "team_state": TeamStateMsg,
    "role": RoleMsg,
    "referee": RefereeMsg,
    "strategy": StrategyMsg,
    "text": TextMsg,
}


def parse(typ: str, payload: Any) -> BaseModel:
    model = MESSAGE_TYPES.get(typ)
    if model is None:
        raise ValueError(f"unknown message type {typ!r}")
    try:
        return model.model_validate(payload)
    except ValidationError as e:
        first = e.errors()[0]
        where = ".".join(str(p) for p in first.get("loc", ()))
        raise ValueError(f"{typ}: {where}: {first.get('msg')}") from None


def dump(msg: BaseModel) -> dict[str, Any]:
    return msg.model_dump(mode="json", exclude_defaults=True)
