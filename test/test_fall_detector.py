"""Accelerometer fall detection: upright and walking-like accelerations are no fall; lying is."""
import math

import numpy as np

from nao_walk.estimation.fall_detector import FallDetector


def test_upright_with_walking_accelerations_is_not_a_fall():
    det = FallDetector()
    rng = np.random.default_rng(1)
    for _ in range(1000):
        a = np.array([0.0, 0.0, 9.81]) + rng.normal(0.0, 2.0, 3)   # 2 m/s^2 jitter
        assert not det.update(a, 0.01)
    assert det.tilt_rad < 0.3


def test_lying_on_the_side_is_a_fall_after_the_hold_time():
    det = FallDetector()
    for _ in range(50):
        det.update((0.0, 0.0, 9.81), 0.01)
    states = [det.update((0.0, 9.81, 0.3), 0.01) for _ in range(100)]
    first = states.index(True)
    assert 20 <= first <= 60          # 0.3 s filter + 0.1 s hold, not the first sample
    assert det.fallen and det.tilt_rad > math.radians(80)
    det.update((0.0, 0.0, 9.81), 0.01)
    assert det.fallen                  # latched
    det.reset()
    assert not det.fallen


def test_bad_samples_are_ignored():
    det = FallDetector()
    assert not det.update((math.nan, 0.0, 9.81), 0.01)
    assert not det.update((0.0, 0.0, 0.0), 0.01)
    assert det.tilt_rad is None
