"""Tests of the CoM Kalman filter (eq. 8.10-8.15)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from nao_walk.estimation.com_filter import (ComFilter, ComFilterError, ComFilterParams, ComKalman1D,
                                 lipm_transition)
from nao_walk.lipm.phase import ComState, Step

P = ComFilterParams()
K = P.k


def test_single_step_hand_values():
    P = ComFilterParams(covariance='cv', q_pos_m2=1e-6, q_vel_m2ps2=4e-4)
    f = ComKalman1D(P, 0.0, 0.0)
    dt = 0.01
    f.predict(dt, origin=0.0)                 # at rest over the origin: mean stays 0
    p_prior = np.array([[P.init_pos_var_m2 + dt * dt * P.init_vel_var_m2ps2 + P.q_pos_m2,
                         dt * P.init_vel_var_m2ps2],
                        [dt * P.init_vel_var_m2ps2, P.init_vel_var_m2ps2 + P.q_vel_m2ps2]])
    assert f.P == pytest.approx(p_prior)
    f.update(0.01)
    gain = p_prior[:, 0] / (p_prior[0, 0] + P.r_pos_m2)
    assert f.x == pytest.approx(gain[0] * 0.01) and f.v == pytest.approx(gain[1] * 0.01)
    assert f.P == pytest.approx(p_prior - np.outer(gain, p_prior[0, :]))


def test_lipm_prediction_is_exact_flow():
    f = ComKalman1D(P, 0.02, 0.1)
    f.predict(0.05, origin=0.01)
    rel = lipm_transition(K, 0.05) @ np.array([0.01, 0.1])
    assert (f.x, f.v) == pytest.approx((rel[0] + 0.01, rel[1]))
    cv = ComKalman1D(ComFilterParams(model='cv'), 0.02, 0.1)
    cv.predict(0.05)
    assert (cv.x, cv.v) == pytest.approx((0.025, 0.1))
    ext = ComKalman1D(P)
    ext.predict(0.01, prior=(0.3, -0.2))
    assert (ext.x, ext.v) == (0.3, -0.2)
    # covariance propagation: thesis A (cv) vs the LIPM transition
    lp = ComKalman1D(P)
    p0 = lp.P.copy()
    lp.predict(0.01)
    a = lipm_transition(K, 0.01)
    assert lp.P == pytest.approx(a @ p0 @ a.T + np.diag([P.q_pos_m2, P.q_vel_m2ps2]))
    dsf = ComFilter()
    dsf.reset(ComState(0.0, 0.0, 0.1, 0.0))
    dsf.step((0.001, 0.0), 0.01, None)          # double support: constant velocity prior
    assert dsf.state.x == pytest.approx(0.001, abs=2e-4)


@pytest.mark.parametrize('model', ['lipm', 'cv'])
def test_converges_on_noisy_lipm_and_beats_raw(model):
    rng = np.random.default_rng(4)
    dt, sigma = 0.01, 0.005
    params = ComFilterParams(model=model, covariance='lipm' if model == 'lipm' else 'cv',
                             q_pos_m2=1e-6, q_vel_m2ps2=4e-4)
    filt = ComFilter(params)
    # y pendulum of the ideal gait in the support-foot frame: y = -side * 0.035 cosh(k tau),
    # the frame moves to the other foot (0.1 m away) at every switch
    half = math.acosh(0.10 / 0.07) / K
    t = np.arange(0, 6, dt)
    phase_idx = np.floor(t / (2 * half)).astype(int)
    side = np.where(phase_idx % 2 == 0, 1.0, -1.0)
    tau = (t % (2 * half)) - half
    y = -side * 0.035 * np.cosh(K * tau)
    vy = -side * 0.035 * K * np.sinh(K * tau)
    x = np.full_like(t, 0.01)
    est, raw = [], []
    filt.reset(ComState(x[0], y[0] + 0.01, 0.0, 0.0))   # start 1 cm off
    for i in range(t.size):
        if i and phase_idx[i] != phase_idx[i - 1]:
            filt.reframe(Step(0.0, -side[i - 1] * 0.10, 0.0))
        m = (x[i] + rng.normal(0, sigma), y[i] + rng.normal(0, sigma))
        s = filt.step(m, dt, (0.0, 0.0))
        est.append((s.y, s.vy))
        raw.append(m[1])
    est = np.array(est)[100:]
    err = est[:, 0] - y[100:]
    raw_err = np.array(raw)[100:] - y[100:]
    ratio = np.sqrt(np.mean(err ** 2)) / np.sqrt(np.mean(raw_err ** 2))
    assert ratio < (0.5 if model == 'lipm' else 0.75)
    jump = np.diff(phase_idx[100:]) == 0
    fd = np.diff(np.array(raw)[100:]) / dt
    vel_err = (est[1:, 1] - vy[101:])[jump]
    fd_err = (fd - vy[101:])[jump]
    assert np.sqrt(np.mean(vel_err ** 2)) < 0.15 * np.sqrt(np.mean(fd_err ** 2))


def test_bad_inputs_and_reframe():
    f = ComFilter()
    s = f.step((float('nan'), 0.0), 0.01)
    assert not f.initialised and s == ComState(0.0, 0.0, 0.0, 0.0)
    f.step((0.01, -0.04), 0.01)
    assert f.initialised
    f.step((float('nan'), float('inf')), 0.01)        # prediction only
    assert f.state.is_finite()
    before = f.state
    f.step((0.01, -0.04), float('nan'))               # no prediction, update only
    assert f.state.is_finite()
    f.reframe(Step(0.05, -0.1, 0.0))
    assert f.state.x == pytest.approx(f.state.x) and f.state.y == pytest.approx(before.y + 0.1, abs=0.01)
    with pytest.raises(ComFilterError):
        ComFilterParams(r_pos_m2=0.0)
    with pytest.raises(ComFilterError):
        ComFilterParams(model='foo')
    from nao_walk.description.params import build_params
    assert build_params(ComFilterParams, {'r_pos_m2': 1e-4, 'model': 'cv'}).model == 'cv'


def test_com_estimator_pipeline_projection_and_switch():
    from nao_walk.estimation.com_filter import ComEstimator
    from nao_walk.lipm.phase import Side
    from nao_walk.description.transforms import from_rpy_xyz, inverse
    # world: left sole at (0, 0.05), right sole at (0.06, -0.05); torso pitched 0.1 rad
    T_w_torso = from_rpy_xyz([0.0, 0.1, 0.0], [0.02, 0.0, 0.33])
    T_w_l = from_rpy_xyz([0, 0, 0], [0.0, 0.05, 0.0])
    T_w_r = from_rpy_xyz([0, 0, 0], [0.06, -0.05, 0.0])
    com_w = np.array([0.03, 0.01, 0.26])
    inv = inverse(T_w_torso)
    T_t_l, T_t_r = inv @ T_w_l, inv @ T_w_r
    com_t = (inv @ np.append(com_w, 1.0))[:3]
    est = ComEstimator()   # static robot: double-support (constant-velocity) prior
    left = [10.0] * 4 + [0.0] * 4
    for _ in range(50):
        out = est.update(0.01, com_t, T_t_l, T_t_r, [0, 0, 0], left, Side.LEFT, None)
    assert out.support == Side.LEFT and out.contact == 'left'
    assert out.measured_xy == pytest.approx((0.03, -0.04), abs=1e-9)    # CoM - left sole
    assert out.com_height_m == pytest.approx(0.26)
    assert out.pitch == pytest.approx(0.1, abs=1e-3)
    right = [0.0] * 4 + [10.0] * 4
    out = est.update(0.01, com_t, T_t_l, T_t_r, [0, 0, 0], right, Side.RIGHT, None)
    assert out.switched and (out.step.x, out.step.y) == pytest.approx((0.06, -0.10))
    assert out.measured_xy == pytest.approx((-0.03, 0.06), abs=1e-9)    # CoM - right sole
    assert out.state.x == pytest.approx(-0.03, abs=2e-3) and out.state.y == pytest.approx(0.06, abs=2e-3)
    nan = est.update(0.01, [np.nan] * 3, T_t_l, T_t_r, [np.nan] * 3, [np.nan] * 8, None, None)
    assert nan.state.is_finite()
