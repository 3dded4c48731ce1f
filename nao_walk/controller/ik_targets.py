"""Walking-engine targets (:class:`nao_walk.gait.engine.WalkTargets`) → whole-body IK inputs.

Shared by the in-process closed loop and the walking_engine node (which sends them to the
kinematics node on /walk/targets), so both hand the IK exactly the same numbers.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from nao_walk.description import transforms as tf
from nao_walk.gait.engine import WalkTargets
from nao_walk.lipm.phase import Side

SIDE_NAME = {Side.LEFT: 'left', Side.RIGHT: 'right'}


def swing_matrix(targets: WalkTargets) -> NDArray[np.float64]:
    """4×4 swing-sole pose in the support-sole frame from the engine's FootPose."""
    sw = targets.swing
    return swing_pose_matrix(sw.x, sw.y, sw.z, sw.yaw)


def swing_pose_matrix(x: float, y: float, z: float, yaw: float) -> NDArray[np.float64]:
    """4×4 sole pose from position [m] and yaw [rad] (the kinematics node's entry)."""
    return tf.translation([x, y, z]) @ tf.rot_z(yaw)


def torso_rpy(targets: WalkTargets) -> tuple[float, float, float]:
    """Torso orientation for the IK (see :func:`torso_orientation`)."""
    return torso_orientation(targets.torso_roll, targets.swing.yaw)


def torso_orientation(torso_roll: float, swing_yaw: float) -> tuple[float, float, float]:
    """Torso (roll, pitch, yaw) for the IK [rad]: engine roll, no pitch (the speed lean is
    applied after the IK), and half the swing yaw so that turning is shared by both hips (one
    HipYawPitch)."""
    return (torso_roll, 0.0, 0.5 * swing_yaw)
