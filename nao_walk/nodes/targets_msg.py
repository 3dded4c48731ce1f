"""Walking targets ↔ trajectory_msgs/MultiDOFJointTrajectory (topic /walk/targets).

One point per cycle; ``header.stamp`` = stamp of the sensor cycle the targets answer;
``header.frame_id`` = support sole ('l_sole' or 'r_sole'), all poses in its ground frame.
``joint_names`` and the meaning of ``points[0].transforms[i]``:

=================  ==========================================================================
``com``            translation = CoM target (x, y, z) [m]; velocities[i].linear = CoM velocity
``swing_sole``     translation + rotation = pose of the other sole [m]
``torso``          rotation = torso orientation for the IK (roll, yaw) [rad]
``hip_pitch_lean`` rotation about y = extra torso pitch added after the IK through both
                   HipPitch joints (speed control, thesis 8.2) [rad]
``arm_swing``      translation.x / .y = LShoulderPitch / RShoulderPitch offsets [rad]
``stiffness``      translation.x = requested joint stiffness 0..1; translation.y = 1 in double
                   support (the CoM target is then the static ZMP: the estimator's filter prior)
=================  ==========================================================================
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from geometry_msgs.msg import Transform, Twist
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from nao_walk.description import transforms as tf
from nao_walk.description.names import FRAME_SIDE, SOLE_FRAME

NAMES = ('com', 'swing_sole', 'torso', 'hip_pitch_lean', 'arm_swing', 'stiffness')
SUPPORT_FRAMES = tuple(FRAME_SIDE)


class TargetsMessageError(ValueError):
    """A /walk/targets message that does not follow the layout above."""


@dataclass(frozen=True)
class DecodedTargets:
    support: str                      # 'left' | 'right'
    com: tuple[float, float, float]
    swing_sole: np.ndarray            # 4x4
    torso_rpy: tuple[float, float, float]
    hip_pitch_lean: float
    arm_swing: tuple[float, float]
    stiffness: float
    double_support: bool = False


def _transform(xyz=(0.0, 0.0, 0.0), rot=None) -> Transform:
    t = Transform()
    t.translation.x, t.translation.y, t.translation.z = (float(v) for v in xyz)
    w, x, y, z = tf.quaternion_wxyz(np.eye(3) if rot is None else rot)
    t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z = float(w), float(x), float(y), float(z)
    return t


def encode(stamp, support: str, com, com_velocity, swing_sole: np.ndarray, torso_rpy,
           hip_pitch_lean: float, arm_swing, stiffness: float,
           double_support: bool = False) -> MultiDOFJointTrajectory:
    msg = MultiDOFJointTrajectory()
    msg.header.stamp = stamp
    msg.header.frame_id = SOLE_FRAME[support]
    msg.joint_names = list(NAMES)
    p = MultiDOFJointTrajectoryPoint()
    p.transforms = [
        _transform(com),
        _transform(swing_sole[:3, 3], swing_sole[:3, :3]),
        _transform(rot=tf.rpy_matrix(torso_rpy)),
        _transform(rot=tf.rot_y(hip_pitch_lean)[:3, :3]),
        _transform((arm_swing[0], arm_swing[1], 0.0)),
        _transform((stiffness, 1.0 if double_support else 0.0, 0.0)),
    ]
    vel = [Twist() for _ in NAMES]
    vel[0].linear.x, vel[0].linear.y = float(com_velocity[0]), float(com_velocity[1])
    p.velocities = vel
    msg.points = [p]
    return msg


def _check_layout(msg: MultiDOFJointTrajectory) -> None:
    if msg.header.frame_id not in SUPPORT_FRAMES:
        raise TargetsMessageError(f'frame_id {msg.header.frame_id!r} is not a support sole')
    if tuple(msg.joint_names) != NAMES or len(msg.points) != 1 \
            or len(msg.points[0].transforms) != len(NAMES):
        raise TargetsMessageError(f'expected joint_names {NAMES} and one point')


def decode(msg: MultiDOFJointTrajectory) -> DecodedTargets:
    _check_layout(msg)
    tr = msg.points[0].transforms
    vals = []
    for t in tr:
        vals += [t.translation.x, t.translation.y, t.translation.z,
                 t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z]
    if not all(math.isfinite(v) for v in vals):
        raise TargetsMessageError('non-finite target values')

    def rot(t):
        return tf.quaternion_to_matrix([t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z])

    swing = tf.from_rotation_translation(rot(tr[1]), [tr[1].translation.x, tr[1].translation.y,
                                                      tr[1].translation.z])
    lean = rot(tr[3])
    return DecodedTargets(
        support=FRAME_SIDE[msg.header.frame_id],
        com=(tr[0].translation.x, tr[0].translation.y, tr[0].translation.z),
        swing_sole=swing, torso_rpy=tuple(float(v) for v in tf.rotation_to_rpy(rot(tr[2]))),
        hip_pitch_lean=math.atan2(lean[0, 2], lean[0, 0]),
        arm_swing=(tr[4].translation.x, tr[4].translation.y),
        stiffness=min(max(tr[5].translation.x, 0.0), 1.0),
        double_support=tr[5].translation.y > 0.5)


def com_and_double_support(msg: MultiDOFJointTrajectory) -> tuple[tuple[float, float], bool]:
    """(CoM target x, y [m], double support) without decoding the rotations (the estimator
    reads only these, every cycle)."""
    _check_layout(msg)
    com, flags = msg.points[0].transforms[0].translation, msg.points[0].transforms[5].translation
    if not all(math.isfinite(v) for v in (com.x, com.y, flags.y)):
        raise TargetsMessageError('non-finite target values')
    return (com.x, com.y), flags.y > 0.5
