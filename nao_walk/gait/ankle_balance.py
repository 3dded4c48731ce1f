"""Support-leg gyro feedback: torso tilt rate -> support ankle (and hip) offsets.

The pendulum model steers the CoM through the support foot's ZMP; when the foot starts to roll
on its heel, toe or edge the model no longer holds (the flat-foot tilt the estimator assumes is
off). A damping torque at the support ankle against the torso's tilt rate keeps the sole flat.
The V3.3 gyrometer measures roll and pitch rates only (x, y of the torso [rad/s]); z is unused.

Per cycle with the bias-corrected rates ``w = (w_x, w_y)`` [rad/s]::

    w_f  += a (w - w_f),        a = min(dt / filter_time_s, 1)          (first-order low-pass)
    w_p   = w_f + lead_s * dw_f/dt                                      (dead-time prediction)
    ankle_roll  = -clip(roll_gain  * w_p,x),  ankle_pitch = -clip(pitch_gain * w_p,y)
    hip_pitch   = -clip(hip_gain   * w_p,y)                              [rad, added to q]

Sign (measured in MuJoCo, see test_ankle_balance): a torso pitching forward (``w_y > 0``) is
countered by a *negative* AnklePitch offset on the support foot, a torso rolling with
``w_x > 0`` by a negative AnkleRoll offset. ``lead_s`` predicts the rate across the command dead
time (the offset acts ``dead_time_s`` after the gyro sample); 0 = no prediction.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from nao_walk.description.params import config_defaults


class AnkleBalanceError(ValueError):
    """Invalid gains or filter settings."""


@dataclass(frozen=True)
@config_defaults('walk', 'balance')
class AnkleBalanceParams:
    """``config/walk.yaml`` section ``balance`` [rad per rad/s, s, rad]."""

    ankle_pitch_gain_s: float
    ankle_roll_gain_s: float
    hip_pitch_gain_s: float
    filter_time_s: float
    lead_s: float
    max_offset_rad: float

    def __post_init__(self) -> None:
        for name in self.__dataclass_fields__:
            val = getattr(self, name)
            if not (math.isfinite(val) and val >= 0):
                raise AnkleBalanceError(f'{name} must be finite and >= 0')


@dataclass(frozen=True)
class AnkleOffsets:
    """Joint offsets for the support leg [rad] (added to the IK solution)."""

    ankle_pitch: float = 0.0
    ankle_roll: float = 0.0
    hip_pitch: float = 0.0


class AnkleBalance:
    """Low-passed, lead-predicted gyro rates -> support-leg offsets (module docstring)."""

    def __init__(self, params: AnkleBalanceParams | None = None) -> None:
        self.params = params or AnkleBalanceParams()
        self.rate = [0.0, 0.0]

    def reset(self) -> None:
        self.rate = [0.0, 0.0]

    @property
    def enabled(self) -> bool:
        p = self.params
        return max(p.ankle_pitch_gain_s, p.ankle_roll_gain_s, p.hip_pitch_gain_s) > 0

    def update(self, rate_x: float, rate_y: float, dt: float) -> AnkleOffsets:
        """One cycle with bias-corrected torso rates [rad/s]; non-finite rates keep the
        filtered value, ``dt <= 0`` skips the filter step."""
        p = self.params
        a = min(dt / max(p.filter_time_s, 1e-6), 1.0) if math.isfinite(dt) and dt > 0 else 0.0
        pred = []
        for i, w in enumerate((rate_x, rate_y)):
            w = float(w) if math.isfinite(w) else self.rate[i]
            new = self.rate[i] + a * (w - self.rate[i])
            slope = (new - self.rate[i]) / dt if a > 0 else 0.0
            self.rate[i] = new
            pred.append(new + p.lead_s * slope)
        m = p.max_offset_rad

        def off(gain: float, w: float) -> float:
            return -min(max(gain * w, -m), m)

        return AnkleOffsets(ankle_pitch=off(p.ankle_pitch_gain_s, pred[1]),
                            ankle_roll=off(p.ankle_roll_gain_s, pred[0]),
                            hip_pitch=off(p.hip_pitch_gain_s, pred[1]))
