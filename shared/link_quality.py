"""How long a silent robot is still taken for present, and how often a robot reports on a lossy
link (issue 5: a robot that drops out is replaced within a second, roles do not swap back and
forth).

The coach takes a robot for gone after `inactive_after_s` (1 s) without a state from it. On a
lossy link a run of lost states is enough to pass that limit while the robot plays on: at 50 %
loss and six states a second, a second of silence happens about once a minute per robot, and
each false drop-out changes the roles of the whole team twice (gone, back). Both ends therefore
adapt to the loss the coach measures on the robot's uplink (from gaps in the robot's datagram
sequence numbers, `shared.transport.PeerLink.rx_loss`), which it tells the robot
(`LinkQualityMsg`):

- the robot sends its state more often, so that a run of losses as long as the limit becomes as
  unlikely as `RUN_PROBABILITY` (`state_rate_hz`);
- the coach waits for as many lost states as make such a run that unlikely, plus the spread of
  the link's latency (late datagrams are not lost ones), never beyond `max_s` (`quiet_limit_s`).

On a perfect link both are what the configuration says.
"""

from __future__ import annotations

import math

RUN_PROBABILITY = 1e-3  # chance of a run of losses long enough to be taken for a drop-out
MAX_STATE_HZ = 15.0  # every other cycle of the 30 Hz loop


def _run_length(loss: float) -> float:
    """Losses in a row that happen with probability RUN_PROBABILITY."""
    return math.log(RUN_PROBABILITY) / math.log(loss)


def state_rate_hz(base_hz: float, loss: float | None, limit_s: float) -> float:
    """How often a robot whose uplink loses `loss` of its datagrams sends its state, so that the
    coach's `limit_s` of silence is a run of losses of probability RUN_PROBABILITY at most (never
    below the configured `base_hz`, never above MAX_STATE_HZ)."""
    if loss is None or loss <= 0.0 or limit_s <= 0.0:
        return base_hz
    loss = min(loss, 0.95)
    return max(base_hz, min(MAX_STATE_HZ, math.ceil(_run_length(loss)) / limit_s))


def quiet_limit_s(base_s: float, loss: float | None, state_hz: float, jitter_s: float, max_s: float) -> float:
    """How long the coach waits for a state before it takes the robot for gone: `base_s`, or,
    on a lossy link, as long as a run of losses of probability RUN_PROBABILITY lasts at the
    robot's `state_hz`, plus the link's latency spread `jitter_s`; at most `max_s`."""
    if loss is None or loss <= 0.0:
        return base_s
    loss = min(loss, 0.95)
    run = math.ceil(_run_length(loss)) / max(state_hz, 1e-3) + max(0.0, jitter_s)
    return max(base_s, min(max_s, run))
