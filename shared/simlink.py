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
    """Drivers -> sim, once per cycle. `step` is the sensor frame this answers (-1: hello)."""

    team: str
    number: int
    step: int
    mode: str = "speed"  # "speed": wheel speed set points in rad/s for the motor board's PID
    wheels: tuple[float, float, float] = (0.0, 0.0, 0.0)  # rad/s, or volts in "voltage" mode
    kick: str = "none"
    kick_speed: float = 0.0  # m/s of the ball leaving the kicker
    dribbler: bool = True

    def to_dict(self) -> dict[str, Any]:
        return {
            "team": self.team,
            "number": self.number,
            "step": self.step,
            "mode": self.mode,
            "wheels": list(self.wheels),
            "kick": self.kick,
            "kick_speed": self.kick_speed,
            "dribbler": self.dribbler,
        }

    @staticmethod
    def from_dict(d: Any) -> MotorCommand:
        d = _d(d, "motor command")
        team = _str(d.get("team"), ("blue", "yellow"), "team")
        number = _i(d.get("number"), "number")
        if not 1 <= number <= 15:
            raise ValueError("number: out of range 1..15")
        dribbler = d.get("dribbler", True)
        if not isinstance(dribbler, bool):
            raise ValueError("dribbler: expected a boolean")
        ks = _f(d.get("kick_speed", 0.0), "kick_speed")
        if not 0.0 <= ks <= 20.0:
            raise ValueError("kick_speed: out of range 0..20")
        return MotorCommand(
            team=team,
            number=number,
            step=_i(d.get("step"), "step"),
            mode=_str(d.get("mode", "speed"), MOTOR_MODES, "mode"),
            wheels=_vec(d.get("wheels"), 3, "wheels"),  # type: ignore[arg-type]
            kick=_str(d.get("kick", "none"), KICK_KINDS, "kick"),
            kick_speed=ks,
            dribbler=dribbler,
        )


@dataclass(frozen=True)
class CameraTruth:
    """What the camera of one robot would capture, at `capture_time`, in the team frame.

    Only the camera driver reads this; it turns it into an image or detections.
    """

    capture_time: float
    pose: tuple[float, float, float]  # the robot's own true pose (x, y, phi)
    ball: tuple[float, float, float]  # ball centre (x, y, z)
    robots: tuple[tuple[float, float, float], ...]  # every other robot's pose, team-mates included

    def to_dict(self) -> dict[str, Any]:
        return {
            "t": self.capture_time,
            "pose": [_r(v) for v in self.pose],
            "ball": [_r(v) for v in self.ball],
            "robots": [[_r(v) for v in r] for r in self.robots],
        }

    @staticmethod
    def from_dict(d: Any) -> CameraTruth:
        d = _d(d, "camera")
        robots = d.get("robots")
        if not isinstance(robots, list) or len(robots) > 40:
            raise ValueError("camera.robots: expected a list of at most 40 poses")
        return CameraTruth(
            capture_time=_f(d.get("t"), "camera.t"),
            pose=_vec(d.get("pose"), 3, "camera.pose"),  # type: ignore[arg-type]
            ball=_vec(d.get("ball"), 3, "camera.ball"),  # type: ignore[arg-type]
            robots=tuple(_vec(r, 3, "camera.robots[]") for r in robots),  # type: ignore[misc]
        )


@dataclass(frozen=True)
class SensorFrame:
    """Sim -> drivers, once per 33 ms step: motor board readings and the camera's truth.

    `time` is the simulation time at which the frame was sent; the encoder readings were sampled
    at `encoder_time` and the camera truth at `camera.capture_time` (both earlier, by the
    configured sensor latencies).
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
            "time": self.time,
            "enc_t": self.encoder_time,
            "angle": [round(v, 6) for v in self.wheel_angle],
            "speed": [_r(v) for v in self.wheel_speed],
            "current": [_r(v) for v in self.current],
            "voltage": [_r(v) for v in self.voltage],
            "camera": self.camera.to_dict() if self.camera is not None else None,
        }

    @staticmethod
    def from_dict(d: Any) -> SensorFrame:
        d = _d(d, "sensor frame")
        cam = d.get("camera")
        return SensorFrame(
            step=_i(d.get("step"), "step"),
            time=_f(d.get("time"), "time"),
            encoder_time=_f(d.get("enc_t"), "enc_t"),
            wheel_angle=_vec(d.get("angle"), 3, "angle"),  # type: ignore[arg-type]
            wheel_speed=_vec(d.get("speed"), 3, "speed"),  # type: ignore[arg-type]
            current=_vec(d.get("current"), 3, "current"),  # type: ignore[arg-type]
            voltage=_vec(d.get("voltage"), 3, "voltage"),  # type: ignore[arg-type]
            camera=None if cam is None else CameraTruth.from_dict(cam),
        )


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
            if not isinstance(r, list) or len(r) != 8:
                raise ValueError("robots[]: expected 8 fields")
            rs.append(
                RobotTruth(
                    team=_str(r[0], ("blue", "yellow"), "robots[].team"),
                    number=_i(r[1], "robots[].number"),
                    **{k: _f(v, k) for k, v in zip(("x", "y", "phi", "vx", "vy", "omega"), r[2:])},
                )
            )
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
