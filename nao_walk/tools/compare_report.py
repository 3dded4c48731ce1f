"""Files of a ``nao_compare`` run: compare.md (the table), compare.json, PNGs."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

COLUMNS = [  # (key, header, format)
    ('strategy', 'strategy', '{}'),
    ('max_speed_mps', 'max stable v [m/s]', '{:.2f}'),
    ('track_err_0.1_mps', '|v err| @0.1 [m/s]', '{:.3f}'),
    ('track_err_0.2_mps', '|v err| @0.2 [m/s]', '{:.3f}'),
    ('track_err_0.3_mps', '|v err| @0.3 [m/s]', '{:.3f}'),
    ('drift_mps', 'in-place drift [m/s]', '{:.3f}'),
    ('push_0_Ns', 'push in place [N s]', '{:.1f}'),
    ('push_0.2_Ns', 'push @0.2 [N s]', '{:.1f}'),
    ('zmp_margin_median_mm', 'ZMP margin median [mm]', '{:.1f}'),
    ('zmp_margin_p5_mm', 'ZMP margin p5 [mm]', '{:.1f}'),
    ('energy_j_per_m', 'energy [J/m]', '{:.0f}'),
    ('model_us', 'model [us/cycle]', '{:.0f}'),
    ('cycle_us', 'controller [us/cycle]', '{:.0f}'),
]
BARS = ['max_speed_mps', 'drift_mps', 'push_0_Ns', 'push_0.2_Ns', 'zmp_margin_median_mm',
        'zmp_margin_p5_mm', 'energy_j_per_m', 'model_us']


def _cell(row: dict, key: str, fmt: str) -> str:
    v = row.get(key, math.nan)
    if isinstance(v, float) and not math.isfinite(v):
        fell = row.get(f'fell_{key.split("_")[2]}', 0) if key.startswith('track_err') else 0
        return f'fell ({fell})' if fell else 'n/a'
    text = fmt.format(v)
    if key.startswith('track_err'):
        fell = row.get(f'fell_{key.split("_")[2]}', 0)
        text += f' ({fell} fell)' if fell else ''
    if key == 'drift_mps' and row.get('fell_in_place'):
        text += f' ({row["fell_in_place"]} fell)'
    return text


def markdown_table(rows: list[dict]) -> str:
    present = [c for c in COLUMNS if any(c[0] in r for r in rows)]
    lines = ['| ' + ' | '.join(h for _, h, _ in present) + ' |',
             '|' + '---|' * len(present)]
    for r in rows:
        lines.append('| ' + ' | '.join(_cell(r, k, f) for k, _, f in present) + ' |')
    return '\n'.join(lines)


def _json_safe(obj):
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_safe(v) for v in obj]
    return obj


def write_report(out: Path, command: str, cfg: dict, rows: list[dict], results: dict,
                 wall_s: float) -> str:
    """Write compare.md/.json and the PNGs into ``out``; returns the markdown text."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    md = '\n'.join([
        '# nao_compare', '', f'Command: `{command}`', '',
        f'Battery: seeds {cfg["seeds"]} (pushes {cfg.get("push_seeds", cfg["seeds"])}), speeds {cfg["speeds"]} m/s for {cfg["walk_s"]} s, '
        f'pushes {cfg["impulses"]} N s (0.1 s) x {len(cfg["directions"])} directions x '
        f'{cfg["phases"]} phases, modes {cfg["push_modes"]} m/s; wall {wall_s:.0f} s.', '',
        markdown_table(rows), '',
        'Push columns: smallest over directions and seeds of the largest impulse survived at '
        'every push phase (0 = the first level fell). ZMP margin and energy: runs at '
        '0.2 m/s (mean over seeds). Compute: median per cycle on this machine.', ''])
    (out / 'compare.md').write_text(md, encoding='utf-8')
    traces = results.get('trace', [])
    slim = {k: [{kk: vv for kk, vv in r.items() if kk != 'trace'} for r in v]
            if k != 'push_passed' else v for k, v in results.items()}
    (out / 'compare.json').write_text(json.dumps(_json_safe(
        {'command': command, 'battery': cfg, 'table': rows, 'results': slim}), indent=1),
        encoding='utf-8')
    names = [r['strategy'] for r in rows]
    keys = [k for k in BARS if any(k in r for r in rows)]
    fig, axes = plt.subplots(2, math.ceil(len(keys) / 2), figsize=(3.2 * math.ceil(len(keys) / 2), 6))
    for ax, k in zip(np.ravel(axes), keys):
        vals = [r.get(k, math.nan) for r in rows]
        ax.bar(range(len(names)), [v if math.isfinite(v) else 0 for v in vals], color='C0')
        ax.set_xticks(range(len(names)), names, rotation=30, fontsize=7)
        ax.set_title(dict((c[0], c[1]) for c in COLUMNS).get(k, k), fontsize=8)
    fig.tight_layout()
    fig.savefig(out / 'compare_bars.png', dpi=100)
    plt.close(fig)
    if traces:
        fig, axes = plt.subplots(len(traces), 1, figsize=(8, 2.2 * len(traces)), sharex=True,
                                 squeeze=False)
        for ax, r in zip(axes[:, 0], traces):
            tr = r['trace']
            t = np.asarray(tr['t'])
            com, zmp = np.asarray(tr['com'], float), np.asarray(tr['zmp'], float)
            ax.plot(t, zmp[:, 1], 'r', lw=0.6, label='ZMP y (ground truth)')
            ax.plot(t, com[:, 1], 'b', label='CoM y (ground truth)')
            ax.axvline(r['case']['push_time_s'], color='k', ls=':', lw=1)
            state = 'survived' if r['survived'] else f'fell at {r["fall_time_s"]:.2f} s'
            ax.set_title(f'{r["case"]["strategy"]}: 0.7 N s push to the left in place, {state}',
                         fontsize=8)
            ax.set_ylabel('y [m]')
        axes[0, 0].legend(fontsize=7, loc='upper left')
        axes[-1, 0].set_xlabel('t [s]')
        fig.tight_layout()
        fig.savefig(out / 'compare_push_traces.png', dpi=100)
        plt.close(fig)
    return md
