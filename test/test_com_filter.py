"""Tests of the CoM Kalman filter (eq. 8.10-8.15)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from nao_walk.estimation.com_filter import (ComFilter, ComFilterError, ComFilterParams, ComKalman1D,
                                 lipm_transition)
from nao_walk.lipm.phase import ComState, Step

P = ComFilterParams(q_offset_m2=0.0)     # the thesis' 2-state filter
K = P.k


def test_single_step_hand_values():
    P = ComFilterParams(covariance='cv', q_pos_m2=1e-6, q_vel_m2ps2=4e-4, q_offset_m2=0.0)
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
    cv = ComKalman1D(ComFilterParams(model='cv', q_offset_m2=0.0), 0.02, 0.1)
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
    dsf = ComFilter(P)
    dsf.reset(ComState(0.0, 0.0, 0.1, 0.0))
    dsf.step((0.001, 0.0), 0.01, None)          # double support: constant velocity prior
    assert dsf.state.x == pytest.approx(0.001, abs=2e-4)


@pytest.mark.parametrize('model', ['lipm', 'cv'])
def test_converges_on_noisy_lipm_and_beats_raw(model):
    rng = np.random.default_rng(4)
    dt, sigma = 0.01, 0.005
    params = ComFilterParams(model=model, covariance='lipm' if model == 'lipm' else 'cv',
                             q_pos_m2=1e-6, q_vel_m2ps2=4e-4, q_offset_m2=0.0)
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


def _sagittal_walk_velocity_error(params: ComFilterParams, origin_error_m: float) -> tuple[float, float]:
    """Periodic sagittal LIPM walk, 0.25 s phases, whose true origin lies ``origin_error_m``
    ahead of the one the filter is told; 0.5 mm measurement noise. Returns the filter's mean
    velocity error over the last 4 s [m/s] and its final offset estimate [m]."""
    rng = np.random.default_rng(7)
    dt, phase, amp = 0.01, 0.25, 0.02          # x - r_true = amp sinh(k tau), tau in [-T/2, T/2]
    n_phase = round(phase / dt)
    step = 2 * amp * math.sinh(K * phase / 2)  # 0.084 m per phase: 0.34 m/s
    filt = ComFilter(params)
    filt.reset(ComState(-step / 2, 0.0, amp * K, 0.0))
    err = []
    for i in range(round(8.0 / dt)):
        k_in = i % n_phase
        if i and k_in == 0:
            filt.reframe(Step(step, 0.0, 0.0))
        tau = (k_in + 1) * dt - phase / 2
        x_true = origin_error_m + amp * math.sinh(K * tau)
        v_true = amp * K * math.cosh(K * tau)
        s = filt.step((x_true + rng.normal(0, 5e-4), 0.0), dt, (0.0, 0.0))
        if i * dt >= 4.0:
            err.append(s.vx - v_true)
    return float(np.mean(err)), filt.fx.offset


def test_offset_state_removes_the_velocity_bias_of_a_misplaced_origin():
    """The real ZMP 15 mm ahead of the planned origin: the 2-state LIPM prior pulls the wrong
    acceleration into the velocity; the origin-offset state ``b`` learns the 15 mm and the
    bias goes."""
    plain = ComFilterParams(q_offset_m2=0.0)
    with_b = ComFilterParams(q_offset_m2=1e-7)
    bias_plain, _ = _sagittal_walk_velocity_error(plain, 0.015)
    bias_b, offset = _sagittal_walk_velocity_error(with_b, 0.015)
    assert abs(bias_plain) > 0.02
    assert abs(bias_b) < 0.2 * abs(bias_plain)
    assert offset == pytest.approx(0.015, abs=0.004)
    # a correct origin: no bias either way, b stays near 0
    bias_ok, offset_ok = _sagittal_walk_velocity_error(with_b, 0.0)
    assert abs(bias_ok) < 0.01 and abs(offset_ok) < 0.003
    # the 3-state transition: b shifts the pendulum origin (x'' = k^2 (x - r - b))
    f = ComKalman1D(with_b, 0.02, 0.1)
    f.mu[2] = 0.005
    f.predict(0.05, origin=0.01)
    rel = lipm_transition(K, 0.05) @ np.array([0.005, 0.1])
    assert (f.x, f.v, f.offset) == pytest.approx((rel[0] + 0.015, rel[1], 0.005))
    assert ComKalman1D(plain).offset == 0.0 and ComKalman1D(plain).mu.size == 2


@pytest.mark.parametrize('mode', ['mirror_mean', 'mirror', 'reset'])
def test_lateral_offset_at_a_support_switch(mode):
    f = ComFilter(ComFilterParams(q_offset_m2=1e-7, lateral_offset=mode))
    f.reset(ComState(0.0, 0.0, 0.0, 0.0))
    f.fx.mu[2], f.fy.mu[2] = 0.004, 0.006
    f.fy.P[0, 2] = f.fy.P[2, 0] = 1e-6
    f.reframe(Step(0.05, -0.1, 0.0))
    assert f.fx.offset == 0.004                       # sagittal: kept as is
    assert f.fy.offset == {'mirror_mean': -0.006, 'mirror': -0.006, 'reset': 0.0}[mode]
    # only the consistent mirror flips b's covariance with y
    assert f.fy.P[0, 2] == f.fy.P[2, 0] == (-1e-6 if mode == 'mirror' else 1e-6)
    with pytest.raises(ComFilterError):
        ComFilterParams(lateral_offset='flip')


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
