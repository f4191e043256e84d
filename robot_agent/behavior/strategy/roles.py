"""Normal play: the role subtrees (paper 5.2: "every robot is assigned with a role that specifies
its behavior"), the captain's subtree and the receiver of a pass.

Each role subtree is a `Guarded` priority arbitrator whose guard is the role the coach assigned
(`GameContext.role`), so a role change is followed in the cycle it arrives. The positions are
those of `formation`; the ball play that of `ball_play`; the 5.3 behaviours those of
`perception`.
"""

from __future__ import annotations

import math

from robot_agent.behavior.skills import ApproachParams, InterceptParams, MotionParams, drive, mark_point
from robot_agent.behavior.skills.defence import MarkParams
from robot_agent.behavior.skills.situation import Point, clip
from robot_agent.behavior.strategy.attack import (
    ApproachMemory,
    ClearOnContact,
    CrossFromGoalLine,
    KickPastOpponent,
    LayOffToScorer,
    ShootNow,
    ShootOnContact,
    TakeBallToGoal,
)
from robot_agent.behavior.strategy.ball_play import (
    ChipOverKeeper,
    ClearBall,
    DribbleOnFreeWay,
    DribbleTowardsGoal,
    EscapePressure,
    GetBall,
    InterceptRollingBall,
    KickBallForward,
    PlayPass,
    ShootAtGoal,
    ShootAtOpenCorner,
    TurnToGoalWithBall,
)
from robot_agent.behavior.strategy.common import Guarded, Play, Position, keep_outside, opponent_nearest_own_goal
from robot_agent.behavior.strategy.formation import block_place, keeper_place, offer_place, support_place
from robot_agent.behavior.strategy.perception import FaceBallForStereo, ScanForBall, SpreadOut
from robot_agent.behavior.strategy.situation import PlaySituation
from robot_agent.behavior.strategy.params import StrategyParams
from robot_agent.interfaces import DriveCommand
from shared.geometry import FIELD, ROBOT

__all__ = ["make_normal_play"]

_HL, _HW = FIELD.half_length, FIELD.half_width
DEFENDER_ROLES = ("defender_left", "defender_right", "defender")


# ----------------------------------------------------------------------------------------------
# the goalkeeper
# ----------------------------------------------------------------------------------------------


class KeepGoal(Position):
    """On the arc in front of the own goal, on the way to the ball, facing it."""

    keeper = True
    avoid_ball = False

    def applies(self, s: PlaySituation) -> bool:
        return s.ball_known

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        bx, by = s.ball
        x, y = keeper_place(s, bx, by)
        return (x, y, s.face(bx, by))


class SaveShot(Position):
    """A ball rolling towards the own goal mouth: to where it crosses the keeper's line, facing
    it. invocation: the ball, slowing down on the carpet (`rolling_decel`), still reaches the
    keeper's line and crosses it in front of the goal (a slow ball from far away too: on the
    line to the ball the keeper would cover the goal centre, not the post it rolls to). Any ball
    heading for the goal line counts, however slowly it comes nearer in x: one rolling across
    the goal from the side near the goal line (little x velocity) goes in at the far post while
    the keeper stands at the near one. A ball already between the keeper's line and the goal
    line is met where it crosses the line `SaveShot.LAST_LINE` in front of the goal line. A ball
    coming at the goal line at `WIDE_CHECK_VX` or faster that crosses it more than `WIDE_MARGIN`
    beyond a post misses the goal and is let pass (met at the keeper's line it was deflected in).

    commitment: the same, or a crossing was predicted within the last `HOLD_S` and the ball
    still comes nearer: the belief's velocity of a fast ball is noisy, and a save that flickered
    off for a cycle sent the keeper back towards its place on the arc, away from the post the
    ball was going to. Meanwhile it goes on to the last crossing predicted."""

    keeper = True
    avoid_ball = False
    MIN_SPEED = 0.25  # m/s: slower, the belief's velocity is noise
    MIN_VX = -0.05  # m/s: the ball must come nearer to the goal line
    LAST_LINE = ROBOT.radius + 0.05  # m in front of the goal line
    HOLD_S = 0.4  # s a predicted crossing is kept while the ball comes nearer
    # m beyond a post (its radius, the ball's and the belief's error) where the ball may still
    # cross the goal line and count as going in
    WIDE_MARGIN = 0.35
    WIDE_CHECK_VX = 0.8  # m/s towards the goal line at least, for a ball to be judged wide

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name)
        self._last: tuple[float, Point] | None = None  # (time, crossing) of the last prediction

    def _crossing(self, s: PlaySituation) -> Point | None:
        return s.once("_save_crossing", self._compute, s)

    def transition(self, s: PlaySituation) -> None:
        c = self._crossing(s)
        if c is not None:
            self._last = (s.time, c)

    def _held(self, s: PlaySituation) -> Point | None:
        """The last crossing predicted, while it is recent and the ball still comes nearer."""
        if self._last is None or s.time - self._last[0] > self.HOLD_S or not s.ball_known or s.belief.ball.vx > self.MIN_VX:
            return None
        return self._last[1]

    def commitment(self, s: PlaySituation) -> bool:
        return s.pose_known and (self._crossing(s) is not None or self._held(s) is not None)

    @classmethod
    def _compute(cls, s: PlaySituation) -> Point | None:
        """(x, y) where the ball crosses the keeper's line (or the last line), or None."""
        if not s.ball_known:
            return None
        ball = s.belief.ball
        if ball.vx > cls.MIN_VX:
            return None
        v = math.hypot(ball.vx, ball.vy)
        if v < cls.MIN_SPEED:
            return None
        line_x = -_HL + s.params.keeper_radius
        if ball.x < line_x:
            line_x = -_HL + cls.LAST_LINE
        dx = line_x - ball.x
        if dx > 0.0:
            return None  # behind the last line already
        way = dx * v / ball.vx  # along the ball's path to the line
        if v * v < 2.0 * s.params.rolling_decel * way:
            return None  # stops short of the line
        y = ball.y + ball.vy / ball.vx * dx
        if abs(y) >= FIELD.goal_width / 2.0 + 0.5:
            return None
        # a ball that misses the goal is not saved: one coming steeply across the goal mouth may
        # cross the keeper's line in front of the goal and the goal line wide of the far post; a
        # keeper that went for it there deflected it in (a tournament goal; 7 of 300 such balls
        # in a drill). Only where the ball comes at the goal line fast enough for its crossing
        # to be told: one rolling across the mouth with little x velocity may go in anywhere
        if -ball.vx >= cls.WIDE_CHECK_VX and abs(s.own_goal_line_y) >= FIELD.goal_width / 2.0 + cls.WIDE_MARGIN:  # type: ignore[arg-type]
            return None
        return (line_x, y)

    def applies(self, s: PlaySituation) -> bool:
        return self._crossing(s) is not None

    def motion(self, s: PlaySituation) -> MotionParams:
        return s.params.save_motion

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        c = self._crossing(s) or self._held(s)
        x, y = c if c is not None else (-_HL + s.params.keeper_radius, 0.0)
        bx, by = s.ball
        half = FIELD.goal_width / 2.0
        return (x, clip(y, -half, half), s.face(bx, by))


class KeeperClearsBall(GetBall):
    """A slow ball close to the keeper, on the field side of it, in front of the goal: get it
    (then the keeper's `ClearBall` plays it away)."""

    def applies(self, s: PlaySituation) -> bool:
        bx, by = s.ball
        return (s.ball_distance < s.params.keeper_clear_distance and s.ball_speed < 1.0
                and -_HL + 0.2 < bx < -_HL + FIELD.penalty_area_depth and bx > s.belief.x + 0.1)


def make_goalkeeper(p: StrategyParams) -> Play:
    approach = ApproachParams(motion=p.keeper_motion, dribbler_distance=1.5)
    return Guarded(lambda s: s.role == "goalkeeper", [
        ClearBall("KeeperClearBall"),
        KickBallForward("KeeperKicksAway"),
        SaveShot("SaveShot"),
        KeeperClearsBall(approach, "KeeperGetsBall"),
        FaceBallForStereo("FaceBallForStereo"),
        KeepGoal("KeepGoal"),
        ScanForBall("ScanForBall"),
    ], "Goalkeeper", when="role goalkeeper")


# ----------------------------------------------------------------------------------------------
# the captain and the receiver
# ----------------------------------------------------------------------------------------------


def make_captain() -> Play:
    """A field player with the ball in its mouth, whatever its role."""
    return Guarded(lambda s: s.role != "goalkeeper" and s.ball_in_mouth, [
        ClearBall("ClearBall"),
        ChipOverKeeper(name="ChipOverKeeper"),
        ShootNow("ShootNow"),
        ChipOverKeeper(turn=True, name="TurnToChip"),
        ShootAtOpenCorner("ShootAtOpenCorner"),
        DribbleOnFreeWay("DribbleOnFreeWay"),
        ShootAtGoal("ShootAtGoal"),
        PlayPass("PlayPass"),
        EscapePressure("EscapePressure"),
        DribbleTowardsGoal("DribbleTowardsGoal"),
        TurnToGoalWithBall("TurnToGoalWithBall"),
        KickBallForward("KickBallForward"),
    ], "Captain", when="ball in the mouth")


class InterceptPass(InterceptRollingBall):
    """The receiver of an announced pass meets the rolling ball (facing it)."""

    def applies(self, s: PlaySituation) -> bool:
        return s.pass_to_me is not None and s.mate_with_ball is None and s.ball_rolling_to_me


class WaitForPass(Position):
    """The receiver of an announced pass stops at the announced point and turns to the ball."""

    avoid_ball = False

    def applies(self, s: PlaySituation) -> bool:
        return s.pass_to_me is not None and s.ball_known and s.ball_distance > s.params.receive_distance

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        a = s.pass_to_me
        assert a is not None
        bx, by = s.ball
        return (a.x, a.y, s.face(bx, by))


class TakePass(Play):
    """The announced pass is about to arrive (the ball within `TAKE_DISTANCE`, not yet in the
    mouth): only step sideways onto the ball's way (the point of it nearest to the robot),
    facing the ball, dribbler on, and let it roll into the fingers. Driving on to meet it
    (`InterceptPass`), the receiver hit the ball with its body at speed, and it bounced off at
    2 m/s (corner drill); and there neither `InterceptPass` nor `WaitForPass` held at times
    (the belief, predicted ahead, had the ball past the robot), and the role's behaviour drove
    the receiver into the ball."""

    TAKE_DISTANCE = 0.9  # m from the robot's centre
    MIN_SPEED = 0.4  # m/s: a slower ball is gone for (the role's behaviour) ...
    PAST = 0.4  # m: ... and so is one believed this far past the robot along its way

    def invocation(self, s: PlaySituation) -> bool:
        if not (s.pose_known and s.ball_known and s.pass_to_me is not None and s.mate_with_ball is None
                and not s.ball_in_mouth and s.ball_distance < self.TAKE_DISTANCE and s.ball_speed >= self.MIN_SPEED):
            return False
        bx, by = s.ball
        vx, vy = s.ball_velocity
        return ((s.belief.x - bx) * vx + (s.belief.y - by) * vy) / s.ball_speed > -self.PAST

    def output(self, s: PlaySituation) -> DriveCommand:
        bx, by = s.ball
        x, y = s.position
        vx, vy = s.ball_velocity
        v2 = vx * vx + vy * vy
        if v2 > 0.09:  # onto the ball's way
            u = ((x - bx) * vx + (y - by) * vy) / v2
            x, y = bx + u * vx, by + u * vy
        return drive(s, (x, y), s.face(bx, by), s.params.motion, avoid=False, dribbler=True)


def make_receiver(p: StrategyParams) -> Play:
    intercept = InterceptParams(motion=p.motion, min_ball_speed=0.4, keep_ball_speed=0.2)
    return Guarded(lambda s: s.role != "goalkeeper" and s.pass_to_me is not None and not s.ball_in_mouth, [
        TakePass("TakePass"),
        InterceptPass(intercept, "InterceptPass"),
        WaitForPass("WaitForPass"),
    ], "ReceivePass", when="a pass announced to it")


class KeepOffPassLine(Position):
    """A pass to another team-mate is announced and this robot stands near its line: step off
    it, sideways (the others keep away from the ball, 5.2)."""

    def _line(self, s: PlaySituation) -> tuple[float, float, float] | None:
        a = s.pass_to_other
        if a is None or not s.ball_known:
            return None
        bx, by = s.ball
        dx, dy = a.x - bx, a.y - by
        ln = math.hypot(dx, dy)
        if ln < 0.5:
            return None
        ux, uy = dx / ln, dy / ln
        rx, ry = s.belief.x - bx, s.belief.y - by
        along = rx * ux + ry * uy
        if along < -0.5 or along > ln + 0.5:
            return None
        across = -rx * uy + ry * ux
        return (ux, uy, across)

    def applies(self, s: PlaySituation) -> bool:
        line = self._line(s)
        return line is not None and abs(line[2]) < s.params.keep_off_pass_line

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        line = self._line(s)
        assert line is not None
        ux, uy, across = line
        side = 1.0 if across >= 0.0 else -1.0
        k = (s.params.keep_off_pass_line + 0.3 - abs(across)) * side
        bx, by = s.ball
        return (s.belief.x - uy * k, s.belief.y + ux * k, s.face(bx, by))


# ----------------------------------------------------------------------------------------------
# the attacker
# ----------------------------------------------------------------------------------------------


class OfferForPass(Position):
    """A team-mate has the ball: offer a pass ahead of it and across (`offer_place`), facing the
    ball; do not take the ball from the captain."""

    def applies(self, s: PlaySituation) -> bool:
        return s.mate_with_ball is not None and s.ball_known

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        m = s.mate_with_ball
        assert m is not None
        bx, by = s.ball
        x, y = offer_place(s, bx, by)
        return (x, y, s.face(bx, by))


def make_go_for_ball(name: str, guard, when: str) -> Play:
    """The ways of going for the ball (`attack`), sharing one approach memory."""
    memory = ApproachMemory()
    return Guarded(guard, [
        ShootOnContact(memory, "ShootOnContact"),
        CrossFromGoalLine(memory, "CrossFromGoalLine"),
        LayOffToScorer(memory, "LayOffToScorer"),
        KickPastOpponent(memory, "KickPastOpponent"),
        TakeBallToGoal(memory, "TakeBallToGoal"),
    ], name, when=when)


def make_attacker(p: StrategyParams) -> Play:
    return Guarded(lambda s: s.role == "attacker", [
        OfferForPass("OfferForPass"),
        make_go_for_ball("GoForBall", lambda s: True, ""),
        SpreadOut("SpreadOut"),
    ], "Attacker", when="role attacker")


# ----------------------------------------------------------------------------------------------
# the supporter
# ----------------------------------------------------------------------------------------------


class PressBall(GetBall):
    """An aggressive team (aggressiveness >= `press_threshold`) attacks an opponent's ball with a
    second player: the supporter, if it is the second nearest to the ball; at the threshold in
    the own half only, the farther up the field the more aggressive."""

    def applies(self, s: PlaySituation) -> bool:
        if s.team.aggressiveness < s.params.press_threshold or s.mate_with_ball is not None:
            return False
        bx, by = s.ball
        if not s.opponent_at_ball:
            return False
        # in the own half at the press threshold, anywhere at full aggressiveness
        if bx > (s.team.aggressiveness - s.params.press_threshold) / (1.0 - s.params.press_threshold) * _HL:
            return False
        mine = s.ball_distance
        nearer = sum(1 for m in s.field_mates if math.hypot(m.x - bx, m.y - by) < mine)
        return nearer <= 1 and mine < 4.0


class WaitForRebound(Position):
    """With the ball in the opponent half (whoever has it; a team-mate dribbling there shoots
    or lays the ball off to it): push up and wait in front of the goal on the far side for
    rebounds and lay-offs, off the line of a shot (`support_place`)."""

    def applies(self, s: PlaySituation) -> bool:
        return s.ball_known and s.ball[0] > 0.0

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        x, y = support_place(s)
        bx, by = s.ball
        return (x, y, s.face(bx, by))


class Support(Position):
    """Offer itself ahead of and across from the ball (`support_place`), facing it."""

    def applies(self, s: PlaySituation) -> bool:
        return s.ball_known

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        x, y = support_place(s)
        bx, by = s.ball
        return (x, y, s.face(bx, by))


def _first_at_ball(s: PlaySituation) -> bool:
    """A field player first at a rolling ball, or that the ball rolls to, plays it."""
    return s.ball_known and s.ball_speed >= 0.8 and s.mate_with_ball is None and (s.first_at_ball or s.ball_rolling_to_me)


def make_supporter(p: StrategyParams) -> Play:
    approach = ApproachParams(motion=p.motion)
    return Guarded(lambda s: s.role == "supporter", [
        KeepOffPassLine("KeepOffPassLine"),
        make_go_for_ball("PlayBallFirst", _first_at_ball, "first at the ball"),
        PressBall(approach, "PressBall"),
        WaitForRebound("WaitForRebound"),
        OfferForPass("OfferForPass"),
        Support("Support"),
        SpreadOut("SpreadOut"),
    ], "Supporter", when="role supporter")


# ----------------------------------------------------------------------------------------------
# the defenders
# ----------------------------------------------------------------------------------------------


class BlockShotLine(Position):
    """On the line ball -> own goal (`block_place`), offset to the own side, facing the ball;
    out of the way of the team-mate nearest to the ball."""

    def applies(self, s: PlaySituation) -> bool:
        return s.ball_known

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        bx, by = s.ball
        x, y = block_place(s, bx, by, s.side)
        if not s.nearest_to_ball:
            x, y = keep_outside(x, y, (bx, by, 0.6 * s.params.support_distance))
        return (x, y, s.face(bx, by))


class MarkOpponent(Position):
    """The defender away from the ball's side marks the opponent nearest to the own goal in the
    own half (goal side of it, the `Mark` skill's point), facing the ball. Memory: the side of
    the field the ball is on, with hysteresis (updated in `transition`)."""

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name)
        self.ball_side = 1.0
        self.params = MarkParams()

    def transition(self, s: PlaySituation) -> None:
        if s.ball_known and s.ball[1] * self.ball_side < -0.5:
            self.ball_side = -self.ball_side

    def _opponent(self, s: PlaySituation) -> Point | None:
        if not s.ball_known:
            return None
        line = max(s.team.defensive_line + 2.0, 0.0)
        bx, by = s.ball
        return opponent_nearest_own_goal(s, "_mark_opponent", lambda ox, oy: ox <= line and (ox - bx) ** 2 + (oy - by) ** 2 >= 1.44)

    def applies(self, s: PlaySituation) -> bool:
        return s.ball_known and s.side != 0.0 and s.side != self.ball_side and self._opponent(s) is not None

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        opp = self._opponent(s)
        assert opp is not None
        x, y = mark_point(opp, self.params)
        bx, by = s.ball
        return (x, y, s.face(bx, by))


class TackleCondition:
    """When a defender goes for a ball an opponent has in the own half (``Tackle``): the
    opponent dribbles towards the own goal with the attacker chasing it from behind, and a
    defender that only blocks the line lets it come up to shooting range (the simple play shoots
    whatever from 4.5 m). The team's defender nearest to the ball attacks it, up to `tackle_x`,
    if it is on the goal side of the ball (it meets the ball head-on: going for the ball facing
    the opponent goal, it is already behind it) and within `tackle_distance`; with hysteresis
    (1 m farther while it held less than `KEEP` s ago)."""

    KEEP = 0.5  # s

    def __init__(self) -> None:
        self.last: float | None = None

    def __call__(self, s: PlaySituation) -> bool:
        active = self.last is not None and 0.0 <= s.time - self.last < self.KEEP
        ok = self._holds(s, s.params.tackle_distance + (1.0 if active else 0.0))
        if ok:
            self.last = s.time
        return ok

    @staticmethod
    def _holds(s: PlaySituation, reach: float) -> bool:
        if s.role not in DEFENDER_ROLES or not s.pose_known or not s.ball_known or s.mate_with_ball is not None:
            return False
        bx, by = s.ball
        if bx > s.params.tackle_x or s.ball_distance > reach or not s.opponent_at_ball:
            return False
        gx, gy = -_HL, 0.0
        if math.hypot(s.belief.x - gx, s.belief.y - gy) + 0.2 > math.hypot(bx - gx, by - gy):
            return False  # not on the goal side of the ball
        mine = s.ball_distance
        return all(m.role not in DEFENDER_ROLES or math.hypot(m.x - bx, m.y - by) >= mine for m in s.field_mates)


def make_defender(p: StrategyParams) -> Play:
    memory = ApproachMemory()
    return Guarded(lambda s: s.role in DEFENDER_ROLES, [
        KeepOffPassLine("KeepOffPassLine"),
        ClearOnContact(memory, "ClearDanger"),
        make_go_for_ball("Tackle", TackleCondition(), "an opponent has the ball in the own half, this defender goal side of it"),
        make_go_for_ball("PlayBallFirst", _first_at_ball, "first at the ball"),
        MarkOpponent("MarkOpponent"),
        BlockShotLine("BlockShotLine"),
        SpreadOut("SpreadOut"),
    ], "Defender", when="role defender, defender_left or defender_right")


class LeaveBallToKeeper(Position):
    """A free ball rolling into the own goal mouth (`PlaySituation.ball_into_own_goal`) within
    `keeper_ball_distance` of the own goal, this field player up the field of it: the keeper
    saves it (``SaveShot``). A field player coming from behind catches the ball up only in front
    of the goal and pushes it in: in a traced game the attacker chased a slow kick-in from the
    halfway line 6 m, got it in its mouth by the goal area facing the own goal and lost it into
    the goal past the keeper standing in its way; a tournament goal came the same way. It runs
    beside the ball's way, level with the ball, on its own side of it and out of its reach,
    facing it, for the rebound. Not while an opponent is at the ball or near its way to the goal
    (`OPPONENT_NEAR`): a ball an opponent dribbles or will reach first is contested as before
    (in a first version the defenders let dribblers through, and the team conceded 12 goals in
    7 games). invocation: pose and ball known, a goalkeeper in the team (as the coach last
    told), such a ball, this robot up the field of it by `BEHIND`."""

    BEHIND = 0.5  # m
    ASIDE = 1.1  # m from the ball's way
    OPPONENT_NEAR = 1.2  # m from the ball or its way to the goal line (plus the robot's radius)

    def applies(self, s: PlaySituation) -> bool:
        if not s.ball_into_own_goal or s.belief.x < s.ball[0] + self.BEHIND or s.opponent_at_ball:
            return False
        bx, by = s.ball
        if math.hypot(bx + _HL, by) > s.params.keeper_ball_distance:
            return False
        if not any(m.role == "goalkeeper" for m in s.mates):
            return False
        ball = s.belief.ball
        ex, ey = -_HL, by + ball.vy / ball.vx * (-_HL - bx)  # where it crosses the goal line
        dx, dy = ex - bx, ey - by
        ln2 = dx * dx + dy * dy or 1.0
        for ox, oy, r in s.opponents:
            u = clip(((ox - bx) * dx + (oy - by) * dy) / ln2, 0.0, 1.0)
            if (bx + u * dx - ox) ** 2 + (by + u * dy - oy) ** 2 < (self.OPPONENT_NEAR + r) ** 2:
                return False
        return True

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        ball = s.belief.ball
        v = s.ball_speed or 1.0
        ux, uy = ball.vx / v, ball.vy / v
        side = 1.0 if (s.belief.y - ball.y) * ux - (s.belief.x - ball.x) * uy >= 0.0 else -1.0
        return (ball.x - uy * side * self.ASIDE, ball.y + ux * side * self.ASIDE, s.face(ball.x, ball.y))


def make_normal_play(p: StrategyParams) -> Play:
    """The game runs: the goalkeeper, the captain, the receiver of a pass, a field player behind a
    ball rolling into the own goal leaving it to the keeper, then the roles."""
    return Guarded(lambda s: s.phase == "running", [
        make_goalkeeper(p),
        make_captain(),
        make_receiver(p),
        LeaveBallToKeeper("LeaveBallToKeeper"),
        make_attacker(p),
        make_supporter(p),
        make_defender(p),
    ], "NormalPlay", when="the game runs")
