"""Set plays for both sides (paper 2.2: the MSL referee; `robot_agent.referee_state`): kick-off,
free kick, goal kick, corner, kick-in (THROWIN), penalty, drop ball; and the referee's stops
(stand still, park, game over).

Own set plays: the *taker* (`PlaySituation.taker`: the attacker; deep in the own half the
defender of the ball's side, while the attacker waits up the field) stands behind the ball facing
where it will play it (``PrepareSetPiece``); after START it takes the ball and plays it
(``TakeSetPiece``: get the ball, then shoot, pass or play it into space, the target chosen once;
a pass is announced, and the receiver meets the ball)
and must not touch it again before someone else has (``WaitAfterSetPiece``); the ball must be
played within the set piece time (MSL: 7 s), so after `release_time` the taker kicks it the way
it faces (``ReleaseBall``). The supporter offers itself where the pass is safest
(``OfferSetPiecePass``). A penalty is a
finish-plan decision (``PenaltyKick``, a `FinishPlanArbitrator` over ``ShootLeftCorner`` and
``ShootRightCorner``): once a corner is chosen
it stays, even if the keeper moves. The others take positions out of the taker's way
(``SupportSetPlay``, ``KickoffPosition``, ``PenaltyPosition``).

Opponent set plays: everyone keeps the distance the rules ask (`PlaySituation.keep_off`: 2 m plus
a margin, 3 m at a penalty, out of the centre circle and in the own half at a kick-off)
(``KeepDistance``, ``KickoffDefence``; in the own half the supporter stands in the way of the
pass to the opponent most dangerous to receive it, ``MarkSetPlayReceiver``), the goalkeeper
keeps the goal (on the line at a penalty),
and the watcher (5.3, `perception.WatchSetPlay`) sees the ball and tells the team when the set
play has been taken. A robot deep inside the circle gets out first, straight away from the ball,
trying the ways out further round when robots block it (``LeaveKeepOff``; with the pose lost,
away from the ball it sees, and at a kick-off into the own half, ``LostAtKickoff``); every place is made
legal with a margin beyond the rules' distance (`common.set_play_target`): the referee forces a
START after 10 s and counts the offender.

Drop ball: both teams keep 1 m (the simulator's referee wants 0.8 m) until START; then the game
simply runs (``DropBallContest`` for the team's nearest, ``DropBallPosition`` for the others).
"""

from __future__ import annotations

import math

from robot_agent.behavior.framework import FinishPlanArbitrator
from robot_agent.behavior.skills import ApproachBall, ApproachParams, drive, turn_with_ball_command
from robot_agent.behavior.skills.kicks import aim_heading_ok, inside_posts
from robot_agent.behavior.skills.situation import Point, clip
from robot_agent.behavior.strategy.ball_play import OPPONENT_REACTION, OPPONENT_SPEED, pass_interceptable, pass_margin
from robot_agent.behavior.strategy.common import Guarded, Play, Position, StandStill, clear_direction, dosed_kick, kick_command, opponent_nearest_own_goal, towards_own_goal
from robot_agent.behavior.strategy.formation import block_place, keeper_place, support_place
from robot_agent.behavior.strategy.params import StrategyParams
from robot_agent.behavior.strategy.perception import WatchSetPlay
from robot_agent.behavior.strategy.roles import make_receiver
from robot_agent.behavior.strategy.situation import PlaySituation
from robot_agent.behavior.strategy.team import pass_message
from robot_agent.interfaces import DriveCommand
from shared.geometry import FIELD

__all__ = ["make_drop_ball", "make_game_over", "make_opponent_set_play", "make_own_set_play", "make_stopped", "set_piece_plan", "set_piece_target", "space_for_mate"]

_HL, _HW = FIELD.half_length, FIELD.half_width
DEEP_RECEIVE_AHEAD = 5.0  # m ahead of a deep set piece's ball the attacker waits for it


# ----------------------------------------------------------------------------------------------
# the referee's stops
# ----------------------------------------------------------------------------------------------


class Park(Play):
    """PARK: drive off the field to a spot beside the own half's touch line (one a robot), and
    stand there. invocation: the last referee command was PARK."""

    def invocation(self, s: PlaySituation) -> bool:
        return s.pose_known and s.last_command == "PARK"

    def output(self, s: PlaySituation) -> DriveCommand:
        n = s.context.number
        spot = (-1.0 - 1.2 * (n - 1), -_HW - 0.6)
        if s.distance_to(*spot) < 0.1:
            return DriveCommand(0.0, 0.0, 0.0, "none", 0.0, False)
        cmd = drive(s, spot, math.pi / 2.0, s.params.motion, speed_limit=1.0)
        return DriveCommand(cmd.vx, cmd.vy, cmd.omega, "none", 0.0, False)


def make_stopped() -> Play:
    return Guarded(lambda s: s.phase == "stopped", [Park("Park"), StandStill("StandStill")], "Stopped", when="the referee stopped the game")


def make_game_over() -> Play:
    return Guarded(lambda s: s.phase == "ended", [StandStill("StandStillAfterGame")], "GameOver", when="the game ended")


# ----------------------------------------------------------------------------------------------
# own set plays
# ----------------------------------------------------------------------------------------------


DEEP_X = -3.0  # m: a set piece short of this (deep in the own half) is not played short into space ...
DEEP_AHEAD = 3.0  # m: ... nor to a mate less than this far up the field of it (across the own goal)


def set_piece_pass_reach(s: PlaySituation, bx: float, by: float, x: float, y: float) -> bool:
    """Whether the taker at (bx, by) would pass to a team-mate at (x, y), the way free aside:
    1.5 m to `set_piece_pass_max` away, and in the own half not behind the ball (deep in it,
    short of `DEEP_X`, `DEEP_AHEAD` up the field of it); at a kick-off any direction."""
    ahead = bx > 0.0 or s.set_piece == "kickoff" or x > bx + (DEEP_AHEAD if bx < DEEP_X else -0.5)
    return ahead and 1.5 <= math.hypot(x - bx, y - by) <= s.params.set_piece_pass_max


def set_piece_pass_free(s: PlaySituation, bx: float, by: float, x: float, y: float) -> bool:
    """Whether the taker at (bx, by) passes to a team-mate at (x, y): in reach
    (`set_piece_pass_reach`), on a clear line and, but at a kick-off, out of every opponent's
    reach on the way (`pass_interceptable`)."""
    return (set_piece_pass_reach(s, bx, by, x, y) and s.clear_line((bx, by), (x, y), end_margin=0.6)
            and (s.set_piece == "kickoff" or not pass_interceptable(s, (bx, by), (x, y), pass_arrive(bx)[1])))


def at_goal(target: Point) -> bool:
    """Whether a set piece's target is the opponent goal (a shot)."""
    return target[0] >= _HL - 1e-6


def goal_opening(x: float, y: float) -> float:
    """The angle (rad) under which the opponent goal's mouth, inside the posts by the ball, is
    seen from (x, y): from a corner kick's spot 1 degree, 17 degrees 6 m straight out."""
    w = inside_posts()
    dx = _HL - x
    if dx <= 0.0:
        return 0.0
    return abs(math.atan2(w - y, dx) - math.atan2(-w - y, dx))


def set_piece_target(s: PlaySituation) -> Point:
    """Where the taker plays the ball (`set_piece_plan`)."""
    return set_piece_plan(s)[0]


def set_piece_plan(s: PlaySituation) -> tuple[Point, int | None]:
    """Where the taker plays the ball, the first with a free way, and the team-mate who runs
    there if the place is space (`space_for_mate`; else None): the goal from close, seen under
    `set_piece_shot_angle` at least (a penalty always; from the corner spot, 5.9 m from the goal
    centre, the shot ran along the goal line into the keeper), a team-mate 1.5-6 m away (ahead
    preferred) that no opponent can reach on the way (`pass_interceptable`; in the own half not
    behind the ball, deep in it `DEEP_AHEAD` up the field of it), the space a team-mate reaches
    first, open space forward;
    deep in the own half (short of `DEEP_X`) hard and far up the field instead of into the
    space 4 m away (`clear_direction`: a target that far up that the kick is at full pass
    speed); else the goal. Set pieces short into space or to a mate within an opponent's reach
    in the own half gave the opponents goals within 10 s of our own kick-ins and goal kicks."""
    bx, by = s.set_piece_ball
    aim = s.goal_aim
    if s.set_piece == "penalty":
        return aim, None
    p = s.params
    if (s.set_piece != "kickoff" and math.hypot(_HL - bx, by) < p.set_piece_shot_distance and goal_opening(bx, by) >= p.set_piece_shot_angle
            and s.clear_line((bx, by), aim)):
        return aim, None
    mates = [(m.x - bx - 0.5 * math.hypot(m.x - bx, m.y - by), m.x, m.y) for m in s.field_mates]
    for _, mx, my in sorted(mates, reverse=True):  # ahead preferred
        if set_piece_pass_free(s, bx, by, mx, my):
            return (mx, my), None
    forward = math.atan2(-by, _HL - bx)
    if bx < DEEP_X and s.set_piece != "kickoff":
        a = clear_direction(s, bx, by, forward)
        if a is not None:
            return (bx + 15.0 * math.cos(a), by + 15.0 * math.sin(a)), None
    if s.set_piece != "kickoff" and bx >= 0.0:
        space = space_for_mate(s, bx, by, forward)
        if space is not None:
            return space
    for k in (0.0, 0.5, -0.5, 1.0, -1.0, 1.5, -1.5):
        a = forward + k
        tx = clip(bx + 4.0 * math.cos(a), -_HL + 0.5, _HL - 0.5)
        ty = clip(by + 4.0 * math.sin(a), -_HW + 0.5, _HW - 0.5)
        if math.hypot(tx - bx, ty - by) > 2.0 and s.clear_line((bx, by), (tx, ty)):
            return (tx, ty), None
    return s.opponent_goal, None


PASS_ARRIVE = 2.5  # m/s a set piece's pass to a team-mate arrives with (its fingers take it) ...
KICKOFF_ARRIVE = 1.5  # ... a kick-off's, and one in the own half (`pass_arrive`)


OWN_HALF_MARGIN_ARRIVE = 1.2  # m/s: the ball the pass margin of a set piece in the own half reckons with


def pass_arrive(bx: float) -> tuple[float, float]:
    """(the arrival speed a set piece's pass from x = `bx` is dosed to, the one its pass margin
    reckons with): `PASS_ARRIVE` in the opponent half; in the own half `KICKOFF_ARRIVE` and
    `OWN_HALF_MARGIN_ARRIVE`, as before the fast passes: there a pass lost is a chance for the
    opponents (a tournament with fast passes in the own half too conceded six of twelve goals
    within 13 s of own kick-ins, goal kicks and kick-offs)."""
    return (PASS_ARRIVE, PASS_ARRIVE) if bx >= 0.0 else (KICKOFF_ARRIVE, OWN_HALF_MARGIN_ARRIVE)
SPACE_RADII = (2.5, 3.5, 4.5, 5.5)  # m from the ball: places a set piece may be played into ...
SPACE_ANGLES = (0.0, 0.4, -0.4, 0.8, -0.8, 1.2, -1.2, 1.6, -1.6)  # rad off the way to the goal
SPACE_ARRIVE = 2.5  # m/s the ball arrives there with (the team-mate's fingers take it: the ball bounces off them at a tenth)
MATE_SPEED, MATE_REACTION = 2.0, 0.3  # a team-mate runs so, after the pass is announced
SPACE_MARGIN = 0.3  # s the team-mate is there before the nearest opponent at least


def space_for_mate(s: PlaySituation, bx: float, by: float, forward: float) -> tuple[Point, int] | None:
    """A place to play the set piece into (`SPACE_RADII` x `SPACE_ANGLES` about the way to the
    goal, `forward`) that a team-mate reaches about with the ball (within 0.5 s after it) and
    `SPACE_MARGIN` before any opponent (`OPPONENT_REACTION`, `OPPONENT_SPEED`), on a way no
    opponent gets into first (`pass_margin`): the best margin, a little more for a place up the
    field; with the team-mate, who is told the pass. None: no such place. Played into the space
    4 m towards the goal, the ball went to the opponent waiting 2 m from it (the kick-in drill:
    the first touch after the taker was the team's in 17 % of the trials)."""
    mates = s.field_mates
    if not mates:
        return None
    decel = s.params.rolling_decel
    best: tuple[float, Point, int] | None = None
    for r in SPACE_RADII:
        v0 = math.sqrt(SPACE_ARRIVE**2 + 2.0 * decel * r)
        t_ball = (v0 - SPACE_ARRIVE) / decel
        for k in SPACE_ANGLES:
            a = forward + k
            x, y = bx + r * math.cos(a), by + r * math.sin(a)
            if abs(x) > _HL - 0.7 or abs(y) > _HW - 0.7:
                continue
            t_mate, mate = min((max(math.hypot(m.x - x, m.y - y) - 0.4, 0.0) / MATE_SPEED + MATE_REACTION, m.number) for m in mates)
            if t_mate > t_ball + 0.5:
                continue
            t_opp = min((OPPONENT_REACTION + max(math.hypot(ox - x, oy - y) - 0.4, 0.0) / OPPONENT_SPEED for ox, oy, _ in s.opponents),
                        default=math.inf)
            margin = t_opp - max(t_ball, t_mate)
            if margin < SPACE_MARGIN or not s.clear_line((bx, by), (x, y)) or pass_margin(s, (bx, by), (x, y), SPACE_ARRIVE) < 0.0:
                continue
            score = min(margin, 1.5) + 0.05 * (x - bx)
            if best is None or score > best[0]:
                best = (score, (x, y), mate)
    return None if best is None else (best[1], best[2])


class SetPieceMemory:
    """What the own set play remembers: the target chosen (and the team-mate standing there,
    if any), and the set piece (its START time) in which this robot has played the ball."""

    def __init__(self) -> None:
        self.target: Point | None = None
        self.receiver: int | None = None
        self.target_for: float | None = None  # START time of the set piece the target is for
        self.arrive = PASS_ARRIVE  # m/s a pass to the receiver arrives with
        self.standing = False  # the receiver stood at the target (else it runs into the space there)
        self.played_at: float | None = None

    def choose_target(self, s: PlaySituation) -> None:
        """Choose the target once a set piece."""
        ref = s.context.referee
        start = None if ref is None else ref.set_piece_start_time
        if self.target is None or self.target_for != start:
            self.plan_again(s)
            self.target_for = start

    def plan_again(self, s: PlaySituation) -> None:
        """Choose the target (`set_piece_plan`) now, whatever was chosen before."""
        (tx, ty), runner = set_piece_plan(s)
        self.target = (tx, ty)
        # a kick-off's pass (no opponent in the circle) goes gently: a fast one that bounced
        # off a team-mate's body rolled on towards the own goal
        self.arrive = KICKOFF_ARRIVE if s.set_piece == "kickoff" else pass_arrive(s.set_piece_ball[0])[0]
        self.receiver = next((m.number for m in s.field_mates if math.hypot(m.x - tx, m.y - ty) < 0.3), None)
        self.standing = self.receiver is not None
        if self.receiver is None and runner is not None:
            self.receiver = runner  # played into the space a team-mate runs to
            self.arrive = SPACE_ARRIVE

    def shot(self) -> bool:
        """The target is the opponent goal."""
        return self.target is not None and at_goal(self.target)

    def played(self, s: PlaySituation) -> bool:
        ref = s.context.referee
        return ref is not None and self.played_at is not None and self.played_at == ref.set_piece_start_time

    def note_played(self, s: PlaySituation) -> None:
        ref = s.context.referee
        self.played_at = None if ref is None else ref.set_piece_start_time


class PrepareSetPiece(Position):
    """The taker before START: behind the ball, `taker_distance` from it, facing the target. At
    the own kick-off every target (a team-mate) lies in the own half, so "behind the ball"
    would be in the opponent half, where the rules allow no robot deeper than 0.3 m: the taker
    then stands beside the ball on the halfway line (it takes the ball round after START)."""

    keeper = True  # a goal kick is taken from inside the goal area
    avoid_ball = True
    TARGET_EVERY = 0.25  # s: the target it faces is looked for afresh this often (`set_piece_target` costs 0.35 ms)

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name)
        self._target: tuple[float, Point, Point] | None = None  # (time, ball, target)

    def applies(self, s: PlaySituation) -> bool:
        return s.referee_phase == "pre_set_piece" and s.taker

    def _target_of(self, s: PlaySituation) -> Point:
        bx, by = s.set_piece_ball
        kept = self._target
        if kept is None or not 0.0 <= s.time - kept[0] < self.TARGET_EVERY or math.hypot(kept[1][0] - bx, kept[1][1] - by) > 0.3:
            self._target = kept = (s.time, (bx, by), set_piece_target(s))
        return kept[2]

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        x, y, heading = behind_the_ball(s, self._target_of(s))
        if s.set_piece == "kickoff" and x > 0.0:
            x, y = 0.0, math.copysign(s.params.taker_distance, y if y != 0.0 else 1.0)
        return (x, y, heading)


def behind_the_ball(s: PlaySituation, target: Point) -> tuple[float, float, float]:
    """The taker's place before it takes the set piece's ball: behind it, `taker_distance` from
    it on the way from `target`, facing `target`."""
    bx, by = s.set_piece_ball
    gx, gy = target[0] - bx, target[1] - by
    gn = math.hypot(gx, gy) or 1.0
    d = s.params.taker_distance
    return (bx - gx / gn * d, by - gy / gn * d, math.atan2(gy, gx))


class GetSetPieceBall(ApproachBall):
    """After START: take the ball into the mouth facing the chosen target (`ApproachBall`)."""

    def __init__(self, memory: SetPieceMemory, params: ApproachParams, name: str | None = None) -> None:
        super().__init__(target=lambda s: memory.target or s.opponent_goal, params=params, name=name)
        self.memory = memory

    def invocation(self, s: PlaySituation) -> bool:
        return super().invocation(s) and not self.memory.played(s)


KICK_TOLERANCE = math.radians(7.0)  # heading error a set piece's shot or ball into space is kicked with ...
PASS_LATERAL = 0.06  # m: ... a pass to a team-mate misses the line through its centre by at most this ...
PASS_MIN_TOLERANCE = math.radians(1.0)  # ... (the tolerance never below this) ...
PASS_MAX_OMEGA = 0.3  # rad/s ... turning at most this fast (the ball leaves with the robot's motion)


class PlaySetPiece(Play):
    """With the ball after START: turn with it to the target and kick, a shot at full speed, a
    pass arriving at `PASS_ARRIVE` (`KICKOFF_ARRIVE` at a kick-off, `SPACE_ARRIVE` into the space
    a team-mate runs to: a slow pass gave the opponents the time to step into it; the
    team-mate's fingers hold a ball of 2-4 m/s), a ball into space without a team-mate stopping
    soon after (dosed). A pass is
    announced to the team as it is kicked (``pass <receiver> <x> <y>``): the receiver meets the
    ball (`make_receiver`) instead of standing at its place, where passes rolled past it.
    A pass to a team-mate is aimed at where the mate stands now (the target was chosen at
    START; the mate may have stepped since) and kicked only once the heading sends the ball
    within `PASS_LATERAL` of the mate's centre and the robot turns slower than
    `PASS_MAX_OMEGA`: kicked within 7 degrees, the corner drill's passes missed the receiver's
    centre by up to 0.44 m (2.5 m away), met its body beside the mouth and bounced away."""

    def __init__(self, memory: SetPieceMemory, name: str | None = None) -> None:
        super().__init__(name)
        self.memory = memory

    def invocation(self, s: PlaySituation) -> bool:
        return s.pose_known and s.ball_in_mouth

    def output(self, s: PlaySituation) -> DriveCommand:
        tx, ty = self.memory.target or s.opponent_goal
        mate = s.teammate(self.memory.receiver) if self.memory.standing and self.memory.receiver is not None else None
        if mate is not None and mate.age < 1.0 and math.hypot(mate.x - tx, mate.y - ty) < 1.0:
            tx, ty = mate.x, mate.y  # where the receiver stands now: it may have stepped since
        heading = s.direction_to(tx, ty)
        shot = at_goal((tx, ty))
        to_mate = self.memory.receiver is not None and not shot
        # a pass must reach the mate's mouth, not the body beside it
        lateral, omega = (PASS_LATERAL, PASS_MAX_OMEGA) if to_mate else (math.inf, 1.0)
        if aim_heading_ok(s, (tx, ty), lateral, KICK_TOLERANCE, PASS_MIN_TOLERANCE) and abs(s.belief.omega) < omega:
            self.memory.note_played(s)
            if shot:
                return kick_command(s, "flat", s.team.kick_speed)
            d = s.distance_to(tx, ty)
            if to_mate:
                s.context.outbox.append(("all", pass_message(self.memory.receiver, tx, ty)))
            arrive = self.memory.arrive if to_mate else 0.5
            speed = clip(math.sqrt(arrive**2 + 2.0 * s.params.rolling_decel * d), 1.5, 5.0)
            return kick_command(s, "flat", speed)
        return turn_with_ball_command(s, heading)


class ReleaseBall(Play):
    """The set piece time runs out (`release_time` after START; MSL: 7 s): with the ball, kick
    it the way the robot faces; without, drive into the ball with the kicker armed. Never
    towards the own goal (`towards_own_goal`; a taker in the own half that faces or pushes that
    way, having come to the ball from up the field, would score for the opponent): facing it,
    it turns with the ball to the opponent goal first; up the field of the ball it keeps on
    getting the ball (`GetSetPieceBall`)."""

    def __init__(self, memory: SetPieceMemory, name: str | None = None) -> None:
        super().__init__(name)
        self.memory = memory

    def invocation(self, s: PlaySituation) -> bool:
        if not (s.pose_known and s.referee_phase == "set_piece" and s.set_piece_elapsed > s.params.release_time
                and not self.memory.played(s) and s.ball_known):
            return False
        if s.ball_in_mouth:
            return True
        b = s.belief
        bx, by = s.ball
        d = s.distance_to(bx, by)
        return d < 1e-6 or not towards_own_goal(bx, by, (bx - b.x) / d, (by - b.y) / d)

    def output(self, s: PlaySituation) -> DriveCommand:
        if s.ball_in_mouth:
            b = s.belief
            if towards_own_goal(b.x, b.y, math.cos(b.phi), math.sin(b.phi)):
                return turn_with_ball_command(s, s.direction_to(*s.opponent_goal))
            self.memory.note_played(s)
            return kick_command(s, "flat", dosed_kick(s, s.heading, 3.0))
        bx, by = s.ball
        cmd = drive(s, (bx, by), s.face(bx, by), s.params.motion, speed_limit=1.0, avoid=False)
        return DriveCommand(cmd.vx, cmd.vy, cmd.omega, "flat", 3.0, False)


WAIT_FOR_MATE_S = 3.0  # s after START the taker may wait for a team-mate to pass to (`WaitForFreeMate`)
WAIT_SET_PIECES = ("freekick", "throwin", "corner")


class WaitForFreeMate(Position):
    """The own free kick, kick-in or corner, not deep in the own half (from `DEEP_X` on): the
    target chosen at START is no team-mate standing free to pass to (the ball would go into
    space, or to a place a mate runs to), and the set piece time allows (`WAIT_FOR_MATE_S`
    after START; the opponents keep their distance until the ball is played): stand behind the
    ball, `taker_distance` from it, facing the target, and plan afresh every `TARGET_EVERY`
    (the supporter looks for a free place meanwhile, `OfferSetPiecePass`) until a team-mate
    stands free. In the kick-in drill (seed 0, 40 trials) a ball played into space in the
    opponent half was kept by the team in none of 4 trials, a pass to a standing mate in 9 of
    12. invocation and commitment: as said, the ball not yet in the mouth."""

    TARGET_EVERY = 0.25  # s (`set_piece_plan` costs some 0.35 ms)

    def __init__(self, memory: SetPieceMemory, name: str | None = None) -> None:
        super().__init__(name)
        self.memory = memory
        self.planned_at: float | None = None

    def applies(self, s: PlaySituation) -> bool:
        m = self.memory
        return (s.referee_phase == "set_piece" and s.set_piece in WAIT_SET_PIECES and s.set_piece_ball[0] >= DEEP_X
                and s.set_piece_elapsed < WAIT_FOR_MATE_S and m.target is not None and not m.standing and not m.shot()
                and not m.played(s) and not s.ball_in_mouth)

    def gain_control(self, s: PlaySituation) -> None:
        self.planned_at = s.time

    def transition(self, s: PlaySituation) -> None:
        if self.planned_at is not None and not 0.0 <= s.time - self.planned_at < self.TARGET_EVERY and self.applies(s):
            self.memory.plan_again(s)
            self.planned_at = s.time

    def lose_control(self, s: PlaySituation) -> None:
        self.planned_at = None

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        return behind_the_ball(s, self.memory.target or s.opponent_goal)


class TakeSetPiece(FinishPlanArbitrator[PlaySituation, DriveCommand]):
    """The taker after START (finish plan: once it has the ball it plays it, even if the way
    it came no longer looks best): WaitForFreeMate, GetSetPieceBall, then PlaySetPiece. The
    target is chosen as it gains control and kept for the set piece (while waiting for a free
    team-mate, chosen afresh)."""

    def __init__(self, memory: SetPieceMemory, params: ApproachParams, name: str = "TakeSetPiece") -> None:
        self.memory = memory
        super().__init__([WaitForFreeMate(memory, "WaitForFreeMate"), PlaySetPiece(memory, "PlaySetPiece"),
                          GetSetPieceBall(memory, params, "GetSetPieceBall")], name)

    def gain_control(self, s: PlaySituation) -> None:
        self.memory.choose_target(s)
        super().gain_control(s)


class WaitAfterSetPiece(Play):
    """The taker has played the ball: it must not touch it again before another robot has
    (double touch); it stands, facing the ball, until the game runs."""

    def __init__(self, memory: SetPieceMemory, name: str | None = None) -> None:
        super().__init__(name)
        self.memory = memory

    def invocation(self, s: PlaySituation) -> bool:
        return s.pose_known and self.memory.played(s) and not s.ball_in_mouth

    def output(self, s: PlaySituation) -> DriveCommand:
        bx, by = s.ball
        cmd = drive(s, s.position, s.face(bx, by), s.params.motion, avoid=False)
        return DriveCommand(cmd.vx, cmd.vy, cmd.omega, "none", 0.0, False)


class ShootCorner(Play):
    """A penalty shot at one corner (`side` +1 left, -1 right): get the ball facing the corner,
    then kick at full speed once aimed. invocation: the own penalty is being taken by this
    robot, not yet kicked, and the keeper is not on that side; commitment: not yet kicked (the
    choice of the corner stays, eq. (7))."""

    def __init__(self, side: float, params: ApproachParams, name: str | None = None) -> None:
        super().__init__(name)
        self.side = side
        self.aim = (_HL, side * 0.7)
        self.approach = ApproachBall(target=self.aim, params=params, name=f"{self.name}.approach")
        self.kicked_at: float | None = None

    def _taking(self, s: PlaySituation) -> bool:
        ref = s.context.referee
        start = ref.set_piece_start_time if ref is not None else None
        return (s.pose_known and s.ball_known and s.referee_phase == "set_piece" and s.set_piece == "penalty"
                and s.own_set_piece and s.taker and not (self.kicked_at is not None and self.kicked_at == start))

    def _keeper_y(self, s: PlaySituation) -> float:
        for ox, oy, _ in s.opponents:
            if ox > _HL - 1.5 and abs(oy) < FIELD.goal_width / 2.0 + 0.8:
                return oy
        return 0.0

    def invocation(self, s: PlaySituation) -> bool:
        return self._taking(s) and self._keeper_y(s) * self.side <= 0.2

    def commitment(self, s: PlaySituation) -> bool:
        return self._taking(s)

    def transition(self, s: PlaySituation) -> None:
        self.approach.transition(s)

    def gain_control(self, s: PlaySituation) -> None:
        self.approach.gain_control(s)

    def lose_control(self, s: PlaySituation) -> None:
        self.approach.lose_control(s)

    def output(self, s: PlaySituation) -> DriveCommand:
        if s.ball_in_mouth:
            if aim_heading_ok(s, self.aim, 0.15, math.radians(5.0)):
                ref = s.context.referee
                self.kicked_at = ref.set_piece_start_time if ref is not None else None
                return kick_command(s, "flat", s.team.kick_speed)
            return turn_with_ball_command(s, s.direction_to(*self.aim))
        return self.approach.output(s)


class KickoffPosition(Position):
    """Own kick-off, not the taker: in the own half, the supporter ready for the pass."""

    def applies(self, s: PlaySituation) -> bool:
        return s.set_piece == "kickoff"

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        home = {"attacker": (-0.6, 2.5), "supporter": (-0.8, -2.8), "defender_left": (-4.0, 2.0),
                "defender_right": (-4.0, -2.0), "defender": (-4.5, 0.0)}
        x, y = home.get(s.role, home["defender"])
        if s.role == "supporter" and s.context.number % 2 == 0:
            y = -y
        return (min(x, -0.5), y, s.face(0.0, 0.0))


class PenaltyPosition(Position):
    """Own penalty, not the taker: behind the ball, out of the penalty area."""

    def applies(self, s: PlaySituation) -> bool:
        return s.set_piece == "penalty"

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        bx, by = s.set_piece_ball
        k = s.context.number
        return (min(bx - 3.5, _HL - FIELD.penalty_area_depth - 1.5), clip(-3.0 + 1.5 * (k % 5), -_HW + 1.0, _HW - 1.0), s.face(bx, by))


class OfferSetPiecePass(Position):
    """Own free kick, kick-in, corner or goal kick, the supporter: the place from which it can
    take the taker's pass most safely, among a ring of places `RADII` from the ball, forward and
    to the sides of the way to the opponent goal (`ANGLES`), that the taker would pass to
    (`set_piece_pass_reach`, on the field, on a
    clear line): the largest `pass_margin` (the opponents as they stand; capped at `MARGIN_CAP`),
    plus `PROGRESS` a metre up the field, less `TRAVEL` a second of the way there and a
    `CROWD` penalty near a team-mate. The supporter's place of play (`support_place`) stood
    where the opponents' positions for the set piece covered it: in the kick-in drill the
    taker, finding no free mate, played the ball into space and lost it in 17 of 20 trials.
    The place is kept while no other is `HYSTERESIS` better. From START on (the taker chooses
    its target then, a team-mate where it stands) it holds the first place where it stands
    that the taker would pass to (`passable`); while it stands at none it goes on to its place,
    changed for the best of the ring while the taker would not pass there: the taker waits for
    a free team-mate meanwhile (`WaitForFreeMate`). Facing the ball. (Still on its way at START,
    it had been chosen where it stood and went on; the pass, aimed there, found nobody.) The first place of a set piece
    comes from the whole ring; after it, a cycle looks at the places of one radius, in turn
    (the whole ring took 44 pass margins a cycle, the dearest decision of a game: the most of
    the cycles above 1 ms). Memory: the place, the radius looked at last, the ball of the set
    piece it is for (another ball more than 0.5 m away before START: another set piece, chosen
    afresh) and the place held after START."""

    RADII = (2.5, 3.3, 4.2, 5.2)  # m from the ball
    ANGLES = tuple(math.radians(a) for a in (0.0, 25.0, -25.0, 50.0, -50.0, 75.0, -75.0, 100.0, -100.0, 125.0, -125.0))
    MARGIN_CAP = 1.2  # s: safer than this is safe enough
    PROGRESS = 0.06  # per m up the field
    TRAVEL = 0.25  # per s of the way there (at `SPEED`)
    SPEED = 1.5  # m/s
    CROWD = 1.8  # m: a team-mate closer than this to the place costs ...
    CROWD_COST = 0.5  # ... this much
    HYSTERESIS = 0.15
    EDGE = 0.7  # m from the field's lines

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name)
        self._place: Point | None = None
        self._ball: Point | None = None
        self._ring = 0  # the radius looked at last
        self._hold: Point | None = None  # after START: where it stood when the taker could pass to it

    def applies(self, s: PlaySituation) -> bool:
        return s.role == "supporter" and s.set_piece in ("freekick", "throwin", "corner", "goalkick") and s.ball_known

    def score(self, s: PlaySituation, x: float, y: float) -> float | None:
        """The place's score, None if the taker would not pass there."""
        bx, by = s.set_piece_ball
        if abs(x) > _HL - self.EDGE or abs(y) > _HW - self.EDGE:
            return None
        if x < -_HL + FIELD.penalty_area_depth + 0.5 and abs(y) < FIELD.penalty_area_width / 2.0 + 0.5:
            return None  # not in front of the own goal
        if not set_piece_pass_reach(s, bx, by, x, y) or not s.clear_line((bx, by), (x, y), end_margin=0.6):
            return None
        me = s.position
        score = min(pass_margin(s, (bx, by), (x, y), pass_arrive(bx)[1]), self.MARGIN_CAP) + self.PROGRESS * (x - bx)
        score -= self.TRAVEL * math.hypot(x - me[0], y - me[1]) / self.SPEED
        if any((x - m.x) ** 2 + (y - m.y) ** 2 < self.CROWD**2 for m in s.field_mates):
            score -= self.CROWD_COST
        return score

    def passable(self, s: PlaySituation, x: float, y: float) -> bool:
        """Whether the taker would pass to a team-mate at (x, y) (`set_piece_pass_free`)."""
        return set_piece_pass_free(s, *s.set_piece_ball, x, y)

    def best(self, s: PlaySituation, radii: tuple[float, ...] | None = None) -> tuple[float, Point] | None:
        """The best of the ring's places (of those `radii` from the ball, default `RADII`), with
        its score; None if the taker would pass to none."""
        bx, by = s.set_piece_ball
        forward = math.atan2(-by, _HL - bx)
        best = None
        for r in self.RADII if radii is None else radii:
            for da in self.ANGLES:
                x, y = bx + r * math.cos(forward + da), by + r * math.sin(forward + da)
                sc = self.score(s, x, y)
                if sc is not None and (best is None or sc > best[0]):
                    best = (sc, (x, y))
        return best

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        bx, by = s.set_piece_ball
        before = s.referee_phase != "set_piece"
        if before:
            self._hold = None
            if self._ball is None or math.hypot(bx - self._ball[0], by - self._ball[1]) > 0.5:
                self._place = None  # another set piece
                self._ball = (bx, by)
        else:
            if self._hold is None and self.passable(s, *s.position):
                self._hold = s.position  # the taker passes here (it chose or will choose this robot)
            if self._hold is not None:
                return (self._hold[0], self._hold[1], s.face(bx, by))
        if self._place is None:
            found = self.best(s)
            if found is not None:
                self._place = found[1]
        elif before or not self.passable(s, *self._place):
            # one radius a cycle, in turn (see the class docstring); after START only while the
            # taker would not pass to the place (it waits for a free team-mate, `WaitForFreeMate`)
            self._ring = (self._ring + 1) % len(self.RADII)
            found = self.best(s, (self.RADII[self._ring],))
            if found is not None:
                kept = self.score(s, *self._place)
                if kept is None or kept < found[0] - (self.HYSTERESIS if before else 0.0):
                    self._place = found[1]
        if self._place is None:
            x, y = support_place(s)
            return (x, y, s.face(bx, by))
        return (self._place[0], self._place[1], s.face(bx, by))


class SupportSetPlay(Position):
    """Own set play, not the taker: the supporter (and an attacker that does not take it) offer
    themselves for the pass, the defenders block as in play; at least 1.5 m from the ball,
    out of the taker's way."""

    def applies(self, s: PlaySituation) -> bool:
        return True

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        bx, by = s.set_piece_ball
        if s.role == "attacker" and s.deep_taker_role is not None:
            # a defender takes it deep in the own half: up the field for the ball played forward,
            # within a set piece pass (`set_piece_pass_max`), towards the middle
            x, y = bx + DEEP_RECEIVE_AHEAD, 0.5 * by
        elif s.role in ("supporter", "attacker"):
            x, y = support_place(s) if s.ball_known else (bx + 2.0, by)
        else:
            x, y = block_place(s, bx, by, s.side)
        if math.hypot(x - bx, y - by) < 2.0:
            dx, dy = x - bx, y - by
            dn = math.hypot(dx, dy) or 1.0
            x, y = bx + dx / dn * 2.0, by + dy / dn * 2.0
        return (x, y, s.face(bx, by))


class KeepGoalAtSetPlay(Position):
    """The goalkeeper at a set play: on the arc on the way to the ball; at an opponent penalty
    on the goal line."""

    keeper = True
    avoid_ball = False

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        bx, by = s.set_piece_ball
        if s.set_piece == "penalty" and not s.own_set_piece:
            return (-_HL + 0.25, 0.0, s.face(bx, by))
        x, y = keeper_place(s, bx, by)
        return (x, y, s.face(bx, by))


def make_own_set_play(p: StrategyParams) -> Play:
    approach = ApproachParams(motion=p.motion, contact_speed=0.6, align_width=0.05)
    memory = SetPieceMemory()
    penalty = Guarded(lambda s: s.set_piece == "penalty" and s.referee_phase == "set_piece" and s.taker, [
        FinishPlanArbitrator([ShootCorner(1.0, approach, "ShootLeftCorner"), ShootCorner(-1.0, approach, "ShootRightCorner")], "PenaltyKick"),
    ], "OwnPenalty", when="the own penalty is taken by this robot")

    def taker_after_start(s: PlaySituation) -> bool:
        return s.referee_phase == "set_piece" and s.taker and s.set_piece != "penalty"

    taker = Guarded(taker_after_start, [
        WaitAfterSetPiece(memory, "WaitAfterSetPiece"),
        ReleaseBall(memory, "ReleaseBall"),
        TakeSetPiece(memory, approach),
    ], "TakeOwnSetPiece", when="this robot takes the own set piece")
    keeper = Guarded(lambda s: s.role == "goalkeeper", [KeepGoalAtSetPlay("KeepGoalAtOwnSetPlay")], "KeeperAtOwnSetPlay", when="role goalkeeper")
    others = Guarded(lambda s: not s.taker and s.role != "goalkeeper", [
        make_receiver(p),
        KickoffPosition("KickoffPosition"),
        PenaltyPosition("PenaltyPosition"),
        OfferSetPiecePass("OfferSetPiecePass"),
        SupportSetPlay("SupportSetPlay"),
    ], "OthersAtOwnSetPlay", when="not the taker")
    return Guarded(lambda s: s.referee_phase in ("pre_set_piece", "set_piece") and s.own_set_piece and s.set_piece != "dropball", [
        LostAtKickoff("LostAtOwnKickoff"),
        penalty,
        PrepareSetPiece("PrepareSetPiece"),
        taker,
        keeper,
        others,
    ], "OwnSetPlay", when="an own set play")


# ----------------------------------------------------------------------------------------------
# opponent set plays
# ----------------------------------------------------------------------------------------------


class KickoffDefence(Position):
    """Opponent kick-off: in the own half, out of the centre circle, in the way to the goal."""

    def applies(self, s: PlaySituation) -> bool:
        return s.set_piece == "kickoff"

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        r = FIELD.centre_circle_radius + s.params.distance_margin + 0.2
        home = {"attacker": (-r, 0.0), "supporter": (-1.2, 3.0), "defender_left": (-4.0, 2.0),
                "defender_right": (-4.0, -2.0), "defender": (-4.5, 0.0)}
        x, y = home.get(s.role, home["defender"])
        if s.role == "supporter" and s.context.number % 2 == 0:
            y = -y
        return (min(x, -0.5), y, s.face(0.0, 0.0))


class MarkSetPlayReceiver(Position):
    """Opponent free kick, kick-in or corner in the own half: the supporter stands in the way of
    the pass to the opponent most dangerous to receive it (`receiver`: the one nearest to the
    own goal within `RANGE` of the ball, not the taker at it), `AHEAD` from it on the line to
    the ball, out of the keep-off circle, facing the ball. Every other place of the team lies
    on the way from the ball to the own goal; in the tournaments the taker passed past them to a
    team-mate waiting in front of the goal, or the ball ran there, and four goals of eleven came
    within 7 s of such kick-ins. invocation: the supporter, such a set play, the ball short of
    `MAX_X`, a receiver."""

    RANGE = 7.5  # m from the ball (the simple play passes up to 6 m at set plays)
    AT_BALL = 1.5  # m: an opponent this close to the ball takes it
    AHEAD = 1.0  # m from the receiver towards the ball
    MAX_X = 1.0  # m (team frame)

    @staticmethod
    def receiver(s: PlaySituation) -> Point | None:
        bx, by = s.set_piece_ball
        lo, hi = MarkSetPlayReceiver.AT_BALL**2, MarkSetPlayReceiver.RANGE**2
        return opponent_nearest_own_goal(s, "_set_play_receiver", lambda ox, oy: lo <= (ox - bx) ** 2 + (oy - by) ** 2 <= hi)

    def applies(self, s: PlaySituation) -> bool:
        return (s.role == "supporter" and s.set_piece in ("freekick", "throwin", "corner")
                and s.set_piece_ball[0] < self.MAX_X and self.receiver(s) is not None)

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        ox, oy = self.receiver(s) or s.position
        bx, by = s.set_piece_ball
        dx, dy = bx - ox, by - oy
        d = math.hypot(dx, dy) or 1.0
        k = min(self.AHEAD, 0.5 * d)
        return (ox + dx / d * k, oy + dy / d * k, s.face(bx, by))


class KeepDistance(Position):
    """Opponent set play: the positions of play (defenders block the way to the goal, the
    supporter covers, the attacker stands in the way to the goal), out of the keep-off circle."""

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        bx, by = s.set_piece_ball
        keep = s.keep_off
        r = keep[2] + 0.1 if keep is not None else 2.5
        if s.role in ("defender_left", "defender_right", "defender"):
            x, y = block_place(s, bx, by, s.side)
        else:
            gx, gy = -_HL - bx, -by
            gn = math.hypot(gx, gy) or 1.0
            off = 0.0 if s.role == "attacker" else (1.0 if s.context.number % 2 else -1.0) * 1.2
            x, y = bx + (gx * r - gy * off) / gn, by + (gy * r + gx * off) / gn
        return (x, y, s.face(bx, by))


class LeaveKeepOff(Play):
    """Deep inside the keep-off circle of a set play (an opponent's, or a drop ball; the keeper
    too): get out first, straight away from the ball to just beyond the circle, on the field
    and in front of the own goal line, facing the ball. The referee counts a robot that is
    still there after 10 s (issue 4), so a robot that makes no progress (blocked by robots
    standing round it) tries the ways out further round, alternately to either side, every
    `STUCK_TIME`. invocation: `ENTER` inside the circle; commitment: until `LEAVE` inside it.
    At a kick-off the way out leads into the own half; a way whose end (kept on the field) lies
    in the circle is skipped. With the pose lost (pushed about in a crowd, the robot may not see
    enough lines for a while) it still gets away from the ball it sees, in its own frame: the
    rest of the tree needs the pose and would only turn. Memory: since when and from how far in
    it has tried the present way out."""

    ENTER = 0.3  # m inside the circle
    LEAVE = 0.05
    STUCK_TIME = 1.0  # s without getting `PROGRESS` farther out: another way out
    PROGRESS = 0.1  # m
    TURNS = tuple(math.radians(a) for a in (0.0, 50.0, -50.0, 100.0, -100.0, 150.0, -150.0))

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name)
        self.way = 0
        self.since: float | None = None
        self.depth = 0.0

    @staticmethod
    def _sees_ball(s: PlaySituation) -> bool:
        """The robot sees the ball itself: its position relative to the robot is then right even
        with the pose lost (the world model places the ball with the same pose)."""
        return s.ball_known and s.belief.ball.source == "own"

    def _inside(self, s: PlaySituation) -> float | None:
        """How far inside the circle the robot is, or None (no circle to keep off, or the pose
        lost and the ball not seen)."""
        keep = s.keep_off
        if keep is None or (s.own_set_piece and s.taker):
            return None
        cx, cy, r = keep
        if s.pose_known:
            return r - s.distance_to(cx, cy)
        if self._sees_ball(s):  # lost: the ball relative to the robot (at a kick-off on the centre spot)
            return r - s.ball_distance
        return None

    def invocation(self, s: PlaySituation) -> bool:
        d = self._inside(s)
        return d is not None and d > self.ENTER

    def commitment(self, s: PlaySituation) -> bool:
        d = self._inside(s)
        return d is not None and d > self.LEAVE

    def gain_control(self, s: PlaySituation) -> None:
        self.way, self.since, self.depth = 0, s.time, self._inside(s) or 0.0

    def output(self, s: PlaySituation) -> DriveCommand:
        keep = s.keep_off
        assert keep is not None  # inside the domain
        cx, cy, r = keep
        d = self._inside(s) or 0.0
        if d < self.depth - self.PROGRESS:  # getting out: keep the way
            self.since, self.depth = s.time, d
        elif self.since is not None and s.time - self.since > self.STUCK_TIME:
            self.way = (self.way + 1) % len(self.TURNS)
            self.since, self.depth = s.time, d
        if not s.pose_known:  # lost: straight away from the ball seen, in the robot frame
            rx, ry = s.ball_rel
            rn = math.hypot(rx, ry) or 1.0
            a = math.atan2(-ry / rn, -rx / rn) + self.TURNS[self.way]
            v = min(1.0, 0.5 + d)
            return DriveCommand(v * math.cos(a), v * math.sin(a), 0.0, "none", 0.0, False)
        bx, by = s.position
        if s.set_piece == "kickoff":  # out of the circle into the own half
            base = math.atan2(by - cy, -abs(bx - cx) - 0.5)
        else:
            base = math.atan2(by - cy, bx - cx) if (bx - cx) ** 2 + (by - cy) ** 2 > 1e-6 else math.atan2(-cy, -_HL - cx)
        # the way out: the present one, or the next round whose end, kept on the field (a robot
        # beyond the touch line behind a kick-in's ball cannot get out straight away from it),
        # lies outside the circle
        n = len(self.TURNS)
        for k in range(n):
            way = (self.way + k) % n
            a = base + self.TURNS[way]
            x, y = cx + (r + 0.3) * math.cos(a), cy + (r + 0.3) * math.sin(a)
            x = clip(x, -_HL + 0.3, _HL + 0.3)
            y = clip(y, -_HW - 0.3, _HW + 0.3)
            if (x - cx) ** 2 + (y - cy) ** 2 >= (r - 0.05) ** 2:
                self.way = way
                break
        motion = s.params.keeper_motion if s.role == "goalkeeper" else s.params.motion
        return drive(s, (x, y), s.face(cx, cy), motion, avoid_ball=True)


class LostAtKickoff(Play):
    """A kick-off with the pose lost: the rules want every robot in its own half, and the rest
    of the tree needs the pose (it would only turn). The ball lies on the centre spot, so if the
    robot sees it, the ball relative to the robot and the heading (which the world model keeps
    better than the position) tell how far the robot is from the halfway line: it drives
    towards the own half until it is `CLEAR` m inside. invocation: a kick-off being prepared,
    the pose lost, the ball seen by the robot itself, the robot less than `ENTER` m inside its
    half; commitment: less than `CLEAR`."""

    ENTER = 0.6  # m
    CLEAR = 1.0

    @staticmethod
    def _x(s: PlaySituation) -> float | None:
        """The robot's x (team frame) from the ball on the centre spot, or None."""
        if s.pose_known or s.set_piece != "kickoff" or s.referee_phase != "pre_set_piece":
            return None
        if not (s.ball_known and s.belief.ball.source == "own"):
            return None
        rx, ry = s.ball_rel
        c, sn = math.cos(s.heading), math.sin(s.heading)
        return -(c * rx - sn * ry)

    def invocation(self, s: PlaySituation) -> bool:
        x = self._x(s)
        return x is not None and x > -self.ENTER

    def commitment(self, s: PlaySituation) -> bool:
        x = self._x(s)
        return x is not None and x > -self.CLEAR

    def output(self, s: PlaySituation) -> DriveCommand:
        c, sn = math.cos(s.heading), math.sin(s.heading)
        return DriveCommand(-c, sn, 0.0, "none", 0.0, False)  # team -x at 1 m/s, in the robot frame


def make_opponent_set_play(p: StrategyParams) -> Play:
    keeper = Guarded(lambda s: s.role == "goalkeeper", [KeepGoalAtSetPlay("KeepGoalAtOpponentSetPlay")], "KeeperAtOpponentSetPlay", when="role goalkeeper")
    return Guarded(lambda s: s.referee_phase in ("pre_set_piece", "set_piece") and not s.own_set_piece
                   and s.set_piece not in (None, "dropball") and s.phase != "running", [
        LeaveKeepOff("LeaveKeepOff"),
        LostAtKickoff("LostAtOpponentKickoff"),
        keeper,
        WatchSetPlay("WatchSetPlay"),
        KickoffDefence("KickoffDefence"),
        MarkSetPlayReceiver("MarkSetPlayReceiver"),
        KeepDistance("KeepDistance"),
    ], "OpponentSetPlay", when="an opponent set play")


# ----------------------------------------------------------------------------------------------
# drop ball
# ----------------------------------------------------------------------------------------------


class DropBallContest(Position):
    """Drop ball, the team's nearest field player: behind the ball on the way from the own
    goal, just outside the distance, facing the opponent goal; ready to take it at START."""

    def applies(self, s: PlaySituation) -> bool:
        return s.role != "goalkeeper" and (s.role == "attacker" or s.nearest_to_ball)

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        bx, by = s.set_piece_ball
        keep = s.keep_off
        r = keep[2] + 0.05 if keep is not None else 1.5
        gx, gy = _HL - bx, -by
        gn = math.hypot(gx, gy) or 1.0
        return (bx - gx / gn * r, by - gy / gn * r, math.atan2(gy, gx))


class DropBallPosition(Position):
    """Drop ball, the others: the positions of play, out of the 1 m circle."""

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        bx, by = s.set_piece_ball
        if s.role in ("defender_left", "defender_right", "defender"):
            x, y = block_place(s, bx, by, s.side)
        else:
            x, y = support_place(s) if s.ball_known else (bx - 2.0, by)
        return (x, y, s.face(bx, by))


def make_drop_ball(p: StrategyParams) -> Play:
    keeper = Guarded(lambda s: s.role == "goalkeeper", [KeepGoalAtSetPlay("KeepGoalAtDropBall")], "KeeperAtDropBall", when="role goalkeeper")
    return Guarded(lambda s: s.referee_phase == "pre_set_piece" and s.set_piece == "dropball", [
        LeaveKeepOff("LeaveDropBall"),
        keeper,
        DropBallContest("DropBallContest"),
        DropBallPosition("DropBallPosition"),
    ], "DropBall", when="a drop ball is prepared")
