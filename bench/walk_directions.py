"""Omnidirectional walking of the in-process closed loop: backward, sideways, turning, combined,
in place (no ROS).

For each case ``vx,vy,wz`` [m/s, m/s, rad/s] and noise seed: walk ``--duration`` s (default 30)
after the command at 1 s (SimRobot from config/sim.yaml: noise on, dead time 40 ms). The
configured limits (``gait.max_backward_speed_mps``, ``max_side_speed_mps``,
``max_yaw_rate_radps``, ``max_forward_speed_mps``) are lifted to the case's command unless the
overrides set them, so the bench measures the walk, not the clamp. Survived = no fall (simulator
or engine, see bench/walk_sweep.py). Line fits after ``--settle`` s: true x / y speed [m/s]
(world axes; the robot starts facing +x) and yaw rate [rad/s]; errors against the command.
The in-place case ``0,0,0`` gives the drift speed.

Usage (a case starting with '-' needs a leading space, or argparse takes it for an option):
  python bench/walk_directions.py --cases ' -0.15,0,0' 0,0.15,0 0,-0.15,0 0,0,0.8 0.2,0,0.4 0,0,0 \
      --seeds 0 1 2 --duration 30
Output: bench/results/<tag>.json (every run); table on stdout.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from multiprocessing import Pool
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from walk_sweep import RESULTS, code_info, nest, run_walk  # noqa: E402


def lifted(flat: dict, vx: float, vy: float, wz: float) -> dict:
    """Overrides with the speed limits lifted so the case's command passes the envelope
    unchanged (unless the overrides set them).

    The envelope sums the axis ratios (nao_walk.gait.command_envelope), so a command with n
    non-zero axes needs each limit n times its component: lifting each limit only to its
    component gave r = n and scaled a combined case down by 1/n (vx 0.2 + wz 0.4 walked as
    0.1 + 0.2 before passing_limits)."""
    from nao_walk.gait.command_envelope import passing_limits
    lim = passing_limits(vx, vy, wz)
    out = dict(flat)
    out.setdefault('gait.max_forward_speed_mps', lim.forward_mps + 1e-6)
    out.setdefault('gait.max_backward_speed_mps', lim.backward_mps + 1e-6)
    out.setdefault('gait.max_side_speed_mps', lim.side_mps + 1e-6)
    out.setdefault('gait.max_yaw_rate_radps', lim.yaw_radps + 1e-6)
    return out


def _job(task) -> dict:
    flat, seed, (vx, vy, wz), duration_s, settle_s = task
    try:
        r = run_walk(lifted(flat, vx, vy, wz), seed, vx, duration_s, settle_s=settle_s, vy=vy, wz=wz)
    except Exception as exc:  # a broken setting must not kill the bench
        r = {'seed': seed, 'survived': False, 'error': f'{type(exc).__name__}: {exc}'}
    r['cmd'] = [vx, vy, wz]
    return r


def main(args=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--overrides', default='{}', help='JSON {"section.key": value}')
    p.add_argument('--cases', nargs='+', default=['-0.15,0,0', '0,0.15,0', '0,-0.15,0', '0,0,0'],
                   help="commands 'vx,vy,wz' [m/s, m/s, rad/s]; write ' -0.15,0,0' for a negative vx")
    p.add_argument('--seeds', type=int, nargs='+', default=[0, 1])
    p.add_argument('--duration', type=float, default=30.0)
    p.add_argument('--settle', type=float, default=3.0)
    p.add_argument('--jobs', type=int, default=2)
    p.add_argument('--tag', default=None)
    a = p.parse_args(args)
    flat = json.loads(a.overrides)
    nest(flat)
    cases = [tuple(float(v) for v in c.strip().split(',')) for c in a.cases]
    tag = a.tag or time.strftime('directions_%Y%m%dT%H%M%S', time.gmtime())
    info = code_info()
    print(f'overrides {json.dumps(flat, sort_keys=True)}; cases {cases}; seeds {a.seeds}; '
          f'{a.duration} s; load={os.getloadavg()[0]:.1f}\ncode: {info}', flush=True)
    tasks = [(flat, s, c, a.duration, a.settle) for c in cases for s in a.seeds]
    with Pool(a.jobs) as pool:
        rows = list(pool.imap(_job, tasks))
    print(f'{"cmd":>16} {"seed":>4} {"surv":>5} {"fall_s":>6} {"vx":>7} {"vy":>7} {"wz":>7} '
          f'{"err_vx":>7} {"err_vy":>7} {"wz/cmd":>6}')
    for r in rows:
        vx, vy, wz = r['cmd']
        tx, ty, tw = (r.get(k, math.nan) for k in ('v_true_mps', 'v_true_y_mps', 'yaw_rate_radps'))
        fall = r.get('fall_time_s')
        print(f'{",".join(f"{v:g}" for v in r["cmd"]):>16} {r["seed"]:4d} {r["survived"]!s:>5} '
              f'{(fall - 1.0) if fall else math.nan:6.1f} {tx:+7.3f} {ty:+7.3f} {tw:+7.3f} '
              f'{tx - vx:+7.3f} {ty - vy:+7.3f} {tw / wz if wz else math.nan:6.2f}'
              + (f'  {r["error"]}' if r.get('error') else ''))
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / f'{tag}.json').write_text(json.dumps({'argv': sys.argv, 'code': info, 'rows': rows},
                                                    indent=1, default=str))
    return 0


if __name__ == '__main__':
    sys.exit(main())
