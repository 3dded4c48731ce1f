"""Forward speed by torso tilt (thesis 8.2 'Laufgeschwindigkeit').

Once per pendulum phase the mean CoM velocity ``v_mean`` [m/s] over the phase is compared
with the command ``v_cmd``; a PI law sets the additional torso pitch (added to both HipPitch
joints, positive = lean forward) [rad]::

    e = v_cmd - v_mean,   I += ki * e * T_phase,   pitch = clip(kp * e + I, -max, +max)

Anti-windup: the integral is clipped to ``[-max, +max]`` and, while the output saturates, only
grows as far as needed to reach the limit (``I <= max - P``), so it unwinds within a phase.

Walking in place (``|v_cmd| < min_command_mps``) the PI does not run: the integral (and the
output) halve every phase. Why: in MuJoCo the filtered CoM velocity reads about 0.07 m/s below
the true speed in place, so the PI held its full forward lean and the robot drifted forward at
+0.05 m/s; without it the drift is -0.02 m/s (3 seeds, 30 s).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from nao_walk.description.params import config_defaults


class SpeedControllerError(ValueError):
    """Invalid gains or limits."""


@dataclass(frozen=True)
@config_defaults('walk', 'speed')
class SpeedParams:
    kp_rad_per_mps: float
    ki_rad_per_m: float
    max_pitch_rad: float
    min_command_mps: float  # below this |command| the PI decays instead of running

    def __post_init__(self) -> None:
        vals = (self.kp_rad_per_mps, self.ki_rad_per_m, self.max_pitch_rad, self.min_command_mps)
        if not all(math.isfinite(v) and v >= 0 for v in vals):
            raise SpeedControllerError('speed controller gains/limits must be finite and >= 0')


class SpeedController:
    def __init__(self, params: SpeedParams | None = None) -> None:
        self.params = params or SpeedParams()
        self.integral = 0.0
        self.output = 0.0

    def reset(self) -> None:
        self.integral = 0.0
        self.output = 0.0

    def update_phase(self, v_mean: float, v_cmd: float, phase_s: float) -> float:
        """PI step at the end of a phase; non-finite inputs keep the last output."""
        if not all(math.isfinite(v) for v in (v_mean, v_cmd, phase_s)) or phase_s <= 0:
            return self.output
        p = self.params
        if abs(v_cmd) < p.min_command_mps:
            self.integral *= 0.5
            self.output = self.integral
            return self.output
        err = v_cmd - v_mean
        prop = p.kp_rad_per_mps * err
        cand = self.integral + p.ki_rad_per_m * err * phase_s
        cand = min(max(cand, -p.max_pitch_rad), p.max_pitch_rad)
        if prop + cand > p.max_pitch_rad:
            cand = max(min(self.integral, cand), p.max_pitch_rad - prop)
        elif prop + cand < -p.max_pitch_rad:
            cand = min(max(self.integral, cand), -p.max_pitch_rad - prop)
        self.integral = min(max(cand, -p.max_pitch_rad), p.max_pitch_rad)
        self.output = min(max(prop + self.integral, -p.max_pitch_rad), p.max_pitch_rad)
        return self.output


class PhaseVelocityMean:
    """Mean of a velocity over a phase, time weighted [m/s]."""

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self._sum = 0.0
        self._time = 0.0

    def add(self, v: float, dt: float) -> None:
        if math.isfinite(v) and math.isfinite(dt) and dt > 0:
            self._sum += v * dt
            self._time += dt

    @property
    def duration(self) -> float:
        return self._time

    @property
    def mean(self) -> float:
        return self._sum / self._time if self._time > 0 else float('nan')
