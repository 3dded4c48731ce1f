"""Kinematic model of one NAO arm: URDF constants, target points and forward kinematics.

Chain of one arm (torso frame, lengths/axes from the URDF joint origins):

    T_torso_wrist = Trans(o_sh) · Rot_y(q_sp) · Rot_z(q_sr) · Trans(l_up, e_y, 0) · Rot_x(q_ey)
                    · Rot_z(q_er) · Trans(l_low, 0, 0) · Rot_x(q_wy)

(sp ShoulderPitch, sr ShoulderRoll, ey ElbowYaw, er ElbowRoll, wy WristYaw; e_y = ElbowOffsetY,
±15 mm on V3.3). Target points P (:data:`POINTS`):
  'wrist'   — the l_wrist/r_wrist origin, on the WristYaw axis at d_f = l_low from the elbow;
  'hand'    — the thesis' *Handnullposition*: HandOffsetX further along the wrist axis
              (d_f = l_low + HandOffsetX); neither depends on WristYaw;
  'gripper' — the l_gripper/r_gripper effector (NAOqi's hand effector), HandOffsetZ = 12.31 mm
              below that axis, so it turns with WristYaw; at WristYaw = 0 it is the fixed point
              o = (d_f, 0, −HandOffsetZ) of the forearm frame (:meth:`ArmGeometry.offset`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

ARM_JOINTS = {
    'left': ('LShoulderPitch', 'LShoulderRoll', 'LElbowYaw', 'LElbowRoll', 'LWristYaw'),
    'right': ('RShoulderPitch', 'RShoulderRoll', 'RElbowYaw', 'RElbowRoll', 'RWristYaw'),
}
SIDES = ('left', 'right')
WRIST_FRAMES = {'left': 'l_wrist', 'right': 'r_wrist'}
GRIPPER_FRAMES = {'left': 'l_gripper', 'right': 'r_gripper'}
POINTS = ('wrist', 'hand', 'gripper')


class ArmIkError(ValueError):
    """Bad input to the arm IK (non-finite, wrong shape, unknown side/point) or bad geometry."""


def check_side(side: str) -> str:
    """``side`` if it is one of :data:`SIDES`, else :class:`ArmIkError`."""
    if side not in SIDES:
        raise ArmIkError(f'unknown side {side!r}; expected one of {SIDES}')
    return side


def check_point(point: str) -> str:
    """``point`` if it is one of :data:`POINTS`, else :class:`ArmIkError`."""
    if point not in POINTS:
        raise ArmIkError(f'unknown point {point!r}; expected one of {POINTS}')
    return point


def rot(axis: str, t) -> np.ndarray:
    """Rotations (N, 3, 3) about ``axis`` (x, y or z) by the angles ``t`` (scalar or N) [rad]."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    c, s = np.cos(t), np.sin(t)
    out = np.zeros((len(t), 3, 3))
    i, j = {'x': (1, 2), 'y': (2, 0), 'z': (0, 1)}[axis]
    k = 3 - i - j
    out[:, k, k] = 1.0
    out[:, i, i], out[:, j, j], out[:, i, j], out[:, j, i] = c, c, -s, s
    return out


@dataclass(frozen=True)
class ArmGeometry:
    """One arm: shoulder (ShoulderPitch origin in base_link) [m], upper_arm, elbow_offset_y,
    lower_arm, hand_offset_x, hand_offset_z [m], limits [rad] in :data:`ARM_JOINTS` order."""

    side: str
    joint_names: tuple[str, ...]
    shoulder: tuple[float, float, float]
    upper_arm: float
    elbow_offset_y: float
    lower_arm: float
    hand_offset_x: float
    hand_offset_z: float
    lower: tuple[float, ...]
    upper: tuple[float, ...]

    @classmethod
    def from_model(cls, model, side: str) -> 'ArmGeometry':
        """Extract the arm of ``side`` from a :class:`nao_walk.description.robot_model.RobotModel`."""
        side = check_side(side)
        names = ARM_JOINTS[side]
        chain = model.chain(model.root, GRIPPER_FRAMES[side])
        moving = [j for j in chain if j.type != 'fixed']
        if tuple(j.name for j in moving[:5]) != names:
            raise ArmIkError(f'{side} arm chain {[j.name for j in moving]} != {names}...')
        for j in chain:
            if not np.allclose(np.asarray(j.origin)[:3, :3], np.eye(3), atol=1e-12):
                raise ArmIkError(f'joint {j.name}: rotated origins are not supported')
        axes = [np.asarray(j.axis, dtype=float) for j in moving[:5]]
        wanted = ((0, 1, 0), (0, 0, 1), (1, 0, 0), (0, 0, 1), (1, 0, 0))
        for ax, want, name in zip(axes, wanted, names):
            if not np.allclose(ax / np.linalg.norm(ax), want, atol=1e-9):
                raise ArmIkError(f'joint {name}: axis {ax} != {want}')
        offs = [np.asarray(j.origin, dtype=float)[:3, 3] for j in chain]
        idx = [chain.index(j) for j in moving[:5]]
        elbow, wrist = offs[idx[2]], offs[idx[4]]
        hand = sum(offs[idx[4] + 1:], np.zeros(3))
        if np.linalg.norm(offs[idx[1]]) > 1e-12 or np.linalg.norm(offs[idx[3]]) > 1e-12:
            raise ArmIkError('ShoulderRoll/ElbowRoll must sit at the previous joint')
        if max(abs(elbow[2]), abs(wrist[1]), abs(wrist[2]), abs(hand[1])) > 1e-12:
            raise ArmIkError(f'unsupported arm offsets elbow={elbow} wrist={wrist} hand={hand}')
        return cls(side=side, joint_names=names, shoulder=tuple(float(v) for v in offs[idx[0]]),
                   upper_arm=float(elbow[0]), elbow_offset_y=float(elbow[1]),
                   lower_arm=float(wrist[0]), hand_offset_x=float(hand[0]),
                   hand_offset_z=float(-hand[2]),
                   lower=tuple(float(model.joints[n].lower) for n in names),
                   upper=tuple(float(model.joints[n].upper) for n in names))

    def reach(self, point: str) -> float:
        """d_f [m]: elbow centre → point on the wrist axis ('hand'/'gripper': HandOffsetX)."""
        return self.lower_arm + (0.0 if point == 'wrist' else self.hand_offset_x)

    def offset(self, point: str) -> tuple[float, float, float]:
        """``point`` relative to the elbow centre in the forearm frame at WristYaw = 0 [m]."""
        return (self.reach(point), 0.0, -self.hand_offset_z if point == 'gripper' else 0.0)

    def forward_batch(self, q: np.ndarray, point: str = 'wrist') -> tuple[np.ndarray, np.ndarray]:
        """(forearm rotations (N,3,3), points (N,3) [m] in base_link) for angles (N, 4) [rad] — or
        (N, 5) for 'gripper' (the only point that depends on WristYaw)."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        rs = rot('y', q[:, 0]) @ rot('z', q[:, 1])
        rf = rs @ rot('x', q[:, 2]) @ rot('z', q[:, 3])
        elbow = np.einsum('nij,j->ni', rs, [self.upper_arm, self.elbow_offset_y, 0.0])
        p = np.asarray(self.shoulder) + elbow + self.reach(point) * rf[:, :, 0]
        if point == 'gripper':        # − HandOffsetZ along the wrist z axis: Rot_x(wy)·e_z
            c, s = np.cos(q[:, 4]), np.sin(q[:, 4])
            z = -s[:, None] * rf[:, :, 1] + c[:, None] * rf[:, :, 2]
            p = p - self.hand_offset_z * z
        return rf, p

    def forward(self, q, point: str = 'wrist') -> np.ndarray:
        """Pose 4×4 in base_link for five angles ``q`` [rad]: wrist frame orientation, position
        [m] of ``point``."""
        q = np.asarray(q, dtype=float)
        rf, p = self.forward_batch(q[None, :], point)
        out = np.eye(4)
        out[:3, :3] = rf[0] @ rot('x', q[4:5])[0]
        out[:3, 3] = p[0]
        return out
