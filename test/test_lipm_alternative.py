"""Tests of nao_walk.lipm.alternative: the 8.4 x update (window fit, step, plan, estimator)."""
from __future__ import annotations

import numpy as np
import pytest

from nao_walk.lipm.alternative import (AlternativeXEstimator, alternative_step, fit_x_window,
                                       plan_x_alternative)
from nao_walk.lipm.exact_flow import flow
from nao_walk.lipm.types import LipmError, LipmParams, Status

P = LipmParams()
K = P.k


def test_alternative_fit_and_step():
    x0, xd0 = 0.004, 0.3
    ts = np.arange(-0.10, 0.0001, 0.01)
    xs = x0 * np.cosh(K * ts) + xd0 * np.sinh(K * ts) / K
    assert fit_x_window(ts[-2:], xs[-2:], K) == pytest.approx((x0, xd0))
    rng = np.random.default_rng(1)
    e2, ew = [], []
    for _ in range(200):
        noisy = xs + rng.normal(0, 0.001, xs.size)
        e2.append(fit_x_window(ts[-2:], noisy[-2:], K)[1] - xd0)
        ew.append(fit_x_window(ts[-8:], noisy[-8:], K)[1] - xd0)
    assert np.sqrt(np.mean(np.square(ew))) < np.sqrt(np.mean(np.square(e2))) / 3
    # corrected eq. 8.26-8.30: the next phase starts over its origin at t = 0
    te, ntb = 0.1458, -0.1458
    xe, xde = flow(x0, xd0, K, te)
    step, nx0, nxd0 = alternative_step(xe, xde, ntb, K, v_cmd=0.2)
    xb, xdb = flow(nx0, nxd0, K, ntb)
    assert nx0 == 0.0 and xdb == pytest.approx(xde) and xe - step == pytest.approx(xb)
    # eq. 8.31-8.33 variant for a backward-moving CoM under a forward command
    step, nx0, nxd0 = alternative_step(0.0, -0.2, ntb, K, v_cmd=0.2)
    xb, xdb = flow(nx0, nxd0, K, ntb)
    assert nxd0 == 0.0 and xdb == pytest.approx(-0.2) and -step == pytest.approx(xb)
    assert step < 0


def test_alternative_estimator_window_and_reframe():
    est = AlternativeXEstimator(window=3)
    for i, x in enumerate([0.0, 0.01, 0.02, 0.03]):
        est.add(i * 0.01, x)
    est.add(float('nan'), 1.0)
    est.reframe(0.05)
    x0, xd0 = est.fit(0.03, 0.0, K)
    assert x0 == pytest.approx(-0.02, abs=2e-4) and xd0 == pytest.approx(1.0, rel=0.02)
    with pytest.raises(LipmError):
        AlternativeXEstimator(window=1)


def test_alternative_step_speed_gain():
    te, ntb = 0.1458, -0.1458
    T = 2 * 0.1458
    thesis = alternative_step(0.03, 0.25, ntb, K, 0.1)
    assert alternative_step(0.03, 0.25, ntb, K, 0.1, speed_gain=0.0) == thesis
    step, nx0, nxd0 = alternative_step(0.03, 0.25, ntb, K, 0.1, speed_gain=1.0, period=T)
    xb, vb = flow(nx0, nxd0, K, ntb)             # next phase start (rel. its origin)
    assert vb == pytest.approx(0.25) and 0.03 - step == pytest.approx(xb)
    x_end, _ = flow(xb, vb, K, T)
    assert (x_end - xb) / T == pytest.approx(0.1)   # next phase mean speed = command
    half = alternative_step(0.03, 0.25, ntb, K, 0.1, speed_gain=0.5, period=T)[0]
    assert half == pytest.approx(0.5 * (thesis[0] + step))


def test_fit_x_window_rejects_too_few_or_degenerate_samples():
    nan2 = fit_x_window([0.0], [0.01], K)
    assert all(np.isnan(nan2))
    assert all(np.isnan(fit_x_window([0.0, 0.0], [0.01, 0.02], K)))          # no time spread
    assert all(np.isnan(fit_x_window([0.0, float('nan')], [0.01, 0.02], K)))
    # non-finite samples are dropped, the rest still fits; the origin is subtracted
    ts = [-0.02, -0.01, 0.0, 0.01]
    xs = [0.03 + flow(0.004, 0.3, K, t)[0] for t in ts] + [float('nan')]
    assert fit_x_window(ts + [0.02], xs, K, origin=0.03) == pytest.approx((0.004, 0.3))


def test_plan_x_alternative_origin_fixed_and_step_limited_keeps_continuity():
    te, ntb = P.nominal_half_phase_s, -P.nominal_half_phase_s
    xp = plan_x_alternative(K, te, ntb, 0.0, 0.2, 0.2, P)
    assert xp.origin == 0.0 and (xp.x0, xp.xd0) == (0.0, 0.2) and xp.status == Status.OK
    assert P.step_x_min_m <= xp.step <= P.step_x_max_m
    fast = plan_x_alternative(K, te, ntb, 0.0, 2.0, 0.2, P)
    assert fast.status & Status.STEP_LIMITED and fast.step == P.step_x_max_m
    xe, xde = flow(0.0, 2.0, K, te)
    xb, xdb = flow(fast.next_x0, fast.next_xd0, K, ntb)
    assert xdb == pytest.approx(xde) and xe - fast.step == pytest.approx(xb)


def test_estimator_seed_refills_the_window_on_the_pendulum():
    est = AlternativeXEstimator(window=4)
    est.add(0.0, 5.0)
    est.seed(1.0, 0.02, 0.25, K, 0.01, origin=0.01)
    # the seeded samples lie on the LIPM through (0.02, 0.25) about 0.01: fit recovers it at t = 0
    x0, xd0 = est.fit(1.0, 0.0, K, origin=0.01)
    assert x0 == pytest.approx(0.01) and xd0 == pytest.approx(0.25)
    est.add(float('inf'), 0.0)
    assert est.fit(1.0, 0.0, K, origin=0.01) == pytest.approx((x0, xd0))
