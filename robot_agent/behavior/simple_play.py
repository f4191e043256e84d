"""A simple but real way of playing soccer: one hand-written policy per role (paper 5.2 roles,
5.3 perception-aware behaviour). The paper's behaviour framework (5.1) is another implementation.

Roles (assigned by the coach, `GameContext.role`):

- goalkeeper: stays on an arc in front of the own goal, on the line between ball and goal
  centre, facing the ball; moves to where a ball rolling towards the goal will cross; clears a
  slow ball close to it; turns left and right when it does not know the ball, so that the ball
  is not hidden in a dead angle of the mirror mount (5.3);
- attacker: approaches the ball from behind relative to the opponent goal (x = +9), leading a
  rolling ball, takes it into the mouth, dribbles towards the goal gently enough to keep it (the
  dribbling fingers hold the ball with little force: forward motion only, limited acceleration
  and turning), and shoots (flat kick) from within `shoot_distance` (`pressure_shoot_distance`
  when an opponent presses it) when the line to the goal is clear and the heading sends the ball
  inside the posts, at the side of the goal away from the opponent keeper (where it is seen, or
  else where keepers stand: on the line from the ball to the goal centre);
- defender_left, defender_right, defender (and any unknown role): stand between ball and own
  goal, offset to their side, blocking the line; clear the ball when it comes close to the own
  penalty area;
- supporter: offers itself for a pass ahead of and across from the ball.

When nobody knows the ball the field players spread over the field and turn (5.3).

Referee (`GameContext.referee`, a `RefereeState`): "stopped" and "ended" give a zero command with
the dribbler off; "pre_set_piece" goes to legal positions (own set piece: the taker behind the
ball facing the opponent goal, the others supporting; opponent's: at least `set_piece_distance`
from the ball, and out of the centre circle at an opponent kick-off; kick-off: all in the own
half); "set_piece": the own taker passes, shoots or kicks into open space (the first with a free
way), then does not touch the ball again until the game runs (no double touch), the others hold;
opponent's: keep the distance until the game runs.

Skills: `_go_to` (proportional control with speed and acceleration limits, a tangent detour
around the nearest obstacle in the way, targets kept inside the field and out of the own goal
area for field players), turning to a heading, and kicking when aligned. Commands are computed in
the team frame and turned into the robot frame with the believed heading.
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
    field_margin: float = 0.4  # m beyond the lines a target may lie
    # attacker
    behind_distance: float = 0.55  # m behind the ball before taking it
    take_angle: float = math.radians(25.0)  # within this of "behind": go straight for the ball
    approach_speed: float = 1.0  # m/s when about to take the ball
    dribble_speed: float = 1.5  # m/s with the ball
    dribble_omega: float = 1.5  # rad/s with the ball
    # the dribbling fingers hold the ball with little force (~2.7 m/s^2 on the ball): with the
    # ball, drive forward only, and accelerate and turn gently
    dribble_accel: float = 2.0  # m/s^2 (braking harder lets the ball roll off)
    dribble_alpha: float = 3.0  # rad/s^2
    shoot_distance: float = 5.0  # m to the goal
    pressure_shoot_distance: float = 7.0  # m: shoot from this far when an opponent is close
    pressure_distance: float = 1.0  # m: an opponent this close to the robot presses it
    kick_speed: float = 6.5  # m/s (flat kick, 5-7)
    goal_aim: float = 0.55  # m from the goal centre when aiming at a side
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
    defender_max: float = 5.0
    defender_offset: float = 0.7  # m to the side of the line ball -> goal
    clear_depth: float = FIELD.penalty_area_depth + 1.5  # m from the own goal line
    clear_half_width: float = FIELD.penalty_area_width / 2.0 + 1.0
    clear_kick_speed: float = 6.0
    # supporter
    support_ahead: float = 2.0
    support_side: float = 3.0
    # set pieces
    set_piece_distance: float = 2.0  # m, MSL: opponents keep 2 m (configurable)
    dropball_distance: float = 1.0
    penalty_distance: float = 3.0
    distance_margin: float = 0.35  # m added to every keep-off radius
    taker_distance: float = 0.5  # m behind the ball before a set piece
    pass_speed_min: float = 1.5
    pass_speed_max: float = 5.0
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
        self._dt = dt
        self._kick = ("none", 0.0)
        self._dribbler = False
        self._speed_limit = p.max_speed
        self._omega_limit = p.max_omega
        self._avoid_ball = False
        self._goal_area_ok = role == "goalkeeper"
        self._dribbling = False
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
        """Everything to drive around: believed obstacles and team-mates (not oneself)."""
        b = self._b
        out = [(o.x, o.y, o.radius) for o in b.obstacles]
        for m in b.teammates:
            if m.number != self.number:
                out.append((m.x, m.y, ROBOT.radius))
        return out

    def _opponents(self) -> list[tuple[float, float, float]]:
        """Obstacles that are not near a reported team-mate."""
        mates = [(m.x, m.y) for m in self._b.teammates if m.number != self.number]
        return [
            (o.x, o.y, o.radius)
            for o in self._b.obstacles
            if all((o.x - mx) ** 2 + (o.y - my) ** 2 > 0.5**2 for mx, my in mates)
        ]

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
        if role == "supporter":
            return self._supporter()
        return self._defender(role)

    def _attacker(self) -> Goal:
        b = self._b
        if b.ball_possession:
            return self._with_ball_to_goal()
        aim = self._goal_aim()
        return self._approach(aim[0], aim[1])

    def _approach(self, tx: float, ty: float) -> Goal:
        """Go behind the ball as seen from (tx, ty), then take it into the mouth."""
        p = self.params
        b = self._b
        ball = b.ball
        # lead a rolling ball by the time it takes to get there (it slows down by rolling friction)
        dist0 = math.hypot(ball.x - b.x, ball.y - b.y)
        bx, by = ball.x, ball.y
        sp = math.hypot(ball.vx, ball.vy)
        if sp > 0.05:
            lead = min(dist0 / p.max_speed, 2.0)
            lead = min(lead, sp / p.ball_rolling_decel)
            s_roll = sp * lead - 0.5 * p.ball_rolling_decel * lead * lead
            bx, by = ball.x + ball.vx / sp * s_roll, ball.y + ball.vy / sp * s_roll
        bx = _clip(bx, -_HL - 0.2, _HL + 0.2)
        by = _clip(by, -_HW - 0.2, _HW + 0.2)
        gx, gy = tx - bx, ty - by
        gn = math.hypot(gx, gy) or 1.0
        gx, gy = gx / gn, gy / gn
        rx, ry = b.x - bx, b.y - by
        dist = math.hypot(rx, ry)
        self._dribbler = dist < 1.5
        # angle between "robot seen from the ball" and "behind the ball"
        cos_behind = (-(rx * gx + ry * gy)) / dist if dist > 1e-6 else 1.0
        heading_to_ball = self._face(bx, by)
        if dist < p.behind_distance + 0.5 and cos_behind > math.cos(p.take_angle):
            self._speed_limit = max(p.approach_speed, 0.5 * math.hypot(ball.vx, ball.vy) + p.approach_speed)
            self._avoid_ball = False
            # drive through the ball centre: the mouth is in front
            return (bx + gx * 0.1, by + gy * 0.1, heading_to_ball, "take_ball")
        self._avoid_ball = True
        d_behind = p.behind_distance if dist > 1.0 else p.behind_distance + 0.1
        return (bx - gx * d_behind, by - gy * d_behind, heading_to_ball, "go_behind_ball")

    def _goal_aim(self) -> tuple[float, float]:
        """Where to shoot: the side of the goal away from the opponent keeper. Unseen (farther
        than the camera reaches), the keeper is assumed where keepers stand, on the line from
        the ball to the goal centre: then the far side is the one across from the robot."""
        p = self.params
        keeper = None
        for ox, oy, _ in self._opponents():
            if ox > _HL - 1.5 and abs(oy) < FIELD.goal_width / 2.0 + 0.8:
                keeper = (ox, oy)
                break
        ky = keeper[1] if keeper is not None else self._b.y
        if abs(ky) < 0.05:
            return (_HL, p.goal_aim if self.number % 2 else -p.goal_aim)
        return (_HL, -p.goal_aim if ky > 0.0 else p.goal_aim)

    def _clear_line(self, x0: float, y0: float, x1: float, y1: float, end_margin: float = 0.0) -> bool:
        """No obstacle within reach of the ball's path from (x0, y0) to (x1, y1) (obstacles within
        `end_margin` of the end, such as the receiver of a pass, do not count)."""
        dx, dy = x1 - x0, y1 - y0
        ln2 = dx * dx + dy * dy
        if ln2 < 1e-9:
            return True
        for ox, oy, r in self._obstacles():
            u = ((ox - x0) * dx + (oy - y0) * dy) / ln2
            if u <= 0.05 or u > 1.0:
                continue
            if end_margin > 0.0 and (ox - x1) ** 2 + (oy - y1) ** 2 < end_margin * end_margin:
                continue
            if (x0 + u * dx - ox) ** 2 + (y0 + u * dy - oy) ** 2 < (r + BALL.radius + 0.05) ** 2:
                return False
        return True

    def _with_ball_to_goal(self) -> Goal:
        """Dribble towards the opponent goal and shoot when close, aligned and clear."""
        p = self.params
        b = self._b
        self._dribbler = True
        self._dribbling = True
        self._speed_limit = p.dribble_speed
        self._omega_limit = p.dribble_omega
        self._avoid_ball = False
        aims = [self._goal_aim(), (_HL, 0.0), (_HL, p.goal_aim), (_HL, -p.goal_aim)]
        # the ball sits in front of the robot: check lines from there; first clear aim wins
        mx = b.x + ROBOT.mouth_distance * math.cos(b.phi)
        my = b.y + ROBOT.mouth_distance * math.sin(b.phi)
        aim, clear = aims[0], False
        for a in aims:
            if self._clear_line(mx, my, a[0], a[1]):
                aim, clear = a, True
                break
        dist = math.hypot(aim[0] - b.x, aim[1] - b.y)
        heading = math.atan2(aim[1] - b.y, aim[0] - b.x)
        err = abs(_wrap(heading - b.phi))
        # the kicked ball leaves the mouth along the heading: it must cross the goal line well
        # inside the posts, and the robot must not be turning fast
        on_target = False
        cphi = math.cos(b.phi)
        if cphi > 0.2:
            y_cross = my + math.tan(b.phi) * (_HL - mx)
            on_target = abs(y_cross - aim[1]) < FIELD.goal_width / 2.0 - abs(aim[1]) - BALL.radius - 0.08
        pressed = any(math.hypot(ox - b.x, oy - b.y) < p.pressure_distance + r for ox, oy, r in self._opponents())
        reach = p.pressure_shoot_distance if pressed else p.shoot_distance
        if dist < reach and on_target and abs(b.omega) < 1.0 and (clear or dist < 2.0) and self._can_kick():
            self._kick = ("flat", self._strategy("kick_speed"))
            return (aim[0], aim[1], heading, "shoot")
        # dribble (forward only, slower the more the robot must still turn: see _go_to)
        # a point short of the goal line, so the robot turns towards the goal on the way
        tx = min(aim[0] - 1.5, b.x + 2.0) if dist > 2.0 else aim[0] - 0.5
        ty = aim[1] * 0.5 if dist > 2.0 else aim[1]
        return (max(tx, b.x + 0.5 * math.cos(heading)), ty, heading, "dribble_to_goal")

    def _can_kick(self) -> bool:
        return self._b.time - self._last_kick >= self.params.kick_cooldown

    def _supporter(self) -> Goal:
        p = self.params
        b = self._b
        ball = b.ball
        side = -1.0 if ball.y > 0.0 else 1.0
        if abs(ball.y) < 0.5:
            side = 1.0 if self.number % 2 else -1.0
        tx = _clip(ball.x + p.support_ahead, -_HL + 3.0, _HL - 2.0)
        ty = _clip(ball.y + side * p.support_side, -_HW + 0.8, _HW - 0.8)
        self._avoid_ball = True
        return (tx, ty, self._face(ball.x, ball.y), "support")

    def _defender(self, role: str) -> Goal:
        p = self.params
        b = self._b
        ball = b.ball
        side = {"defender_left": 1.0, "defender_right": -1.0}.get(role, 0.0)
        # clear the ball near the own penalty area
        in_zone = ball.x < -_HL + p.clear_depth and abs(ball.y) < p.clear_half_width
        in_goal_area = ball.x < -_HL + FIELD.goal_area_depth + 0.2 and abs(ball.y) < FIELD.goal_area_width / 2.0 + 0.2
        my_side = side == 0.0 or ball.y * side >= -0.5
        if in_zone and not in_goal_area and (my_side or math.hypot(ball.x - b.x, ball.y - b.y) < 1.5):
            if b.ball_possession:
                heading_ok = math.cos(b.phi) > 0.25
                if heading_ok and self._can_kick():
                    self._kick = ("flat", p.clear_kick_speed)
                    self._dribbler = True
                    return (b.x + math.cos(b.phi), b.y + math.sin(b.phi), b.phi, "clear_ball")
                self._dribbler = True
                self._dribbling = True
                self._omega_limit = p.dribble_omega
                self._speed_limit = 0.5
                return (b.x + 0.5, b.y, 0.0, "clear_ball")
            # kick it up the field, to the side where it is
            ty = math.copysign(_HW - 1.5, ball.y if abs(ball.y) > 0.3 else (side or 1.0))
            g = self._approach(0.0, ty)
            return (g[0], g[1], g[2], "clear_ball")
        tx, ty = self._block_position(role, ball.x, ball.y)
        self._avoid_ball = True
        return (tx, ty, self._face(ball.x, ball.y), "block")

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
        """On the line ball -> own goal centre, a fraction of the way out, offset to the side."""
        p = self.params
        side = {"defender_left": 1.0, "defender_right": -1.0}.get(role, 0.0)
        gx, gy = _OWN_GOAL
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
        if math.hypot(_HL - bx, by) < self.params.shoot_distance + 1.0 and self._clear_line(bx, by, aim[0], aim[1]):
            return aim
        mates = []
        for m in self._b.teammates:
            if m.number == self.number or m.role == "goalkeeper":
                continue
            d = math.hypot(m.x - bx, m.y - by)
            if d >= 1.5:
                mates.append((m.x - 0.3 * d, m.x, m.y))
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
        speed = min(self._speed_limit, p.k_pos * dist, math.sqrt(2.0 * p.brake_accel * dist))
        if dist > 1e-6:
            dx, dy = ex / dist, ey / dist
        else:
            dx = dy = 0.0
        # obstacle avoidance: tangent detour around the nearest obstacle in the way
        obstacles = self._obstacles()
        if self._avoid_ball and self._ball_known():
            # pass the ball with the body about 0.1 m off it
            obstacles.append((b.ball.x, b.ball.y, BALL.radius + 0.1 - p.clearance))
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
            vx, vy = dx * speed, dy * speed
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
        om = _clip(om, pom - alpha * self._dt, pom + alpha * self._dt)
        self._v = (vx, vy, om)
        kind, ks = self._kick
        if kind != "none":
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
