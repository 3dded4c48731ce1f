"""Shared by the test_arm_* files: sides and points, joint limits, and the independent URDF FK
(nao_walk.kinematics.body) of an arm point."""
from __future__ import annotations

import numpy as np

from nao_walk.description import transforms as tf
from nao_walk.kinematics.arm_geometry import ARM_JOINTS, GRIPPER_FRAMES, WRIST_FRAMES

SIDES = ('left', 'right')
POINTS = ('hand', 'wrist', 'gripper')


def limits(g):
    """(lower, upper) joint limits of an ArmGeometry as arrays."""
    return np.array(g.lower), np.array(g.upper)


def q26(kin, side, angles):
    q = np.zeros(26)
    for name, value in zip(ARM_JOINTS[side], angles):
        q[kin.joint_names.index(name)] = value
    return q


def point_pose(kin, ik, side, angles, point):
    """URDF FK (H1's Kinematics) of the wrist frame, moved along its x axis for 'hand';
    the l_gripper/r_gripper frame for 'gripper'."""
    if point == 'gripper':
        return kin.frame(q26(kin, side, angles), GRIPPER_FRAMES[side])
    wrist = kin.frame(q26(kin, side, angles), WRIST_FRAMES[side])
    if point == 'hand':
        wrist = wrist @ tf.translation([ik.geometry[side].hand_offset_x, 0.0, 0.0])
    return wrist
