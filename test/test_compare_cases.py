import math

import numpy as np
import pytest

from nao_walk.tools.compare_cases import Case, deterministic, support_margin


def test_support_margin_is_signed_distance_to_the_hull_edge():
    square = np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.0, 0.1], [0.05, 0.05]])
    assert support_margin(square, np.array([0.05, 0.05])) == pytest.approx(0.05)
    assert support_margin(square, np.array([0.02, 0.05])) == pytest.approx(0.02)
    assert support_margin(square, np.array([0.13, 0.05])) == pytest.approx(-0.03)
    assert math.isnan(support_margin(square[:2], np.array([0.0, 0.0])))
    assert math.isnan(support_margin(np.array([[0, 0], [1, 1], [2, 2.0]]), np.zeros(2)))


def test_case_key_and_deterministic_fields():
    c = Case('preview', 'push', 1, 0.2, 30.0, push_time_s=4.0, push_n=(0.0, 10.0, 0.0), tag='left:1')
    assert c.key == 'preview|push|left:1|seed1|vx0.2|push4:0,10'
    res = {'key': c.key, 'survived': True, 'compute_model_us': 3.0, 'wall_s': 1.0}
    assert deterministic(res) == {'key': c.key, 'survived': True}
