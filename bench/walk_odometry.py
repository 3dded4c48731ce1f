"""Accuracy of the footstep odometry of the in-process closed-loop walk (no ROS).

Per case (vx, vy, wz command [m/s, m/s, rad/s]) and noise seed: walk ``--duration`` s (default
20) after the command at 1 s, with :class:`nao_walk.controller.closed_loop.WalkController`'s
footstep odometry (the same composition the state_estimator node publishes on /odom: support
sole pose composed at each support switch with the other sole's FK pose, plus the filtered CoM
in the support frame). Truth: the simulator's CoM ground projection and torso yaw.

Both are expressed relative to their pose at the command time (odom rotated into the world by
the yaw difference at that time). Reported per run: distance walked (truth), final position
error |odom - truth| [m] and as % of the distance, final yaw error [rad].

Usage:
  python bench/walk_odometry.py --cases 0.2,0,0 0.15,0,0.3 --seeds 0 1 2
  python bench/walk_odometry.py --cases 0,0,0.4 --sim-overrides '{"gyro_axes": 3}' \
      --overrides '{"odometry.yaw_gyro": true}'        # a V5/V6 yaw gyro tracks sole slip
Output: bench/results/<tag>.json; table on stdout.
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

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from walk_sweep import RESULTS, code_info, nest  # noqa: E402


def odometry_error(odom: np.ndarray, truth_xy: np.ndarray, truth_yaw: np.ndarray,
                   i0: int) -> dict:
    """Final error of ``odom`` (N x 3: x, y, yaw) against the truth (N x 2, N), both taken
    relative to sample ``i0``: ``R(yaw_t0 - yaw_o0) (p_o - p_o0)`` vs ``p_t - p_t0``."""
    dyaw = truth_yaw[i0] - odom[i0, 2]
    c, s = math.cos(dyaw), math.sin(dyaw)
    d = odom[:, :2] - odom[i0, :2]
    o = np.column_stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1]])
    tr = truth_xy - truth_xy[i0]
    dist = float(np.sum(np.linalg.norm(np.diff(tr[i0:], axis=0), axis=1)))
    err = float(np.linalg.norm(o[-1] - tr[-1]))
    yaw_o = np.unwrap(odom[:, 2]) - odom[i0, 2]
    yaw_t = np.unwrap(truth_yaw) - truth_yaw[i0]
    return {'distance_m': dist, 'net_m': float(np.linalg.norm(tr[-1])), 'pos_err_m': err,
            'pos_err_pct': 100.0 * err / dist if dist > 0 else math.nan,
            'yaw_err_rad': float(yaw_o[-1] - yaw_t[-1])}


def run_case(task) -> dict:
    flat, seed, cmd, duration_s, sim_over = task
    from nao_sim_bridge.sim_config import SimConfig
    from nao_sim_bridge.sim_robot import SimRobot
    from nao_walk.controller.closed_loop import RunLog, WalkController, run
    from nao_walk.controller.walk_config import WalkConfig

    t0 = time.perf_counter()
    sim = SimRobot(SimConfig.load(**{'noise_seed': int(seed), **sim_over}))
    ctl = WalkController(WalkConfig.load(nest(flat)))
    start_s = 1.0
    state = {'started': False}

    class _Stop(Exception):
        pass

    def schedule(t, sim_, ctl_):
        if not state['started'] and t >= start_s - 1e-9:
            ctl_.walker.set_command(*cmd)
            state['started'] = True
        if sim_.fallen:
            raise _Stop

    log = RunLog()
    try:
        run(sim, ctl, start_s + duration_s, schedule, log)
    except _Stop:
        pass
    t = np.asarray(log.t)
    i0 = int(np.searchsorted(t, start_s))
    res = odometry_error(np.asarray(log.odom), np.asarray(log.com_world)[:, :2],
                         np.asarray(log.torso)[:, 3], i0)
    res.update(seed=int(seed), cmd=list(cmd), fallen=bool(log.fallen), t_end_s=float(t[-1]),
               wall_s=round(time.perf_counter() - t0, 1))
    return res


def main(args=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--overrides', default='{}', help='JSON {"section.key": value}')
    p.add_argument('--sim-overrides', default='{}',
                   help='JSON {"key": value} for config/sim.yaml, e.g. {"gyro_axes": 3}')
    p.add_argument('--cases', nargs='+', default=['0.2,0,0', '0.15,0,0.3'],
                   help='commands vx,vy,wz [m/s, m/s, rad/s]')
    p.add_argument('--seeds', type=int, nargs='+', default=[0, 1])
    p.add_argument('--duration', type=float, default=20.0)
    p.add_argument('--jobs', type=int, default=2)
    p.add_argument('--tag', default=None)
    a = p.parse_args(args)
    flat = json.loads(a.overrides)
    nest(flat)
    cases = [tuple(float(v) for v in c.split(',')) for c in a.cases]
    tag = a.tag or time.strftime('odom_%Y%m%dT%H%M%S', time.gmtime())
    info = code_info()
    print(f'overrides {json.dumps(flat, sort_keys=True)}; sim {a.sim_overrides}; cases {cases}; seeds {a.seeds}; '
          f'{a.duration} s; load={os.getloadavg()[0]:.1f}\ncode: {info}', flush=True)
    sim_over = json.loads(a.sim_overrides)
    tasks = [(flat, s, c, a.duration, sim_over) for c in cases for s in a.seeds]
    with Pool(a.jobs) as pool:
        rows = list(pool.imap(run_case, tasks))
    print('dist = CoM path length (includes the lateral sway), net = straight-line displacement')
    print(f'{"cmd":>16} {"seed":>4} {"fell":>5} {"dist":>6} {"net":>6} {"err_m":>6} {"%dist":>6} {"%net":>6} {"yaw_err":>7}')
    for r in rows:
        print(f'{",".join(f"{v:g}" for v in r["cmd"]):>16} {r["seed"]:4d} {r["fallen"]!s:>5} '
              f'{r["distance_m"]:6.2f} {r["net_m"]:6.2f} {r["pos_err_m"]:6.3f} {r["pos_err_pct"]:6.1f} '
              f'{100 * r["pos_err_m"] / max(r["net_m"], 1e-9):6.1f} '
              f'{r["yaw_err_rad"]:+7.3f}')
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / f'{tag}.json').write_text(json.dumps({'argv': sys.argv, 'code': info, 'rows': rows},
                                                    indent=1))
    return 0


if __name__ == '__main__':
    sys.exit(main())
