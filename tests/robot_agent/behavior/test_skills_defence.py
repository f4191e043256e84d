"""Defence skills in situations: Block stands between the ball and the own goal, Mark goal side
of an opponent."""

import math

import pytest

from robot_agent.behavior.skills import Block, BlockParams, Mark, MarkParams, block_point, mark_point, opponent_to_mark
from robot_agent.behavior.skills.testing import NO_BALL, angle_between, ball, mate, sit, step, team_velocity

GOAL = (-9.0, 0.0)


def between(p, a, b, tol=1e-6):
    """p lies on the segment a-b."""
    ax, ay = a
    bx, by = b
    cross = (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax)
    u = ((p[0] - ax) * (bx - ax) + (p[1] - ay) * (by - ay)) / ((bx - ax) ** 2 + (by - ay) ** 2)
    return abs(cross) < tol and 0.0 < u < 1.0


# --- Block -------------------------------------------------------------------------------------


@pytest.mark.parametrize("bx, by", [(-2.0, 3.0), (3.0, -4.0), (-5.0, 0.0)])
def test_block_point_stands_between_ball_and_goal(bx, by):
    p = block_point(sit(b=ball(bx, by)))
    assert between(p, GOAL, (bx, by))
    assert math.hypot(p[0] - GOAL[0], p[1] - GOAL[1]) == pytest.approx(BlockParams().distance)


def test_block_point_never_beyond_the_ball():
    p = block_point(sit(b=ball(-7.5, 0.0)))  # 1.5 m from the goal
    assert p[0] == pytest.approx(-7.5 - BlockParams().keep_from_ball)
    far = block_point(sit(b=ball(6.0, 0.0)), BlockParams(fraction=0.5))
    assert far[0] == pytest.approx(-9.0 + 7.5)


def test_block_offset_moves_sideways_off_the_line():
    left = block_point(sit(b=ball(0.0, 0.0)), BlockParams(offset=0.7))
    assert left == pytest.approx((-9.0 + 2.6, 0.7))


def test_block_drives_to_the_line_facing_the_ball():
    s = sit(-8.0, 3.0, 0.0, b=ball(-2.0, 3.0), dt=1.0)
    cmd = step(Block(), s)
    tx, ty = block_point(s)
    vx, vy = team_velocity(s, cmd)
    assert math.hypot(vx, vy) > 1.0
    assert angle_between(math.atan2(vy, vx), math.atan2(ty - 3.0, tx + 8.0)) < 0.05
    assert cmd.omega == pytest.approx(0.0)  # already facing the ball (straight along +x)
    s = sit(-8.0, 3.0, math.pi / 2, b=ball(-2.0, 3.0), dt=1.0)
    assert step(Block(), s).omega < 0.0


def test_block_on_its_point_stands_still():
    b = ball(-2.0, 3.0)
    tx, ty = block_point(sit(b=b))
    s = sit(tx, ty, math.atan2(3.0 - ty, -2.0 - tx), b=b, dt=1.0)
    cmd = step(Block(), s)
    assert math.hypot(cmd.vx, cmd.vy) < 1e-6 and abs(cmd.omega) < 1e-6


def test_block_domain():
    assert Block().invocation(sit(b=ball(0.0, 0.0)))
    assert not Block().invocation(sit(b=NO_BALL))
    assert not Block().invocation(sit(b=ball(0.0, 0.0), lost=True))


# --- Mark --------------------------------------------------------------------------------------


def test_mark_stands_goal_side_of_the_opponent():
    s = sit(-6.0, 0.0, 0.0, b=ball(2.0, 0.0), obstacles=[(-4.0, 2.0)], dt=1.0)
    opp = opponent_to_mark(s)
    assert opp == (-4.0, 2.0)
    m = mark_point(opp)
    assert between(m, GOAL, opp)
    assert math.hypot(m[0] - opp[0], m[1] - opp[1]) == pytest.approx(MarkParams().distance)
    cmd = step(Mark(), s)
    vx, vy = team_velocity(s, cmd)
    assert angle_between(math.atan2(vy, vx), math.atan2(m[1], m[0] + 6.0)) < 0.05


def test_mark_chooses_the_opponent_nearest_the_goal_but_not_at_the_ball_nor_a_teammate():
    obstacles = [(-2.0, 1.0), (-5.0, -2.0), (-6.0, 0.5), (3.0, 0.0)]
    s = sit(0.0, 0.0, b=ball(-6.5, 0.5), obstacles=obstacles, mates=[mate(3, -5.0, -2.0)])
    # (-6, 0.5) is at the ball, (-5, -2) is team-mate 3, (3, 0) is in the opponent half
    assert opponent_to_mark(s) == (-2.0, 1.0)
    assert opponent_to_mark(sit(b=ball(0.0, 0.0), obstacles=[(3.0, 0.0)])) is None


def test_mark_domain_and_selector():
    s = sit(b=ball(0.0, 0.0), obstacles=[(-3.0, 0.0)])
    assert Mark().invocation(s)
    assert not Mark().invocation(sit(b=ball(0.0, 0.0)))
    assert not Mark().invocation(sit(b=ball(0.0, 0.0), obstacles=[(-3.0, 0.0)], lost=True))
    picked = Mark(select=lambda s: (1.0, 1.0))
    assert picked.invocation(sit())
    cmd = step(picked, sit(-1.0, -1.0, dt=1.0))  # unknown ball: faces the opponent
    assert cmd.vx > 0.0 and cmd.omega > 0.0
