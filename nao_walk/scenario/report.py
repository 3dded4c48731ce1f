"""Run directory report of ``nao_scenario``: ground_truth.csv, summary.json and PNG plots.

Works on plain recorded samples (:class:`Recording`; no rclpy), so it is testable with
synthetic data. Times are scenario time [s] (sim time minus the sim time of the scenario start).

Summary definitions (all from the simulator's ground truth of the torso, ``base_link`` in world):

* ``distance_m``: net horizontal displacement |p(end) - p(start)| [m] over the whole run;
* ``forward_distance_m`` / ``lateral_distance_m``: displacement over the walking interval,
  projected on the torso heading (x) / its left (y) at the interval's start [m];
* ``mean_speed_mps``: ``forward_distance_m`` / length of the walking interval [m/s] (the
  interval is from the first non-zero command to the stop; None if the scenario never walks);
* ``path_length_m``: summed horizontal path of the 100 Hz samples [m] (includes the sway);
* ``fell`` / ``fall_time_s``: the bridge's latched /sim/ground_truth/fallen flag;
* ``phases``: support switches from /walk/lipm (``support`` field): count and median phase
  duration [s]; per push ``phase_s`` = duration of the phase in which the push started and
  ``phase_before_s`` = median of the phases that ended in the 3 s before it (thesis Fig. 8.4:
  a lateral push lengthens the phase);
* ``goals``: one entry per goal event, errors by ground truth
  (:mod:`nao_walk.scenario.goal_report`), plot ``goals.png`` (plans, odometry, ground truth);
* ``pushes[k].survived``: not fallen from the push start to ``survive_window_s`` after its end
  (None if the robot already lay before the push); ``window_complete`` False when the run ended
  before the window did.
"""
from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple, Sequence

import numpy as np

from nao_logger import analyze
from nao_walk.scenario.goal_report import GoalRecord, goal_results, plot_goal_paths

CSV_HEADER = ('t_s', 'x_m', 'y_m', 'z_m', 'yaw_rad')
GT_RATE_HZ = 100.0


class ReportError(ValueError):
    """The recorded data cannot be reported (e.g. no torso samples at all)."""


@dataclass
class PushRecord:
    """A push as it was sent: start [s], duration [s], force magnitude [N], world force [N]."""

    time_s: float
    duration_s: float
    force_N: float
    direction: str
    force_world: tuple[float, float, float]

    @property
    def impulse_Ns(self) -> float:
        return self.force_N * self.duration_s


class LipmSample(NamedTuple):
    """One /walk/lipm record as the report keeps it (support-foot ground frame)."""

    t: float                 # scenario time [s]
    origin_x: float          # pendulum origin [m]
    origin_y: float
    com_target_x: float      # CoM target [m]
    com_target_y: float
    support: float           # +1 left, -1 right


@dataclass
class Recording:
    """Samples collected by the runner (tuples, scenario time first)."""

    torso: list[tuple[float, ...]] = field(default_factory=list)      # t, x, y, z, yaw (world)
    fallen: list[tuple[float, bool]] = field(default_factory=list)     # t, flag
    com: list[tuple[float, ...]] = field(default_factory=list)        # t, x, y: gt CoM (world)
    zmp: list[tuple[float, ...]] = field(default_factory=list)        # t, x, y: gt ZMP (world)
    com_state: list[tuple[float, ...]] = field(default_factory=list)  # t, x, y: /walk/com_state
    lipm: list[LipmSample] = field(default_factory=list)              # from /walk/lipm
    cmd: list[tuple[float, float, float, float]] = field(default_factory=list)  # t, vx, vy, wz
    pushes: list[PushRecord] = field(default_factory=list)
    goals: list[GoalRecord] = field(default_factory=list)              # goal events as sent
    odom: list[tuple[float, ...]] = field(default_factory=list)        # t, x, y, yaw: /odom
    plans: list[tuple[float, list, list]] = field(default_factory=list)  # t, xs, ys: /plan
    goal_states: list[tuple[float, str]] = field(default_factory=list)   # t, goal_walker state



def resample(torso: Sequence[Sequence[float]], rate_hz: float = GT_RATE_HZ) -> np.ndarray:
    """Torso rows (t, x, y, z, yaw) on the grid t = k / rate_hz covering the samples (linear
    interpolation, yaw unwrapped before and wrapped to (-pi, pi] after). Duplicate times keep
    the first sample; rows are sorted by time."""
    if not torso:
        raise ReportError('no torso ground truth recorded')
    a = np.asarray(torso, dtype=float)
    a = a[np.argsort(a[:, 0], kind='stable')]
    _, first = np.unique(a[:, 0], return_index=True)
    a = a[first]
    k0 = math.ceil(a[0, 0] * rate_hz - 1e-6)
    k1 = math.floor(a[-1, 0] * rate_hz + 1e-6)
    if k1 < k0:
        return a[:1].copy()
    t = np.arange(k0, k1 + 1) / rate_hz
    out = np.empty((t.size, 5))
    out[:, 0] = t
    for col in (1, 2, 3):
        out[:, col] = np.interp(t, a[:, 0], a[:, col])
    yaw = np.interp(t, a[:, 0], np.unwrap(a[:, 4]))
    out[:, 4] = np.arctan2(np.sin(yaw), np.cos(yaw))
    return out


def write_ground_truth_csv(path: Path, rows: np.ndarray) -> None:
    """``;``-separated, header ``t_s;x_m;y_m;z_m;yaw_rad``, one row per 100 Hz sample."""
    with open(path, 'w', newline='', encoding='utf-8') as f:
        w = csv.writer(f, delimiter=';', lineterminator='\n')
        w.writerow(CSV_HEADER)
        for r in rows:
            w.writerow((f'{r[0]:.3f}', f'{r[1]:.6f}', f'{r[2]:.6f}', f'{r[3]:.6f}', f'{r[4]:.6f}'))


def first_fall(fallen: Sequence[tuple[float, bool]]) -> float | None:
    """Scenario time [s] of the first fallen == True sample, None if never."""
    times = [t for t, f in fallen if f]
    return min(times) if times else None


def push_outcome(push: PushRecord, fall_time_s: float | None, end_s: float,
                 window_s: float) -> dict[str, Any]:
    """Summary entry of one push (see the module docstring for ``survived``)."""
    push_end = push.time_s + push.duration_s
    horizon = push_end + window_s
    if fall_time_s is not None and fall_time_s < push.time_s:
        survived = None
    else:
        survived = not (fall_time_s is not None and fall_time_s <= horizon)
    return {'time_s': round(push.time_s, 4), 'duration_s': push.duration_s,
            'force_N': push.force_N, 'impulse_Ns': round(push.impulse_Ns, 6),
            'direction': push.direction,
            'force_world_N': [round(v, 6) for v in push.force_world],
            'survived': survived, 'window_complete': end_s >= horizon}


def phase_switches(lipm: Sequence[LipmSample]) -> list[float]:
    """Times [s] at which the ``support`` of the /walk/lipm samples changes between left (+1)
    and right (-1)."""
    switches, last = [], None
    for row in map(LipmSample._make, lipm):
        if row.support not in (1.0, -1.0):
            continue
        if last is not None and row.support != last:
            switches.append(float(row.t))
        last = row.support
    return switches


def phase_stats(switches: Sequence[float], pushes: Sequence[PushRecord],
                before_s: float = 3.0) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """(summary of the phases, per-push phase facts) from the switch times [s]; the duration
    statistic is :func:`nao_logger.analyze.phase_stats`, the one bag analysis uses."""
    stats = analyze.phase_stats(analyze.phases_between(list(switches)), complete_only=False)
    summary = {'switches': len(switches),
               'median_phase_s': stats['median_s'] if stats['count'] else None}
    per_push = []
    for p in pushes:
        start = [t for t in switches if t <= p.time_s]
        end = [t for t in switches if t > p.time_s]
        phase = float(end[0] - start[-1]) if start and end else None
        prior = [b - a for a, b in zip(switches, switches[1:])
                 if p.time_s - before_s <= b <= p.time_s]
        per_push.append({'phase_s': phase,
                         'phase_before_s': float(np.median(prior)) if prior else None})
    return summary, per_push


def _at(rows: np.ndarray, t: float) -> np.ndarray:
    """Interpolated torso row at time t (clamped to the recorded span)."""
    return np.array([np.interp(t, rows[:, 0], rows[:, c]) for c in range(5)])


def motion_summary(rows: np.ndarray, walking: tuple[float, float] | None) -> dict[str, Any]:
    """Distances [m] and the mean forward speed [m/s] of the resampled torso rows."""
    xy = rows[:, 1:3]
    out: dict[str, Any] = {
        'distance_m': float(np.hypot(*(xy[-1] - xy[0]))),
        'path_length_m': float(np.sum(np.hypot(*np.diff(xy, axis=0).T))) if len(xy) > 1 else 0.0,
        'walking_interval_s': None, 'forward_distance_m': None, 'lateral_distance_m': None,
        'mean_speed_mps': None}
    if walking is not None:
        t0 = max(walking[0], rows[0, 0])
        t1 = min(walking[1], rows[-1, 0])
        if t1 > t0:
            a, b = _at(rows, t0), _at(rows, t1)
            yaw = a[4]
            d = b[1:3] - a[1:3]
            fwd = math.cos(yaw) * d[0] + math.sin(yaw) * d[1]
            lat = -math.sin(yaw) * d[0] + math.cos(yaw) * d[1]
            out.update(walking_interval_s=[round(t0, 4), round(t1, 4)],
                       forward_distance_m=float(fwd), lateral_distance_m=float(lat),
                       mean_speed_mps=float(fwd / (t1 - t0)))
    return out


def summarize(scenario: str, duration_s: float, rec: Recording, rows: np.ndarray, *,
              walking: tuple[float, float] | None, survive_window_s: float = 3.0,
              goal_pose: tuple[float, float, float] | None = None,
              extra: dict[str, Any] | None = None) -> dict[str, Any]:
    """summary.json content (``extra`` adds run facts: completed, wall time, nodes, ...)."""
    end = float(rows[-1, 0])
    fall = first_fall(rec.fallen)
    s: dict[str, Any] = {'scenario': scenario, 'duration_s': duration_s,
                         'sim_time_s': round(end - float(rows[0, 0]), 4)}
    s.update(motion_summary(rows, walking))
    s['fell'] = fall is not None
    s['fall_time_s'] = fall
    s['pushes'] = [push_outcome(p, fall, end, survive_window_s) for p in rec.pushes]
    if rec.lipm:
        s['phases'], per_push = phase_stats(phase_switches(rec.lipm), rec.pushes)
        for entry, extra_facts in zip(s['pushes'], per_push):
            entry.update(extra_facts)
    s['survive_window_s'] = survive_window_s
    last = rows[-1]
    s['final_pose'] = {'x_m': float(last[1]), 'y_m': float(last[2]), 'z_m': float(last[3]),
                       'yaw_rad': float(last[4])}
    if goal_pose is not None:
        s['goal_pose'] = {'x_m': goal_pose[0], 'y_m': goal_pose[1], 'yaw_rad': goal_pose[2]}
        s['goal_error_m'] = float(math.hypot(last[1] - goal_pose[0], last[2] - goal_pose[1]))
    s['ground_truth_rows'] = int(rows.shape[0])
    s['torso_samples'] = len(rec.torso)
    if extra:
        s.update(extra)
    return s


# ------------------------------------------------------------------------------------- plots
def _pyplot():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def _mark_pushes(ax, pushes: Sequence[PushRecord], fall_time_s: float | None = None) -> None:
    for p in pushes:
        ax.axvspan(p.time_s, p.time_s + max(p.duration_s, 0.02), color='tab:red', alpha=0.3)
    if fall_time_s is not None:
        ax.axvline(fall_time_s, color='k', linestyle='-.', linewidth=1.0)


def plot_com_origin(path: Path, rec: Recording) -> str:
    """CoM projection and pendulum origin over time, x and y panels. Uses /walk/com_state and
    /walk/lipm (support-foot frame) when recorded, else the ground-truth CoM and ZMP (world).
    Returns the source used ('walk' or 'ground_truth')."""
    plt = _pyplot()
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    source = 'walk' if (rec.com_state or rec.lipm) else 'ground_truth'
    if source == 'walk':
        series = []
        if rec.com_state:
            series.append(('CoM (filtered, support foot)', np.asarray(rec.com_state), 1, 2, '-'))
        if rec.lipm:
            lp = np.asarray(rec.lipm)
            col = {name: i for i, name in enumerate(LipmSample._fields)}
            series.append(('pendulum origin', lp, col['origin_x'], col['origin_y'], '--'))
            series.append(('CoM target', lp, col['com_target_x'], col['com_target_y'], ':'))
        frame = 'support-foot ground frame'
    else:
        series = []
        if rec.com:
            series.append(('CoM projection (ground truth)', np.asarray(rec.com), 1, 2, '-'))
        if rec.zmp:
            series.append(('ZMP (ground truth)', np.asarray(rec.zmp), 1, 2, '--'))
        frame = 'world'
    for label, arr, cx, cy, style in series:
        axes[0].plot(arr[:, 0], arr[:, cx], style, label=label)
        axes[1].plot(arr[:, 0], arr[:, cy], style, label=label)
    for ax, axis in zip(axes, ('x', 'y')):
        ax.set_ylabel(f'{axis} [m] ({frame})')
        _mark_pushes(ax, rec.pushes, first_fall(rec.fallen))
        ax.grid(True, alpha=0.3)
    if series:
        axes[0].legend(loc='best', fontsize=8)
    else:
        axes[0].text(0.5, 0.5, 'no CoM data recorded', transform=axes[0].transAxes, ha='center')
    axes[1].set_xlabel('t [s] (scenario time)')
    fig.suptitle('CoM projection and pendulum origin (red: pushes, dash-dot: fall)')
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return source


def plot_trajectory(path: Path, rows: np.ndarray, rec: Recording) -> None:
    """Top view of the torso path (ground truth) with the push positions."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 5))
    ax.plot(rows[:, 1], rows[:, 2], '-', label='torso (ground truth)')
    ax.plot(rows[:1, 1], rows[:1, 2], 'go', label='start')
    ax.plot(rows[-1:, 1], rows[-1:, 2], 'ks', label='end')
    for p in rec.pushes:
        at = _at(rows, p.time_s)
        ax.annotate('', xy=(at[1] + 0.002 * p.force_world[0], at[2] + 0.002 * p.force_world[1]),
                    xytext=(at[1], at[2]), arrowprops={'color': 'tab:red', 'arrowstyle': '->'})
    ax.set_xlabel('x [m] (world)')
    ax.set_ylabel('y [m] (world)')
    ax.axis('equal')
    ax.grid(True, alpha=0.3)
    ax.legend(loc='best', fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def write_report(run_dir: Path, scenario: str, duration_s: float, rec: Recording, *,
                 walking: tuple[float, float] | None, survive_window_s: float = 3.0,
                 goal_pose: tuple[float, float, float] | None = None,
                 extra: dict[str, Any] | None = None) -> dict[str, Any]:
    """Write ground_truth.csv, com_origin.png, trajectory.png and summary.json; return the
    summary. Without any torso sample only summary.json is written (ReportError re-raised after)."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    try:
        rows = resample(rec.torso)
    except ReportError as exc:
        summary = {'scenario': scenario, 'duration_s': duration_s, 'distance_m': None,
                   'mean_speed_mps': None, 'fell': first_fall(rec.fallen) is not None,
                   'pushes': [], 'report_error': str(exc), **(extra or {})}
        (run_dir / 'summary.json').write_text(json.dumps(summary, indent=2) + '\n')
        raise
    write_ground_truth_csv(run_dir / 'ground_truth.csv', rows)
    summary = summarize(scenario, duration_s, rec, rows, walking=walking,
                        survive_window_s=survive_window_s, goal_pose=goal_pose, extra=extra)
    summary['plots'] = {'com_origin': 'com_origin.png', 'trajectory': 'trajectory.png'}
    summary['plot_source'] = plot_com_origin(run_dir / 'com_origin.png', rec)
    plot_trajectory(run_dir / 'trajectory.png', rows, rec)
    if rec.goals:
        summary['goals'] = goal_results(rec.goals, rec.goal_states, rec.torso, rec.odom,
                                        float(rows[-1, 0]))
        plot_goal_paths(run_dir / 'goals.png', rec.goals, rec.plans, rec.odom, rec.torso)
        summary['plots']['goals'] = 'goals.png'
    (run_dir / 'summary.json').write_text(json.dumps(summary, indent=2) + '\n')
    return summary
