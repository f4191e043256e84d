"""Configuration of every process in one typed place, loaded from TOML (see `tribots.example.toml`)
and overridden by command-line flags. Defaults run; every number the paper gives is the default
(30 Hz loop, 5-7 Hz exchange, 150-200 ms from image to effect).

One file describes a whole installation: the simulator, the teams (each with its coach's
addresses and its secret key) and the robots' component choices. Each process reads the parts it
needs, so the same file can be copied to a robot on another machine.
"""

from __future__ import annotations

import os

import tomllib
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from shared.impairment import ImpairmentConfig


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid")


class GameConfig(_Section):
    team_size: int = Field(5, ge=1, le=6)
    seed: int = 1
    mode: Literal["realtime", "lockstep"] = "realtime"
    duration_s: float = Field(0.0, ge=0.0, description="simulated seconds of play; 0: until stopped")
    half_length_s: float = Field(900.0, gt=0.0, description="a half of MSL lasts 15 minutes")


class SimConfig(_Section):
    host: str = "127.0.0.1"
    port: int = Field(30000, ge=0, le=65535, description="UDP: drivers and monitor subscriptions")
    refbox_port: int = Field(28097, ge=0, le=65535, description="TCP: the automatic referee's RefBox server")
    key: str = "tribots-sim-link"
    step_s: float = Field(1.0 / 30.0, gt=0.0)
    camera_latency_s: float = Field(0.05, ge=0.0, le=1.0, description="capture to delivery of an image")
    encoder_latency_s: float = Field(0.01, ge=0.0, le=1.0)
    actuator_latency_s: float = Field(0.067, ge=0.0, le=1.0, description="command to effect at the wheels")
    step_timeout_s: float = Field(0.2, gt=0.0, description="lock-step: wait at most this long (wall) for a robot")
    lockstep_lookahead: int = Field(
        3, ge=0, le=8, description="lock-step: steps the sim may run ahead of the robots' answers (capped by the actuator latency)"
    )
    lockstep_coach_slack_s: float = Field(
        0.1, ge=0.0, le=5.0,
        description="lock-step: the sim runs at most this far (simulated s) ahead of the newest truth frame each coach has handled",
    )
    start_timeout_s: float = Field(90.0, gt=0.0, description="wait this long (wall) for every robot and coach")
    monitor_hz: float = Field(15.0, gt=0.0, description="truth stream rate, in simulated time")
    set_piece_delay_s: float = Field(2.0, ge=0.0, description="referee: from a set-piece command to START")
    half_time_break_s: float = Field(
        2.0, ge=0.0, le=900.0, description="referee: HALF_TIME to SECOND_HALF; the robots are carried half way (not part of the duration)"
    )
    auto_referee: bool = True
    realtime_priority: int = Field(
        20, ge=0, le=99,
        description="real time: the simulator's SCHED_FIFO priority where the host permits it, above the robots' (the world "
        "does not wait for them); 0: normal scheduling",
    )


class TeamConfig(_Section):
    key: str

    @model_validator(mode="after")
    def _strategy_valid(self) -> "TeamConfig":
        from shared.strategy import StrategyParameters  # a leaf module; imported here to keep config first

        StrategyParameters.model_validate(self.strategy)  # a wrong name or value fails the configuration
        return self

    coach_host: str = "127.0.0.1"
    coach_port: int = Field(0, ge=0, le=65535, description="UDP port of the coach for its robots")
    http_host: str = "127.0.0.1"
    http_port: int = Field(0, ge=0, le=65535)
    viser_port: int = Field(0, ge=0, le=65535)
    refbox: str | None = Field(None, description="HOST:PORT of the RefBox; default: the simulator's")
    behavior: str | None = Field(None, description="this team's robots play this behaviour instead of robot.behavior")
    strategy: dict[str, Any] = Field(
        default_factory=dict,
        description="the team's strategy parameters at the start (shared.strategy.StrategyParameters: pass_readiness, "
        "aggressiveness, defensive_line, set_piece_distance, kick_speed, formation); the coach's API changes them live",
    )
    api_token: str | None = Field(
        None, min_length=8, max_length=200,
        description="bearer token for REST calls that change anything; default: $TRIBOTS_API_TOKEN_<TEAM>, "
        "$TRIBOTS_API_TOKEN, or one generated and printed at start-up",
    )


class RobotConfig(_Section):
    camera: str = "omni"
    vision: str = "omni"
    world_model: str = "tribots"
    behavior: str = "tribots"
    period_s: float = Field(1.0 / 30.0, gt=0.0, description="perception-action loop: 30 Hz")
    exchange_hz: float = Field(6.0, gt=0.0, le=30.0, description="state messages to the coach: 5-7 Hz")
    prediction_s: float = Field(0.1, ge=0.0, le=1.0, description="predict the world this far ahead (4.3)")
    realtime_priority: int = Field(
        10, ge=0, le=99,
        description="real time: the loop's SCHED_FIFO priority where the host permits it (root, CAP_SYS_NICE, RLIMIT_RTPRIO); "
        "0: normal scheduling. Dropped for good if the loop misses half its deadlines in a second",
    )
    coach_silence_s: float = Field(1.0, gt=0.0)
    role_fallback_s: float = Field(
        3.0, gt=0.0, description="after the coach is silent this long, robots play roles by the rule they all compute alike"
    )
    assume_start_s: float = Field(
        6.0, gt=0.0, description="with the coach silent, a set piece waited on this long is taken as started (its START is lost)"
    )
    components: dict[str, dict[str, Any]] = Field(
        default_factory=dict, description='keyword arguments per component kind, e.g. {"camera": {"params": {...}}}'
    )


class CoachConfig(_Section):
    exchange_hz: float = Field(6.0, gt=0.0, le=30.0)
    message_filters: list[str] = Field(
        default_factory=list, description='untyped-message filters after the shipped ones, "module:attribute" (coach_server/filters.py)'
    )
    inactive_after_s: float = Field(1.0, gt=0.0, description="a robot silent this long is inactive")
    assign_grace_s: float = Field(
        2.0, ge=0.0, description="at start-up the coach assigns roles once it has heard every robot, or this long after the first"
    )
    inactive_after_max_s: float = Field(
        3.0, gt=0.0, description="on a lossy link the coach waits longer before it takes a robot for gone, up to this (shared/link_quality.py)"
    )
    ws_hz: float = Field(15.0, ge=1.0, le=60.0)
    viser: bool = True


class TribotsConfig(_Section):
    game: GameConfig = GameConfig()
    sim: SimConfig = SimConfig()
    teams: dict[str, TeamConfig] = Field(
        default_factory=lambda: {
            "blue": TeamConfig(key="blue-team-secret", coach_port=30010, http_port=8001, viser_port=8011),
            "yellow": TeamConfig(key="yellow-team-secret", coach_port=30020, http_port=8002, viser_port=8012),
        }
    )
    robot: RobotConfig = RobotConfig()
    coach: CoachConfig = CoachConfig()
    impairment: ImpairmentConfig = ImpairmentConfig()
    impairment_links: dict[str, ImpairmentConfig] = Field(
        default_factory=dict, description='per link: "blue.3.up" (robot to coach) or "blue.3.down"'
    )

    @model_validator(mode="after")
    def _teams(self) -> "TribotsConfig":
        for t in self.teams:
            if t not in ("blue", "yellow"):
                raise ValueError(f"teams: unknown team {t!r} (blue or yellow)")
        return self

    def team(self, name: str) -> TeamConfig:
        if name not in self.teams:
            raise KeyError(f"no [teams.{name}] in the configuration")
        return self.teams[name]

    def link_impairment(self, team: str, number: int, direction: Literal["up", "down"]) -> ImpairmentConfig:
        return self.impairment_links.get(f"{team}.{number}.{direction}", self.impairment)


def configured_api_token(token: str | None, team: str) -> str | None:
    """A team's API token as configured: `teams.<team>.api_token`, else $TRIBOTS_API_TOKEN_<TEAM>,
    else $TRIBOTS_API_TOKEN; None if none is (the coach then makes one)."""
    return token or os.environ.get(f"TRIBOTS_API_TOKEN_{team.upper()}") or os.environ.get("TRIBOTS_API_TOKEN") or None


def load(path: str | Path | None) -> TribotsConfig:
    if path is None:
        return TribotsConfig()
    with open(path, "rb") as f:
        data = tomllib.load(f)
    return TribotsConfig.model_validate(data)


def dump_toml(cfg: TribotsConfig) -> str:
    """The configuration as TOML (for the game launcher's run directory)."""
    data = cfg.model_dump(mode="json", exclude_none=True)
    lines: list[str] = []

    def val(v: Any) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float)):
            return repr(v)
        if isinstance(v, str):
            return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
        if isinstance(v, list):
            return "[" + ", ".join(val(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{" + ", ".join(f'"{k}" = {val(x)}' for k, x in v.items()) + "}"
        raise TypeError(type(v))

    def section(name: str, d: dict[str, Any]) -> None:
        scalars = {k: v for k, v in d.items() if not isinstance(v, dict) or k == "components"}
        tables = {k: v for k, v in d.items() if isinstance(v, dict) and k != "components"}
        if scalars or not tables:
            lines.append(f"[{name}]")
            lines.extend(f"{k} = {val(v)}" for k, v in scalars.items())
            lines.append("")
        for k, v in tables.items():
            section(f'{name}."{k}"' if "." in k else f"{name}.{k}", v)

    for name, d in data.items():
        section(name, d)
    return "\n".join(lines)
