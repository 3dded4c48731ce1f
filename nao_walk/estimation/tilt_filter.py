"""Torso tilt relative to the ground and CoM ground projection (thesis 8.2, eq. 8.9).

Tilt convention: roll/pitch [rad] of the torso (``base_link``) in the support-foot ground frame,
``R_ground_torso = Rz(yaw) Ry(pitch) Rx(roll)`` (URDF rpy).

Filter per axis, state ``[angle, gyro bias]`` [rad, rad/s]:

- predict with the gyro rate as process input (ZYX Euler kinematics, gyro ``w`` in the torso
  frame [rad/s]): ``roll' = wx + sin(roll) tan(pitch) wy + cos(roll) tan(pitch) wz``,
  ``pitch' = cos(roll) wy - sin(roll) wz``; ``angle += (rate - bias) dt``,
  ``F = [[1, -dt], [0, 1]]``, ``Q = diag(q_angle, q_bias) * dt``;
- update with the forward-kinematics tilt (support foot assumed flat; the caller computes it,
  e.g. ``transforms.rotation_to_rpy(R_sole_torso)``), noise ``r_fk``;
- optionally with the accelerometer tilt ``roll = atan2(ay, az)``,
  ``pitch = atan2(-ax, sqrt(ay^2 + az^2))`` (specific force [m/s^2]), used only while
  ``| |a| - g | < accel_gate`` (no large linear acceleration), noise ``r_acc``.

The FK tilt misses disturbances that tip the foot; the gyro sees them (thesis 8.2).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from nao_walk.description.params import config_defaults
from nao_walk.description.transforms import rpy_matrix


class TiltFilterError(ValueError):
    """Invalid configuration or wrongly shaped projection input."""


@dataclass(frozen=True)
@config_defaults('walk', 'tilt_filter')
class TiltFilterParams:
    """Noise settings (``config/walk.yaml`` section ``tilt_filter``)."""

    q_angle_rad2ps: float  # angle random walk [rad^2/s]
    q_bias_rad2ps3: float  # gyro bias random walk [rad^2/s^3]
    r_fk_rad2: float  # FK tilt noise (~1.1 deg std) [rad^2]
    r_acc_rad2: float  # accelerometer tilt noise [rad^2]
    accel_gate_mps2: float
    use_accelerometer: bool
    gravity_mps2: float

    def __post_init__(self) -> None:
        vals = (self.q_angle_rad2ps, self.q_bias_rad2ps3, self.r_fk_rad2, self.r_acc_rad2,
                self.accel_gate_mps2, self.gravity_mps2)
        if not all(math.isfinite(v) for v in vals) or min(vals) < 0 or self.r_fk_rad2 <= 0:
            raise TiltFilterError('tilt filter noise values must be finite, >= 0 (R > 0)')



class _AngleBiasKalman:
    """State ``[angle, bias]`` and its covariance ``P`` as plain floats: the 2x2 algebra of the
    module docstring written out (numpy arrays of this size cost more than the arithmetic)."""

    def __init__(self, params: TiltFilterParams) -> None:
        self.p = params
        self.angle = 0.0
        self.bias = 0.0
        self.p00, self.p01, self.p10, self.p11 = 0.1, 0.0, 0.0, 1e-3

    @property
    def s(self) -> NDArray[np.float64]:
        """State ``[angle, bias]`` [rad, rad/s] (a copy)."""
        return np.array([self.angle, self.bias])

    @property
    def P(self) -> NDArray[np.float64]:
        """Covariance of the state (a copy)."""
        return np.array([[self.p00, self.p01], [self.p10, self.p11]])

    def predict(self, rate: float, dt: float) -> None:
        """``angle += (rate - bias) dt``; ``P = F P F^T + Q dt`` with ``F = [[1, -dt], [0, 1]]``."""
        self.angle = self.angle + (rate - self.bias) * dt
        a0 = self.p00 - dt * self.p10            # first row of F P
        a1 = self.p01 - dt * self.p11
        self.p00 = a0 - a1 * dt + self.p.q_angle_rad2ps * dt
        self.p01 = a1
        self.p10 = self.p10 - self.p11 * dt
        self.p11 = self.p11 + self.p.q_bias_rad2ps3 * dt

    def update(self, angle: float, r: float) -> None:
        """Measurement of the angle with variance ``r``: gain ``K = P[:, 0] / (P00 + r)``."""
        s = self.p00 + r
        k0, k1 = self.p00 / s, self.p10 / s
        innovation = angle - self.angle
        self.angle = self.angle + k0 * innovation
        self.bias = self.bias + k1 * innovation
        p00, p01 = self.p00, self.p01
        self.p00, self.p01 = p00 - k0 * p00, p01 - k0 * p01
        self.p10, self.p11 = self.p10 - k1 * p00, self.p11 - k1 * p01


class TiltFilter:
    """Roll and pitch Kalman filters fusing gyro (process input) and FK tilt (measurement)."""

    def __init__(self, params: TiltFilterParams | None = None) -> None:
        self.params = params or TiltFilterParams()
        self.roll_f = _AngleBiasKalman(self.params)
        self.pitch_f = _AngleBiasKalman(self.params)
        self.initialised = False

    def reset(self, roll: float = 0.0, pitch: float = 0.0) -> None:
        self.__init__(self.params)
        self.roll_f.angle, self.pitch_f.angle = float(roll), float(pitch)
        self.initialised = True

    def step(self, gyro: ArrayLike, fk_roll_pitch: ArrayLike | None, dt: float,
             accel: ArrayLike | None = None) -> tuple[float, float]:
        """One cycle; returns filtered (roll, pitch) [rad]. Non-finite inputs are skipped."""
        g = _floats(gyro)
        fk = None if fk_roll_pitch is None else _floats(fk_roll_pitch)
        fk_ok = fk is not None and len(fk) == 2 and all(map(math.isfinite, fk))
        if not self.initialised:
            if fk_ok:
                self.reset(fk[0], fk[1])
            return self.angles
        if len(g) == 3 and all(map(math.isfinite, g)) and math.isfinite(dt) and dt > 0:
            r, p = self.roll_f.angle, self.pitch_f.angle
            cr, sr, tp = math.cos(r), math.sin(r), math.tan(max(min(p, 1.4), -1.4))
            self.roll_f.predict(g[0] + sr * tp * g[1] + cr * tp * g[2], dt)
            self.pitch_f.predict(cr * g[1] - sr * g[2], dt)
        if fk_ok:
            self.roll_f.update(fk[0], self.params.r_fk_rad2)
            self.pitch_f.update(fk[1], self.params.r_fk_rad2)
        if self.params.use_accelerometer and accel is not None:
            acc_tilt = accelerometer_tilt(accel, self.params.gravity_mps2,
                                          self.params.accel_gate_mps2)
            if acc_tilt is not None:
                self.roll_f.update(acc_tilt[0], self.params.r_acc_rad2)
                self.pitch_f.update(acc_tilt[1], self.params.r_acc_rad2)
        return self.angles

    @property
    def angles(self) -> tuple[float, float]:
        return self.roll_f.angle, self.pitch_f.angle

    @property
    def gyro_bias(self) -> tuple[float, float]:
        return self.roll_f.bias, self.pitch_f.bias


def _floats(values: ArrayLike) -> list[float]:
    """``values`` flattened to Python floats (a sequence or an array of any shape)."""
    return np.asarray(values, dtype=float).ravel().tolist()


def accelerometer_tilt(accel: ArrayLike, gravity: float = 9.81,
                       gate: float = 1.0) -> tuple[float, float] | None:
    """(roll, pitch) [rad] from the specific force, or None if ``| |a| - g | > gate``."""
    a = np.asarray(accel, float).ravel()
    if a.size != 3 or not np.all(np.isfinite(a)) or abs(np.linalg.norm(a) - gravity) > gate:
        return None
    return math.atan2(a[1], a[2]), math.atan2(-a[0], math.hypot(a[1], a[2]))


def ground_rotation(roll: float, pitch: float, yaw: float = 0.0) -> NDArray[np.float64]:
    """``R_ground_torso = Rz(yaw) Ry(pitch) Rx(roll)`` (3x3)."""
    return rpy_matrix((roll, pitch, yaw))


def project_com(com_in_torso: ArrayLike, R_ground_torso: ArrayLike,
                support_sole_in_torso: ArrayLike) -> NDArray[np.float64]:
    """CoM in the support-foot ground frame (eq. 8.9 for both axes) [m].

    ``p = R_ground_torso (c - s)`` with ``c`` the CoM and ``s`` the support sole origin, both
    in torso coordinates. ``p[0], p[1]`` are the ground projection, ``p[2]`` the CoM height
    above the sole. For a rotation about x only this is eq. 8.9:
    ``y = cos(a) CoM_y' - sin(a) CoM_z'`` with ``(CoM_y', CoM_z')`` = ``c - s``.
    Raises :class:`TiltFilterError` for wrong shapes; non-finite input gives NaN.
    """
    c = np.asarray(com_in_torso, float).ravel()
    s = np.asarray(support_sole_in_torso, float).ravel()
    rot = np.asarray(R_ground_torso, float)
    if c.size != 3 or s.size != 3 or rot.shape != (3, 3):
        raise TiltFilterError('project_com needs (3,), (3, 3), (3,) inputs')
    return rot @ (c - s)
