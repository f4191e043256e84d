"""The robot's own role rule for when the coach is silent (paper 5.2: every robot makes its own
decisions and plays on when communication breaks down).

A robot keeps the role the coach gave it while the coach is silent. After `fallback_after_s`
seconds of silence it applies `fallback_role`, a rule that every robot of the team computes the
same way from what it last knew: the last team state the coach sent (each team-mate's number
and the role it reported) and its own role. So two robots that both believe they are the
goalkeeper (one missed the role change that made the other the keeper) agree within the
fallback time on which of them keeps the goal:

1. the last known roles of the robots the coach last listed, and this robot's own;
2. exactly one goalkeeper among them: everybody keeps the role it has;
3. no goalkeeper: the lowest-numbered of them takes the goal;
4. several: the lowest-numbered claimant keeps it, the others become `RELIEVED_KEEPER_ROLE`.

When the coach is heard again, its assignment counts again at once (the loop restores the
coach's last role until the coach sends a new one).
"""

from __future__ import annotations

from collections.abc import Iterable

GOALKEEPER = "goalkeeper"
RELIEVED_KEEPER_ROLE = "defender"  # a goalkeeper that gives up the goal defends near it


def fallback_roles(last_roles: dict[int, str]) -> dict[int, str]:
    """The fallback assignment of the whole team from the last known roles (number -> role)."""
    roles = dict(last_roles)
    keepers = sorted(n for n, r in roles.items() if r == GOALKEEPER)
    if not roles:
        return roles
    if not keepers:
        roles[min(roles)] = GOALKEEPER
    for n in keepers[1:]:
        roles[n] = RELIEVED_KEEPER_ROLE
    return roles


def fallback_role(number: int, own_role: str, mates: Iterable[tuple[int, str]]) -> str:
    """This robot's role by the fallback rule; `mates`: (number, last reported role) of the
    team-mates in the coach's last team state."""
    last = {n: r for n, r in mates if n != number}
    last[number] = own_role
    return fallback_roles(last)[number]
