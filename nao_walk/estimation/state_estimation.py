"""State estimation core: forward kinematics of the measured joints feeding the CoM pipeline.

Per cycle, from the measured joint angles ``q`` [rad], the gyro [rad/s], the accelerometer
[m/s²], the 8 FSR forces [N] and the support side chosen by the gait:

1. forward kinematics (URDF) gives both soles in the torso frame and the whole-body CoM ``c_T``;
2. :class:`nao_walk.estimation.com_filter.ComEstimator` does the rest (thesis 8.2): support foot from the
   FSRs with hysteresis and the gait hint, torso tilt Kalman filter (FK tilt of the flat support
   foot + gyro), the projection eq. 8.9 into the **support-foot ground frame** (origin at the
   support sole, x along the foot, z up), the CoM Kalman filter eq. 8.10–8.15 with the pendulum
   origin as model prior, and, on a support switch, re-framing by the *measured* footstep.

This module adds only the kinematics and the planar pose of the other sole (for odometry).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nao_walk.estimation.com_filter import ComEstimator, ComFilterParams
from nao_walk.kinematics.body import Kinematics
from nao_walk.lipm.phase import ComState, Side, Step
from nao_walk.estimation.odometry import planar_step
from nao_walk.description.names import FSR_NAMES
from nao_walk.estimation.support_foot import SupportParams
from nao_walk.estimation.tilt_filter import TiltFilterParams
from nao_walk.description.names import DCM_CYCLE_S

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Estimate:
    """One cycle's estimate; positions in the support-foot ground frame of ``support``.

    com: filtered CoM projection and velocity [m, m/s]; com_measured: raw projection (x, y) [m];
    com_height_m: CoM height above the support sole [m]; torso_rpy: torso orientation relative
    to the ground (roll, pitch filtered, yaw from FK) [rad]; other_sole: planar pose (x, y, yaw)
    of the other sole in the support frame (FK) [m, rad]; contact: 'left' | 'right' | 'both' |
    'none' from the FSRs; switched: the support changed in this cycle (filter re-framed).
    """

    t: float
    support: Side
    com: ComState
    com_measured: tuple[float, float]
    com_height_m: float
    torso_rpy: tuple[float, float, float]
    other_sole: Step
    contact: str
    switched: bool


class StateEstimator:
    """Forward kinematics + :class:`~nao_walk.estimation.com_filter.ComEstimator` (module docstring)."""

    def __init__(self, kinematics: Kinematics | None = None,
                 tilt_params: TiltFilterParams | None = None,
                 com_params: ComFilterParams | None = None,
                 support_params: SupportParams | None = None) -> None:
        self.kin = kinematics if kinematics is not None else Kinematics()
        fsr_xy = [self.kin.frame(np.zeros(len(self.kin.lower)), n)[:2, 3] for n in FSR_NAMES]
        soles = [self.kin.frame(np.zeros(len(self.kin.lower)), s.sole_frame)[:2, 3]
                 for s in (Side.LEFT,) * 4 + (Side.RIGHT,) * 4]
        # FSR cell positions in their sole frame (zero pose: all frames share the torso axes)
        self.fsr_positions = np.array(fsr_xy) - np.array(soles)
        self.pipeline = ComEstimator(com_params, tilt_params, support_params,
                                     fsr_positions=self.fsr_positions)
        self._t_prev: float | None = None
        self._idx = {s: self.kin.index[s.sole_frame] for s in Side}

    def reset(self) -> None:
        p = self.pipeline
        self.pipeline = ComEstimator(p.filter.params, p.tilt.params, p.support.params,
                                     fsr_positions=self.fsr_positions)
        self._t_prev = None

    def update(self, t: float, q: ArrayLike, gyro: ArrayLike, accel: ArrayLike | None,
               fsr: ArrayLike, support: Side | None,
               origin_xy: tuple[float, float] | None = None) -> Estimate:
        """One cycle at time ``t`` [s]. ``support`` is the gait's support side (hint for the FSR
        hysteresis and the frame of the estimate), ``origin_xy`` the pendulum origin (None in
        double support)."""
        q = self.kin.check_q(np.asarray(q, dtype=float))
        dt = DCM_CYCLE_S if self._t_prev is None else t - self._t_prev
        self._t_prev = t
        frames = self.kin.forward_array(q)
        _, com_t = self.kin.com(q, frames=frames)
        t_l, t_r = frames[self._idx[Side.LEFT]], frames[self._idx[Side.RIGHT]]
        # the gait's support foot defines the frame: estimate, pendulum origin (the filter's
        # prior) and walking engine then always agree; measured with the FSR-selected frame the
        # frames disagree around each switch and the closed loop walks worse (tested)
        est = self.pipeline.update(dt, com_t, t_l, t_r, gyro, fsr, support, origin_xy, accel,
                                   frame='gait' if support is not None else 'fsr')
        sup, oth = (t_l, t_r) if est.support == Side.LEFT else (t_r, t_l)
        yaw = math.atan2(sup[0, 1], sup[0, 0])     # torso yaw in the sole frame (R_sole_torso)
        return Estimate(t=t, support=est.support, com=est.state, com_measured=est.measured_xy,
                        com_height_m=est.com_height_m, torso_rpy=(est.roll, est.pitch, yaw),
                        other_sole=planar_step(sup, oth), contact=est.contact,
                        switched=est.switched)




def filter_prior_origin(double_support: bool, com_target: tuple[float, float],
                        pendulum_origin: tuple[float, float]) -> tuple[float, float]:
    """ZMP the CoM filter's model prior assumes [m]: the pendulum origin in single support,
    the CoM target itself in double support (static balance, no pendulum acceleration)."""
    return tuple(com_target) if double_support else tuple(pendulum_origin)
