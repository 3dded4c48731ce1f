"""``nao_compare``: every walking strategy on the same battery, one table.

Strategies (:mod:`nao_walk.strategies`): lipm, lipm_alternative, preview, open_loop, each with
its own walk.yaml overrides (preview: ``config/preview.yaml`` ``walk_overrides``; the others as
shipped), plus the variant rows of :data:`VARIANTS` (lipm_alternative_filtered). The battery per strategy and noise seed (cases of :mod:`nao_walk.tools.compare_cases`,
in process with SimRobot -- what the node graph computes):

- forward speeds (default 0.1 .. 0.4 m/s): max stable speed = the largest speed such that it
  and every slower one walked ``--walk-s`` on every seed; tracking error |v - v_cmd| at 0.1,
  0.2, 0.3 m/s (mean over seeds, only runs that survived);
- in place ``--walk-s``: drift = torso displacement / time [m/s];
- pushes of 0.1 s at the torso, 4 directions x ``--phases`` push times spread over one gait
  cycle (0.6 s), in place and at 0.2 m/s: impulse ladder ``--impulses`` [N s]; a (mode,
  direction, seed) passes a level if every phase survives it; reported: the smallest over
  directions and seeds of the largest level passed (0 = none);
- ZMP margin (median, 5th percentile over the cycles) and energy per metre of the 0.2 m/s runs
  (mean over seeds; a strategy that fell at 0.2 m/s: its max stable speed, else in place); compute per cycle (median walking-model update and whole controller [us]).

Output: ``<runs-dir>/<UTC>_compare/`` with compare.md (table + command), compare.json (config,
every case's metrics, table) and PNGs (bar charts of the table; CoM/ZMP traces of one lateral
push per strategy); progress on stderr, the table and finally the run directory on stdout.
``--jobs N``: N local processes; ``--ray ADDRESS|auto|local``: the same cases as Ray tasks
(results identical for identical seeds; the timing fields differ). ``--quick``: a reduced
battery (1 seed, one speed, one push) for tests.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from nao_walk.strategies import STRATEGIES
from nao_walk.tools.compare_cases import Case, run_case
from nao_walk.tools.compare_report import write_report

# rows beyond the four strategies: (walking model, walk.yaml overrides)
VARIANTS = {
    # thesis 8.4 made to survive our noise: the x fit over a whole phase (30 samples, 0.3 s)
    # instead of the shipped 12
    'lipm_alternative_filtered': ('lipm_alternative', (('lipm_model', 'alternative_window', 30),)),
}
ROWS = tuple(STRATEGIES) + tuple(VARIANTS)
DIRECTIONS = {'left': (0.0, 1.0), 'right': (0.0, -1.0), 'front': (-1.0, 0.0), 'back': (1.0, 0.0)}
GAIT_CYCLE_S = 0.6


def strategy_overrides(name: str) -> tuple:
    """walk.yaml overrides a strategy (or variant) runs with, as ((section, key, value), ...)."""
    if name in VARIANTS:
        return VARIANTS[name][1]
    if name != 'preview':
        return ()
    from nao_walk.description.resources import load_config
    ov = load_config('preview').get('walk_overrides') or {}
    return tuple((s, k, v) for s, d in sorted(ov.items()) for k, v in sorted(d.items()))


def _base(name: str) -> str:
    return VARIANTS[name][0] if name in VARIANTS else name


def battery_config(args: argparse.Namespace) -> dict:
    if args.quick:
        return {'seeds': [0], 'push_seeds': [0], 'speeds': [0.15], 'in_place': False,
                'walk_s': 2.0, 'settle_s': 1.0, 'phases': 1, 'directions': ['left'],
                'push_modes': [0.0], 'impulses': [0.5], 'push_at_s': 2.5, 'after_push_s': 1.0}
    return {'seeds': list(args.seeds), 'push_seeds': list(args.push_seeds or args.seeds),
            'speeds': list(args.speeds), 'walk_s': args.walk_s,
            'in_place': True, 'settle_s': 3.0, 'phases': args.phases,
            'directions': list(DIRECTIONS), 'push_modes': [0.0, 0.2],
            'impulses': list(args.impulses), 'push_at_s': 4.0, 'after_push_s': 2.5}


def walk_cases(cfg: dict, strategies: list[str]) -> list[Case]:
    cases = []
    for s in strategies:
        ov = strategy_overrides(s)
        for seed in cfg['seeds']:
            for vx in ([0.0] if cfg['in_place'] else []) + list(cfg['speeds']):
                cases.append(Case(s, 'walk', seed, vx, cfg['walk_s'], settle_s=cfg['settle_s'],
                                  walk_overrides=ov, base=_base(s)))
    return cases


def push_cases(cfg: dict, strategies: list[str], impulse: float, alive: set) -> list[Case]:
    """Cases of one ladder level for the (strategy, mode, direction, seed) still in ``alive``."""
    cases = []
    for s in strategies:
        ov = strategy_overrides(s)
        for vx in cfg['push_modes']:
            for d in cfg['directions']:
                for seed in cfg['push_seeds']:
                    if (s, vx, d, seed) not in alive:
                        continue
                    for k in range(cfg['phases']):
                        t_push = cfg['push_at_s'] + k * GAIT_CYCLE_S / cfg['phases']
                        f = impulse / 0.1
                        cases.append(Case(s, 'push', seed, vx, 30.0, push_time_s=round(t_push, 4),
                                          push_n=(f * DIRECTIONS[d][0], f * DIRECTIONS[d][1], 0.0),
                                          after_push_s=cfg['after_push_s'], walk_overrides=ov,
                                          tag=f'{d}:{impulse:g}', base=_base(s)))
    return cases


def trace_cases(strategies: list[str]) -> list[Case]:
    """One lateral push (0.7 N s to the left, in place) per strategy, with traces."""
    return [Case(s, 'push', 0, 0.0, 30.0, push_time_s=4.0, push_n=(0.0, 7.0, 0.0),
                 after_push_s=2.0, walk_overrides=strategy_overrides(s), tag='trace',
                 base=_base(s))
            for s in strategies]


class Runner:
    """Runs cases in order: in process, on a local process pool, or as Ray tasks."""

    def __init__(self, jobs: int = 1, ray_address: str | None = None) -> None:
        self.jobs, self.ray = max(1, int(jobs)), None
        self.pool = None
        if ray_address:
            import ray
            if ray_address == 'local':
                ray.init(num_cpus=self.jobs, include_dashboard=False, log_to_driver=False)
            else:
                ray.init(address=ray_address, log_to_driver=False)
            self.ray = ray
            self._remote = ray.remote(run_case)
        elif self.jobs > 1:
            import multiprocessing
            self.pool = multiprocessing.get_context('spawn').Pool(self.jobs)

    def run(self, cases: list[Case], label: str, trace: bool = False) -> list[dict]:
        if not cases:
            return []
        t0 = time.perf_counter()
        args = [(c, trace) for c in cases]
        if self.ray is not None:
            refs = [self._remote.remote(c, trace) for c in cases]
            out = []
            for i, r in enumerate(refs):
                out.append(self.ray.get(r))
                _progress(label, i + 1, len(cases), t0)
            return out
        if self.pool is not None:
            out = []
            for i, r in enumerate(self.pool.imap(_run_star, args)):
                out.append(r)
                _progress(label, i + 1, len(cases), t0)
            return out
        out = []
        for i, a in enumerate(args):
            out.append(_run_star(a))
            _progress(label, i + 1, len(cases), t0)
        return out

    def close(self) -> None:
        if self.pool is not None:
            self.pool.close()
            self.pool.join()
        if self.ray is not None:
            self.ray.shutdown()


def _run_star(a: tuple) -> dict:
    return run_case(*a)


def _progress(label: str, i: int, n: int, t0: float) -> None:
    print(f'[nao_compare] {label}: {i}/{n} cases, {time.perf_counter() - t0:.0f} s',
          file=sys.stderr, flush=True)


def run_battery(cfg: dict, strategies: list[str], runner: Runner,
                partial: Path | None = None) -> dict:
    """All cases of the battery; returns {'walk': [...], 'push': [...], 'trace': [...]}. With
    ``partial``, the results so far are written there after each stage (a crash keeps them)."""
    def save(**stage) -> None:
        if partial is not None:
            partial.write_text(json.dumps(stage, default=str), encoding='utf-8')

    walk = runner.run(walk_cases(cfg, strategies), 'walk')
    save(walk=walk)
    alive = {(s, vx, d, seed) for s in strategies for vx in cfg['push_modes']
             for d in cfg['directions'] for seed in cfg['push_seeds']}
    pushes, passed = [], {}
    for level in cfg['impulses']:
        res = runner.run(push_cases(cfg, strategies, level, alive), f'push {level:g} N s')
        pushes += res
        by = {}
        for r in res:
            c = r['case']
            k = (c['strategy'], c['vx'], c['tag'].split(':')[0], c['seed'])
            by[k] = by.get(k, True) and r['survived']
        for k, ok in by.items():
            if ok:
                passed[k] = level
            else:
                alive.discard(k)
        save(walk=walk, push=pushes)
        if not alive:
            break
    trace = [] if cfg.get('no_trace') else runner.run(trace_cases(strategies), 'trace', trace=True)
    return {'walk': walk, 'push': pushes, 'push_passed': [[*k, v] for k, v in passed.items()],
            'trace': trace}


def _mean(vals) -> float:
    vals = [v for v in vals if v is not None and math.isfinite(v)]
    return float(np.mean(vals)) if vals else math.nan


def table(cfg: dict, strategies: list[str], results: dict) -> list[dict]:
    """One row per strategy (module docstring for the columns)."""
    rows = []
    passed = {tuple(p[:4]): p[4] for p in results['push_passed']}
    for s in strategies:
        walk = [r for r in results['walk'] if r['case']['strategy'] == s]
        by_v = {}
        for r in walk:
            by_v.setdefault(r['case']['vx'], []).append(r)
        max_v = 0.0
        for v in sorted(k for k in by_v if k > 0):
            if all(r['survived'] for r in by_v[v]):
                max_v = v
            else:
                break
        row = {'strategy': s, 'max_speed_mps': max_v}
        for v in (0.1, 0.2, 0.3):
            rs = by_v.get(v, [])
            ok = [abs(r['v_true_mps'] - v) for r in rs if r['survived']]
            row[f'track_err_{v:g}_mps'] = _mean(ok) if rs else math.nan
            row[f'fell_{v:g}'] = sum(not r['survived'] for r in rs)
        inplace = by_v.get(0.0, [])
        row['drift_mps'] = _mean([r['drift_mps'] for r in inplace if r['survived']])
        row['fell_in_place'] = sum(not r['survived'] for r in inplace)
        for vx in cfg['push_modes']:
            levels = [passed.get((s, vx, d, seed), 0.0) for d in cfg['directions']
                      for seed in cfg['push_seeds']]
            row[f'push_{vx:g}_Ns'] = float(min(levels)) if levels else math.nan
        # margin and energy of the 0.2 m/s runs; if one fell there, of the fastest speed that
        # every seed walked (falls would count their last, tipping cycles)
        ref_v = 0.2 if all(r['survived'] for r in by_v.get(0.2, [{'survived': False}])) \
            else (max_v if max_v > 0 else 0.0)
        ref = by_v.get(ref_v, [])
        row['margin_ref_vx'] = ref[0]['case']['vx'] if ref else math.nan
        row['zmp_margin_median_mm'] = 1e3 * _mean([r['zmp_margin_median_m'] for r in ref])
        row['zmp_margin_p5_mm'] = 1e3 * _mean([r['zmp_margin_p5_m'] for r in ref])
        row['energy_j_per_m'] = _mean([r['energy_j_per_m'] for r in ref])
        allr = walk + [r for r in results['push'] if r['case']['strategy'] == s]
        row['model_us'] = float(np.median([r['compute_model_us'] for r in allr]))
        row['cycle_us'] = float(np.median([r['compute_cycle_us'] for r in allr]))
        rows.append(row)
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='nao_compare', description=__doc__.splitlines()[0])
    ap.add_argument('--quick', action='store_true', help='reduced battery (tests)')
    ap.add_argument('--strategies', nargs='+', default=list(ROWS), choices=ROWS)
    ap.add_argument('--seeds', nargs='+', type=int, default=[0, 1])
    ap.add_argument('--push-seeds', nargs='+', type=int, default=None,
                    help='seeds of the push ladder (default: --seeds)')
    ap.add_argument('--speeds', nargs='+', type=float,
                    default=[0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4])
    ap.add_argument('--walk-s', type=float, default=10.0, help='walking time per run [s]')
    ap.add_argument('--phases', type=int, default=8, help='push times per gait cycle')
    ap.add_argument('--impulses', nargs='+', type=float, default=[0.5, 1.0, 1.5, 2.0, 3.0],
                    help='push impulse ladder [N s] (0.1 s pushes)')
    ap.add_argument('--no-trace', action='store_true', help='skip the push-trace PNG runs')
    ap.add_argument('--jobs', type=int, default=1)
    ap.add_argument('--ray', default=None, metavar='ADDRESS',
                    help="Ray cluster address, 'auto', or 'local' (start a local instance)")
    ap.add_argument('--runs-dir', default='runs')
    args = ap.parse_args(argv)
    cfg = battery_config(args)
    cfg['no_trace'] = bool(args.no_trace)
    stamp = datetime.now(timezone.utc).strftime('%Y%m%dT%H%M%SZ')
    out = Path(args.runs_dir) / f'{stamp}_compare'
    out.mkdir(parents=True, exist_ok=True)
    runner = Runner(args.jobs, args.ray)
    t0 = time.perf_counter()
    try:
        results = run_battery(cfg, args.strategies, runner, out / 'partial.json')
    finally:
        runner.close()
    rows = table(cfg, args.strategies, results)
    command = 'nao_compare ' + ' '.join(argv if argv is not None else sys.argv[1:])
    md = write_report(out, command, cfg, rows, results, time.perf_counter() - t0)
    print(md)
    print(out)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
