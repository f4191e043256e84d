"""Role assignment as a table: active robots and ball in, roles out."""

import pytest

from coach_server.roles import RobotSituation as R
from coach_server.roles import RoleAssigner


@pytest.mark.parametrize(
    "robots,ball,expected",
    [
        ([R(1, -8, 0), R(2, 0, 0), R(3, -4, 2), R(4, -4, -2), R(5, -2, 4)], (1, 0),
         {1: "goalkeeper", 2: "attacker", 3: "defender_left", 4: "defender_right", 5: "supporter"}),
        ([R(1, -8, 0), R(2, 0, 0)], (1, 0), {1: "goalkeeper", 2: "attacker"}),
        ([R(1, -8, 0), R(2, 0, 0), R(3, -4, 2)], (1, 0), {1: "goalkeeper", 2: "attacker", 3: "defender"}),
        # the goalkeeper dropped out: the lowest number takes the goal
        ([R(2, 0, 0), R(3, -4, 2), R(4, -4, -2)], (-3, 2), {2: "goalkeeper", 3: "attacker", 4: "defender"}),
        ([R(1, -8, 0)], None, {1: "goalkeeper"}),
        ([], None, {}),
    ],
)
def test_assignment(robots, ball, expected):
    assert RoleAssigner().assign(robots, ball) == expected


def test_attacker_hysteresis():
    a = RoleAssigner(hysteresis=1.0)
    robots = [R(1, -8, 0), R(2, 0, 0), R(3, 0, 3)]
    assert a.assign(robots, (0.0, 1.0))[2] == "attacker"
    epoch = a.epoch
    # robot 3 is now slightly nearer, but not by more than the hysteresis: no change
    assert a.assign(robots, (0.0, 1.8))[2] == "attacker"
    assert a.epoch == epoch
    # much nearer: the roles change and the epoch increases
    assert a.assign(robots, (0.0, 3.0))[3] == "attacker"
    assert a.epoch == epoch + 1
