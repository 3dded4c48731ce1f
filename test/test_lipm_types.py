"""Tests of nao_walk.lipm.types: parameter validation and derived values, side, CoM state, phase."""
from __future__ import annotations

import dataclasses
import math

import pytest

from nao_walk.lipm.types import (ComState, LipmError, LipmParams, PendulumPhase, Side, Status,
                                 Step)

P = LipmParams()
K = P.k


def test_k_and_nominal_phase_hand_values():
    assert K == pytest.approx(math.sqrt(9.81 / 0.26))  # 6.1425 1/s
    # cosh(k t_e) = D / (2 y0) = 0.10 / 0.07
    assert P.nominal_half_phase_s == pytest.approx(math.acosh(0.10 / 0.07) / K)
    assert P.nominal_phase_s == pytest.approx(0.2916, abs=1e-4)


@pytest.mark.parametrize('changes, message', [
    ({'com_height_m': 0.0}, 'must be > 0'),
    ({'gravity_mps2': -9.81}, 'must be > 0'),
    ({'dead_time_s': float('inf')}, 'must be finite'),
    ({'min_lateral_y0_m': 0.0}, 'min_lateral_y0_m'),
    ({'min_lateral_y0_m': 0.035}, 'min_lateral_y0_m'),
    ({'foot_separation_m': 0.07}, 'foot_separation_m'),
    ({'origin_x_min_m': 0.001}, 'origin x range'),
    ({'origin_x_max_m': -0.001}, 'origin x range'),
    ({'step_x_min_m': 0.01}, 'step x range'),
    ({'step_x_max_m': -0.01}, 'step x range'),
])
def test_invalid_params_raise_lipm_error(changes, message):
    with pytest.raises(LipmError, match=message):
        LipmParams(**changes)
    assert issubclass(LipmError, ValueError)


def test_params_build_converts_to_float_and_rejects_unknown_keys():
    from nao_walk.description.params import ParamsError, build_params
    p = build_params(LipmParams, {'com_height_m': 1, 'gravity_mps2': '4'})
    assert p.com_height_m == 1.0 and isinstance(p.com_height_m, float)
    with pytest.raises(ParamsError, match='not_a_field'):
        build_params(LipmParams, {'not_a_field': 'x'})
    assert p.k == pytest.approx(2.0)                                   # sqrt(4 / 1)
    assert dataclasses.replace(p, com_height_m=0.26, gravity_mps2=9.81) == P


def test_side_sign_and_other():
    assert int(Side.LEFT) == 1 and int(Side.RIGHT) == -1
    assert Side.LEFT.other is Side.RIGHT and Side.RIGHT.other is Side.LEFT


def test_status_flags_combine():
    st = Status.OK | Status.ORIGIN_LIMITED | Status.STEP_LIMITED
    assert st == 3 and st & Status.STEP_LIMITED and not st & Status.OVERSWING
    assert len({int(f) for f in Status}) == len(list(Status))       # distinct bits


def test_com_state_finite_and_plausible():
    assert ComState(0.1, -0.2, 0.3, -0.4).is_plausible()
    assert ComState(5.0, -5.0, 50.0, -50.0).is_plausible()           # bounds included
    assert not ComState(float('nan'), 0.0, 0.0, 0.0).is_finite()
    for bad in (ComState(5.01, 0, 0, 0), ComState(0, -5.01, 0, 0), ComState(0, 0, 50.1, 0),
                ComState(0, 0, 0, -50.1), ComState(0, 0, float('inf'), 0)):
        assert not bad.is_plausible(), bad


def test_phase_remaining_time_is_never_negative():
    ph = PendulumPhase(side=Side.LEFT, origin=(0.0, 0.0), x0=0.0, xd0=0.0, y0=-0.035, t=0.05,
                       t_b=-0.14, t_e=0.14, step=Step(0.0, -0.1, 0.0), next_origin=(0.0, 0.0),
                       next_x0=0.0, next_xd0=0.0, next_y0=0.035, next_t_b=-0.14)
    assert ph.remaining_s == pytest.approx(0.09) and ph.status == Status.OK
    assert dataclasses.replace(ph, t=0.2).remaining_s == 0.0
    assert math.isclose(P.nominal_phase_s, 2 * P.nominal_half_phase_s)
