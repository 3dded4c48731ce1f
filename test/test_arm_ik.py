"""Arm IK (nao_walk.kinematics.arm_ik) against the independent URDF FK (nao_walk.kinematics.body).

Geometry/FK: test_arm_geometry.py; elbow circle: test_arm_circle.py; unreachable targets:
test_arm_nearest.py."""
from __future__ import annotations

import numpy as np
import pytest

from nao_walk.kinematics import arm_circle
from nao_walk.kinematics import arm_geometry
from nao_walk.kinematics import arm_ik
from nao_walk.description import transforms as tf
from nao_walk.kinematics.arm_ik import ArmIk, ArmIkError

from arm_cases import POINTS, SIDES, limits, point_pose

IK_CLASS = ArmIk                # conftest `ik` fixture


@pytest.mark.parametrize('side', SIDES)
@pytest.mark.parametrize('point', POINTS)
def test_reachable_positions_are_reproduced(ik, kin, side, point):
    rng = np.random.default_rng(100 + 10 * SIDES.index(side) + POINTS.index(point))
    lo, hi = limits(ik.geometry[side])
    worst = 0.0
    for _ in range(200):
        target = point_pose(kin, ik, side, rng.uniform(lo, hi), point)[:3, 3]
        res = ik.solve_arm(target, side, point=point)
        assert res.reachable
        assert np.all(res.angles >= lo) and np.all(res.angles <= hi)
        got = point_pose(kin, ik, side, res.angles, point)[:3, 3]
        worst = max(worst, float(np.linalg.norm(got - target)))
    assert worst < 1e-6, worst


@pytest.mark.parametrize('side', SIDES)
@pytest.mark.parametrize('point', ['hand', 'gripper'])
def test_reachable_poses_with_orientation_are_reproduced(ik, kin, side, point):
    """Position + wrist rotation from an in-limit configuration: the elbow circle point closest to
    the requested pointing direction is the original one, WristYaw restores the twist."""
    rng = np.random.default_rng(7 if side == 'left' else 8)
    lo, hi = limits(ik.geometry[side])
    worst_p = worst_r = 0.0
    for _ in range(200):
        target = point_pose(kin, ik, side, rng.uniform(lo, hi), point)
        res = ik.solve_arm(target[:3, 3], side, point=point, rotation=target[:3, :3])
        assert res.reachable
        got = point_pose(kin, ik, side, res.angles, point)
        worst_p = max(worst_p, float(np.linalg.norm(got[:3, 3] - target[:3, 3])))
        worst_r = max(worst_r, tf.rotation_angle_between(got[:3, :3], target[:3, :3]))
        assert res.rotation_error_rad == pytest.approx(
            tf.rotation_angle_between(got[:3, :3], target[:3, :3]), abs=1e-9)
    assert worst_p < 1e-6 and worst_r < 1e-6, (worst_p, worst_r)


def test_unreachable_orientation_keeps_the_position(ik, kin):
    """Reachable position, random requested rotation: the position is still exact and the
    remaining rotation error is reported; the pointing error is never worse than the elbow-down
    default's."""
    rng = np.random.default_rng(12)
    lo, hi = limits(ik.geometry['right'])
    for _ in range(100):
        target = point_pose(kin, ik, 'right', rng.uniform(lo, hi), 'hand')[:3, 3]
        rot = tf.axis_angle_matrix(rng.normal(size=3), rng.uniform(0.0, np.pi))
        res = ik.solve_arm(target, 'right', rotation=rot)
        default = ik.solve_arm(target, 'right')
        assert res.reachable
        assert np.all(res.angles >= lo) and np.all(res.angles <= hi)
        got = point_pose(kin, ik, 'right', res.angles, 'hand')
        assert np.linalg.norm(got[:3, 3] - target) < 1e-6
        assert res.rotation_error_rad == pytest.approx(
            tf.rotation_angle_between(got[:3, :3], rot), abs=1e-9)
        pointing = float(np.arccos(np.clip(got[:3, 0] @ rot[:, 0], -1.0, 1.0)))
        assert res.direction_error_rad == pytest.approx(pointing, abs=1e-6)
        default_pointing = float(np.arccos(np.clip(
            point_pose(kin, ik, 'right', default.angles, 'hand')[:3, 0] @ rot[:, 0], -1.0, 1.0)))
        assert pointing <= default_pointing + 1e-9


def test_bad_input_raises_value_error(ik):
    good = np.array([0.15, 0.1, 0.1])
    for pos in ([np.nan, 0.0, 0.0], [0.0, np.inf, 0.0], [1.0, 2.0], np.zeros((3, 1)), 'abc'):
        with pytest.raises(ValueError):
            ik.solve_arm(pos, 'left')
    with pytest.raises(ArmIkError):
        ik.solve_arm(good, 'up')
    with pytest.raises(ArmIkError):
        ik.solve_arm(good, 'left', point='elbow')
    with pytest.raises(ValueError):
        ik.solve_arm(good, 'left', direction=[0.0, 0.0, 0.0])
    with pytest.raises(ValueError):
        ik.solve_arm(good, 'left', direction=[np.nan, 0.0, 1.0])
    with pytest.raises(ValueError):
        ik.solve_arm(good, 'left', rotation=2.0 * np.eye(3))
    with pytest.raises(ValueError):
        ik.solve_arm(good, 'left', rotation=np.eye(2))
    with pytest.raises(ValueError):
        ik.forward(np.zeros(4), 'left')


def test_public_names_stay_importable_from_arm_ik():
    """The split into arm_geometry / arm_circle / arm_nearest keeps the old import paths."""
    for name in ('ARM_JOINTS', 'SIDES', 'WRIST_FRAMES', 'GRIPPER_FRAMES', 'POINTS', 'ArmIkError',
                 'ArmGeometry'):
        assert getattr(arm_ik, name) is getattr(arm_geometry, name)
    for name in ('CIRCLE_SAMPLES', 'REFINE_ROUNDS', 'REFINE_SAMPLES'):
        assert getattr(arm_ik, name) == getattr(arm_circle, name)
    for name in arm_ik.__all__:
        assert hasattr(arm_ik, name), name
    assert (arm_ik.POSITION_TOL_M, arm_ik.GRIPPER_ITERATIONS) == (1e-7, 12)
    assert (arm_ik.CIRCLE_SAMPLES, arm_ik.REFINE_ROUNDS, arm_ik.REFINE_SAMPLES) == (3600, 4, 32)


def test_ik_uses_the_urdf_geometry_of_both_arms(ik, model):
    for side in SIDES:
        assert ik.geometry[side] == arm_geometry.ArmGeometry.from_model(model, side)
