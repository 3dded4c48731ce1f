"""Analytic leg inverse kinematics of the NAO (thesis 6.2.1, eq. 6.14–6.26), derived anew.

This module is the entry point (:class:`LegIk`); the pieces live in
  :mod:`nao_walk.kinematics.leg_geometry`    — the leg chain from the URDF and its forward kinematics,
  :mod:`nao_walk.kinematics.leg_closed_form` — the analytic 6-DoF and fixed-HipYawPitch (5-DoF) branches,
  :mod:`nao_walk.kinematics.leg_nearest`     — the closest configuration for unreachable targets.
Their public names are re-exported here (``from nao_walk.kinematics.leg_ik import LEG_JOINTS, LegIk``).

Full 6-DoF solve (:meth:`LegIk.solve_leg`): the closed-form solution with knee > 0 and the
non-flipped AnkleRoll; if it violates a limit, both knee signs and both AnkleRoll branches are
tried, and the fixed-HipYawPitch solve with the clamped HipYawPitch when that one is out of range.

Fixed HipYawPitch (:meth:`LegIk.solve_leg_with_fixed_hyp`, 5 DoF, hyp clamped to its limits):
**matched exactly (where reachable): the sole position and the sole normal.** The residual is a
rotation about the sole normal (the foot's yaw), which no remaining joint can change; it is
reported as ``rotation_error_rad``.

Both legs (:meth:`LegIk.solve_legs`): the two HipYawPitch joints are one motor; the support leg
is solved with 6 DoF, its HipYawPitch imposed on the other leg (5 DoF).

Outside the workspace or the joint limits the hip–ankle distance is clamped to its reachable
range, angles are clamped to the limits and a box-constrained damped Gauss–Newton
(Levenberg–Marquardt) refinement minimises ``cost = |Δp|² + ρ²·e_rot²`` [m²]
(ρ = ``rotation_weight_m`` [m/rad]; e_rot = rotation angle for the 6-DoF solve, |n − n_target|
for the 5-DoF solve); the result carries ``reachable=False``. Never NaN. The fast path
(reachable targets) is plain ``math`` on floats.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from nao_walk.kinematics.leg_closed_form import hip_orth, solve5, solve5_all, solve6
from nao_walk.kinematics.leg_geometry import (LEG_JOINTS, SIDES, SOLE_FRAMES, LegGeometry, LegIkError,
                                   Rot9, Vec3, check_side, clamp, is_rotation, violation)
from nao_walk.kinematics.leg_nearest import (MAX_REFINED_SEEDS, REFINE_ITERATIONS, closest, cost,
                                            pose_errors)

__all__ = ['SIDES', 'LEG_JOINTS', 'SOLE_FRAMES', 'POSITION_TOL_M', 'ROTATION_TOL_RAD',
           'DEFAULT_ROTATION_WEIGHT_M', 'MAX_REFINED_SEEDS', 'REFINE_ITERATIONS', 'UNREACHABLE_MODES', 'LegIkError',
           'LegGeometry', 'LegIkResult', 'LegPairIkResult', 'LegIk']

POSITION_TOL_M = 1e-7
ROTATION_TOL_RAD = 1e-7
DEFAULT_ROTATION_WEIGHT_M = 0.1
UNREACHABLE_MODES = ('global', 'local', 'clamp')


@dataclass(frozen=True)
class LegIkResult:
    """angles [rad] (6, :data:`LEG_JOINTS` order); errors of FK(angles) vs the target.

    reachable: the promised quantities are matched within tolerance with in-limit angles (6-DoF:
    full pose; fixed HipYawPitch: position and sole normal). rotation_error_rad is always the full
    rotation angle; normal_error_rad the angle between achieved and target sole z axes; cost [m²]
    as in the module docstring.
    """

    angles: np.ndarray
    reachable: bool
    position_error_m: float
    rotation_error_rad: float
    normal_error_rad: float
    cost: float


@dataclass(frozen=True)
class LegPairIkResult:
    """Both legs solved with one shared HipYawPitch; ``support`` was solved first (6 DoF)."""

    left: LegIkResult
    right: LegIkResult
    support: str

    @property
    def reachable(self) -> bool:
        return self.left.reachable and self.right.reachable

    @property
    def hip_yaw_pitch(self) -> float:
        return float(self.left.angles[0])

    def as_mapping(self) -> dict[str, float]:
        """Joint name → angle [rad] for :meth:`Kinematics.vector` (both HipYawPitch equal)."""
        out = dict(zip(LEG_JOINTS['left'], self.left.angles.tolist()))
        out.update(zip(LEG_JOINTS['right'], self.right.angles.tolist()))
        return out


def _target(pose) -> tuple[Rot9, Vec3]:
    """Validate a 4×4 pose [m]; return (R as 9-tuple, p [m])."""
    if isinstance(pose, np.ndarray):
        if pose.shape != (4, 4):
            raise LegIkError(f'sole pose must be 4x4, got shape {pose.shape}')
        rows = pose.tolist()
    else:
        try:
            rows = [[float(v) for v in row] for row in pose]
        except (TypeError, ValueError) as exc:
            raise LegIkError(f'sole pose must be a 4x4 array: {exc}') from None
        if len(rows) != 4 or any(len(r) != 4 for r in rows):
            raise LegIkError('sole pose must be 4x4')
    r0, r1, r2, _ = rows
    flat = r0 + r1 + r2
    if not all(math.isfinite(v) for v in flat):
        raise LegIkError('sole pose contains NaN or inf')
    rot = (r0[0], r0[1], r0[2], r1[0], r1[1], r1[2], r2[0], r2[1], r2[2])
    if not is_rotation(rot):
        raise LegIkError('sole pose rotation is not orthonormal')
    return rot, (r0[3], r1[3], r2[3])


def _check_angle(value, what: str) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise LegIkError(f'{what} must be a number, got {value!r}') from None
    if not math.isfinite(out):
        raise LegIkError(f'{what} must be finite, got {out}')
    return out


class LegIk:
    """Leg IK of both legs; geometry from the URDF via :class:`RobotModel`.

    solve_leg(T, side) -> LegIkResult                   # 6 DoF, sole pose T in base_link
    solve_leg_with_fixed_hyp(T, side, hyp) -> LegIkResult  # 5 DoF, HipYawPitch given
    solve_legs(T_left, T_right, support) -> LegPairIkResult
    """

    def __init__(self, model: Optional[object] = None,
                 rotation_weight_m: float = DEFAULT_ROTATION_WEIGHT_M,
                 unreachable: str = 'global', refined_seeds: int = MAX_REFINED_SEEDS,
                 refine_iterations: int = REFINE_ITERATIONS):
        """``unreachable``: how targets that cannot be matched are handled —
        'global' (default): LM from the analytic branches and the best points of a 4⁶ grid
        (closest pose; ~10 ms); 'local': LM from the analytic branches only (may stop in a
        local minimum); 'clamp': clamped analytic solution only (µs, not the closest).
        ``refined_seeds`` × ``refine_iterations`` bounds the LM work of one unreachable leg solve
        (residual/Jacobian evaluations, ~20–40 µs each): 'local' with a small budget is a fixed bound
        for a control cycle (whole-body IK: 1 × 8).
        ``rotation_weight_m`` ρ [m/rad] of the cost (module docstring)."""
        if model is None:
            from nao_walk.description.robot_model import RobotModel
            model = RobotModel.load()
        if unreachable not in UNREACHABLE_MODES:
            raise LegIkError(f'unreachable must be one of {UNREACHABLE_MODES}, got {unreachable!r}')
        if not (math.isfinite(rotation_weight_m) and rotation_weight_m >= 0.0):
            raise LegIkError(f'rotation_weight_m must be finite and >= 0, got {rotation_weight_m}')
        self.geometry = {s: LegGeometry.from_model(model, s) for s in SIDES}
        self.rotation_weight_m = float(rotation_weight_m)
        self.unreachable = unreachable
        if int(refined_seeds) < 1 or int(refine_iterations) < 1:
            raise LegIkError('refined_seeds and refine_iterations must be >= 1')
        self.refined_seeds = int(refined_seeds)
        self.refine_iterations = int(refine_iterations)

    # ----------------------------------------------------------------- public API
    def forward(self, angles, side: str) -> np.ndarray:
        """Sole pose 4×4 in base_link of ``side`` for its six angles [rad]."""
        g = self.geometry[check_side(side)]
        q = np.asarray(angles, dtype=float)
        if q.shape != (6,) or not np.isfinite(q).all():
            raise LegIkError(f'leg angles must be 6 finite values, got {q.shape}')
        return g.forward(q)

    def solve_leg(self, pose, side: str) -> LegIkResult:
        """Six leg angles placing the sole of ``side`` at ``pose`` (4×4 in base_link)."""
        g = self.geometry[check_side(side)]
        rot, pos = _target(pose)
        return self._solve6(g, rot, pos)

    def _solve6(self, g: LegGeometry, rot: Rot9, pos: Vec3) -> LegIkResult:
        rot_o, q = hip_orth(g, rot, pos)
        cands = [solve6(g, rot_o, q, 1.0, 1.0)]
        if violation(cands[0], g.lower, g.upper) > 0.0:
            # other branches: knee sign (knee may be slightly negative), AnkleRoll ± π
            cands += [solve6(g, rot_o, q, ks, rb)
                      for ks, rb in ((-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0))]
            best = min(cands, key=lambda c: violation(c, g.lower, g.upper))
            hyp = clamp(best[0], g.lower[0], g.upper[0])
            if hyp != best[0]:
                # HipYawPitch out of range: the 5-DoF solve with the clamped value is a better seed.
                cands += solve5_all(g, rot_o, q, hyp)
        return self._finish(g, rot, pos, cands, fixed_hyp=False)

    def solve_leg_with_fixed_hyp(self, pose, side: str, hyp: float) -> LegIkResult:
        """Five leg angles (HipYawPitch = ``hyp`` [rad], clamped to its limits) for ``pose``."""
        g = self.geometry[check_side(side)]
        hyp = _check_angle(hyp, 'hyp')
        rot, pos = _target(pose)
        return self._solve5(g, rot, pos, hyp)

    def _solve5(self, g: LegGeometry, rot: Rot9, pos: Vec3, hyp: float) -> LegIkResult:
        hyp = clamp(hyp, g.lower[0], g.upper[0])
        rot_o, q = hip_orth(g, rot, pos)
        cands = [solve5(g, rot_o, q, hyp, 1.0, 1.0, 1.0)]
        if violation(cands[0], g.lower, g.upper) > 0.0:
            cands += solve5_all(g, rot_o, q, hyp)
        return self._finish(g, rot, pos, cands, fixed_hyp=True)

    def solve_legs(self, pose_left, pose_right, support: str = 'left') -> LegPairIkResult:
        """Both legs with the shared HipYawPitch (one motor).

        The ``support`` leg is solved with all six DoF, its HipYawPitch is then imposed on the other
        leg, whose sole position and sole normal are matched exactly where reachable (its yaw about
        the sole normal is what the coupling takes away). Note: the thesis (6.2.1) describes the
        reverse order inside the fixed-HipYawPitch solve (hip first, ankle from the leftover
        rotation).
        """
        support = check_side(support)
        return self.solve_legs_checked(_target(pose_left), _target(pose_right), support)

    def solve_legs_checked(self, target_left: tuple[Rot9, Vec3], target_right: tuple[Rot9, Vec3],
                           support: str) -> LegPairIkResult:
        """:meth:`solve_legs` for targets already validated: (R as a 9-tuple of an orthonormal
        matrix, p [m]) of finite floats per sole, ``support`` 'left' or 'right' (the whole-body
        IK checks its inputs once per call and skips the per-leg checks here)."""
        if support == 'left':
            first = self._solve6(self.geometry['left'], *target_left)
            second = self._solve5(self.geometry['right'], *target_right, float(first.angles[0]))
            return LegPairIkResult(left=first, right=second, support=support)
        first = self._solve6(self.geometry['right'], *target_right)
        second = self._solve5(self.geometry['left'], *target_left, float(first.angles[0]))
        return LegPairIkResult(left=second, right=first, support=support)

    # ----------------------------------------------------------------- selection
    def _finish(self, g: LegGeometry, rot_t: Rot9, pos_t: Vec3, cands: list[list[float]],
                fixed_hyp: bool) -> LegIkResult:
        """Best clamped candidate by cost; if it misses the target, :func:`leg_nearest.closest`
        (unless ``unreachable='clamp'``)."""
        lower, upper = g.lower, g.upper
        rho = self.rotation_weight_m
        best = None
        for q in cands:
            qc = [lo if v < lo else hi if v > hi else v for v, lo, hi in zip(q, lower, upper)]
            errs = pose_errors(g, qc, rot_t, pos_t)
            c = cost(errs, rho, fixed_hyp)
            if best is None or c < best[0]:
                best = (c, qc, errs)
        c, q, errs = best
        ok = errs[0] <= POSITION_TOL_M and (errs[2] if fixed_hyp else errs[1]) <= ROTATION_TOL_RAD
        if not ok and self.unreachable != 'clamp':
            c, q, errs = closest(g, rot_t, pos_t, cands, (c, q, errs), rho, fixed_hyp,
                                 global_seeds=self.unreachable == 'global',
                                 max_seeds=self.refined_seeds,
                                 iterations=self.refine_iterations)
            ok = (errs[0] <= POSITION_TOL_M
                  and (errs[2] if fixed_hyp else errs[1]) <= ROTATION_TOL_RAD)
        return LegIkResult(angles=np.array(q), reachable=bool(ok), position_error_m=errs[0],
                           rotation_error_rad=errs[1], normal_error_rad=errs[2], cost=c)
