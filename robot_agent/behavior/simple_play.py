"""A simple but real way of playing soccer: one hand-written policy per role (paper 5.2 roles,
5.3 perception-aware behaviour). The paper's behaviour framework (5.1) is another implementation.

Roles (assigned by the coach, `GameContext.role`):

- goalkeeper: stays on an arc in front of the own goal, on the line between ball and goal
  centre, facing the ball; moves to where the (predicted) ball rolling towards the goal will
  cross; clears a slow ball close to it; turns left and right when it does not know the ball, so
  that the ball is not hidden in a dead angle of the mirror mount (5.3);
- attacker: meets a rolling ball where it can reach it in time (`_meet`); goes round the ball on
  a curve to behind it relative to where the ball is to go (fast while far, slowing only close
  to the ball, without overshooting the line), then takes it along the line through the ball;
  when it cannot get behind the ball (an obstacle there, or too long close to it) or is close to
  it away from the opponent goal, it takes the ball the way it comes if that sends it forward.
  It kicks on contact: a shot (flat, 7 m/s) when the heading sends the ball inside the posts and
  the shot passes the keeper before the keeper can get into its way (`_beats_keeper`; where it is
  seen, else where keepers stand) on a clear line, up to `shoot_distance`; closer than
  `scramble_distance` whatever the opponents do, but not straight at the keeper. Without a shot:
  near the goal it passes to a team-mate who has one; wide by the goal line it plays the ball
  back in front of the goal; with an opponent at the ball it kicks it forward past the opponents
  (`_free_direction`, dosed to stay on the field); else it takes the ball into the mouth and
  dribbles towards a place in front of the goal gently enough to keep it (the dribbling fingers
  hold the ball with little force: forward motion only, limited acceleration and turning),
  shooting as soon as it can; pressed or blocked, it turns with the ball to a free direction and
  kicks it there;
- defender_left, defender_right, defender (and any unknown role): the defender of the ball's side
  stands between ball and own goal, offset to its side, blocking the line; the other marks the
  opponent nearest to the own goal (goal side of it), else covers its side of the goal; they
  clear the ball when it comes close to the own penalty area and they are the team's nearest to
  it (forward, past the opponents, dosed to stay on the field); otherwise they keep away from
  the ball so as not to crowd the attacker;
- supporter: offers itself ahead of and across from the ball; with the ball in the opponent half
  it waits for rebounds in front of the opponent goal, close to a scramble on the goal side of
  the ball (off the line of a shot); it keeps `support_distance` from the ball.

A field player that is clearly first at a rolling ball (the attacker far from it), or a supporter
that a ball rolls to, plays it as the attacker would. When nobody knows the ball the field
players spread over the field and turn (5.3).

Referee (`GameContext.referee`, a `RefereeState`): "stopped" and "ended" give a zero command with
the dribbler off; "pre_set_piece" goes to legal positions (own set piece: the taker behind the
ball facing the opponent goal, the others supporting; opponent's: at least `set_piece_distance`
from the ball, and out of the centre circle at an opponent kick-off; kick-off: all in the own
half); "set_piece": the own taker shoots (close to the goal), passes to a near team-mate or kicks
into open space (the first with a free way), then does not touch the ball again until the game
runs (no double touch), the others hold; opponent's: keep the distance until the game runs.

Skills: `_go_to` (proportional control with speed and acceleration limits, or at the speed limit
when following a moving target, a tangent detour around the nearest obstacle in the way, targets
kept inside the field and out of the own goal area for field players), turning to a heading, and
kicking (on contact: the kicker is armed while the ball is about to be in the mouth; it fires
only if the ball gets there). Commands are computed in the team frame and turned into the robot
frame with the believed heading.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass

from robot_agent.interfaces import BehaviorComponent, DriveCommand, GameContext, WorldBelief
from shared.geometry import BALL, FIELD, ROBOT

log = logging.getLogger(__name__)

FIELD_ROLES = ("attacker", "supporter", "defender_left", "defender_right", "defender")
ROLES = ("goalkeeper",) + FIELD_ROLES

_HL, _HW = FIELD.half_length, FIELD.half_width
_OWN_GOAL = (-_HL, 0.0)
_OPP_GOAL = (_HL, 0.0)


# what a role's policy asks the motion skills for: (x, y, heading, name of the intention) in
# the team frame; heading None: keep turning (searching)
Goal = tuple[float, float, "float | None", str]


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def _clip(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else hi if v > hi else v


@dataclass(frozen=True)
class SimplePlayParams:
    """Tuning of the simple play (SI units). `GameContext.strategy` may override
    `set_piece_distance` and `kick_speed` by those names."""

    # driving
    max_speed: float = 2.5  # m/s
    max_accel: float = 3.0  # m/s^2
    max_omega: float = 3.0  # rad/s
    max_alpha: float = 15.0  # rad/s^2
    k_pos: float = 2.5  # 1/s, proportional gain of go_to
    k_phi: float = 3.5  # 1/s, proportional gain of turning
    brake_accel: float = 2.0  # m/s^2 assumed for braking into a target
    clearance: float = 0.2  # m kept between robot bodies when passing an obstacle
    ball_clearance: float = 0.18  # m kept from the ball going round it
    field_margin: float = 0.4  # m beyond the lines a target may lie
    # attacker
    behind_distance: float = 0.55  # m: the attacker goes round the ball at least this far from it
    take_angle: float = math.radians(22.0)  # the lane behind the ball in which it takes the ball ...
    take_lane: float = 0.08  # m ... is this wide at the ball and widens by this angle
    take_lane_keep: float = 0.2  # m: ... once taking, this wide, widening by ...
    take_keep_angle: float = math.radians(45.0)  # ... this angle
    turn_distance: float = 1.0  # m from the ball: going round it, face the way it is to go
    take_lookahead: float = 0.6  # m: taking, it steers to the line through the ball this far ahead
    side_damping: float = 0.35  # s of the robot's sideways motion taken off its aim when taking
    take_accel: float = 2.0  # m/s^2 braking towards the ball (fast while far, slow only close)
    circle_step: float = math.radians(45.0)  # going round the ball: at least this far ahead
    circle_speed: float = 1.6  # m/s going round the ball close to it ...
    circle_brake: float = 1.2  # m/s^2 ... slowing down to arrive behind it (with the latencies)
    push_angle: float = math.radians(60.0)  # cannot get behind: take the ball this far off the aim
    orbit_time: float = 1.5  # s close to the ball without getting behind it: take it as it comes
    push_distance: float = 1.2  # m: this close, take it as it comes (within push_angle) anyway ...
    precise_distance: float = 6.0  # m: ... unless the ball is this close to the opponent goal
    approach_speed: float = 1.0  # m/s when about to take the ball into the mouth
    contact_speed: float = 1.5  # m/s when about to kick the ball on contact
    contact_reach: float = 0.2  # m beyond the mouth at which the kicker is armed on contact
    kick_tolerance: float = math.radians(15.0)  # heading error of a kick on contact (clearing)
    dribble_speed: float = 1.6  # m/s with the ball
    dribble_to: float = 3.0  # m: it dribbles towards a point this far in front of the goal
    dribble_omega: float = 1.5  # rad/s with the ball
    # the dribbling fingers hold the ball with little force (~2.7 m/s^2 on the ball): with the
    # ball, drive forward only, and accelerate and turn gently
    dribble_accel: float = 2.0  # m/s^2 (braking harder lets the ball roll off)
    dribble_alpha: float = 3.0  # rad/s^2
    hold_time: float = 1.5  # s with the ball, no shot, dribbling into an obstacle: kick it forward
    blocked_distance: float = 1.2  # m ahead
    # an opponent this close to the ball contests it: play it forward past the opponents
    contest_distance: float = 0.9  # m (plus the obstacle's radius)
    commit_distance: float = 1.2  # m: this close, taking the ball, it keeps the direction
    meet_speed: float = 2.0  # m/s a robot makes on average on its way to the ball
    follow_gain: float = 0.7  # of the ball's velocity added going to the place behind a rolling ball
    first_margin: float = 0.7  # s: a non-attacker this much sooner at a rolling ball ...
    first_min_speed: float = 1.0  # m/s (rolling) ...
    first_attacker_distance: float = 2.0  # m: ... than the others plays it, if the attacker is not this close to it
    free_turns: tuple[float, ...] = tuple(math.radians(a) for a in (0.0, 25.0, -25.0, 50.0, -50.0, 75.0, -75.0))
    free_min_forward: float = 0.15  # cos of the direction from the +x axis (not backwards)
    free_length: float = 2.5  # m of clear way
    forward_kick_speed: float = 3.0  # m/s: rolls ~11 m
    # wide by the opponent goal line (within cross_depth, the goal seen under less than
    # cross_angle): play the ball to cross_x in front of the goal, arriving with cross_arrive
    cross_depth: float = 4.0  # m
    cross_angle: float = math.radians(18.0)
    cross_x: float = 2.5  # m
    cross_arrive: float = 1.5  # m/s
    # shots: a flat kick at 7 m/s loses only ~0.6 m/s over 10 m
    shoot_distance: float = 9.0  # m to the goal, with a clear line
    pressure_shoot_distance: float = 10.0  # m: shoot from this far when an opponent is close
    pressure_distance: float = 1.0  # m: an opponent this close to the robot presses it
    scramble_distance: float = 4.5  # m: this close, shoot whatever the keeper and opponents do
    shot_margin: float = 0.08  # m the ball passes inside a post at least
    kick_speed: float = 7.0  # m/s (flat kick, 5-7)
    goal_aim: float = 0.55  # m from the goal centre when aiming at a side
    goal_aims: tuple[float, ...] = (0.6, -0.6, 0.3, -0.3, 0.0)  # m: points on the goal line to aim at
    # the opponent keeper, as a shot sees it: it needs this long to react and accelerates so
    keeper_reaction: float = 0.3  # s
    keeper_accel: float = 3.0  # m/s^2
    shot_time_margin: float = -0.1  # s by which a shot must beat the keeper ...
    pressure_time_margin: float = 0.15  # s ... less this when pressed
    kick_cooldown: float = 0.6  # s between kicks
    # goalkeeper (paper 5.3)
    keeper_radius: float = 0.6  # m, arc in front of the goal centre
    keeper_max_angle: float = math.radians(65.0)
    keeper_scan_amplitude: float = 0.8  # rad, turning left/right without a ball
    keeper_scan_period: float = 4.0  # s
    keeper_clear_distance: float = 1.2  # m: a slow ball this close is cleared
    # defenders
    defender_fraction: float = 0.45  # of the distance goal -> ball
    defender_min: float = 2.6  # m from the own goal centre
    defender_max: float = 8.0
    defender_offset: float = 0.7  # m to the side of the line ball -> goal
    side_switch: float = 0.5  # m: the ball this far over: the defender of that side blocks, ...
    mark_distance: float = 0.9  # m: ... the other marks an opponent (goal side of it) ...
    mark_skip: float = 1.2  # m: ... not the one at the ball
    cover_switch: float = 1.0  # m: the ball this far over on the other side: cover the own side ...
    cover_x: float = 2.4  # m ... this far out of the goal ...
    cover_y: float = 1.6  # m ... and to the side
    clear_depth: float = FIELD.penalty_area_depth + 1.5  # m from the own goal line
    clear_half_width: float = FIELD.penalty_area_width / 2.0 + 1.0
    clear_kick_speed: float = 6.0
    # supporter
    support_ahead: float = 2.0
    support_side: float = 3.0
    support_distance: float = 2.0  # m kept from the ball (defenders: 0.6 of it) when not nearest
    rebound_from_x: float = 0.0  # ball beyond this: wait for rebounds in front of the goal ...
    rebound_x: float = _HL - 2.6  # ... here (outside the penalty area) ...
    rebound_y: float = 1.8  # ... on the far side
    near_goal_x: float = 3.5  # ball beyond this: close by it on the goal side, ...
    scramble_angle: float = math.radians(55.0)  # ... this far off the way to the goal ...
    scramble_distance_support: float = 2.0  # m ... this far from it
    # set pieces
    set_piece_distance: float = 2.0  # m, MSL: opponents keep 2 m (configurable)
    dropball_distance: float = 1.0
    penalty_distance: float = 3.0
    distance_margin: float = 0.35  # m added to every keep-off radius
    taker_distance: float = 0.5  # m behind the ball before a set piece
    pass_speed_min: float = 1.5
    pass_speed_max: float = 5.0
    pass_max_distance: float = 6.0  # m to a team-mate passed to
    pass_zone: float = 8.0  # m from the opponent goal: the attacker passes to a team-mate with a shot ...
    pass_arrive: float = 1.2  # m/s ... arriving this fast
    receive_width: float = 0.8  # m: a ball rolling to pass this close: the supporter plays it
    set_piece_shot_distance: float = 6.0  # m: from this close a set piece is a shot
    # ball knowledge
    min_ball_confidence: float = 0.05
    ball_rolling_decel: float = 0.4  # m/s^2, for leading a rolling ball and dosing passes
    search_omega: float = 1.0  # rad/s while searching


# home positions (team frame) when nobody knows the ball
_SPREAD = {
    "attacker": (2.5, 0.0),
    "supporter": (0.5, 3.5),
    "defender_left": (-4.5, 2.5),
    "defender_right": (-4.5, -2.5),
    "defender": (-5.0, 0.0),
}


class SimplePlay(BehaviorComponent):
    """See the module docstring. Deterministic: the same beliefs give the same commands."""

    def __init__(self, team: str = "blue", number: int = 1, params: SimplePlayParams | dict = SimplePlayParams()) -> None:
        if isinstance(params, dict):  # from a configuration file
            params = SimplePlayParams(**params)
        self.team = team
        self.number = number
        self.params = params
        self._path: list[str] = ["simple_play"]
        self._last_time: float | None = None
        self._v = (0.0, 0.0, 0.0)  # last commanded team-frame velocity and omega
        self._last_kick = -math.inf
        self._played_set_piece: float | None = None  # start time of the set piece this robot kicked
        # the situation of the current decision (set at the start of every `decide`)
        self._b: WorldBelief | None = None
        self._ctx = GameContext(team, number)
        self._role = "defender"
        self._dt = 1.0 / 30.0
        self._kick: tuple[str, float] = ("none", 0.0)
        self._dribbler = False
        self._speed_limit = params.max_speed
        self._omega_limit = params.max_omega
        self._avoid_ball = False  # drive around the ball (not through it)
        self._goal_area_ok = False  # field players keep out of the own goal area
        self._dribbling = False  # the ball is in the mouth: forward motion only, gently
        self._cruise = False  # drive at the speed limit whatever the distance to the target
        self._ff = (0.0, 0.0)  # velocity added to the way to the target (following a rolling ball)
        self._taking = False  # the attacker is on the line through the ball, taking it
        self._orbit_since: float | None = None  # since when it has been close to the ball, not behind it
        self._held_since: float | None = None  # since when it has held the ball
        self._free_dir: float | None = None  # the direction it plays a contested ball
        self._take_dir: tuple[float, float] | None = None  # direction and kick speed it takes the ball in
        self._commit_g: tuple[float, float] | None = None  # unit vector along which it is taking the ball
        self._ball_side = 1.0 if number % 2 else -1.0  # side of the field the ball is on (hysteresis)
        self._aim_y: float | None = None  # where on the goal line it aims
        self._meet_cache: tuple | None = None  # (belief, _meet of this robot)
        self._obstacles_cache: list[tuple[float, float, float]] | None = None  # of this decision
        self._opponents_cache: list[tuple[float, float, float]] | None = None
        self._pressed_cache: bool | None = None

    def intention_path(self) -> list[str]:
        return list(self._path)

    # ------------------------------------------------------------------------------------------
    def decide(self, belief: WorldBelief, context: GameContext) -> DriveCommand:
        p = self.params
        t = belief.time
        dt = 1.0 / 30.0 if self._last_time is None else _clip(t - self._last_time, 0.005, 0.1)
        self._last_time = t
        role = context.role if context.role in ROLES else "defender"
        ref = context.referee
        phase = ref.phase if ref is not None else "running"
        if phase in ("stopped", "ended"):
            self._path = ["simple_play", role, "stopped"]
            self._v = (0.0, 0.0, 0.0)
            return DriveCommand(0.0, 0.0, 0.0, "none", 0.0, False)
        self._b = belief
        self._ctx = context
        self._role = role
        self._obstacles_cache = None
        self._opponents_cache = None
        self._pressed_cache = None
        self._dt = dt
        self._kick = ("none", 0.0)
        self._dribbler = False
        self._speed_limit = p.max_speed
        self._omega_limit = p.max_omega
        self._avoid_ball = False
        self._goal_area_ok = role == "goalkeeper"
        self._dribbling = False
        self._cruise = False
        self._ff = (0.0, 0.0)
        if phase == "pre_set_piece":
            goal = self._pre_set_piece(ref)
        elif phase == "set_piece":
            goal = self._set_piece(ref)
        else:
            goal = self._play()
        self._path = ["simple_play", role, goal[3]]
        return self._go_to(goal)

    # --- helpers ---------------------------------------------------------------------------------
    def _ball_known(self) -> bool:
        b = self._b.ball
        return b.source != "none" and b.confidence >= self.params.min_ball_confidence

    def _strategy(self, name: str) -> float:
        v = self._ctx.strategy.get(name)
        return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else float(getattr(self.params, name))

    def _obstacles(self) -> list[tuple[float, float, float]]:
        """Everything to drive around: believed obstacles and team-mates (not oneself); computed
        once a decision (do not modify the list)."""
        if self._obstacles_cache is None:
            b = self._b
            out = [(o.x, o.y, o.radius) for o in b.obstacles]
            for m in b.teammates:
                if m.number != self.number:
                    out.append((m.x, m.y, ROBOT.radius))
            self._obstacles_cache = out
        return self._obstacles_cache

    def _opponents(self) -> list[tuple[float, float, float]]:
        """Obstacles that are not near a reported team-mate; computed once a decision."""
        if self._opponents_cache is None:
            mates = [(m.x, m.y) for m in self._b.teammates if m.number != self.number]
            out = []
            for o in self._b.obstacles:
                ox, oy = o.x, o.y
                for mx, my in mates:
                    if (ox - mx) ** 2 + (oy - my) ** 2 <= 0.25:
                        break
                else:
                    out.append((ox, oy, o.radius))
            self._opponents_cache = out
        return self._opponents_cache

    def _face(self, x: float, y: float) -> float:
        b = self._b
        return math.atan2(y - b.y, x - b.x) if (x - b.x) ** 2 + (y - b.y) ** 2 > 1e-6 else b.phi

    # --- normal play -----------------------------------------------------------------------------
    def _play(self) -> Goal:
        role = self._role
        if role == "goalkeeper":
            return self._goalkeeper()
        if not self._ball_known():
            hx, hy = _SPREAD.get(role, _SPREAD["defender"])
            if role == "supporter" and self.number % 2 == 0:
                hy = -hy
            return (hx, hy, None, "search_ball")
        if role == "attacker":
            return self._attacker()
        if self._first_at_ball() or (role == "supporter" and self._coming_to_me()):
            # the ball comes to it (the coach's attacker is slower there): play it
            g = self._attacker()
            return (g[0], g[1], g[2], "intercept_" + g[3])
        if role == "supporter":
            return self._supporter()
        return self._defender(role)

    def _attacker(self) -> Goal:
        """Shoot when the way is clear; when an opponent is at the ball, play it forward past
        the opponents instead (see `_free_direction`). Close to the ball and on the line
        through it, the robot keeps the direction it is taking the ball in."""
        p = self.params
        b = self._b
        if b.ball_possession:
            return self._with_ball_to_goal()
        self._held_since = None
        aim = self._goal_aim()
        bx, by = self._ball_ahead()
        if self._taking and self._take_dir is not None and math.hypot(bx - b.x, by - b.y) < p.commit_distance:
            a, ks = self._take_dir
            return self._approach(bx + 5.0 * math.cos(a), by + 5.0 * math.sin(a), shoot=True, kick_speed=ks)
        # wide by the goal line the goal is too narrow to shoot at: play it back in front of
        # the goal (where the supporter waits), dosed to arrive slowly
        g0 = math.atan2(FIELD.goal_width / 2.0 - by, _HL - bx) - math.atan2(-FIELD.goal_width / 2.0 - by, _HL - bx)
        if bx > _HL - p.cross_depth and g0 < p.cross_angle:
            cx, cy = _HL - p.cross_x, 0.0
            d = math.hypot(cx - bx, cy - by)
            ks = math.sqrt(p.cross_arrive**2 + 2.0 * p.ball_rolling_decel * d)
            g = self._approach(cx, cy, shoot=True, kick_speed=ks)
            self._take_dir = (math.atan2(cy - by, cx - bx), ks)
            return (g[0], g[1], g[2], "cross" if g[3] == "kick_forward" else g[3])
        # near the goal without a shot of its own: pass to a team-mate who has one
        if math.hypot(_HL - bx, by) < p.pass_zone and not self._clear_line(bx, by, aim[0], aim[1]):
            mate = self._pass_target(bx, by)
            if mate is not None:
                d = math.hypot(mate[0] - bx, mate[1] - by)
                ks = math.sqrt(p.pass_arrive**2 + 2.0 * p.ball_rolling_decel * d)
                g = self._approach(mate[0], mate[1], shoot=True, kick_speed=ks)
                self._take_dir = (math.atan2(mate[1] - by, mate[0] - bx), ks)
                return (g[0], g[1], g[2], "pass" if g[3] == "kick_forward" else g[3])
        contested = any((ox - bx) ** 2 + (oy - by) ** 2 < (p.contest_distance + r) ** 2 for ox, oy, r in self._opponents())
        free = None
        if contested and not self._clear_line(bx, by, aim[0], aim[1]):
            prefer = self._free_dir if self._free_dir is not None else math.atan2(by - b.y, bx - b.x)
            free = self._free_direction(bx, by, math.atan2(aim[1] - by, aim[0] - bx), prefer)
        if free is not None:
            self._free_dir = free[0]
            g = self._approach(bx + 5.0 * math.cos(free[0]), by + 5.0 * math.sin(free[0]), shoot=True, kick_speed=p.forward_kick_speed)
            self._take_dir = (free[0], p.forward_kick_speed)
            return g
        self._free_dir = None
        g = self._approach(aim[0], aim[1], shoot=True)
        self._take_dir = (math.atan2(aim[1] - by, aim[0] - bx), 0.0)
        return g

    def _pass_target(self, x0: float, y0: float) -> tuple[float, float] | None:
        """A field-playing team-mate near the opponent goal (within `scramble_distance` + 1 m),
        not far behind the ball, that the ball reaches on a clear way and that has a clear
        shot; of those the one nearest to the goal."""
        p = self.params
        best = None
        for m in self._b.teammates:
            if m.number == self.number or m.role == "goalkeeper":
                continue
            d = math.hypot(m.x - x0, m.y - y0)
            gd = math.hypot(_HL - m.x, m.y)
            if d < 1.5 or d > p.pass_max_distance or m.x < x0 - 1.0 or gd > p.scramble_distance + 1.0:
                continue
            if best is not None and gd >= best[0]:
                continue
            if not self._clear_line(x0, y0, m.x, m.y, end_margin=0.6):
                continue
            keeper = self._keeper(m.x, m.y)
            if any(self._clear_line(m.x, m.y, _HL, ay, skip=keeper) for ay in (p.goal_aim, -p.goal_aim)):
                best = (gd, m.x, m.y)
        return (best[1], best[2]) if best is not None else None

    def _coming_to_me(self) -> bool:
        """The ball rolls towards this robot and will pass it within reach."""
        b = self._b
        ball = b.ball
        sp = math.hypot(ball.vx, ball.vy)
        if sp < 0.5:
            return False
        rx, ry = b.x - ball.x, b.y - ball.y
        along = (rx * ball.vx + ry * ball.vy) / sp
        if along <= 0.0 or along > sp * sp / (2.0 * self.params.ball_rolling_decel) + 0.3:
            return False
        return abs(rx * ball.vy - ry * ball.vx) / sp < self.params.receive_width

    def _free_direction(self, x0: float, y0: float, base: float, prefer: float) -> tuple[float, float] | None:
        """A direction to play the ball forward from (x0, y0) past the obstacles: `base` (the way
        to the goal) turned by one of `free_turns`, not backwards, with a clear line for
        `free_length`, and room on the field; of those the one nearest to `prefer`. Returns the
        direction and the kick speed at which the ball would stop on the field, or None."""
        p = self.params
        best = None
        for k in p.free_turns:
            a = base + k
            c, s = math.cos(a), math.sin(a)
            if c < p.free_min_forward:
                continue
            room = (_HL - x0) / c if c > 1e-6 else math.inf
            if s > 1e-6:
                room = min(room, (_HW - y0) / s)
            elif s < -1e-6:
                room = min(room, (-_HW - y0) / s)
            room -= 0.3
            if room < p.free_length:
                continue
            if not self._clear_line(x0, y0, x0 + c * p.free_length, y0 + s * p.free_length):
                continue
            cost = abs(_wrap(a - prefer)) + 0.3 * abs(k)
            if best is None or cost < best[0]:
                best = (cost, a, math.sqrt(2.0 * p.ball_rolling_decel * (room - 0.5)))
        return (best[1], best[2]) if best is not None else None

    def _meet(self, x: float, y: float) -> tuple[float, float, float]:
        """When and where a robot at (x, y) can meet the ball: a rolling ball (slowing down by
        rolling friction) at the first point of its way the robot reaches in time (at `meet_speed`
        on average), else where it stops; kept on the field. Returns (time, x, y)."""
        p = self.params
        ball = self._b.ball
        bx, by = ball.x, ball.y
        sp = math.hypot(ball.vx, ball.vy)
        t = 0.0
        if sp > 0.05:
            ux, uy = ball.vx / sp, ball.vy / sp
            a = p.ball_rolling_decel
            t_stop = sp / a
            k = 1.0 / p.meet_speed
            x0, y0 = ball.x - x, ball.y - y

            def late(t: float) -> float:  # > 0: the robot is not there yet when the ball is
                s_roll = sp * t - 0.5 * a * t * t
                d = math.sqrt((x0 + ux * s_roll) ** 2 + (y0 + uy * s_roll) ** 2) - 0.4
                return (d * k if d > 0.0 else 0.0) + 0.15 - t

            lo = 0.0
            for _ in range(12):
                t = min(lo + 0.25, t_stop)
                if late(t) <= 0.0 or t >= t_stop:
                    break
                lo = t
            if late(t) <= 0.0:  # refine the crossing (no jumps from step to step)
                hi = t
                for _ in range(3):
                    mid = 0.5 * (lo + hi)
                    if late(mid) <= 0.0:
                        hi = mid
                    else:
                        lo = mid
                t = hi
            s_roll = sp * t - 0.5 * a * t * t
            bx, by = ball.x + ux * s_roll, ball.y + uy * s_roll
        t = max(t, max(math.hypot(bx - x, by - y) - 0.4, 0.0) / p.meet_speed + 0.15)
        return t, _clip(bx, -_HL - 0.2, _HL + 0.2), _clip(by, -_HW - 0.2, _HW + 0.2)

    def _ball_ahead(self) -> tuple[float, float]:
        """Where this robot meets the ball (`_meet`)."""
        b = self._b
        if self._meet_cache is None or self._meet_cache[0] is not b:
            self._meet_cache = (b, self._meet(b.x, b.y))
        _, bx, by = self._meet_cache[1]
        return bx, by

    def _first_at_ball(self) -> bool:
        """Whether this robot meets a rolling ball (`_meet`) sooner than the team's attacker, by
        `first_margin`, the attacker is not close to it, and no other field-playing team-mate is
        nearer to where this robot meets it."""
        p = self.params
        b = self._b
        ball = b.ball
        if math.hypot(ball.vx, ball.vy) < p.first_min_speed or (b.x - ball.x) * ball.vx + (b.y - ball.y) * ball.vy <= 0.0:
            return False  # (not rolling, or rolling away from this robot)
        if self._meet_cache is None or self._meet_cache[0] is not b:
            self._meet_cache = (b, self._meet(b.x, b.y))
        t_mine, mx, my = self._meet_cache[1]
        d_mine = math.hypot(mx - b.x, my - b.y)
        for m in b.teammates:
            if m.number == self.number or m.role == "goalkeeper":
                continue
            if m.role == "attacker":
                if math.hypot(m.x - ball.x, m.y - ball.y) < p.first_attacker_distance:
                    return False
                if self._meet(m.x, m.y)[0] < t_mine + p.first_margin:
                    return False
            elif math.hypot(mx - m.x, my - m.y) < d_mine:
                return False
        return True

    def _approach(self, tx: float, ty: float, shoot: bool = False, kick_speed: float = 0.0) -> Goal:
        """Get the ball so that it leaves towards (tx, ty): on a curve around the ball to behind
        it (fast while far), then along the line through the ball, facing that way; slows down
        only close to the ball. `shoot`: a flat kick on contact when the heading sends the ball
        into the goal (`_shot_ok`); `kick_speed` > 0: a flat kick of that speed on contact when
        the heading is within `kick_tolerance` of the way to (tx, ty). When it has not got behind
        the ball for `orbit_time`, or an obstacle stands behind the ball, it takes the ball the
        way it comes if that sends the ball forward enough (within `push_angle`)."""
        p = self.params
        b = self._b
        md = ROBOT.mouth_distance
        bx, by = self._ball_ahead()
        gx, gy = tx - bx, ty - by
        gn = math.hypot(gx, gy) or 1.0
        gx, gy = gx / gn, gy / gn
        rx, ry = b.x - bx, b.y - by
        dist = math.hypot(rx, ry)
        self._dribbler = dist < 1.5
        # the robot's position relative to the ball: `along` behind it, `across` to the side
        along = -(rx * gx + ry * gy)
        across = rx * gy - ry * gx
        now = b.time
        R = p.behind_distance
        # cannot get behind the ball: an obstacle in the place behind it, or too long near it
        blocked = any(
            (ox - (bx - gx * R)) ** 2 + (oy - (by - gy * R)) ** 2 < (r + ROBOT.radius * 0.8) ** 2 for ox, oy, r in self._obstacles()
        )
        if dist < 1.5 and not self._taking:
            if self._orbit_since is None:
                self._orbit_since = now
        elif dist >= 1.5:
            self._orbit_since = None
        stuck = self._orbit_since is not None and now - self._orbit_since > p.orbit_time
        direct = dist < p.push_distance and math.hypot(_HL - bx, by) > p.precise_distance
        if shoot and dist < p.push_distance and dist > 1e-6 and -rx > 0.05:
            # close to the goal: the way the robot comes sends the ball into the goal anyway
            yc = by + (-ry) / (-rx) * (_HL - bx)
            direct = direct or (abs(yc) < FIELD.goal_width / 2.0 - BALL.radius - 0.1 and math.hypot(_HL - bx, by) < p.scramble_distance)
        if self._taking and self._commit_g is not None and dist < p.commit_distance:
            # taking it, close: keep the way it takes it in (no flipping between choices)
            gx, gy = self._commit_g
            along = -(rx * gx + ry * gy)
            across = rx * gy - ry * gx
        elif (blocked or stuck or direct) and dist > 1e-6:
            # take the ball the way the robot comes, if that sends it forward enough
            ux, uy = -rx / dist, -ry / dist
            if ux * gx + uy * gy > math.cos(p.push_angle):
                gx, gy = ux, uy
                along, across = dist, 0.0
        # in the lane behind the ball (narrower close to it, wider while taking it)
        if self._taking:  # hysteresis: taking, it steers back onto the line
            lane = p.take_lane_keep + max(along - md, 0.0) * math.tan(p.take_keep_angle)
        else:
            lane = p.take_lane + (along - md) * math.tan(p.take_angle)
        heading_g = math.atan2(gy, gx)
        if along > md * (0.5 if self._taking else 0.8) and abs(across) < lane:
            self._taking = True
            self._commit_g = (gx, gy)
            self._orbit_since = None
            self._avoid_ball = False
            # a point on the line through the ball, `take_lookahead` ahead of the robot: the
            # lateral error shrinks on the way, and the robot meets the ball facing along the line
            # (less the robot's sideways motion, which would carry it off the line)
            s = along - p.take_lookahead
            v_side = -gy * b.vx + gx * b.vy
            T = (bx - gx * s + gy * v_side * p.side_damping, by - gy * s - gx * v_side * p.side_damping)
            contact = p.approach_speed
            c, sn = math.cos(b.phi), math.sin(b.phi)
            fx, fy = c * (-rx) + sn * (-ry), -sn * (-rx) + c * (-ry)  # the ball in the robot frame
            near = fx < md + p.contact_reach and abs(fy) < 0.15
            name = "take_ball"
            if shoot and self._shot_ok(self._strategy("kick_speed"), self._shot_reach(), from_ball=(bx, by)):
                contact = p.contact_speed
                if near:
                    self._kick = ("flat", self._strategy("kick_speed"))
                    name = "shoot"
            elif kick_speed > 0.0:
                contact = p.contact_speed
                if near and abs(_wrap(heading_g - b.phi)) < p.kick_tolerance:
                    self._kick = ("flat", self._dosed(b.phi, kick_speed))
                    name = "kick_forward"
            # relative to the ball: a ball rolling away is caught up with
            away = max(b.ball.vx * gx + b.ball.vy * gy, 0.0)
            self._speed_limit = min(p.max_speed, math.sqrt(contact**2 + 2.0 * p.take_accel * max(along - md, 0.0)) + away)
            self._cruise = True  # the limit brakes towards the ball
            if along < md + 0.4:  # about to have it in the mouth: do not fling it away turning
                self._omega_limit = p.dribble_omega
            return (T[0], T[1], heading_g, name)
        self._taking = False
        self._commit_g = None
        self._avoid_ball = True
        # around the ball: to the tangent point of a circle about it (radius growing with the
        # distance, so that the robot curves in), at least `circle_step` of the way round
        Rt = _clip(0.5 * dist, R, 1.2)
        delta = math.atan2(across, along)  # 0: behind the ball, +-pi: in front of it
        tangent = math.acos(Rt / dist) if dist > Rt else 0.0
        step = max(tangent, p.circle_step)
        rest = max(abs(delta) - step, 0.0)
        a = math.atan2(-gy, -gx) + (rest if delta >= 0.0 else -rest)
        # the target: on the circle, and once the robot is nearly behind, a bit inside it
        r_t = Rt if rest > 0.0 else max(R, Rt * 0.8)
        T = (bx + r_t * math.cos(a), by + r_t * math.sin(a))
        if rest == 0.0:  # arriving behind the ball: without sideways motion
            v_side = -gy * b.vx + gx * b.vy
            T = (T[0] + gy * v_side * p.side_damping, T[1] - gx * v_side * p.side_damping)
        self._speed_limit = p.max_speed if dist > 1.3 else min(p.max_speed, p.circle_speed + math.hypot(b.ball.vx, b.ball.vy))
        if dist < 1.3:  # arriving behind the ball without overshooting the line
            self._speed_limit = min(self._speed_limit, math.sqrt(2.0 * p.circle_brake * abs(delta) * Rt) + 0.2)
        self._cruise = rest > 0.0  # on the way round: the target runs ahead
        if not self._cruise:  # the place behind the ball moves with it
            self._ff = (p.follow_gain * b.ball.vx, p.follow_gain * b.ball.vy)
        # facing the ball on the way; close to it, already the way the ball is to go
        heading = self._face(bx, by) if dist > p.turn_distance else heading_g
        return (T[0], T[1], heading, "go_behind_ball")

    def _pressed(self) -> bool:
        """An opponent within `pressure_distance` of the robot (computed once a decision)."""
        if self._pressed_cache is None:
            p = self.params
            b = self._b
            self._pressed_cache = any(
                (ox - b.x) ** 2 + (oy - b.y) ** 2 < (p.pressure_distance + r) ** 2 for ox, oy, r in self._opponents()
            )
        return self._pressed_cache

    def _shot_reach(self) -> float:
        return self.params.pressure_shoot_distance if self._pressed() else self.params.shoot_distance

    def _keeper(self, bx: float, by: float) -> tuple[float, float]:
        """The opponent keeper: where it is seen, else where keepers stand, on the line from the
        ball to the goal centre `keeper_radius` out (farther than the camera reaches)."""
        for ox, oy, _ in self._opponents():
            if ox > _HL - 1.5 and abs(oy) < FIELD.goal_width / 2.0 + 0.8:
                return (ox, oy)
        dx, dy = bx - _HL, by
        d = math.hypot(dx, dy) or 1.0
        r = self.params.keeper_radius
        return (_HL + dx / d * r, dy / d * r)

    def _beats_keeper(self, x0: float, y0: float, ux: float, uy: float, speed: float, keeper: tuple[float, float]) -> float:
        """Seconds by which a ball kicked from (x0, y0) along (ux, uy) at `speed` passes the
        keeper before the keeper can get into its way (it needs `keeper_reaction` to see the
        kick and then accelerates with `keeper_accel`); negative: the keeper gets there; -inf:
        the ball goes straight at it."""
        p = self.params
        rx, ry = keeper[0] - x0, keeper[1] - y0
        along = rx * ux + ry * uy
        if along <= 0.0:
            return math.inf
        need = abs(ry * ux - rx * uy) - (ROBOT.radius + BALL.radius)
        if need <= 0.0:
            return -math.inf  # straight at it
        return p.keeper_reaction + math.sqrt(2.0 * need / p.keeper_accel) - along / speed

    def _shot_ok(self, speed: float, reach: float, from_ball: tuple[float, float] | None = None) -> bool:
        """Whether a flat kick of `speed` now (the robot's heading and motion) scores: the ball
        crosses the goal line inside the posts with `shot_margin`, from within `reach`, passes
        the keeper before it can get into the way (`_beats_keeper`; a pressed robot takes a
        chance of `pressure_time_margin`) and the line is clear of others. Closer than
        `scramble_distance` it shoots whatever
        the opponents do (a deflection may go in as well), but not straight at the keeper nor
        through a team-mate. The ball is where the mouth is, or at `from_ball`."""
        p = self.params
        b = self._b
        c, s = math.cos(b.phi), math.sin(b.phi)
        if from_ball is None:
            mx, my = b.x + ROBOT.mouth_distance * c, b.y + ROBOT.mouth_distance * s
        else:
            mx, my = from_ball
        vx, vy = speed * c + b.vx, speed * s + b.vy
        dx = _HL - mx
        if vx < 1.0 or dx < 0.2:
            return False
        yc = my + vy / vx * dx
        if abs(yc) > FIELD.goal_width / 2.0 - BALL.radius - p.shot_margin:
            return False
        d = math.hypot(dx, yc - my)
        if d > reach:
            return False
        sp = math.hypot(vx, vy)
        keeper = self._keeper(mx, my)
        margin = self._beats_keeper(mx, my, vx / sp, vy / sp, sp, keeper)
        if d < p.scramble_distance:
            return margin > -math.inf and self._clear_of_mates(mx, my, _HL, yc)
        if margin < (p.shot_time_margin - p.pressure_time_margin if self._pressed() else p.shot_time_margin):
            return False
        return self._clear_line(mx, my, _HL, yc, skip=keeper)

    def _clear_of_mates(self, x0: float, y0: float, x1: float, y1: float) -> bool:
        """No team-mate within reach of the ball's path from (x0, y0) to (x1, y1)."""
        dx, dy = x1 - x0, y1 - y0
        ln2 = dx * dx + dy * dy
        if ln2 < 1e-9:
            return True
        lim = (ROBOT.radius + BALL.radius + 0.05) ** 2
        for m in self._b.teammates:
            if m.number == self.number:
                continue
            u = ((m.x - x0) * dx + (m.y - y0) * dy) / ln2
            if 0.0 < u <= 1.0 and (x0 + u * dx - m.x) ** 2 + (y0 + u * dy - m.y) ** 2 < lim:
                return False
        return True

    def _goal_aim(self, x0: float | None = None, y0: float | None = None) -> tuple[float, float]:
        """Where to shoot from (x0, y0) (default: the ball): of the points `goal_aims` on the
        goal line, the one a shot passes the keeper (`_keeper`) by the widest margin; the
        previous choice is kept unless another is clearly better."""
        p = self.params
        if x0 is None or y0 is None:
            x0, y0 = self._b.ball.x, self._b.ball.y
        keeper = self._keeper(x0, y0)
        speed = self._strategy("kick_speed")
        best, best_y, prev = -math.inf, 0.0, -math.inf
        for ay in p.goal_aims:
            dx, dy = _HL - x0, ay - y0
            d = math.hypot(dx, dy) or 1.0
            m = self._beats_keeper(x0, y0, dx / d, dy / d, speed, keeper)
            if m > best:
                best, best_y = m, ay
            if self._aim_y is not None and abs(ay - self._aim_y) < 1e-9:
                prev = m
        if self._aim_y is not None and prev > best - 0.05:
            best_y = self._aim_y
        self._aim_y = best_y
        return (_HL, best_y)

    def _clear_line(
        self, x0: float, y0: float, x1: float, y1: float, end_margin: float = 0.0, skip: tuple[float, float] | None = None
    ) -> bool:
        """No obstacle within reach of the ball's path from (x0, y0) to (x1, y1) (obstacles within
        `end_margin` of the end, such as the receiver of a pass, and one at `skip` do not count)."""
        dx, dy = x1 - x0, y1 - y0
        ln2 = dx * dx + dy * dy
        if ln2 < 1e-9:
            return True
        for ox, oy, r in self._obstacles():
            u = ((ox - x0) * dx + (oy - y0) * dy) / ln2
            if u <= 0.0 or u > 1.0:
                continue
            if end_margin > 0.0 and (ox - x1) ** 2 + (oy - y1) ** 2 < end_margin * end_margin:
                continue
            if skip is not None and (ox - skip[0]) ** 2 + (oy - skip[1]) ** 2 < 0.09:
                continue
            if (x0 + u * dx - ox) ** 2 + (y0 + u * dy - oy) ** 2 < (r + BALL.radius + 0.05) ** 2:
                return False
        return True

    def _with_ball_to_goal(self) -> Goal:
        """With the ball in the mouth: shoot when the heading sends it into the goal (see
        `_shot_ok`), else dribble towards the goal, turning gently (the fingers hold the ball
        with little force). Pressed by an opponent, or held for `hold_time` without a shot: turn
        with the ball to a free direction forward (`_free_direction`) and kick it there."""
        p = self.params
        b = self._b
        self._dribbler = True
        self._dribbling = True
        self._speed_limit = p.dribble_speed
        self._omega_limit = p.dribble_omega
        self._avoid_ball = False
        self._taking = False
        if self._held_since is None:
            self._held_since = b.time
        ks = self._strategy("kick_speed")
        if self._shot_ok(ks, self._shot_reach()) and abs(b.omega) < 1.0 and self._can_kick():
            self._kick = ("flat", ks)
            return (b.x + math.cos(b.phi), b.y + math.sin(b.phi), b.phi, "shoot")
        # the ball sits in front of the robot: lines start there
        mx = b.x + ROBOT.mouth_distance * math.cos(b.phi)
        my = b.y + ROBOT.mouth_distance * math.sin(b.phi)
        aim = self._goal_aim(mx, my)
        heading = math.atan2(aim[1] - b.y, aim[0] - b.x)
        if self._pressed() or (b.time - self._held_since > p.hold_time and self._blocked_ahead()):
            free = self._free_direction(mx, my, heading, b.phi)
            if free is not None:
                if abs(_wrap(free[0] - b.phi)) < p.kick_tolerance and abs(b.omega) < 1.0 and self._can_kick():
                    self._kick = ("flat", self._dosed(b.phi, p.forward_kick_speed))
                    return (b.x + math.cos(b.phi), b.y + math.sin(b.phi), b.phi, "kick_forward")
                self._speed_limit = 0.0  # turn on the spot
                return (b.x, b.y, free[0], "turn_with_ball")
        # dribble (forward only, slower the more the robot must still turn: see _go_to) towards
        # a place to shoot from in front of the goal (then the goal), facing the way
        px, py = (_HL - p.dribble_to, 0.3 * b.y) if b.x < _HL - p.dribble_to - 0.5 else aim
        d = math.hypot(px - b.x, py - b.y) or 1.0
        heading = math.atan2(py - b.y, px - b.x)
        return (b.x + (px - b.x) / d * 1.5, b.y + (py - b.y) / d * 1.5, heading, "dribble_to_goal")

    def _blocked_ahead(self) -> bool:
        """An obstacle within `blocked_distance` in front of the robot (dribbling into it)."""
        p = self.params
        b = self._b
        c, s = math.cos(b.phi), math.sin(b.phi)
        for ox, oy, r in self._obstacles():
            fx, fy = c * (ox - b.x) + s * (oy - b.y), -s * (ox - b.x) + c * (oy - b.y)
            if 0.0 < fx < p.blocked_distance + r and abs(fy) < r + ROBOT.radius + 0.1:
                return True
        return False

    def _can_kick(self) -> bool:
        return self._b.time - self._last_kick >= self.params.kick_cooldown

    def _supporter(self) -> Goal:
        """Offer itself ahead of the ball, across from it; once the ball is in the opponent
        half, wait for rebounds in front of the opponent goal on the far side (out of the lines
        of shots from the ball). Keeps `support_distance` from the ball (the attacker plays it)."""
        p = self.params
        b = self._b
        ball = b.ball
        side = -1.0 if ball.y > 0.0 else 1.0
        if abs(ball.y) < 0.5:
            side = 1.0 if self.number % 2 else -1.0
        if ball.x > p.near_goal_x:
            # a scramble near the goal: close by on the goal side of the ball, off the line of a
            # shot, for what squirts out
            gx_, gy_ = _HL - ball.x, -ball.y
            gn = math.hypot(gx_, gy_) or 1.0
            a = math.atan2(gy_, gx_) + side * p.scramble_angle
            tx = min(ball.x + p.scramble_distance_support * math.cos(a), _HL - 1.2)
            ty = ball.y + p.scramble_distance_support * math.sin(a)
        elif ball.x > p.rebound_from_x:
            tx, ty = p.rebound_x, side * p.rebound_y
        else:
            tx = _clip(ball.x + p.support_ahead, -_HL + 3.0, p.rebound_x)
            ty = _clip(ball.y + side * p.support_side, -_HW + 0.8, _HW - 0.8)
        tx, ty = self._outside(tx, ty, (ball.x, ball.y, p.support_distance))
        self._avoid_ball = True
        return (tx, ty, self._face(ball.x, ball.y), "support")

    def _nearest_to_ball(self, bx: float, by: float) -> bool:
        """Whether no field-playing team-mate is nearer to (bx, by) than this robot."""
        mine = math.hypot(self._b.x - bx, self._b.y - by)
        for m in self._b.teammates:
            if m.number != self.number and m.role != "goalkeeper" and math.hypot(m.x - bx, m.y - by) < mine:
                return False
        return True

    def _defender(self, role: str) -> Goal:
        """Block the line ball -> own goal, offset to the own side; clear a ball near the own
        penalty area when it is nearest to it (not crowding the ball with the attacker): forward,
        past the opponents, dosed to stay on the field."""
        p = self.params
        b = self._b
        ball = b.ball
        side = {"defender_left": 1.0, "defender_right": -1.0}.get(role, 0.0)
        in_zone = ball.x < -_HL + p.clear_depth and abs(ball.y) < p.clear_half_width
        in_goal_area = ball.x < -_HL + FIELD.goal_area_depth + 0.2 and abs(ball.y) < FIELD.goal_area_width / 2.0 + 0.2
        dist = math.hypot(ball.x - b.x, ball.y - b.y)
        if in_zone and not in_goal_area and (self._nearest_to_ball(ball.x, ball.y) or dist < 0.8):
            if b.ball_possession:
                self._dribbler = True
                if math.cos(b.phi) > 0.25 and self._can_kick():
                    self._kick = ("flat", self._dosed(b.phi, p.clear_kick_speed))
                    return (b.x + math.cos(b.phi), b.y + math.sin(b.phi), b.phi, "clear_ball")
                self._dribbling = True
                self._omega_limit = p.dribble_omega
                self._speed_limit = 0.5
                return (b.x + 0.5, b.y, 0.0, "clear_ball")
            bx, by = self._ball_ahead()
            prefer = self._free_dir if self._free_dir is not None else math.atan2(by - b.y, bx - b.x)
            free = self._free_direction(bx, by, 0.0, prefer)
            if free is None:  # up the field, to the side where it is
                a = math.atan2(math.copysign(_HW - 1.5, by if abs(by) > 0.3 else (side or 1.0)) - by, -bx)
                free = (a, p.clear_kick_speed)
            self._free_dir = free[0]
            g = self._approach(bx + 5.0 * math.cos(free[0]), by + 5.0 * math.sin(free[0]), kick_speed=p.clear_kick_speed)
            return (g[0], g[1], g[2], "clear_ball")
        self._free_dir = None
        # one defender blocks the line ball -> goal (the one on the ball's side), the other
        # marks the most dangerous other opponent in the own half (goal side of it)
        if side != 0.0:
            if ball.y * self._ball_side < -p.side_switch:
                self._ball_side = -self._ball_side
            if side != self._ball_side:
                mark = self._mark_position(ball.x, ball.y)
                if mark is not None:
                    self._avoid_ball = True
                    return (mark[0], mark[1], self._face(ball.x, ball.y), "mark")
        tx, ty = self._block_position(role, ball.x, ball.y)
        if not self._nearest_to_ball(ball.x, ball.y):
            tx, ty = self._outside(tx, ty, (ball.x, ball.y, p.support_distance * 0.6))
        self._avoid_ball = True
        return (tx, ty, self._face(ball.x, ball.y), "block")

    def _mark_position(self, bx: float, by: float) -> tuple[float, float] | None:
        """Goal side of the opponent nearest to the own goal in the own half, other than the one
        at the ball; None if there is none."""
        p = self.params
        gx, gy = _OWN_GOAL
        best = None
        for ox, oy, r in self._opponents():
            if ox > 0.0 or (ox - bx) ** 2 + (oy - by) ** 2 < p.mark_skip**2:
                continue
            d = math.hypot(ox - gx, oy - gy)
            if best is None or d < best[0]:
                best = (d, ox, oy)
        if best is None:
            return None
        d, ox, oy = best
        return (ox + (gx - ox) / d * p.mark_distance, oy + (gy - oy) / d * p.mark_distance)

    def _dosed(self, heading: float, speed: float) -> float:
        """A kick speed along `heading` from the mouth that the ball stops on the field (rolling
        friction), at most `speed`; the robot's own motion, which the ball keeps, counted."""
        p = self.params
        b = self._b
        c, s = math.cos(heading), math.sin(heading)
        x0, y0 = b.x + ROBOT.mouth_distance * c, b.y + ROBOT.mouth_distance * s
        room = (_HL - x0) / c if c > 1e-6 else ((-_HL - x0) / c if c < -1e-6 else math.inf)
        if s > 1e-6:
            room = min(room, (_HW - y0) / s)
        elif s < -1e-6:
            room = min(room, (-_HW - y0) / s)
        v = min(speed, math.sqrt(2.0 * p.ball_rolling_decel * max(room - 0.8, 0.0)))
        return max(v - (b.vx * c + b.vy * s), 0.3)

    def _goalkeeper(self, may_clear: bool = True) -> Goal:
        p = self.params
        b = self._b
        gx, gy = _OWN_GOAL
        self._avoid_ball = False
        if not self._ball_known():
            # turn left and right so that the ball does not stay hidden in a dead angle (5.3)
            scan = p.keeper_scan_amplitude * math.sin(2.0 * math.pi * b.time / p.keeper_scan_period)
            return (gx + p.keeper_radius, gy, scan, "scan")
        ball = b.ball
        face = self._face(ball.x, ball.y)
        dist_ball = math.hypot(ball.x - b.x, ball.y - b.y)
        speed = math.hypot(ball.vx, ball.vy)
        # a slow ball close to the keeper in front of the goal: clear it
        # (only a ball on the field side of the keeper: never push it towards the own goal)
        if (
            may_clear
            and dist_ball < p.keeper_clear_distance
            and speed < 1.0
            and gx + 0.2 < ball.x < -_HL + FIELD.penalty_area_depth
            and ball.x > b.x + 0.1
        ):
            if b.ball_possession and self._can_kick() and math.cos(b.phi) > 0.3:
                self._kick = ("flat", p.clear_kick_speed)
                return (b.x, b.y, b.phi, "clear_ball")
            self._dribbler = True
            return (ball.x, ball.y, face, "clear_ball")
        # where a ball rolling towards the goal crosses the keeper's line
        tx, ty = ball.x, ball.y
        if ball.vx < -0.3:
            line_x = gx + p.keeper_radius
            tt = (line_x - ball.x) / ball.vx
            if 0.0 <= tt <= 3.0:
                yy = ball.y + ball.vy * tt
                if abs(yy) < FIELD.goal_width / 2.0 + 0.5:
                    return (line_x, _clip(yy, -FIELD.goal_width / 2.0, FIELD.goal_width / 2.0), face, "intercept")
        a = _clip(math.atan2(ty - gy, max(tx - gx, 1e-3)), -p.keeper_max_angle, p.keeper_max_angle)
        return (gx + p.keeper_radius * math.cos(a), gy + p.keeper_radius * math.sin(a), face, "keep_goal")

    # --- set pieces -----------------------------------------------------------------------------
    def _taker(self, ref) -> bool:
        """Whether this robot takes the own set piece: the attacker, or if the team has none, the
        field player nearest to the ball. Without news of the team-mates the coach's roles are
        assumed to include an attacker (so that not every robot runs for the ball)."""
        role = self._role
        if role == "attacker":
            return True
        if role == "goalkeeper":
            return False
        mates = [m for m in self._b.teammates if m.number != self.number]
        if not mates or any(m.role == "attacker" for m in mates):
            return False
        bx, by = self._set_piece_ball(ref)
        mine = math.hypot(self._b.x - bx, self._b.y - by)
        for m in mates:
            if m.role == "goalkeeper":
                continue
            d = math.hypot(m.x - bx, m.y - by)
            if d < mine or (d == mine and m.number < self.number):
                return False
        return True

    def _set_piece_ball(self, ref) -> tuple[float, float]:
        b = self._b
        if ref.set_piece == "kickoff":
            return (0.0, 0.0)
        if self._ball_known():
            return (b.ball.x, b.ball.y)
        if ref.ball_at_set_piece is not None:
            return ref.ball_at_set_piece
        return (b.ball.x, b.ball.y)

    def _keep_off(self, ref) -> tuple[float, float, float] | None:
        """The circle around the ball this robot must stay out of, or None."""
        sp = ref.set_piece
        bx, by = self._set_piece_ball(ref)
        m = self.params.distance_margin
        if sp == "dropball":
            return (bx, by, self.params.dropball_distance + m)
        if ref.own_set_piece:
            return None
        if sp == "kickoff":
            return (0.0, 0.0, FIELD.centre_circle_radius + m)
        if sp == "penalty":
            return (bx, by, max(self._strategy("set_piece_distance"), self.params.penalty_distance) + m)
        return (bx, by, self._strategy("set_piece_distance") + m)

    def _position_for_set_piece(self, ref) -> Goal:
        """Legal positions while a set piece is prepared (and, for the non-takers, taken)."""
        p = self.params
        b = self._b
        role = self._role
        sp = ref.set_piece
        bx, by = self._set_piece_ball(ref)
        own = ref.own_set_piece
        self._avoid_ball = True
        if own and self._taker(ref):
            # behind the ball, facing the opponent goal
            self._goal_area_ok = True  # a goal kick is taken from inside the goal area
            gx, gy = _HL - bx, -by
            gn = math.hypot(gx, gy) or 1.0
            d = p.taker_distance
            return (bx - gx / gn * d, by - gy / gn * d, math.atan2(gy, gx), "set_piece_position")
        if role == "goalkeeper":
            if sp == "penalty" and not own:
                return (-_HL + 0.25, 0.0, self._face(bx, by), "penalty_keeper")
            g = self._goalkeeper(may_clear=False)
            tx, ty = g[0], g[1]
            name = "keep_goal"
        elif sp == "kickoff":
            home = {
                "attacker": (-0.6, 2.5) if own else (-(FIELD.centre_circle_radius + p.distance_margin + 0.2), 0.0),
                "supporter": (-0.8, -2.8) if own else (-1.2, 3.0),
                "defender_left": (-4.0, 2.0),
                "defender_right": (-4.0, -2.0),
                "defender": (-4.5, 0.0),
            }
            tx, ty = home.get(role, home["defender"])
            if role == "supporter" and self.number % 2 == 0:
                ty = -ty
            name = "kickoff_position"
        else:
            if role == "supporter" or (role == "attacker" and own):
                tx, ty = self._supporter()[:2]
            elif role == "attacker":  # opponent's set piece: stand in the way to the own goal
                gx, gy = _OWN_GOAL[0] - bx, _OWN_GOAL[1] - by
                gn = math.hypot(gx, gy) or 1.0
                keep = self._keep_off(ref)
                r = keep[2] if keep is not None else 1.0
                tx, ty = bx + gx / gn * r, by + gy / gn * r
            else:
                tx, ty = self._block_position(role, bx, by)
            name = "support_set_piece" if own else "keep_distance"
            if own and math.hypot(tx - bx, ty - by) < 1.5:  # out of the taker's way
                dx, dy = tx - bx, ty - by
                dn = math.hypot(dx, dy) or 1.0
                tx, ty = bx + dx / dn * 1.5, by + dy / dn * 1.5
        keep = self._keep_off(ref)
        if keep is not None:
            tx, ty = self._outside(tx, ty, keep)
        if sp == "kickoff":
            tx = min(tx, -0.5)  # everyone in the own half
        return (tx, ty, self._face(bx, by), name)

    def _block_position(self, role: str, bx: float, by: float) -> tuple[float, float]:
        """On the line ball -> own goal centre, a fraction of the way out, offset to the side;
        with the ball well over on the other side, the side's defender covers its side of the
        goal deeper (zonal: the two do not stand side by side as a wall)."""
        p = self.params
        side = {"defender_left": 1.0, "defender_right": -1.0}.get(role, 0.0)
        gx, gy = _OWN_GOAL
        if side != 0.0 and by * side < -p.cover_switch:
            return (gx + p.cover_x, side * p.cover_y)
        dx, dy = bx - gx, by - gy
        d = math.hypot(dx, dy) or 1.0
        ux, uy = dx / d, dy / d
        s = _clip(p.defender_fraction * d, p.defender_min, p.defender_max)
        s = min(s, max(d - 0.8, p.defender_min))  # never beyond the ball
        return (gx + ux * s - uy * side * p.defender_offset, gy + uy * s + ux * side * p.defender_offset)

    @staticmethod
    def _outside(tx: float, ty: float, keep: tuple[float, float, float]) -> tuple[float, float]:
        """A target inside the keep-off circle moves to the nearest point of the circle that is
        on the field (the circle may reach beyond the lines near a corner or touch line)."""
        cx, cy, r = keep
        dx, dy = tx - cx, ty - cy
        d = math.hypot(dx, dy)
        if d >= r:
            return tx, ty
        a0 = math.atan2(dy, dx) if d > 1e-6 else math.atan2(_OWN_GOAL[1] - cy, _OWN_GOAL[0] - cx)
        for k in range(13):  # 0, +15, -15, +30, ... degrees away from the direct way out
            a = a0 + math.radians(15.0) * ((k + 1) // 2) * (1 if k % 2 else -1)
            nx, ny = cx + r * math.cos(a), cy + r * math.sin(a)
            if FIELD.in_field(nx, ny, 0.2):
                return nx, ny
        return cx + r * math.cos(a0), cy + r * math.sin(a0)

    def _set_piece_target(self, ref, bx: float, by: float) -> tuple[float, float]:
        """Where the own taker plays the ball, the first with a free way: the goal when close (a
        penalty always), a team-mate ahead, open space forward; else straight at the goal."""
        aim = self._goal_aim()
        if ref.set_piece == "penalty":
            return aim
        p = self.params
        if math.hypot(_HL - bx, by) < p.set_piece_shot_distance and self._clear_line(bx, by, aim[0], aim[1]):
            return aim
        mates = []
        for m in self._b.teammates:
            if m.number == self.number or m.role == "goalkeeper":
                continue
            d = math.hypot(m.x - bx, m.y - by)
            if 1.5 <= d <= p.pass_max_distance:  # a short pass, ahead preferred
                mates.append((m.x - bx - 0.5 * d, m.x, m.y))
        for _, mx, my in sorted(mates, reverse=True):
            if self._clear_line(bx, by, mx, my, end_margin=0.6):
                return (mx, my)
        forward = math.atan2(-by, _HL - bx)
        for k in (0.0, 0.5, -0.5, 1.0, -1.0, 1.5, -1.5):
            a = forward + k
            tx = _clip(bx + 4.0 * math.cos(a), -_HL + 0.5, _HL - 0.5)
            ty = _clip(by + 4.0 * math.sin(a), -_HW + 0.5, _HW - 0.5)
            if math.hypot(tx - bx, ty - by) > 2.0 and self._clear_line(bx, by, tx, ty):
                return (tx, ty)
        return _OPP_GOAL

    def _pre_set_piece(self, ref) -> Goal:
        return self._position_for_set_piece(ref)

    def _set_piece(self, ref) -> Goal:
        """After START: the own taker plays the ball, everyone else holds the position."""
        p = self.params
        b = self._b
        if ref.own_set_piece and self._taker(ref):
            self._goal_area_ok = True
            if self._played_set_piece is not None and self._played_set_piece == ref.set_piece_start_time:
                # played: touching the ball again before someone else did would be a foul
                return (b.x, b.y, b.phi, "played_set_piece")
            bx, by = self._set_piece_ball(ref)
            tx, ty = self._set_piece_target(ref, bx, by)
            if b.ball_possession:
                heading = math.atan2(ty - b.y, tx - b.x)
                self._dribbler = True
                self._dribbling = True
                self._omega_limit = p.dribble_omega
                self._speed_limit = 0.0  # turn on the spot
                err = abs(_wrap(heading - b.phi))
                if err < math.radians(8.0) and self._can_kick():
                    d = math.hypot(tx - b.x, ty - b.y)
                    if tx >= _HL:  # a shot
                        speed = self._strategy("kick_speed")
                    else:  # a pass to a team-mate arrives with ~1.5 m/s, a kick into space stops soon after
                        to_mate = any(math.hypot(m.x - tx, m.y - ty) < 0.3 for m in b.teammates)
                        arrive = 1.5 if to_mate else 0.5
                        speed = _clip(math.sqrt(arrive**2 + 2.0 * p.ball_rolling_decel * d), p.pass_speed_min, p.pass_speed_max)
                    self._kick = ("flat", speed)
                    self._played_set_piece = ref.set_piece_start_time
                    return (b.x, b.y, heading, "take_set_piece")
                return (b.x, b.y, heading, "take_set_piece")
            if not self._ball_known():
                return (bx - p.taker_distance, by, 0.0, "take_set_piece")
            g = self._approach(tx, ty)
            return (g[0], g[1], g[2], "take_set_piece")
        return self._position_for_set_piece(ref)

    # --- motion -----------------------------------------------------------------------------------
    def _go_to(self, goal: Goal) -> DriveCommand:
        """The motion skill: drive to the goal's target and turn to its heading; team-frame
        target -> limited robot-frame command (with the goal's kick and dribbler)."""
        p = self.params
        b = self._b
        tx, ty, heading, _ = goal
        # keep targets inside the field, field players out of the own goal area
        m = p.field_margin
        tx = _clip(tx, -_HL - m, _HL + m)
        ty = _clip(ty, -_HW - m, _HW + m)
        if not self._goal_area_ok:
            gax = -_HL + FIELD.goal_area_depth + ROBOT.radius + 0.1
            gay = FIELD.goal_area_width / 2.0 + ROBOT.radius + 0.1
            if tx < gax and abs(ty) < gay:
                if gax - tx < gay - abs(ty):
                    tx = gax
                else:
                    ty = math.copysign(gay, ty if ty != 0.0 else 1.0)
        ex, ey = tx - b.x, ty - b.y
        dist = math.hypot(ex, ey)
        if self._cruise:
            speed = self._speed_limit
        else:
            speed = min(self._speed_limit, p.k_pos * dist, math.sqrt(2.0 * p.brake_accel * dist))
        if dist > 1e-6:
            dx, dy = ex / dist, ey / dist
        else:
            dx = dy = 0.0
        # obstacle avoidance: tangent detour around the nearest obstacle in the way
        obstacles = list(self._obstacles())
        if self._avoid_ball and self._ball_known():
            # pass the ball with the body `ball_clearance` off it
            obstacles.append((b.ball.x, b.ball.y, BALL.radius + p.ball_clearance - p.clearance))
        ref = self._ctx.referee
        if ref is not None and ref.phase in ("pre_set_piece", "set_piece"):
            keep = self._keep_off(ref)
            if keep is not None and not (ref.own_set_piece and self._taker(ref)):
                obstacles.append((keep[0], keep[1], keep[2] - ROBOT.radius - p.clearance))
        if speed > 0.0 and obstacles:
            dx, dy = self._avoid(dx, dy, dist, obstacles)
        c, s = math.cos(b.phi), math.sin(b.phi)
        if self._dribbling:
            # only forward, and the slower the more the way deviates from the heading
            k = max(0.0, dx * c + dy * s)
            vx, vy = c * speed * k * k, s * speed * k * k
            accel, alpha = p.dribble_accel, p.dribble_alpha
        else:
            vx, vy = dx * speed + self._ff[0], dy * speed + self._ff[1]
            v = math.hypot(vx, vy)
            if v > p.max_speed:
                vx, vy = vx * p.max_speed / v, vy * p.max_speed / v
            accel, alpha = p.max_accel, p.max_alpha
        # heading
        if heading is None:
            om = p.search_omega
        else:
            om = _clip(p.k_phi * _wrap(heading - b.phi), -self._omega_limit, self._omega_limit)
        # acceleration limits, on the team-frame command
        pvx, pvy, pom = self._v
        dvx, dvy = vx - pvx, vy - pvy
        dv = math.hypot(dvx, dvy)
        amax = accel * self._dt
        if dv > amax:
            vx, vy = pvx + dvx * amax / dv, pvy + dvy * amax / dv
        if abs(om) < abs(pom) and om * pom >= 0.0:
            alpha = p.max_alpha  # slowing a turn down is always allowed (it keeps the ball)
        om = _clip(om, pom - alpha * self._dt, pom + alpha * self._dt)
        self._v = (vx, vy, om)
        kind, ks = self._kick
        if kind != "none" and b.ball_possession:
            # (a kick armed on contact, before the ball is in the mouth, fires only if it gets there)
            self._last_kick = b.time
        return DriveCommand(c * vx + s * vy, -s * vx + c * vy, om, kind, ks, self._dribbler and kind == "none")

    def _avoid(self, dx: float, dy: float, dist: float, obstacles: list[tuple[float, float, float]]) -> tuple[float, float]:
        """Direction of travel that passes the nearest blocking obstacle on its nearer side, plus
        a push away from any obstacle the robot is already touching."""
        p = self.params
        b = self._b
        R = ROBOT.radius
        best = None
        px = py = 0.0
        for ox, oy, r in obstacles:
            rx, ry = ox - b.x, oy - b.y
            along = rx * dx + ry * dy
            across = -rx * dy + ry * dx  # > 0: obstacle on the left of the path
            need = r + R + p.clearance
            d = math.hypot(rx, ry)
            if d < need and d > 1e-6:  # too close already: push away
                k = (need - d) / need
                px -= rx / d * k
                py -= ry / d * k
            if along <= 0.0 or along > dist + r or abs(across) >= need:
                continue
            # an obstacle sitting on the target: do not detour (the target is beside it)
            if (ox - (b.x + dx * dist)) ** 2 + (oy - (b.y + dy * dist)) ** 2 < (r + R * 0.5) ** 2:
                continue
            if best is None or along < best[0]:
                best = (along, ox, oy, need, across)
        ndx, ndy = dx, dy
        if best is not None:
            _, ox, oy, need, across = best
            side = -1.0 if across > 0.0 else 1.0  # pass on the side away from it
            # waypoint beside the obstacle, perpendicular to the path
            wx = ox + side * (-dy) * (need + 0.1)
            wy = oy + side * dx * (need + 0.1)
            ex, ey = wx - b.x, wy - b.y
            en = math.hypot(ex, ey)
            if en > 1e-6:
                ndx, ndy = ex / en, ey / en
        ndx += px
        ndy += py
        n = math.hypot(ndx, ndy)
        return (ndx / n, ndy / n) if n > 1e-6 else (dx, dy)


def time_decide(cycles: int = 3000) -> float:
    """Mean CPU seconds of one `decide` for an attacker in a game situation."""
    from robot_agent.interfaces import BallBelief, ObstacleBelief, TeammateInfo
    from robot_agent.referee_state import RefereeState

    ref = RefereeState()
    ref.on_command("START", "both", 0.0)
    obstacles = tuple(ObstacleBelief(float(x), float(y), 0.0, 0.0, 0.25) for x, y in ((1.0, 0.5), (3.0, -1.0), (-2.0, 2.0), (5.0, 1.0), (8.5, 0.2)))
    mates = tuple(TeammateInfo(n, -3.0 + n, 1.0 - n, 0.0, 0.0, 0.0, r, False, 0.2) for n, r in ((1, "goalkeeper"), (3, "defender_left"), (4, "defender_right"), (5, "supporter")))
    play = SimplePlay("blue", 2)
    ctx = GameContext("blue", 2, role="attacker", referee=ref)
    beliefs = []
    for i in range(64):
        ball = BallBelief(2.0 + 0.05 * i, 0.5, BALL.radius, 0.3, 0.0, 0.0, 0.9, 0.05, "own")
        beliefs.append(WorldBelief(i / 30.0, -1.0 + 0.05 * i, 0.0, 0.1, 0.0, 0.0, 0.0, 0.9, False, ball, obstacles, mates, i % 2 == 0))
    t0 = time.process_time()
    for i in range(cycles):
        play.decide(beliefs[i % len(beliefs)], ctx)
    return (time.process_time() - t0) / cycles


if __name__ == "__main__":
    print(f"SimplePlay.decide: {time_decide() * 1e3:.3f} ms per cycle")
