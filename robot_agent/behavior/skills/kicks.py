"""Kick skills: a flat pass to a point or a team-mate (`Pass`, strength dosed by the distance, a
chip when an obstacle blocks the flat line), a shot at the goal's free corner (`Shoot`, away from
the keeper and past the obstacles) and a chip kick over an obstacle (`ChipKick`).

Each kick skill has the ball in the mouth: it turns with the ball towards its aim
(`turn_with_ball_command`) and kicks once the heading is within the aim tolerance. The ball leaves
along the heading from the mouth, so the heading to aim with is the direction from the robot's
centre to the aim point. The ball keeps the robot's own motion; passes take it off the kick speed.

The chip model is a ballistic flight at the kicker's elevation (`ChipParams.elevation`, the
simulator's `PhysicsParams.chip_elevation`, 50 degrees), without air drag. `plan_chip_shot`
plans a chip at the goal that drops in behind the keeper under the crossbar (the strategy's
``ChipOverKeeper``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from robot_agent.behavior.framework import Behavior
from robot_agent.behavior.skills.ball import TurnWithBallParams, turn_with_ball_command
from robot_agent.behavior.skills.motion import TargetSpec, resolve
from robot_agent.behavior.skills.situation import OPPONENT_GOAL, Point, Situation, clip
from robot_agent.interfaces import DriveCommand
from shared.geometry import BALL, FIELD, ROBOT

__all__ = [
    "ChipKick",
    "ChipParams",
    "ChipShot",
    "ChipShotParams",
    "KickPlan",
    "Pass",
    "PassParams",
    "Shoot",
    "ShootParams",
    "beats_keeper",
    "chip_height",
    "chip_speed_for_range",
    "choose_goal_aim",
    "goal_line_crossing",
    "inside_posts",
    "line_blockers",
    "pass_speed",
    "plan_chip",
    "plan_chip_shot",
    "plan_pass",
]

GRAVITY = 9.81


@dataclass(frozen=True)
class KickPlan:
    kind: str  # "flat" or "chip"
    speed: float  # m/s, before the robot's own motion is taken off
    aim: Point  # team-frame point the heading must face


def line_blockers(
    s: Situation, start: Point, end: Point, end_margin: float = 0.0, obstacles: list[tuple[float, float, float]] | None = None
) -> list[tuple[float, tuple[float, float, float]]]:
    """Obstacles within reach of the ball's path start -> end, as (distance along the path,
    obstacle), nearest first. Obstacles within `end_margin` of the end (a receiver) do not count."""
    x0, y0 = start
    dx, dy = end[0] - x0, end[1] - y0
    ln2 = dx * dx + dy * dy
    if ln2 < 1e-9:
        return []
    ln = math.sqrt(ln2)
    out = []
    for ox, oy, r in s.obstacles if obstacles is None else obstacles:
        u = ((ox - x0) * dx + (oy - y0) * dy) / ln2
        if u <= 0.0 or u > 1.0 + r / ln:
            continue
        if end_margin > 0.0 and (ox - end[0]) ** 2 + (oy - end[1]) ** 2 < end_margin**2:
            continue
        if (x0 + u * dx - ox) ** 2 + (y0 + u * dy - oy) ** 2 < (r + BALL.radius + 0.05) ** 2:
            out.append((u * ln, (ox, oy, r)))
    return sorted(out)


def aim_heading_ok(s: Situation, aim: Point, lateral_tolerance: float, max_angle: float, min_angle: float = 0.0) -> bool:
    """Whether the heading sends the ball within `lateral_tolerance` of `aim` (at most
    `max_angle` off; an aim so far that the tolerance would be finer than `min_angle`: within
    that)."""
    d = s.distance_to(*aim)
    tol = max(min(math.atan2(lateral_tolerance, max(d, 1e-6)), max_angle), min_angle)
    return abs(s.heading_error(s.direction_to(*aim))) <= tol


# ----------------------------------------------------------------------------------------------
# chip kicks
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ChipParams:
    elevation: float = math.radians(50.0)  # of the chip kicker
    max_speed: float = ROBOT.max_kick_speed
    clear_height: float = ROBOT.height + BALL.radius + 0.1  # m the ball passes over an obstacle
    min_range: float = 1.0  # m: a chip lands at least this far
    range_margin: float = 1.05  # the landing distance needed to clear, times this


def chip_speed_for_range(distance: float, p: ChipParams = ChipParams()) -> float:
    """Kick speed of a chip that lands `distance` away (on level ground)."""
    return math.sqrt(GRAVITY * max(distance, 0.0) / math.sin(2.0 * p.elevation))


def chip_height(distance: float, speed: float, p: ChipParams = ChipParams()) -> float:
    """Height of the ball's centre above its start `distance` along a chip of `speed`."""
    c = math.cos(p.elevation)
    return distance * math.tan(p.elevation) - GRAVITY * distance**2 / (2.0 * (speed * c) ** 2)


def plan_chip(s: Situation, start: Point, target: Point, p: ChipParams = ChipParams(), end_margin: float = 0.0) -> float | None:
    """Kick speed of a chip from `start` towards `target` that lands at the target, or as much
    farther as it takes to pass over every obstacle in the way with `clear_height`; None if no
    chip within `max_speed` does (or an obstacle is too close to get over)."""
    d = math.hypot(target[0] - start[0], target[1] - start[1])
    land = max(d, p.min_range)
    tan = math.tan(p.elevation)
    for u, (_, _, r) in line_blockers(s, start, target, end_margin):
        u_near = max(u - r, 1e-3)  # the obstacle's near and far edge
        for uu in (u_near, u + r):
            # h(u) = u tan(el) (1 - u / L) >= H  <=>  L >= u / (1 - H / (u tan(el)))
            k = 1.0 - p.clear_height / (uu * tan)
            if k <= 0.0:
                return None
            land = max(land, uu / k * p.range_margin)
    v = chip_speed_for_range(land, p)
    return v if v <= p.max_speed else None


# ----------------------------------------------------------------------------------------------
# passes
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PassParams:
    arrive_speed: float = 1.2  # m/s the ball has at the receiver
    min_speed: float = 1.5  # m/s
    max_speed: float = 5.0
    rolling_decel: float = 0.4  # m/s^2
    min_distance: float = 0.8  # m: a pass at least this far
    max_distance: float = 9.0
    receiver_margin: float = 0.6  # m: obstacles this close to the target (the receiver) do not block
    lateral_tolerance: float = 0.3  # m at the target by which the heading may miss it ...
    max_angle: float = math.radians(8.0)  # ... at most this far off
    allow_chip: bool = True  # chip over an obstacle blocking the flat line
    chip: ChipParams = field(default_factory=ChipParams)
    turn: TurnWithBallParams = field(default_factory=TurnWithBallParams)


def pass_speed(distance: float, p: PassParams = PassParams()) -> float:
    """Flat kick speed that makes a ball rolling with `rolling_decel` arrive `distance` away at
    `arrive_speed`, within [min_speed, max_speed]."""
    return clip(math.sqrt(p.arrive_speed**2 + 2.0 * p.rolling_decel * max(distance, 0.0)), p.min_speed, p.max_speed)


def plan_pass(s: Situation, target: Point, p: PassParams = PassParams()) -> KickPlan | None:
    """A flat pass if its line from the mouth is clear (but for the receiver), else a chip over
    the obstacle if `allow_chip`, else None."""
    start = s.mouth if s.ball_in_mouth else s.ball
    d = math.hypot(target[0] - start[0], target[1] - start[1])
    if not p.min_distance <= d <= p.max_distance:
        return None
    if not line_blockers(s, start, target, p.receiver_margin):
        return KickPlan("flat", pass_speed(d, p), target)
    if p.allow_chip:
        v = plan_chip(s, start, target, p.chip, p.receiver_margin)
        if v is not None:
            return KickPlan("chip", v, target)
    return None


class _Kick(Behavior[Situation, DriveCommand]):
    """Common to the kick skills: plan, turn with the ball to the aim, kick once aimed.

    Subclasses give `plan(s)`, `turn` params and the aim tolerances."""

    turn: TurnWithBallParams
    lateral_tolerance: float
    max_angle: float
    max_kick: float = ROBOT.max_kick_speed
    dose_motion: bool = True  # take the robot's own motion along the heading off a flat kick

    def plan(self, s: Situation) -> KickPlan | None:
        raise NotImplementedError

    def invocation(self, s: Situation) -> bool:
        return s.pose_known and s.ball_in_mouth and self.plan(s) is not None

    def commitment(self, s: Situation) -> bool:
        return self.invocation(s)

    def ready(self, s: Situation, plan: KickPlan) -> bool:
        """Whether the heading sends the ball well enough at the plan's aim to kick now."""
        return aim_heading_ok(s, plan.aim, self.lateral_tolerance, self.max_angle)

    def output(self, s: Situation) -> DriveCommand:
        plan = self.plan(s)
        assert plan is not None  # inside the domain
        if not self.ready(s, plan):
            return turn_with_ball_command(s, s.direction_to(*plan.aim), self.turn)
        speed = plan.speed
        if plan.kind == "flat" and self.dose_motion:  # the ball keeps the robot's motion along the heading
            c, sn = math.cos(s.heading), math.sin(s.heading)
            speed -= s.belief.vx * c + s.belief.vy * sn
        speed = clip(speed, 0.3, self.max_kick)
        return DriveCommand(0.0, 0.0, 0.0, plan.kind, speed, False)


class Pass(_Kick):
    """Pass to a team-frame point, or to team-mate `teammate` (its reported position): a flat
    kick dosed by the distance (`pass_speed`), or a chip when an obstacle blocks the flat line
    (`plan_pass`). Turns with the ball until aimed, then kicks.

    invocation and commitment: pose known, ball in the mouth, a pass possible (`plan_pass`; the
    team-mate known)."""

    def __init__(
        self, target: TargetSpec | None = None, teammate: int | None = None, params: PassParams = PassParams(), name: str | None = None
    ) -> None:
        super().__init__(name)
        if (target is None) == (teammate is None):
            raise ValueError("Pass needs a target or a team-mate")
        self.target = target
        self.teammate = teammate
        self.params = params
        self.turn = params.turn
        self.lateral_tolerance = params.lateral_tolerance
        self.max_angle = params.max_angle
        self.max_kick = params.max_speed if not params.allow_chip else max(params.max_speed, params.chip.max_speed)

    def target_point(self, s: Situation) -> Point | None:
        if self.teammate is not None:
            m = s.teammate(self.teammate)
            return None if m is None else (m.x, m.y)
        return resolve(self.target, s)

    def plan(self, s: Situation) -> KickPlan | None:
        t = self.target_point(s)
        return None if t is None else plan_pass(s, t, self.params)


class ChipKick(_Kick):
    """Chip the ball over the obstacle(s) on the flat line to a team-frame point (default: the
    opponent goal centre); it lands at the point or as far beyond as clearing takes.

    invocation and commitment: pose known, ball in the mouth, an obstacle on the flat line from
    the mouth to the target, and a chip that passes over it (`plan_chip`)."""

    def __init__(self, target: TargetSpec = OPPONENT_GOAL, params: ChipParams = ChipParams(),
                 turn: TurnWithBallParams = TurnWithBallParams(), lateral_tolerance: float = 0.3,
                 max_angle: float = math.radians(8.0), name: str | None = None) -> None:
        super().__init__(name)
        self.target = target
        self.params = params
        self.turn = turn
        self.lateral_tolerance = lateral_tolerance
        self.max_angle = max_angle
        self.max_kick = params.max_speed

    def plan(self, s: Situation) -> KickPlan | None:
        t = resolve(self.target, s)
        start = s.mouth
        if not line_blockers(s, start, t):
            return None  # nothing to chip over
        v = plan_chip(s, start, t, self.params)
        return None if v is None else KickPlan("chip", v, t)


@dataclass(frozen=True)
class ChipShotParams:
    """A chip at the goal over the keeper (`plan_chip_shot`)."""

    elevation: float = math.radians(50.0)  # of the chip kicker
    min_speed: float = 3.0  # m/s of the kick tried ...
    max_speed: float = ROBOT.max_kick_speed
    speed_step: float = 0.05  # ... in these steps
    latency: float = 0.1  # s from the decision to the kick: the robot moves on meanwhile
    keeper_growth: float = 0.05  # m an opponent in front of the goal may move into the way
    post_margin: float = 0.2  # m inside the posts (and the ball) the ball crosses the goal line
    max_angle: float = math.radians(45.0)  # from the goal's axis: wider, the kick's errors miss the goal
    min_margin: float = 0.0  # m the worst of the clearances must leave (the keeper grown already)


@dataclass(frozen=True)
class ChipShot:
    speed: float  # m/s kick speed (the robot's own motion added by the kicker)
    margin: float  # m: the least clearance, over the obstacles' tops and under the crossbar


def _under_bar(mx: float, hx: float, vz: float, hl: float, bar_z: float, bar_r: float, t_land: float) -> float:
    """How far (m, in the vertical plane along x) a chip's ball passes under the crossbar, the
    least distance of its path from touching it; negative: it touches it or flies over;
    inf: it lands before it (it bounces in low)."""
    t0 = (hl - bar_r - mx) / hx  # the ball's centre comes within the bar's reach in x ...
    if t0 >= t_land:
        return math.inf
    t1 = (hl + bar_r - mx) / hx  # ... until it is past it
    t_axis = (hl - mx) / hx
    over = vz * t_axis - 0.5 * GRAVITY * t_axis * t_axis - bar_z
    if over >= 0.0:
        return -bar_r - over  # over the bar
    least = math.inf
    dt = (t1 - t0) / 4.0
    for k in range(5):
        t = t0 + dt * k
        if t >= t_land:
            break
        d = math.hypot(mx + hx * t - hl, vz * t - 0.5 * GRAVITY * t * t - bar_z)
        if d < least:
            least = d
    return least - bar_r


def plan_chip_shot(s: Situation, p: ChipShotParams = ChipShotParams(), heading: float | None = None) -> ChipShot | None:
    """The chip along the heading that best scores over the obstacles between ball and goal (the
    keeper first of all): a ballistic flight (no drag) from the mouth, the ball keeping the
    robot's motion, at every kick speed from `min_speed` to `max_speed`. A speed scores if the
    ball crosses the goal line inside the posts by `post_margin`, passes under the crossbar
    (`_under_bar`) and over every obstacle it comes within reach of on the way (its bottom
    above the robot's height; an opponent in front of the goal, the keeper, taken as standing
    on the way, as it steps along its line under a ball flying over it, grown by
    `keeper_growth`); one that lands in an obstacle's reach does not (it would bounce into it).
    A keeper not seen is assumed where keepers stand. The margin of a speed is its least
    clearance (m); of the speeds the one with the largest, None unless that reaches
    `min_margin`. With `heading`: the chip the robot would have turned to that heading where
    it stands, at rest.

    A chip beats the keeper where a flat shot cannot: the keeper cannot reach a ball above its
    height, and one that drops behind it under the bar is in. The window is narrow (a keeper
    0.6 m in front of its goal line, the ball 2.5-4 m out: some 0.1 m/s of kick speed drops in
    clean), the kicker's noise is as large (2 %), yet of 150 chips planned against a keeper
    standing 0.35-1.6 m out, kicked with that noise, 143 scored in the simulator (some after
    touching the keeper's top); against a keeper on its line there is none."""
    b = s.belief
    if heading is None:
        c, sn = math.cos(b.phi), math.sin(b.phi)
        mx, my = s.mouth
        vx, vy = b.vx, b.vy
    else:  # turned to `heading` on the spot, at rest
        c, sn = math.cos(heading), math.sin(heading)
        mx, my = b.x + ROBOT.mouth_distance * c, b.y + ROBOT.mouth_distance * sn
        vx = vy = 0.0
    mx, my = mx + vx * p.latency, my + vy * p.latency
    hl = FIELD.half_length
    x_line = hl + FIELD.line_width / 2.0 + BALL.radius  # the ball's centre beyond: in
    if x_line - mx < 0.5 or c < 0.3 or abs(math.atan2(my, hl - mx)) > p.max_angle:
        return None
    post = inside_posts(p.post_margin)
    # the crossbar: a cylinder along y over the goal line, which the ball must pass under
    bar_z = FIELD.goal_height + FIELD.post_radius - BALL.radius  # its axis, in the ball bottom's height
    bar_r = FIELD.post_radius + BALL.radius  # the ball's centre this close to its axis touches it
    top = ROBOT.height
    obstacles = list(s.obstacles)
    if not any(in_front_of_goal(ox, oy) for ox, oy, _ in obstacles):  # a keeper is assumed
        obstacles.append((*opponent_keeper(s), ROBOT.radius))
    ce, se = math.cos(p.elevation), math.sin(p.elevation)
    reaches = []
    way = (x_line - mx) / c  # along the heading to the goal line
    for ox, oy, r in obstacles:
        u = (ox - mx) * c + (oy - my) * sn
        if in_front_of_goal(ox, oy):
            # a keeper steps into the ball's way along its line: taken as standing on the way
            # (along the heading) at its distance, grown by what it may step towards the ball
            ox, oy, r = mx + u * c, my + u * sn, r + p.keeper_growth
        elif u < -r - 1.0 or u > way + r + 1.0 or abs((oy - my) * c - (ox - mx) * sn) > r + 1.0:
            continue  # nowhere near the flight (the robot's motion turns it by less than this)
        reaches.append((mx - ox, my - oy, (r + BALL.radius) ** 2))

    def margin_of(ks: float) -> float | None:
        """The least clearance of a kick of `ks`; None: it does not cross the goal line
        inside the posts, or lands before the bar with nothing to clear."""
        hx, hy, vz = ks * ce * c + vx, ks * ce * sn + vy, ks * se
        if hx < 0.5:
            return None
        t_line = (x_line - mx) / hx
        if abs(my + hy * t_line) > post:
            return None
        t_land = 2.0 * vz / GRAVITY
        margin = _under_bar(mx, hx, vz, hl, bar_z, bar_r, t_land)
        a = hx * hx + hy * hy
        for dx, dy, r2 in reaches:
            bb = dx * hx + dy * hy  # half the linear coefficient
            cc = dx * dx + dy * dy - r2
            disc = bb * bb - a * cc
            if disc <= 0.0:
                continue
            root = math.sqrt(disc)
            t_in, t_out = (-bb - root) / a, (-bb + root) / a
            if t_out <= 0.0 or t_in >= t_line:
                continue  # behind the ball, or beyond the goal line
            if t_in <= 0.0:
                return -math.inf  # in reach at the kick
            t_end = min(t_out, t_line)
            if t_end >= t_land:
                margin = min(margin, -top - (t_end - t_land))  # lands in its reach (graded)
                continue
            z = vz * t_in - 0.5 * GRAVITY * t_in * t_in  # the lower end of the crossing
            z_out = vz * t_end - 0.5 * GRAVITY * t_end * t_end
            if z_out < z:
                z = z_out
            if z - top < margin:
                margin = z - top
        return None if margin == math.inf else margin

    # coarse, then fine about the best: the margin rises with the speed while the ball clears
    # the keeper and falls once it comes too high to the bar
    best: ChipShot | None = None
    coarse = 5.0 * p.speed_step
    n = int(round((p.max_speed - p.min_speed) / coarse))
    for k in range(n + 1):
        ks = min(p.min_speed + k * coarse, p.max_speed)
        m = margin_of(ks)
        if m is not None and (best is None or m > best.margin):
            best = ChipShot(ks, m)
    if best is None:
        return None
    centre = best.speed
    for k in (-3, -2, -1, 1, 2, 3):
        ks = centre + k * p.speed_step
        if p.min_speed <= ks <= p.max_speed:
            m = margin_of(ks)
            if m is not None and m > best.margin:
                best = ChipShot(ks, m)
    return best if best.margin >= p.min_margin else None


# ----------------------------------------------------------------------------------------------
# shots
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ShootParams:
    max_distance: float = 9.0  # m from the goal centre
    kick_speed: float = ROBOT.max_kick_speed
    aims: tuple[float, ...] = (0.7, -0.7, 0.35, -0.35, 0.0)  # m: points on the goal line to aim at
    keeper_reaction: float = 0.3  # s the keeper needs to react ...
    keeper_accel: float = 3.0  # m/s^2 ... and then accelerates so
    keeper_radius: float = 0.6  # m in front of the goal where an unseen keeper is assumed
    # m: a keeper's own camera finds a ball about this far away (`beats_keeper`); of a ball kicked
    # from farther it knows only what its team-mates relay until the ball comes this close
    keeper_sight: float = 5.0
    min_margin: float = -0.3  # s: an aim the keeper reaches sooner than this is not shot at
    lateral_tolerance: float = 0.2  # m at the goal line by which the heading may miss the aim
    max_angle: float = math.radians(6.0)
    turn: TurnWithBallParams = field(default_factory=TurnWithBallParams)
    post_margin: float = 0.04  # m: the ball crosses the goal line at least this far inside a post


def inside_posts(margin: float = 0.0) -> float:
    """How far from the goal centre (|y|) the ball's centre may cross the opponent goal line
    to pass inside the posts by `margin`."""
    return FIELD.goal_width / 2.0 - BALL.radius - margin


def goal_line_crossing(s: Situation, speed: float) -> float | None:
    """Where a flat kick of `speed` now (from the mouth along the heading, the ball keeping the
    robot's motion) crosses the opponent goal line (y); None: it does not go towards it."""
    b = s.belief
    c, sn = math.cos(b.phi), math.sin(b.phi)
    mx, my = s.mouth
    vx, vy = speed * c + b.vx, speed * sn + b.vy
    dx = FIELD.half_length - mx
    if vx < 0.5 or dx <= 0.0:
        return None
    return my + vy / vx * dx


def in_front_of_goal(x: float, y: float) -> bool:
    """(x, y) is where a keeper stands: within 1.5 m of the opponent goal line, in front of the
    goal (0.8 m beyond either post at most)."""
    return x > FIELD.half_length - 1.5 and abs(y) < FIELD.goal_width / 2.0 + 0.8


def opponent_keeper(s: Situation, p: ShootParams = ShootParams()) -> Point:
    """The opponent keeper: an opponent in front of the opponent goal, else where keepers stand
    (on the line from the ball to the goal centre, `keeper_radius` out)."""
    hl = FIELD.half_length
    for ox, oy, _ in s.opponents:
        if in_front_of_goal(ox, oy):
            return (ox, oy)
    bx, by = s.mouth if s.ball_in_mouth else s.ball
    dx, dy = bx - hl, by
    d = math.hypot(dx, dy) or 1.0
    return (hl + dx / d * p.keeper_radius, dy / d * p.keeper_radius)


def beats_keeper(start: Point, aim: Point, speed: float, keeper: Point, p: ShootParams = ShootParams()) -> float:
    """Seconds by which a ball kicked from `start` towards `aim` at `speed` passes the keeper
    before it can get into the way; negative: the keeper gets there; -inf: straight at it."""
    ux, uy = aim[0] - start[0], aim[1] - start[1]
    n = math.hypot(ux, uy) or 1.0
    ux, uy = ux / n, uy / n
    rx, ry = keeper[0] - start[0], keeper[1] - start[1]
    along = rx * ux + ry * uy
    if along <= 0.0:
        return math.inf
    need = abs(ry * ux - rx * uy) - (ROBOT.radius + BALL.radius)
    if need <= 0.0:
        return -math.inf
    unseen = max(math.hypot(rx, ry) - p.keeper_sight, 0.0) / speed  # s before the keeper sees the ball itself
    return p.keeper_reaction + unseen + math.sqrt(2.0 * need / p.keeper_accel) - along / speed


def choose_goal_aim(s: Situation, p: ShootParams = ShootParams()) -> tuple[Point, float] | None:
    """Of the points `aims` on the opponent goal line, the one a shot from the ball passes the
    keeper by the widest margin (`beats_keeper`) with the line clear of the other obstacles; with
    the margin. None: no aim beats `min_margin` or the ball is farther than `max_distance`."""
    hl = FIELD.half_length
    start = s.mouth if s.ball_in_mouth else s.ball
    if math.hypot(hl - start[0], start[1]) > p.max_distance or start[0] > hl - 0.2:
        return None
    keeper = opponent_keeper(s, p)
    others = [o for o in s.obstacles if (o[0] - keeper[0]) ** 2 + (o[1] - keeper[1]) ** 2 > 0.09]
    best = None
    for ay in p.aims:
        aim = (hl, ay)
        if line_blockers(s, start, aim, obstacles=others):
            continue
        m = beats_keeper(start, aim, p.kick_speed, keeper, p)
        if m >= p.min_margin and (best is None or m > best[1]):
            best = (aim, m)
    return best


class Shoot(_Kick):
    """Shoot at the goal's free corner: the aim `choose_goal_aim` picks (away from the keeper,
    past the obstacles); turns with the ball until aimed, then a flat kick at `kick_speed`.

    It kicks once the heading is within the aim tolerance and the ball, kicked now (keeping the
    robot's motion), crosses the goal line inside the posts by `post_margin`
    (`goal_line_crossing`): the tolerance alone (0.2 m about aims 0.7 m out) let shots from the
    side meet the post; in the finish drill (seed 0) five of ten shots at the open corner went
    out. The aims stay where they are: aims clipped nearer to the keeper were stopped more often.

    invocation and commitment: pose known, ball in the mouth, within `max_distance` of the goal,
    an aim that beats the keeper."""

    def __init__(self, params: ShootParams = ShootParams(), name: str | None = None) -> None:
        super().__init__(name)
        self.params = params
        self.turn = params.turn
        self.lateral_tolerance = params.lateral_tolerance
        self.max_angle = params.max_angle
        self.max_kick = params.kick_speed
        self.dose_motion = False  # a shot goes at full speed

    def plan(self, s: Situation) -> KickPlan | None:
        a = choose_goal_aim(s, self.params)
        if a is None:
            return None
        return KickPlan("flat", self.params.kick_speed, a[0])

    def ready(self, s: Situation, plan: KickPlan) -> bool:
        if not super().ready(s, plan):
            return False
        yc = goal_line_crossing(s, plan.speed)
        return yc is not None and abs(yc) <= inside_posts(self.params.post_margin)
