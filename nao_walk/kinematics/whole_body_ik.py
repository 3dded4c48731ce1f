"""Walking targets → joint angles with the CoM iteration of thesis 8.2 ("Besonderheiten").

Targets are given in the **support-sole frame** (``l_sole``/``r_sole`` of the support foot, which
stands flat on the floor): the whole-body CoM target ``c*`` [m], the swing sole pose
``T_sup_swing`` (4×4) and the torso orientation ``R_sup_torso`` (roll, pitch, yaw [rad]).

The CoM in the torso frame, ``c_T(q)``, depends on the leg angles that are being solved for, so
the torso position follows from a fixed-point iteration (the thesis reports < 1 mm after three
iterations)::

    p_torso ← c* − R_sup_torso · ĉ               (torso origin in the support-sole frame;
                                                   ĉ: the guess of c_T, first c_T(q_seed))
    T_torso_sup = (R_sup_torso, p_torso)⁻¹,  T_torso_swing = T_torso_sup · T_sup_swing
    q ← leg IK(T_torso_sup, T_torso_swing; support leg first, shared HipYawPitch)
    r ← |R_sup_torso · c_T(q) + p_torso − c*|      (= |c_T(q) − ĉ|: stop when r < tol)

The plain iteration (next guess = c_T(q)) converges linearly: moving the torso by δ moves the
legs, and with them c_T, by ≈ ρ·δ, ρ ≈ 0.17-0.33 (the legs' share of the mass, measured), so
each iteration gains only a factor ≈ 0.3. The next guess is therefore Aitken-extrapolated with
a fixed ρ̂ = ``CONTRACTION``: ĉ ← c_T(q) + ρ̂/(1 − ρ̂)·(c_T(q) − ĉ), which leaves an error factor
(ρ − ρ̂)/(1 − ρ̂) ≈ ±0.11 per iteration instead of ρ; the fixed point is the same.

The reported error is the **achieved** one, from the solved angles alone: with the support sole
where FK puts it (T_torso_sole(q)), the CoM in that frame is T_torso_sole(q)⁻¹ · c_T(q) and

    e = |T_torso_sole(q)⁻¹ · c_T(q) − c*|   [m]

For reachable targets e = r (up to the leg IK tolerance); for unreachable ones the legs cannot
put the sole where the iteration asks, r can still be ≈ 0 while e is the real miss (up to 0.7 m
for a CoM target 1 m high), and ``reachable`` is False.

Bounded time: each iteration is one analytic two-leg solve; a leg target outside the workspace
adds at most ``refined_seeds · refine_iterations`` Levenberg–Marquardt steps per leg
(:class:`~nao_walk.kinematics.leg_ik.LegIk`, 'local' mode), so one call costs at most
``iterations · 2 · refined_seeds · refine_iterations`` LM steps plus ``iterations + 1`` FK/CoM
evaluations, independent of the target (bench/kinematics.py measures the worst case).

The iteration starts from the previous *commanded* angles, not the measured ones: the computed
CoM is then independent of sensor noise, which the thesis found essential for stability.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nao_walk.description import transforms as tf
from nao_walk.kinematics.body import Kinematics
from nao_walk.kinematics.leg_geometry import is_rotation
from nao_walk.kinematics.leg_ik import LEG_JOINTS, LegIk
from nao_walk.description.robot_model import JOINT_NAMES
from nao_walk.description.names import SOLE_FRAME

Array = NDArray[np.float64]
SUPPORT_SIDES = ('left', 'right')
REFINED_SEEDS = 1          # LM starts per unreachable leg solve
REFINE_ITERATIONS = 8      # LM steps per start
# contraction rate ρ of the plain CoM iteration (module docstring); measured 0.17-0.33 along a
# 0.3 m/s walk of the shipped URDF; the middle of that range keeps the error factor
# |ρ − ρ̂|/(1 − ρ̂) ≤ 0.11 over it, and any ρ in (−0.5, 1.0) still converges.
CONTRACTION = 0.25


def _leg_target(pose: Array) -> tuple[tuple[float, ...], tuple[float, float, float]]:
    """(R as a row-major 9-tuple, p [m]) of a 4×4 pose, the leg IK's target form."""
    r0, r1, r2, _ = pose.tolist()
    return ((r0[0], r0[1], r0[2], r1[0], r1[1], r1[2], r2[0], r2[1], r2[2]),
            (r0[3], r1[3], r2[3]))


class WholeBodyIkError(ValueError):
    """Invalid targets (non-finite numbers, unknown support side, bad shapes)."""


@dataclass(frozen=True)
class BodyTargets:
    """One cycle's targets, all in the support-sole frame.

    support: 'left' or 'right' (the foot on the ground whose frame is used).
    com_m: CoM target (x, y, z) [m]; z is the CoM height above the sole plane.
    swing_sole: 4×4 pose of the other sole.
    torso_rpy_rad: torso orientation (roll, pitch, yaw) [rad] relative to the support sole.
    arm_angles: optional mapping joint name → angle [rad] for the arms and head.
    """

    support: str
    com_m: tuple[float, float, float]
    swing_sole: Array
    torso_rpy_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    arm_angles: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class WholeBodyResult:
    """Joint angles (26, JOINT_NAMES order) and how well the CoM target was met.

    com_error_m: achieved CoM error [m] (module docstring, e); residual_m: the fixed-point
    residual r [m] that ends the iteration; reachable: both legs met their targets;
    com_torso_m: c_T(q) [m], the CoM in the torso frame of the returned angles (a guess for the
    next cycle, :meth:`WholeBodyIk.solve`).
    """

    q: Array
    com_error_m: float
    iterations: int
    reachable: bool
    residual_m: float
    com_torso_m: Array


class WholeBodyIk:
    """CoM-iterated two-leg IK (the kinematics node's core).

    Args:
        kinematics: FK/CoM of the URDF (default: the package URDF).
        iterations: maximum fixed-point iterations per call (thesis: 3).
        tolerance_m: stop early when the fixed-point residual is below this [m].
        refined_seeds, refine_iterations: LM budget per unreachable leg solve (module docstring).
    """

    def __init__(self, kinematics: Kinematics | None = None, iterations: int = 3,
                 tolerance_m: float = 1e-4, refined_seeds: int = REFINED_SEEDS,
                 refine_iterations: int = REFINE_ITERATIONS) -> None:
        self.kin = kinematics if kinematics is not None else Kinematics()
        # 'local' with a small fixed LM budget: the global multi-start search (and 'local' with
        # the leg IK's default 4 x 60 steps) takes 10-30 ms on an unreachable target, more than
        # a DCM cycle; near the workspace border the previous cycle's answer is close anyway
        self.leg_ik = LegIk(self.kin.model, unreachable='local', refined_seeds=refined_seeds,
                            refine_iterations=refine_iterations)
        # iterations before the last only need the CoM of a nearby posture: clamped analytic
        # legs (µs) there, the LM search once, in the last iteration
        self._leg_ik_clamped = LegIk(self.kin.model, unreachable='clamp')
        self.iterations = max(1, int(iterations))
        self.tolerance_m = float(tolerance_m)
        self._index = {n: i for i, n in enumerate(JOINT_NAMES)}
        self._leg_idx = {s: np.array([self._index[n] for n in LEG_JOINTS[s]])
                         for s in SUPPORT_SIDES}
        self._sole_idx = {s: self.kin.index[SOLE_FRAME[s]] for s in SUPPORT_SIDES}

    def check(self, targets: BodyTargets) -> None:
        """Raise :class:`WholeBodyIkError` for malformed targets."""
        if targets.support not in SUPPORT_SIDES:
            raise WholeBodyIkError(f'support must be left or right, got {targets.support!r}')
        com = np.asarray(targets.com_m, dtype=float)
        swing = np.asarray(targets.swing_sole, dtype=float)
        rpy = np.asarray(targets.torso_rpy_rad, dtype=float)
        if com.shape != (3,) or swing.shape != (4, 4) or rpy.shape != (3,):
            raise WholeBodyIkError('com_m (3,), swing_sole (4, 4), torso_rpy_rad (3,) expected')
        if not (np.isfinite(com).all() and np.isfinite(swing).all() and np.isfinite(rpy).all()):
            raise WholeBodyIkError('targets must be finite')
        if not is_rotation(tuple(swing[:3, :3].ravel().tolist())):
            raise WholeBodyIkError('swing_sole rotation is not orthonormal')
        index = self._index
        for name, value in targets.arm_angles.items():
            if name not in index:
                raise WholeBodyIkError(f'unknown joint {name!r} in arm_angles')
            if not math.isfinite(value):
                raise WholeBodyIkError(f'arm angle {name} must be finite')

    def achieved_com(self, frames: Array, com_t: Array, support: str) -> Array:
        """CoM [m] in the support-sole frame where the angles put it: ``frames`` from
        :meth:`Kinematics.forward_array`, ``com_t`` the CoM in the torso frame."""
        sole = frames[self._sole_idx[support]]
        return sole[:3, :3].T @ (com_t - sole[:3, 3])

    def solve(self, targets: BodyTargets, q_seed: ArrayLike,
              com_torso_guess: ArrayLike | None = None) -> WholeBodyResult:
        """Joint angles realising ``targets``; ``q_seed`` (26) gives arms/head and the first
        CoM guess (use the previous command).

        ``com_torso_guess``: optional first guess of c_T [m] in place of c_T(q_seed), e.g. the
        previous cycles' c_T extrapolated (:class:`~nao_walk.kinematics.walk_kinematics.
        WalkKinematics`); the closer it is, the fewer iterations the tolerance needs. The
        result stays a fixed point within ``tolerance_m`` either way."""
        self.check(targets)
        q = self.kin.check_q(np.array(q_seed, dtype=float)).copy()
        for name, value in targets.arm_angles.items():
            q[self._index[name]] = value
        support = targets.support
        rot = tf.rpy_matrix(targets.torso_rpy_rad)
        com_target = np.asarray(targets.com_m, dtype=float)
        target_xyz = com_target.tolist()
        swing = np.asarray(targets.swing_sole, dtype=float)
        residual = np.inf
        reachable = True
        used = 0
        if com_torso_guess is None:
            _, com_t = self.kin.com(q)
        else:
            com_t = np.asarray(com_torso_guess, dtype=float)
            if com_t.shape != (3,) or not np.isfinite(com_t).all():
                raise WholeBodyIkError('com_torso_guess must be 3 finite numbers')
        rot_t = rot.T
        left_idx, right_idx = self._leg_idx['left'], self._leg_idx['right']
        t_torso_sup = np.eye(4)
        t_torso_sup[:3, :3] = rot_t
        guess = com_t
        for used in range(1, self.iterations + 1):
            # torso in the support frame (R, p); its inverse (Rᵀ, −Rᵀp) places the support sole
            p_torso = com_target - rot @ guess
            t_torso_sup[:3, 3] = -rot_t @ p_torso
            t_torso_swing = t_torso_sup @ swing
            leg_ik = self.leg_ik if used == self.iterations else self._leg_ik_clamped
            sup, sw = _leg_target(t_torso_sup), _leg_target(t_torso_swing)
            if support == 'left':
                pair = leg_ik.solve_legs_checked(sup, sw, 'left')
            else:
                pair = leg_ik.solve_legs_checked(sw, sup, 'right')
            q[left_idx] = pair.left.angles
            q[right_idx] = pair.right.angles
            reachable = pair.reachable
            frames = self.kin.forward_array(q)
            _, com_t = self.kin.com(q, frames=frames)
            residual = math.dist((rot @ com_t + p_torso).tolist(), target_xyz)
            if residual < self.tolerance_m and reachable:
                break
            guess = com_t + CONTRACTION / (1.0 - CONTRACTION) * (com_t - guess)
        error = math.dist(self.achieved_com(frames, com_t, support).tolist(), target_xyz)
        return WholeBodyResult(q=q, com_error_m=error, iterations=used, reachable=reachable,
                               residual_m=residual, com_torso_m=com_t)
