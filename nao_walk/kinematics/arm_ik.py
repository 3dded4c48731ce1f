"""Arm inverse kinematics of the NAO (thesis 6.2.2), ElbowOffsetY taken into account exactly.

This module is the entry point (:class:`ArmIk`); the pieces live in
  :mod:`nao_walk.kinematics.arm_geometry` — the arm chain from the URDF, target points, forward kinematics,
  :mod:`nao_walk.kinematics.arm_circle`   — the closed-form elbow-circle solution within the joint limits,
  :mod:`nao_walk.kinematics.arm_nearest`  — the closest configuration for unreachable target points.
Their public names are re-exported here (``from nao_walk.kinematics.arm_ik import ARM_JOINTS, ArmIk``).

Target points P (``point=``, :data:`POINTS`): 'wrist' and 'hand' lie on the WristYaw axis and do
not depend on WristYaw; they are placed by the elbow circle (ShoulderPitch, ShoulderRoll,
ElbowYaw, ElbowRoll), then WristYaw = the twist about the forearm axis that best matches the
requested rotation (eq. 6.34–6.36), clamped. 'gripper' (HandOffsetZ below that axis) turns with
WristYaw: with a requested rotation, P + HandOffsetZ·z (z of the wrist frame, first the requested
one, then the achieved one, iterated) is solved as a 'hand' target; without one, WristYaw = 0
and the gripper is a fixed point of the forearm frame, solved exactly on the circle; if the
iteration does not meet the position, a 5-DoF box-constrained LM (WristYaw included) finishes
it.

Unreachable: the configuration with the smallest distance to P (clamped circle samples + a
coarse grid, then a box-constrained LM), ``reachable=False``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from nao_walk.description.transforms import rotation_angle_between
from nao_walk.kinematics.arm_circle import (CIRCLE_SAMPLES, REFINE_ROUNDS, REFINE_SAMPLES,
                                 circle_position)
from nao_walk.kinematics.arm_geometry import (ARM_JOINTS, GRIPPER_FRAMES, POINTS, SIDES, WRIST_FRAMES,
                                   ArmGeometry, ArmIkError, check_point, check_side)
from nao_walk.kinematics.arm_nearest import nearest

__all__ = ['ARM_JOINTS', 'SIDES', 'WRIST_FRAMES', 'GRIPPER_FRAMES', 'POINTS', 'POSITION_TOL_M',
           'CIRCLE_SAMPLES', 'GRIPPER_ITERATIONS', 'REFINE_ROUNDS', 'REFINE_SAMPLES',
           'ArmIkError', 'ArmGeometry', 'ArmIkResult', 'ArmIk']

POSITION_TOL_M = 1e-7
GRIPPER_ITERATIONS = 12


@dataclass(frozen=True)
class ArmIkResult:
    """angles [rad] (5, :data:`ARM_JOINTS` order); reachable: position matched within
    POSITION_TOL_M [m] with in-limit angles; direction_error_rad: forearm (hand pointing) axis vs
    the requested direction; rotation_error_rad: full wrist rotation vs the requested rotation
    (0.0 when not requested)."""

    angles: np.ndarray
    reachable: bool
    position_error_m: float
    direction_error_rad: float
    rotation_error_rad: float


def _vector(value, what: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ArmIkError(f'{what} must be numeric') from None
    if arr.shape != (3,):
        raise ArmIkError(f'{what} must have shape (3,), got {arr.shape}')
    if not np.isfinite(arr).all():
        raise ArmIkError(f'{what} contains NaN or inf')
    return arr


def _rotation(value) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ArmIkError('rotation must be numeric') from None
    if arr.shape == (4, 4):
        arr = arr[:3, :3]
    if arr.shape != (3, 3) or not np.isfinite(arr).all():
        raise ArmIkError(f'rotation must be a finite 3x3 (or 4x4) matrix, got {arr.shape}')
    if np.abs(arr @ arr.T - np.eye(3)).max() > 1e-6 or np.linalg.det(arr) < 0.0:
        raise ArmIkError('rotation is not orthonormal')
    return arr


class ArmIk:
    """Arm IK of both arms (geometry from the URDF via :class:`RobotModel`).

    solve_arm(position, side, point='hand', direction=None, rotation=None) -> ArmIkResult
    """

    def __init__(self, model: Optional[object] = None):
        if model is None:
            from nao_walk.description.robot_model import RobotModel
            model = RobotModel.load()
        self.geometry = {s: ArmGeometry.from_model(model, s) for s in SIDES}

    def forward(self, angles, side: str, point: str = 'wrist') -> np.ndarray:
        """4×4 pose (wrist orientation, target point position [m]) for five arm angles [rad]."""
        g = self.geometry[check_side(side)]
        q = np.asarray(angles, dtype=float)
        if q.shape != (5,) or not np.isfinite(q).all():
            raise ArmIkError(f'arm angles must be 5 finite values, got shape {q.shape}')
        return g.forward(q, check_point(point))

    def solve_arm(self, position, side: str, point: str = 'hand', direction=None,
                  rotation=None) -> ArmIkResult:
        """Angles placing ``point`` of the ``side`` arm at ``position`` [m, base_link].

        point: 'wrist' | 'hand' | 'gripper' (module docstring). direction: desired forearm/hand
        pointing axis (wrist x axis) in base_link; rotation: desired wrist frame orientation 3×3
        (its x axis is used as direction if ``direction`` is None). Without either, the elbow is
        preferred as low as possible and WristYaw = 0. The position has priority; orientation is
        matched where the arm can (exactly if it comes from an in-limit configuration).
        """
        g = self.geometry[check_side(side)]
        point = check_point(point)
        target = _vector(position, 'position')
        rot_t = None if rotation is None else _rotation(rotation)
        if direction is not None:
            dir_t = _vector(direction, 'direction')
            norm = float(np.linalg.norm(dir_t))
            if norm < 1e-12:
                raise ArmIkError('direction must be non-zero')
            dir_t = dir_t / norm
        else:
            dir_t = None if rot_t is None else rot_t[:, 0]
        if point == 'gripper':
            angles, exact = _gripper(g, target, dir_t, rot_t)
        else:
            q4, exact = circle_position(g, target - np.asarray(g.shoulder), g.offset(point), dir_t)
            if not exact:
                q4 = nearest(g, target, point, q4)
            angles = np.array(list(q4) + [_wrist_yaw(g, q4, rot_t)])
        pose = g.forward(angles, point)
        pos_err = float(np.linalg.norm(pose[:3, 3] - target))
        dir_err = 0.0 if dir_t is None else _angle(pose[:3, 0], dir_t)
        rot_err = 0.0 if rot_t is None else rotation_angle_between(pose[:3, :3], rot_t)
        in_limits = bool(np.all(angles >= g.lower) and np.all(angles <= g.upper))
        reachable = bool(exact and in_limits and pos_err <= POSITION_TOL_M)
        return ArmIkResult(angles=angles, reachable=reachable,
                           position_error_m=pos_err, direction_error_rad=dir_err,
                           rotation_error_rad=rot_err)



def _wrist_yaw(g: ArmGeometry, q4, rot_t: Optional[np.ndarray]) -> float:
    """Twist [rad] about the forearm axis best matching ``rot_t`` (eq. 6.34–6.36), clamped;
    0 if ``rot_t`` is None."""
    if rot_t is None:
        return 0.0
    rel = g.forward_batch(np.array([q4]), 'wrist')[0][0].T @ rot_t
    yaw = math.atan2(rel[2, 1] - rel[1, 2], rel[1, 1] + rel[2, 2])
    return min(g.upper[4], max(g.lower[4], yaw))


def _gripper(g: ArmGeometry, target: np.ndarray, dir_t: Optional[np.ndarray],
             rot_t: Optional[np.ndarray]) -> tuple[np.ndarray, bool]:
    """l_gripper = H − HandOffsetZ·z_wrist with H on the wrist axis: fixed-point iteration
    H = target + HandOffsetZ·z_wrist(solution) (z from ``rot_t`` first), then the 5-DoF LM.
    Returns (angles [rad], exact)."""
    shoulder = np.asarray(g.shoulder)
    z = None if rot_t is None else rot_t[:, 2]
    best, best_err, best_exact = None, math.inf, False
    for _ in range(GRIPPER_ITERATIONS):
        hand = target if z is None else target + g.hand_offset_z * z
        if z is None:             # WristYaw = 0: the gripper is a fixed forearm-frame point
            q4, exact = circle_position(g, target - shoulder, g.offset('gripper'), dir_t)
        else:
            q4, exact = circle_position(g, hand - shoulder, g.offset('hand'), dir_t)
        angles = np.array(list(q4) + [_wrist_yaw(g, q4, rot_t)])
        pose = g.forward(angles, 'gripper')
        err = float(np.linalg.norm(pose[:3, 3] - target))
        if err < best_err:
            best, best_err, best_exact = angles, err, exact
        if err <= 1e-3 * POSITION_TOL_M or rot_t is None:   # no rotation: one exact pass
            break
        z = pose[:3, 2]
    if best_exact and best_err <= POSITION_TOL_M:
        return best, True
    angles = nearest(g, target, 'gripper', best)
    err = float(np.linalg.norm(g.forward(angles, 'gripper')[:3, 3] - target))
    return angles, err <= POSITION_TOL_M


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    """Angle [rad] between the vectors ``a`` and ``b``."""
    return math.atan2(float(np.linalg.norm(np.cross(a, b))), float(a @ b))
