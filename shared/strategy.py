"""The team's strategy parameters (paper 5.2: "the coach computer might change some parameters of
the team strategy like the readiness to play passes or the aggressiveness of the team"): one
typed, validated model that the coach holds, the REST API changes and the robots receive.

Every change is validated whole: a value out of its range, of the wrong type or a name that is
not a parameter refuses the change (the coach's API answers 422 naming the field and why) and
nothing of it is applied.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, Optional

from pydantic import BaseModel, ConfigDict, Field, create_model

FORMATIONS = ("balanced", "offensive", "defensive")


class StrategyParameters(BaseModel):
    """The live strategy of a team.

    - `pass_readiness` 0..1: 0 never passes in open play, 1 passes whenever a team-mate is
      better placed.
    - `aggressiveness` 0..1: how far up the field the team presses and how far out it shoots.
    - `defensive_line` m (team frame, own goal at x = -9): the defenders never stand farther up.
    - `set_piece_distance` m: the distance kept from the ball at opponent set plays (the MSL
      rules ask for at least 2 m).
    - `kick_speed` m/s of a shot (the kicker's limit is 7).
    - `formation`: which roles the coach fills with five robots: `balanced` (a supporter and two
      defenders in attack, two defenders and a supporter in defence), `offensive` (two supporters
      and one defender), `defensive` (three defenders, no supporter).
    """

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)

    pass_readiness: float = Field(0.5, ge=0.0, le=1.0)
    aggressiveness: float = Field(1.0, ge=0.0, le=1.0)
    defensive_line: float = Field(-2.0, ge=-7.0, le=5.0)
    set_piece_distance: float = Field(2.0, ge=2.0, le=5.0)
    kick_speed: float = Field(7.0, ge=1.0, le=7.0)
    formation: Literal["balanced", "offensive", "defensive"] = "balanced"

    def changed(self, **update: Any) -> "StrategyParameters":
        """A new set with `update` applied; raises pydantic.ValidationError (nothing applied)."""
        return StrategyParameters.model_validate({**self.model_dump(), **update})

    def as_params(self) -> dict[str, float | str]:
        return self.model_dump()


# The team strategy parameters a behaviour plays best with: a team whose robots play it starts
# with these, under the ones its configuration sets (`starting_parameters`). The Tribots strategy
# plays the offensive formation: against the simple play, whose defenders never attack the ball,
# two supporters and one defender kept the ball in the opponent half (territory 0.58) and
# conceded 3 goals in 10 games (`tribots tournament --games 10 --seed 61`, session 28); the
# balanced formation conceded 10-12 in seeds 51-60 (session 27).
BEHAVIOR_STRATEGY: dict[str, dict[str, Any]] = {"tribots": {"formation": "offensive"}}


def starting_parameters(behavior: str | None, configured: dict[str, Any]) -> StrategyParameters:
    """The parameters a team starts with: its behaviour's (`BEHAVIOR_STRATEGY`), then the
    defaults, under those its configuration names (validated: raises pydantic.ValidationError)."""
    return StrategyParameters.model_validate({**BEHAVIOR_STRATEGY.get(behavior or "", {}), **configured})


class _Update(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)

    def values(self) -> dict[str, Any]:
        """The parameters this change names."""
        return self.model_dump(exclude_none=True)


def _optional(name: str) -> tuple[Any, Any]:
    """A parameter of StrategyParameters as an optional field under the same constraints."""
    f = StrategyParameters.model_fields[name]
    kind = Annotated[f.annotation, *f.metadata] if f.metadata else f.annotation
    return (Optional[kind], None)  # noqa: UP007 - None stays outside the constraints


# A change of some strategy parameters (the others stay as they are), under the same rules: each
# field is StrategyParameters' own, with None for "not changed".
StrategyUpdate = create_model(
    "StrategyUpdate",
    __base__=_Update,
    __doc__="A change of some strategy parameters (the others stay as they are), under the same rules.",
    **{name: _optional(name) for name in StrategyParameters.model_fields},
)
