"""The five components of a robot (paper 3.1, fig. 4) as small abstract interfaces, and the plain
data types that flow between them.

Each cycle of the perception-action loop (`robot_agent.loop`):

    drivers.read() -> SensorData (Odometry + CameraImage)
    vision.process(image)                   -> VisualObservation   (robocentric)
    world_model.update(odometry, obs, team) ;  world_model.belief() -> WorldBelief (team frame)
    behavior.decide(belief, context)        -> DriveCommand        (robocentric velocities)
    drivers.write(command) ; world_model.note_command(command)   (for prediction, 4.3)

Contracts (design by contract, paper 3.1):
- `Vision.process` and `WorldModel.update` never see simulator truth: the camera driver is the
  only code that reads it and hands an opaque `CameraImage` upwards.
- Every component must return within its time budget (the loop measures and reports).
- Components never block and never touch the network; the coach link is the loop's.

Implementations are chosen by name through `robot_agent.components`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np


# ----------------------------------------------------------------------------------------------
# Drivers -> vision / world model
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Odometry:
    """Wheel encoder readings turned into robot motion by the forward kinematics."""

    time: float  # when the encoders were sampled
    wheel_speed: tuple[float, float, float]  # rad/s
    current: tuple[float, float, float]  # A
    vx: float  # robot frame, m/s (forward)
    vy: float  # robot frame, m/s (left)
    omega: float  # rad/s


class CameraImage:
    """Whatever a camera driver produces for its vision component: a rendered BGR image, or in
    the detections sensor model a list of raw detections. Vision implementations state which
    kind they accept."""

    capture_time: float


@dataclass(frozen=True)
class SensorData:
    step: int  # simulator step (lock-step), or a running frame counter
    time: float  # clock time of the cycle
    odometry: Odometry
    image: CameraImage | None


# ----------------------------------------------------------------------------------------------
# Vision -> world model
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BallObservation:
    x: float  # robocentric ground coordinates, m (x forward, y left)
    y: float
    z: float | None = None  # height, when a stereo pair saw it; None: monocular (assumed on floor)
    confidence: float = 1.0


class ObstacleObservation(NamedTuple):
    """(A named tuple, as `ObstacleBelief`: a frame has a dozen, and a frozen dataclass costs
    five times as much to make.)"""

    x: float  # robocentric centre of the visible obstacle, m
    y: float
    width: float  # visible width, m


@dataclass(frozen=True)
class GoalObservation:
    colour: str  # "blue" or "yellow" (the MSL goals of the paper's time were coloured)
    bearing: float  # robot frame azimuth of the goal's centre, rad


@dataclass(frozen=True)
class VisualObservation:
    capture_time: float
    balls: tuple[BallObservation, ...]
    line_points: np.ndarray  # (N, 2) robocentric white line points, m
    obstacles: tuple[ObstacleObservation, ...]
    goals: tuple[GoalObservation, ...] = ()


# ----------------------------------------------------------------------------------------------
# Coach -> world model / behaviour
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TeammateInfo:
    number: int
    x: float
    y: float
    phi: float
    vx: float
    vy: float
    role: str
    ball_possession: bool
    age: float  # seconds since the team-mate measured this


@dataclass(frozen=True)
class TeamInfo:
    """What the coach last told this robot about the team (may be old or absent)."""

    received_time: float | None = None
    teammates: tuple[TeammateInfo, ...] = ()
    ball: tuple[float, float, float, float] | None = None  # x, y, vx, vy in the team frame
    ball_age: float = float("inf")
    captain: int | None = None


# ----------------------------------------------------------------------------------------------
# World model -> behaviour
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BallBelief:
    x: float  # team frame
    y: float
    z: float
    vx: float
    vy: float
    vz: float
    confidence: float  # 0..1
    age: float  # seconds since last own or team observation
    source: str  # "own", "team" or "none"


class ObstacleBelief(NamedTuple):
    """Another robot, team frame (a named tuple: every belief holds up to nine)."""

    x: float
    y: float
    vx: float
    vy: float
    radius: float


@dataclass(frozen=True)
class WorldBelief:
    """The robot's picture of the situation, in the team frame (own goal at x = -9), predicted to
    `time` (the moment a decision takes effect, paper 4.3)."""

    time: float
    x: float
    y: float
    phi: float
    vx: float  # team frame velocity, m/s
    vy: float
    omega: float
    pose_quality: float  # 0 (lost) .. 1 (sure)
    lost: bool
    ball: BallBelief
    obstacles: tuple[ObstacleBelief, ...]
    teammates: tuple[TeammateInfo, ...]
    ball_possession: bool
    stuck: bool = False
    line_points_world: np.ndarray | None = None  # last white points in team frame, for displays


# ----------------------------------------------------------------------------------------------
# Behaviour -> drivers
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class DriveCommand:
    """Desired robot motion in the robot frame, plus kicker and dribbler (paper 5.1.2)."""

    vx: float = 0.0  # m/s forward
    vy: float = 0.0  # m/s left
    omega: float = 0.0  # rad/s
    kick: str = "none"  # "none", "flat" or "chip"
    kick_speed: float = 0.0
    dribbler: bool = True


STOP = DriveCommand()


@dataclass
class GameContext:
    """Team-level facts the behaviour decides upon besides the world belief: the role the coach
    assigned, the referee situation as the robot tracks it, orders of the captain, the strategy
    parameters. Filled by the control loop."""

    team: str
    number: int
    role: str = "defender"
    referee: Any = None  # robot_agent.referee_state.RefereeState
    captain: int | None = None
    orders: list[str] = field(default_factory=list)  # untyped messages for this robot, this cycle
    messages: list[tuple[int, str]] = field(default_factory=list)  # the same with senders (0: coach)
    strategy: dict[str, Any] = field(default_factory=dict)
    # untyped messages the behaviour sends this cycle: (to, text), to = "all", "coach" or a number;
    # the loop hands them to the coach link (reliable) after the decision and empties the list
    outbox: list[tuple[str | int, str]] = field(default_factory=list)


# ----------------------------------------------------------------------------------------------
# The component interfaces
# ----------------------------------------------------------------------------------------------


class Vision(ABC):
    """Turns a camera image into robocentric observations (paper 4.1)."""

    @abstractmethod
    def process(self, image: CameraImage) -> VisualObservation: ...


class WorldModel(ABC):
    """Fuses observations, odometry and team information into a consistent picture (4.2, 4.3)."""

    @abstractmethod
    def reset_pose(self, x: float, y: float, phi: float) -> None:
        """A person placed the robot here (start of a half)."""

    @abstractmethod
    def update(self, odometry: Odometry, observation: VisualObservation | None, team: TeamInfo) -> None: ...

    @abstractmethod
    def note_command(self, command: DriveCommand, time: float) -> None:
        """The command just sent to the drivers (used to predict the robot's motion)."""

    @abstractmethod
    def belief(self, time: float) -> WorldBelief:
        """The picture predicted to `time`."""

    def note_own_goal(self, colour: str) -> None:
        """Which colour the own goal has ("blue" or "yellow"; the teams change ends at half
        time). A world model that uses the coloured goals to tell its pose from the twin pose
        of the symmetric field listens; others need not."""


class BehaviorComponent(ABC):
    """Maps the situation onto a driving command (paper 5)."""

    @abstractmethod
    def decide(self, belief: WorldBelief, context: GameContext) -> DriveCommand: ...

    def intention_path(self) -> list[str]:
        """Names from the root of the behaviour tree to the active leaf, for monitoring."""
        return []

    def behavior_tree(self) -> Any:
        """The `robot_agent.behavior.framework.BehaviorTree` this component runs, if it is built
        on the framework (for introspection: the tree's structure, and each cycle's intentions,
        gained and lost options); None otherwise."""
        return None
