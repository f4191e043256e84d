"""RefereeState as tables of (state, command) -> expected state."""

from dataclasses import dataclass

import pytest

from robot_agent.referee_state import RefereeState


@dataclass(frozen=True)
class Ball:
    x: float
    y: float
    source: str = "own"


NO_BALL = Ball(0.0, 0.0, "none")

# state reached by a command sequence, then one more command -> (phase, set_piece, own)
SETUPS = {
    "stopped": [],
    "pre_own_freekick": [("FREEKICK", "own")],
    "pre_opp_corner": [("CORNER", "opponent")],
    "pre_dropball": [("DROP_BALL", "both")],
    "set_piece_own_kickoff": [("KICKOFF", "own"), ("START", "both")],
    "running": [("START", "both")],
    "ended": [("END_GAME", "both")],
}

TABLE = [
    # (setup, command, target, phase, set_piece, own)
    ("stopped", "START", "both", "running", None, False),
    ("stopped", "STOP", "both", "stopped", None, False),
    ("stopped", "KICKOFF", "own", "pre_set_piece", "kickoff", True),
    ("stopped", "KICKOFF", "opponent", "pre_set_piece", "kickoff", False),
    ("stopped", "FREEKICK", "own", "pre_set_piece", "freekick", True),
    ("stopped", "GOALKICK", "opponent", "pre_set_piece", "goalkick", False),
    ("stopped", "THROWIN", "own", "pre_set_piece", "throwin", True),
    ("stopped", "CORNER", "opponent", "pre_set_piece", "corner", False),
    ("stopped", "PENALTY", "own", "pre_set_piece", "penalty", True),
    ("stopped", "DROP_BALL", "both", "pre_set_piece", "dropball", False),
    ("stopped", "END_GAME", "both", "ended", None, False),
    ("stopped", "GAMEOVER", "both", "ended", None, False),
    ("stopped", "YELLOW_CARD", "own", "stopped", None, False),
    ("pre_own_freekick", "START", "both", "set_piece", "freekick", True),
    ("pre_own_freekick", "STOP", "both", "stopped", None, False),
    ("pre_own_freekick", "CORNER", "opponent", "pre_set_piece", "corner", False),  # the referee changed his mind
    ("pre_own_freekick", "SUBSTITUTION", "own", "pre_set_piece", "freekick", True),
    ("pre_opp_corner", "START", "both", "set_piece", "corner", False),
    ("pre_dropball", "START", "both", "running", None, False),  # both may play at once
    ("set_piece_own_kickoff", "STOP", "both", "stopped", None, False),
    ("set_piece_own_kickoff", "START", "both", "set_piece", "kickoff", True),
    ("set_piece_own_kickoff", "GOAL", "own", "stopped", None, False),
    ("running", "STOP", "both", "stopped", None, False),
    ("running", "START", "both", "running", None, False),
    ("running", "THROWIN", "opponent", "pre_set_piece", "throwin", False),
    ("running", "GOAL", "opponent", "stopped", None, False),
    ("running", "HALF_TIME", "both", "stopped", None, False),
    ("running", "PARK", "both", "stopped", None, False),
    ("running", "RED_CARD", "opponent", "running", None, False),
    ("running", "END_GAME", "both", "ended", None, False),
    ("ended", "START", "both", "ended", None, False),
    ("ended", "STOP", "both", "ended", None, False),
    ("ended", "KICKOFF", "own", "ended", None, False),
    ("ended", "SECOND_HALF", "both", "stopped", None, False),
    ("ended", "FIRST_HALF", "both", "stopped", None, False),
]


def make(setup: str) -> RefereeState:
    r = RefereeState()
    t = 0.0
    for cmd, target in SETUPS[setup]:
        t += 1.0
        r.on_command(cmd, target, t)
    return r


@pytest.mark.parametrize("setup,command,target,phase,set_piece,own", TABLE)
def test_transition(setup, command, target, phase, set_piece, own):
    r = make(setup)
    r.on_command(command, target, 10.0)
    assert (r.phase, r.set_piece, r.own_set_piece) == (phase, set_piece, own)
    if phase != "ended" or setup != "ended" or command in ("SECOND_HALF", "FIRST_HALF"):
        assert r.last_command == command


# set piece -> running: (ball positions over time) -> expected phase after each update
PLAY_ON = [
    # ball does not move: the set piece ends after 7 s
    ([(0.5, Ball(1.0, 1.0)), (3.0, Ball(1.0, 1.0)), (6.9, Ball(1.1, 1.0)), (7.1, Ball(1.1, 1.0))], ["set_piece", "set_piece", "set_piece", "running"]),
    # the ball moved 0.5 m (confirmed by three updates)
    ([(0.5, Ball(1.0, 1.0)), (1.0, Ball(1.6, 1.0)), (1.03, Ball(1.7, 1.0)), (1.06, Ball(1.8, 1.0))], ["set_piece", "set_piece", "set_piece", "running"]),
    # noisy jumps, two in a row, are not a move
    ([(0.5, Ball(1.0, 1.0)), (1.0, Ball(1.8, 1.0)), (1.03, Ball(1.6, 1.0)), (1.06, Ball(1.0, 1.0))], ["set_piece"] * 4),
    # ball unknown: only the time ends it
    ([(0.5, NO_BALL), (5.0, NO_BALL), (7.5, NO_BALL)], ["set_piece", "set_piece", "running"]),
]


@pytest.mark.parametrize("updates,phases", PLAY_ON)
def test_set_piece_ends_when_ball_moved_or_time_is_up(updates, phases):
    r = RefereeState()
    r.on_command("FREEKICK", "opponent", 0.0)
    r.on_command("START", "both", 0.0)
    got = []
    for t, ball in updates:
        r.update(t, ball)
        got.append(r.phase)
    assert got == phases
    if phases[-1] == "running":
        assert r.set_piece is None and not r.own_set_piece


def test_ball_at_set_piece_is_where_the_ball_was_at_start():
    r = RefereeState()
    r.on_command("CORNER", "own", 0.0)
    r.update(0.5, Ball(8.7, 5.7))
    assert r.ball_at_set_piece is None
    r.on_command("START", "both", 1.0)
    assert r.ball_at_set_piece == (8.7, 5.7)
    assert r.set_piece_start_time == 1.0
    # unknown at START: the first known ball afterwards
    r2 = RefereeState()
    r2.on_command("GOALKICK", "opponent", 0.0)
    r2.on_command("START", "both", 1.0)
    assert r2.ball_at_set_piece is None
    r2.update(1.1, Ball(-8.0, 1.0))
    assert r2.ball_at_set_piece == (-8.0, 1.0)


def test_the_set_pieces_ball_is_the_median_of_the_held_balls_sightings():
    # a robot far from the ball sees it 0.35 m off now and then; the one sighting at START was
    # the reference, so that two more ordinary sightings ended the set piece with the ball still
    r = RefereeState()
    r.on_command("THROWIN", "own", 0.0)
    t = 0.0
    for k in range(40):
        t = 0.033 * k
        r.update(t, Ball(-5.1, -5.75 + (0.35 if k % 4 == 3 else 0.0)))
    r.update(t, Ball(-5.1, -6.1))  # the last sighting before START is an outlier
    r.on_command("START", "both", t)
    assert r.ball_at_set_piece == (-5.1, -5.75)
    for k in range(1, 60):
        r.update(t + 0.033 * k, Ball(-5.1, -5.75 + (0.35 if k % 4 == 3 else 0.0)))
    assert r.phase == "set_piece"


def test_score_half_and_log():
    r = RefereeState()
    for cmd, target in [("FIRST_HALF", "both"), ("KICKOFF", "own"), ("START", "both"), ("STOP", "both"), ("GOAL", "own"),
                        ("KICKOFF", "opponent"), ("START", "both"), ("GOAL", "opponent"), ("HALF_TIME", "both"), ("SECOND_HALF", "both")]:
        r.on_command(cmd, target, 1.0)
    assert (r.goals_own, r.goals_opponent, r.half) == (1, 1, 2)
    assert [e[1] for e in r.log][:3] == ["FIRST_HALF", "KICKOFF", "START"]
    assert r.log[2][3] == "set_piece"


def test_unknown_commands_are_ignored_and_bad_targets_refused():
    r = RefereeState()
    r.on_command("START", "both", 0.0)
    r.on_command("DANCE", "both", 1.0)
    assert r.phase == "running" and r.last_command == "START"
    with pytest.raises(ValueError):
        r.on_command("FREEKICK", "blue", 2.0)
    r.on_command("freekick", "own", 3.0)  # RefBox commands are upper case; accept either
    assert r.phase == "pre_set_piece" and r.set_piece == "freekick"


def test_a_start_that_cannot_arrive_is_assumed_only_while_waiting_for_one():
    r = RefereeState()
    assert not r.assume_start(1.0)  # stopped: a STOP may last; nothing is assumed
    r.on_command("CORNER", "own", 2.0)
    assert r.assume_start(9.0) and r.phase == "set_piece" and r.own_set_piece and r.assumed_starts == 1
    assert not r.assume_start(10.0)


def test_a_ball_that_moved_before_any_start_was_heard_means_the_set_piece_was_taken():
    r = RefereeState()
    r.on_command("THROWIN", "opponent", 0.0)
    # the ball is still being placed (the belief follows it): not yet taken as settled
    r.update(0.2, Ball(3.0, 5.0))
    r.update(0.5, Ball(4.0, 5.7))
    assert not r.ball_moved_before_start
    for t in (1.0, 1.5, 2.0, 3.0):  # held still where it was placed
        r.update(t, Ball(4.0, 5.75))
    assert not r.ball_moved_before_start
    r.update(3.1, Ball(4.6, 5.0))  # a sighting away: could be noise
    r.update(3.13, Ball(4.7, 4.9))
    r.update(3.17, Ball(4.0, 5.75))  # back where it was: it was noise
    for i in range(4):
        r.update(3.2 + 0.03 * i, Ball(4.6 + 0.1 * i, 5.0))
    assert not r.ball_moved_before_start  # four sightings in a row are not yet enough
    r.update(3.35, NO_BALL)  # unseen breaks nothing, proves nothing
    r.update(3.4, Ball(5.1, 4.6))
    assert r.ball_moved_before_start
    assert r.assume_start(3.4) and r.phase == "set_piece"
    assert not r.ball_moved_before_start  # only while waiting for a START
    # a new set piece starts afresh
    r.on_command("STOP", "both", 4.0)
    r.on_command("CORNER", "own", 4.0)
    r.update(5.5, Ball(8.7, 5.7))
    assert not r.ball_moved_before_start
