"""The role rule robots fall back to when the coach is silent: every robot computes the same."""

import pytest

from robot_agent.role_fallback import fallback_role, fallback_roles


@pytest.mark.parametrize(
    "last,expected",
    [
        # one goalkeeper: nobody changes
        ({1: "goalkeeper", 2: "attacker", 3: "defender"}, {1: "goalkeeper", 2: "attacker", 3: "defender"}),
        # two believe they keep the goal (one missed a role change): the lower number keeps it
        ({2: "goalkeeper", 4: "goalkeeper", 3: "attacker"}, {2: "goalkeeper", 3: "attacker", 4: "defender"}),
        # the keeper dropped out: the lowest number takes the goal
        ({2: "attacker", 3: "defender_left", 5: "supporter"}, {2: "goalkeeper", 3: "defender_left", 5: "supporter"}),
        ({}, {}),
    ],
)
def test_the_team_rule(last, expected):
    assert fallback_roles(last) == expected


def test_every_robot_computes_the_same_assignment_from_the_same_team_state():
    # what the coach last listed: each robot's reported role; robots 2 and 4 both claim the goal
    reported = {1: "attacker", 2: "goalkeeper", 3: "defender", 4: "goalkeeper", 5: "supporter"}
    seen = {n: fallback_role(n, reported[n], [(m, r) for m, r in reported.items() if m != n]) for n in reported}
    assert list(seen.values()).count("goalkeeper") == 1 and seen[2] == "goalkeeper" and seen[4] == "defender"
    assert seen == fallback_roles(reported)
