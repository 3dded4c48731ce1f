"""The kinematics node's core: walking targets → 26 joint angles for one cycle.

Wraps :class:`~nao_walk.kinematics.whole_body_ik.WholeBodyIk` (CoM iteration, support leg first) and adds
what the walking engine asks for on top of the legs: arm swing on the ShoulderPitch joints of
the standing posture, and the speed controller's torso lean, applied *after* the IK through both
HipPitch joints (thesis 8.2 'Laufgeschwindigkeit': the real CoM then leans ahead of the model
CoM, the adaptive update sees the robot fall forward faster and lengthens the steps; inside the
IK the CoM iteration would cancel the lean). Positive lean = torso forward = HipPitch more
negative. The next cycle's iteration starts from the previous IK result, not from the leaned
angles nor the measurement, and its first CoM guess is the torso-frame CoM of the last three
cycles extrapolated quadratically (c_T,k ≈ 3 c_T,k−1 − 3 c_T,k−2 + c_T,k−3): the posture
moves smoothly at 100 Hz, so at 0.3 m/s one iteration meets the tolerance in ≈ 2/3 of the
cycles (mean 1.5 iterations, against 2.6 when starting from the previous c_T). Last,
:class:`~nao_walk.kinematics.hip_pitch_rate.HipPitchRateLimiter` keeps both HipPitch commands
within what the servo follows, AnklePitch keeping the sole's orientation
(``hip_pitch_rate_fraction``, 0 = off).

:class:`UnreachableEpisodes` turns the per-cycle reachability into one log line per episode (a
run of consecutive unreachable cycles): a warning when it starts, a summary when it ends.
"""
from __future__ import annotations

from collections import deque

import numpy as np
from numpy.typing import NDArray

from nao_walk.kinematics.body import Kinematics
from nao_walk.description.names import DCM_CYCLE_S, standing_posture
from nao_walk.description.robot_model import JOINT_NAMES
from nao_walk.kinematics.hip_pitch_rate import HipPitchRateLimiter
from nao_walk.kinematics.whole_body_ik import BodyTargets, WholeBodyIk, WholeBodyResult

Array = NDArray[np.float64]
_IDX = {n: i for i, n in enumerate(JOINT_NAMES)}
LEG_PREFIXES = ('Hip', 'Knee', 'Ankle')


def apply_torso_lean(q: Array, pitch_rad: float) -> Array:
    """``q`` with ``pitch_rad`` [rad] subtracted from both HipPitch joints (a copy)."""
    out = q.copy()
    out[_IDX['LHipPitch']] -= pitch_rad
    out[_IDX['RHipPitch']] -= pitch_rad
    return out


class WalkKinematics:
    """Per-cycle IK state: the previous solution seeds the CoM iteration."""

    def __init__(self, kinematics: Kinematics | None = None, iterations: int = 3,
                 tolerance_m: float = 1e-4, posture: Array | None = None,
                 hip_pitch_rate_fraction: float = 0.0) -> None:
        self.ik = WholeBodyIk(kinematics, iterations=iterations, tolerance_m=tolerance_m)
        self.rate_limit = HipPitchRateLimiter(self.ik.kin.model, hip_pitch_rate_fraction,
                                              DCM_CYCLE_S)
        self.posture = standing_posture() if posture is None else np.asarray(posture, float)
        self.arm_base = {n: float(self.posture[_IDX[n]]) for n in JOINT_NAMES
                         if not n[1:].startswith(LEG_PREFIXES)}
        self.q_ik = self.posture.copy()
        self.last: WholeBodyResult | None = None
        self._com_torso: deque[Array] = deque(maxlen=3)   # c_T of the last solutions, oldest first

    def solve(self, support: str, com, swing_sole: Array, torso_rpy=(0.0, 0.0, 0.0),
              lean_rad: float = 0.0, arm_swing=(0.0, 0.0)) -> Array:
        """Joint command (26) for one cycle; raises WholeBodyIkError on malformed targets."""
        arms = dict(self.arm_base)
        arms['LShoulderPitch'] += float(arm_swing[0])
        arms['RShoulderPitch'] += float(arm_swing[1])
        targets = BodyTargets(support=support, com_m=tuple(float(v) for v in com),
                              swing_sole=swing_sole, torso_rpy_rad=tuple(torso_rpy),
                              arm_angles=arms)
        guess = None
        c = self._com_torso
        if len(c) == 3:
            guess = 3.0 * c[2] - 3.0 * c[1] + c[0]
        elif len(c) == 2:
            guess = 2.0 * c[1] - c[0]
        self.last = self.ik.solve(targets, self.q_ik, com_torso_guess=guess)
        self.q_ik = self.last.q
        self._com_torso.append(self.last.com_torso_m)
        return self.rate_limit.limit(apply_torso_lean(self.last.q, lean_rad))


class UnreachableEpisodes:
    """Episodes of unreachable IK targets for logging (one line when an episode starts, one when
    it ends, nothing in between, so a 100 Hz node does not flood its log).

    update(reachable, com_error_m, t_s) -> the line to log, or None.
    """

    def __init__(self) -> None:
        self.count = 0                      # episodes started so far
        self.active = False
        self._start_s = 0.0
        self._cycles = 0
        self._worst_m = 0.0

    def update(self, reachable: bool, com_error_m: float, t_s: float) -> str | None:
        """Note one cycle at time ``t_s`` [s] with the achieved CoM error [m]."""
        if not reachable:
            self._cycles += 1
            self._worst_m = max(self._worst_m, float(com_error_m))
            if self.active:
                return None
            self.active, self.count, self._start_s = True, self.count + 1, float(t_s)
            return (f'IK target unreachable at t={t_s:.3f} s (episode {self.count}): '
                    f'achieved CoM error {com_error_m * 1e3:.1f} mm; nearest posture commanded')
        if not self.active:
            return None
        line = (f'IK target reachable again at t={t_s:.3f} s after {self._cycles} unreachable '
                f'cycles since t={self._start_s:.3f} s (worst CoM error '
                f'{self._worst_m * 1e3:.1f} mm)')
        self.active, self._cycles, self._worst_m = False, 0, 0.0
        return line
