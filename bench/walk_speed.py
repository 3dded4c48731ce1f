"""Maximum stable forward speed and speed tracking error of the in-process closed-loop walk.

For each commanded forward speed (default 0.10 .. 0.45 m/s in 0.05 steps) and noise seed, walk
``--duration`` s (default 30) with the given overrides (SimRobot from config/sim.yaml: noise on,
dead time 40 ms). The configured forward speed limit is lifted to the sweep's top speed unless
the overrides set ``gait.max_forward_speed_mps``. A speed counts as stable when no seed fell. Reported per speed: survival,
true speed (line fit of ground-truth torso x after the ramp), estimator speed, distance,
mean speed = distance / time, yaw drift. The speed tracking error (true - commanded) is
reported at ``--track`` speeds (default 0.1 0.2 0.3) from the same runs.

Usage:
  python bench/walk_speed.py --overrides '{"swing.reach_fraction": 0.9}' --seeds 0 1 2
Output: bench/results/<tag>.csv / .json; tables on stdout. Uses bench/walk_sweep.py's runner.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from walk_sweep import RESULTS, code_info, nest, run_many  # noqa: E402


MIN_PROGRESS = 0.5   # a survived run 'walks' if its true speed is >= this fraction of the command


def speed_table(rows: list[dict], speeds: list[float]) -> list[dict]:
    """Per commanded speed: survival and means over the surviving seeds."""
    out = []
    for v in speeds:
        rs = [r for r in rows if abs(r['vx'] - v) < 1e-9]
        ok = [r for r in rs if r['survived']]

        def m(name):
            vals = [r[name] for r in ok if r.get(name) is not None and not math.isnan(r[name])]
            return float(np.mean(vals)) if vals else math.nan

        falls = sorted(r['fall_time_s'] - 1.0 for r in rs if not r['survived'] and r.get('fall_time_s'))
        moving = [r for r in ok if r.get('v_true_mps', math.nan) >= MIN_PROGRESS * v]
        out.append({'vx': v, 'n': len(rs), 'survived': len(ok), 'stable': bool(rs) and len(ok) == len(rs),
                    'walking': len(moving), 'stable_walking': bool(rs) and len(moving) == len(rs),
                    'v_true_mps': m('v_true_mps'),
                    'v_true_std_mps': float(np.std([r['v_true_mps'] for r in ok])) if ok else math.nan,
                    'v_est_mps': m('v_est_mps'), 'v_mean_mps': m('v_mean_mps'), 'dist_m': m('dist_m'),
                    'abs_yaw_drift_rad': float(np.mean([abs(r['yaw_drift_rad']) for r in ok])) if ok else math.nan,
                    'mean_torso_pitch_rad': m('mean_torso_pitch_rad'),
                    'fall_after_s': falls})
    return out


def print_tables(table: list[dict], track: list[float]) -> None:
    print('\nforward speed sweep (fall_after = walking time until the fall)')
    print(f'{"cmd":>5} {"surv":>5} {"walk":>5} {"v_true":>7} {"±std":>6} {"v_est":>6} {"v_mean":>6} {"dist":>6} '
          f'{"|yaw|":>5} {"pitch":>6}  fall_after_s')
    for s in table:
        print(f'{s["vx"]:5.2f} {s["survived"]}/{s["n"]:<3} {s["walking"]}/{s["n"]:<3} {s["v_true_mps"]:7.3f} {s["v_true_std_mps"]:6.3f} '
              f'{s["v_est_mps"]:6.3f} {s["v_mean_mps"]:6.3f} {s["dist_m"]:6.2f} {s["abs_yaw_drift_rad"]:5.2f} '
              f'{s["mean_torso_pitch_rad"]:6.3f}  {",".join(f"{x:.1f}" for x in s["fall_after_s"])}')
    stable = [s['vx'] for s in table if s['stable']]
    contiguous = None
    for s in table:
        if not s['stable']:
            break
        contiguous = s['vx']
    print(f'max stable commanded speed (all seeds survive): {max(stable) if stable else None} m/s; '
          f'highest with every lower speed stable too: {contiguous} m/s')
    walking = [s['vx'] for s in table if s['stable_walking']]
    print(f'max commanded speed where every seed survives AND walks (true >= {MIN_PROGRESS:.0%} of the '
          f'command): {max(walking) if walking else None} m/s')
    if contiguous is not None:
        best = next(s for s in table if s['vx'] == contiguous)
        print(f'  true speed reached there: {best["v_true_mps"]:.3f} m/s '
              f'(max true speed over stable commands: '
              f'{max(s["v_true_mps"] for s in table if s["stable"]):.3f} m/s)')
    print('\nspeed tracking error (true - commanded; true = ground-truth torso x slope after the ramp)')
    print(f'{"cmd":>5} {"surv":>5} {"v_true":>7} {"err":>7} {"err%":>6} {"v_mean":>6} {"err_mean":>8}')
    for v in track:
        s = next((s for s in table if abs(s['vx'] - v) < 1e-9), None)
        if s is None:
            continue
        e = s['v_true_mps'] - v
        print(f'{v:5.2f} {s["survived"]}/{s["n"]:<3} {s["v_true_mps"]:7.3f} {e:+7.3f} {100 * e / v:+6.1f} '
              f'{s["v_mean_mps"]:6.3f} {s["v_mean_mps"] - v:+8.3f}')


def main(args=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--overrides', default='{}', help='JSON {"section.key": value}')
    p.add_argument('--speeds', type=float, nargs='+',
                   default=[0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.45])
    p.add_argument('--track', type=float, nargs='+', default=[0.1, 0.2, 0.3])
    p.add_argument('--seeds', type=int, nargs='+', default=[0, 1])
    p.add_argument('--duration', type=float, default=30.0, help='walking time per run [s]')
    p.add_argument('--settle', type=float, default=3.0, help='speed fit starts this long after the command [s]')
    p.add_argument('--jobs', type=int, default=2)
    p.add_argument('--tag', default=None)
    a = p.parse_args(args)
    flat = json.loads(a.overrides)
    speeds = sorted(set(round(v, 4) for v in a.speeds + a.track))
    # the engine clamps commands to gait.max_forward_speed_mps (config: the largest speed found
    # stable); lift it to the sweep's top speed or every faster run would really walk slower
    flat.setdefault('gait.max_forward_speed_mps', max(speeds))
    nest(flat)
    tag = a.tag or time.strftime('speed_%Y%m%dT%H%M%S', time.gmtime())
    info = code_info()
    print(f'overrides {json.dumps(flat, sort_keys=True)}; speeds {speeds}; seeds {a.seeds}; '
          f'{a.duration} s each; jobs={a.jobs}; load={os.getloadavg()[0]:.1f}\ncode: {info}', flush=True)
    rows = []
    for v in speeds:
        rows += run_many([flat], a.seeds, v, a.duration, jobs=a.jobs,
                         csv_path=RESULTS / f'{tag}.csv', settle_s=a.settle)
    table = speed_table(rows, speeds)
    (RESULTS / f'{tag}.json').write_text(json.dumps({'argv': sys.argv, 'code': info, 'overrides': flat, 'table': table,
                                                     'runs': rows}, indent=1))
    print_tables(table, a.track)
    return 0


if __name__ == '__main__':
    sys.exit(main())
