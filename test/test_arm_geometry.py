"""Arm geometry and FK (nao_walk.kinematics.arm_geometry) against the URDF FK (nao_walk.kinematics.body)."""
from __future__ import annotations

import numpy as np
import pytest

from nao_walk.description import transforms as tf
from nao_walk.kinematics.arm_geometry import (ARM_JOINTS, GRIPPER_FRAMES, POINTS, WRIST_FRAMES, ArmGeometry,
                                   ArmIkError, check_point, check_side, rot)

from arm_cases import SIDES, limits, q26

GEOMETRY_CLASS = ArmGeometry    # conftest `geometry` fixture


@pytest.mark.parametrize('side', SIDES)
def test_geometry_comes_from_the_urdf(geometry, kin, side):
    g = geometry[side]
    assert g.upper_arm == pytest.approx(0.105)
    assert g.elbow_offset_y == pytest.approx(0.015 if side == 'left' else -0.015)
    assert g.lower_arm == pytest.approx(0.05595)
    # the 'hand' point is the l_gripper origin projected onto the WristYaw axis
    rng = np.random.default_rng(1)
    lo, hi = limits(g)
    q = q26(kin, side, rng.uniform(lo, hi))
    frames = kin.frames(q, [WRIST_FRAMES[side], GRIPPER_FRAMES[side]])
    hand = frames[WRIST_FRAMES[side]] @ tf.translation([g.hand_offset_x, 0.0, 0.0])
    assert np.linalg.norm(frames[GRIPPER_FRAMES[side]][:3, 3] - hand[:3, 3]) == pytest.approx(
        g.hand_offset_z, abs=1e-12)
    assert g.joint_names == ARM_JOINTS[side]
    assert g.reach('wrist') == g.lower_arm
    assert g.reach('hand') == g.reach('gripper') == g.lower_arm + g.hand_offset_x
    assert g.offset('gripper') == (g.reach('gripper'), 0.0, -g.hand_offset_z)
    assert g.offset('hand') == (g.reach('hand'), 0.0, 0.0)


@pytest.mark.parametrize('side', SIDES)
def test_forward_matches_the_urdf_fk_for_every_point(geometry, kin, side):
    g = geometry[side]
    rng = np.random.default_rng(2 if side == 'left' else 3)
    lo, hi = limits(g)
    worst = 0.0
    for angles in rng.uniform(lo - 0.3 * (hi - lo), hi + 0.3 * (hi - lo), size=(100, 5)):
        frames = kin.frames(q26(kin, side, angles), [WRIST_FRAMES[side], GRIPPER_FRAMES[side]])
        wrist = frames[WRIST_FRAMES[side]]
        want = {'wrist': wrist,
                'hand': wrist @ tf.translation([g.hand_offset_x, 0.0, 0.0]),
                'gripper': frames[GRIPPER_FRAMES[side]]}
        for point in POINTS:
            worst = max(worst, float(np.abs(g.forward(angles, point) - want[point]).max()))
    assert worst < 1e-12, worst


@pytest.mark.parametrize('side', SIDES)
def test_forward_batch_agrees_with_forward(geometry, side):
    g = geometry[side]
    rng = np.random.default_rng(4 if side == 'left' else 5)
    q = rng.uniform(*limits(g), size=(40, 5))
    for point in POINTS:
        rf, p = g.forward_batch(q if point == 'gripper' else q[:, :4], point)
        for i in range(len(q)):
            pose = g.forward(q[i], point)
            assert np.abs(p[i] - pose[:3, 3]).max() < 1e-14
            assert np.abs(rf[i] @ rot('x', q[i, 4])[0] - pose[:3, :3]).max() < 1e-14


def test_rot_builds_the_elementary_rotations():
    t = np.array([0.3, -1.2])
    for axis, k in (('x', 0), ('y', 1), ('z', 2)):
        r = rot(axis, t)
        assert r.shape == (2, 3, 3)
        for i, angle in enumerate(t):
            e = np.zeros(3)
            e[k] = 1.0
            assert np.abs(r[i] - tf.axis_angle_matrix(e, angle)).max() < 1e-14
    assert rot('z', 0.5).shape == (1, 3, 3)


def test_unknown_side_or_point_raises(robot_model):
    with pytest.raises(ArmIkError):
        check_side('up')
    with pytest.raises(ArmIkError):
        check_point('elbow')
    with pytest.raises(ArmIkError):
        ArmGeometry.from_model(robot_model, 'middle')
    assert check_side('right') == 'right' and check_point('gripper') == 'gripper'
