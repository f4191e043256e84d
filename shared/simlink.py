"""Messages between the simulator and a robot's drivers (the "hardware" link), and the truth
stream from the simulator to a coach (the monitor).

These cross a process boundary but are not coach messages: they stand for the motor board, the
wheel encoders and the camera, so they are plain frozen dataclasses with strict `from_dict`
parsers (fast: every robot exchanges one of each per 33 ms step). Anything a parser does not
accept raises `ValueError` with the reason; receivers count and drop it.

Coordinates of the camera truth are in the robot's *team* frame (see `shared.geometry`); the
monitor stream is in the *global* frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

KICK_KINDS = ("none", "flat", "chip")
MOTOR_MODES = ("speed", "voltage")


def _f(v: Any, name: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"{name}: expected a number, got {type(v).__name__}")
    x = float(v)
    if not math.isfinite(x):
        raise ValueError(f"{name}: not finite")
    return x


def _i(v: Any, name: str) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise ValueError(f"{name}: expected an integer, got {type(v).__name__}")
    return v


_NUMBER_TYPES = frozenset({int, float})


def _vec(v: Any, n: int, name: str) -> tuple[float, ...]:
    # hot path (every robot parses several of these every 33 ms): checks on the whole list at once
    if type(v) is not list or len(v) != n:
        raise ValueError(f"{name}: expected a list of {n} numbers")
    if not _NUMBER_TYPES.issuperset(map(type, v)):
        raise ValueError(f"{name}: expected numbers")
    t = tuple(map(float, v))
    if not all(map(math.isfinite, t)):
        raise ValueError(f"{name}: not finite")
    return t


def _str(v: Any, allowed: tuple[str, ...], name: str) -> str:
    if v not in allowed:
        raise ValueError(f"{name}: expected one of {allowed}, got {v!r}")
    return str(v)


def _r(v: float) -> float:
    """Round to 0.1 mm / 0.1 mrad: keeps datagrams of a full field under 1,400 bytes."""
    return round(v, 4)


def _d(v: Any, name: str) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise ValueError(f"{name}: expected an object")
    return v


@dataclass(frozen=True)
class MotorCommand:
    """Drivers -> sim, once per cycle. `step` is the sensor frame this answers (-1: hello).

    Wire form: one flat list `[team, number, step, mode, w1, w2, w3, kick, kick_speed,
    dribbler]` (the sim parses ten of these per step)."""

    team: str
    number: int
    step: int
    mode: str = "speed"  # "speed": wheel speed set points in rad/s for the motor board's PID
    wheels: tuple[float, float, float] = (0.0, 0.0, 0.0)  # rad/s, or volts in "voltage" mode
    kick: str = "none"
    kick_speed: float = 0.0  # m/s of the ball leaving the kicker
    dribbler: bool = True

    def to_dict(self) -> list[Any]:
        w = self.wheels
        return [self.team, self.number, self.step, self.mode, w[0], w[1], w[2], self.kick, self.kick_speed, self.dribbler]

    @staticmethod
    def from_dict(d: Any) -> MotorCommand:
        if type(d) is not list or len(d) != 10:
            raise ValueError("motor command: expected a list of 10 fields")
        team, number, step, mode, w0, w1, w2, kick, ks, dribbler = d
        if team not in _TEAMS:
            raise ValueError(f"team: expected blue or yellow, got {team!r}")
        if type(number) is not int or not 1 <= number <= 15:
            raise ValueError("number: expected an integer in 1..15")
        if type(step) is not int:
            raise ValueError("step: expected an integer")
        if mode not in MOTOR_MODES:
            raise ValueError(f"mode: expected one of {MOTOR_MODES}, got {mode!r}")
        if kick not in KICK_KINDS:
            raise ValueError(f"kick: expected one of {KICK_KINDS}, got {kick!r}")
        if type(dribbler) is not bool:
            raise ValueError("dribbler: expected a boolean")
        wheels = _vec([w0, w1, w2], 3, "wheels")
        ks = _f(ks, "kick_speed")
        if not 0.0 <= ks <= 20.0:
            raise ValueError("kick_speed: out of range 0..20")
        return MotorCommand(team, number, step, mode, wheels, kick, ks, dribbler)  # type: ignore[arg-type]


_TEAMS = ("blue", "yellow")
MAX_CAMERA_ROBOTS = 40


@dataclass(frozen=True)
class CameraTruth:
    """What the camera of one robot would capture, at `capture_time`, in the team frame.

    Only the camera driver reads this; it turns it into an image or detections.
    Wire form: one flat list `[t, x, y, phi, ball x, y, z, then x, y, phi of each other robot]`.
    """

    capture_time: float
    pose: tuple[float, float, float]  # the robot's own true pose (x, y, phi)
    ball: tuple[float, float, float]  # ball centre (x, y, z)
    robots: tuple[tuple[float, float, float], ...]  # every other robot's pose, team-mates included
    # which goal is which colour (the MSL goals of the paper's time: one blue, one yellow): whether
    # the goal behind the robot's own team (team frame x = -9) is the blue one; None: not known
    own_goal_blue: bool | None = None

    def to_dict(self) -> list[float]:
        out = [self.capture_time, *(_r(v) for v in self.pose), *(_r(v) for v in self.ball)]
        for r in self.robots:
            out += (_r(v) for v in r)
        return out

    @staticmethod
    def from_dict(d: Any, own_goal_blue: bool | None = None) -> CameraTruth:
        """The wire form, which leaves out `own_goal_blue` (the sensor frame carries it)."""
        if type(d) is not list or len(d) < 7 or (len(d) - 7) % 3 or len(d) > 7 + 3 * MAX_CAMERA_ROBOTS:
            raise ValueError(f"camera: expected a list of 7 + 3 k numbers, k <= {MAX_CAMERA_ROBOTS}")
        v = _vec(d, len(d), "camera")
        it = iter(v[7:])
        return CameraTruth(v[0], v[1:4], v[4:7], tuple(zip(it, it, it)), own_goal_blue)  # type: ignore[arg-type]


@dataclass(frozen=True)
class SensorFrame:
    """Sim -> drivers, once per 33 ms step: motor board readings and the camera's truth.

    `time` is the simulation time at which the frame was sent; the encoder readings were sampled
    at `encoder_time` and the camera truth at `camera.capture_time` (both earlier, by the
    configured sensor latencies).

    Wire form: `{"step": int, "v": [time, enc_t, 3 wheel angles, 3 speeds, 3 currents,
    3 voltages], "cam": CameraTruth wire form or null, "g": 1 if the own goal is the blue one,
    -1 if the yellow one (optional)}` (flat lists: cheap to check).
    """

    step: int
    time: float
    encoder_time: float
    wheel_angle: tuple[float, float, float]  # cumulative wheel angle, rad (encoder, quantised)
    wheel_speed: tuple[float, float, float]  # rad/s, mean over the last step
    current: tuple[float, float, float]  # armature current, A
    voltage: tuple[float, float, float]  # applied motor voltage, V
    camera: CameraTruth | None

    def to_dict(self) -> dict[str, Any]:
        return {
            "step": self.step,
            "v": [
                self.time,
                self.encoder_time,
                *(round(v, 6) for v in self.wheel_angle),
                *(_r(v) for v in self.wheel_speed),
                *(_r(v) for v in self.current),
                *(_r(v) for v in self.voltage),
            ],
            "cam": self.camera.to_dict() if self.camera is not None else None,
            **({"g": 1 if self.camera.own_goal_blue else -1} if self.camera is not None and self.camera.own_goal_blue is not None else {}),
        }

    @staticmethod
    def from_dict(d: Any) -> SensorFrame:
        if type(d) is not dict:
            raise ValueError("sensor frame: expected an object")
        step = d.get("step")
        if type(step) is not int:
            raise ValueError("step: expected an integer")
        v = _vec(d.get("v"), 14, "v")
        cam = d.get("cam")
        g = d.get("g")
        if g is not None and (type(g) is not int or g not in (1, -1)):
            raise ValueError("g: expected 1 or -1")
        camera = None if cam is None else CameraTruth.from_dict(cam, None if g is None else g == 1)
        return SensorFrame(step, v[0], v[1], v[2:5], v[5:8], v[8:11], v[11:14], camera=camera)  # type: ignore[arg-type]


@dataclass(frozen=True)
class RobotTruth:
    team: str
    number: int
    x: float
    y: float
    phi: float
    vx: float
    vy: float
    omega: float


@dataclass(frozen=True)
class MonitorFrame:
    """Sim -> coach: the truth of the whole field in the global frame (for the dashboard and for
    measuring beliefs against truth). A coach of real robots simply never receives one."""

    step: int
    time: float
    ball: tuple[float, float, float, float, float, float]  # centre x, y, z (z = radius on the floor), vx, vy, vz
    robots: tuple[RobotTruth, ...]
    score: dict[str, int]
    second_half: bool
    referee: str  # last referee command
    phase: str  # referee phase, e.g. "stopped", "running", "set_piece"

    def to_dict(self) -> dict[str, Any]:
        return {
            "step": self.step,
            "time": self.time,
            "ball": [_r(v) for v in self.ball],
            "robots": [
                [r.team, r.number, *(_r(v) for v in (r.x, r.y, r.phi, r.vx, r.vy, r.omega))] for r in self.robots
            ],
            "score": dict(self.score),
            "second_half": self.second_half,
            "referee": self.referee,
            "phase": self.phase,
        }

    @staticmethod
    def from_dict(d: Any) -> MonitorFrame:
        d = _d(d, "monitor frame")
        robots = d.get("robots")
        if not isinstance(robots, list) or len(robots) > 40:
            raise ValueError("robots: expected a list")
        rs = []
        for r in robots:
            if type(r) is not list or len(r) != 8:
                raise ValueError("robots[]: expected 8 fields")
            team, number = r[0], r[1]
            if team not in _TEAMS:
                raise ValueError(f"robots[].team: expected blue or yellow, got {team!r}")
            if type(number) is not int:
                raise ValueError("robots[].number: expected an integer")
            rs.append(RobotTruth(team, number, *_vec(r[2:], 6, "robots[]")))
        score = _d(d.get("score"), "score")
        return MonitorFrame(
            step=_i(d.get("step"), "step"),
            time=_f(d.get("time"), "time"),
            ball=_vec(d.get("ball"), 6, "ball"),  # type: ignore[arg-type]
            robots=tuple(rs),
            score={"blue": _i(score.get("blue", 0), "score.blue"), "yellow": _i(score.get("yellow", 0), "score.yellow")},
            second_half=bool(d.get("second_half", False)),
            referee=str(d.get("referee", "")),
            phase=str(d.get("phase", "")),
        )
