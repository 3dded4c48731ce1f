"""Footstep odometry chained through the sole that carries the load.

:class:`~nao_walk.estimation.odometry.FootstepOdometry` composes the sole poses in ``odom``; this
module decides *when* the chain passes from one sole to the other. The gait's support switch is
the wrong moment: with 40 ms dead time and servo lag the new support sole is still about 1 cm up
and still turning when the gait switches, so the forward kinematics (FK) of that cycle measures a
step the foot has not finished. The chain therefore stays on the *anchor* sole until the FSRs say
the other sole carries the weight::

    share_other = F_other / (F_left + F_right)  >  handover_share,
    F_left + F_right  >=  handover_min_force_n,

with both soles on the floor at that moment (the FK between them is then the footstep on the
ground). The step composed is the other sole's FK pose in the anchor's frame in that cycle.
A threshold above 1/2 gives hysteresis (the share must cross the band ``[1 - s, s]``), so the
near-equal loads of standing do not toggle the chain. Without usable FSRs (all cells silent, a
bridge without them) the chain follows the gait once its switch is ``handover_max_lag_s`` old
and the FSRs are still silent.

The robot pose is the CoM ground projection (given in the gait's support frame by the estimator)
and the torso yaw, both re-expressed in the anchor's frame.

Slip about the vertical: a sole that turns on the floor while lightly loaded (measured in
simulation: ~10 mrad per step at 0.4 rad/s in place, mostly in the first 50 ms of its support)
turns the odometry with it. With a yaw-rate gyro (V5/V6, ``yaw_gyro``) the anchor sole's turn in
each cycle in which it carries less than ``slip_firm_force_n`` is::

    d_psi_sole = (w_z - b) dt - d_psi_torso_in_sole        [rad]

(``w_z``: torso yaw rate about the vertical, ``d_psi_torso_in_sole``: change of the torso yaw in
the sole frame from FK) and is added to the sole's pose in ``odom``; a firmly loaded sole is taken
as fixed, so the gyro's scale error only enters in those cycles. The bias ``b`` is learnt with a
first-order filter (``gyro_bias_time_s``) whenever both soles carry at least ``slip_firm_force_n``
together and each a quarter of it (standing, double support: the FK yaw rate is the true one).
A V3.3 has no yaw gyro; its odometry cannot see the slip.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from nao_walk.description.params import config_defaults
from nao_walk.estimation.odometry import FootstepOdometry, OdometryError, compose
from nao_walk.estimation.support_foot import foot_forces
from nao_walk.lipm.phase import Side, Step


@dataclass(frozen=True)
@config_defaults('walk', 'odometry')
class OdometryParams:
    handover_share: float        # FSR load share of the other sole that hands the chain over
    handover_min_force_n: float  # total FSR force needed for a load-based handover [N]
    handover_max_lag_s: float    # follow the gait's switch after this long without one [s]
    yaw_gyro: bool               # the gyro measures the yaw rate: track the anchor sole's slip
    slip_firm_force_n: float     # anchor FSR force below which its slip is tracked [N]
    gyro_bias_time_s: float      # time constant of the yaw-rate bias filter [s]

    def __post_init__(self) -> None:
        if not (math.isfinite(self.handover_share) and 0.5 <= self.handover_share < 1.0):
            raise OdometryError('handover_share must be in [0.5, 1)')
        if not (math.isfinite(self.handover_min_force_n) and self.handover_min_force_n >= 0):
            raise OdometryError('handover_min_force_n must be finite and >= 0')
        if not (math.isfinite(self.handover_max_lag_s) and self.handover_max_lag_s >= 0):
            raise OdometryError('handover_max_lag_s must be finite and >= 0')
        if not (math.isfinite(self.slip_firm_force_n) and self.slip_firm_force_n >= 0):
            raise OdometryError('slip_firm_force_n must be finite and >= 0')
        if not (math.isfinite(self.gyro_bias_time_s) and self.gyro_bias_time_s > 0):
            raise OdometryError('gyro_bias_time_s must be finite and > 0')


def invert(step: Step) -> Step:
    """Pose of the old frame in the new one: the inverse planar transform of ``step``."""
    c, s = math.cos(step.theta), math.sin(step.theta)
    return Step(-c * step.x - s * step.y, s * step.x - c * step.y, -step.theta)


class LoadOdometry:
    """Footstep odometry whose chain passes to a sole when it takes the load (module docstring).

    Args:
        foot_separation_m: nominal sole distance [m]; ``odom`` starts midway between the soles.
        params: handover thresholds (default: ``config/walk.yaml`` section ``odometry``).
        support: the sole the chain starts on.
    """

    def __init__(self, foot_separation_m: float, params: OdometryParams | None = None,
                 support: Side = Side.LEFT) -> None:
        self.params = params if params is not None else OdometryParams()
        self.chain = FootstepOdometry(foot_separation_m, support)
        self._gait_switch_t: float | None = None
        self.gyro_bias = 0.0                       # yaw-rate bias estimate [rad/s]
        self.slip_rad = 0.0                        # slip added to the chain so far [rad]
        self._last: tuple[float, Side, float] | None = None   # t, anchor, torso yaw in it

    @property
    def anchor(self) -> Side:
        """The sole the chain currently goes through."""
        return self.chain.support

    @property
    def handovers(self) -> int:
        return self.chain.steps

    def update(self, t: float, support: Side, other_sole: Step, fsr: ArrayLike,
               com_xy: tuple[float, float], torso_rpy: tuple[float, float, float],
               gyro: ArrayLike | None = None) -> tuple[float, float, float]:
        """One cycle at time ``t`` [s]; returns the robot pose ``(x, y, yaw)`` in ``odom``.

        ``support``: the gait's support sole, the frame of ``other_sole`` (FK pose of the other
        sole [m, m, rad]), ``com_xy`` (CoM ground projection [m]) and ``torso_rpy`` (torso
        roll, pitch to the ground, yaw to the sole [rad]); ``fsr``: the 8 cell forces [N];
        ``gyro``: the torso gyro (x, y, z) [rad/s] (used with ``yaw_gyro`` only; None or
        non-finite: no slip tracking)."""
        p = self.params
        torso_yaw = torso_rpy[2]
        left, right = foot_forces(fsr)
        if p.yaw_gyro:
            rate = math.nan if gyro is None else world_yaw_rate(gyro, torso_rpy[0], torso_rpy[1])
            self._track_slip(t, support, other_sole, left, right, torso_yaw, rate)
        anchor = self.anchor
        if anchor == support:
            self._gait_switch_t = None
            other_in_anchor = other_sole
        else:
            if self._gait_switch_t is None:
                self._gait_switch_t = t
            other_in_anchor = invert(other_sole)
        total = left + right
        other_share = (left if anchor == Side.RIGHT else right) / total if total > 0 else 0.0
        loaded = total >= p.handover_min_force_n and other_share > p.handover_share
        # without usable FSRs follow the gait (late); with them the load decides alone, also
        # when it disagrees with the gait (a standing robot leaning on its other foot)
        overdue = (total < p.handover_min_force_n and self._gait_switch_t is not None
                   and t - self._gait_switch_t >= p.handover_max_lag_s - 1e-9)
        step = other_in_anchor
        if (loaded or overdue) and all(map(math.isfinite, (step.x, step.y, step.theta))):
            self.chain.on_switch(step)
            self._gait_switch_t = None
        com = Step(com_xy[0], com_xy[1], torso_yaw)
        if self.anchor != support:
            com = _compose_step(invert(other_sole), com)
        return self.chain.robot_pose(com.x, com.y, com.theta)

    def _track_slip(self, t: float, support: Side, other_sole: Step, left: float, right: float,
                    torso_yaw: float, yaw_rate: float) -> None:
        """Add the anchor sole's turn on the floor in the last cycle (module docstring)."""
        p = self.params
        anchor = self.anchor
        rel = torso_yaw if anchor == support else torso_yaw - other_sole.theta
        last, self._last = self._last, (t, anchor, rel)
        if (last is None or last[1] != anchor
                or not (math.isfinite(yaw_rate) and math.isfinite(rel))):
            return
        dt = t - last[0]
        if not (0.0 < dt < 0.1):
            return
        d_rel = math.remainder(rel - last[2], math.tau)
        firm = p.slip_firm_force_n
        if left + right >= firm and min(left, right) >= 0.25 * firm:
            alpha = min(1.0, dt / p.gyro_bias_time_s)
            self.gyro_bias += alpha * (yaw_rate - d_rel / dt - self.gyro_bias)
            return
        if (left if anchor == Side.LEFT else right) >= firm:
            return
        slip = (yaw_rate - self.gyro_bias) * dt - d_rel
        x, y, yaw = self.chain.support_pose
        self.chain.support_pose = (x, y, math.remainder(yaw + slip, math.tau))
        self.slip_rad += slip


def world_yaw_rate(gyro: ArrayLike, roll: float, pitch: float) -> float:
    """Yaw rate about the vertical [rad/s] of a torso at ``roll``/``pitch`` [rad] from its gyro
    (x, y, z) [rad/s]: the third row of ``Ry(pitch) Rx(roll)`` applied to the body rate; NaN
    for a malformed or non-finite reading."""
    g = np.asarray(gyro, dtype=float).ravel()
    if g.size != 3 or not np.all(np.isfinite(g)):
        return math.nan
    cp = math.cos(pitch)
    return -math.sin(pitch) * g[0] + cp * math.sin(roll) * g[1] + cp * math.cos(roll) * g[2]


def _compose_step(a: Step, b: Step) -> Step:
    x, y, theta = compose((a.x, a.y, a.theta), b)
    return Step(x, y, theta)


__all__ = ['LoadOdometry', 'OdometryParams', 'invert', 'world_yaw_rate']
