"""Closest leg configuration for sole targets outside the workspace or the joint limits.

Criterion (also reported for reachable targets):

    cost = |Δp|² + ρ²·e_rot²   [m²]

with Δp the sole position error [m], ρ = ``rotation_weight_m`` [m/rad] and e_rot the rotation
angle [rad] for the 6-DoF solve, or |n − n_target| = 2·sin(∠(n, n_target)/2) [-] (sole normals)
for the fixed-HipYawPitch (5-DoF) solve.

:func:`closest` minimises it with a box-constrained damped Gauss–Newton (Levenberg–Marquardt,
:func:`refine`) from the best :data:`MAX_REFINED_SEEDS` of the given seeds (the clamped analytic
branches of :mod:`nao_walk.kinematics.leg_closed_form`) and, optionally, the best points of a 4⁶ grid over
the joint limits (:func:`grid_seeds`, global search). Angles never leave the limits, never NaN.
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from nao_walk.kinematics.box_lm import box_lm
from nao_walk.kinematics.leg_geometry import LegGeometry, Rot9, Vec3, clamp, mul, rotation_angle

MAX_REFINED_SEEDS = 4
REFINE_ITERATIONS = 60

PoseErrors = tuple[float, float, float]
"""(position error [m], rotation error [rad], sole-normal error [rad])."""


def pose_errors(g: LegGeometry, q: Sequence[float], rot_t: Rot9, pos_t: Vec3) -> PoseErrors:
    """Errors of the sole at angles ``q`` [rad] vs the target (R_t, p_t [m]) in base_link."""
    rot, p = g.sole(q)
    dp = math.dist(p, pos_t)
    rot_err = rotation_angle(rot, rot_t)
    dot = rot[2] * rot_t[2] + rot[5] * rot_t[5] + rot[8] * rot_t[8]
    n_err = math.acos(max(-1.0, min(1.0, dot)))
    return dp, rot_err, n_err


def cost(errs: PoseErrors, rho: float, fixed_hyp: bool) -> float:
    """cost [m²] of :func:`pose_errors` with rotation weight ``rho`` [m/rad] (module docstring)."""
    dp, rot_err, n_err = errs
    e = 2.0 * math.sin(0.5 * n_err) if fixed_hyp else rot_err
    return dp * dp + (rho * e) ** 2


def rotvec(r: np.ndarray) -> np.ndarray:
    """Rotation vector (axis·angle [rad]) of the 3×3 ``r`` (ndarray), robust up to π."""
    skew = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    s = 0.5 * np.linalg.norm(skew)
    c = 0.5 * (np.trace(r) - 1.0)
    angle = math.atan2(s, c)
    if s > 1e-9:
        return skew * (angle / (2.0 * s))
    if c > 0.0:
        return 0.5 * skew
    # angle ≈ π: axis from the symmetric part
    sym = 0.5 * (r + np.eye(3))
    axis = sym[np.argmax(np.diag(sym))]
    return angle * axis / np.linalg.norm(axis)


def grid_seeds(g: LegGeometry, rot_t: Rot9, pos_t: Vec3, rho: float, fixed_hyp: bool,
               hyp: float, count: int = 4) -> list[list[float]]:
    """Best ``count`` configurations [rad] of a 4^k grid spanning the limits (global seeds for the
    LM); with ``fixed_hyp`` HipYawPitch = ``hyp`` [rad] and a 4⁵ grid over the other joints."""
    lo, hi = np.array(g.lower), np.array(g.upper)
    levels = lo + (hi - lo) * np.array([[0.0], [1.0 / 3.0], [2.0 / 3.0], [1.0]])
    grids = np.meshgrid(*[levels[:, i] for i in range(6)], indexing='ij')
    q = np.stack([m.ravel() for m in grids], axis=1)
    if fixed_hyp:
        q = np.unique(q[:, 1:], axis=0)
        q = np.concatenate([np.full((len(q), 1), hyp), q], axis=1)
    rot, pos = g.sole_batch(q)
    rt = np.array(rot_t).reshape(3, 3)
    cost_ = np.sum((pos - np.asarray(pos_t)) ** 2, axis=1)
    if fixed_hyp:
        cost_ += rho * rho * np.sum((rot[:, :, 2] - rt[:, 2]) ** 2, axis=1)
    else:
        tr = np.einsum('nij,ij->n', rot, rt)
        cost_ += rho * rho * np.arccos(np.clip(0.5 * (tr - 1.0), -1.0, 1.0)) ** 2
    return q[np.argsort(cost_)[:count]].tolist()


def residual(g: LegGeometry, q: Sequence[float], rot_t: Rot9, pos_t: Vec3, rho: float,
             fixed_hyp: bool) -> tuple[np.ndarray, np.ndarray]:
    """Residual r (6) [m] and Jacobian J (6×6) [m/rad] of the refinement cost |r|² (plain math
    → ndarray).

    Pose: r = [p − p_t, ρ·rotvec(R·R_tᵀ)], J_i = [a_i × (p − p_i), ρ·a_i];
    normal: r = [p − p_t, ρ·(n − n_t)], J_i = [a_i × (p − p_i), ρ·a_i × n].
    """
    frames = g.frames(q)
    rot, p, _ = frames[-1]
    px, py, pz = p
    if fixed_hyp:
        nx, ny, nz = rot[2], rot[5], rot[8]
        r_rot = [rho * (nx - rot_t[2]), rho * (ny - rot_t[5]), rho * (nz - rot_t[8])]
    else:
        r_rot = (rho * rotvec(np.array(mul(rot, (rot_t[0], rot_t[3], rot_t[6], rot_t[1], rot_t[4],
                                                 rot_t[7], rot_t[2], rot_t[5], rot_t[8])))
                              .reshape(3, 3))).tolist()
    cols = []
    for _, pj, (ax, ay, az) in frames[:-1]:
        dx, dy, dz = px - pj[0], py - pj[1], pz - pj[2]
        lin = (ay * dz - az * dy, az * dx - ax * dz, ax * dy - ay * dx)
        if fixed_hyp:
            ang = (rho * (ay * nz - az * ny), rho * (az * nx - ax * nz), rho * (ax * ny - ay * nx))
        else:
            ang = (rho * ax, rho * ay, rho * az)
        cols.append(lin + ang)
    res = np.array([px - pos_t[0], py - pos_t[1], pz - pos_t[2]] + r_rot)
    return res, np.array(cols).T


def refine(g: LegGeometry, seed: Sequence[float], rot_t: Rot9, pos_t: Vec3, rho: float,
           fixed_hyp: bool, iterations: int = REFINE_ITERATIONS) -> list[float]:
    """Box-constrained Levenberg–Marquardt on the leg angles [rad] from ``seed`` (clamped to the
    limits; HipYawPitch frozen if ``fixed_hyp``); the cost never increases."""
    lo, hi = np.array(g.lower), np.array(g.upper)
    free = np.ones(6, dtype=bool)
    free[0] = not fixed_hyp
    q, _ = box_lm(lambda qq: residual(g, qq.tolist(), rot_t, pos_t, rho, fixed_hyp),
                  np.array(seed, dtype=float), lo, hi, iterations, free=free, tol=1e-16,
                  floor=1.0)
    return q.tolist()


def closest(g: LegGeometry, rot_t: Rot9, pos_t: Vec3, seeds: Sequence[Sequence[float]],
            start: tuple[float, list[float], PoseErrors], rho: float, fixed_hyp: bool,
            global_seeds: bool, max_seeds: int = MAX_REFINED_SEEDS,
            iterations: int = REFINE_ITERATIONS) -> tuple[float, list[float], PoseErrors]:
    """(cost [m²], angles [rad], errors) of the best configuration found: ``start`` (cost,
    angles, errors — the best clamped seed) or an LM result (at most ``iterations`` steps each)
    from the best ``max_seeds`` of ``seeds`` (plus :func:`grid_seeds` if ``global_seeds``).

    Work is bounded: at most ``max_seeds · iterations`` residual/Jacobian evaluations."""
    lower, upper = g.lower, g.upper
    best_cost, q, errs = start
    seeds = list(seeds)
    if global_seeds:
        seeds += grid_seeds(g, rot_t, pos_t, rho, fixed_hyp, q[0])
    scores = [cost(pose_errors(g, [clamp(v, lo, hi) for v, lo, hi in zip(sd, lower, upper)],
                               rot_t, pos_t), rho, fixed_hyp)
              for sd in seeds]
    order = sorted(range(len(seeds)), key=scores.__getitem__)
    for seed in [seeds[i] for i in order[:max_seeds]]:
        qn = refine(g, seed, rot_t, pos_t, rho, fixed_hyp, iterations)
        errs_n = pose_errors(g, qn, rot_t, pos_t)
        cost_n = cost(errs_n, rho, fixed_hyp)
        if cost_n < best_cost:
            best_cost, q, errs = cost_n, qn, errs_n
    return best_cost, q, errs
