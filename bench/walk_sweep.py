"""Parameter sweep of the in-process closed-loop walk (no ROS): grid or random search.

Each run: SimRobot (config/sim.yaml: noise on, dead time 40 ms; ``noise_seed`` = seed) in lockstep
with WalkController(WalkConfig.load(overrides)); the forward command ``vx`` [m/s] is given at
``start_s`` and the robot walks for ``duration`` [s] (the run stops early on a fall).

Metrics per run (ground truth = simulated torso in the world):
  survived        no fall until the end: neither the simulator's fall test (torso low or tilted)
                  nor the engine's own fall detection (gait state 'fallen': it stops walking and
                  lowers the stiffness, so the robot may stay upright without walking)
  v_true_mps      slope of a line fit of torso x over the steady window [start_s + settle_s, end]
  v_est_mps       mean of the estimator's filtered CoM velocity (support frame) over that window
  dist_m          torso x(end) - x(start_s)  (forward distance over the whole walk)
  v_mean_mps      dist_m / walked time (what a summary.json ``mean_speed_mps`` reports)
  yaw_drift_rad   torso yaw(end) - yaw(start_s) ;  y_drift_m likewise
Per setting (over seeds): survival rate, means of the above (over surviving runs for speeds).
Ranked: survival rate desc, then |v_true - vx| asc.

Usage (overrides as JSON, dotted 'section.key' names, sections as in config/walk.yaml):
  python bench/walk_sweep.py --grid '{"swing.step_height_m": [0.025, 0.03, 0.04]}' --seeds 0 1 2
  python bench/walk_sweep.py --random 20 --space '{"lipm.com_height_m": [0.25, 0.265]}' \
      --base '{"swing.step_height_m": 0.03}'
  python bench/walk_sweep.py --configs '[{}, {"swing.step_height_m": 0.03}]'
Output: bench/results/<tag>.csv (one row per run, appended as runs finish) and <tag>.json
(per-setting summary). At most --jobs worker processes (default 2).
"""
from __future__ import annotations

import argparse
import csv
import itertools
import json
import math
import os
import random
import sys
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np

RESULTS = Path(__file__).resolve().parent / 'results'
class OverrideError(ValueError):
    """An override that is not ``section.key`` or that the walking configuration rejects."""


def nest(flat: dict) -> dict:
    """{'swing.step_height_m': 0.03} -> {'swing': {'step_height_m': 0.03}}, checked by the one
    configuration loader (:meth:`WalkConfig.load` rejects unknown sections and keys)."""
    from nao_walk.controller.walk_config import WalkConfig, WalkConfigError
    out: dict = {}
    for key, value in flat.items():
        if '.' not in key:
            raise OverrideError(f'override {key!r} is not "section.key"')
        sec, name = key.split('.', 1)
        out.setdefault(sec, {})[name] = value
    try:
        WalkConfig.load(out)
    except WalkConfigError as exc:
        raise OverrideError(str(exc)) from exc
    return out


def code_info() -> dict:
    """Which walking code was benchmarked: package root, git HEAD and dirty files if a repo."""
    import subprocess
    import nao_walk
    root = Path(nao_walk.__file__).resolve().parent.parent
    info = {'code_root': str(root)}
    try:
        head = subprocess.run(['git', '-C', str(root), 'rev-parse', '--short', 'HEAD'],
                              capture_output=True, text=True, timeout=10)
        if head.returncode == 0:
            info['git_head'] = head.stdout.strip()
            dirty = subprocess.run(['git', '-C', str(root), 'status', '--porcelain', '--untracked-files=no'],
                                   capture_output=True, text=True, timeout=10).stdout.split('\n')
            info['git_dirty'] = [ln[3:] for ln in dirty if ln.strip()]
    except (OSError, subprocess.SubprocessError):
        pass
    return info


def flat_key(flat: dict) -> str:
    return json.dumps(flat, sort_keys=True)


def run_walk(flat: dict, seed: int, vx: float, duration_s: float, *, start_s: float = 1.0,
             settle_s: float = 3.0, pushes: list | None = None, after_push_s: float | None = None,
             sim_overrides: dict | None = None, vy: float = 0.0, wz: float = 0.0) -> dict:
    """One closed-loop run; returns the metrics described in the module docstring
    (``vy`` [m/s], ``wz`` [rad/s]: lateral and yaw command given with ``vx``; then also
    ``v_true_y_mps`` and ``yaw_rate_radps``, line fits of torso y and yaw).

    ``pushes``: list of (time_s, (fx, fy, fz) [N], duration_s) applied at the torso; with
    ``after_push_s`` the run ends that long after the last push (survival window)."""
    from nao_sim_bridge.sim_robot import SimRobot
    from nao_sim_bridge.sim_config import SimConfig
    from nao_walk.controller.closed_loop import RunLog, WalkController, run
    from nao_walk.controller.walk_config import WalkConfig

    t0 = time.perf_counter()
    sim = SimRobot(SimConfig.load(noise_seed=int(seed), **(sim_overrides or {})))
    ctl = WalkController(WalkConfig.load(nest(flat)))
    pending = sorted(pushes or [], key=lambda p: p[0])
    state = {'started': False}

    class _Stop(Exception):
        pass

    def schedule(t, sim_, ctl_):
        if not state['started'] and t >= start_s - 1e-9:
            ctl_.walker.set_command(vx, vy, wz)
            ctl_.walker.request_start()
            state['started'] = True
        while pending and t >= pending[0][0] - 1e-9:
            _, force, dur = pending.pop(0)
            sim_.push(force, duration_s=dur)
        if sim_.fallen or (ctl_.last is not None and ctl_.last.targets.state.value == 'fallen'):
            raise _Stop

    end = start_s + duration_s
    if pushes and after_push_s is not None:
        end = min(end, max(p[0] for p in pushes) + after_push_s)
    log = RunLog()
    try:
        run(sim, ctl, end, schedule, log)
    except _Stop:
        pass
    t = np.asarray(log.t)
    tor = np.asarray(log.torso)
    est = np.asarray(log.com_est)
    i0 = int(np.searchsorted(t, start_s))
    w = t >= start_s + settle_s
    yaw = np.unwrap(tor[:, 3])
    states = list(log.state)
    engine_fall = next((t[i] for i, st in enumerate(states) if st == 'fallen'), None)
    res = {'seed': int(seed), 'vx': float(vx), 'duration_s': float(duration_s),
           'survived': not log.fallen and engine_fall is None,
           'fall_time_s': log.fall_time_s if log.fallen else engine_fall,
           'sim_fallen': bool(log.fallen),
           'engine_fall_s': None if engine_fall is None else float(engine_fall),
           'engine_state_end': states[-1] if states else None,
           't_end_s': float(t[-1]), 'wall_s': round(time.perf_counter() - t0, 2)}
    walked = float(t[-1] - t[i0])
    res['dist_m'] = float(tor[-1, 0] - tor[i0, 0])
    res['v_mean_mps'] = res['dist_m'] / walked if walked > 0 else math.nan
    if w.sum() > 50:
        res['v_true_mps'] = float(np.polyfit(t[w], tor[w, 0], 1)[0])
        res['v_true_y_mps'] = float(np.polyfit(t[w], tor[w, 1], 1)[0])
        res['yaw_rate_radps'] = float(np.polyfit(t[w], yaw[w], 1)[0])
        res['v_est_mps'] = float(np.nanmean(est[w, 2]))
    else:
        res['v_true_mps'] = res['v_est_mps'] = math.nan
        res['v_true_y_mps'] = res['yaw_rate_radps'] = math.nan
    res['yaw_drift_rad'] = float(yaw[-1] - yaw[i0])
    res['y_drift_m'] = float(tor[-1, 1] - tor[i0, 1])
    res['mean_torso_pitch_rad'] = float(np.mean(np.asarray(log.torso_pitch)[w])) if w.sum() else math.nan
    return res


def _job(args):
    flat, seed, vx, dur, kw = args
    try:
        r = run_walk(flat, seed, vx, dur, **kw)
    except Exception as exc:  # a broken setting must not kill the sweep
        r = {'seed': seed, 'vx': vx, 'duration_s': dur, 'survived': False,
             'error': f'{type(exc).__name__}: {exc}'}
    r['overrides'] = flat_key(flat)
    return r


def run_many(settings: list[dict], seeds, vx: float, duration_s: float, *, jobs: int = 2,
             csv_path: Path | None = None, verbose: bool = True, **kw) -> list[dict]:
    """All (setting, seed) runs, at most ``jobs`` processes; rows appended to ``csv_path``."""
    tasks = [(s, sd, vx, duration_s, kw) for s in settings for sd in seeds]
    rows = []
    fields = ['overrides', 'seed', 'vx', 'duration_s', 'survived', 'fall_time_s', 'sim_fallen',
              'engine_fall_s', 'engine_state_end', 't_end_s',
              'dist_m', 'v_mean_mps', 'v_true_mps', 'v_est_mps', 'yaw_drift_rad', 'y_drift_m',
              'mean_torso_pitch_rad', 'wall_s', 'error']
    fh = None
    if csv_path is not None:
        csv_path.parent.mkdir(parents=True, exist_ok=True)
        new = not csv_path.exists()
        fh = open(csv_path, 'a', newline='')
        wr = csv.DictWriter(fh, fieldnames=fields, extrasaction='ignore')
        if new:
            wr.writeheader()
    it = map(_job, tasks) if jobs <= 1 else None
    pool = Pool(jobs) if jobs > 1 else None
    try:
        it = pool.imap_unordered(_job, tasks) if pool else it
        for n, r in enumerate(it, 1):
            rows.append(r)
            if fh:
                wr.writerow(r)
                fh.flush()
            if verbose:
                print(f'[{n}/{len(tasks)}] {r["overrides"]} seed={r["seed"]} '
                      f'{"ok  " if r["survived"] else "FELL"} t_end={r.get("t_end_s", math.nan):.1f} '
                      f'v_true={r.get("v_true_mps", math.nan):.3f} v_est={r.get("v_est_mps", math.nan):.3f} '
                      f'dist={r.get("dist_m", math.nan):.2f} yaw={r.get("yaw_drift_rad", math.nan):+.2f} '
                      f'wall={r.get("wall_s", 0):.0f}s {r.get("error", "")}', flush=True)
    finally:
        if pool:
            pool.close()
            pool.join()
        if fh:
            fh.close()
    return rows


def summarize(rows: list[dict], vx: float) -> list[dict]:
    """Per-setting aggregates, ranked (survival desc, |v_true - vx| asc)."""
    by: dict[str, list] = {}
    for r in rows:
        by.setdefault(r['overrides'], []).append(r)
    out = []
    for key, rs in by.items():
        ok = [r for r in rs if r['survived']]
        def m(name, pool=ok):
            v = [r[name] for r in pool if r.get(name) is not None and not math.isnan(r[name])]
            return float(np.mean(v)) if v else math.nan
        s = {'overrides': key, 'n': len(rs), 'survived': len(ok),
             'survival': len(ok) / len(rs),
             'mean_t_end_s': m('t_end_s', rs),
             'v_true_mps': m('v_true_mps'), 'v_true_min_mps': min((r['v_true_mps'] for r in ok), default=math.nan),
             'v_est_mps': m('v_est_mps'), 'v_mean_mps': m('v_mean_mps'), 'dist_m': m('dist_m'),
             'abs_yaw_drift_rad': float(np.mean([abs(r['yaw_drift_rad']) for r in ok])) if ok else math.nan,
             'max_abs_yaw_drift_rad': max((abs(r['yaw_drift_rad']) for r in ok), default=math.nan),
             'mean_torso_pitch_rad': m('mean_torso_pitch_rad')}
        s['speed_err_mps'] = s['v_true_mps'] - vx
        out.append(s)
    out.sort(key=lambda s: (-s['survival'], -s['mean_t_end_s'],
                            abs(s['speed_err_mps']) if not math.isnan(s['speed_err_mps']) else 9.0))
    return out


def print_summary(summary: list[dict], top: int = 50) -> None:
    print(f'{"surv":>5} {"t_end":>6} {"v_true":>7} {"v_min":>6} {"v_est":>6} {"v_mean":>6} {"dist":>5} '
          f'{"|yaw|":>5} {"pitch":>6}  overrides')
    for s in summary[:top]:
        print(f'{s["survived"]}/{s["n"]:<3} {s["mean_t_end_s"]:6.1f} {s["v_true_mps"]:7.3f} '
              f'{s["v_true_min_mps"]:6.3f} {s["v_est_mps"]:6.3f} {s["v_mean_mps"]:6.3f} {s["dist_m"]:5.2f} '
              f'{s["abs_yaw_drift_rad"]:5.2f} {s["mean_torso_pitch_rad"]:6.3f}  {s["overrides"]}')


def build_settings(args) -> list[dict]:
    base = json.loads(args.base) if args.base else {}
    settings = []
    if args.configs:
        src = args.configs
        lst = json.loads(Path(src).read_text()) if os.path.exists(src) else json.loads(src)
        settings += [{**base, **c} for c in lst]
    if args.grid:
        grid = json.loads(args.grid)
        keys = list(grid)
        for combo in itertools.product(*(grid[k] for k in keys)):
            settings.append({**base, **dict(zip(keys, combo))})
    if args.random:
        space = json.loads(args.space)
        rng = random.Random(args.random_seed)
        for _ in range(args.random):
            s = dict(base)
            for k, v in space.items():
                s[k] = rng.choice(v) if isinstance(v[0], str) or len(v) != 2 else \
                    round(rng.uniform(v[0], v[1]), 6)
            settings.append(s)
    if not settings:
        settings = [base]
    for s in settings:
        nest(s)       # fail fast on typos
    return settings


def main(args=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--base', help='JSON dict of overrides applied to every setting')
    p.add_argument('--grid', help='JSON {"section.key": [values...]} (cartesian product)')
    p.add_argument('--random', type=int, default=0, help='number of random settings')
    p.add_argument('--space', help='JSON {"section.key": [lo, hi]} uniform (or a list of >2 choices)')
    p.add_argument('--random-seed', type=int, default=1)
    p.add_argument('--configs', help='JSON list of override dicts (or a path to one)')
    p.add_argument('--seeds', type=int, nargs='+', default=[0, 1, 2])
    p.add_argument('--vx', type=float, default=0.2)
    p.add_argument('--duration', type=float, default=20.0, help='walking time after the command [s]')
    p.add_argument('--start', type=float, default=1.0, help='command time [s]')
    p.add_argument('--settle', type=float, default=3.0, help='speed fit starts this long after the command [s]')
    p.add_argument('--jobs', type=int, default=2)
    p.add_argument('--tag', default=None, help='output name in bench/results/')
    a = p.parse_args(args)
    settings = build_settings(a)
    tag = a.tag or time.strftime('sweep_%Y%m%dT%H%M%S', time.gmtime())
    csv_path = RESULTS / f'{tag}.csv'
    info = code_info()
    print(f'{len(settings)} settings x {len(a.seeds)} seeds, vx={a.vx} m/s, {a.duration} s, '
          f'jobs={a.jobs}, load={os.getloadavg()[0]:.1f} -> {csv_path}\ncode: {info}', flush=True)
    rows = run_many(settings, a.seeds, a.vx, a.duration, jobs=a.jobs, csv_path=csv_path,
                    start_s=a.start, settle_s=a.settle)
    summary = summarize(rows, a.vx)
    (RESULTS / f'{tag}.json').write_text(json.dumps({'argv': sys.argv, 'code': info, 'vx': a.vx,
                                                     'duration_s': a.duration, 'seeds': a.seeds,
                                                     'summary': summary, 'runs': rows}, indent=1))
    print_summary(summary)
    return 0


if __name__ == '__main__':
    sys.exit(main())
