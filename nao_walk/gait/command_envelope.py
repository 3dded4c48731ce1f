"""The walkable velocity envelope: one combined limit over (vx, vy, wz), not three clamps.

Per-axis clamps let through commands whose components are each allowed but together are not
walkable (1e300 on x, y and yaw became the three maxima at once, and the robot fell). The
envelope is the ellipsoid with the per-axis limits as half-axes (the forward and the backward
limit differ):

    r = sqrt((vx / vx_max(sign vx))² + (vy / vy_max)² + (wz / wz_max)²)      [1]

A command with r <= 1 passes unchanged (so each axis alone still reaches its limit); a larger one
is first clamped per axis (an infinite-looking value must not dominate the direction) and then
scaled by 1/r, keeping its direction.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class EnvelopeLimits:
    """Half-axes of the envelope: forward, backward and side speed [m/s], yaw rate [rad/s]."""
    forward_mps: float
    backward_mps: float
    side_mps: float
    yaw_radps: float


def _ratio(value: float, limit: float) -> float:
    return 0.0 if value == 0.0 else (math.inf if limit <= 0.0 else value / limit)


def envelope_radius(vx: float, vy: float, wz: float, lim: EnvelopeLimits) -> float:
    """r of the command [1]: <= 1 inside the walkable envelope."""
    rx = _ratio(vx, lim.forward_mps if vx >= 0.0 else lim.backward_mps)
    return math.sqrt(rx * rx + _ratio(vy, lim.side_mps) ** 2 + _ratio(wz, lim.yaw_radps) ** 2)


def limit_command(vx: float, vy: float, wz: float,
                  lim: EnvelopeLimits) -> tuple[tuple[float, float, float], bool]:
    """((vx, vy, wz) inside the envelope, whether it was changed); finite inputs only."""
    cx = min(max(vx, -lim.backward_mps), lim.forward_mps)
    cy = min(max(vy, -lim.side_mps), lim.side_mps)
    cw = min(max(wz, -lim.yaw_radps), lim.yaw_radps)
    r = envelope_radius(cx, cy, cw, lim)
    if r > 1.0:
        cx, cy, cw = cx / r, cy / r, cw / r
    out = (cx, cy, cw)
    return out, out != (vx, vy, wz)
