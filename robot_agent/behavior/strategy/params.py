"""Every tuning number of the Tribots strategy in one typed place (`StrategyParams`), and the
team's live strategy parameters that the coach may change during a game (paper 5.2: "the coach
computer might change some parameters of the team strategy like the readiness to play passes or
the aggressiveness of the team"), read from `GameContext.strategy` with defaults
(`TeamStrategy`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

from robot_agent.behavior.skills import MotionParams
from shared.geometry import FIELD

__all__ = ["StrategyParams", "TeamStrategy"]


@dataclass(frozen=True)
class TeamStrategy:
    """The live strategy parameters (`GameContext.strategy`), each with a default that plays.

    - ``pass_readiness`` 0..1: 0 never passes in open play, 1 passes whenever a team-mate is
      better placed; it scales how much better the receiver must be.
    - ``aggressiveness`` 0..1: how far up the field the team presses; at >= `press_threshold`
      a second field player (the supporter) attacks the ball when an opponent has it in the
      own half, and the attacker shoots from farther.
    - ``defensive_line`` x in m (team frame): the defenders never stand farther up than this.
    - ``set_piece_distance`` m: the distance to the ball at opponent set plays (MSL: 2 m).
    - ``kick_speed`` m/s of a shot.
    """

    pass_readiness: float = 0.5
    aggressiveness: float = 1.0
    defensive_line: float = -2.0
    set_piece_distance: float = 2.0
    kick_speed: float = 7.0

    @classmethod
    def from_context(cls, strategy: dict[str, Any] | None) -> TeamStrategy:
        if not strategy:
            return _DEFAULT_TEAM
        values: dict[str, float] = {}
        for f in fields(cls):
            v = strategy.get(f.name)
            if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
                values[f.name] = float(v)
        if not values:
            return _DEFAULT_TEAM
        t = cls(**values)
        return cls(
            pass_readiness=min(max(t.pass_readiness, 0.0), 1.0),
            aggressiveness=min(max(t.aggressiveness, 0.0), 1.0),
            defensive_line=min(max(t.defensive_line, -FIELD.half_length + 2.0), FIELD.half_length - 2.0),
            set_piece_distance=max(t.set_piece_distance, 0.5),
            kick_speed=min(max(t.kick_speed, 1.0), 7.0),
        )


_DEFAULT_TEAM = TeamStrategy()


@dataclass(frozen=True)
class StrategyParams:
    """Tuning of the strategy (SI units). `TribotsStrategy(params=...)` takes an instance or a
    dict of overrides (from a configuration file)."""

    # driving of field players (the robot's limits: RobotSpec.max_speed 3 m/s)
    motion: MotionParams = field(default_factory=lambda: MotionParams(max_speed=3.0, max_accel=3.5))
    # the goalkeeper moves on short ways: quick but precise
    keeper_motion: MotionParams = field(default_factory=lambda: MotionParams(max_speed=2.5, max_accel=4.0, k_pos=4.0))
    # ... and saving a shot, at full speed, braking late: a 7 m/s shot from 8 m crosses the
    # keeper's line some 1.2 s after the kick, of which perception and actuation take 0.3-0.4 s;
    # braking at 2 m/s^2 from the start the keeper would need 0.9 s for 0.8 m instead of 0.65 s
    save_motion: MotionParams = field(default_factory=lambda: MotionParams(max_speed=3.0, max_accel=4.0, k_pos=5.0, brake_accel=4.0))
    # ball
    min_ball_confidence: float = 0.05
    rolling_decel: float = 0.4  # m/s^2
    meet_speed: float = 2.2  # m/s a robot makes on average on its way to the ball
    # attack
    shoot_distance: float = 8.5  # m to the goal centre from where a shot is tried ...
    aggressive_shoot_distance: float = 9.5  # ... at full aggressiveness
    scramble_distance: float = 3.0  # m: this close, shoot at a free aim whatever the keeper
    pressed_shot_distance: float = 6.5  # m: this close and pressed, too
    pressure_distance: float = 1.0  # m (plus the radius): an opponent this close presses
    dribble_to_x: float = FIELD.half_length - 3.0  # m: dribble towards this x in front of the goal
    hold_time: float = 2.5  # s with the ball and no progress: play it forward
    blocked_distance: float = 1.0  # m: an obstacle this far ahead blocks the dribbling
    forward_kick_speed: float = 3.5  # m/s of a ball played forward past the opponents
    clear_kick_speed: float = 6.0  # m/s of a clearance
    contact_kick_speed: float = 7.0  # m/s of a shot on contact
    contest_distance: float = 0.8  # m (+ radius): an opponent this close to the ball contests it
    # passing
    pass_min_distance: float = 1.8
    pass_max_distance: float = 7.0
    pass_gain: float = 2.0  # m closer to the goal the receiver must be, at pass readiness 0.5
    pass_announce_time: float = 4.0  # s an announced pass stays valid
    receive_distance: float = 0.6  # m: the receiver waits until the ball is this close
    keep_off_pass_line: float = 1.0  # m the others keep from an announced pass line
    # support
    support_distance: float = 2.0  # m kept from the ball when not playing it
    support_ahead: float = 2.5
    support_side: float = 2.5
    rebound_x: float = FIELD.half_length - 2.8
    rebound_y: float = 1.8
    first_margin: float = 0.6  # s: a non-attacker this much sooner at a rolling ball plays it
    # defence
    defender_fraction: float = 0.45  # of the distance own goal -> ball
    defender_min: float = 2.6
    defender_offset: float = 0.7
    cover_x: float = 2.4
    cover_y: float = 1.6
    clear_depth: float = FIELD.penalty_area_depth + 1.8  # m from the own goal line
    clear_half_width: float = FIELD.penalty_area_width / 2.0 + 1.2
    tackle_x: float = 0.0  # m: a defender attacks an opponent's ball up to this x ...
    tackle_distance: float = 3.0  # m ... this close to it, from the goal side (`roles.TackleCondition`)
    press_threshold: float = 0.55  # aggressiveness from which the supporter presses
    keeper_ball_distance: float = 5.0  # m from the own goal centre: a ball rolling into the goal this close is the keeper's
    # goalkeeper (paper 5.3)
    keeper_radius: float = 0.6  # m arc in front of the goal centre
    keeper_max_angle: float = math.radians(65.0)
    keeper_stereo_angle: float = math.radians(35.0)  # half the perspective camera's 80 deg, less a margin
    keeper_scan_amplitude: float = 0.8  # rad
    keeper_scan_period: float = 4.0  # s
    keeper_clear_distance: float = 1.3
    # set plays
    # m added to the keep-off radius of an opponent set play (the referee counts a robot closer
    # than the distance less 0.2 m): room for a crowd on the circle, localisation errors and
    # robots that push each other
    distance_margin: float = 0.6
    dropball_margin: float = 0.4  # m added to the drop ball distance
    dropball_distance: float = 1.0  # m (the simulator's referee wants 0.8)
    penalty_distance: float = 3.0
    taker_distance: float = 0.5  # m behind the ball before a set piece
    set_piece_shot_distance: float = 6.0  # m: from this close a set piece is a shot ...
    set_piece_shot_angle: float = math.radians(12.0)  # ... if the goal's mouth is seen under this angle at least
    set_piece_pass_max: float = 6.0
    release_time: float = 4.5  # s after START the taker plays the ball at once (MSL: within 7 s)
    watch_distance: float = 3.0  # m from the ball at which the watcher wants to stand (<= camera range 5 m)
    watch_moved: float = 0.3  # m the ball moves before the watcher tells "taken"
    # spreading out (5.3)
    search_omega: float = 1.0  # rad/s turning while searching
