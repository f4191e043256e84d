"""Other robots as constant-velocity tracks (paper 4.2.3): data association by gating and optimal
assignment keeps identities when robots pass close; confirmation, deletion, velocity."""

import math

import numpy as np
import pytest

from robot_agent.interfaces import ObstacleObservation
from robot_agent.world_model.obstacles import ObstacleParams, ObstacleTracker

DT = 1.0 / 30.0


def _crossing(seed, frames=90, sigma=0.05, drop=0.1):
    """Robot A drives +x, robot B drives diagonally through A's path; their centres come within
    about 0.55 m (the robots nearly touch). Sightings in random order, some missing."""
    rng = np.random.default_rng(seed)
    trk = ObstacleTracker()
    ids_a, ids_b, dmin = [], [], math.inf
    for i in range(frames):
        t = i * DT
        a = np.array([-3.0 + 2.0 * t, 0.0])
        b = np.array([-1.5 + 1.5 * t, -2.0 + 1.2 * t])
        dmin = min(dmin, float(np.linalg.norm(a - b)))
        obs = [(float(p[0] + sigma * rng.standard_normal()), float(p[1] + sigma * rng.standard_normal()), 0.5) for p in (a, b) if rng.random() > drop]
        rng.shuffle(obs)
        trk.update(t, obs)
        tr = trk.tracks(t)
        if len(tr) == 2:
            ids_a.append(min(tr, key=lambda k: math.hypot(k.x - a[0], k.y - a[1])).id)
            ids_b.append(min(tr, key=lambda k: math.hypot(k.x - b[0], k.y - b[1])).id)
    return ids_a, ids_b, dmin, trk


@pytest.mark.parametrize("seed", range(5))
def test_identities_survive_a_close_pass(seed):
    ids_a, ids_b, dmin, _ = _crossing(seed)
    assert 0.5 < dmin < 0.65
    assert len(ids_a) > 70
    assert len(set(ids_a)) == 1 and len(set(ids_b)) == 1 and ids_a[0] != ids_b[0]


def test_without_velocity_prediction_identities_swap_sometimes():
    """The same pass with the gate but no motion model (window of one sighting): the test above
    is not vacuous. Nearest-position assignment without prediction swaps or loses tracks."""
    swapped = 0
    for seed in range(5):
        rng = np.random.default_rng(seed)
        trk = ObstacleTracker(ObstacleParams(window=1))
        ids = []
        for i in range(90):
            t = i * DT
            a = np.array([-3.0 + 2.0 * t, 0.0])
            b = np.array([-1.5 + 1.5 * t, -2.0 + 1.2 * t])
            obs = [(float(p[0] + 0.05 * rng.standard_normal()), float(p[1] + 0.05 * rng.standard_normal()), 0.5) for p in (a, b) if rng.random() > 0.1]
            trk.update(t, obs)
            tr = trk.tracks(t)
            if tr:
                ids.append(min(tr, key=lambda k: math.hypot(k.x - a[0], k.y - a[1])).id)
        swapped += len(set(ids)) > 1
    assert swapped >= 1


def test_velocity_confirmation_and_deletion():
    trk = ObstacleTracker()
    for i in range(2):
        trk.update(i * DT, [ObstacleObservation(1.0 + 0.5 * i * DT, 2.0, 0.5)])
    assert trk.tracks(DT) == []  # tentative
    assert len(trk.tracks(DT, include_tentative=True)) == 1
    for i in range(2, 20):
        trk.update(i * DT, [ObstacleObservation(1.0 + 0.5 * i * DT, 2.0 - 1.0 * i * DT, 0.6)])
    (tr,) = trk.tracks(19 * DT)
    assert tr.vx == pytest.approx(0.5, abs=0.1) and tr.vy == pytest.approx(-1.0, abs=0.1)
    assert tr.radius == pytest.approx(0.3)
    # predicted ahead with constant velocity, but no further than max_prediction
    far = trk.tracks(19 * DT + 5.0)[0]
    h = ObstacleParams().max_prediction
    assert (far.x, far.y) == pytest.approx((tr.x + h * tr.vx, tr.y + h * tr.vy), abs=1e-9)
    # a lone false sighting stays tentative and is gone after its first miss
    trk.update(20 * DT, [(tr.x, tr.y, 0.5), (-5.0, -5.0, 0.4)])
    assert len(trk.tracks(20 * DT)) == 1 and len(trk.tracks(20 * DT, include_tentative=True)) == 2
    trk.update(21 * DT, [(tr.x, tr.y, 0.5)])
    assert len(trk.tracks(21 * DT, include_tentative=True)) == 1
    # unseen: deleted after max_misses frames
    for i in range(22, 22 + ObstacleParams().max_misses + 1):
        trk.update(i * DT, [])
    assert trk.tracks(i * DT, include_tentative=True) == []
