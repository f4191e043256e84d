"""The rules by which the coach waits longer for, and the robot reports more often on, a lossy
uplink (shared/link_quality.py)."""

import math

import pytest

from shared.link_quality import MAX_STATE_HZ, RUN_PROBABILITY, quiet_limit_s, state_rate_hz


@pytest.mark.parametrize(
    "loss, hz",
    [
        (None, 6.0),  # not measured yet: the configuration's rate
        (0.0, 6.0),
        (0.3, 6.0),  # six losses in a row (p = 0.0007) already fill a second at six a second
        (0.5, 10.0),  # ten in a row (p = 0.001)
        (0.7, MAX_STATE_HZ),  # would need twenty a second: capped
    ],
)
def test_the_robot_reports_often_enough_that_the_limit_is_an_unlikely_run_of_losses(loss, hz):
    assert state_rate_hz(6.0, loss, 1.0) == hz


def test_a_run_as_long_as_the_limit_is_at_most_the_run_probability_below_the_cap():
    for loss in (0.1, 0.2, 0.3, 0.4, 0.5, 0.6):
        hz = state_rate_hz(6.0, loss, 1.0)
        assert loss ** math.floor(hz * 1.0) <= RUN_PROBABILITY * 1.0001


@pytest.mark.parametrize(
    "loss, hz, jitter, limit",
    [
        (None, 6.0, 0.5, 1.0),  # nothing measured: the configuration's limit, whatever the latency
        (0.0, 6.0, 0.5, 1.0),
        (0.5, 10.0, 0.0, 1.0),  # the robot sends fast enough: a second is still enough
        (0.5, 6.0, 0.0, 10 / 6.0),  # a robot that does not (an older one): ten states' time
        (0.5, 10.0, 0.58, 1.58),  # late datagrams are not lost ones: plus the latency spread
        (0.7, 15.0, 0.0, 20 / 15.0),
        (0.9, 15.0, 0.5, 3.0),  # never beyond the maximum
    ],
)
def test_the_coach_waits_for_an_unlikely_run_of_losses_plus_the_latency_spread(loss, hz, jitter, limit):
    assert quiet_limit_s(1.0, loss, hz, jitter, 3.0) == pytest.approx(limit)
