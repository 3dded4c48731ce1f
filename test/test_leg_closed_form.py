"""Closed-form leg IK branches (nao_walk.kinematics.leg_closed_form) against the URDF FK."""
from __future__ import annotations

import math

import numpy as np
import pytest

from nao_walk.kinematics.leg_closed_form import hip_orth, knee_angle, solve5, solve5_all, solve6, wrap
from nao_walk.kinematics.leg_geometry import LegGeometry

from leg_cases import SIDES, sole

GEOMETRY_CLASS = LegGeometry    # conftest `geometry` fixture
N_TARGETS = 300


def _target(kin, side, angles):
    """Sole pose by the URDF FK as (R 9-tuple, p) — the closed form's input."""
    t = sole(kin, side, angles)
    return tuple(t[:3, :3].ravel().tolist()), tuple(t[:3, 3].tolist()), t


@pytest.mark.parametrize('side', SIDES)
def test_every_6dof_branch_reproduces_the_pose(geometry, kin, side):
    """All four branches (knee ±, AnkleRoll ± π) are exact solutions of the pose (limits aside)."""
    g = geometry[side]
    rng = np.random.default_rng(81 if side == 'left' else 82)
    worst = 0.0
    for angles in rng.uniform(g.lower, g.upper, size=(N_TARGETS, 6)):
        rot, pos, t = _target(kin, side, angles)
        rot_o, q = hip_orth(g, rot, pos)
        for ks, rb in ((1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)):
            sol = solve6(g, rot_o, q, ks, rb)
            assert all(math.isfinite(v) for v in sol)
            assert math.copysign(1.0, sol[3]) == ks or sol[3] == 0.0
            got = sole(kin, side, sol)
            worst = max(worst, float(np.abs(got - t).max()))
    assert worst < 1e-9, worst


@pytest.mark.parametrize('side', SIDES)
def test_every_5dof_branch_matches_position_and_normal(geometry, kin, side):
    """Any HipYawPitch (it turns about an axis through the hip centre, so the hip–ankle distance
    is unchanged): all eight branches put the sole exactly at the position and the normal."""
    g = geometry[side]
    rng = np.random.default_rng(83 if side == 'left' else 84)
    worst = 0.0
    for angles in rng.uniform(g.lower, g.upper, size=(N_TARGETS, 6)):
        rot, pos, t = _target(kin, side, angles)
        rot_o, q = hip_orth(g, rot, pos)
        hyp = float(rng.uniform(-2.0, 2.0))
        sols = solve5_all(g, rot_o, q, hyp)
        assert len(sols) == 8 and sols[0] == solve5(g, rot_o, q, hyp, 1.0, 1.0, 1.0)
        for sol in sols:
            assert sol[0] == hyp
            got = sole(kin, side, sol)
            worst = max(worst, float(np.abs(got[:3, 3] - t[:3, 3]).max()),
                        float(np.abs(got[:3, 2] - t[:3, 2]).max()))
    assert worst < 1e-9, worst


@pytest.mark.parametrize('side', SIDES)
def test_hip_orth_is_the_ankle_in_the_tilted_hip_frame(geometry, kin, side):
    g = geometry[side]
    rng = np.random.default_rng(85 if side == 'left' else 86)
    c, s = math.cos(g.tilt), math.sin(g.tilt)
    rx_inv = np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])     # Rot_x(−φ)
    for angles in rng.uniform(g.lower, g.upper, size=(50, 6)):
        rot, pos, t = _target(kin, side, angles)
        rot_o, q = hip_orth(g, rot, pos)
        ankle = t[:3, 3] + g.foot_height * t[:3, 2]
        assert np.abs(np.array(q) - rx_inv @ (ankle - np.array(g.hip_offset))).max() < 1e-12
        assert np.abs(np.array(rot_o).reshape(3, 3) - rx_inv @ t[:3, :3]).max() < 1e-12


def test_knee_clamps_the_hip_ankle_distance(geometry):
    g = geometry['left']
    straight = g.thigh + g.tibia
    assert knee_angle(g, straight, 1.0) == 0.0
    assert knee_angle(g, 2.0 * straight, 1.0) == 0.0                  # too far: straight knee
    assert knee_angle(g, 0.0, 1.0) == pytest.approx(g.upper[3], abs=1e-12)  # too near: limit
    assert knee_angle(g, 0.0, -1.0) == pytest.approx(-g.upper[3], abs=1e-12)
    bent = 0.7
    dist = math.sqrt(g.thigh ** 2 + g.tibia ** 2 + 2.0 * g.thigh * g.tibia * math.cos(bent))
    assert knee_angle(g, dist, 1.0) == pytest.approx(bent, abs=1e-12)


def test_wrap():
    assert wrap(0.5) == pytest.approx(0.5)
    assert wrap(0.5 + 4.0 * math.pi) == pytest.approx(0.5)
    assert wrap(-0.5 - 2.0 * math.pi) == pytest.approx(-0.5)
    assert -math.pi <= wrap(3.0 * math.pi) <= math.pi
