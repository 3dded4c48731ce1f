"""``nao_bag analyze``: the thesis' evaluation figures and summary numbers from a walking bag.

Inputs (topic names/layouts from :mod:`nao_walk.interfaces.topics`; missing topics skip the parts that need them):

=========================  ==========================================  ===========================================
topic                      fields read                                 used for
=========================  ==========================================  ===========================================
/walk/support_foot         data (+1 L, -1 R, 0 both, 2 none)           phases, steps (else /walk/lipm data[support])
/walk/lipm                 data[origin_y], data[s_x], data[predicted_vx] Fig. 8.4/8.6/8.8/8.10
/walk/com_state            pose.pose.position.x/y, twist.twist.linear.x Fig. 8.4/8.6/8.8/8.10 (filtered, support frame)
/walk/torso_tilt           data [rad]                                  Fig. 8.8
/cmd_vel                   linear.x [m/s]                              Fig. 8.8, tracking error
/sim/push                  wrench.force.x/y/z [N], header.frame_id     pushes (``body@duration_s``), impulses
/sim/ground_truth/torso    pose.pose.position.x/y [m]                  mean speed
/sim/ground_truth/com      point.y [m]                                 Fig. 8.4 (world CoM)
/sim/ground_truth/com_velocity vector.x [m/s]                          Fig. 8.10 (true CoM velocity)
/sim/ground_truth/fallen   data                                        falls
=========================  ==========================================  ===========================================

Figures (PNG in ``out_dir``), positions in the *walking frame* (the first support foot's ground frame carried
on by the steps, :func:`nao_logger.analyze.walking_frame_poses`: no jump of one step length at a support switch):

* ``fig_8_4_lateral_push.png``: lateral CoM y (filtered and, in simulation, true) and pendulum origin y around the
  first lateral push (whole run if there is none), with the push force y; title from the push found.
* ``fig_8_6_frontal_push.png``: only if a frontal push exists: CoM velocity x, step length s_x, CoM x and
  origin x around it, push force x.
* ``fig_8_8_speed_tracking.png``: measured vs commanded x velocity, step length and torso tilt.
* ``fig_8_10_prediction.png``: model-predicted vs measured CoM velocity x; measured = central difference of
  the walking-frame CoM x with ``SWITCH_MASK_S`` around each support switch left out (the filter's
  re-initialisation transient), plus the true CoM velocity in simulation.

Summary: ``summary.json``. Times: *scenario time* [s], t = 0 at the scenario start (``--t0`` or, for a bag in a
``nao_scenario`` run directory, ``sim_start_s`` of its ``summary.json``; else the first /cmd_vel; else the bag
start); ``t0_s`` in the summary is that start in bag time.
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
from nao_walk.interfaces.push import PushFormatError, parse_push_frame


class AnalyzeError(ValueError):
    """The bag holds none of the walking topics."""


def _lipm(name: str) -> str:
    """Field path of a /walk/lipm record field (checked against the record's layout)."""
    if name not in LipmRecord.names():
        raise KeyError(f'/walk/lipm has no field {name!r}')
    return f'{W.LIPM}.position[{name}]'


WANTED = {
    W.SUPPORT_FOOT: ['/walk/support_foot.data'],
    W.LIPM: [_lipm(n) for n in ('support', 'origin_x', 'origin_y', 's_x', 's_y', 's_theta',
                                              'predicted_vx')],
    W.COM_STATE: [f'{W.COM_STATE}.pose.pose.position.x', f'{W.COM_STATE}.pose.pose.position.y',
                  f'{W.COM_STATE}.twist.twist.linear.x'],
    W.TORSO_TILT: [f'{W.TORSO_TILT}.data'],
    W.CMD_VEL: [f'{W.CMD_VEL}.linear.x'],
    W.CMD_VEL_STAMPED: [f'{W.CMD_VEL_STAMPED}.twist.linear.x'],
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
    """Duration [s] from a /sim/push frame_id ``body@duration_s[@axes]`` (nao_walk.interfaces.push);
    NaN = until the next message (no duration, or a frame_id that does not parse)."""
    try:
        duration = parse_push_frame(frame_id).duration_s
    except PushFormatError:
        return float('nan')
    return float(duration) if duration is not None else float('nan')


def push_durations(bag: str | Path) -> np.ndarray:
    """Per /sim/push message (bag order) the duration from its frame_id."""
    with open_bag(bag) as reader:
        return np.array([parse_push_duration(m.header.frame_id) for _t, _ts, m in iter_messages(reader, [W.PUSH])])


SOLE_SIDE = {'l_sole': W.SUPPORT_LEFT, 'r_sole': W.SUPPORT_RIGHT}


def com_frame_sides(bag: str | Path) -> np.ndarray:
    """Per /walk/com_state message the support side its ``header.frame_id`` names (+1 l_sole, -1 r_sole, 0 other)."""
    with open_bag(bag) as reader:
        return np.array([SOLE_SIDE.get(m.header.frame_id, 0) for _t, _ts, m in iter_messages(reader, [W.COM_STATE])],
                        dtype=int)


def _get(data: dict, name: str):
    s = data.get(name)
    return (s.t_s, s.values) if s is not None else (None, None)


SWITCH_MASK_S = 0.03     # measured velocity left out this close to a support switch [s]


def cmd_field(d: dict) -> str:
    """The commanded forward velocity: /cmd_vel, else /cmd_vel_stamped (the runner's timeline, stamped
    for the cycle it applies to)."""
    plain = f'{W.CMD_VEL}.linear.x'
    return plain if plain in d else f'{W.CMD_VEL_STAMPED}.twist.linear.x'


def scenario_start(bag: str | Path, d: dict, t0: float | None = None) -> tuple[float, str]:
    """(scenario start in bag time [s], where it came from); see the module doc."""
    if t0 is not None:
        return float(t0), 'given'
    summary = Path(bag).resolve().parent.parent / 'summary.json'
    if Path(bag).resolve().parent.name == 'bag' and summary.exists():
        try:
            start = json.loads(summary.read_text(encoding='utf-8')).get('sim_start_s')
        except (OSError, ValueError):
            start = None
        if start is not None:
            return float(start), str(summary)
    cmd = d.get(cmd_field(d))
    if cmd is not None and len(cmd.t_s):
        return float(cmd.t_s[0]), f'first {cmd.topic}'
    starts = [s.t_s[0] for s in d.values() if len(s.t_s)]
    return (float(min(starts)) if starts else 0.0), 'bag start'


def analyze(bag: str | Path, out_dir: str | Path, *, push_threshold_n: float = 1.0,
            before_s: float = 2.0, after_s: float = 4.0, t0_s: float | None = None) -> dict:
    """Write the figures and summary.json into ``out_dir``; returns the summary."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    d = load(bag)
    t_all = [s.t_s[0] for s in d.values() if len(s.t_s)]
    t1 = max(s.t_s[-1] for s in d.values() if len(s.t_s)) if t_all else 0.0
    t0, t0_source = scenario_start(bag, d, t0_s)
    summary: dict = {'bag': str(bag), 't0_s': t0, 't0_source': t0_source, 'duration_s': float(t1 - t0),
                     'figures': [], 'missing': []}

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
    summary['pushes'] = [{'t_s': p.t_start - t0, 'title': A.push_title(p, t0), 'duration_s': p.t_end - p.t_start, 'impulse_Ns': list(p.impulse),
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

    def fig(name, panels, title, marks=(), ylabels=None):
        keep = [(k, [x for x in p if x is not None and len(x.t_s)]) for k, p in enumerate(panels)]
        keep = [(k, p) for k, p in keep if p]
        if not keep:
            return
        labels = [ylabels[k] for k, _p in keep] if ylabels else None
        plot_panels([p for _k, p in keep], out_dir / name, title=title, t0=t0, vlines=marks, ylabels=labels)
        summary['figures'].append(name)

    # walking frame: pose of each support frame from the steps the model planned (see analyze.walking_frame_poses)
    lipm = {n: _get(d, _lipm(n)) for n in ('support', 'origin_x', 'origin_y', 's_x', 's_y',
                                                         's_theta', 'predicted_vx')}
    t_l = lipm['support'][0]
    poses = A.walking_frame_poses(t_l, lipm['support'][1], lipm['s_x'][1], lipm['s_y'][1], lipm['s_theta'][1]) \
        if t_l is not None and all(lipm[n][0] is not None for n in ('s_x', 's_y', 's_theta')) else None
    t_c, cx = _get(d, f'{W.COM_STATE}.pose.pose.position.x')
    cy = d[f'{W.COM_STATE}.pose.pose.position.y'].values if t_c is not None else None
    walk = {}
    if poses is not None and t_c is not None:
        side = com_frame_sides(bag)
        if len(side) == len(t_c):
            walk['com'] = (t_c, *A.to_walking_frame_by_side(t_l, lipm['support'][1], poses, t_c, side, cx, cy))
        else:
            walk['com'] = (t_c, *A.to_walking_frame(t_l, poses, t_c, cx, cy))
    if poses is not None and lipm['origin_y'][0] is not None:
        ox = lipm['origin_x'][1] if lipm['origin_x'][0] is not None else np.zeros_like(lipm['origin_y'][1])
        walk['origin'] = (t_l, *A.to_walking_frame(t_l, poses, t_l, ox, lipm['origin_y'][1]))

    def ws(key, axis, label, center=None):
        if key not in walk:
            return None
        t, v = walk[key][0], walk[key][1 + axis]
        if center is not None:
            m = A.window(t, center, before_s, after_s)
            t, v = t[m], v[m]
        return series_of(label, t, v, 'm')

    def gt_y(label, center=None):
        """True CoM y (world axes), shifted to the estimate's walking-frame value at the bag's first sample."""
        t, y = _get(d, f'{W.GT_COM}.point.y')
        if t is None or not len(y):
            return None
        offset = -y[0]
        if 'com' in walk:
            est0 = A.hold(walk['com'][0], walk['com'][2], t[:1])[0]
            offset += est0 if np.isfinite(est0) else 0.0
        if center is not None:
            m = A.window(t, center, before_s, after_s)
            t, y = t[m], y[m]
        return series_of(label, t, y + offset, 'm')

    marks = [p.t_start for p in pushes]
    lat = next((p for p in pushes if p.direction == 'lateral'), None)
    c = lat.t_start if lat else None
    fig('fig_8_4_lateral_push.png',
        [[ws('com', 1, 'CoM y (filtered estimate, walking frame)', c),
          ws('origin', 1, 'pendulum origin y (walking frame)', c),
          gt_y('CoM y (simulation ground truth, world axes, aligned at the start)', c)],
         [force(1, 'push force y (axes of its frame_id: world or heading)', c)]],
        'Fig. 8.4: lateral CoM and pendulum origin, ' + (A.push_title(lat, t0) if lat else 'no lateral push in this run'),
        marks=marks, ylabels=['lateral position y [m]', 'force [N]'])
    fro = next((p for p in pushes if p.direction == 'frontal'), None)
    if fro is not None:
        c = fro.t_start
        fig('fig_8_6_frontal_push.png',
            [[s(f'{W.COM_STATE}.twist.twist.linear.x', 'CoM velocity x (filtered)', 'm/s', c)],
             [s(_lipm('s_x'), 'planned step length s_x', 'm', c)],
             [ws('com', 0, 'CoM x (walking frame)', c), ws('origin', 0, 'pendulum origin x (walking frame)', c)],
             [force(0, 'push force x (axes of its frame_id: world or heading)', c)]],
            'Fig. 8.6: sagittal motion, ' + A.push_title(fro, t0), marks=marks,
            ylabels=['velocity [m/s]', 'step length [m]', 'position x [m]', 'force [N]'])
    else:
        summary['missing'].append('frontal push (fig_8_6 not drawn)')
    fig('fig_8_8_speed_tracking.png',
        [[s(f'{W.COM_STATE}.twist.twist.linear.x', 'CoM velocity x (filtered)', 'm/s'),
          s(cmd_field(d), 'commanded velocity x', 'm/s')],
         [s(_lipm('s_x'), 'planned step length s_x', 'm')],
         [s(f'{W.TORSO_TILT}.data', 'additional torso tilt', 'rad')]],
        'Fig. 8.8: speed tracking by torso tilt', marks=marks,
        ylabels=['velocity x [m/s]', 'step length [m]', 'tilt [rad]'])
    t_v, vx = _get(d, f'{W.COM_STATE}.twist.twist.linear.x')
    t_cmd, vc = _get(d, cmd_field(d))
    if t_v is not None and t_cmd is not None:
        summary['speed_tracking'] = A.error_stats(t_v, vx, t_cmd, vc)
    t_p, vp = lipm['predicted_vx']
    # like the thesis: a few steps (4 s) around the first push, else around the middle of the walk
    walking_t = t_cmd[vc > 0] if t_cmd is not None and np.any(vc > 0) else None
    zc = pushes[0].t_start if pushes else (0.5 * (walking_t[0] + walking_t[-1]) if walking_t is not None
                                           else 0.5 * (t0 + t1))
    zoom = (before_s, after_s)
    panel = [s(_lipm('predicted_vx'), 'model-predicted CoM velocity x', 'm/s', zc)]
    if 'com' in walk:
        tw, xw = walk['com'][0], walk['com'][1]
        vmeas = A.mask_switches(tw, A.phase_velocity(tw, xw), switches, SWITCH_MASK_S)
        m = A.window(tw, zc, *zoom)
        panel.append(series_of(f'measured: d/dt CoM x (walking frame, +-{SWITCH_MASK_S * 1e3:.0f} ms at switches '
                               'left out)', tw[m], vmeas[m], 'm/s'))
        if t_p is not None:
            summary['prediction_vs_differentiated'] = A.error_stats(t_p, vp, tw, vmeas)
    panel.append(s(f'{W.GT_COM_VELOCITY}.vector.x', 'CoM velocity x (simulation ground truth)', 'm/s', zc))
    t_g, vg = _get(d, f'{W.GT_COM_VELOCITY}.vector.x')
    if t_p is not None and t_g is not None:
        summary['prediction_vs_ground_truth'] = A.error_stats(t_p, vp, t_g, vg)
    fig('fig_8_10_prediction.png', [panel], 'Fig. 8.10: pendulum-model vs measured CoM velocity x, '
        f't = {zc - t0 - zoom[0]:.1f} .. {zc - t0 + zoom[1]:.1f} s',
        marks=marks, ylabels=['velocity x [m/s]'])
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
