"""Closest arm configuration for target points the arm cannot reach within its limits.

Minimises |P(q) − target|² [m²] over the positioning angles q (ShoulderPitch, ShoulderRoll,
ElbowYaw, ElbowRoll; plus WristYaw for 'gripper', the only point that depends on it) inside the
joint limits: a box-constrained Levenberg–Marquardt (:func:`lm_position`) from the six best of
several seeds (the given one, 72 clamped elbow-circle samples of :mod:`nao_walk.kinematics.arm_circle`, a
coarse 7⁴ (×3) grid over the limits), :func:`nearest`.
"""
from __future__ import annotations

import math

import numpy as np

from nao_walk.kinematics.arm_circle import circle_angles
from nao_walk.kinematics.box_lm import box_lm
from nao_walk.kinematics.arm_geometry import ArmGeometry, rot


def nearest(g: ArmGeometry, target: np.ndarray, point: str, seed) -> np.ndarray:
    """In-limit angles [rad] (4; 5 for 'gripper') placing ``point`` closest to ``target`` [m,
    base_link]: box-constrained LM from the best of several seeds (the given one, clamped circle
    samples, a coarse grid)."""
    n = 5 if point == 'gripper' else 4
    lo, hi = np.array(g.lower[:n]), np.array(g.upper[:n])
    counts = (7, 7, 7, 7, 3)[:n]
    levels = [np.linspace(lo[i], hi[i], counts[i]) for i in range(n)]
    grid = np.stack([m.ravel() for m in np.meshgrid(*levels, indexing='ij')], axis=1)
    v = target - np.asarray(g.shoulder)
    circle, _ = circle_angles(g, v, g.offset(point),
                              np.linspace(-math.pi, math.pi, 72, endpoint=False))
    if n == 5:
        circle = np.concatenate([circle, np.zeros((len(circle), 1))], axis=1)
    cands = np.clip(np.concatenate([np.asarray(seed)[None, :n], circle, grid]), lo, hi)
    dist = np.linalg.norm(g.forward_batch(cands, point)[1] - target, axis=1)
    best_q, best_c = None, math.inf
    for q0 in cands[np.argsort(dist)[:6]]:
        q, c = lm_position(g, q0, target, point, lo, hi)
        if c < best_c:
            best_q, best_c = q, c
    return best_q


def lm_position(g: ArmGeometry, q, target: np.ndarray, point: str, lo: np.ndarray,
                hi: np.ndarray, iterations: int = 80) -> tuple[np.ndarray, float]:
    """Box-constrained LM on (sp, sr, ey, er[, wy]) [rad] minimising |P(q) − target|² [m²];
    J_i = a_i × (P − o_i) with joint axes a_i and joint positions o_i in base_link. Returns
    (angles, cost)."""
    shoulder = np.asarray(g.shoulder)
    d_f = g.reach(point)

    def jac(qq):
        rs = rot('y', qq[0])[0] @ rot('z', qq[1])[0]
        rx = rs @ rot('x', qq[2])[0]
        rf = rx @ rot('z', qq[3])[0]
        elbow = shoulder + rs @ np.array([g.upper_arm, g.elbow_offset_y, 0.0])
        p = elbow + d_f * rf[:, 0]
        axes = [(0.0, 1.0, 0.0), rs[:, 2], rs[:, 0], rx[:, 2]]
        origins = [shoulder, shoulder, elbow, elbow]
        if len(qq) == 5:              # gripper: WristYaw about the forearm axis through the wrist
            wrist = elbow + g.lower_arm * rf[:, 0]
            p = p - g.hand_offset_z * (rf @ rot('x', qq[4])[0])[:, 2]
            axes.append(rf[:, 0])
            origins.append(wrist)
        a = np.stack(axes)
        d = p - np.stack(origins)
        cols = np.stack([a[:, 1] * d[:, 2] - a[:, 2] * d[:, 1],
                         a[:, 2] * d[:, 0] - a[:, 0] * d[:, 2],
                         a[:, 0] * d[:, 1] - a[:, 1] * d[:, 0]])
        return p - target, cols

    return box_lm(jac, np.asarray(q, dtype=float), lo, hi, iterations, tol=1e-12, floor=0.0)
