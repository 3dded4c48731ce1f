"""How much each stance sole turns on the floor about the vertical (in-process walk, no ROS).

The heading of a straight walk drifts when the support soles turn on the floor. For each stance
of the gait's support sole (from one support switch to the next, after ``--settle`` s) this
bench takes the simulator's yaw of that sole (MuJoCo body ``l_ankle`` / ``r_ankle``, world z
rotation) at the start and at the end of its stance: the *stance turn* [rad]. It also reports
the yaw of the new support sole relative to the old one at the switch (the *placement* [rad]).

Per run and side: mean and standard deviation of the stance turn and the placement. When the
means of the two sides cancel but the spread does not, the heading does a random walk of about
``std * sqrt(2 n)`` after ``n`` gait cycles; the final torso yaw of the run is printed too.

Usage:
  python bench/sole_slip.py --case 0.2,0,0 --seeds 0 1 2 --duration 30
  python bench/sole_slip.py --case 0.2,0,0 --overrides '{"gait.arm_swing_rad_per_m": 4.0}'
Output: bench/results/<tag>.json; table on stdout.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
from multiprocessing import Pool
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from walk_directions import lifted  # noqa: E402
from walk_sweep import RESULTS, code_info, nest  # noqa: E402

SOLE_BODIES = {1: 'l_ankle', -1: 'r_ankle'}   # Side.LEFT = +1, Side.RIGHT = -1


def _body_yaw(model, data, name: str) -> float:
    import mujoco
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    r = data.xmat[body].reshape(3, 3)
    return math.atan2(r[1, 0], r[0, 0])


def stance_turns(flat: dict, seed: int, cmd: tuple[float, float, float], duration_s: float,
                 settle_s: float) -> dict:
    """One run: stance turns and placements per side (see the module docstring)."""
    from nao_sim_bridge.sim_config import SimConfig
    from nao_sim_bridge.sim_robot import SimRobot
    from nao_walk.controller.closed_loop import WalkController
    from nao_walk.controller.walk_config import WalkConfig

    vx, vy, wz = cmd
    sim = SimRobot(SimConfig.load(noise_seed=seed))
    ctl = WalkController(WalkConfig.load(nest(lifted(flat, vx, vy, wz))))
    model, data = sim.model, sim.data
    turns: dict[int, list[float]] = {1: [], -1: []}
    placements: dict[int, list[float]] = {1: [], -1: []}
    support, yaw_at_start, fallen_s = None, None, None
    start_s = 1.0
    n = int(round((start_s + duration_s) / 0.01))
    for _ in range(n):
        s = sim.sensors
        t = s.stamp_s
        if abs(t - start_s) < 1e-6:
            ctl.walker.set_command(vx, vy, wz)
            ctl.walker.request_start()
        out = ctl.step(t, s.joint_position, s.gyro, s.accel, s.fsr)
        sim.step(out.q, out.stiffness)
        side = int(out.targets.support)
        if side != support:
            new_yaw = _body_yaw(model, data, SOLE_BODIES[side])
            if support is not None and t >= start_s + settle_s and yaw_at_start is not None:
                old_yaw = _body_yaw(model, data, SOLE_BODIES[support])
                turns[support].append(math.remainder(old_yaw - yaw_at_start, math.tau))
                placements[side].append(math.remainder(new_yaw - old_yaw, math.tau))
            support, yaw_at_start = side, new_yaw
        if sim.fallen:
            fallen_s = t
            break
    row = {'seed': seed, 'cmd': list(cmd), 'fallen_s': fallen_s,
           'torso_yaw_rad': _body_yaw(model, data, 'base_link')}
    for side, name in ((1, 'left'), (-1, 'right')):
        tr, pl = np.asarray(turns[side]), np.asarray(placements[side])
        row[name] = {'stances': int(tr.size),
                     'turn_mean_rad': float(tr.mean()) if tr.size else math.nan,
                     'turn_std_rad': float(tr.std()) if tr.size else math.nan,
                     'placement_mean_rad': float(pl.mean()) if pl.size else math.nan,
                     'placement_std_rad': float(pl.std()) if pl.size else math.nan}
    return row


def _job(task) -> dict:
    return stance_turns(*task)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--case', default='0.2,0,0', help='vx,vy,wz command [m/s, m/s, rad/s]')
    p.add_argument('--seeds', type=int, nargs='+', default=[0, 1, 2])
    p.add_argument('--duration', type=float, default=30.0, help='walking time [s]')
    p.add_argument('--settle', type=float, default=3.0, help='stances before this are skipped [s]')
    p.add_argument('--overrides', default='{}', help='JSON {"section.key": value}')
    p.add_argument('--jobs', type=int, default=2)
    p.add_argument('--tag', default=None)
    args = p.parse_args(argv)
    cmd = tuple(float(v) for v in args.case.split(','))
    if len(cmd) != 3:
        p.error('--case needs vx,vy,wz')
    flat = json.loads(args.overrides)
    tasks = [(flat, seed, cmd, args.duration, args.settle) for seed in args.seeds]
    with Pool(max(1, min(args.jobs, len(tasks)))) as pool:
        rows = pool.map(_job, tasks)
    print(f'case {args.case}; overrides {args.overrides}; {args.duration} s per seed')
    print(f'{"seed":>4} {"side":>5} {"n":>4} {"turn mean":>10} {"std":>8} '
          f'{"place mean":>10} {"std":>8} {"final yaw":>9}')
    for r in rows:
        for name in ('left', 'right'):
            d = r[name]
            print(f'{r["seed"]:>4} {name:>5} {d["stances"]:>4} {d["turn_mean_rad"]:>+10.4f} '
                  f'{d["turn_std_rad"]:>8.4f} {d["placement_mean_rad"]:>+10.4f} '
                  f'{d["placement_std_rad"]:>8.4f} {r["torso_yaw_rad"]:>+9.3f}'
                  + ('' if r['fallen_s'] is None else f'  fell at {r["fallen_s"]:.1f} s'))
    RESULTS.mkdir(parents=True, exist_ok=True)
    tag = args.tag or f'sole_slip_{os.getpid()}'
    out = RESULTS / f'{tag}.json'
    out.write_text(json.dumps({'code': code_info(), 'args': vars(args), 'rows': rows}, indent=1))
    print(f'wrote {out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
