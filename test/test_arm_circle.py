"""Elbow-circle arm positioning (nao_walk.kinematics.arm_circle), directly and through ArmIk, against the
independent URDF FK (nao_walk.kinematics.body)."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from nao_walk.kinematics.arm_circle import circle_angles, circle_position
from nao_walk.kinematics.arm_ik import ArmIk

from arm_cases import POINTS, SIDES, limits, point_pose

IK_CLASS = ArmIk                # conftest `ik` fixture


def _with_zero_wrist_yaw(q4):
    return np.concatenate([q4, np.zeros((len(q4), 1))], axis=1)


@pytest.mark.parametrize('side', SIDES)
@pytest.mark.parametrize('point', POINTS)
def test_every_circle_point_reaches_the_target(ik, kin, side, point):
    """Limits aside, each elbow position on the circle places the point exactly (WristYaw = 0);
    for the 'gripper' offset only where a solution exists (ElbowRoll ≠ 0, module docstring)."""
    g = ik.geometry[side]
    rng = np.random.default_rng(300 + 10 * SIDES.index(side) + POINTS.index(point))
    lo, hi = limits(ik.geometry[side])
    t = np.linspace(-math.pi, math.pi, 60, endpoint=False)
    worst, n_checked = 0.0, 0
    for angles in rng.uniform(lo, hi, size=(40, 5)):
        angles[4] = 0.0
        target = point_pose(kin, ik, side, angles, point)[:3, 3]
        q4, _ = circle_angles(g, target - np.array(g.shoulder), g.offset(point), t)
        assert np.all(np.isfinite(q4))
        keep = np.abs(q4[:, 3]) > 1e-3 if point == 'gripper' else np.ones(len(t), dtype=bool)
        got = np.array([point_pose(kin, ik, side, q, point)[:3, 3]
                        for q in _with_zero_wrist_yaw(q4[keep])])
        n_checked += int(keep.sum())
        worst = max(worst, float(np.abs(got - target).max()))
    assert n_checked > (0.5 if point == 'gripper' else 0.99) * 40 * len(t)
    assert worst < 1e-9, worst


@pytest.mark.parametrize('side', SIDES)
def test_circle_position_is_in_limits_and_exact(ik, kin, side):
    g = ik.geometry[side]
    rng = np.random.default_rng(320 + SIDES.index(side))
    lo, hi = limits(ik.geometry[side])
    for angles in rng.uniform(lo, hi, size=(100, 5)):
        target = point_pose(kin, ik, side, angles, 'hand')[:3, 3]
        q4, exact = circle_position(g, target - np.array(g.shoulder), g.offset('hand'), None)
        assert exact
        assert np.all(q4 >= lo[:4]) and np.all(q4 <= hi[:4])
        got = point_pose(kin, ik, side, list(q4) + [0.0], 'hand')[:3, 3]
        assert np.linalg.norm(got - target) < 1e-9


def test_targets_outside_the_shell_are_not_exact(ik):
    g = ik.geometry['left']
    for d in (0.0, 0.01, 0.5):
        q4, exact = circle_position(g, np.array([d, 0.0, 0.0]), g.offset('hand'), None)
        assert not exact and np.all(np.isfinite(q4))


def test_direction_is_followed_where_reachable(ik, kin):
    rng = np.random.default_rng(9)
    lo, hi = limits(ik.geometry['left'])
    for _ in range(100):
        target = point_pose(kin, ik, 'left', rng.uniform(lo, hi), 'wrist')
        res = ik.solve_arm(target[:3, 3], 'left', point='wrist', direction=3.0 * target[:3, 0])
        assert res.reachable and res.direction_error_rad < 1e-6


def test_elbow_offset_is_not_neglected(ik, kin):
    """Measured error of the thesis simplification (ElbowOffsetY = 0) on the real V3.3 arm."""
    thesis = ArmIk.__new__(ArmIk)
    thesis.geometry = {s: dataclasses.replace(g, elbow_offset_y=0.0)
                       for s, g in ik.geometry.items()}
    rng = np.random.default_rng(10)
    lo, hi = limits(ik.geometry['left'])
    errors = []
    for _ in range(100):
        target = point_pose(kin, ik, 'left', rng.uniform(lo, hi), 'hand')[:3, 3]
        res = thesis.solve_arm(target, 'left', point='hand')
        got = point_pose(kin, ik, 'left', res.angles, 'hand')[:3, 3]
        errors.append(float(np.linalg.norm(got - target)))
    # ignoring the 15 mm offset misplaces the hand by R_s·(0, e_y, 0), i.e. 15 mm (more where the
    # shorter thesis arm cannot reach the target); the exact treatment: < 1e-6 m (tests above)
    assert np.median(errors) == pytest.approx(0.015, abs=1e-6)
    assert 0.015 - 1e-6 < max(errors) < 0.03
