"""Closed-form arm positioning on the elbow circle (thesis 6.2.2), ElbowOffsetY taken exactly.

Chain and target points: :mod:`nao_walk.kinematics.arm_geometry`. A target point at the fixed offset o
[m] of the forearm frame (after ElbowRoll, WristYaw = 0) relative to the elbow centre E.

ElbowOffsetY: E is R_s·(l_up, e_y, 0) = Rot_y(sp)·L'·(cos(sr+ε), sin(sr+ε), 0) with
L' = √(l_up² + e_y²), ε = atan2(e_y, l_up). So the shoulder acts on a straight upper arm of
length L' whose roll is offset by ε — no approximation:

    ShoulderRoll  = asin(E_y / L') − ε          (sets y, the corrected eq. 6.27)
    ShoulderPitch = atan2(−E_z, E_x)            (sets x/z)

E lies on the circle where the spheres |E| = L' (shoulder) and |P − E| = |o| meet (centre
M = c·n, n = P/|P|, c = (|P|² + L'² − |o|²)/(2|P|), radius √(L'² − c²), eq. 6.37–6.45). For each
circle point the forearm vector f = P − E in the upper-arm frame, f = Rot_x(ey)·Rot_z(er)·o
(for o on the x axis: f/|o| = (cos er, sin er cos ey, sin er sin ey)), gives ElbowRoll and
ElbowYaw (the sign of ElbowRoll is fixed by its limits), :func:`circle_angles`. With o_z ≠ 0
('gripper') only |f_x| ≤ |o_xy| is attainable: circle points where f lies closer to the upper-arm
x axis have no exact solution and get ElbowRoll = 0 (the callers check the position).

:func:`circle_position` samples the circle (:data:`CIRCLE_SAMPLES` points, both directions from the
preferred point = the projection of E_soll = P − d_f·x_desired, eq. 6.41–6.45, or the lowest
elbow); the nearest point whose four angles are within the limits (the shoulder limit functions
of eq. 6.46–6.55 plus ElbowYaw/ElbowRoll) is refined towards the preferred point by successive
fine sampling up to the limit boundary (~2e-9 rad).
"""
from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np

from nao_walk.kinematics.arm_geometry import ArmGeometry

CIRCLE_SAMPLES = 3600
REFINE_ROUNDS = 4
REFINE_SAMPLES = 32

CircleFrame = tuple[np.ndarray, np.ndarray, np.ndarray]
"""(centre M [m], in-plane unit vectors u, w [-]) of the elbow circle, shoulder-relative."""


def circle_angles(g: ArmGeometry, v: np.ndarray, offset: Sequence[float],
                  t: np.ndarray) -> tuple[np.ndarray, CircleFrame]:
    """Angles (N, 4) [rad] for elbow points at circle parameters ``t`` (N) [rad]:
    v = target − shoulder [m], ``offset`` = target point in the forearm frame (after ElbowRoll)
    relative to the elbow [m]; also the circle's (M, u, w): E(t) = M + r·(cos t·u + sin t·w)."""
    lp = math.hypot(g.upper_arm, g.elbow_offset_y)
    eps = math.atan2(g.elbow_offset_y, g.upper_arm)
    ox, oy, oz = offset
    d_o = math.sqrt(ox * ox + oy * oy + oz * oz)
    d = float(np.linalg.norm(v))
    n = v / d if d > 1e-9 else np.array([1.0, 0.0, 0.0])
    d = max(d, 1e-9)
    c = (d * d + lp * lp - d_o * d_o) / (2.0 * d)
    r = math.sqrt(max(0.0, lp * lp - c * c))
    u = np.cross(n, [0.0, 0.0, 1.0])
    if np.linalg.norm(u) < 1e-6:
        u = np.cross(n, [1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    w = np.cross(n, u)
    e = c * n + r * (np.cos(t)[:, None] * u + np.sin(t)[:, None] * w)
    sr = np.arcsin(np.clip(e[:, 1] / lp, -1.0, 1.0)) - eps
    sp = np.arctan2(-e[:, 2], e[:, 0])
    # target − elbow in the bicep frame: f = Rot_z(−sr)·Rot_y(−sp)·(v − e)
    dx, dy, dz = (v - e).T
    cp, spn, cr, srn = np.cos(sp), np.sin(sp), np.cos(sr), np.sin(sr)
    x1, z1 = cp * dx - spn * dz, spn * dx + cp * dz
    f = np.stack([cr * x1 + srn * dy, -srn * x1 + cr * dy, z1], axis=1)
    # f = Rot_x(ey)·Rot_z(er)·o: f_x = |o_xy|·cos(er + β), β = atan2(o_y, o_x); the y–z part
    # is Rot_z(er)·o's (a, b) = (o_x sin er + o_y cos er, o_z) turned by ey about x.
    sign = 1.0 if g.lower[3] + g.upper[3] > 0.0 else -1.0
    ortho = np.sqrt(np.maximum(0.0, f[:, 1] ** 2 + f[:, 2] ** 2 - oz * oz))
    er = sign * np.arctan2(ortho, f[:, 0]) - math.atan2(oy, ox)
    a = ox * np.sin(er) + oy * np.cos(er)
    ey = np.arctan2(f[:, 2], f[:, 1]) - np.arctan2(oz, a)
    ey = np.arctan2(np.sin(ey), np.cos(ey))
    return np.stack([sp, sr, ey, er], axis=1), (c * n, u, w)


def circle_position(g: ArmGeometry, v: np.ndarray, offset: Sequence[float],
             dir_t: Optional[np.ndarray]) -> tuple[np.ndarray, bool]:
    """(q4 [rad], exact): the in-limit circle point nearest to the preferred one for the target
    v = target − shoulder [m] and forearm-frame ``offset`` [m]; ``dir_t``: desired forearm
    direction (unit) or None (elbow as low as possible). exact=False if the target lies outside
    the reachable shell (it is then moved into it along shoulder→target, Abb. 6.13) or no circle
    point is within the limits (q4 is then the preferred point)."""
    lp = math.hypot(g.upper_arm, g.elbow_offset_y)
    d = float(np.linalg.norm(v))
    d_f = math.sqrt(sum(x * x for x in offset))
    lo_d, hi_d = abs(lp - d_f), lp + d_f
    exact = lo_d <= d <= hi_d and d > 1e-9
    if not exact:           # move the target along shoulder→target into the shell (Abb. 6.13)
        v = (v / d if d > 1e-9 else np.array([1.0, 0.0, 0.0])) * min(hi_d, max(lo_d, d))
    t = np.arange(CIRCLE_SAMPLES) * (2.0 * math.pi / CIRCLE_SAMPLES)
    t = np.where(t >= math.pi, t - 2.0 * math.pi, t)      # t[0] = 0, then ± around the circle
    _, (m, u, w) = circle_angles(g, v, offset, t[:1])
    pref = (v - d_f * dir_t - m) if dir_t is not None else np.array([0.0, 0.0, -1.0])
    t0 = math.atan2(float(pref @ w), float(pref @ u))
    q, _ = circle_angles(g, v, offset, t0 + t)         # t = 0 is the preferred point
    lo, hi = np.array(g.lower[:4]), np.array(g.upper[:4])
    ok = np.all((q >= lo) & (q <= hi), axis=1)
    if not ok.any():
        return q[0], False
    order = np.argsort(np.abs(t), kind='stable')          # both directions, nearest first
    k = int(order[np.argmax(ok[order])])
    if k == 0:
        return q[0], exact
    # refine towards t = 0 between the first feasible sample and its infeasible neighbour:
    # REFINE_ROUNDS rounds of REFINE_SAMPLES points (2π/3600 · 32⁻⁴ ≈ 2e-9 rad on the circle)
    good, bad = float(t[k]), float(t[k] - math.copysign(2.0 * math.pi / CIRCLE_SAMPLES, t[k]))
    for _ in range(REFINE_ROUNDS):
        ts = np.linspace(bad, good, REFINE_SAMPLES + 1)[1:]      # ends with `good`
        qs, _ = circle_angles(g, v, offset, t0 + ts)
        first = int(np.argmax(np.all((qs >= lo) & (qs <= hi), axis=1)))
        good, bad = float(ts[first]), float(ts[first - 1]) if first > 0 else bad
    qg, _ = circle_angles(g, v, offset, np.array([t0 + good]))
    return qg[0], exact
