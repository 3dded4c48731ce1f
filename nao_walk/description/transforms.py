"""Rigid transforms as 4×4 homogeneous matrices (the thesis' KinematicMatrix, eq. 6.1–6.9).

A transform ``T_a_b`` maps coordinates given in frame ``b`` into frame ``a``:
``p_a = T_a_b @ [p_b, 1]``. Composition is matrix product, ``T_a_c = T_a_b @ T_b_c``.
Rotations follow REP-103 (right-handed, x forward, y left, z up); angles in [rad],
lengths in [m].
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

Matrix = NDArray[np.float64]


def translation(xyz: ArrayLike) -> Matrix:
    """Pure translation by ``xyz`` [m]."""
    out = np.eye(4)
    out[:3, 3] = np.asarray(xyz, dtype=float)
    return out


def rot_x(angle: float) -> Matrix:
    """Rotation about x by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    out = np.eye(4)
    out[1, 1], out[1, 2], out[2, 1], out[2, 2] = c, -s, s, c
    return out


def rot_y(angle: float) -> Matrix:
    """Rotation about y by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    out = np.eye(4)
    out[0, 0], out[0, 2], out[2, 0], out[2, 2] = c, s, -s, c
    return out


def rot_z(angle: float) -> Matrix:
    """Rotation about z by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    out = np.eye(4)
    out[0, 0], out[0, 1], out[1, 0], out[1, 1] = c, -s, s, c
    return out


def axis_angle_matrix(axis: ArrayLike, angle: float) -> NDArray[np.float64]:
    """3×3 rotation about unit ``axis`` by ``angle`` [rad] (Rodrigues)."""
    k = np.asarray(axis, dtype=float)
    norm = np.linalg.norm(k)
    if norm == 0.0:
        raise ValueError('rotation axis must be non-zero')
    k = k / norm
    c, s = math.cos(angle), math.sin(angle)
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + s * kx + (1.0 - c) * (kx @ kx)


def rot_axis(axis: ArrayLike, angle: float) -> Matrix:
    """Rotation about unit ``axis`` by ``angle`` [rad] as a 4×4 transform."""
    out = np.eye(4)
    out[:3, :3] = axis_angle_matrix(axis, angle)
    return out


def rpy_matrix(rpy: ArrayLike) -> NDArray[np.float64]:
    """3×3 rotation of URDF roll-pitch-yaw ``rpy`` [rad]: R = Rz(yaw) · Ry(pitch) · Rx(roll)."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), \
        math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def from_rpy_xyz(rpy: ArrayLike, xyz: ArrayLike) -> Matrix:
    """Transform with rotation ``rpy`` [rad] (URDF convention) and translation ``xyz`` [m]."""
    out = np.eye(4)
    out[:3, :3] = rpy_matrix(rpy)
    out[:3, 3] = np.asarray(xyz, dtype=float)
    return out


def from_rotation_translation(rotation: ArrayLike, xyz: ArrayLike) -> Matrix:
    """Transform from a 3×3 rotation and a translation [m]."""
    out = np.eye(4)
    out[:3, :3] = np.asarray(rotation, dtype=float)
    out[:3, 3] = np.asarray(xyz, dtype=float)
    return out


def inverse(transform: Matrix) -> Matrix:
    """Inverse of a rigid transform (eq. 6.9): (R, p)⁻¹ = (Rᵀ, −Rᵀp)."""
    rot_t = transform[:3, :3].T
    out = np.eye(4)
    out[:3, :3] = rot_t
    out[:3, 3] = -rot_t @ transform[:3, 3]
    return out


def compose(*transforms: Matrix) -> Matrix:
    """Product T₁ · T₂ · … of any number of transforms."""
    out = np.eye(4)
    for t in transforms:
        out = out @ t
    return out


def apply(transform: Matrix, points: ArrayLike) -> NDArray[np.float64]:
    """Apply ``transform`` to a point (3,) or points (N, 3) [m]."""
    pts = np.asarray(points, dtype=float)
    return pts @ transform[:3, :3].T + transform[:3, 3]


def rotation_to_rpy(rotation: ArrayLike) -> NDArray[np.float64]:
    """URDF roll-pitch-yaw [rad] of a 3×3 rotation (inverse of :func:`rpy_matrix`)."""
    m = np.asarray(rotation, dtype=float)
    pitch = math.atan2(-m[2, 0], math.hypot(m[0, 0], m[1, 0]))
    roll = math.atan2(m[2, 1], m[2, 2])
    yaw = math.atan2(m[1, 0], m[0, 0])
    return np.array([roll, pitch, yaw])


def rotation_angle_between(rot_a: ArrayLike, rot_b: ArrayLike) -> float:
    """Angle [rad] of the relative rotation Rₐᵀ R_b (0 when equal), robust near 0 and π."""
    rel = np.asarray(rot_a, dtype=float).T @ np.asarray(rot_b, dtype=float)
    # sin from the skew part and cos from the trace keeps precision for tiny angles.
    sin_part = 0.5 * np.linalg.norm([rel[2, 1] - rel[1, 2], rel[0, 2] - rel[2, 0],
                                     rel[1, 0] - rel[0, 1]])
    cos_part = 0.5 * (np.trace(rel) - 1.0)
    return math.atan2(sin_part, cos_part)


def quaternion_wxyz(rotation: ArrayLike) -> NDArray[np.float64]:
    """Unit quaternion (w, x, y, z) of a 3×3 rotation, w ≥ 0."""
    m = np.asarray(rotation, dtype=float)
    tr = np.trace(m)
    if tr > 0.0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = np.array([0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s,
                      (m[1, 0] - m[0, 1]) / s])
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = np.array([(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s,
                      (m[0, 2] + m[2, 0]) / s])
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = np.array([(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s,
                      (m[1, 2] + m[2, 1]) / s])
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = np.array([(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s,
                      (m[1, 2] + m[2, 1]) / s, 0.25 * s])
    q /= np.linalg.norm(q)
    return q if q[0] >= 0.0 else -q


def quaternion_to_matrix(wxyz: ArrayLike) -> NDArray[np.float64]:
    """3×3 rotation of a quaternion (w, x, y, z); normalises the input."""
    w, x, y, z = np.asarray(wxyz, dtype=float) / np.linalg.norm(wxyz)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


# Quaternion order: this project computes with (w, x, y, z) (MuJoCo's order); ROS messages
# (geometry_msgs/Quaternion) carry (x, y, z, w) -- convert at the message boundary only.

def yaw_of_quaternion_wxyz(wxyz: ArrayLike) -> float:
    """Yaw [rad] (rotation about world z, ZYX convention) of a unit quaternion (w, x, y, z)."""
    w, x, y, z = (float(v) for v in wxyz)
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def quaternion_wxyz_of_yaw(yaw: float) -> tuple[float, float, float, float]:
    """(w, x, y, z) of a rotation by ``yaw`` [rad] about z."""
    return math.cos(yaw / 2.0), 0.0, 0.0, math.sin(yaw / 2.0)
