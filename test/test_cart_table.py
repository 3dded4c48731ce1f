import math

import numpy as np
import pytest

from nao_walk.preview.cart_table import CartTable, CartTableError, zmp_of_trajectory


def test_discrete_model_integrates_a_constant_jerk_exactly():
    m = CartTable(0.01, 0.26)
    x = np.array([0.1, 0.2, 0.3])
    for _ in range(50):
        x = m.step(x, 2.0)
    t = 0.5
    assert x == pytest.approx([0.1 + 0.2 * t + 0.3 * t * t / 2 + 2.0 * t ** 3 / 6,
                               0.2 + 0.3 * t + 2.0 * t * t / 2, 0.3 + 2.0 * t], abs=1e-12)


def test_zmp_is_cart_table_relation_per_axis():
    m = CartTable(0.01, 0.26, 9.81)
    state = np.array([[0.02, -0.05], [0.1, 0.0], [1.0, -2.0]])
    assert m.zmp(state) == pytest.approx([0.02 - 0.26 / 9.81, -0.05 + 2 * 0.26 / 9.81])
    assert (m.c @ state)[0] == pytest.approx(m.zmp(state))


def test_zmp_of_lipm_trajectory_is_its_origin():
    # x(t) = r + x0 cosh(k t): the LIPM about origin r has its ZMP exactly at r
    z, g, T = 0.26, 9.81, 0.01
    k = math.sqrt(g / z)
    t = np.arange(0, 0.3, T)
    x = 0.03 + 0.01 * np.cosh(k * t)
    p = zmp_of_trajectory(x, T, z, g)
    assert p.shape == (t.size - 2,)
    assert np.max(np.abs(p - 0.03)) < 2e-5


def test_invalid_parameters_raise():
    with pytest.raises(CartTableError):
        CartTable(0.0, 0.26)
    with pytest.raises(CartTableError):
        CartTable(0.01, float('nan'))
    with pytest.raises(CartTableError):
        zmp_of_trajectory([0.0, 1.0], 0.01, 0.26)
