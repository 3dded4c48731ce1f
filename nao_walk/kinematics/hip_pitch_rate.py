"""HipPitch commands within what the servo can follow, the sole's orientation kept.

A NAO joint servo cannot follow a command faster than its motor allows: the URDF ``velocity``
is the no-load output speed ``w0`` (HipPitch 6.40 rad/s on a V3.3), and moving a whole leg
against its inertia and the motor's back EMF leaves less. The IK asks for more: walking 0.3 m/s
(0.2 m/s) it commands HipPitch faster than 4.8 rad/s in 40 % (31 %) of the cycles, up to 28 (24)
rad/s at the support switches and 9 (7) rad/s between them (seed 0, seconds 2.2-4.5). The hip
lags, the ankle (commanded for the planned hip angle) does not, so the sole pitches and catches
the floor before the switch (MuJoCo with the motor model of ``nao_sim_bridge.sim_model``).

Each HipPitch command therefore moves at most ``f w0 dt`` per cycle of ``dt`` [s]
(``f`` = ``hip_pitch_rate_fraction``). A leg's three pitch axes (HipPitch, KneePitch,
AnklePitch) are parallel, so the sole's pitch relative to the hip's roll frame is their sum
``q_hp + q_kp + q_ap``. What HipPitch loses to the limit is added to AnklePitch (clamped to its
range), so the sole keeps its commanded orientation and only its position lags: the foot lands
flat and a little late rather than toe or heel first.

Measured (``bench/walk_directions.py``, in process, 30 s, noise seeds 0-2, limits lifted):
``f`` = 0.75 walks 0.3 m/s on every seed at 0.299-0.302 m/s true; without the limit two seeds
fall within 5 s and the third walks 0.16 m/s. Limiting KneePitch and AnklePitch at ``w0``
instead made 0.3 m/s fall after 3 s, and adding them to the HipPitch limit changed little, so
only HipPitch is limited. Other joints pass unchanged.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from nao_walk.description.robot_model import JOINT_NAMES, RobotModel

Array = NDArray[np.float64]
_IDX = {n: i for i, n in enumerate(JOINT_NAMES)}
# (HipPitch, AnklePitch) indices of each leg
LEGS = tuple((_IDX[side + 'HipPitch'], _IDX[side + 'AnklePitch']) for side in 'LR')


class HipPitchRateError(ValueError):
    """Invalid rate-limit configuration."""


class HipPitchRateLimiter:
    """Per-cycle HipPitch rate limit with AnklePitch compensation (see the module docstring).

    ``fraction`` of the no-load speed (0 = off), ``cycle_s`` [s] between two commands.
    """

    def __init__(self, model: RobotModel, fraction: float, cycle_s: float) -> None:
        if not (math.isfinite(fraction) and 0.0 <= fraction <= 2.0):
            raise HipPitchRateError('hip_pitch_rate_fraction must be in [0, 2]')
        if not (math.isfinite(cycle_s) and cycle_s > 0.0):
            raise HipPitchRateError('cycle_s must be positive')
        self.fraction = float(fraction)
        velocity = np.asarray(model.velocity_limit, dtype=float)
        lower, upper = np.asarray(model.lower, float), np.asarray(model.upper, float)
        # per leg: HipPitch index, its largest step per cycle [rad], AnklePitch index and range
        self._legs = tuple((hip, self.fraction * float(velocity[hip]) * cycle_s,
                            ankle, float(lower[ankle]), float(upper[ankle]))
                           for hip, ankle in LEGS)
        self.previous: Array | None = None

    @property
    def enabled(self) -> bool:
        return self.fraction > 0.0

    def limit(self, q: Array) -> Array:
        """``q`` (26 joint angles [rad]) with both HipPitch commands rate-limited (a copy);
        remembered as the previous command of the next cycle."""
        out = np.array(q, dtype=float)
        prev = self.previous
        if self.enabled and prev is not None:
            for hip, step, ankle, lo, hi in self._legs:
                held = min(max(out[hip], prev[hip] - step), prev[hip] + step)
                out[ankle] = min(max(out[ankle] + out[hip] - held, lo), hi)
                out[hip] = held
        self.previous = out
        return out
