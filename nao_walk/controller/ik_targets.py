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
    return tf.translation([sw.x, sw.y, sw.z]) @ tf.rot_z(sw.yaw)


def torso_rpy(targets: WalkTargets) -> tuple[float, float, float]:
    """Torso orientation for the IK: engine roll, no pitch (the speed lean is applied after the
    IK), and half the swing yaw so that turning is shared by both hips (one HipYawPitch)."""
    return (targets.torso_roll, 0.0, 0.5 * targets.swing.yaw)
