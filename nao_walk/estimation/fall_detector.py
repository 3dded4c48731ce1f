"""Fall detection from the accelerometer (gravity direction in the torso frame).

Forward kinematics cannot see a fall: the torso tilt *relative to the support foot* stays small
when robot and foot lie on the ground together. The accelerometer can: at rest it measures the
specific force ``−g`` expressed in the torso frame, so the torso tilt from vertical is

    tilt = acos(a_z / |a|)      [rad]

Walking accelerations make single samples noisy, so the tilt is low-pass filtered (first order,
time constant ``tau_s``) and a fall is declared when it stays above ``tilt_limit_rad`` for
``hold_s`` (latched until :meth:`reset`). Non-finite or zero samples are ignored.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from nao_walk.description.params import config_defaults


@dataclass(frozen=True)
@config_defaults('walk', 'fall')
class FallParams:
    # Measured in MuJoCo (closed loop, 0.2 m/s, 2 noise seeds): foot impacts swing the filtered
    # tilt up to 1.02 rad with tau 0.05 s while upright, 0.60 rad with tau 0.3 s; after a real
    # fall the 0.3 s filter passes 1.0 rad 0.09 s after the simulator's own fall flag.
    tilt_limit_rad: float  # ~52 deg; the sim's ground-truth flag uses 60 deg
    tau_s: float
    hold_s: float


class FallDetector:
    def __init__(self, params: FallParams | None = None) -> None:
        self.params = params or FallParams()
        self.reset()

    def reset(self) -> None:
        self.tilt_rad: float | None = None
        self.above_s = 0.0
        self.fallen = False

    def update(self, accel_xyz, dt: float) -> bool:
        """Feed one accelerometer sample [m/s²] taken ``dt`` [s] after the previous one."""
        ax, ay, az = (float(v) for v in accel_xyz)
        norm = math.sqrt(ax * ax + ay * ay + az * az)
        if not (math.isfinite(norm) and norm > 1e-6 and math.isfinite(dt) and dt >= 0):
            return self.fallen
        tilt = math.acos(max(-1.0, min(1.0, az / norm)))
        if self.tilt_rad is None:
            self.tilt_rad = tilt
        else:
            alpha = dt / (self.params.tau_s + dt) if self.params.tau_s > 0 else 1.0
            self.tilt_rad += alpha * (tilt - self.tilt_rad)
        self.above_s = self.above_s + dt if self.tilt_rad > self.params.tilt_limit_rad else 0.0
        if self.above_s >= self.params.hold_s:
            self.fallen = True
        return self.fallen
