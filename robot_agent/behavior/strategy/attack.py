"""Winning the ball and playing it on contact: the field player who goes for the ball meets it
where it can reach it in time (`PlaySituation.meet`), goes round it to behind it relative to
where the ball is to go, and takes it along the line through the ball; it kicks on contact when
that sends the ball where it should go (a shot that beats the keeper, a ball played past the
opponent contesting it, a cross from the goal line), else it takes the ball into the mouth and
the captain's behaviours play it.

``GoForBall`` (highest priority first):

=====================  ====================================================  ===================
behaviour              invocation                                            commitment
=====================  ====================================================  ===================
ShootOnContact         ball known, within shot reach of the goal, a clear    ball known, not in
                       line to the aim, not committed to another way         the mouth, the same
                                                                             or committed to it
CrossFromGoalLine      the ball wide by the opponent goal line (the goal     the same
                       seen under a narrow angle)
LayOffToScorer         near the opponent goal without a clear line to the    the same, to the
                       aim, a team-mate near the goal that the ball reaches  mate chosen
                       on a clear line and that has a clear shot
KickPastOpponent       an opponent at the ball, the way to the goal blocked, the same
                       a free way forward
TakeBallToGoal         ball known, not in the mouth                          the same
=====================  ====================================================  ===================

The five share one `ApproachMemory`: close to the ball and on the line through it, the robot
keeps the way it takes the ball in (``commit_distance``): then only the option that chose that
way is applicable, so that the decision does not flip between two ways in the last metre.
"""

from __future__ import annotations

import math

from robot_agent.behavior.skills import drive
from robot_agent.behavior.skills.kicks import ShootParams, beats_keeper, inside_posts, opponent_keeper
from robot_agent.behavior.skills.situation import Point, clip, wrap
from robot_agent.behavior.strategy.ball_play import in_danger_zone
from robot_agent.behavior.strategy.common import HARD_X, Play, clear_direction, clear_kick, dosed_kick, free_direction, kick_command
from robot_agent.behavior.strategy.situation import PlaySituation, shot_window
from robot_agent.interfaces import DriveCommand
from shared.geometry import BALL, FIELD, ROBOT

__all__ = [
    "ApproachMemory",
    "ClearOnContact",
    "CrossFromGoalLine",
    "KickPastOpponent",
    "LayOffToScorer",
    "ShootNow",
    "ShootOnContact",
    "TakeBallToGoal",
    "approach_ball",
    "shot_ok",
    "shot_window",
]

_HL, _HW = FIELD.half_length, FIELD.half_width
_MD = ROBOT.mouth_distance

# approach tuning (as the simple play's, which works)
BEHIND = 0.55  # m: round the ball at least this far from it
TAKE_LANE, TAKE_ANGLE = 0.08, math.radians(22.0)
KEEP_LANE, KEEP_ANGLE = 0.2, math.radians(45.0)
LOOKAHEAD = 0.6
SIDE_DAMPING = 0.35
TAKE_ACCEL = 2.0
CIRCLE_STEP = math.radians(45.0)
CIRCLE_SPEED = 1.6
CIRCLE_BRAKE = 1.2
PUSH_ANGLE = math.radians(60.0)
ORBIT_TIME = 1.5
PUSH_DISTANCE = 1.2
PRECISE_DISTANCE = 6.0
APPROACH_SPEED = 1.0
CONTACT_SPEED = 1.5
CONTACT_REACH = 0.2
KICK_TOLERANCE = math.radians(15.0)
COMMIT_DISTANCE = 1.2
TURN_DISTANCE = 1.0
FOLLOW_GAIN = 0.7
# seconds by which a shot must pass the keeper (`beats_keeper`): against the simple play's keeper
# (300 shots at 6-8.5 m/s from 2-9 m, session 23) one that the keeper reaches 0.2 s or more
# before the ball scored 4 times in 63, one it reaches 0.1-0.2 s before once in 11, less than
# 0.1 s before 6 times in 12, and one it does not reach 50 times in 51. Pressed, or at full
# aggressiveness, a little less. (The drill's keeper knows the ball's true velocity from its
# team-mates at once; in games it knows of a ball kicked from beyond its own sight only once it
# sees it, which `beats_keeper` counts since session 25: `ShootParams.keeper_sight`.)
# In games the shots the drill said were worth it were not: at -0.1 (-0.15 at full
# aggressiveness) the team shot 24 times from 6-9 m and 9 times from farther in ten games and
# scored once, the keeper stopping 18 of them (`tribots tournament --games 10 --seed 61
# --strategy-params formation=offensive`, session 28); from closer than 6 m 9 of 20 went in.
# Now a shot must pass the keeper by 0.1 s (pressed 0.05): a well placed keeper is no longer shot
# at from beyond 5 m, and the captain dribbles on.
SHOT_TIME_MARGIN = 0.1
PRESSURE_TIME_MARGIN = 0.05
AGGRESSIVE_TIME_MARGIN = 0.0
# close in, the keeper tracks the ball on its line: it is in the way after this reaction already,
# so a scramble shot must pass it by what it covers in the rest of the ball's flight
CLOSE_KEEPER = ShootParams(keeper_reaction=0.15)
CLEAR_SHOT_DISTANCE = 3.0  # m: farther out, even a scramble shot needs a way clear of the field players


class ApproachMemory:
    """What the approach to the ball remembers from cycle to cycle: whether the robot is taking
    the ball (on the line through it), the way it takes it in, since when it circles the ball
    without getting behind it, and which option chose the way (`owner`)."""

    def __init__(self) -> None:
        self.taking = False
        self.commit_g: tuple[float, float] | None = None
        self.orbit_since: float | None = None
        self.owner: str | None = None
        self.owner_direction: tuple[float, float, float] | None = None  # (direction, kick speed, set at)

    def reset(self) -> None:
        self.taking = False
        self.commit_g = None
        self.orbit_since = None
        self.owner = None

    def committed(self, s: PlaySituation) -> bool:
        """Taking the ball, close to it: the way is kept."""
        return self.taking and self.commit_g is not None and s.ball_known and s.ball_distance < COMMIT_DISTANCE


def shot_ok(s: PlaySituation, speed: float, reach: float, from_ball: Point | None = None) -> bool:
    """Whether a flat kick of `speed` now (the robot's heading and motion) scores: the ball
    crosses the goal line inside the posts, from within `reach`, passes the keeper before it can
    get into the way and the line is clear of the others; closer than `scramble_distance` it
    shoots whatever the opponents do, but not straight at the keeper nor through a team-mate.
    The ball is in the mouth, or at `from_ball`."""
    b = s.belief
    c, sn = math.cos(b.phi), math.sin(b.phi)
    if from_ball is None:
        mx, my = b.x + _MD * c, b.y + _MD * sn
    else:
        mx, my = from_ball
    vx, vy = speed * c + b.vx, speed * sn + b.vy
    dx = _HL - mx
    if vx < 1.0 or dx < 0.2:
        return False
    yc = my + vy / vx * dx
    d = math.hypot(dx, yc - my)
    if abs(yc) > shot_window(d) or d > reach:
        return False
    sp = math.hypot(vx, vy)
    keeper = opponent_keeper(s)
    aim = (mx + vx / sp, my + vy / sp)
    if d < s.params.scramble_distance + 1.5:
        if d > CLEAR_SHOT_DISTANCE and not s.clear_line((mx, my), (_HL, yc), skip=keeper):
            return False
        return beats_keeper((mx, my), aim, sp, keeper, CLOSE_KEEPER) > 0.0 and _clear_of_mates(s, (mx, my), (_HL, yc))
    margin = beats_keeper((mx, my), aim, sp, keeper)
    need = SHOT_TIME_MARGIN - PRESSURE_TIME_MARGIN if s.pressed else SHOT_TIME_MARGIN
    need -= AGGRESSIVE_TIME_MARGIN * s.team.aggressiveness
    if margin < need:
        return False
    return s.clear_line((mx, my), (_HL, yc), skip=keeper)


def _clear_of_mates(s: PlaySituation, start: Point, end: Point) -> bool:
    x0, y0 = start
    dx, dy = end[0] - x0, end[1] - y0
    ln2 = dx * dx + dy * dy
    if ln2 < 1e-9:
        return True
    lim = (ROBOT.radius + BALL.radius + 0.05) ** 2
    for m in s.mates:
        u = ((m.x - x0) * dx + (m.y - y0) * dy) / ln2
        if 0.0 < u <= 1.0 and (x0 + u * dx - m.x) ** 2 + (y0 + u * dy - m.y) ** 2 < lim:
            return False
    return True


def shot_reach(s: PlaySituation) -> float:
    p = s.params
    reach = p.shoot_distance + (p.aggressive_shoot_distance - p.shoot_distance) * s.team.aggressiveness
    return reach + (1.0 if s.pressed else 0.0)


def approach_ball(s: PlaySituation, mem: ApproachMemory, tx: float, ty: float, mode: str = "none", kick_speed: float = 0.0) -> DriveCommand:
    """Get the ball (met where the robot reaches it, `PlaySituation.meet`) so that it leaves
    towards (tx, ty): on a curve round the ball to behind it (fast while far), then along the
    line through the ball, facing that way. `mode` "shot": a flat kick on contact when the
    heading scores (`shot_ok`); "kick": a flat kick of `kick_speed` on contact when the heading
    is within `KICK_TOLERANCE` of the way to (tx, ty), dosed to stay on the field; "clear": the
    same kick hard (`clear_kick`); "none": take the ball into the mouth.
    When it cannot get behind the ball (an obstacle there, or too long close to it) or is close
    to it far from the opponent goal, it takes the ball the way it comes if that sends it forward
    enough. Updates `mem` (called from `output`: the approach is the behaviour's state)."""
    b = s.belief
    motion = s.params.motion
    _, bx, by = s.meet
    gx, gy = tx - bx, ty - by
    gn = math.hypot(gx, gy) or 1.0
    gx, gy = gx / gn, gy / gn
    rx, ry = b.x - bx, b.y - by
    dist = math.hypot(rx, ry)
    dribbler = dist < 1.5
    along = -(rx * gx + ry * gy)
    across = rx * gy - ry * gx
    now = s.time
    blocked = any((ox - (bx - gx * BEHIND)) ** 2 + (oy - (by - gy * BEHIND)) ** 2 < (r + ROBOT.radius * 0.8) ** 2 for ox, oy, r in s.obstacles)
    if dist < 1.5 and not mem.taking:
        if mem.orbit_since is None:
            mem.orbit_since = now
    elif dist >= 1.5:
        mem.orbit_since = None
    stuck = mem.orbit_since is not None and now - mem.orbit_since > ORBIT_TIME
    direct = dist < PUSH_DISTANCE and math.hypot(_HL - bx, by) > PRECISE_DISTANCE
    if mode == "shot" and dist < PUSH_DISTANCE and dist > 1e-6 and -rx > 0.05:
        yc = by + (-ry) / (-rx) * (_HL - bx)
        direct = direct or (abs(yc) < inside_posts(0.1) and math.hypot(_HL - bx, by) < 4.5)
    if mem.taking and mem.commit_g is not None and dist < COMMIT_DISTANCE:
        gx, gy = mem.commit_g
        along = -(rx * gx + ry * gy)
        across = rx * gy - ry * gx
    elif (blocked or stuck or direct) and dist > 1e-6:
        ux, uy = -rx / dist, -ry / dist
        if ux * gx + uy * gy > math.cos(PUSH_ANGLE):
            gx, gy = ux, uy
            along, across = dist, 0.0
    if mem.taking:
        lane = KEEP_LANE + max(along - _MD, 0.0) * math.tan(KEEP_ANGLE)
    else:
        lane = TAKE_LANE + (along - _MD) * math.tan(TAKE_ANGLE)
    heading_g = math.atan2(gy, gx)
    if along > _MD * (0.5 if mem.taking else 0.8) and abs(across) < lane:
        mem.taking = True
        mem.commit_g = (gx, gy)
        mem.orbit_since = None
        k = along - LOOKAHEAD
        v_side = -gy * b.vx + gx * b.vy
        T = (bx - gx * k + gy * v_side * SIDE_DAMPING, by - gy * k - gx * v_side * SIDE_DAMPING)
        contact = APPROACH_SPEED
        c, sn = math.cos(b.phi), math.sin(b.phi)
        fx, fy = c * (-rx) + sn * (-ry), -sn * (-rx) + c * (-ry)
        near = fx < _MD + CONTACT_REACH and abs(fy) < 0.15
        kick, ks = "none", 0.0
        if mode == "shot":
            if shot_ok(s, s.team.kick_speed, shot_reach(s), from_ball=(bx, by)):
                contact = CONTACT_SPEED
                if near:
                    kick, ks = "flat", s.team.kick_speed
        elif mode in ("kick", "clear") and kick_speed > 0.0:
            contact = CONTACT_SPEED
            if near and abs(wrap(heading_g - b.phi)) < KICK_TOLERANCE:
                kick, ks = "flat", (clear_kick if mode == "clear" else dosed_kick)(s, b.phi, kick_speed)
        away = max(b.ball.vx * gx + b.ball.vy * gy, 0.0)
        limit = min(motion.max_speed, math.sqrt(contact**2 + 2.0 * TAKE_ACCEL * max(along - _MD, 0.0)) + away)
        omega_limit = 1.5 if along < _MD + 0.4 else None
        return drive(s, T, heading_g, motion, speed_limit=limit, cruise=True, omega_limit=omega_limit,
                     kick=kick, kick_speed=ks, dribbler=dribbler)
    mem.taking = False
    mem.commit_g = None
    Rt = clip(0.5 * dist, BEHIND, 1.2)
    delta = math.atan2(across, along)
    tangent = math.acos(Rt / dist) if dist > Rt else 0.0
    rest = max(abs(delta) - max(tangent, CIRCLE_STEP), 0.0)
    a = math.atan2(-gy, -gx) + (rest if delta >= 0.0 else -rest)
    r_t = Rt if rest > 0.0 else max(BEHIND, Rt * 0.8)
    T = (bx + r_t * math.cos(a), by + r_t * math.sin(a))
    if rest == 0.0:
        v_side = -gy * b.vx + gx * b.vy
        T = (T[0] + gy * v_side * SIDE_DAMPING, T[1] - gx * v_side * SIDE_DAMPING)
    limit = motion.max_speed if dist > 1.3 else min(motion.max_speed, CIRCLE_SPEED + s.ball_speed)
    if dist < 1.3:
        limit = min(limit, math.sqrt(2.0 * CIRCLE_BRAKE * abs(delta) * Rt) + 0.2)
    cruise = rest > 0.0
    ff = (0.0, 0.0) if cruise else (FOLLOW_GAIN * b.ball.vx, FOLLOW_GAIN * b.ball.vy)
    heading = s.face(bx, by) if dist > TURN_DISTANCE else heading_g
    return drive(s, T, heading, motion, speed_limit=limit, cruise=cruise, avoid_ball=True, feed_forward=ff, dribbler=dribbler)


class _GoForBall(Play):
    """Common to the ways of going for the ball: the shared `ApproachMemory`; applicable while
    the ball is known and not in the mouth and no team-mate has it; while the approach is
    committed to a way (close, on the line), only the option that chose it."""

    def __init__(self, memory: ApproachMemory, name: str | None = None) -> None:
        super().__init__(name)
        self.memory = memory

    def wants(self, s: PlaySituation) -> bool:
        """Whether this way of taking the ball applies (a function of the situation alone: asked
        once a cycle, `_wanted`)."""
        return True

    def _wanted(self, s: PlaySituation) -> bool:
        """`wants`, once a cycle: the arbitrators above ask an option's conditions several times
        a cycle (the parent's selection, the option's own commitment), and the shot and pass
        geometry behind `wants` is the dearest part of a cycle near the ball."""
        return s.once(("_wants", id(self)), self.wants, s)

    def _base(self, s: PlaySituation) -> bool:
        return s.pose_known and s.ball_known and not s.ball_in_mouth and s.mate_with_ball is None

    def invocation(self, s: PlaySituation) -> bool:
        if not self._base(s):
            return False
        if self.memory.committed(s) and self.memory.owner not in (None, self.name):
            return False  # another option takes the ball its way
        return self._wanted(s)

    def commitment(self, s: PlaySituation) -> bool:
        if not self._base(s):
            return False
        if self.memory.committed(s):
            return self.memory.owner == self.name
        return self._wanted(s)

    def gain_control(self, s: PlaySituation) -> None:
        if self.memory.owner != self.name:
            self.memory.taking = False
            self.memory.commit_g = None
        self.memory.owner = self.name

    def lose_control(self, s: PlaySituation) -> None:
        if self.memory.owner == self.name:
            self.memory.reset()


class ShootOnContact(_GoForBall):
    """Within shot reach of the goal, with a clear line from the ball to the goal aim: take the
    ball along the line to the aim and shoot on contact when the heading scores."""

    def wants(self, s: PlaySituation) -> bool:
        _, bx, by = s.meet
        if math.hypot(_HL - bx, by) > shot_reach(s):
            return False
        return s.clear_line((bx, by), s.goal_aim, skip=opponent_keeper(s))

    def output(self, s: PlaySituation) -> DriveCommand:
        ax, ay = s.goal_aim
        return approach_ball(s, self.memory, ax, ay, "shot")


def goal_angle(bx: float, by: float) -> float:
    """The angle under which the opponent goal is seen from (bx, by)."""
    half = FIELD.goal_width / 2.0
    return abs(math.atan2(half - by, _HL - bx) - math.atan2(-half - by, _HL - bx))


class CrossFromGoalLine(_GoForBall):
    """Wide by the opponent goal line the goal is too narrow to shoot at: play the ball back in
    front of the goal (where the supporter waits), dosed to arrive slowly."""

    def wants(self, s: PlaySituation) -> bool:
        _, bx, by = s.meet
        return bx > _HL - 4.0 and goal_angle(bx, by) < math.radians(18.0)

    def output(self, s: PlaySituation) -> DriveCommand:
        _, bx, by = s.meet
        cx, cy = _HL - 2.5, 0.0
        d = math.hypot(cx - bx, cy - by)
        ks = math.sqrt(1.5**2 + 2.0 * s.params.rolling_decel * d)
        return approach_ball(s, self.memory, cx, cy, "kick", ks)


PASS_ZONE = 8.0  # m from the opponent goal: a ball without a shot is laid off to a mate with one ...
SCORER_ZONE = 5.5  # m: ... standing this close to the goal ...
LAY_OFF_ARRIVE = 1.2  # m/s ... arriving this fast


def scorer_for_lay_off(s: PlaySituation, x0: float, y0: float) -> tuple[int, Point] | None:
    """A field-playing team-mate near the opponent goal (within `SCORER_ZONE`), not far behind
    the ball at (x0, y0), 1.5 m .. `pass_max_distance` from it on a clear line, with a clear shot
    past the keeper at a side of the goal; of those the one nearest to the goal. As
    `SimplePlay._pass_target`."""
    keeper = opponent_keeper(s)
    best = None
    for m in s.field_mates:
        if m.age > 1.0:
            continue
        d = math.hypot(m.x - x0, m.y - y0)
        gd = math.hypot(_HL - m.x, m.y)
        if d < 1.5 or d > s.params.pass_max_distance or m.x < x0 - 1.0 or gd > SCORER_ZONE:
            continue
        if best is not None and gd >= best[0]:
            continue
        if not s.clear_line((x0, y0), (m.x, m.y), end_margin=0.6):
            continue
        if any(s.clear_line((m.x, m.y), (_HL, ay), skip=keeper) for ay in (0.55, -0.55)):
            best = (gd, m.number, (m.x, m.y))
    return None if best is None else (best[1], best[2])


class LayOffToScorer(_GoForBall):
    """Near the opponent goal without a clear line to the goal aim: lay the ball off, on
    contact, to a team-mate near the goal who has a clear shot (`scorer_for_lay_off`), dosed
    to arrive at `LAY_OFF_ARRIVE` (it plays the rolling ball first, as `PlayBallFirst`). The
    team-mate is chosen as it gains control and kept while the lay-off is still on."""

    def __init__(self, memory: ApproachMemory, name: str | None = None) -> None:
        super().__init__(memory, name)
        self.scorer: int | None = None

    def _target(self, s: PlaySituation) -> tuple[int, Point] | None:
        return s.once("_lay_off", self._find_target, s)

    @staticmethod
    def _find_target(s: PlaySituation) -> tuple[int, Point] | None:
        _, bx, by = s.meet
        if math.hypot(_HL - bx, by) < PASS_ZONE and not s.clear_line((bx, by), s.goal_aim, skip=opponent_keeper(s)):
            return scorer_for_lay_off(s, bx, by)
        return None

    def wants(self, s: PlaySituation) -> bool:
        return self._target(s) is not None

    def gain_control(self, s: PlaySituation) -> None:
        super().gain_control(s)
        t = self._target(s)
        self.scorer = None if t is None else t[0]

    def lose_control(self, s: PlaySituation) -> None:
        super().lose_control(s)
        self.scorer = None

    def output(self, s: PlaySituation) -> DriveCommand:
        t = self._target(s)
        mate = s.teammate(self.scorer) if self.scorer is not None else None
        if mate is not None and (t is None or self.memory.committed(s)):
            point = (mate.x, mate.y)
        else:
            point = t[1] if t is not None else s.goal_aim
            self.scorer = t[0] if t is not None else self.scorer
        _, bx, by = s.meet
        d = math.hypot(point[0] - bx, point[1] - by)
        ks = math.sqrt(LAY_OFF_ARRIVE**2 + 2.0 * s.params.rolling_decel * d)
        return approach_ball(s, self.memory, point[0], point[1], "kick", ks)


class KickPastOpponent(_GoForBall):
    """An opponent contests the ball and blocks the way from the ball to the goal: play it
    forward past the opponents (`free_direction`), on contact; short of `HARD_X` (deep in the
    own half) hard and far up the field instead (`clear_direction`: out, if at all, in the opponent half). The direction
    is chosen as it gains control and kept while it is still free."""

    def __init__(self, memory: ApproachMemory, name: str | None = None) -> None:
        super().__init__(memory, name)
        self.direction: tuple[float, float] | None = None

    def _free(self, s: PlaySituation) -> tuple[float, float] | None:
        return s.once("_free_past", self._find_free, s)

    def _find_free(self, s: PlaySituation) -> tuple[float, float] | None:
        _, bx, by = s.meet
        aim = s.goal_aim
        prefer = self.direction[0] if self.direction is not None else s.direction_to(bx, by)
        if bx < HARD_X:  # in the own half: hard and far, out (if at all) in the opponent half
            a = clear_direction(s, bx, by, prefer)
            if a is not None:
                return (a, -1.0)
        return free_direction(s, bx, by, math.atan2(aim[1] - by, aim[0] - bx), prefer)

    def wants(self, s: PlaySituation) -> bool:
        if not s.opponent_at_ball:
            return False
        _, bx, by = s.meet
        if s.clear_line((bx, by), s.goal_aim, skip=opponent_keeper(s)):
            return False  # the way to the goal is open: take the ball along it (as the simple play)
        return self._free(s) is not None

    def gain_control(self, s: PlaySituation) -> None:
        super().gain_control(s)
        self.direction = self._free(s)

    def lose_control(self, s: PlaySituation) -> None:
        super().lose_control(s)
        self.direction = None

    def output(self, s: PlaySituation) -> DriveCommand:
        free = self._free(s)
        if free is not None and not self.memory.committed(s):
            self.direction = free
        a, ks = self.direction if self.direction is not None else (0.0, s.params.forward_kick_speed)
        _, bx, by = s.meet
        tx, ty = bx + 5.0 * math.cos(a), by + 5.0 * math.sin(a)
        if ks < 0.0:  # a hard one (`clear_direction`)
            return approach_ball(s, self.memory, tx, ty, "clear", s.params.clear_kick_speed)
        return approach_ball(s, self.memory, tx, ty, "kick", min(ks, s.params.forward_kick_speed))


class TakeBallToGoal(_GoForBall):
    """Take the ball into the mouth facing the goal aim (then the captain plays it); shooting on
    contact if the heading happens to score."""

    def output(self, s: PlaySituation) -> DriveCommand:
        ax, ay = s.goal_aim
        return approach_ball(s, self.memory, ax, ay, "shot")


class ShootNow(Play):
    """With the ball in the mouth: the heading (and motion) already send the ball into the goal
    past the keeper (`shot_ok`): kick at once. invocation and commitment: that."""

    def invocation(self, s: PlaySituation) -> bool:
        return s.pose_known and s.ball_in_mouth and abs(s.belief.omega) < 1.0 and shot_ok(s, s.team.kick_speed, shot_reach(s))

    def output(self, s: PlaySituation) -> DriveCommand:
        return kick_command(s, "flat", s.team.kick_speed)


class ClearOnContact(_GoForBall):
    """A defender, the team's nearest to a ball in the own danger zone: play it far up the field
    past the opponents (`clear_direction`, else `free_direction`, else up the side where it is),
    hard, on contact. The direction is chosen as it gains control."""

    def __init__(self, memory: ApproachMemory, name: str | None = None) -> None:
        super().__init__(memory, name)
        self.direction: float | None = None

    def wants(self, s: PlaySituation) -> bool:
        bx, by = s.ball
        in_goal_area = bx < -_HL + FIELD.goal_area_depth + 0.2 and abs(by) < FIELD.goal_area_width / 2.0 + 0.2
        return in_danger_zone(s, bx, by) and not in_goal_area and (s.nearest_to_ball or s.ball_distance < 0.8)

    def gain_control(self, s: PlaySituation) -> None:
        super().gain_control(s)
        _, bx, by = s.meet
        self.direction = clear_direction(s, bx, by, s.direction_to(bx, by))
        if self.direction is None:
            free = free_direction(s, bx, by, 0.0, s.direction_to(bx, by))
            self.direction = free[0] if free is not None else math.atan2(math.copysign(_HW - 1.5, by if abs(by) > 0.3 else 1.0) - by, 6.0)

    def lose_control(self, s: PlaySituation) -> None:
        super().lose_control(s)
        self.direction = None

    def output(self, s: PlaySituation) -> DriveCommand:
        a = self.direction if self.direction is not None else 0.0
        _, bx, by = s.meet
        return approach_ball(s, self.memory, bx + 5.0 * math.cos(a), by + 5.0 * math.sin(a), "clear", s.params.clear_kick_speed)
