"""shared.lsap: scipy's optimal assignment without the rest of scipy.optimize."""

import subprocess
import sys

import numpy as np
from scipy.optimize import linear_sum_assignment as reference

from shared.lsap import linear_sum_assignment


def test_the_same_assignments_as_scipy_optimize():
    rng = np.random.default_rng(3)
    for _ in range(200):
        cost = rng.random((int(rng.integers(1, 10)), int(rng.integers(1, 10))))
        cost[rng.random(cost.shape) < 0.2] = 1e9  # forbidden pairs, as the obstacle tracker uses them
        got, want = linear_sum_assignment(cost), reference(cost)
        assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])


def test_a_robot_process_does_not_import_scipy_optimize():
    code = (
        "import sys\n"
        "import robot_agent.world_model.obstacles, robot_agent.world_model.localization\n"
        "print('scipy.optimize' in sys.modules, 'scipy.ndimage' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True).stdout
    assert out.split() == ["False", "False"]
