"""Team play through the coach (paper 5.2): the captain's messages and what a robot remembers of
them.

The robot in ball possession is the team's *captain*; it may tell its team-mates what it is about
to do. There is no negotiation (the link is slow and lossy): a message is an announcement, and a
robot that does not get it still plays reasonably. Messages are untyped text, sent with
`GameContext.outbox` to ``"all"`` and relayed reliably by the coach:

===================================  ==========================================================
message                              meaning
===================================  ==========================================================
``pass <receiver> <x> <y>``          the captain passes to robot ``receiver`` at team-frame
                                     point (x, y): the receiver prepares there, the others keep
                                     off the line from the ball to that point
``pass_off``                         the announced pass will not be played (the captain lost
                                     the ball or chose otherwise)
``setplay_taken``                    the opponent's set play has been taken (the ball moved):
                                     the game runs, even for robots that do not see the ball
                                     (paper 5.3)
===================================  ==========================================================

`TeamMemory` reads each cycle's `GameContext.messages` and keeps the announcements until they
expire, so that behaviours can ask it through the situation.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

log = logging.getLogger(__name__)

__all__ = ["PassAnnouncement", "TeamMemory", "pass_message", "PASS_OFF", "SET_PLAY_TAKEN"]

PASS_OFF = "pass_off"
SET_PLAY_TAKEN = "setplay_taken"


def pass_message(receiver: int, x: float, y: float) -> str:
    """The captain's announcement of a pass to `receiver` at (x, y)."""
    return f"pass {receiver} {x:.2f} {y:.2f}"


@dataclass(frozen=True)
class PassAnnouncement:
    sender: int
    receiver: int
    x: float
    y: float
    time: float  # when it was received (the receiver's clock)


class TeamMemory:
    """What one robot remembers of its team-mates' messages."""

    def __init__(self, number: int, pass_valid: float = 4.0) -> None:
        self.number = number
        self.pass_valid = pass_valid
        self.announced_pass: PassAnnouncement | None = None
        self.set_play_taken_at: float | None = None

    def update(self, time: float, messages: list[tuple[int, str]]) -> None:
        """Read this cycle's messages (sender, text); forget expired announcements."""
        for sender, text in messages:
            words = text.split()
            if not words:
                continue
            head = words[0]
            if head == "pass" and len(words) == 4:
                try:
                    receiver, x, y = int(words[1]), float(words[2]), float(words[3])
                except ValueError:
                    log.debug("malformed pass message %r from %s", text, sender)
                    continue
                self.announced_pass = PassAnnouncement(sender, receiver, x, y, time)
            elif head == PASS_OFF:
                if self.announced_pass is not None and self.announced_pass.sender == sender:
                    self.announced_pass = None
            elif head == SET_PLAY_TAKEN:
                self.set_play_taken_at = time
        a = self.announced_pass
        if a is not None and (time - a.time > self.pass_valid or time < a.time):
            self.announced_pass = None

    def forget_pass(self) -> None:
        """The announced pass is over (played and stopped: `PlaySituation.announced_pass_stopped`)."""
        self.announced_pass = None

    def pass_to_me(self) -> PassAnnouncement | None:
        a = self.announced_pass
        return a if a is not None and a.receiver == self.number else None

    def pass_to_other(self) -> PassAnnouncement | None:
        a = self.announced_pass
        return a if a is not None and a.receiver != self.number and a.sender != self.number else None

    def note_set_play_taken(self, time: float) -> None:
        """This robot saw the set play taken itself."""
        self.set_play_taken_at = time
