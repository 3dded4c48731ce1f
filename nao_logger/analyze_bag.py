"""``nao_bag analyze``: the thesis' evaluation figures and summary numbers from a walking bag.

Inputs (topic names from :mod:`nao_walk.interfaces.topics`, record fields from :mod:`nao_walk.interfaces.records`; missing topics skip the parts that need them):

=========================  ==========================================  ===========================================
topic                      fields read                                 used for
=========================  ==========================================  ===========================================
/walk/support_foot         data (+1 L, -1 R, 0 both, 2 none)           phases, steps (else /walk/lipm support)
/walk/lipm                 record fields origin_y, s_x, predicted_vx  Fig. 8.4/8.6/8.8/8.10
/walk/com_state            pose.pose.position.x/y, twist.twist.linear.x Fig. 8.4/8.6/8.8/8.10 (filtered, support frame)
/walk/torso_tilt           data [rad]                                  Fig. 8.8
/cmd_vel                   linear.x [m/s]                              Fig. 8.8, tracking error
/sim/push                  wrench.force.x/y/z [N], header.frame_id     pushes (``body@duration_s``), impulses
/sim/ground_truth/torso    pose.pose.position.x/y [m]                  mean speed
/sim/ground_truth/com      point.y [m]                                 Fig. 8.4 (world CoM)
/sim/ground_truth/com_velocity vector.x [m/s]                          Fig. 8.10 (true CoM velocity)
/sim/ground_truth/fallen   data                                        falls
=========================  ==========================================  ===========================================

Figures (PNG in ``out_dir``): ``fig_8_4_lateral_push.png`` (CoM y and pendulum origin y around the first lateral
push, whole bag if none), ``fig_8_6_frontal_push.png`` (x velocity, step length, CoM y, origin y around the first
frontal push), ``fig_8_8_speed_tracking.png`` (measured vs commanded x velocity, step length, filtered x, torso
tilt), ``fig_8_10_prediction.png`` (model-predicted vs measured x velocity). Summary: ``summary.json``.
Times in figures: bag time [s] relative to the bag start.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from nao_logger import analyze as A
from nao_walk.interfaces import topics as W
from nao_walk.interfaces.records import LipmRecord
from nao_logger.bag_read import iter_messages, open_bag, read_series, topics_of
from nao_logger.plot import plot_panels, series_of


class AnalyzeError(ValueError):
    """The bag holds none of the walking topics."""


def _lipm(name: str) -> str:
    """Field path of a /walk/lipm record field (checked against the record's layout)."""
    if name not in LipmRecord.names():
        raise KeyError(f'/walk/lipm has no field {name!r}')
    return f'{W.LIPM}.position[{name}]'


WANTED = {
    W.SUPPORT_FOOT: ['/walk/support_foot.data'],
    W.LIPM: [_lipm(n) for n in ('support', 'origin_y', 's_x', 'predicted_vx')],
    W.COM_STATE: [f'{W.COM_STATE}.pose.pose.position.x', f'{W.COM_STATE}.pose.pose.position.y',
                  f'{W.COM_STATE}.twist.twist.linear.x'],
    W.TORSO_TILT: [f'{W.TORSO_TILT}.data'],
    W.CMD_VEL: [f'{W.CMD_VEL}.linear.x'],
    W.PUSH: [f'{W.PUSH}.wrench.force.x', f'{W.PUSH}.wrench.force.y', f'{W.PUSH}.wrench.force.z'],
    W.GT_TORSO: [f'{W.GT_TORSO}.pose.pose.position.x', f'{W.GT_TORSO}.pose.pose.position.y'],
    W.GT_COM: [f'{W.GT_COM}.point.y'],
    W.GT_COM_VELOCITY: [f'{W.GT_COM_VELOCITY}.vector.x'],
    W.GT_FALLEN: [f'{W.GT_FALLEN}.data'],
}


def load(bag: str | Path) -> dict:
    """name -> Series for every WANTED field present in the bag."""
    with open_bag(bag) as reader:
        present = topics_of(reader)
    paths = [p for topic, ps in WANTED.items() if topic in present for p in ps]
    if not any(t in present for t in (W.SUPPORT_FOOT, W.LIPM, W.COM_STATE, W.GT_TORSO)):
        raise AnalyzeError(f'{bag}: no walking topics ({W.SUPPORT_FOOT}, {W.LIPM}, {W.COM_STATE}, '
                           f'{W.GT_TORSO}); has: {", ".join(sorted(present))}')
    return {s.name: s for s in read_series(bag, paths, skip_empty=True)}


def parse_push_duration(frame_id: str) -> float:
    """Duration [s] from a /sim/push frame_id ``body@duration_s``; NaN = until the next message."""
    _body, _, dur = frame_id.strip().partition('@')
    try:
        value = float(dur)
    except ValueError:
        return float('nan')
    return value if np.isfinite(value) and value > 0 else float('nan')


def push_durations(bag: str | Path) -> np.ndarray:
    """Per /sim/push message (bag order) the duration from its frame_id."""
    with open_bag(bag) as reader:
        return np.array([parse_push_duration(m.header.frame_id) for _t, _ts, m in iter_messages(reader, [W.PUSH])])


def _get(data: dict, name: str):
    s = data.get(name)
    return (s.t_s, s.values) if s is not None else (None, None)


def analyze(bag: str | Path, out_dir: str | Path, *, push_threshold_n: float = 1.0,
            before_s: float = 2.0, after_s: float = 4.0) -> dict:
    """Write the figures and summary.json into ``out_dir``; returns the summary."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    d = load(bag)
    t_all = [s.t_s[0] for s in d.values() if len(s.t_s)]
    t0 = min(t_all) if t_all else 0.0
    t1 = max(s.t_s[-1] for s in d.values() if len(s.t_s)) if t_all else 0.0
    summary: dict = {'bag': str(bag), 'duration_s': float(t1 - t0), 'figures': [], 'missing': []}

    t_sup, sup = _get(d, '/walk/support_foot.data')
    if t_sup is None:
        t_sup, sup = _get(d, _lipm('support'))
    phases = A.support_phases(t_sup, sup) if t_sup is not None else []
    switches = [p.t_start for p in phases[1:]]
    summary['step_count'] = A.step_count(phases)
    summary['phases'] = A.phase_stats(phases)

    pushes: list[A.Push] = []
    if f'{W.PUSH}.wrench.force.x' in d:
        tp = d[f'{W.PUSH}.wrench.force.x'].t_s
        f = np.column_stack([d[f'{W.PUSH}.wrench.force.{a}'].values for a in 'xyz'])
        pushes = A.find_pushes(tp, f, push_threshold_n, push_durations(bag))
    summary['pushes'] = [{'t_s': p.t_start - t0, 'duration_s': p.t_end - p.t_start, 'impulse_Ns': list(p.impulse),
                          'peak_N': p.peak_n, 'direction': p.direction,
                          'phase_durations': A.phases_around(phases, p.t_start)} for p in pushes]

    t_f, fallen = _get(d, f'{W.GT_FALLEN}.data')
    summary['falls_t_s'] = [x - t0 for x in A.falls(t_f, fallen)] if t_f is not None else []
    t_x, gx = _get(d, f'{W.GT_TORSO}.pose.pose.position.x')
    if t_x is not None:
        summary['mean_speed'] = A.mean_speed(t_x, gx, d[f'{W.GT_TORSO}.pose.pose.position.y'].values)

    def s(name, label, unit, mask_center=None):
        t, v = _get(d, name)
        if t is None:
            summary['missing'].append(name)
            return None
        if mask_center is not None:
            m = A.window(t, mask_center, before_s, after_s)
            t, v = t[m], v[m]
        return series_of(label, t, v, unit)

    def force(axis: int, label: str, center=None):
        if not pushes:
            return s(f'{W.PUSH}.wrench.force.{"xyz"[axis]}', label, 'N', center)
        lo, hi = (center - before_s, center + after_s) if center is not None else (t0, t1)
        t, f = A.push_profile(pushes, axis, lo, hi)
        return series_of(label, t, f, 'N')

    def fig(name, panels, title, center=None, marks=()):
        panels = [[x for x in p if x is not None and len(x.t_s)] for p in panels]
        if not any(panels):
            return
        plot_panels(panels, out_dir / name, title=title, t0=t0, vlines=marks)
        summary['figures'].append(name)

    marks = [p.t_start for p in pushes]
    lat = next((p for p in pushes if p.direction == 'lateral'), None)
    c = lat.t_start if lat else None
    fig('fig_8_4_lateral_push.png',
        [[s(f'{W.COM_STATE}.pose.pose.position.y', 'CoM y (filtered, support frame)', 'm', c),
          s(_lipm('origin_y'), 'pendulum origin y', 'm', c)],
         [s(f'{W.GT_COM}.point.y', 'CoM y (ground truth, world)', 'm', c)],
         [force(1, 'push force y', c)]],
        'Fig. 8.4: lateral pendulum motion around a lateral push', marks=marks)
    fro = next((p for p in pushes if p.direction == 'frontal'), None)
    c = fro.t_start if fro else None
    fig('fig_8_6_frontal_push.png',
        [[s(f'{W.COM_STATE}.twist.twist.linear.x', 'CoM velocity x', 'm/s', c),
          s(_lipm('s_x'), 'step length s_x', 'm', c),
          s(f'{W.COM_STATE}.pose.pose.position.y', 'CoM y (filtered)', 'm', c),
          s(_lipm('origin_y'), 'pendulum origin y', 'm', c)],
         [force(0, 'push force x', c)]],
        'Fig. 8.6: sagittal motion around a frontal push', marks=marks)
    fig('fig_8_8_speed_tracking.png',
        [[s(f'{W.COM_STATE}.twist.twist.linear.x', 'CoM velocity x', 'm/s'),
          s(f'{W.CMD_VEL}.linear.x', 'commanded velocity x', 'm/s')],
         [s(_lipm('s_x'), 'step length s_x', 'm'),
          s(f'{W.COM_STATE}.pose.pose.position.x', 'CoM x (filtered)', 'm')],
         [s(f'{W.TORSO_TILT}.data', 'additional torso tilt', 'rad')]],
        'Fig. 8.8: speed tracking by torso tilt', marks=marks)
    t_v, vx = _get(d, f'{W.COM_STATE}.twist.twist.linear.x')
    t_c, vc = _get(d, f'{W.CMD_VEL}.linear.x')
    if t_v is not None and t_c is not None:
        summary['speed_tracking'] = A.error_stats(t_v, vx, t_c, vc)
    t_p, vp = _get(d, _lipm('predicted_vx'))
    t_px, px = _get(d, f'{W.COM_STATE}.pose.pose.position.x')
    panel = [s(_lipm('predicted_vx'), 'model-predicted velocity x', 'm/s')]
    if t_px is not None:
        vmeas = A.phase_velocity(t_px, px, switches)
        panel.append(series_of('measured velocity x (d/dt filtered CoM x)', t_px, vmeas, 'm/s'))
        if t_p is not None:
            summary['prediction_vs_differentiated'] = A.error_stats(t_p, vp, t_px, vmeas)
    panel.append(s(f'{W.GT_COM_VELOCITY}.vector.x', 'CoM velocity x (ground truth)', 'm/s'))
    t_g, vg = _get(d, f'{W.GT_COM_VELOCITY}.vector.x')
    if t_p is not None and t_g is not None:
        summary['prediction_vs_ground_truth'] = A.error_stats(t_p, vp, t_g, vg)
    fig('fig_8_10_prediction.png', [panel], 'Fig. 8.10: pendulum velocity prediction vs measurement', marks=marks)
    (out_dir / 'summary.json').write_text(json.dumps(summary, indent=2, default=float), encoding='utf-8')
    return summary


def format_summary(summary: dict) -> str:
    lines = [f'bag: {summary["bag"]}', f'duration: {summary["duration_s"]:.2f} s',
             f'steps: {summary["step_count"]}']
    ph = summary['phases']
    lines.append(f'phase duration: mean {ph["mean_s"]:.3f} s, std {ph["std_s"]:.3f} s, '
                 f'min {ph["min_s"]:.3f} s, max {ph["max_s"]:.3f} s ({ph["count"]} complete phases)')
    if 'mean_speed' in summary:
        ms = summary['mean_speed']
        lines.append(f'mean speed: vx {ms["vx_mps"]:.3f} m/s, vy {ms["vy_mps"]:.3f} m/s')
    for p in summary['pushes']:
        j = p['impulse_Ns']
        lines.append(f'push at {p["t_s"]:.2f} s ({p["direction"]}): {p["duration_s"]:.3f} s, peak {p["peak_N"]:.1f} N, '
                     f'impulse ({j[0]:.2f}, {j[1]:.2f}, {j[2]:.2f}) N s; phase {p["phase_durations"]["during_s"]:.3f} s '
                     f'vs median {p["phase_durations"]["median_before_s"]:.3f} s before')
    lines.append(f'falls: {len(summary["falls_t_s"])} ' + ' '.join(f'{t:.2f}s' for t in summary['falls_t_s']))
    for key in ('speed_tracking', 'prediction_vs_differentiated', 'prediction_vs_ground_truth'):
        if key in summary:
            e = summary[key]
            lines.append(f'{key}: bias {e["bias"]:.4f} m/s, rms {e["rms"]:.4f} m/s, rms ratio {e["rms_ratio"]:.3f}')
    lines.append('figures: ' + ', '.join(summary['figures']))
    if summary['missing']:
        lines.append('missing fields: ' + ', '.join(summary['missing']))
    return '\n'.join(lines)
