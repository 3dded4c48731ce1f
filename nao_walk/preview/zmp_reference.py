"""ZMP reference trajectories from planned footsteps (thesis 5.3.1, Fig. 5.7).

During single support the ZMP stays at the support foot's ZMP point; at a support change it
moves to the next foot within a short double-support transition (linear, ``transition_s`` [s],
centred on the change). Per axis the reference is therefore

    p_ref(t) = p_0 + sum_i (p_{i+1} - p_i) * clip((t - b_i) / transition_s + 1/2, 0, 1)

with ``b_i`` the end time of segment i [s] (a step for ``transition_s = 0``). After the last
segment the last point is held. Points [m] are in one planar frame (x forward, y left).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


class ZmpReferenceError(ValueError):
    """Inconsistent ZMP plan."""


@dataclass(frozen=True)
class ZmpPlan:
    """ZMP points (M, 2) [m], each held for ``durations`` (M,) [s] (the last may be inf),
    double-support transitions of ``transition_s`` [s] between consecutive points."""

    points: Array
    durations: Array
    transition_s: float = 0.0

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, float)
        dur = np.asarray(self.durations, float)
        if pts.ndim != 2 or pts.shape[0] < 1 or dur.shape != (pts.shape[0],):
            raise ZmpReferenceError('need points (M, n_axes) and durations (M,)')
        if not np.all(np.isfinite(pts)) or np.any(np.isnan(dur)) or np.any(dur < 0) \
                or not np.all(np.isfinite(dur[:-1])):
            raise ZmpReferenceError('points finite; durations >= 0, only the last may be inf')
        if not (math.isfinite(self.transition_s) and self.transition_s >= 0):
            raise ZmpReferenceError('transition_s must be finite and >= 0')
        object.__setattr__(self, 'points', pts)
        object.__setattr__(self, 'durations', dur)

    @property
    def boundaries(self) -> Array:
        """End times b_i of the segments 0 .. M-2 [s] (the changes of support)."""
        return np.cumsum(self.durations[:-1])


def sample_reference(plan: ZmpPlan, times: ArrayLike) -> Array:
    """p_ref at ``times`` [s] (plan time; 0 = start of the first point), shape (n, n_axes)."""
    t = np.asarray(times, float).reshape(-1, 1)
    pts = plan.points
    ref = np.repeat(pts[:1], t.shape[0], axis=0)
    if pts.shape[0] == 1:
        return ref
    jumps = np.diff(pts, axis=0)                       # (M-1, n_axes)
    b = plan.boundaries.reshape(1, -1)                 # (1, M-1)
    if plan.transition_s > 0:
        w = np.clip((t - b) / plan.transition_s + 0.5, 0.0, 1.0)
    else:
        w = (t >= b).astype(float)
    return ref + w @ jumps


def footstep_plan(n_steps: int, step_length_m: float, step_width_m: float, phase_s: float,
                  first_side: int = 1, start_s: float = 0.5, transition_s: float = 0.02,
                  ) -> ZmpPlan:
    """Fig. 5.7: the ZMP waits ``start_s`` [s] between the feet, then visits ``n_steps + 1``
    support feet for ``phase_s`` [s] each -- foot j at ``(j * step_length_m,
    side_j * step_width_m / 2)`` with ``side_j = first_side * (-1)^j`` (+1 = left) -- and ends
    between the last two feet, held. Thesis values: step 0.06 m, 2.5 Hz (phase 0.4 s),
    width 0.1 m (ZMP alternating at +-50 mm)."""
    if n_steps < 0 or phase_s <= 0 or first_side not in (1, -1):
        raise ZmpReferenceError('need n_steps >= 0, phase_s > 0, first_side +-1')
    feet = [(j * step_length_m, first_side * (-1) ** j * step_width_m / 2.0)
            for j in range(n_steps + 1)]
    last = feet[-1]
    end = (last[0], 0.0) if n_steps == 0 else (0.5 * (last[0] + feet[-2][0]), 0.0)
    points = np.array([(0.0, 0.0)] + feet + [end])
    durations = np.array([start_s] + [phase_s] * len(feet) + [math.inf])
    return ZmpPlan(points, durations, transition_s)
