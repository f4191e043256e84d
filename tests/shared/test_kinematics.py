import numpy as np
import pytest

from shared.kinematics import KINEMATICS as K


@pytest.mark.parametrize("v", [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 2.0), (1.5, -0.7, 0.9)])
def test_forward_inverts_inverse(v):
    assert K.forward(K.inverse(*v)) == pytest.approx(v)


def test_matches_the_matrix_form():
    v = np.array([0.3, -1.2, 0.4])
    assert K.inverse(*v) == pytest.approx(tuple(K.matrix @ v))


def test_pure_rotation_turns_all_wheels_equally():
    w = K.inverse(0.0, 0.0, 1.0)
    assert w[0] == pytest.approx(w[1]) == pytest.approx(w[2])


def test_limit_scales_uniformly():
    vx, vy, om = K.limit(5.0, 2.0, 1.0, 80.0)
    assert max(abs(x) for x in K.inverse(vx, vy, om)) == pytest.approx(80.0)
    assert vx / vy == pytest.approx(2.5) and vx / om == pytest.approx(5.0)
    assert K.limit(0.1, 0.0, 0.0, 80.0) == (0.1, 0.0, 0.0)
