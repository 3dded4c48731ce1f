"""Tests of nao_walk.lipm.exact_flow: the exact pendulum flow against the ODE and the ZMP (eq. 5.1)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from nao_walk.lipm.exact_flow import flow, zmp
from nao_walk.lipm.types import LipmParams

P = LipmParams()
K = P.k


def test_zmp_at_pendulum_origin():
    r, x0, xd0 = 0.013, -0.02, 0.25
    ts = np.linspace(-0.1, 0.1, 2001)
    h = ts[1] - ts[0]
    pos = r + x0 * np.cosh(K * ts) + xd0 * np.sinh(K * ts) / K
    acc = np.gradient(np.gradient(pos, h), h)
    p = zmp(pos[5:-5], acc[5:-5], P.com_height_m, P.gravity_mps2)
    assert np.max(np.abs(p - r)) < 1e-6


def test_flow_solves_the_pendulum_ode():
    u0, v0 = 0.02, -0.3
    ts = np.linspace(-0.2, 0.2, 4001)
    h = ts[1] - ts[0]
    pos = np.array([flow(u0, v0, K, t)[0] for t in ts])
    vel = np.array([flow(u0, v0, K, t)[1] for t in ts])
    acc = np.gradient(np.gradient(pos, h), h)
    assert np.max(np.abs(acc[5:-5] - K * K * pos[5:-5])) < 1e-4      # u'' = k^2 u
    assert np.max(np.abs(np.gradient(pos, h)[5:-5] - vel[5:-5])) < 1e-6
    assert flow(u0, v0, K, 0.0) == (u0, v0)


def test_flow_hand_values_and_group_property():
    assert flow(1.0, 0.0, 2.0, 0.5) == pytest.approx((math.cosh(1.0), 2.0 * math.sinh(1.0)))
    assert flow(0.0, 1.0, 2.0, 0.5) == pytest.approx((math.sinh(1.0) / 2.0, math.cosh(1.0)))
    mid = flow(0.01, 0.2, K, 0.07)
    assert flow(*mid, K, 0.05) == pytest.approx(flow(0.01, 0.2, K, 0.12), abs=1e-15)
    assert flow(*mid, K, -0.07) == pytest.approx((0.01, 0.2), abs=1e-15)


def test_flow_clips_absurd_times_instead_of_raising():
    big = flow(1.0, 0.0, K, 1e6)
    assert big[0] > 1e300 and math.isfinite(big[0])
    assert flow(1.0, 0.0, K, 1e6) == flow(1.0, 0.0, K, 700.0 / K)
    assert flow(1.0, 0.0, K, -1e6)[1] < -1e300


def test_zmp_of_a_resting_mass_is_its_position():
    assert zmp([0.1, -0.2], [0.0, 0.0], 0.26).tolist() == [0.1, -0.2]
    assert zmp(0.0, 9.81, 0.26).item() == pytest.approx(-0.26)           # x'' = g -> p = -z_c
