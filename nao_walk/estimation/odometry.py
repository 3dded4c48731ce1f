"""Footstep odometry: planar pose in ``odom`` (REP-105) from the executed footsteps.

The support sole pose ``(x, y, yaw)`` in ``odom`` [m, m, rad] is composed with every completed
step (pose of the new support sole in the old one's frame, :class:`nao_walk.lipm.phase.Step`)::

    x' = x + cos(yaw) s_x - sin(yaw) s_y,   y' = y + sin(yaw) s_x + cos(yaw) s_y,
    yaw' = yaw + s_theta

At start ``odom`` is the midpoint between the feet (left sole at ``(0, +D/2)``, right at
``(0, -D/2)``). The robot pose (``base_footprint``-like) is the CoM ground projection given in
the support-foot frame, composed onto the support pose, with the support sole's yaw plus an
optional torso yaw relative to that sole.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from nao_walk.lipm.phase import Side, Step


class OdometryError(ValueError):
    """Invalid odometry setup."""


def compose(pose: tuple[float, float, float], step: Step) -> tuple[float, float, float]:
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    new_yaw = math.atan2(math.sin(yaw + step.theta), math.cos(yaw + step.theta))
    return x + c * step.x - s * step.y, y + s * step.x + c * step.y, new_yaw



def planar_step(T_torso_old_sole: ArrayLike, T_torso_new_sole: ArrayLike) -> Step:
    """Measured footstep: planar pose of the new sole in the old sole's ground frame.

    From forward kinematics at the support switch (both soles in torso coordinates, rigid 4x4):
    ``T = inv(T_torso_old) T_torso_new``; step = ``(T[0,3], T[1,3], atan2(T[1,0], T[0,0]))``
    (the old sole is taken as flat; height and tilt are dropped). Feed it to
    :meth:`FootstepOdometry.on_switch` and ``ComFilter.reframe`` instead of the planned step,
    which is not reached exactly (thesis 8.4). Non-finite or malformed input gives a NaN step.
    """
    a = np.asarray(T_torso_old_sole, float)
    b = np.asarray(T_torso_new_sole, float)
    if a.shape != (4, 4) or b.shape != (4, 4):
        return Step(float('nan'), float('nan'), float('nan'))
    rows_a, rows_b = a.tolist(), b.tolist()
    if not all(math.isfinite(v) for row in rows_a + rows_b for v in row):
        return Step(float('nan'), float('nan'), float('nan'))
    # rigid transforms: inv(T_old) T_new = [R_oᵀ R_n, R_oᵀ (p_n - p_o)]; only the planar entries
    (r00, r01, _, px), (r10, r11, _, py), (r20, r21, _, pz), _ = rows_a
    (n00, _, _, qx), (n10, _, _, qy), (n20, _, _, qz), _ = rows_b
    dx, dy, dz = qx - px, qy - py, qz - pz
    vals = (r00 * dx + r10 * dy + r20 * dz, r01 * dx + r11 * dy + r21 * dz,
            r00 * n00 + r10 * n10 + r20 * n20, r01 * n00 + r11 * n10 + r21 * n20)
    return Step(vals[0], vals[1], math.atan2(vals[3], vals[2]))


class FootstepOdometry:
    def __init__(self, foot_separation_m: float = 0.10, support: Side = Side.LEFT) -> None:
        if not (math.isfinite(foot_separation_m) and foot_separation_m > 0):
            raise OdometryError('foot_separation_m must be finite and > 0')
        self.foot_separation_m = foot_separation_m
        self.reset(support)

    def reset(self, support: Side = Side.LEFT,
              pose: tuple[float, float, float] | None = None) -> None:
        self.support = support
        self.support_pose = pose if pose is not None else (0.0, float(support) * self.foot_separation_m / 2, 0.0)
        self.steps = 0

    def on_switch(self, step: Step) -> tuple[float, float, float]:
        """Apply a completed step; non-finite steps are ignored. Returns the new support pose."""
        if all(math.isfinite(v) for v in (step.x, step.y, step.theta)):
            self.support_pose = compose(self.support_pose, step)
            self.support = self.support.other
            self.steps += 1
        return self.support_pose

    def robot_pose(self, com_x: float = 0.0, com_y: float | None = None,
                   torso_yaw: float = 0.0) -> tuple[float, float, float]:
        """Pose of the CoM ground projection in ``odom``; default CoM y: the midline."""
        if com_y is None:
            com_y = -float(self.support) * self.foot_separation_m / 2
        vals = (com_x, com_y, torso_yaw)
        if not all(math.isfinite(v) for v in vals):
            com_x, com_y, torso_yaw = 0.0, -float(self.support) * self.foot_separation_m / 2, 0.0
        return compose(self.support_pose, Step(com_x, com_y, torso_yaw))
