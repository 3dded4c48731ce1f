"""Kinematic model of one NAO leg: URDF constants and plain-math forward kinematics.

Chain of one leg (all frames share the torso orientation at zero angles, lengths from the URDF):

    T_torso_sole = Trans(o_hip) · Rot(a_hyp, q_hyp) · Rot_x(q_roll) · Rot_y(q_pitch)
                   · Trans_z(−l_thigh) · Rot_y(q_knee) · Trans_z(−l_tibia)
                   · Rot_y(q_ankle_pitch) · Rot_x(q_ankle_roll) · Trans_z(−l_foot)

The HipYawPitch axis a_hyp lies in the y–z plane, tilted 45°: a_hyp = Rot_x(φ)·(0, 0, σ) with
φ = +π/4, σ = −1 (left, a = (0, ½√2, −½√2)) and φ = −π/4, σ = +1 (right).

Rotations are row-major 9-tuples (r00, r01, r02, r10, ..., r22) of floats, points are 3-tuples
[m]; the per-call path of the IK (:mod:`nao_walk.kinematics.leg_ik`) uses only these and ``math``, which is
several times faster than small numpy arrays. :meth:`LegGeometry.sole_batch` is the vectorised
(numpy) variant for many configurations at once.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np
from nao_walk.description.names import SIDES, SOLE_FRAME

LEG_JOINTS = {
    'left': ('LHipYawPitch', 'LHipRoll', 'LHipPitch', 'LKneePitch', 'LAnklePitch', 'LAnkleRoll'),
    'right': ('RHipYawPitch', 'RHipRoll', 'RHipPitch', 'RKneePitch', 'RAnklePitch', 'RAnkleRoll'),
}
SOLE_FRAMES = SOLE_FRAME

Rot9 = tuple[float, ...]
"""Rotation matrix as a row-major 9-tuple (r00, r01, r02, r10, ..., r22) [-]."""
Vec3 = tuple[float, float, float]
"""Point or direction (x, y, z) [m] or [-]."""
Frame = tuple[Rot9, Vec3, Optional[Vec3]]
"""(orientation, origin [m], joint axis [-] or None for the sole) in base_link."""

IDENTITY: Rot9 = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)


class LegIkError(ValueError):
    """Bad input to the leg IK (non-finite, wrong shape, unknown side) or unsupported geometry."""


def check_side(side: str) -> str:
    """``side`` if it is one of :data:`SIDES`, else :class:`LegIkError`."""
    if side not in SIDES:
        raise LegIkError(f'unknown side {side!r}; expected one of {SIDES}')
    return side


# --------------------------------------------------------------------- plain-math rotations
def mul(a: Rot9, b: Rot9) -> Rot9:
    """Matrix product a·b of two 9-tuples."""
    return (a[0] * b[0] + a[1] * b[3] + a[2] * b[6], a[0] * b[1] + a[1] * b[4] + a[2] * b[7],
            a[0] * b[2] + a[1] * b[5] + a[2] * b[8], a[3] * b[0] + a[4] * b[3] + a[5] * b[6],
            a[3] * b[1] + a[4] * b[4] + a[5] * b[7], a[3] * b[2] + a[4] * b[5] + a[5] * b[8],
            a[6] * b[0] + a[7] * b[3] + a[8] * b[6], a[6] * b[1] + a[7] * b[4] + a[8] * b[7],
            a[6] * b[2] + a[7] * b[5] + a[8] * b[8])


def rot_x(t: float) -> Rot9:
    """Rot_x(t), ``t`` [rad]."""
    c, s = math.cos(t), math.sin(t)
    return (1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)


def rot_y(t: float) -> Rot9:
    """Rot_y(t), ``t`` [rad]."""
    c, s = math.cos(t), math.sin(t)
    return (c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)


def axis_rot(k: Vec3, t: float) -> Rot9:
    """Rodrigues rotation about unit axis ``k`` by ``t`` [rad]."""
    c, s = math.cos(t), math.sin(t)
    v = 1.0 - c
    x, y, z = k
    return (c + x * x * v, x * y * v - z * s, x * z * v + y * s,
            x * y * v + z * s, c + y * y * v, y * z * v - x * s,
            x * z * v - y * s, y * z * v + x * s, c + z * z * v)


def add_col(p: Vec3, rot: Rot9, col: int, scale: float) -> Vec3:
    """p + scale·(column ``col`` of ``rot``) [m]."""
    return (p[0] + scale * rot[col], p[1] + scale * rot[3 + col], p[2] + scale * rot[6 + col])


def to_matrix(rot: Rot9, p: Sequence[float]) -> np.ndarray:
    """Homogeneous 4×4 from a 9-tuple rotation and a position [m]."""
    out = np.eye(4)
    out[:3, :3] = np.array(rot).reshape(3, 3)
    out[:3, 3] = p
    return out


def is_rotation(r: Rot9, tol: float = 1e-6) -> bool:
    """Orthonormal, det +1 (within ``tol``): rows 0, 1 unit and orthogonal, row 2 = row0 × row1."""
    a0, a1, a2, b0, b1, b2, c0, c1, c2 = r
    return (abs(a0 * a0 + a1 * a1 + a2 * a2 - 1.0) <= tol
            and abs(b0 * b0 + b1 * b1 + b2 * b2 - 1.0) <= tol
            and abs(a0 * b0 + a1 * b1 + a2 * b2) <= tol
            and abs(a1 * b2 - a2 * b1 - c0) <= tol and abs(a2 * b0 - a0 * b2 - c1) <= tol
            and abs(a0 * b1 - a1 * b0 - c2) <= tol)


def rotation_angle(a: Rot9, b: Rot9) -> float:
    """Angle [rad] of aᵀ·b (precise near 0 via the skew part)."""
    a0, a1, a2, a3, a4, a5, a6, a7, a8 = a
    b0, b1, b2, b3, b4, b5, b6, b7, b8 = b
    m00 = a0 * b0 + a3 * b3 + a6 * b6
    m11 = a1 * b1 + a4 * b4 + a7 * b7
    m22 = a2 * b2 + a5 * b5 + a8 * b8
    sx = (a1 * b2 + a4 * b5 + a7 * b8) - (a2 * b1 + a5 * b4 + a8 * b7)
    sy = (a2 * b0 + a5 * b3 + a8 * b6) - (a0 * b2 + a3 * b5 + a6 * b8)
    sz = (a0 * b1 + a3 * b4 + a6 * b7) - (a1 * b0 + a4 * b3 + a7 * b6)
    return math.atan2(0.5 * math.sqrt(sx * sx + sy * sy + sz * sz), 0.5 * (m00 + m11 + m22 - 1.0))


def batch_rot(t: np.ndarray, axis: str) -> np.ndarray:
    """Rot_x or Rot_y (``axis`` 'x' | 'y') for angles ``t`` (N,) [rad] → (N, 3, 3)."""
    c, s = np.cos(t), np.sin(t)
    out = np.zeros((len(t), 3, 3))
    i, j = (1, 2) if axis == 'x' else (2, 0)
    out[:, 3 - i - j, 3 - i - j] = 1.0
    out[:, i, i], out[:, j, j], out[:, i, j], out[:, j, i] = c, c, -s, s
    return out


def clamp(v: float, lo: float, hi: float) -> float:
    """``v`` limited to [lo, hi] (same unit as the arguments)."""
    return min(hi, max(lo, v))


def violation(q: Sequence[float], lower: Sequence[float], upper: Sequence[float]) -> float:
    """Summed amount [rad] by which the angles ``q`` leave their limits (0 inside)."""
    return sum(max(0.0, lo - v) + max(0.0, v - hi) for v, lo, hi in zip(q, lower, upper))


# --------------------------------------------------------------------- the leg
@dataclass(frozen=True)
class LegGeometry:
    """One leg's kinematic constants, read from the URDF joint origins/axes/limits.

    hip_offset: HipYawPitch joint origin in base_link [m]; tilt φ [rad], yaw_sign σ:
    a_hyp = Rot_x(φ)·(0, 0, σ);
    thigh, tibia, foot_height [m]; lower/upper joint limits [rad] in :data:`LEG_JOINTS` order.
    """

    side: str
    joint_names: tuple[str, ...]
    hip_offset: tuple[float, float, float]
    tilt: float
    yaw_sign: float
    thigh: float
    tibia: float
    foot_height: float
    lower: tuple[float, ...]
    upper: tuple[float, ...]

    @classmethod
    def from_model(cls, model, side: str) -> 'LegGeometry':
        """Extract the leg of ``side`` from a :class:`nao_walk.description.robot_model.RobotModel`."""
        side = check_side(side)
        names = LEG_JOINTS[side]
        chain = model.chain(model.root, SOLE_FRAMES[side])
        moving = [j for j in chain if j.type != 'fixed']
        if tuple(j.name for j in moving) != names:
            raise LegIkError(f'{side} leg chain {[j.name for j in moving]} != {names}')
        fixed_after = chain[chain.index(moving[-1]) + 1:]
        for j in chain:
            if not np.allclose(np.asarray(j.origin)[:3, :3], np.eye(3), atol=1e-12):
                raise LegIkError(f'joint {j.name}: rotated origins are not supported')
        offs = [np.asarray(j.origin, dtype=float)[:3, 3] for j in moving]
        sole = sum((np.asarray(j.origin, dtype=float)[:3, 3] for j in fixed_after), np.zeros(3))
        axes = [np.asarray(j.axis, dtype=float) / np.linalg.norm(j.axis) for j in moving]
        expect = {1: (1, 0, 0), 2: (0, 1, 0), 3: (0, 1, 0), 4: (0, 1, 0), 5: (1, 0, 0)}
        for i, ax in expect.items():
            if not np.allclose(axes[i], ax, atol=1e-9):
                raise LegIkError(f'joint {names[i]}: axis {axes[i]} != {ax}')
        for i, lengths in ((1, offs[1]), (2, offs[2]), (5, offs[5])):
            if np.linalg.norm(lengths) > 1e-12:
                raise LegIkError(f'joint {names[i]}: non-zero origin not supported')
        for vec, what in ((offs[3], 'knee'), (offs[4], 'ankle'), (sole, 'sole')):
            if abs(vec[0]) > 1e-12 or abs(vec[1]) > 1e-12 or vec[2] >= 0.0:
                raise LegIkError(f'{what} offset {vec} must be along −z')
        a = axes[0]
        if abs(a[0]) > 1e-9:
            raise LegIkError(f'HipYawPitch axis {a} must lie in the y–z plane')
        sign = -1.0 if a[2] < 0.0 else 1.0
        tilt = math.atan2(-sign * a[1], sign * a[2])
        return cls(side=side, joint_names=names, hip_offset=tuple(float(v) for v in offs[0]),
                   tilt=tilt, yaw_sign=sign, thigh=float(-offs[3][2]), tibia=float(-offs[4][2]),
                   foot_height=float(-sole[2]),
                   lower=tuple(float(model.joints[n].lower) for n in names),
                   upper=tuple(float(model.joints[n].upper) for n in names))

    def frames(self, q: Sequence[float]) -> list[Frame]:
        """(R, p [m], axis) per joint in base_link, then (R, p, None) of the sole, for leg angles
        ``q`` (6) [rad] (plain math)."""
        c, s = math.cos(self.tilt), math.sin(self.tilt)
        axis0 = (0.0, -s * self.yaw_sign, c * self.yaw_sign)
        rot = axis_rot(axis0, q[0])
        p = self.hip_offset
        out: list[Frame] = [(IDENTITY, p, axis0)]
        rot = mul(rot, rot_x(q[1]))
        out.append((rot, p, (rot[0], rot[3], rot[6])))
        rot = mul(rot, rot_y(q[2]))
        out.append((rot, p, (rot[1], rot[4], rot[7])))
        p = add_col(p, rot, 2, -self.thigh)
        rot = mul(rot, rot_y(q[3]))
        out.append((rot, p, (rot[1], rot[4], rot[7])))
        p = add_col(p, rot, 2, -self.tibia)
        rot = mul(rot, rot_y(q[4]))
        out.append((rot, p, (rot[1], rot[4], rot[7])))
        rot = mul(rot, rot_x(q[5]))
        out.append((rot, p, (rot[0], rot[3], rot[6])))
        out.append((rot, add_col(p, rot, 2, -self.foot_height), None))
        return out

    def sole(self, q: Sequence[float]) -> tuple[Rot9, Vec3]:
        """(R 9-tuple, p [m]) of the sole in base_link for leg angles ``q`` [rad] (plain math).

        Pitch, knee and ankle pitch are parallel:
        R = R_hyp·Rot_x(roll)·Rot_y(pitch + knee + ankle_pitch)·Rot_x(ankle_roll).
        """
        c, s = math.cos(self.tilt), math.sin(self.tilt)
        r = mul(axis_rot((0.0, -s * self.yaw_sign, c * self.yaw_sign), q[0]), rot_x(q[1]))
        p1, p2 = q[2], q[2] + q[3]
        # thigh + tibia in the HipRoll child frame: Rot_y(a)·(0,0,−l) = (−l sin a, 0, −l cos a)
        vx = -self.thigh * math.sin(p1) - self.tibia * math.sin(p2)
        vz = -self.thigh * math.cos(p1) - self.tibia * math.cos(p2)
        rot = mul(mul(r, rot_y(p2 + q[4])), rot_x(q[5]))
        f, o = self.foot_height, self.hip_offset
        return rot, (o[0] + r[0] * vx + r[2] * vz - f * rot[2],
                     o[1] + r[3] * vx + r[5] * vz - f * rot[5],
                     o[2] + r[6] * vx + r[8] * vz - f * rot[8])

    def sole_batch(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised :meth:`sole` for angles (N, 6) [rad]: rotations (N, 3, 3), positions (N, 3)
        [m]."""
        c, s = math.cos(self.tilt), math.sin(self.tilt)
        k = np.array([0.0, -s * self.yaw_sign, c * self.yaw_sign])
        kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
        sh, ch = np.sin(q[:, 0])[:, None, None], np.cos(q[:, 0])[:, None, None]
        r = np.eye(3) + sh * kx + (1.0 - ch) * (kx @ kx)
        r = r @ batch_rot(q[:, 1], 'x')
        p1, p2 = q[:, 2], q[:, 2] + q[:, 3]
        v = np.stack([-self.thigh * np.sin(p1) - self.tibia * np.sin(p2), np.zeros(len(q)),
                      -self.thigh * np.cos(p1) - self.tibia * np.cos(p2)], axis=1)
        rot = r @ batch_rot(p2 + q[:, 4], 'y') @ batch_rot(q[:, 5], 'x')
        pos = (np.asarray(self.hip_offset) + np.einsum('nij,nj->ni', r, v)
               - self.foot_height * rot[:, :, 2])
        return rot, pos

    def forward(self, q: Sequence[float]) -> np.ndarray:
        """Sole pose 4×4 in base_link for leg angles ``q`` (6) [rad]."""
        rot, p = self.sole([float(v) for v in q])
        return to_matrix(rot, p)
