"""The behaviours that exist because of perception (paper 5.3):

- ``FaceBallForStereo``: the goalkeeper turns towards the ball so that both of its cameras (the
  omnidirectional one and the forward perspective camera of 80 degrees aperture) see it, for the
  3D reconstruction of a lifted ball;
- ``ScanForBall``: the goalkeeper, not seeing the ball, turns left and right so that the ball is
  not hidden in a dead angle of the mirror mount;
- ``SpreadOut``: when nobody knows where the ball is, the field players spread over the field
  (a spot for each role), turning, so that every area is watched by someone;
- ``WatchSetPlay``: at an opponent set play the ball is often hidden behind opponents; one robot
  takes a place from which it sees the ball (within camera range, no robot in the line of sight,
  at the legal distance) and tells its team-mates (``setplay_taken`` to all) when the set play
  has been taken, i.e. the ball moved.
"""

from __future__ import annotations

import math

from robot_agent.behavior.skills import drive
from robot_agent.behavior.skills.situation import Point, clip
from robot_agent.behavior.strategy.common import Play, Position, keep_outside
from robot_agent.behavior.strategy.situation import PlaySituation
from robot_agent.behavior.strategy.team import SET_PLAY_TAKEN
from robot_agent.interfaces import DriveCommand
from shared.geometry import FIELD, ROBOT

__all__ = ["FaceBallForStereo", "ScanForBall", "SpreadOut", "WatchSetPlay", "SPREAD", "watch_place"]

_HL, _HW = FIELD.half_length, FIELD.half_width

# spots when nobody knows the ball: together they watch the whole field (camera range ~5 m)
SPREAD: dict[str, Point] = {
    "attacker": (3.0, 0.0),
    "supporter": (0.0, 3.5),
    "defender_left": (-4.5, 2.8),
    "defender_right": (-4.5, -2.8),
    "defender": (-4.5, 0.0),
}


class FaceBallForStereo(Play):
    """The goalkeeper turns on the spot to face the ball, so that it is in the perspective
    camera's view as well as in the omnidirectional one (5.3). invocation: the ball known, more
    than `keeper_stereo_angle` off the heading, and not rolling fast (then saving comes first);
    commitment: more than a third of that off."""

    def _off(self, s: PlaySituation) -> float:
        return abs(s.ball_bearing)

    def invocation(self, s: PlaySituation) -> bool:
        return s.pose_known and s.ball_known and s.ball_speed < 1.0 and self._off(s) > s.params.keeper_stereo_angle

    def commitment(self, s: PlaySituation) -> bool:
        return s.pose_known and s.ball_known and s.ball_speed < 1.0 and self._off(s) > s.params.keeper_stereo_angle / 3.0

    def output(self, s: PlaySituation) -> DriveCommand:
        bx, by = s.ball
        return drive(s, s.position, s.direction_to(bx, by), s.params.keeper_motion, avoid=False)


class ScanForBall(Play):
    """The goalkeeper without the ball: in front of the goal centre, turning left and right
    (`keeper_scan_amplitude`, period `keeper_scan_period`) so that the ball does not stay hidden
    in a dead angle of the mirror mount (5.3). invocation: the ball unknown."""

    def invocation(self, s: PlaySituation) -> bool:
        return s.pose_known and not s.ball_known

    def output(self, s: PlaySituation) -> DriveCommand:
        p = s.params
        scan = p.keeper_scan_amplitude * math.sin(2.0 * math.pi * s.time / p.keeper_scan_period)
        return drive(s, (-_HL + p.keeper_radius, 0.0), scan, p.keeper_motion)


class SpreadOut(Position):
    """Nobody knows the ball: go to the role's spot (`SPREAD`; a second supporter on the other
    side) turning, so that together the field players watch the whole field (5.3).
    invocation: the ball unknown."""

    search_turn = True

    def applies(self, s: PlaySituation) -> bool:
        return not s.ball_known

    def place(self, s: PlaySituation) -> tuple[float, float, float | None]:
        x, y = SPREAD.get(s.role, SPREAD["defender"])
        if s.role == "supporter" and s.context.number % 2 == 0:
            y = -y
        return (x, y, None)


def _sees(s: PlaySituation, x: float, y: float, ball: Point) -> bool:
    """No robot stands in the line of sight from (x, y) to the ball."""
    bx, by = ball
    dx, dy = bx - x, by - y
    ln2 = dx * dx + dy * dy
    if ln2 < 1e-9:
        return True
    for ox, oy, r in s.obstacles:
        if (ox - s.belief.x) ** 2 + (oy - s.belief.y) ** 2 < 0.09:
            continue  # this robot itself
        u = ((ox - x) * dx + (oy - y) * dy) / ln2
        if u <= 0.05 or u >= 0.95:
            continue
        if (x + u * dx - ox) ** 2 + (y + u * dy - oy) ** 2 < (r + 0.12) ** 2:
            return False
    return True


def watch_place(s: PlaySituation) -> Point:
    """A place `watch_distance` (at least the keep-off radius) from the set play's ball with a
    free line of sight to it, on the field, as near as possible to the way to the own goal (so
    that the watcher also stands in the way)."""
    bx, by = s.set_piece_ball
    keep = s.keep_off
    r = max(s.params.watch_distance, keep[2] + 0.1 if keep is not None else 0.0)
    r = min(r, 4.5)  # the camera recognises the ball up to ~5 m
    base = math.atan2(-by, -_HL - bx)
    for k in range(13):
        a = base + math.radians(20.0) * ((k + 1) // 2) * (1 if k % 2 else -1)
        x, y = bx + r * math.cos(a), by + r * math.sin(a)
        if not FIELD.in_field(x, y, -0.3):
            continue
        if _sees(s, x, y, (bx, by)):
            return (x, y)
    x, y = bx + r * math.cos(base), by + r * math.sin(base)
    return (clip(x, -_HL + 0.5, _HL - 0.5), clip(y, -_HW + 0.5, _HW - 0.5))


class WatchSetPlay(Play):
    """At an opponent set play (not a kick-off: the ball is on the centre spot, seen by all) the
    watcher (`PlaySituation.watcher`: the attacker) stands where it sees the ball (`watch_place`)
    facing it; after START, once the ball moved `watch_moved` from where it lay, it tells the
    team ``setplay_taken`` (to all) and notes it itself, so that the team plays on at once (5.3).

    invocation: an opponent set play being prepared or taken, not a kick-off, this robot the
    watcher. Memory: the place (chosen as it gains control, kept for the set play) and whether
    it has told (updated in `transition`)."""

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name)
        self.place: Point | None = None
        self.ball_at: Point | None = None
        self.told = False
        self.active = False

    def invocation(self, s: PlaySituation) -> bool:
        return (s.pose_known and s.referee_phase in ("pre_set_piece", "set_piece") and s.phase != "running"
                and not s.own_set_piece and s.set_piece not in (None, "kickoff", "dropball") and s.watcher)

    def gain_control(self, s: PlaySituation) -> None:
        self.active = True
        self.place = watch_place(s)
        self.told = False
        self.ball_at = None

    def lose_control(self, s: PlaySituation) -> None:
        self.active = False
        self.place = None

    def transition(self, s: PlaySituation) -> None:
        if not self.active:
            return
        if s.referee_phase == "pre_set_piece":
            self.told = False
            self.ball_at = s.ball if s.ball_known else self.ball_at
            if self.ball_at is not None and (self.place is None or math.hypot(self.place[0] - self.ball_at[0], self.place[1] - self.ball_at[1]) > 4.6):
                self.place = watch_place(s)
            return
        if s.referee_phase == "set_piece" and not self.told and s.ball_known:
            ref = s.context.referee
            at = self.ball_at or (ref.ball_at_set_piece if ref is not None else None)
            if at is None:
                self.ball_at = s.ball
                return
            if math.hypot(s.ball[0] - at[0], s.ball[1] - at[1]) >= s.params.watch_moved:
                self.told = True
                s.context.outbox.append(("all", SET_PLAY_TAKEN))
                if s.memory is not None:
                    s.memory.note_set_play_taken(s.time)

    def output(self, s: PlaySituation) -> DriveCommand:
        place = self.place if self.place is not None else watch_place(s)
        x, y = keep_outside(place[0], place[1], s.keep_off)
        bx, by = s.set_piece_ball
        keep = s.keep_off
        extra = ((keep[0], keep[1], max(keep[2] - ROBOT.radius - 0.25, 0.1)),) if keep is not None else ()
        return drive(s, (x, y), s.face(bx, by), s.params.motion, avoid_ball=True, extra_obstacles=extra)
