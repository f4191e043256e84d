"""Other robots as constant-velocity tracks in the team frame (paper 4.2.3).

The robots on the field cannot be told apart by the vision, so each frame's obstacle sightings
are first associated with the existing tracks (a data association problem), then each track's
motion is estimated as for the ball: a constant-velocity model fitted by linear regression over
a temporal window of its sightings (`ball.fit_linear_equal`, eq. (2)).

Association per frame: every track is predicted to the frame's time; the cost of pairing track i
with sighting j is the squared distance between them; pairs further apart than the gate
(`gate + gate_per_speed * |v_i| * dt`, dt the time since the track's last sighting) are
forbidden. `scipy.optimize.linear_sum_assignment` then finds the assignment of least total cost
(globally optimal, not greedy: when two robots pass close to each other, the pairing that keeps
both predictions consistent wins). Sightings left over start tentative tracks; a track is
confirmed after `confirm_hits` sightings and deleted after `max_misses` frames in a row without
one, or when it has not been seen for `timeout` (a tentative track after its first miss).
"""

from __future__ import annotations

import logging
import math
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from robot_agent.world_model.ball import LinearFit, fit_linear_equal
from shared.lsap import linear_sum_assignment

log = logging.getLogger(__name__)

_FORBIDDEN = 1e9


@dataclass(frozen=True)
class ObstacleParams:
    window: int = 10  # sightings per track in the regression (1/3 s at 30 Hz)
    max_age: float = 0.5  # s: older sightings leave a track's window
    sigma: float = 0.05  # m, noise of a sighting (equal weights)
    ridge: float = 0.0  # s^2 (see ball.fit_linear); confirmation already waits for three sightings
    gate: float = 0.6  # m, between a prediction and a sighting
    gate_per_speed: float = 1.0  # the gate grows by this times the distance the track may have moved
    confirm_hits: int = 3
    max_misses: int = 8  # frames in a row without a sighting
    timeout: float = 0.6  # s
    max_speed: float = 4.0  # m/s: no robot is faster
    max_prediction: float = 0.5  # s
    min_radius: float = 0.2  # m
    max_radius: float = 0.35


class ObstacleTrack(NamedTuple):
    x: float
    y: float
    vx: float
    vy: float
    radius: float
    id: int


@dataclass
class _Track:
    id: int
    obs: deque[tuple[float, float, float]]
    radius: float
    hits: int = 1
    misses: int = 0
    fit: LinearFit | None = None
    last_t: float = 0.0
    confirmed: bool = False
    widths: list[float] = field(default_factory=list)

    def predict(self, t: float, params: ObstacleParams) -> tuple[float, float, float, float]:
        f = self.fit
        assert f is not None
        vx, vy = f.vx, f.vy
        sp = math.hypot(vx, vy)
        if sp > params.max_speed:
            vx, vy = vx * params.max_speed / sp, vy * params.max_speed / sp
        h = min(t - f.t_ref, (self.last_t - f.t_ref) + params.max_prediction)
        return f.x + vx * h, f.y + vy * h, vx, vy


def _xyw(o: object) -> tuple[float, float, float]:
    if isinstance(o, tuple):
        x, y, w = o
        return float(x), float(y), float(w)
    return float(o.x), float(o.y), float(o.width)  # type: ignore[attr-defined]


class ObstacleTracker:
    """See the module docstring. Sightings are team frame (x, y, width) tuples, or objects with
    those attributes (e.g. `interfaces.ObstacleObservation` transformed to the team frame)."""

    def __init__(self, params: ObstacleParams = ObstacleParams()) -> None:
        self.params = params
        self._next_id = 1
        self._tracks: list[_Track] = []

    def reset(self) -> None:
        self._tracks = []

    def _refit(self, tr: _Track) -> None:
        tr.fit = fit_linear_equal(tr.obs, 1.0 / self.params.sigma**2, self.params.ridge)

    def update(self, t: float, observations: Iterable[object]) -> None:
        """One frame's sightings at time t (all of them, possibly none)."""
        p = self.params
        obs = [_xyw(o) for o in observations]
        tracks = self._tracks
        assigned: dict[int, int] = {}
        if tracks and obs:
            cost = np.full((len(tracks), len(obs)), _FORBIDDEN)
            for i, tr in enumerate(tracks):
                px, py, vx, vy = tr.predict(t, p)
                g = p.gate + p.gate_per_speed * math.hypot(vx, vy) * max(t - tr.last_t, 0.0)
                for j, (x, y, _) in enumerate(obs):
                    d2 = (x - px) ** 2 + (y - py) ** 2
                    if d2 <= g * g:
                        cost[i, j] = d2
            rows, cols = linear_sum_assignment(cost)
            for i, j in zip(rows.tolist(), cols.tolist()):
                if cost[i, j] < _FORBIDDEN:
                    assigned[i] = j
        used = set(assigned.values())
        survivors = []
        for i, tr in enumerate(tracks):
            j = assigned.get(i)
            if j is None:
                tr.misses += 1
                if (not tr.confirmed) or tr.misses > p.max_misses or t - tr.last_t > p.timeout:
                    log.debug("obstacle track %d deleted at t=%.3f", tr.id, t)
                    continue
            else:
                x, y, width = obs[j]
                while tr.obs and t - tr.obs[0][0] > p.max_age:
                    tr.obs.popleft()
                tr.obs.append((t, x, y))
                tr.hits += 1
                tr.misses = 0
                tr.last_t = t
                tr.widths.append(width)
                del tr.widths[:-tr.obs.maxlen]  # type: ignore[misc]
                tr.radius = min(max(0.5 * max(tr.widths), p.min_radius), p.max_radius)
                self._refit(tr)
                if tr.hits >= p.confirm_hits:
                    tr.confirmed = True
            survivors.append(tr)
        for j, (x, y, width) in enumerate(obs):
            if j in used:
                continue
            tr = _Track(self._next_id, deque([(t, x, y)], maxlen=p.window), min(max(0.5 * width, p.min_radius), p.max_radius))
            tr.last_t = t
            tr.widths.append(width)
            self._next_id += 1
            self._refit(tr)
            survivors.append(tr)
        self._tracks = survivors

    def tracks(self, t: float, include_tentative: bool = False) -> list[ObstacleTrack]:
        """The confirmed tracks predicted to t with constant velocity (for at most
        `max_prediction` beyond their last sighting)."""
        out = []
        for tr in self._tracks:
            if tr.confirmed or include_tentative:
                x, y, vx, vy = tr.predict(t, self.params)
                out.append(ObstacleTrack(x, y, vx, vy, tr.radius, tr.id))
        return out
