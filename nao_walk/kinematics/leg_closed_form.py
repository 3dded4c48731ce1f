"""Closed-form leg IK branches of the NAO (thesis 6.2.1, eq. 6.14–6.26), derived anew.

The leg chain and the HipYawPitch axis a_hyp = Rot_x(φ)·(0, 0, σ) are those of
:mod:`nao_walk.kinematics.leg_geometry`. Rot(a_hyp, q) = Rot_x(φ)·Rot_z(σq)·Rot_x(−φ), so in the tilted hip
frame *HipOrth* (target pre-multiplied by Rot_x(−φ), :func:`hip_orth`) the hip becomes a z–x–y
gimbal (eq. 6.25):

    R_o = Rot_z(σ q_hyp) · Rot_x(q_roll − φ) · Rot_y(q_pitch + q_knee + q_ankle_pitch)
          · Rot_x(q_ankle_roll)

Full 6-DoF solve (:func:`solve6`): the hip centre seen from the ankle frame, h = −R_oᵀ·q
(q = ankle − hip in HipOrth [m]), gives the knee from |h| (law of cosines, eq. 6.17/6.18),
AnkleRoll = atan2(h_y, h_z) (eq. 6.22) and AnklePitch from the direction of h in the x–z plane
(eq. 6.19–6.21); the remaining rotation R_o·Rot_x(−q_ankle_roll) = Rot_z Rot_x Rot_y yields
HipYawPitch, HipRoll and HipPitch (eq. 6.26). Branches: knee sign ±1, AnkleRoll ± π.

Fixed HipYawPitch (:func:`solve5`, 5 DoF): after undoing Rot_z(σ q_hyp) the ankle position fixes
knee, HipRoll and HipPitch exactly; AnklePitch and AnkleRoll then turn the sole normal (sole z
axis) exactly onto the target normal. The residual is a rotation about the sole normal (the
foot's yaw), which no remaining joint can change. The thesis solves this case in the reverse
order (hip and knee from the target, then the ankle from the leftover rotation); here knee and
hip come from the ankle position and the ankle from the leftover rotation. Branches: knee sign,
hip (HipRoll ± π) and ankle (AnkleRoll ± π).

Every branch returns finite angles [rad] in :data:`~nao_walk.kinematics.leg_geometry.LEG_JOINTS` order
without regard to the joint limits; the hip–ankle distance is clamped to the reachable range
(knee between straight and its upper limit). Plain ``math`` on floats (µs per call).
"""
from __future__ import annotations

import math

from nao_walk.kinematics.leg_geometry import LegGeometry, Rot9, Vec3


def wrap(a: float) -> float:
    """Angle ``a`` [rad] wrapped to (−π, π]."""
    return math.atan2(math.sin(a), math.cos(a))


def hip_orth(g: LegGeometry, rot: Rot9, pos: Vec3) -> tuple[Rot9, Vec3]:
    """Ankle in HipOrth for the sole target (R, p [m]) in base_link:
    R_o = Rot_x(−φ)·R, q = Rot_x(−φ)·(p + R·(0,0,l_foot) − o_hip) [m]."""
    f = g.foot_height
    x = pos[0] + rot[2] * f - g.hip_offset[0]
    y = pos[1] + rot[5] * f - g.hip_offset[1]
    z = pos[2] + rot[8] * f - g.hip_offset[2]
    c, s = math.cos(g.tilt), math.sin(g.tilt)
    q = (x, c * y + s * z, -s * y + c * z)
    rot_o = (rot[0], rot[1], rot[2],
             c * rot[3] + s * rot[6], c * rot[4] + s * rot[7], c * rot[5] + s * rot[8],
             -s * rot[3] + c * rot[6], -s * rot[4] + c * rot[7], -s * rot[5] + c * rot[8])
    return rot_o, q


def knee_angle(g: LegGeometry, dist: float, sign: float) -> float:
    """Knee angle [rad] from the hip–ankle distance ``dist`` [m] (eq. 6.17/6.18); the distance is
    clamped to [straight knee, knee at its upper limit]; ``sign`` ±1 picks the branch."""
    l1, l2 = g.thigh, g.tibia
    cos_k = (dist * dist - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    cos_k = min(1.0, max(math.cos(g.upper[3]), cos_k))
    return sign * math.acos(cos_k)


def solve6(g: LegGeometry, r: Rot9, q: Vec3, knee_sign: float, branch: float) -> list[float]:
    """Six angles [rad] for the HipOrth target (R_o ``r``, ankle ``q`` [m]); ``knee_sign`` ±1,
    ``branch`` −1: hip "below" the ankle in the foot's y–z plane (AnkleRoll ± π)."""
    # Hip centre in the ankle frame: h = −R_oᵀ q.
    hx = -(r[0] * q[0] + r[3] * q[1] + r[6] * q[2])
    hy = -(r[1] * q[0] + r[4] * q[1] + r[7] * q[2])
    hz = -(r[2] * q[0] + r[5] * q[1] + r[8] * q[2])
    knee = knee_angle(g, math.sqrt(hx * hx + hy * hy + hz * hz), knee_sign)
    ankle_roll = math.atan2(branch * hy, branch * hz)
    wx = -g.thigh * math.sin(knee)
    wz = g.thigh * math.cos(knee) + g.tibia
    ankle_pitch = math.atan2(wx, wz) - math.atan2(hx, branch * math.sqrt(hy * hy + hz * hz))
    # M = R_o · Rot_x(−ankle_roll) = Rot_z(σ q_hyp) Rot_x(roll − φ) Rot_y(P)
    c, s = math.cos(ankle_roll), math.sin(ankle_roll)
    m01 = r[1] * c - r[2] * s
    m11 = r[4] * c - r[5] * s
    m20, m21, m22 = r[6], r[7] * c - r[8] * s, r[7] * s + r[8] * c
    roll = math.asin(max(-1.0, min(1.0, m21))) + g.tilt
    big_p = math.atan2(-m20, m22)
    hyp = g.yaw_sign * math.atan2(-m01, m11)
    pitch = wrap(big_p - knee - ankle_pitch)
    return [hyp, roll, pitch, knee, wrap(ankle_pitch), ankle_roll]


def solve5(g: LegGeometry, r: Rot9, q: Vec3, hyp: float, knee_sign: float, hip_branch: float,
           ankle_branch: float) -> list[float]:
    """Six angles [rad] with HipYawPitch = ``hyp`` [rad] for the HipOrth target (R_o ``r``, ankle
    ``q`` [m]): ankle position and sole normal exact; branches ±1 each."""
    # Undo Rot_z(σ hyp): q_y = Rot_z(−σ hyp) q, R_y = Rot_z(−σ hyp) R_o.
    c, s = math.cos(g.yaw_sign * hyp), math.sin(g.yaw_sign * hyp)
    x, y, z = c * q[0] + s * q[1], -s * q[0] + c * q[1], q[2]
    knee = knee_angle(g, math.sqrt(x * x + y * y + z * z), knee_sign)
    rr = math.atan2(hip_branch * y, -hip_branch * z)       # HipRoll − φ
    m = hip_branch * math.sqrt(y * y + z * z)
    pitch = wrap(math.atan2(-x, m) - math.atan2(g.tibia * math.sin(knee),
                                                g.thigh + g.tibia * math.cos(knee)))
    # sole normal n = R_y e_z, then N e_z = Ry(−(pitch+knee)) Rx(−rr) n = Ry(ap) Rx(ar) e_z.
    nx = c * r[2] + s * r[5]
    ny = -s * r[2] + c * r[5]
    nz = r[8]
    cr, sr = math.cos(rr), math.sin(rr)
    ny, nz = cr * ny + sr * nz, -sr * ny + cr * nz
    cp, sp = math.cos(pitch + knee), math.sin(pitch + knee)
    nx, nz = cp * nx - sp * nz, sp * nx + cp * nz
    ankle_roll = math.atan2(-ny, ankle_branch * math.sqrt(nx * nx + nz * nz))
    ankle_pitch = math.atan2(ankle_branch * nx, ankle_branch * nz)
    return [hyp, wrap(rr + g.tilt), pitch, knee, ankle_pitch, ankle_roll]


def solve5_all(g: LegGeometry, r: Rot9, q: Vec3, hyp: float) -> list[list[float]]:
    """:func:`solve5` for all eight branch combinations (knee, hip, ankle)."""
    return [solve5(g, r, q, hyp, ks, hb, ab)
            for ks in (1.0, -1.0) for hb in (1.0, -1.0) for ab in (1.0, -1.0)]
