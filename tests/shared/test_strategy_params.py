"""The strategy parameters' model: its rules, and that robots play its defaults before the coach
changes anything."""

import pytest
from pydantic import ValidationError

from shared.strategy import StrategyParameters, StrategyUpdate


def test_defaults_are_what_the_strategy_plays_without_the_coach():
    from robot_agent.behavior.strategy.params import TeamStrategy

    defaults = StrategyParameters().model_dump()
    team = TeamStrategy()
    for name in ("pass_readiness", "aggressiveness", "defensive_line", "set_piece_distance", "kick_speed"):
        assert getattr(team, name) == defaults[name], name


@pytest.mark.parametrize("bad", [{"pass_readiness": -0.1}, {"kick_speed": 9.0}, {"formation": "diamond"},
                                 {"aggressiveness": "0.5"}, {"aggressiveness": True}, {"nope": 1}])
def test_a_bad_change_is_refused_and_nothing_changes(bad):
    p = StrategyParameters()
    with pytest.raises(ValidationError):
        p.changed(**{"pass_readiness": 0.7, **bad})
    with pytest.raises(ValidationError):
        StrategyUpdate.model_validate(bad)
    assert p == StrategyParameters()


def test_an_update_names_only_what_it_changes():
    assert StrategyUpdate.model_validate({"aggressiveness": 1}).values() == {"aggressiveness": 1.0}
