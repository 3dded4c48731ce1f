#!/usr/bin/env python3
"""Soak benchmark: the full graph in lockstep for a long sim time with changing commands.

Builds a scenario (forward, turning, side steps, in place, stop and start again, a push every
``--push-every-s``), runs it through ``nao_scenario`` (bridge, four controller nodes, logger),
and samples every node process every ``--sample-s`` wall seconds from /proc: resident memory
[MB], CPU time [s] and the sim time reached (from the runner's progress lines), so the wall time
per sim cycle is the cycle time. Prints a table per node (RSS first/last, growth in MB per hour
of wall time, CPU share), the lockstep misses from the bridge log, and the falls; writes
``soak.png`` and ``soak.csv`` into the run directory.

    bench/soak.py --sim-min 60          # the issue's figure (≈ 3 h wall at 0.35x real time)
    bench/soak.py --sim-min 5           # a short check
"""
from __future__ import annotations

import argparse
import csv
import os
import re
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import yaml

from nao_walk.description.names import DCM_CYCLE_S

NODES = ('sim_bridge', 'state_estimator', 'lipm_model', 'walking_engine', 'kinematics',
         'nao_logger')
# (vx [m/s], vy [m/s], wz [rad/s]) cycled every segment; within the shipped limits
COMMANDS = ((0.15, 0.0, 0.0), (0.1, 0.0, 0.3), (0.0, 0.04, 0.0), (0.0, 0.0, 0.0),
            (0.0, -0.04, 0.0), (0.1, 0.0, -0.3), (0.2, 0.0, 0.0))
PROGRESS = re.compile(r'^\[t = +([0-9.]+) s\]')
PAGE_MB = os.sysconf('SC_PAGE_SIZE') / 1e6
TICK_S = 1.0 / os.sysconf('SC_CLK_TCK')
CYCLE_S = DCM_CYCLE_S


def scenario(sim_s: float, segment_s: float, push_every_s: float, push_ns: float) -> dict:
    """Timeline: a new command every ``segment_s`` (every 7th segment a stop, then a start)
    and a lateral push of ``push_ns`` [N s] (0.1 s) every ``push_every_s``, alternating sides."""
    timeline, t, k = [], 2.0, 0
    while t < sim_s - segment_s:
        if k % len(COMMANDS) == len(COMMANDS) - 1:
            timeline.append({'t_s': round(t, 3), 'stop': True})
        else:
            vx, vy, wz = COMMANDS[k % len(COMMANDS)]
            timeline.append({'t_s': round(t, 3),
                             'cmd_vel': {'vx_mps': vx, 'vy_mps': vy, 'wz_radps': wz}})
        t += segment_s
        k += 1
    side = ('lateral_left', 'lateral_right')
    for j, tp in enumerate(x * push_every_s for x in range(1, int(sim_s / push_every_s))):
        timeline.append({'t_s': round(tp, 3), 'push': {'force_N': push_ns / 0.1, 'duration_s': 0.1,
                                                       'direction': side[j % 2]}})
    timeline.sort(key=lambda e: e['t_s'])
    return {'name': 'soak', 'description': f'soak {sim_s:.0f} s', 'duration_s': sim_s,
            'survive_window_s': 3.0, 'timeline': timeline}


def descendants(pid: int) -> list[int]:
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        for task in Path(f'/proc/{p}/task').glob('*'):
            try:
                kids = [int(c) for c in (task / 'children').read_text().split()]
            except OSError:
                continue
            out += kids
            todo += kids
    return out


def node_of(pid: int) -> str | None:
    try:
        argv = Path(f'/proc/{pid}/cmdline').read_bytes().split(b'\0')
    except OSError:
        return None
    args = [a.decode(errors='replace') for a in argv]
    # nao_scenario starts each node as `python -c ... --ros-args -r __node:=<name>`
    names = [Path(a).name for a in args[:2]] + [a.split(':=', 1)[1] for a in args
                                                if a.startswith('__node:=')]
    return next((n for n in NODES if n in names), None)


def sample(pid: int) -> tuple[float, float] | None:
    """(RSS [MB], CPU user+system [s]) of a process."""
    try:
        stat = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
        rss = int(Path(f'/proc/{pid}/statm').read_text().split()[1]) * PAGE_MB
    except (OSError, IndexError, ValueError):
        return None
    return rss, (int(stat[11]) + int(stat[12])) * TICK_S


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--sim-min', type=float, default=60.0, help='sim minutes (default 60)')
    ap.add_argument('--segment-s', type=float, default=20.0, help='sim s per command')
    ap.add_argument('--push-every-s', type=float, default=30.0)
    ap.add_argument('--push-ns', type=float, default=0.5, help='push impulse [N s]')
    ap.add_argument('--sample-s', type=float, default=30.0, help='wall s between samples')
    ap.add_argument('--runs-dir', default='runs')
    args = ap.parse_args()
    sim_s = args.sim_min * 60.0
    tmp = Path(tempfile.mkdtemp(prefix='soak_'))
    spec = tmp / 'soak.yaml'
    spec.write_text(yaml.safe_dump(scenario(sim_s, args.segment_s, args.push_every_s,
                                            args.push_ns)))
    env = {k: v for k, v in os.environ.items() if k != '_ROS_WHEELS_BOOTSTRAP_COMPLETE'}
    env.setdefault('MUJOCO_GL', 'egl')
    cmd = [sys.executable, '-m', 'nao_walk.scenario.cli', str(spec), '--runs-dir', args.runs_dir,
           '--timeout-factor', '40']
    print(f'soak: {sim_s:.0f} sim s, machine {os.cpu_count()} cores, load '
          f'{os.getloadavg()[0]:.1f}', flush=True)
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, bufsize=1)
    lines: list[str] = []
    def read() -> None:
        for line in proc.stdout:
            lines.append(line.rstrip('\n'))

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    rows, sim_t = [], 0.0
    w0 = time.monotonic()
    next_sample = w0
    while proc.poll() is None:
        for line in reversed(lines[-20:]):
            m = PROGRESS.match(line)
            if m:
                sim_t = float(m.group(1))
                break
        now = time.monotonic()
        if now >= next_sample:
            for pid in descendants(proc.pid):
                name, s = node_of(pid), sample(pid)
                if name and s:
                    rows.append((round(now - w0, 1), sim_t, name, pid, round(s[0], 2),
                                 round(s[1], 2)))
            next_sample += args.sample_s
        time.sleep(0.5)         # the benchmark's own polling, not a control path
    reader.join(timeout=10.0)
    run_dir = Path(lines[-1].strip()) if lines else tmp
    if not run_dir.is_dir():
        run_dir = tmp
    report(run_dir, rows, lines, time.monotonic() - w0)


def report(run_dir: Path, rows: list, lines: list[str], wall_s: float) -> None:
    with open(run_dir / 'soak.csv', 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(('wall_s', 'sim_s', 'node', 'pid', 'rss_mb', 'cpu_s'))
        w.writerows(rows)
    summary = {}
    summary_path = run_dir / 'summary.json'
    if summary_path.exists():
        summary = yaml.safe_load(summary_path.read_text())
    bridge_log = run_dir / 'logs' / 'sim_bridge.log'
    misses = re.findall(r'(\d+) answered, (\d+) missed', bridge_log.read_text()
                        if bridge_log.exists() else '')
    sims = [r[1] for r in rows]
    print(f'\nwall {wall_s:.0f} s, sim {max(sims, default=0):.0f} s '
          f'(real-time factor {max(sims, default=0) / max(wall_s, 1e-9):.2f}); '
          f'cycle time {1e3 * wall_s / max(max(sims, default=0) / CYCLE_S, 1):.2f} ms wall per '
          f'{1e3 * CYCLE_S:.0f} ms cycle')
    print(f'{"node":16s} {"RSS first":>10s} {"RSS last":>9s} {"MB/hour":>8s} {"CPU %":>6s} '
          f'{"CPU ms/cycle first/last window":>31s}')
    for node in NODES:
        r = [x for x in rows if x[2] == node]
        if len(r) < 2:
            continue
        hours = (r[-1][0] - r[0][0]) / 3600.0
        # growth from the second sample on: the first one catches the start-up
        base = r[1] if len(r) > 2 else r[0]
        growth = (r[-1][4] - base[4]) / max((r[-1][0] - base[0]) / 3600.0, 1e-9)
        cpu = 100.0 * (r[-1][5] - r[0][5]) / max(hours * 3600.0, 1e-9)
        per_cycle = cpu_per_cycle_ms(r)
        first, last = (per_cycle[0][1], per_cycle[-1][1]) if per_cycle else (float('nan'),) * 2
        print(f'{node:16s} {r[0][4]:10.1f} {r[-1][4]:9.1f} {growth:8.1f} {cpu:6.1f} '
              f'{first:15.2f} / {last:.2f}')
    if misses:
        answered, missed = misses[-1]
        print(f'lockstep: {answered} answered, {missed} missed')
    print(f'fell: {summary.get("fell")}  pushes survived: '
          f'{sum(bool(p.get("survived")) for p in summary.get("pushes", []))}'
          f'/{len(summary.get("pushes", []))}  distance {summary.get("path_length_m")}')
    plot(run_dir, rows)
    print(run_dir)


def cpu_per_cycle_ms(r: list) -> list[tuple[float, float]]:
    """(sim time [s], CPU [ms] per 10 ms control cycle) over each sampling window of one node:
    the node's compute per cycle, which must not grow during the soak."""
    out = []
    for a, b in zip(r, r[1:]):
        cycles = (b[1] - a[1]) / CYCLE_S
        if cycles >= 100:
            out.append((b[1], 1e3 * (b[5] - a[5]) / cycles))
    return out


def plot(run_dir: Path, rows: list) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for node in NODES:
        r = [x for x in rows if x[2] == node]
        if r:
            ax[0].plot([x[1] for x in r], [x[4] for x in r], label=node)
            ax[1].plot([x[1] for x in r], [x[5] for x in r], label=node)
            per_cycle = cpu_per_cycle_ms(r)
            ax[2].plot([p[0] for p in per_cycle], [p[1] for p in per_cycle], label=node)
    ax[0].set_ylabel('RSS [MB]')
    ax[1].set_ylabel('CPU time [s]')
    ax[2].set_ylabel('CPU per cycle [ms]')
    ax[2].set_xlabel('sim time [s]')
    ax[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(run_dir / 'soak.png', dpi=90)


if __name__ == '__main__':
    main()
