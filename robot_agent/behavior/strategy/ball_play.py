"""Playing the ball: what the captain (the robot with the ball in its mouth) does with it, and
how the field players get the ball. Leaves built on the skills of
`robot_agent.behavior.skills`, with the strategy's conditions.

With the ball (``Captain``, highest priority first):

==========================  ================================================  ======================
behaviour                   invocation                                        commitment
==========================  ================================================  ======================
ClearBall                   ball in the mouth in the own danger zone, a       ball in the mouth
                            free way forward
ChipOverKeeper              ball in the mouth near the goal, a chip of the    the same
                            heading now that drops in behind the keeper
ShootNow (`attack`)         ball in the mouth, the heading and motion score   the same
                            a flat shot past the keeper
TurnToChip                  ball in the mouth near the goal, a chip now or    the same
                            once turned to face the goal centre
ShootAtOpenCorner           ball in the mouth, within shot reach, an aim the  the same
                            keeper cannot reach in time on a clear line
DribbleOnFreeWay            ball in the mouth, nobody presses it nor stands   the same, with a
                            in the way ahead (the dribble point not reached)  shorter way ahead
ShootAtGoal                 ball in the mouth, within reach of the goal, an   the same
                            aim that beats the keeper on a clear line
PlayPass (sequence)         AnnouncePass can be invoked                       eq. (11)
  AnnouncePass              ball in the mouth, a better placed team-mate on   false (one cycle:
                            a clear line (pass readiness)                     it announces)
  KickPass                  ball in the mouth, the pass still possible        the same
EscapePressure              ball in the mouth, pressed or held too long       ball in the mouth
                            without progress, a free way forward
DribbleTowardsGoal          ball in the mouth, the dribble point not reached  not within half of it
TurnToGoalWithBall          ball in the mouth, not facing the goal aim        the same (hysteresis)
KickBallForward             ball in the mouth                                 the same
==========================  ================================================  ======================

Getting the ball (besides `attack`): ``InterceptRollingBall`` (a rolling ball, met where the
robot can reach it in time, facing it; the receiver of a pass uses it), ``GetBall`` (round the
ball to behind it, facing the goal aim; the goalkeeper and the pressing supporter use it).
"""

from __future__ import annotations

import math
from dataclasses import replace

from robot_agent.behavior.framework import SequenceArbitrator, Stage
from robot_agent.behavior.skills import (
    ApproachBall,
    ApproachParams,
    Dribble,
    InterceptBall,
    InterceptParams,
    Pass,
    PassParams,
    Shoot,
    ShootParams,
    TurnWithBall,
    TurnWithBallParams,
    choose_goal_aim,
    turn_with_ball_command,
)
from robot_agent.behavior.skills.kicks import ChipShot, ChipShotParams, KickPlan, plan_chip_shot, plan_pass
from robot_agent.behavior.skills.situation import Point, wrap
from robot_agent.behavior.strategy.common import HARD_X, Play, clear_direction, clear_kick, dosed_kick, free_direction, kick_command
from robot_agent.behavior.strategy.situation import PlaySituation
from robot_agent.behavior.strategy.team import PASS_OFF, pass_message
from robot_agent.interfaces import DriveCommand
from shared.geometry import FIELD, ROBOT

__all__ = [
    "ChipOverKeeper",
    "ClearBall",
    "DribbleOnFreeWay",
    "DribbleTowardsGoal",
    "EscapePressure",
    "GetBall",
    "InterceptRollingBall",
    "KickBallForward",
    "PassPlan",
    "PlayPass",
    "ShootAtGoal",
    "ShootAtOpenCorner",
    "TurnToGoalWithBall",
    "choose_receiver",
    "in_danger_zone",
]

_HL, _HW = FIELD.half_length, FIELD.half_width
_SHOOT = ShootParams(max_distance=10.0, min_margin=0.1)  # as `attack.shot_ok` at full aggressiveness
_SCRAMBLE = ShootParams(max_distance=10.0, min_margin=-0.8)


def in_danger_zone(s: PlaySituation, x: float, y: float) -> bool:
    """(x, y) is in front of the own goal, near the penalty area."""
    p = s.params
    return x < -_HL + p.clear_depth and abs(y) < p.clear_half_width


# ----------------------------------------------------------------------------------------------
# with the ball
# ----------------------------------------------------------------------------------------------


CHIP_REACH = 5.5  # m from the goal centre: a chip at the kicker's 7 m/s lands 4.9 m away
CHIP_MAX_OMEGA = 0.5  # rad/s: turning faster, the heading at the kick is not the one planned
CHIP_MAX_SPEED = 1.5  # m/s: faster, the errors of the own motion's belief miss the window
_CHIP_TURN = TurnWithBallParams(omega=2.0, alpha=4.0)


class ChipOverKeeper(Play):
    """With the ball in the mouth a few metres in front of the goal: chip it over the keeper so
    that it drops behind it under the crossbar (`plan_chip_shot`). A keeper cannot reach a ball
    above its height: where a flat shot from close in meets the keeper on its line, the chip
    goes in (the finish drill, seed 1: 9 of 12 chips scored, 9 of some 25 `ShootNow` shots). It
    kicks as soon as the heading and motion chip the ball in: neither turning
    (`CHIP_MAX_OMEGA`) nor driving fast (`CHIP_MAX_SPEED`), as the ball leaves along the
    heading with the robot's motion, which the plan takes from the belief.

    `turn` False (``ChipOverKeeper``): invocation and commitment: pose known, ball in the mouth
    within `CHIP_REACH` of the goal centre, a chip of the heading and motion now that scores.
    `turn` True (``TurnToChip``): or one once turned on the spot to face the goal centre; until
    the chip of the moment scores it turns with the ball (towards the goal centre). The plans
    are made once a cycle, shared by both."""

    def __init__(self, turn: bool = False, params: ChipShotParams = ChipShotParams(), name: str | None = None) -> None:
        super().__init__(name)
        self.turn = turn
        self.params = params

    def plan(self, s: PlaySituation) -> ChipShot | None:
        """The chip of the heading and motion now (None: none scores, or turning, or fast)."""
        return s.once(("_chip_now", self.params), self._plan_now, s, self.params)

    @staticmethod
    def _plan_now(s: PlaySituation, p: ChipShotParams) -> ChipShot | None:
        b = s.belief
        if not _chip_near(s) or abs(b.omega) >= CHIP_MAX_OMEGA or math.hypot(b.vx, b.vy) >= CHIP_MAX_SPEED:
            return None
        return plan_chip_shot(s, p)

    def turned_plan(self, s: PlaySituation) -> ChipShot | None:
        """The chip once turned to the goal centre at rest."""
        return s.once(("_chip_turned", self.params), self._plan_turned, s, self.params)

    @staticmethod
    def _plan_turned(s: PlaySituation, p: ChipShotParams) -> ChipShot | None:
        return plan_chip_shot(s, p, heading=s.direction_to(_HL, 0.0)) if _chip_near(s) else None

    def invocation(self, s: PlaySituation) -> bool:
        return self.plan(s) is not None or (self.turn and self.turned_plan(s) is not None)

    def output(self, s: PlaySituation) -> DriveCommand:
        plan = self.plan(s)
        if plan is not None:
            return kick_command(s, "chip", plan.speed)
        return turn_with_ball_command(s, s.direction_to(_HL, 0.0), _CHIP_TURN)


def _chip_near(s: PlaySituation) -> bool:
    return s.pose_known and s.ball_in_mouth and s.goal_distance < CHIP_REACH


KEEP_AIM_MARGIN = 0.1  # s: the aim chosen is kept while a shot at it beats the keeper by this less


class ShootAtGoal(Shoot):
    """A shot at the goal's free corner (the `Shoot` skill) from within `shoot_distance` (farther
    the more aggressive the team), scrambling closer than `scramble_distance`, or pressed closer
    than `pressed_shot_distance` (an aim the keeper may just reach is still taken: better a shot
    than the ball lost). The plan is made once a cycle.

    The aim chosen as it gains control is kept while the line to it stays clear and a shot at it
    still passes the keeper by `KEEP_AIM_MARGIN` less than it had to: turning with the ball to a
    corner takes half a second and more, in which the margin of the moment wavers about the
    threshold as the robot, the ball and the keeper move. Without the memory, in a traced game
    (session 28) 9 turns to the open corner and 21 of 25 turns to shoot ended without the shot:
    they lost the aim for a cycle before the heading was on it, or turned towards the other
    corner and back."""

    def __init__(self, name: str | None = None) -> None:
        super().__init__(_SHOOT, name)
        self._memo: tuple[PlaySituation | None, KickPlan | None] = (None, None)
        self.kept: Point | None = None  # the aim, while active

    def plan(self, s: PlaySituation) -> KickPlan | None:  # type: ignore[override]
        if self._memo[0] is s:
            return self._memo[1]
        a = None
        if s.ball_in_mouth and s.goal_distance <= self._reach(s):
            p = self._aim_params(s)
            if p is not None:
                a = self._kept_aim(s, p) if self.kept is not None else None
                if a is None:
                    a = choose_goal_aim(s, p)
        plan = KickPlan("flat", s.team.kick_speed, a[0]) if a is not None else None
        self._memo = (s, plan)
        return plan

    def _kept_aim(self, s: PlaySituation, p: ShootParams) -> tuple | None:
        """The kept aim with its margin, as `choose_goal_aim` judges it alone, asking
        `KEEP_AIM_MARGIN` less."""
        assert self.kept is not None
        return choose_goal_aim(s, replace(p, aims=(self.kept[1],), min_margin=p.min_margin - KEEP_AIM_MARGIN))

    def gain_control(self, s: PlaySituation) -> None:
        plan = self.plan(s)
        self.kept = plan.aim if plan is not None else None

    def lose_control(self, s: PlaySituation) -> None:
        self.kept = None

    @staticmethod
    def _reach(s: PlaySituation) -> float:
        """How far from the goal the team shoots: farther the more aggressive it is."""
        p = s.params
        return p.shoot_distance + (p.aggressive_shoot_distance - p.shoot_distance) * s.team.aggressiveness

    def _aim_params(self, s: PlaySituation) -> ShootParams | None:
        """How the aim is chosen (`choose_goal_aim`), with the ball in the mouth within reach."""
        p = s.params
        close = s.goal_distance < p.scramble_distance or (s.pressed and s.goal_distance < p.pressed_shot_distance)
        return _SCRAMBLE if close else self.params

    def output(self, s: PlaySituation) -> DriveCommand:
        cmd = super().output(s)
        return kick_command(s, cmd.kick, cmd.kick_speed) if cmd.kick != "none" else cmd


_OPEN_CORNER = ShootParams(max_distance=10.0, min_margin=0.05)


class ShootAtOpenCorner(ShootAtGoal):
    """A free corner of the goal from farther out: an aim the keeper cannot reach in time
    (`beats_keeper` by `_OPEN_CORNER.min_margin`) on a clear line, within the team's shot reach:
    turn with the ball and shoot at once rather than dribble on (the simple play shoots as soon
    as it can; every metre dribbled lets the defenders close the corner). The aim is kept as
    `ShootAtGoal` keeps it."""

    def _aim_params(self, s: PlaySituation) -> ShootParams | None:
        return _OPEN_CORNER if s.mouth[0] < _HL - 0.5 else None


OPPONENT_SPEED = 2.0  # m/s an opponent makes on average going for a passed ball ...
OPPONENT_REACTION = 0.4  # s ... after this long (seeing the kick)
MARKED = 1.2  # m (plus the radius): an opponent this close to a team-mate marks it


def pass_margin(s: PlaySituation, start: Point, end: Point, arrive: float = 1.2) -> float:
    """How much sooner the ball of a pass from `start` to `end` (a flat kick dosed to arrive at
    `arrive` m/s, slowing by rolling friction) passes the opponents than they can get into its way,
    the least over the opponents beside the way (s; negative: one gets there first; inf: none
    ahead of `start`): for each, the ball's time to the nearest point of the way against the
    opponent's (`OPPONENT_REACTION`, then `OPPONENT_SPEED`, reaching with its body)."""
    x0, y0 = start
    dx, dy = end[0] - x0, end[1] - y0
    ln = math.hypot(dx, dy)
    if ln < 1e-6:
        return math.inf
    ux, uy = dx / ln, dy / ln
    decel = s.params.rolling_decel
    v0 = math.sqrt(arrive**2 + 2.0 * decel * ln)
    reach = ROBOT.radius + 0.11
    least = math.inf
    for ox, oy, r in s.opponents:
        along = (ox - x0) * ux + (oy - y0) * uy
        if along <= 0.0:
            continue
        along = min(along, ln)
        side = math.hypot(x0 + ux * along - ox, y0 + uy * along - oy)
        disc = v0 * v0 - 2.0 * decel * along
        t_ball = (v0 - math.sqrt(max(disc, 0.0))) / decel
        t_opp = OPPONENT_REACTION + max(side - reach, 0.0) / OPPONENT_SPEED
        least = min(least, t_opp - t_ball)
    return least


def pass_interceptable(s: PlaySituation, start: Point, end: Point, arrive: float = 1.2) -> bool:
    """Whether an opponent can get into the way of a pass from `start` to `end` before the ball
    passes (`pass_margin` below zero). Only a clear line is too little: most passes were lost
    to opponents that stepped into them."""
    return pass_margin(s, start, end, arrive) < 0.0


def choose_receiver(s: PlaySituation) -> tuple[int, Point] | None:
    """The team-mate to pass to, once a cycle (cached in the situation): a field player
    `pass_min_distance`..`pass_max_distance` away on a clear line, unmarked (no opponent within
    `MARKED`) and out of the opponents' reach on the way (`pass_interceptable`), and closer to
    the opponent goal than the captain by `pass_gain` (more the less ready the team is to pass:
    none at readiness 0); of those the one nearest to the goal."""
    return s.once("_receiver", _find_receiver, s)


def _find_receiver(s: PlaySituation) -> tuple[int, Point] | None:
    out = None
    ready = s.team.pass_readiness
    if ready > 0.0 and s.ball_in_mouth:
        p = s.params
        start = s.mouth
        gain = p.pass_gain * (1.5 - ready) / 1.0 if ready < 1.0 else 0.5 * p.pass_gain
        mine = s.goal_distance
        best = None
        for m in s.field_mates:
            d = math.hypot(m.x - start[0], m.y - start[1])
            if not p.pass_min_distance <= d <= p.pass_max_distance or m.age > 1.0:
                continue
            theirs = math.hypot(_HL - m.x, m.y)
            if theirs > mine - gain:
                continue
            if any((ox - m.x) ** 2 + (oy - m.y) ** 2 < (MARKED + r) ** 2 for ox, oy, r in s.opponents):
                continue  # marked
            if not s.clear_line(start, (m.x, m.y), end_margin=0.6) or pass_interceptable(s, start, (m.x, m.y)):
                continue
            if best is None or theirs < best[0]:
                best = (theirs, m.number, (m.x, m.y))
        if best is not None:
            out = (best[1], best[2])
    return out


class PassPlan:
    """The memory a `PlayPass` sequence shares between its stages: to whom, where, kicked."""

    def __init__(self) -> None:
        self.receiver: int | None = None
        self.point: Point | None = None
        self.kicked = False

    def reset(self) -> None:
        self.receiver, self.point, self.kicked = None, None, False


class AnnouncePass(Play):
    """The captain announces a pass (paper 5.2): it chooses the receiver (`choose_receiver`) and
    tells the team (``pass <receiver> <x> <y>`` to all) as it gains control; its output turns
    with the ball towards the receiver. A one-cycle stage (commitment false): the kick follows.

    invocation: ball in the mouth and a receiver."""

    def __init__(self, plan: PassPlan, name: str | None = None) -> None:
        super().__init__(name)
        self.plan = plan

    def invocation(self, s: PlaySituation) -> bool:
        return s.pose_known and s.ball_in_mouth and choose_receiver(s) is not None

    def commitment(self, s: PlaySituation) -> bool:
        return False

    def gain_control(self, s: PlaySituation) -> None:
        r = choose_receiver(s)
        assert r is not None  # inside the domain
        self.plan.receiver, self.plan.point = r
        self.plan.kicked = False
        s.context.outbox.append(("all", pass_message(r[0], r[1][0], r[1][1])))

    def output(self, s: PlaySituation) -> DriveCommand:
        pt = self.plan.point or s.opponent_goal
        return turn_with_ball_command(s, s.direction_to(*pt))


class KickPass(Pass):
    """The pass itself (the `Pass` skill: turn with the ball, then a flat kick dosed by the
    distance, or a chip over an obstacle) to the announced point.

    invocation and commitment: ball in the mouth and a pass to the point possible."""

    def __init__(self, plan: PassPlan, name: str | None = None) -> None:
        super().__init__(target=lambda s: plan.point or s.opponent_goal, params=PassParams(max_distance=8.0), name=name)
        self.pass_plan = plan
        self._memo: tuple[PlaySituation | None, KickPlan | None] = (None, None)

    def plan(self, s: PlaySituation) -> KickPlan | None:  # type: ignore[override]
        if self._memo[0] is s:
            return self._memo[1]
        pt = self.pass_plan.point
        plan = None if pt is None or not s.ball_in_mouth else plan_pass(s, pt, self.params)
        self._memo = (s, plan)
        return plan

    def output(self, s: PlaySituation) -> DriveCommand:
        cmd = super().output(s)
        if cmd.kick != "none":
            self.pass_plan.kicked = True
            return kick_command(s, cmd.kick, cmd.kick_speed)
        return cmd


class PlayPass(SequenceArbitrator[PlaySituation, DriveCommand]):
    """AnnouncePass, then KickPass. When the sequence ends without the kick (the captain lost
    the ball, or something of higher priority came), it calls the pass off (``pass_off``)."""

    def __init__(self, name: str = "PlayPass") -> None:
        self.pass_plan = PassPlan()
        super().__init__([Stage(AnnouncePass(self.pass_plan, "AnnouncePass")), Stage(KickPass(self.pass_plan, "KickPass"))], name)

    def lose_control(self, s: PlaySituation) -> None:
        super().lose_control(s)
        if self.pass_plan.receiver is not None and not self.pass_plan.kicked:
            s.context.outbox.append(("all", PASS_OFF))
        self.pass_plan.reset()


class _KickWithBall(Play):
    """Turn with the ball to a direction chosen when it gains control (kept while active) and
    kick once aimed. Subclasses give `wants(s)` and `direction(s)` -> (heading, speed) | None
    (a negative speed: a hard clearance, `clear_kick`)."""

    tolerance = math.radians(10.0)
    hard = False  # a clearance: kicked hard (`clear_kick`), not dosed to stay on the field

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name)
        self.choice: tuple[float, float] | None = None

    def wants(self, s: PlaySituation) -> bool:
        raise NotImplementedError

    def direction(self, s: PlaySituation) -> tuple[float, float] | None:
        raise NotImplementedError

    def invocation(self, s: PlaySituation) -> bool:
        return s.pose_known and s.ball_in_mouth and self.wants(s) and self._direction(s) is not None

    def commitment(self, s: PlaySituation) -> bool:
        return s.pose_known and s.ball_in_mouth

    def _direction(self, s: PlaySituation) -> tuple[float, float] | None:
        return s.once("_dir_" + self.name, self.direction, s)

    def gain_control(self, s: PlaySituation) -> None:
        self.choice = self._direction(s)

    def lose_control(self, s: PlaySituation) -> None:
        self.choice = None

    def output(self, s: PlaySituation) -> DriveCommand:
        heading, speed = self.choice if self.choice is not None else (s.heading, s.params.forward_kick_speed)
        if abs(wrap(heading - s.heading)) < self.tolerance and abs(s.belief.omega) < 1.2:
            if self.hard or speed < 0.0:  # a clearance (a negative speed: this one hard)
                return kick_command(s, "flat", clear_kick(s, heading, s.params.clear_kick_speed if speed < 0.0 else speed))
            return kick_command(s, "flat", dosed_kick(s, heading, speed))
        return turn_with_ball_command(s, heading)


class ClearBall(_KickWithBall):
    """In the own danger zone: play the ball far up the field past the opponents, hard, so that
    it goes out (if at all) in the opponent half (`clear_direction`)."""

    tolerance = math.radians(15.0)
    hard = True

    def wants(self, s: PlaySituation) -> bool:
        return in_danger_zone(s, *s.mouth)

    def direction(self, s: PlaySituation) -> tuple[float, float] | None:
        mx, my = s.mouth
        a = clear_direction(s, mx, my, s.heading)
        if a is None:
            free = free_direction(s, mx, my, 0.0, s.heading)
            if free is None:  # up the field, to the side where it is
                a = math.atan2(math.copysign(_HW - 1.5, my if abs(my) > 0.3 else 1.0) - my, 6.0)
            else:
                a = free[0]
        return (a, s.params.clear_kick_speed)


class EscapePressure(_KickWithBall):
    """Pressed by an opponent (or held for `hold_time` with an obstacle ahead): turn with the ball
    to a free way forward that passes the opponents out of their reach (`free_direction` with a
    block margin) and play it there, dosed to stay on the field; deep in the own half (short of
    `HARD_X`) hard and far up the field (`clear_direction`). Memory: since when the robot holds
    the ball (updated in `transition`)."""

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name)
        self.held_since: float | None = None

    def transition(self, s: PlaySituation) -> None:
        if s.ball_in_mouth:
            if self.held_since is None:
                self.held_since = s.time
        else:
            self.held_since = None

    def wants(self, s: PlaySituation) -> bool:
        if s.pressed and _opponent_ahead(s, 1.2):
            return True
        held = self.held_since is not None and s.time - self.held_since > s.params.hold_time
        return held and _opponent_ahead(s, s.params.blocked_distance)

    def direction(self, s: PlaySituation) -> tuple[float, float] | None:
        mx, my = s.mouth
        if mx < HARD_X:
            a = clear_direction(s, mx, my, s.heading)
            if a is not None:
                return (a, -1.0)
        aim = s.goal_aim
        base = math.atan2(aim[1] - my, aim[0] - mx)
        free = free_direction(s, mx, my, base, s.heading, block=(s.params.forward_kick_speed, 0.0))
        if free is None:
            return None
        return (free[0], min(free[1], s.params.forward_kick_speed))


def _opponent_ahead(s: PlaySituation, reach: float) -> bool:
    """An obstacle within `reach` in front of the robot (in the way of its dribbling)."""
    b = s.belief
    c, sn = math.cos(b.phi), math.sin(b.phi)
    for ox, oy, r in s.obstacles:
        fx, fy = c * (ox - b.x) + sn * (oy - b.y), -sn * (ox - b.x) + c * (oy - b.y)
        if 0.0 < fx < reach + r + ROBOT.radius and abs(fy) < r + ROBOT.radius + 0.15:
            return True
    return False


def dribble_point(s: PlaySituation) -> Point:
    """Where the captain dribbles: a place in front of the goal to shoot from, then the aim."""
    p = s.params
    b = s.belief
    if b.x < p.dribble_to_x - 0.5:
        return (p.dribble_to_x, 0.3 * b.y)
    return s.goal_aim


class DribbleTowardsGoal(Dribble):
    """Dribble (the `Dribble` skill: forward only, gently) towards a place in front of the goal
    to shoot from (`dribble_point`); a shot interrupts it as soon as one opens (priority)."""

    def __init__(self, name: str | None = None) -> None:
        super().__init__(dribble_point, name=name)


FREE_AHEAD = 1.5  # m: no opponent this far ahead (and none pressing): the way is free ...
FREE_AHEAD_KEEP = 1.0  # m: ... and stays free while none is this close ahead


def way_free(s: PlaySituation, reach: float) -> bool:
    """Nobody presses the captain (`pressed`) and no opponent stands within `reach` in the lane
    of its way to the dribble point (team-mates step out of the way)."""
    if s.pressed:
        return False
    b = s.belief
    px, py = dribble_point(s)
    a = math.atan2(py - b.y, px - b.x)
    c, sn = math.cos(a), math.sin(a)
    for ox, oy, r in s.opponents:
        fx, fy = c * (ox - b.x) + sn * (oy - b.y), -sn * (ox - b.x) + c * (oy - b.y)
        if 0.0 < fx < reach + r + ROBOT.radius and abs(fy) < r + ROBOT.radius + 0.15:
            return False
    return True


class DribbleOnFreeWay(Dribble):
    """Nobody blocks the captain: dribble on towards a place in front of the goal to shoot
    from (`dribble_point`), rather than pass or shoot from far (as the simple play does: a shot
    on the way, `ShootNow`, interrupts it as soon as the heading scores)."""

    def __init__(self, name: str | None = None) -> None:
        super().__init__(dribble_point, name=name)

    def invocation(self, s: PlaySituation) -> bool:  # type: ignore[override]
        return super().invocation(s) and way_free(s, FREE_AHEAD)

    def commitment(self, s: PlaySituation) -> bool:  # type: ignore[override]
        return super().commitment(s) and way_free(s, FREE_AHEAD_KEEP)


class TurnToGoalWithBall(TurnWithBall):
    """At the dribble point without a shot: turn with the ball to face the goal aim."""

    def __init__(self, name: str | None = None) -> None:
        super().__init__(point=lambda s: s.goal_aim, name=name)


class KickBallForward(Play):
    """The last resort with the ball: kick it along the heading, dosed to stay on the field.

    invocation and commitment: ball in the mouth."""

    def invocation(self, s: PlaySituation) -> bool:
        return s.pose_known and s.ball_in_mouth

    def output(self, s: PlaySituation) -> DriveCommand:
        return kick_command(s, "flat", dosed_kick(s, s.heading, s.params.forward_kick_speed))


# ----------------------------------------------------------------------------------------------
# getting the ball
# ----------------------------------------------------------------------------------------------


class GetBall(ApproachBall):
    """Go round the ball to behind it and take it facing the goal aim (the `ApproachBall`
    skill). `applies(s)` narrows the domain (default: always)."""

    def __init__(self, params: ApproachParams, name: str | None = None) -> None:
        super().__init__(target=lambda s: s.goal_aim, params=params, name=name)

    def applies(self, s: PlaySituation) -> bool:
        return True

    def invocation(self, s: PlaySituation) -> bool:
        return s.pose_known and s.ball_known and not s.ball_in_mouth and self.applies(s)


class InterceptRollingBall(InterceptBall):
    """Meet a rolling ball where the robot can reach it in time, facing it (the `InterceptBall`
    skill); not a ball a team-mate dribbles. `applies(s)` narrows the domain."""

    def __init__(self, params: InterceptParams, name: str | None = None) -> None:
        super().__init__(params, name)

    def applies(self, s: PlaySituation) -> bool:
        return s.mate_with_ball is None

    def invocation(self, s: PlaySituation) -> bool:
        return super().invocation(s) and self.applies(s)

    def commitment(self, s: PlaySituation) -> bool:
        return super().commitment(s) and self.applies(s)

