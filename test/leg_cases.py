"""Shared by the test_leg_* files: sides, joint limits, the independent URDF FK
(nao_walk.kinematics.body) of a sole, and the pose error."""
from __future__ import annotations

import numpy as np

from nao_walk.description import transforms as tf
from nao_walk.kinematics.leg_geometry import LEG_JOINTS, SOLE_FRAMES

SIDES = ('left', 'right')


def limits(model, side):
    """(lower, upper) joint limits of a leg as arrays, read from the URDF model."""
    names = LEG_JOINTS[side]
    return (np.array([model.joints[n].lower for n in names]),
            np.array([model.joints[n].upper for n in names]))


def q26(kin, side, angles):
    q = np.zeros(26)
    for name, value in zip(LEG_JOINTS[side], angles):
        q[kin.joint_names.index(name)] = value
    return q


def sole(kin, side, angles):
    """Sole pose by the URDF FK (H1's Kinematics), not by the IK module's own FK."""
    return kin.frame(q26(kin, side, angles), SOLE_FRAMES[side])


def pose_error(a, b):
    """(position distance, rotation angle) between two 4x4 poses."""
    return (float(np.linalg.norm(a[:3, 3] - b[:3, 3])),
            tf.rotation_angle_between(a[:3, :3], b[:3, :3]))
