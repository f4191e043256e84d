"""Role assignment as a table: active robots and the team's situation in, roles out."""

import pytest

from coach_server.roles import FORMATIONS, ROLE_LIMITS, Candidate as C, OptimalRoleAssigner, TeamSituation as T, formation_of

FULL = [C(1, -8, 0, keeper_camera=True), C(2, 0, 0), C(3, -4, 2), C(4, -4, -2), C(5, -2, 4)]


@pytest.mark.parametrize("style", ["balanced", "offensive", "defensive"])
def test_every_formation_respects_the_role_limits(style):
    for situation in FORMATIONS:
        for k in range(0, 9):
            roles = formation_of(situation, k, style)
            assert len(roles) == k
            if k:
                assert roles.count("goalkeeper") == 1
            for role, (lo, hi) in ROLE_LIMITS.items():
                if role != "supporter" or k <= 5:
                    assert roles.count(role) <= hi, (situation, k, role)


@pytest.mark.parametrize(
    "robots,team,expected,situation",
    [
        # defence: the ball deep in our half, nobody of ours has it; robot 3 is nearest the ball
        (FULL, T((-5, 1)), {1: "goalkeeper", 2: "defender_right", 3: "attacker", 4: "supporter", 5: "defender_left"}, "defence"),
        # the same robots with the ball in midfield: robot 2 attacks
        (FULL, T((-0.5, 0)), {1: "goalkeeper", 2: "attacker", 3: "defender_left", 4: "defender_right", 5: "supporter"}, "defence"),
        # attack: a robot of ours has the ball (possession decides whatever the ball's place)
        ([C(1, -8, 0, keeper_camera=True), C(2, -3, 0), C(3, -4, 2), C(4, -4, -2)], T((-3, 0), possession=True),
         {1: "goalkeeper", 2: "attacker", 3: "supporter", 4: "defender"}, "attack"),
        # the goalkeeper dropped out: the robot nearest the goal takes it
        ([C(2, 0, 0), C(3, -4, 2), C(4, -7, -1)], T((-3, 2)), {2: "attacker", 3: "defender", 4: "goalkeeper"}, "defence"),
        # a stuck robot near the ball is not made the attacker
        ([C(1, -8, 0, keeper_camera=True), C(2, 2.2, 0, stuck=True), C(3, 0, 1)], T((2, 0)),
         {1: "goalkeeper", 2: "supporter", 3: "attacker"}, "attack"),
        ([C(1, -8, 0)], T(None), {1: "goalkeeper"}, "defence"),
        ([], T(None), {}, "defence"),
    ],
)
def test_optimal_assignment(robots, team, expected, situation):
    a = OptimalRoleAssigner()
    assert a.assign(robots, team) == expected
    assert a.situation == situation


def test_the_situation_changes_with_hysteresis_on_the_ball():
    a = OptimalRoleAssigner(attack_x=1.0, defend_x=-1.0)
    a.assign(FULL, T((2.0, 0.0)))
    assert a.situation == "attack"
    a.assign(FULL, T((0.0, 0.0)))  # between the thresholds: stays
    assert a.situation == "attack"
    a.assign(FULL, T((-1.5, 0.0)))
    assert a.situation == "defence"
    a.assign(FULL, T((0.5, 0.0)))
    assert a.situation == "defence"


def test_roles_do_not_swap_for_small_gains():
    a = OptimalRoleAssigner(keep_bonus=1.0)
    robots = [C(1, -8, 0, keeper_camera=True), C(2, 0, 0), C(3, 0, 3)]
    assert a.assign(robots, T((0.0, 1.0)))[2] == "attacker"
    epoch = a.epoch
    # robot 3 is now nearer the ball, by less than the keep bonus: nothing changes
    assert a.assign(robots, T((0.0, 1.8)))[2] == "attacker" and a.epoch == epoch
    # by much more: robot 3 attacks, the epoch increases
    assert a.assign(robots, T((0.0, 3.0)))[3] == "attacker" and a.epoch == epoch + 1


def test_a_robot_that_comes_back_rejoins_and_the_goal_stays_with_its_keeper():
    a = OptimalRoleAssigner()
    first = a.assign(FULL, T((-5, 1)))
    without_3 = a.assign([c for c in FULL if c.number != 3], T((-5, 1)))
    assert 3 not in without_3 and sorted(without_3.values()) == sorted(FORMATIONS["defence"][4])
    back = a.assign(FULL, T((-5, 1)))
    assert 3 in back and sorted(back.values()) == sorted(FORMATIONS["defence"][5])
    assert first[1] == without_3[1] == back[1] == "goalkeeper"
