"""Tests of the swing-foot trajectory."""
from __future__ import annotations

import math

import numpy as np
import pytest

from nao_walk.gait.swing_foot import (FootPose, SwingFootError, SwingParams, blend, phase_progress,
                                      swing_pose, swing_progress)

P = SwingParams(step_height_m=0.02, step_height_per_travel_m_per_m=0.0, reach_fraction=0.8)
A = FootPose(-0.05, -0.10, 0.0, 0.0)
B = FootPose(0.06, -0.10, 0.0, 0.2)


def test_endpoints_apex_and_hold():
    assert swing_pose(A, B, 0.0, P) == FootPose(-0.05, -0.10, 0.0, 0.0)
    mid = swing_pose(A, B, 0.5, P)
    assert mid.z == pytest.approx(0.02)
    assert mid.x == pytest.approx(-0.05 + 0.11 * blend(0.5 / 0.8))
    for s in (0.8, 0.9, 1.0):                   # target reached at 80 % and held
        p = swing_pose(A, B, s, P)
        assert (p.x, p.y, p.yaw) == pytest.approx((0.06, -0.10, 0.2))
    assert swing_pose(A, B, 1.0, P).z == pytest.approx(0.0, abs=1e-12)


def test_zero_velocity_at_start_and_end_of_x():
    s = np.linspace(0, 1, 2001)
    x = np.array([swing_pose(A, B, v, P).x for v in s])
    vx = np.gradient(x, s)
    assert abs(vx[0]) < 0.01 and np.max(np.abs(vx[s >= 0.801])) < 1e-9
    assert np.all(np.diff(x) >= -1e-15)         # monotone


def test_bad_inputs_and_progress():
    assert swing_pose(A, B, float('nan'), P).x == A.x
    assert swing_pose(A, B, 7.0, P, lift=False) == FootPose(0.06, -0.10, 0.0, 0.2)
    assert phase_progress(0.1, 0.1) == 0.5 and phase_progress(0.2, -1.0) == 1.0
    assert phase_progress(0.0, 0.0) == 1.0 and phase_progress(float('nan'), 0.1) == 0.0
    wrap = swing_pose(FootPose(0, 0, 0, 3.1), FootPose(0, 0, 0, -3.1), 1.0, P)
    assert math.cos(wrap.yaw + 3.1) == pytest.approx(1.0)   # shortest way round
    with pytest.raises(SwingFootError):
        SwingParams(reach_fraction=0.0)
    with pytest.raises(SwingFootError):
        SwingParams(step_height_m=float('nan'))


def test_apex_grows_with_the_sole_travel_and_stays_bounded():
    p = SwingParams(step_height_m=0.02, step_height_per_travel_m_per_m=0.15, reach_fraction=0.8,
                    step_height_travel_max_m=0.1)
    in_place = FootPose(0.0, -0.10, 0.0, 0.0)
    assert swing_pose(in_place, in_place, 0.5, p).z == pytest.approx(0.02)
    # 0.2 m/s: the sole goes from 4 cm behind to 4 cm ahead (8 cm): 0.02 + 0.15 * 0.08
    ahead = FootPose(0.04, -0.10, 0.0, 0.0)
    assert swing_pose(FootPose(-0.04, -0.10, 0.0, 0.0), ahead, 0.5, p).z == pytest.approx(0.032)
    # a side step counts its lateral travel; the apex never exceeds 0.1 m
    assert swing_pose(in_place, FootPose(0.0, -0.16, 0.0, 0.0), 0.5, p).z == pytest.approx(0.029)
    far = FootPose(2.0, -0.10, 0.0, 0.0)
    assert swing_pose(in_place, far, 0.5, p).z == pytest.approx(0.1)
    assert swing_pose(in_place, far, 1.0, p).z == pytest.approx(0.0, abs=1e-12)
    for bad in (-0.1, 2.0, float('nan')):
        with pytest.raises(SwingFootError):
            SwingParams(step_height_per_travel_m_per_m=bad)


def test_apex_ceiling():
    """The travel-dependent lift stops growing at ``step_height_travel_max_m``: 0.4 m/s travel
    (0.22 m) with the shipped gain 0.09 would lift 0.039 m."""
    p = SwingParams(step_height_m=0.019, step_height_per_travel_m_per_m=0.09, reach_fraction=0.99,
                    step_height_travel_max_m=0.009)
    start = FootPose(-0.10, -0.10, 0.0, 0.0)
    short, long_ = FootPose(0.0, -0.10, 0.0, 0.0), FootPose(0.12, -0.10, 0.0, 0.0)
    assert swing_pose(start, short, 0.5, p).z == pytest.approx(0.019 + 0.09 * 0.10)   # 0.028
    assert swing_pose(start, long_, 0.5, p).z == pytest.approx(0.028)
    assert swing_pose(start, long_, 0.25, p).z == pytest.approx(0.028 * math.sin(math.pi / 4))
    for bad in (-0.001, 0.11, float('nan')):
        with pytest.raises(SwingFootError):
            SwingParams(step_height_travel_max_m=bad)


def test_compressed_timing_starts_at_zero_and_lands_one_dead_time_early():
    T, d = 0.25, 0.04
    for timing in ('shift', 'compress'):
        SwingParams(timing=timing)
    with pytest.raises(SwingFootError):
        SwingParams(timing='late')
    # shift: the command at the switch is already d/T into the swing (a jump from the floor)
    assert swing_progress(0.0, T, d, 'shift') == pytest.approx(d / T)
    assert swing_progress(0.0, T, d, 'compress') == 0.0
    # compress: progress elapsed / (T - d), the floor reached d before the model's switch
    assert swing_progress(0.1, T - 0.1, d, 'compress') == pytest.approx(0.1 / (T - d))
    assert swing_progress(T - d, d, d, 'compress') == pytest.approx(1.0)
    assert swing_progress(T - 0.01, 0.01, d, 'compress') == 1.0
    # both are monotone over the phase
    e = np.linspace(0.0, T, 101)
    for timing in ('shift', 'compress'):
        prog = [swing_progress(v, T - v, d, timing) for v in e]
        assert np.all(np.diff(prog) >= 0)
