"""The walkable velocity envelope: one combined limit over (vx, vy, wz), not three clamps.

Per-axis clamps let through commands whose components are each allowed but together are not
walkable (1e300 on x, y and yaw became the three maxima at once, and the robot fell). The
envelope is the octahedron (the convex hull) of the per-axis limits (the forward and the backward
limit differ)::

    r = |vx| / vx_max(sign vx) + |vy| / vy_max + |wz| / wz_max      [1]

A command with r <= 1 passes unchanged (so each axis alone still reaches its limit); a larger one
is first clamped per axis (an infinite-looking value must not dominate the direction) and then
scaled by 1/r, keeping its direction.

Why the convex hull and not the ellipsoid with the limits as half-axes (used before): the limits
are measured one axis at a time, and combinations beyond the hull fell. In-process loop, limits
0.2 / 0.15 / 0.15 m/s and 0.6 rad/s, 20-30 s, seeds 0-2 (bench/walk_directions.py):
inside the ellipsoid but outside the hull (0.2, 0, 0.1) fell on 2 of 3 seeds (16-18 s), (0.2, 0,
0.2), (0.2, 0, 0.3), (0.2, 0, -0.4) and (0.15, 0, 0.4) on 3 of 3 (4-12 s); on the hull's boundary
(0.1, +-0.075, 0), (0.15, 0.0375, 0), (0.1, 0, 0.3), (0.15, 0, +-0.15), (0, 0.075, 0.3),
(-0.075, 0, 0.3) and (0.067, 0.05, 0.2) walked 30 s on every seed.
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
    return abs(rx) + abs(_ratio(vy, lim.side_mps)) + abs(_ratio(wz, lim.yaw_radps))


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


def passing_limits(vx: float, vy: float, wz: float) -> EnvelopeLimits:
    """The smallest limits under which ``(vx, vy, wz)`` passes the envelope unchanged [m/s,
    rad/s]: each limit ``n`` times its component, ``n`` = the number of non-zero axes (the
    ratios in [1] sum to exactly 1). Benches and the tuner lift the configured limits to these
    so a case measures how a command walks, not the clamp."""
    n = max(1, sum(1 for v in (vx, vy, wz) if v != 0.0))
    return EnvelopeLimits(n * max(vx, 0.0), n * max(-vx, 0.0), n * abs(vy), n * abs(wz))
