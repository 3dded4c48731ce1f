"""Walking targets → joint angles with the CoM iteration of thesis 8.2 ("Besonderheiten").

Targets are given in the **support-sole frame** (``l_sole``/``r_sole`` of the support foot, which
stands flat on the floor): the whole-body CoM target ``c*`` [m], the swing sole pose
``T_sup_swing`` (4×4) and the torso orientation ``R_sup_torso`` (roll, pitch, yaw [rad]).

The CoM in the torso frame, ``c_T(q)``, depends on the leg angles that are being solved for, so
the torso position follows from a fixed-point iteration (the thesis reports < 1 mm after three
iterations)::

    p_torso ← c* − R_sup_torso · c_T(q)          (torso origin in the support-sole frame)
    T_torso_sup = (R_sup_torso, p_torso)⁻¹,  T_torso_swing = T_torso_sup · T_sup_swing
    q ← leg IK(T_torso_sup, T_torso_swing; support leg first, shared HipYawPitch)
    e ← |R_sup_torso · c_T(q) + p_torso − c*|

The iteration starts from the previous *commanded* angles, not the measured ones: the computed
CoM is then independent of sensor noise, which the thesis found essential for stability.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nao_walk.description import transforms as tf
from nao_walk.kinematics.body import Kinematics
from nao_walk.kinematics.leg_ik import LEG_JOINTS, LegIk
from nao_walk.description.robot_model import JOINT_NAMES
from nao_walk.description.names import SOLE_FRAME

Array = NDArray[np.float64]
SUPPORT_SIDES = ('left', 'right')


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
    """Joint angles (26, JOINT_NAMES order) and how well the CoM target was met."""

    q: Array
    com_error_m: float
    iterations: int
    reachable: bool


class WholeBodyIk:
    """CoM-iterated two-leg IK (the kinematics node's core).

    Args:
        kinematics: FK/CoM of the URDF (default: the package URDF).
        iterations: maximum fixed-point iterations per call (thesis: 3).
        tolerance_m: stop early when the CoM error is below this [m].
    """

    def __init__(self, kinematics: Kinematics | None = None, iterations: int = 3,
                 tolerance_m: float = 1e-4) -> None:
        self.kin = kinematics if kinematics is not None else Kinematics()
        # 'local': a bounded-time nearest solution for unreachable targets (the default
        # global multi-start search can take 10-30 ms, more than a DCM cycle)
        self.leg_ik = LegIk(self.kin.model, unreachable='local')
        self.iterations = max(1, int(iterations))
        self.tolerance_m = float(tolerance_m)
        self._index = {n: i for i, n in enumerate(JOINT_NAMES)}
        self._leg_idx = {s: [self._index[n] for n in LEG_JOINTS[s]] for s in SUPPORT_SIDES}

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
        for name, value in targets.arm_angles.items():
            if name not in self._index:
                raise WholeBodyIkError(f'unknown joint {name!r} in arm_angles')
            if not np.isfinite(value):
                raise WholeBodyIkError(f'arm angle {name} must be finite')

    def com_in_support(self, q: ArrayLike, support: str, torso_rpy_rad: ArrayLike) -> Array:
        """CoM [m] in the support-sole frame for angles ``q``, measured the way the solver sees
        it: FK gives the sole in the torso frame; the torso orientation is imposed."""
        q = np.asarray(q, dtype=float)
        frames = self.kin.forward_array(q)
        _, com_t = self.kin.com(q, frames=frames)
        sole = frames[self.kin.index[SOLE_FRAME[support]]]
        return tf.apply(tf.inverse(sole), com_t)

    def solve(self, targets: BodyTargets, q_seed: ArrayLike) -> WholeBodyResult:
        """Joint angles realising ``targets``; ``q_seed`` (26) gives arms/head and the first
        CoM guess (use the previous command)."""
        self.check(targets)
        q = self.kin.check_q(np.array(q_seed, dtype=float)).copy()
        for name, value in targets.arm_angles.items():
            q[self._index[name]] = value
        support = targets.support
        rot = tf.rpy_matrix(targets.torso_rpy_rad)
        com_target = np.asarray(targets.com_m, dtype=float)
        swing = np.asarray(targets.swing_sole, dtype=float)
        error = np.inf
        reachable = True
        used = 0
        _, com_t = self.kin.com(q)
        for used in range(1, self.iterations + 1):
            t_sup_torso = tf.from_rotation_translation(rot, com_target - rot @ com_t)
            t_torso_sup = tf.inverse(t_sup_torso)
            t_torso_swing = t_torso_sup @ swing
            if support == 'left':
                pair = self.leg_ik.solve_legs(t_torso_sup, t_torso_swing, support='left')
            else:
                pair = self.leg_ik.solve_legs(t_torso_swing, t_torso_sup, support='right')
            q[self._leg_idx['left']] = pair.left.angles
            q[self._leg_idx['right']] = pair.right.angles
            reachable = pair.reachable
            _, com_t = self.kin.com(q)
            error = float(np.linalg.norm(rot @ com_t + t_sup_torso[:3, 3] - com_target))
            if error < self.tolerance_m:
                break
        return WholeBodyResult(q=q, com_error_m=error, iterations=used, reachable=reachable)
