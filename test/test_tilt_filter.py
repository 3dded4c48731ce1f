"""Tests of the torso tilt Kalman filter and the CoM projection (eq. 8.9)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from nao_walk.estimation.tilt_filter import (TiltFilter, TiltFilterError, TiltFilterParams,
                                  accelerometer_tilt, ground_rotation, project_com)
from nao_walk.description.transforms import rpy_matrix


def test_ground_rotation_matches_rpy_matrix():
    assert ground_rotation(0.1, -0.2, 0.3) == pytest.approx(rpy_matrix([0.1, -0.2, 0.3]))


def test_project_com_eq_8_9_hand_value():
    a = 0.1   # torso rolled by alpha about x
    com = np.array([0.01, 0.02, 0.0])
    sole = np.array([0.0, 0.05, -0.30])
    p = project_com(com, ground_rotation(a, 0.0), sole)
    dy, dz = com[1] - sole[1], com[2] - sole[2]
    assert p[1] == pytest.approx(math.cos(a) * dy - math.sin(a) * dz)   # eq. 8.9
    assert p[0] == pytest.approx(0.01)
    assert p[2] == pytest.approx(math.sin(a) * dy + math.cos(a) * dz)
    # pitch: CoM 0.3 m above the sole, torso pitched forward 0.1 rad -> CoM ahead
    p = project_com([0, 0, 0], ground_rotation(0.0, 0.1), [0, 0, -0.3])
    assert p[0] == pytest.approx(0.3 * math.sin(0.1))
    with pytest.raises(TiltFilterError):
        project_com([0, 0], np.eye(3), [0, 0, 0])


def test_filter_tracks_tilt_better_than_fk_and_estimates_bias():
    rng = np.random.default_rng(7)
    dt = 0.01
    t = np.arange(0, 8, dt)
    roll = 0.05 * np.sin(2 * math.pi * 0.8 * t)
    pitch = 0.08 + 0.03 * np.sin(2 * math.pi * 0.5 * t)
    rate_r = np.gradient(roll, dt)
    rate_p = np.gradient(pitch, dt)
    bias = np.array([0.02, -0.015, 0.0])
    f = TiltFilter()
    est, fk_err = [], []
    for i in range(t.size):
        gyro = np.array([rate_r[i], rate_p[i], 0.0]) + bias + rng.normal(0, 0.01, 3)
        fk = np.array([roll[i], pitch[i]]) + rng.normal(0, 0.02, 2)
        est.append(f.step(gyro, fk, dt))
        fk_err.append(fk - [roll[i], pitch[i]])
    est = np.array(est)[200:]
    err = est - np.column_stack([roll, pitch])[200:]
    assert np.sqrt(np.mean(err ** 2)) < 0.4 * np.sqrt(np.mean(np.array(fk_err)[200:] ** 2))
    assert f.gyro_bias == pytest.approx((0.02, -0.015), abs=0.006)


def test_gyro_only_when_fk_missing_and_bad_inputs():
    f = TiltFilter()
    assert f.step([0, 0, 0], None, 0.01) == (0.0, 0.0) and not f.initialised
    f.step([0, 0, 0], [0.0, 0.0], 0.01)
    for _ in range(50):
        f.step([0.2, 0.0, 0.0], [float('nan'), 0.0], 0.01)   # foot tipped: FK unusable
    assert f.angles[0] == pytest.approx(0.1, abs=1e-3)
    before = f.angles
    f.step([float('inf'), 0, 0], None, 0.01)
    f.step([0.1, 0, 0], None, float('nan'))
    assert f.angles == before


def test_accelerometer_option():
    g = 9.81
    acc = [-g * math.sin(0.1), 0.0, g * math.cos(0.1)]
    assert accelerometer_tilt(acc) == pytest.approx((0.0, 0.1))
    assert accelerometer_tilt([0, 0, 15.0]) is None
    f = TiltFilter(TiltFilterParams(use_accelerometer=True, r_fk_rad2=1.0))
    f.reset(0.0, 0.0)
    for _ in range(300):
        f.step([0, 0, 0], [0.0, 0.0], 0.01, accel=acc)
    assert f.angles[1] > 0.07
    with pytest.raises(TiltFilterError):
        TiltFilterParams(r_fk_rad2=0.0)
    from nao_walk.description.params import ParamsError, build_params
    assert build_params(TiltFilterParams, {'use_accelerometer': True}).use_accelerometer
    with pytest.raises(ParamsError):
        build_params(TiltFilterParams, {'use_accelerometer': 1})     # YAML booleans only
