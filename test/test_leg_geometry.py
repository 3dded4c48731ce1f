"""Leg geometry and plain-math FK (nao_walk.kinematics.leg_geometry) against the URDF FK (kinematics)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from nao_walk.description import transforms as tf
from nao_walk.kinematics.leg_geometry import (LEG_JOINTS, LegGeometry, LegIkError, check_side, clamp,
                                   is_rotation, rotation_angle, violation)

from leg_cases import SIDES, sole

GEOMETRY_CLASS = LegGeometry    # conftest `geometry` fixture


def _wide_angles(g, rng, n):
    """Angles inside and up to 30 % of the range beyond the limits (FK must not care)."""
    lo, hi = np.array(g.lower), np.array(g.upper)
    return rng.uniform(lo - 0.3 * (hi - lo), hi + 0.3 * (hi - lo), size=(n, 6))


@pytest.mark.parametrize('side', SIDES)
def test_geometry_comes_from_the_urdf(geometry, model, side):
    g = geometry[side]
    knee = model.joints[LEG_JOINTS[side][3]].origin[:3, 3]
    ankle = model.joints[LEG_JOINTS[side][4]].origin[:3, 3]
    assert g.thigh == pytest.approx(-knee[2]) and g.tibia == pytest.approx(-ankle[2])
    assert g.hip_offset == pytest.approx(tuple(model.joints[LEG_JOINTS[side][0]].origin[:3, 3]))
    assert abs(g.tilt) == pytest.approx(math.pi / 4)
    assert g.foot_height == pytest.approx(0.04519)
    assert g.joint_names == LEG_JOINTS[side]
    assert g.lower == tuple(model.joints[n].lower for n in LEG_JOINTS[side])
    assert g.upper == tuple(model.joints[n].upper for n in LEG_JOINTS[side])


@pytest.mark.parametrize('side', SIDES)
def test_hip_yaw_pitch_axis_is_reconstructed(geometry, model, side):
    g = geometry[side]
    axis = np.asarray(model.joints[LEG_JOINTS[side][0]].axis, dtype=float)
    axis /= np.linalg.norm(axis)
    rebuilt = g.yaw_sign * np.array([0.0, -math.sin(g.tilt), math.cos(g.tilt)])
    assert np.abs(rebuilt - axis).max() < 1e-12


@pytest.mark.parametrize('side', SIDES)
def test_forward_matches_the_urdf_fk(geometry, kin, side):
    g = geometry[side]
    rng = np.random.default_rng(3 if side == 'left' else 4)
    for angles in _wide_angles(g, rng, 200):
        want = sole(kin, side, angles)
        got = g.forward(angles)
        assert np.abs(got - want).max() < 1e-12


@pytest.mark.parametrize('side', SIDES)
def test_sole_batch_and_frames_agree_with_sole(geometry, side):
    g = geometry[side]
    rng = np.random.default_rng(5 if side == 'left' else 6)
    q = _wide_angles(g, rng, 100)
    rot_b, pos_b = g.sole_batch(q)
    for i, angles in enumerate(q.tolist()):
        rot, pos = g.sole(angles)
        assert np.abs(np.array(rot).reshape(3, 3) - rot_b[i]).max() < 1e-12
        assert np.abs(np.array(pos) - pos_b[i]).max() < 1e-12
        frames = g.frames(angles)
        assert len(frames) == 7 and frames[-1][2] is None
        assert np.abs(np.array(frames[-1][0]) - np.array(rot)).max() < 1e-12
        assert np.abs(np.array(frames[-1][1]) - np.array(pos)).max() < 1e-12
        for r, _, axis in frames[:-1]:
            assert is_rotation(r) and abs(np.linalg.norm(axis) - 1.0) < 1e-12


def test_rotation_helpers():
    rng = np.random.default_rng(7)
    for _ in range(50):
        a = tf.axis_angle_matrix(rng.normal(size=3), rng.uniform(0.0, math.pi))
        b = tf.axis_angle_matrix(rng.normal(size=3), rng.uniform(0.0, math.pi))
        ta, tb = tuple(a.ravel().tolist()), tuple(b.ravel().tolist())
        assert is_rotation(ta) and is_rotation(tb)
        assert rotation_angle(ta, tb) == pytest.approx(tf.rotation_angle_between(a, b), abs=1e-9)
        assert not is_rotation(tuple((2.0 * a).ravel().tolist()))
        assert not is_rotation(tuple((-a).ravel().tolist()))         # det −1
    assert rotation_angle(tuple(np.eye(3).ravel()), tuple(np.eye(3).ravel())) == 0.0


def test_limit_helpers():
    assert clamp(2.0, -1.0, 1.0) == 1.0 and clamp(-2.0, -1.0, 1.0) == -1.0
    assert clamp(0.25, -1.0, 1.0) == 0.25
    assert violation([0.0, 0.5], [-1.0, -1.0], [1.0, 1.0]) == 0.0
    assert violation([1.5, -1.25], [-1.0, -1.0], [1.0, 1.0]) == pytest.approx(0.75)


def test_unknown_side_raises(model):
    with pytest.raises(LegIkError):
        check_side('middle')
    with pytest.raises(LegIkError):
        LegGeometry.from_model(model, 'both')
    assert check_side('left') == 'left'
