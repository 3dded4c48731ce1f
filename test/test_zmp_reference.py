import math

import numpy as np
import pytest

from nao_walk.preview.zmp_reference import (ZmpPlan, ZmpReferenceError, footstep_plan,
                                            sample_reference)


def test_fig57_plan_alternates_feet_and_advances_one_step_per_phase():
    plan = footstep_plan(4, 0.06, 0.10, 0.4, first_side=1, start_s=0.5, transition_s=0.0)
    t = np.array([0.25, 0.7, 1.1, 1.5, 1.9, 2.3, 2.8, 10.0])
    ref = sample_reference(plan, t)
    assert ref[:, 0] == pytest.approx([0.0, 0.0, 0.06, 0.12, 0.18, 0.24, 0.21, 0.21])
    assert ref[:, 1] == pytest.approx([0.0, 0.05, -0.05, 0.05, -0.05, 0.05, 0.0, 0.0])


def test_transition_is_linear_and_centred_on_the_support_change():
    plan = ZmpPlan(np.array([[0.0, 0.05], [0.06, -0.05]]), np.array([0.4, math.inf]), 0.04)
    ref = sample_reference(plan, [0.379, 0.39, 0.40, 0.41, 0.421])
    assert ref[:, 1] == pytest.approx([0.05, 0.025, 0.0, -0.025, -0.05])
    assert ref[2, 0] == pytest.approx(0.03)


def test_invalid_plans_raise():
    with pytest.raises(ZmpReferenceError):
        ZmpPlan(np.zeros((2, 2)), np.array([math.inf, 1.0]))
    with pytest.raises(ZmpReferenceError):
        ZmpPlan(np.zeros((2, 2)), np.array([0.4]))
    with pytest.raises(ZmpReferenceError):
        footstep_plan(2, 0.06, 0.1, 0.0)
