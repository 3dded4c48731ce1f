"""Tests of the PI torso-tilt speed controller."""
from __future__ import annotations

import pytest

from nao_walk.gait.speed_controller import (PhaseVelocityMean, SpeedController, SpeedControllerError,
                                       SpeedParams)


def test_pi_hand_values():
    c = SpeedController(SpeedParams(kp_rad_per_mps=0.2, ki_rad_per_m=1.0, max_pitch_rad=0.5))
    out = c.update_phase(0.1, 0.2, 0.3)           # e = 0.1: P 0.02, I 0.03
    assert out == pytest.approx(0.05) and c.integral == pytest.approx(0.03)
    out = c.update_phase(0.25, 0.2, 0.3)          # e = -0.05: P -0.01, I 0.015
    assert out == pytest.approx(0.005)


def test_anti_windup_and_limits():
    c = SpeedController(SpeedParams(kp_rad_per_mps=0.2, ki_rad_per_m=1.0, max_pitch_rad=0.1))
    for _ in range(50):
        out = c.update_phase(0.0, 0.4, 0.3)
    assert out == pytest.approx(0.1) and c.integral <= 0.1
    # the integral did not wind up: one phase of opposite error already leaves saturation
    out = c.update_phase(0.6, 0.4, 0.3)
    assert out < 0.1


def test_closed_loop_on_toy_plant_reaches_speed():
    # toy plant: mean speed = 0.1 + 2 * pitch (lean forward -> faster)
    c = SpeedController()
    v = 0.1
    for _ in range(60):
        pitch = c.update_phase(v, 0.2, 0.3)
        v = 0.1 + 2.0 * pitch
    assert v == pytest.approx(0.2, abs=1e-3)


def test_bad_inputs_and_mean():
    c = SpeedController()
    c.update_phase(0.0, 0.2, 0.3)
    last = c.output
    assert c.update_phase(float('nan'), 0.2, 0.3) == last
    assert c.update_phase(0.1, 0.2, 0.0) == last
    with pytest.raises(SpeedControllerError):
        SpeedParams(kp_rad_per_mps=-1.0)
    m = PhaseVelocityMean()
    assert m.mean != m.mean   # NaN before any sample
    m.add(0.1, 0.01)
    m.add(0.3, 0.03)
    m.add(float('inf'), 0.01)
    assert m.mean == pytest.approx(0.25) and m.duration == pytest.approx(0.04)


def test_walking_in_place_the_pi_decays_instead_of_running():
    c = SpeedController(SpeedParams(min_command_mps=0.03))
    for _ in range(5):
        c.update_phase(0.0, 0.2, 0.3)            # walking at 0.2 m/s, measured 0: lean builds
    lean = c.output
    assert lean > 0.05
    # in place the (biased) velocity estimate no longer drives the lean: it halves each phase
    before = c.integral
    assert c.update_phase(-0.07, 0.0, 0.3) == pytest.approx(0.5 * before, abs=1e-12)
    for _ in range(10):
        c.update_phase(-0.07, 0.0, 0.3)
    assert abs(c.output) < 1e-3 * lean
    # and runs again as soon as a speed is commanded
    assert c.update_phase(0.0, 0.1, 0.3) > 0
