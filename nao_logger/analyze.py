"""The thesis' walking evaluations (ch. 8.3/8.4) as numpy functions on time series.

All times in [s], positions [m], velocities [m/s], forces [N]. The bag side (which topics/fields feed these
functions, the figures) is :mod:`nao_logger.analyze_bag`.

* Support phases: maximal runs of a constant support code (+1 left / -1 right, ``walk_topics``);
  a step = a change between left and right. Phase duration = end - start of the run.
* Pushes: /sim/push messages with ``|F| > threshold``; one acts for the duration in its frame_id
  (``body@duration_s``) or, without one, until the next message (zero-order hold):
  impulse ``J = sum_k F_k (e_k - t_k)`` [N s], e_k = end of message k's action.
* Measured velocity from a support-frame position (thesis Fig. 8.10: "Differenzierung der Pendelposition"):
  central differences ``v_k = (x_{k+1} - x_{k-1}) / (t_{k+1} - t_{k-1})`` inside one support phase; samples next
  to a support change (where the support-frame position jumps by the step length) are NaN.
* Tracking / prediction errors: mean (bias) and RMS of ``a(t) - b(t)`` with ``b`` zero-order held onto ``a``'s
  time line, NaNs ignored.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Phase:
    t_start: float
    t_end: float
    support: int

    @property
    def duration(self) -> float:
        return self.t_end - self.t_start


@dataclass(frozen=True)
class Push:
    t_start: float
    t_end: float
    impulse: tuple[float, float, float]     # [N s], world axes
    peak_n: float                           # max |F| [N]
    peak_force: tuple[float, float, float] = (0.0, 0.0, 0.0)   # F at the peak [N], world axes

    @property
    def direction(self) -> str:
        """'lateral' if |F_y| > |F_x| at the peak else 'frontal' (x = forward)."""
        return 'lateral' if abs(self.peak_force[1]) > abs(self.peak_force[0]) else 'frontal'


def hold(t: np.ndarray, v: np.ndarray, at: np.ndarray) -> np.ndarray:
    """Zero-order hold of samples (t ascending) at times ``at``; NaN before the first sample."""
    t, v, at = np.asarray(t, float), np.asarray(v, float), np.asarray(at, float)
    idx = np.searchsorted(t, at, side='right') - 1
    out = np.full(at.shape, np.nan)
    ok = idx >= 0
    out[ok] = v[idx[ok]]
    return out


def support_phases(t: np.ndarray, support: np.ndarray, sides: tuple[int, ...] = (1, -1)) -> list[Phase]:
    """Runs of constant support in ``sides``; the last run ends at the last sample."""
    t, support = np.asarray(t, float), np.asarray(support).astype(int)
    phases: list[Phase] = []
    start = None
    for k in range(len(t)):
        if start is not None and support[k] != support[start]:
            if support[start] in sides:
                phases.append(Phase(float(t[start]), float(t[k]), int(support[start])))
            start = k
        elif start is None:
            start = k
    if start is not None and support[start] in sides and len(t) and t[-1] > t[start]:
        phases.append(Phase(float(t[start]), float(t[-1]), int(support[start])))
    return phases


def step_count(phases: list[Phase]) -> int:
    """Number of left<->right support changes."""
    return sum(1 for a, b in zip(phases, phases[1:]) if a.support != b.support)


def phases_between(switches: list[float], support: int = 0) -> list[Phase]:
    """The complete phases between consecutive support switch times [s] (side unknown: 0)."""
    return [Phase(float(a), float(b), support) for a, b in zip(switches, switches[1:])]


def phase_stats(phases: list[Phase], complete_only: bool = True) -> dict[str, float]:
    """count and mean/std/median/min/max duration [s] of the phases (first and last dropped when
    ``complete_only``: they are cut). The one phase statistic of the project: bag analysis and
    the scenario report both use it."""
    use = phases[1:-1] if complete_only and len(phases) > 2 else phases
    d = np.array([p.duration for p in use], float)
    if not len(d):
        nan = float('nan')
        return {'count': 0, 'mean_s': nan, 'std_s': nan, 'median_s': nan, 'min_s': nan,
                'max_s': nan}
    return {'count': int(len(d)), 'mean_s': float(d.mean()), 'std_s': float(d.std()),
            'median_s': float(np.median(d)), 'min_s': float(d.min()), 'max_s': float(d.max())}


def find_pushes(t: np.ndarray, force: np.ndarray, threshold_n: float = 1.0,
                duration_s: np.ndarray | None = None) -> list[Push]:
    """Push intervals from /sim/push messages at ``t`` with ``force`` (N x 3, world axes).

    Message k acts from t_k until ``t_k + duration_s[k]`` (frame_id ``body@duration``) or, without a duration
    (NaN), until the next message; a newer message always replaces an older one (sim semantics). Intervals of
    consecutive pushing messages that touch are merged; impulse ``J = sum F_k (e_k - t_k)`` [N s].
    """
    t, force = np.asarray(t, float), np.asarray(force, float).reshape(-1, 3)
    n = len(t)
    if n == 0:
        return []
    dur = np.full(n, np.nan) if duration_s is None else np.asarray(duration_s, float)
    mag = np.linalg.norm(force, axis=1)
    ends = np.empty(n)
    for k in range(n):
        nxt = t[k + 1] if k + 1 < n else np.inf
        own = t[k] + dur[k] if np.isfinite(dur[k]) else np.inf
        ends[k] = min(nxt, own) if np.isfinite(min(nxt, own)) else t[k]
    pushes: list[Push] = []
    k = 0
    while k < n:
        if mag[k] <= threshold_n:
            k += 1
            continue
        j = k
        while j + 1 < n and mag[j + 1] > threshold_n and ends[j] >= t[j + 1]:
            j += 1
        impulse = (force[k:j + 1] * (ends[k:j + 1] - t[k:j + 1])[:, None]).sum(axis=0)
        peak = int(k + np.argmax(mag[k:j + 1]))
        pushes.append(Push(float(t[k]), float(ends[j]), tuple(float(x) for x in impulse), float(mag[peak]),
                           tuple(float(x) for x in force[peak])))
        k = j + 1
    return pushes


def push_profile(pushes: list[Push], axis: int, t_from: float, t_to: float) -> tuple[np.ndarray, np.ndarray]:
    """Step signal of the pushes' peak force along ``axis`` (0 x, 1 y, 2 z) over [t_from, t_to] [s], [N]."""
    t, f = [t_from], [0.0]
    for p in pushes:
        if p.t_end < t_from or p.t_start > t_to:
            continue
        t += [p.t_start, p.t_start, p.t_end, p.t_end]
        f += [0.0, p.peak_force[axis], p.peak_force[axis], 0.0]
    t.append(t_to)
    f.append(0.0)
    return np.asarray(t, float), np.asarray(f, float)


def falls(t: np.ndarray, fallen: np.ndarray) -> list[float]:
    """Times of False -> True transitions (and t[0] if fallen from the start)."""
    t, f = np.asarray(t, float), np.asarray(fallen).astype(bool)
    if not len(f):
        return []
    rises = np.flatnonzero(f[1:] & ~f[:-1]) + 1
    out = [float(t[i]) for i in rises]
    return ([float(t[0])] if f[0] else []) + out


def mean_speed(t: np.ndarray, x: np.ndarray, y: np.ndarray | None = None) -> dict[str, float]:
    """Mean velocity from the displacement: (x_end - x_0) / (t_end - t_0) [m/s] (and y, planar speed)."""
    t, x = np.asarray(t, float), np.asarray(x, float)
    if len(t) < 2 or t[-1] <= t[0]:
        return {'vx_mps': float('nan'), 'vy_mps': float('nan'), 'speed_mps': float('nan')}
    T = t[-1] - t[0]
    vx = (x[-1] - x[0]) / T
    vy = (np.asarray(y, float)[-1] - np.asarray(y, float)[0]) / T if y is not None else 0.0
    return {'vx_mps': float(vx), 'vy_mps': float(vy), 'speed_mps': float(np.hypot(vx, vy))}


def phase_velocity(t: np.ndarray, x: np.ndarray, switch_times: list[float] | np.ndarray = ()) -> np.ndarray:
    """Central-difference velocity [m/s] of x(t), NaN at the ends and at samples next to a support switch."""
    t, x = np.asarray(t, float), np.asarray(x, float)
    v = np.full(len(t), np.nan)
    if len(t) < 3:
        return v
    v[1:-1] = (x[2:] - x[:-2]) / (t[2:] - t[:-2])
    for ts in switch_times:
        k = int(np.searchsorted(t, ts))
        v[max(k - 1, 0):min(k + 2, len(t))] = np.nan
    return v


def error_stats(t_a: np.ndarray, a: np.ndarray, t_b: np.ndarray, b: np.ndarray) -> dict[str, float]:
    """Bias and RMS of a - hold(b) on a's time line, plus the RMS ratio |a| / |b| (model over measurement)."""
    a = np.asarray(a, float)
    bb = hold(t_b, b, t_a)
    ok = np.isfinite(a) & np.isfinite(bb)
    if not ok.any():
        return {'n': 0, 'bias': float('nan'), 'rms': float('nan'), 'rms_ratio': float('nan')}
    e = a[ok] - bb[ok]
    rb = float(np.sqrt(np.mean(bb[ok] ** 2)))
    return {'n': int(ok.sum()), 'bias': float(e.mean()), 'rms': float(np.sqrt(np.mean(e ** 2))),
            'rms_ratio': float(np.sqrt(np.mean(a[ok] ** 2)) / rb) if rb > 0 else float('nan')}


def phases_around(phases: list[Phase], t_event: float) -> dict[str, float]:
    """Duration [s] of the phase containing ``t_event``, the median before it, and the longest after it."""
    before = [p.duration for p in phases if p.t_end <= t_event]
    during = [p.duration for p in phases if p.t_start <= t_event < p.t_end]
    after = [p.duration for p in phases if p.t_start >= t_event]
    return {'median_before_s': float(np.median(before)) if before else float('nan'),
            'during_s': float(during[0]) if during else float('nan'),
            'max_after_s': float(max(after[:3])) if after else float('nan')}


def window(t: np.ndarray, center: float, before_s: float, after_s: float) -> np.ndarray:
    """Boolean mask of ``center - before_s <= t <= center + after_s``."""
    t = np.asarray(t, float)
    return (t >= center - before_s) & (t <= center + after_s)


def walking_frame_poses(t: np.ndarray, support: np.ndarray, s_x: np.ndarray, s_y: np.ndarray,
                        s_theta: np.ndarray) -> np.ndarray:
    """Pose (x, y [m], yaw [rad]) of the current support-foot ground frame in the *walking frame*, per sample.

    The walking frame is the ground frame of the first support foot, carried on by the steps taken: at a
    switch from support a to b (both in +1/-1), the new support frame is the step the pendulum model planned
    in the old frame just before the switch, ``(s_x, s_y, s_theta)`` of the last sample on a:

        P_new = P_old ∘ (s_x, s_y, s_theta):  x += cos(yaw) s_x - sin(yaw) s_y,  y += sin(yaw) s_x + cos(yaw) s_y,
        yaw += s_theta

    Positions in a support frame then map to the walking frame without the jump of one step length at each
    switch (thesis Figs. 8.4/8.6 plot the lateral motion this way).
    """
    support = np.asarray(support).astype(int)
    out = np.zeros((len(support), 3))
    x = y = yaw = 0.0
    for k in range(len(support)):
        if k and support[k] != support[k - 1] and support[k] in (1, -1) and support[k - 1] in (1, -1):
            sx, sy, st = float(s_x[k - 1]), float(s_y[k - 1]), float(s_theta[k - 1])
            x, y, yaw = x + math.cos(yaw) * sx - math.sin(yaw) * sy, y + math.sin(yaw) * sx + math.cos(yaw) * sy, \
                yaw + st
        out[k] = (x, y, yaw)
    return out


def to_walking_frame(t_pose: np.ndarray, poses: np.ndarray, t: np.ndarray, x: np.ndarray,
                     y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Support-frame points (x, y) at times ``t`` in the walking frame, with the pose held from ``t_pose``."""
    px, py, pyaw = (hold(t_pose, poses[:, i], t) for i in range(3))
    c, s = np.cos(pyaw), np.sin(pyaw)
    x, y = np.asarray(x, float), np.asarray(y, float)
    return px + c * x - s * y, py + s * x + c * y


def mask_switches(t: np.ndarray, v: np.ndarray, switch_times, half_width_s: float = 0.03) -> np.ndarray:
    """Copy of ``v`` with NaN within ``half_width_s`` of every support switch (filter re-initialisation
    transients; the thesis' Fig. 8.10 compares the velocities inside the phases)."""
    t, out = np.asarray(t, float), np.array(v, float)
    for ts in switch_times:
        out[np.abs(t - ts) <= half_width_s] = np.nan
    return out


def push_title(push: Push, t0: float) -> str:
    """'lateral push 7 N x 0.10 s (0.70 N s, +y) at t = 12.00 s' from a detected push (t0 = scenario start)."""
    j = np.asarray(push.impulse)
    axis = 1 if push.direction == 'lateral' else 0
    sign = '+' if push.peak_force[axis] > 0 else '-'
    return (f'{push.direction} push {push.peak_n:.3g} N x {push.t_end - push.t_start:.2f} s '
            f'({np.linalg.norm(j):.2f} N s, {sign}{"xy"[axis]}) at t = {push.t_start - t0:.2f} s')


def to_walking_frame_by_side(t_pose: np.ndarray, support: np.ndarray, poses: np.ndarray, t: np.ndarray,
                             side: np.ndarray, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Like :func:`to_walking_frame`, but each point is in the frame of the support foot ``side`` (+1/-1) that
    its message names (e.g. /walk/com_state's ``header.frame_id``): the pose is the one of the nearest support
    phase on that side, so a publisher that switches frames a cycle before or after /walk/lipm causes no jump.
    Points with another side code use the pose held from ``t_pose``."""
    t_pose, support, t = np.asarray(t_pose, float), np.asarray(support).astype(int), np.asarray(t, float)
    px, py, pyaw = (hold(t_pose, poses[:, i], t) for i in range(3))
    for code in (1, -1):
        starts = np.flatnonzero((support == code) & np.r_[True, support[1:] != support[:-1]])
        if not len(starts):
            continue
        ends = np.r_[[np.flatnonzero(support[s:] != code)[0] + s - 1 if np.any(support[s:] != code)
                      else len(support) - 1 for s in starts]]
        ts, te = t_pose[starts], t_pose[ends]
        sel = np.flatnonzero(np.asarray(side) == code)
        if not len(sel):
            continue
        dist = np.maximum(ts[None, :] - t[sel, None], 0) + np.maximum(t[sel, None] - te[None, :], 0)
        k = starts[np.argmin(dist, axis=1)]
        px[sel], py[sel], pyaw[sel] = poses[k, 0], poses[k, 1], poses[k, 2]
    c, s = np.cos(pyaw), np.sin(pyaw)
    x, y = np.asarray(x, float), np.asarray(y, float)
    return px + c * x - s * y, py + s * x + c * y
