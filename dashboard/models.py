"""The dashboard's API: pydantic models of what a coach server shows about its team.

Everything here is in the *global* field frame of `shared.geometry` (origin at the centre spot,
x along the length, counter-clockwise angles), in metres, seconds and radians, whatever the
team's own frame is: the coach converts before it fills these in.

`TeamSnapshot` is the whole live state (served by GET /api/state and pushed over /ws),
`FieldView` the static field drawing (GET /api/field), `DashboardConfig` what the page needs to
know about its server (GET /api/config), `BehaviorTreeView` a robot's behaviour tree with its
activity (GET /api/robots/{number}/behavior; the snapshot carries only the activity, as
`BehaviorActivityView`, with node indices into that tree). The response models of the routes are these classes,
so the OpenAPI schema at /openapi.json is generated from them.

Link control (GET /api/links, GET/PUT /api/links/{robot}/{direction}/impairment, PUT
/api/links/impairment, POST /api/links/{robot}/outage, GET /api/links/changes): `LinkStats` is
one direction of one robot's link with its health and impairment, `LinkImpairmentView` the
impairment of one link direction, `OutageRequest` the body of an outage, `LinkChange` an entry
of the log of changes. Directions are "up" (robot to coach, `robot_to_coach` in `LinkStats`)
and "down" (coach to robot, `coach_to_robot`).
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from shared.geometry import FieldGeometry
from shared.strategy import StrategyParameters
from shared.impairment import ImpairmentConfig

Team = Literal["blue", "yellow"]
BallSource = Literal["own", "team", "truth"]
RefereeTarget = Literal["own", "opponent", "both", ""]
LinkDirection = Literal["robot_to_coach", "coach_to_robot"]
Direction = Literal["up", "down"]  # up: robot to coach, down: coach to robot
Directions = Literal["both", "up", "down"]
DIRECTION_NAMES: dict[str, LinkDirection] = {"up": "robot_to_coach", "down": "coach_to_robot"}


class _Model(BaseModel):
    """Base of the API models: unknown fields are an error (they would be a typo)."""

    model_config = ConfigDict(extra="forbid")


class PoseView(_Model):
    """A pose in the global frame."""

    x: float = Field(description="m")
    y: float = Field(description="m")
    phi: float = Field(description="heading, rad, counter-clockwise from +x")


class BallView(_Model):
    """A ball position, as somebody believes it (or as the simulator knows it)."""

    x: float = Field(description="m")
    y: float = Field(description="m")
    z: float = Field(description="height of the ball's centre above the floor, m")
    vx: float = Field(default=0.0, description="m/s")
    vy: float = Field(default=0.0, description="m/s")
    confidence: float = Field(description="0..1")
    source: BallSource = Field(
        description="'own': this robot's camera, 'team': fused from the team, 'truth': the simulator"
    )


class BehaviorActivityView(_Model):
    """What a robot's behaviour tree did up to its newest state message (paper 5.1.5, Figure
    10), as indices into the nodes of its `BehaviorTreeView` of the same version."""

    version: str = Field(description="version of the tree's structure (a digest of it)")
    known: bool = Field(description="the coach has this version's whole structure")
    cycle: int = Field(description="the tree's cycle count at the newest cycle")
    cycles: int = Field(description="cycles since the robot's previous state message")
    active: list[int] = Field(default_factory=list, description="the chain of intentions of the newest cycle, root first")
    gained: list[int] = Field(default_factory=list, description="nodes that gained control in those cycles")
    lost: list[int] = Field(default_factory=list, description="nodes that lost control in those cycles")
    truncated: bool = Field(default=False, description="more nodes changed than gained/lost list")


class RobotView(_Model):
    """One robot of the team, as the coach hears it."""

    team: Team
    number: int
    role: str = Field(description="e.g. 'goalie', 'attacker'")
    x: float = Field(description="believed position, m")
    y: float = Field(description="believed position, m")
    phi: float = Field(description="believed heading, rad")
    vx: float = Field(description="believed velocity, m/s")
    vy: float = Field(description="believed velocity, m/s")
    behavior: str = Field(description="the active intention path, e.g. 'attacker/approach_ball'")
    captain: bool
    ball_possession: bool
    active: bool = Field(description="heard from within the last second")
    age_s: float = Field(description="age of the newest state heard from the robot, s")
    pose_quality: float = Field(description="self-localization quality, 0..1")
    believed_ball: BallView | None = Field(default=None, description="the ball as this robot believes it")
    truth: PoseView | None = Field(default=None, description="the simulator's true pose, when one is attached")
    line_points: list[tuple[float, float]] = Field(
        default_factory=list, description="a sample of the white points the robot saw, projected with its believed pose, field frame, m"
    )
    cycles: int = Field(description="control cycles run")
    deadline_misses: int = Field(description="cycles that overran their deadline")
    compute_ms_p50: float = Field(description="median compute time of a cycle, ms")
    compute_ms_p99: float = Field(description="99th percentile compute time of a cycle, ms")
    realtime_priority: int | None = Field(default=None, description="the loop's real-time (SCHED_FIFO) priority; None: normal scheduling")
    tree: BehaviorActivityView | None = Field(
        default=None, description="the behaviour tree's activity; None for a behaviour without a tree"
    )


class BehaviorNodeView(_Model):
    """One behaviour of a robot's tree."""

    index: int = Field(description="depth-first number: the root is 0, a parent comes before its options")
    name: str
    kind: str = Field(description="leaf, priority, finish_plan, random, sequence, arbitrator or composite")
    parent: int = Field(description="index of the parent; -1 for the root")
    depth: int
    description: str = Field(description="e.g. 'highest priority first' for a priority arbitrator, '' for leaves")
    label: str = Field(description="what the parent says about this option, e.g. 'interruptible' or 'p=0.25'")
    interruptible: bool = Field(description="a stage of a sequence that the next stage may interrupt")
    skippable: bool = Field(description="a stage of a sequence that may be passed over")


class BehaviorTreeView(_Model):
    """A robot's behaviour tree and what it did up to the robot's newest state message: the
    active path, and the options that gained and lost control since the previous one."""

    robot: int
    version: str = Field(description="version of the structure the robot runs")
    complete: bool = Field(description="the coach has the whole structure of this version (else nodes is empty)")
    parts_received: int = Field(description="parts of the structure received, of parts_total")
    parts_total: int
    nodes: list[BehaviorNodeView] = Field(default_factory=list)
    cycle: int = Field(description="the tree's cycle count at the newest cycle")
    cycles: int = Field(description="cycles since the robot's previous state message")
    age_s: float = Field(description="age of the newest state heard from the robot, s")
    active: list[int] = Field(default_factory=list, description="the chain of intentions, root first")
    gained: list[int] = Field(default_factory=list, description="gained control (just activated)")
    lost: list[int] = Field(default_factory=list, description="lost control (just deactivated)")
    truncated: bool = False
    intentions: list[str] = Field(default_factory=list, description="names along the active path")
    gained_names: list[str] = Field(default_factory=list)
    lost_names: list[str] = Field(default_factory=list)
    text: str = Field(default="", description="ASCII rendering, [*] intention [+] gained [-] lost [ ] uninvolved")


class RefereeEvent(_Model):
    """One referee command as the coach received it."""

    time: float = Field(description="game time, s")
    command: str
    target: RefereeTarget


class RefereeView(_Model):
    """The referee box as the coach sees it."""

    last: str = Field(description="last command, e.g. 'START'")
    target: RefereeTarget = Field(description="whom the last command is for")
    phase: str = Field(description="game phase, e.g. 'first_half'")
    history: list[RefereeEvent] = Field(default_factory=list, description="newest last, at most ~50")


class LinkStats(_Model):
    """One direction of the radio link between a robot and the coach: its health and its
    impairment. Counters are counted where it happens: for robot_to_coach, sent, dropped,
    rate_limited and retransmitted by the robot (they come with its newest state, so they are
    as old as that), delivered, rejected and the latency by the coach; for coach_to_robot the
    other way round."""

    robot: int
    direction: LinkDirection
    sent: int = Field(description="datagrams the sender handed to the link (before the impairment)")
    delivered: int = Field(description="datagrams the receiver accepted")
    dropped_by_impairment: int = Field(description="lost on purpose by the impairment: its loss model and outages")
    rejected: int = Field(description="arrived but refused by the receiver (malformed, stale, duplicate, ...)")
    retransmitted: int = Field(description="reliable messages the sender sent again")
    rate_limited: int = Field(default=0, description="dropped by the impairment's rate limit (not in dropped_by_impairment)")
    latency_ms_p50: float | None = Field(
        default=None, description="median one-way latency of the recent datagrams, ms (simulation time in lock-step); None: none measured"
    )
    latency_ms_p99: float | None = Field(default=None, description="99th percentile of the same, ms")
    state_age_s: float | None = Field(
        default=None, description="age of the newest state the coach has of this robot, s (None: never heard)"
    )
    loss_measured: float | None = Field(
        default=None, description="robot_to_coach: share of the robot's recent datagrams that did not arrive (gaps in their numbers)"
    )
    quiet_limit_s: float | None = Field(
        default=None, description="robot_to_coach: silence after which the coach takes the robot for gone (longer on a lossy link)"
    )
    impairment: ImpairmentConfig | None = Field(default=None, description="the impairment of this direction")
    impairment_version: int = Field(default=0, description="changes made to it since the start (0: as configured)")
    impairment_applied: bool = Field(
        default=True, description="robot_to_coach: the robot reports that it applies this version (the coach pushes it)"
    )
    outage_remaining_s: float = Field(default=0.0, description="seconds until a running outage ends (0: none)")


class LinkImpairmentView(_Model):
    """The impairment of one direction of one robot's link, and whether it is in force."""

    robot: int
    direction: Direction
    impairment: ImpairmentConfig
    version: int = Field(description="changes made to this link direction since the start (0: as configured)")
    applied: bool = Field(description="in force: always for down; for up once the robot has reported this version")
    applied_version: int = Field(description="the version in force (up: the one the robot reported last)")
    outage_remaining_s: float = Field(description="seconds until a running outage ends (0: none)")


class OutageRequest(_Model):
    """Body of POST /api/links/{robot}/outage: cut the link now for `seconds`."""

    model_config = ConfigDict(extra="forbid", strict=True)

    seconds: float = Field(gt=0.0, le=3600.0, allow_inf_nan=False, description="length of the outage, s (on the link's clock)")
    direction: Directions = Field(default="both", description="up: robot to coach, down: coach to robot, or both")


class LinkChange(_Model):
    """One change of a link's impairment, as logged by the coach."""

    time: float = Field(description="the coach's link clock: simulation time in lock-step mode, seconds since the coach started in real time")
    source: str = Field(description="who made it, e.g. 'rest 127.0.0.1:53211' or 'dashboard 127.0.0.1:53211'")
    robot: int | None = Field(description="None: every robot of the team")
    direction: Directions
    kind: Literal["impairment", "outage"]
    impairment: ImpairmentConfig | None = Field(default=None, description="the new impairment (kind 'impairment')")
    seconds: float | None = Field(default=None, description="length of the outage (kind 'outage')")


class PoseRobot(_Model):
    """A robot of either team from the simulator's monitor stream."""

    team: Team
    number: int
    x: float
    y: float
    phi: float


class TruthView(_Model):
    """The simulator's truth: the ball and all robots of both teams."""

    ball: BallView | None = None
    robots: list[PoseRobot] = Field(default_factory=list)


class TeamSnapshot(_Model):
    """Everything the dashboard shows, at one instant."""

    team: Team
    time: float = Field(description="game time, s")
    mode: str = Field(description="the coach's game mode")
    score: dict[str, int] = Field(description="{'blue': n, 'yellow': m}")
    second_half: bool
    referee: RefereeView
    robots: list[RobotView] = Field(default_factory=list)
    ball: BallView | None = Field(default=None, description="the team's fused ball belief")
    truth: TruthView | None = Field(default=None, description="None when no simulator is attached")
    links: list[LinkStats] = Field(default_factory=list)


class FieldView(_Model):
    """The field, for drawing: dimensions and white markings (line centres), in metres."""

    length: float
    width: float
    line_width: float
    goal_width: float = Field(description="inner width, between the posts")
    goal_depth: float
    goal_height: float
    post_radius: float
    border: float = Field(description="safety area beyond the outer lines")
    centre_circle_radius: float
    segments: list[tuple[float, float, float, float]] = Field(description="[x0, y0, x1, y1]")
    arcs: list[tuple[float, float, float, float, float]] = Field(
        description="[cx, cy, r, a0, a1], counter-clockwise from a0 to a1 (rad)"
    )
    posts: list[tuple[float, float]] = Field(description="centres of the goal posts, [x, y]")

    @classmethod
    def from_geometry(cls, geometry: FieldGeometry) -> FieldView:
        """The drawing of `geometry` (normally `shared.geometry.FIELD`)."""
        segments, arcs = geometry.lines()
        return cls(
            length=geometry.length,
            width=geometry.width,
            line_width=geometry.line_width,
            goal_width=geometry.goal_width,
            goal_depth=geometry.goal_depth,
            goal_height=geometry.goal_height,
            post_radius=geometry.post_radius,
            border=geometry.border,
            centre_circle_radius=geometry.centre_circle_radius,
            segments=[(s.x0, s.y0, s.x1, s.y1) for s in segments],
            arcs=[(a.cx, a.cy, a.r, a.a0, a.a1) for a in arcs],
            posts=[(x, y) for x, y in geometry.posts()],
        )


class DashboardConfig(_Model):
    """What the page needs to know about the server that serves it."""

    title: str
    ws_hz: float = Field(description="rate of the snapshots pushed over /ws, Hz")
    viser_url: str | None = Field(
        default=None,
        description="where the Viser 3D view is; a value starting with ':' is a port on the page's own host",
    )


class StrategyChangeView(BaseModel):
    """One change of the strategy parameters: when (coach clock, s), by whom, to which version,
    and each changed parameter's old and new value."""

    time: float
    source: str
    version: int
    changes: dict[str, list[Any]]


class StrategyView(BaseModel):
    """The team's strategy parameters now (`shared.strategy.StrategyParameters`), their version
    (0: the defaults, never changed) and the log of changes, oldest first."""

    version: int
    parameters: StrategyParameters
    changes: list[StrategyChangeView]

