"""Swing-foot trajectory within one pendulum phase (thesis 8.2 'Besonderheiten').

Poses are of the swing sole relative to the support-foot ground frame (x forward, y left,
z up) [m, m, m, rad]. With phase progress ``s`` in [0, 1] (0 = lift-off, 1 = support switch):

- ``z(s) = h sin(pi s)`` up to the step height ``h`` and back to the floor at the switch, with
  ``h = step_height_m + min(step_height_per_travel_m_per_m * d, step_height_travel_max_m)``
  (at most 0.1 m) growing with the planar distance ``d`` [m] the sole travels (a high lift in
  place makes the robot drift backwards, a low one scuffs the floor at speed) up to a
  ceiling: at 0.4 m/s the sole travels ~0.22 m, and an apex of 0.039 m asks the swing knee for
  ~8 rad/s against a 6.4 rad/s motor, so the sole lags, lands heel first (0.2 rad toe up) and
  brakes the walk;
- x, y, yaw move from the start pose to the target with ``b(u) = (1 - cos(pi u)) / 2``,
  ``u = min(s / f, 1)``: zero velocity at start and end, the target is **reached at the
  fraction f of the phase and held** until the switch -- a linear x profile still moves at
  touchdown and kicks the robot when the foot lands early (thesis 8.2).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from nao_walk.description.params import config_defaults


TIMINGS = ('shift', 'compress')


class SwingFootError(ValueError):
    """Invalid swing-foot configuration."""


@dataclass(frozen=True)
@config_defaults('walk', 'swing')
class SwingParams:
    step_height_m: float
    step_height_per_travel_m_per_m: float  # extra lift per metre of sole travel [m/m]
    step_height_travel_max_m: float  # ceiling of the travel-dependent extra lift [m]
    reach_fraction: float  # fraction of the phase after which x, y, yaw are held
    overtime_descent_mps: float   # waiting for load past t_e: the sole goes on down
    overtime_depth_m: float       # ... at most this far below the floor
    contact_hold_progress: float  # FSR contact after this progress: x, y, yaw held
    lead_s: float                 # swing trajectory ends this much earlier (servo lag) [s]
    timing: str                   # dead time: 'shift' (progress d ahead) | 'compress' (see swing_progress)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.step_height_m) and 0 <= self.step_height_m <= 0.1):
            raise SwingFootError('step_height_m must be in [0, 0.1]')
        if not (math.isfinite(self.step_height_travel_max_m)
                and 0 <= self.step_height_travel_max_m <= 0.1):
            raise SwingFootError('step_height_travel_max_m must be in [0, 0.1]')
        gain = self.step_height_per_travel_m_per_m
        if not (math.isfinite(gain) and 0 <= gain <= 1):
            raise SwingFootError('step_height_per_travel_m_per_m must be in [0, 1]')
        if not (math.isfinite(self.reach_fraction) and 0 < self.reach_fraction <= 1):
            raise SwingFootError('reach_fraction must be in (0, 1]')
        if self.timing not in TIMINGS:
            raise SwingFootError(f'timing must be one of {TIMINGS}')


@dataclass(frozen=True)
class FootPose:
    """Sole pose in the support-foot ground frame [m, m, m, rad]."""

    x: float
    y: float
    z: float
    yaw: float


def blend(u: float) -> float:
    """Cosine blend 0 -> 1 with zero slope at both ends (u clipped to [0, 1])."""
    u = min(max(u, 0.0), 1.0)
    return 0.5 - 0.5 * math.cos(math.pi * u)


def swing_pose(start: FootPose, target: FootPose, progress: float,
               params: SwingParams, lift: bool = True) -> FootPose:
    """Swing-sole pose at ``progress`` (NaN -> 0); ``lift=False`` keeps z on the floor."""
    s = progress if math.isfinite(progress) else 0.0
    s = min(max(s, 0.0), 1.0)
    b = blend(s / params.reach_fraction)
    travel = math.hypot(target.x - start.x, target.y - start.y)
    extra = min(params.step_height_per_travel_m_per_m * travel, params.step_height_travel_max_m)
    height = min(params.step_height_m + extra, 0.1)
    z = height * math.sin(math.pi * s) if lift else 0.0
    dyaw = math.atan2(math.sin(target.yaw - start.yaw), math.cos(target.yaw - start.yaw))
    return FootPose(start.x + b * (target.x - start.x), start.y + b * (target.y - start.y),
                    z, start.yaw + b * dyaw)


def phase_progress(elapsed_s: float, remaining_s: float) -> float:
    """Progress ``elapsed / (elapsed + remaining)`` (wall time so far, model time left)."""
    total = elapsed_s + max(remaining_s, 0.0)
    if not (math.isfinite(total) and total > 0):
        return 1.0 if remaining_s <= 0 else 0.0
    return min(max(elapsed_s / total, 0.0), 1.0)


def swing_progress(elapsed_s: float, remaining_s: float, ahead_s: float, timing: str) -> float:
    """Progress of the swing command issued now, which acts ``ahead_s`` [s] later (dead time
    and lead). ``shift``: the trajectory at ``elapsed + ahead`` -- at the switch it starts at
    ``ahead / T``, a jump (the sole is commanded ~60 % of the step height up at once, the knee
    ~0.4 rad in one cycle, and the servos saturate); ``compress``: the trajectory runs from 0 at
    the switch to 1 at ``ahead`` before the model's switch (``elapsed / (T - ahead)``), so the
    command is continuous and still reaches the floor when the motors act at the switch."""
    if timing == 'compress':
        return phase_progress(elapsed_s, remaining_s - ahead_s)
    return phase_progress(elapsed_s + ahead_s, remaining_s - ahead_s)
