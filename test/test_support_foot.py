"""Tests of the FSR support-foot detector and the per-foot CoP."""
from __future__ import annotations

import numpy as np
import pytest

from nao_walk.lipm.phase import Side
from nao_walk.description.names import FSR_NAMES
from nao_walk.estimation.support_foot import (Contact, SupportFootDetector, SupportFootError,
                                   SupportParams, foot_cop)

POS = np.array([[0.07025, 0.0299], [0.07025, -0.0231], [-0.03025, 0.0299], [-0.02965, -0.0191],
                [0.07025, 0.0231], [0.07025, -0.0299], [-0.03025, 0.0191], [-0.02965, -0.0299]])


def forces(left, right):
    return [left / 4] * 4 + [right / 4] * 4


def test_names_and_cop_hand_value():
    assert FSR_NAMES[0] == 'LFsrFL' and FSR_NAMES[-1] == 'RFsrRR' and len(FSR_NAMES) == 8
    cop = foot_cop([10, 0, 10, 0], POS[:4], 1.0)
    assert cop == pytest.approx(((0.07025 - 0.03025) / 2, 0.0299))
    assert foot_cop([0.1, 0, 0, 0], POS[:4], 1.0) is None


def test_hysteresis_and_gait_phase():
    d = SupportFootDetector(positions=POS)
    e = d.update(forces(30, 20))
    assert e.support == Side.LEFT and e.contact == Contact.BOTH
    e = d.update(forces(20, 30))                      # 60 % right: not enough (0.75)
    assert e.support == Side.LEFT and not e.switched
    e = d.update(forces(20, 30), gait_side=Side.RIGHT)  # gait expects right: 0.55 suffices
    assert e.support == Side.RIGHT and e.switched
    e = d.update(forces(30, 20))                      # back to 60 % left: stays right
    assert e.support == Side.RIGHT
    e = d.update(forces(45, 5))
    assert e.support == Side.LEFT and e.contact == Contact.BOTH
    e = d.update(forces(45, 0))
    assert e.contact == Contact.LEFT and e.cop_right is None
    assert e.cop_left == pytest.approx(tuple(POS[:4].mean(axis=0)))


def test_no_contact_and_bad_cells():
    d = SupportFootDetector(initial=Side.RIGHT)
    e = d.update([0.0] * 8, gait_side=Side.LEFT)
    assert e.contact == Contact.NONE and e.support == Side.RIGHT
    e = d.update([float('nan'), -5, 10, 10, 0, 0, 0, 0])
    assert e.bad_cells == 1 and e.left_force_n == 20 and e.support == Side.LEFT
    e = d.update([1, 2, 3])                           # wrong length -> treated as no contact
    assert e.contact == Contact.NONE and e.bad_cells == 8
    with pytest.raises(SupportFootError):
        SupportParams(switch_fraction=0.3)
    with pytest.raises(SupportFootError):
        SupportFootDetector(positions=np.zeros((4, 2)))


def test_foot_load_weights_outer_cells_and_handles_bad_cells():
    import math as _m
    from nao_walk.estimation.support_foot import INNER_WEIGHT, OUTER_WEIGHT, foot_load
    from nao_walk.lipm.phase import Side as _S
    # left foot 10 N on its outer (FL, RL) cells, right foot 10 N on its inner (FL, RL) cells
    f = [5.0, 0.0, 5.0, 0.0, 5.0, 0.0, 5.0, 0.0]
    share, force = foot_load(f, _S.LEFT)
    assert force == 10.0
    assert share == OUTER_WEIGHT / (OUTER_WEIGHT + INNER_WEIGHT)
    assert foot_load(f, _S.RIGHT)[0] == 1.0 - share
    assert foot_load([0.0] * 8, _S.LEFT) == (0.5, 0.0)
    nan = [_m.nan, -3.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0]
    assert foot_load(nan, _S.LEFT) == (0.0, 0.0)
