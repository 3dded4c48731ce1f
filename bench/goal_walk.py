"""Goal walking benchmark: random goals walked with the path follower on footstep odometry.

Each goal (seed s of ``--seeds``, default 0..19): ``random.Random(s)`` draws the distance
U(1, 3) m, the bearing U(-pi, pi) and the final heading U(-pi, pi), relative to the robot.
In-process loop (the node graph runs at 0.07-1.3x real time on this 2-core machine, too slow for
20 goals; goals through the graph: test/test_goal_walking_graph.py and ``nao_scenario
goal_course``): SimRobot (config/sim.yaml: noise on with
``noise_seed`` = s, dead time 40 ms, lockstep) + WalkController (the controller nodes' core) +
its footstep odometry (``WalkController.odom``, as the ``state_estimator`` node) + the goal walker's
planner and follower (config/goal.yaml). The robot stands ``--stand-s`` s, gets the goal, walks
until the follower reports arrived/aborted (or a fall or ``--max-s``), is stopped and left
``--settle-s`` s to stand.

Errors, with G the goal relative to the robot when it was given:
  position/yaw error   (ground truth) |G - T0^-1 T1| with T0, T1 the true torso ground poses at
                       goal time and at the end;
  follower error       the same with odometry poses (what the follower saw: its own error);
  odometry error       |odometry displacement - true displacement| (drift of the odometry).
Position errors are planar distances [m]; yaw errors |wrap(.)| [rad].

Usage:
  python bench/goal_walk.py                    # 20 goals in-process
  python bench/goal_walk.py --seeds 0 1 2      # a subset
Output: bench/results/goal_walk[_<tag>].json and a table on stdout.
"""
from __future__ import annotations

import argparse
import json
import math
import random
import statistics
import sys
import time
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / 'results'


def goal_for_seed(seed: int) -> tuple[float, float, float]:
    """(x, y, yaw) [m, m, rad] of the goal relative to the robot for one seed."""
    rng = random.Random(seed)
    d, bearing, yaw = rng.uniform(1.0, 3.0), rng.uniform(-math.pi, math.pi), rng.uniform(-math.pi, math.pi)
    return d * math.cos(bearing), d * math.sin(bearing), yaw


def _truth_pose(sim):
    from nao_walk.description.transforms import yaw_of_quaternion_wxyz
    from nao_walk.planning.pose2d import Pose2D
    gt = sim.ground_truth()
    return Pose2D(float(gt.torso_position[0]), float(gt.torso_position[1]),
                  yaw_of_quaternion_wxyz(gt.torso_quat_wxyz))


def errors(goal_rel, odom0, odom1, true0, true1) -> dict:
    """Ground-truth, follower and odometry errors of one goal (module docstring)."""
    from nao_walk.planning.pose2d import wrap_angle
    odom_d, true_d = odom0.relative(odom1), true0.relative(true1)
    return {'position_error_m': goal_rel.distance(true_d),
            'yaw_error_rad': abs(wrap_angle(goal_rel.yaw - true_d.yaw)),
            'follower_position_error_m': goal_rel.distance(odom_d),
            'follower_yaw_error_rad': abs(wrap_angle(goal_rel.yaw - odom_d.yaw)),
            'odometry_position_error_m': odom_d.distance(true_d),
            'odometry_yaw_error_rad': abs(wrap_angle(odom_d.yaw - true_d.yaw)),
            'true_distance_m': math.hypot(true_d.x, true_d.y)}


def run_goal_inprocess(seed: int, stand_s: float, max_s: float, settle_s: float) -> dict:
    from nao_sim_bridge.sim_config import SimConfig
    from nao_sim_bridge.sim_robot import SimRobot
    from nao_walk.controller.closed_loop import WalkController
    from nao_walk.planning.goal_config import load_goal_config
    from nao_walk.planning.legged_plan import best_plan
    from nao_walk.planning.path_follower import FollowState, PathFollower
    from nao_walk.planning.pose2d import Pose2D
    from nao_walk.planning.sampled_path import sample_plan

    cfg = load_goal_config()
    sim = SimRobot(SimConfig.load(noise_seed=int(seed)))
    ctl = WalkController()
    goal_rel = Pose2D(*goal_for_seed(seed))
    dt = sim.config.dcm_cycle_s
    follower = plan = None
    odom0 = true0 = pose = None
    t_goal = t_done = None
    state = 'stand'
    fell = False
    while True:
        s = sim.sensors
        t = s.stamp_s
        if follower is None and t >= stand_s:
            odom0, true0 = pose, _truth_pose(sim)
            goal = odom0.compose(goal_rel)
            plan = best_plan(odom0, goal, cfg.planner, cfg.limits)
            follower = PathFollower(sample_plan(plan, cfg.sampling), t, cfg.follower, cfg.limits)
            t_goal, state = t, 'walking'
        if follower is not None and state == 'walking':
            c = follower.update(pose, t)
            ctl.walker.set_command(*c.twist)
            if c.state != FollowState.WALKING:
                state, t_done = c.state.value, t
                ctl.walker.request_stop('goal ' + c.state.value)
        out = ctl.step(t, s.joint_position, s.gyro, s.accel, s.fsr)
        pose = Pose2D(*ctl.odom)
        sim.step(out.q, out.stiffness)
        if sim.fallen or out.targets.state.value == 'fallen':
            fell = True
            break
        if t_goal is not None and state == 'walking' and t - t_goal > max_s:
            state, t_done = 'timeout', t
            ctl.walker.request_stop('benchmark timeout')
        if t_done is not None and t - t_done >= settle_s:
            break
    row = {'seed': seed, 'goal': [round(v, 4) for v in (goal_rel.x, goal_rel.y, goal_rel.yaw)],
           'plan': plan.name if plan else None, 'planned_s': plan.duration_s if plan else None,
           'state': state, 'fell': fell,
           'time_s': (t_done - t_goal) if (t_done is not None and t_goal is not None) else None}
    if not fell and odom0 is not None:
        row.update(errors(goal_rel, odom0, pose, true0, _truth_pose(sim)))
    row['reached'] = (state == 'arrived' and not fell)
    return row


def summarise(rows: list[dict]) -> dict:
    ok = [r for r in rows if r['reached']]
    out = {'goals': len(rows), 'reached': len(ok), 'falls': sum(r['fell'] for r in rows)}
    for key in ('time_s', 'position_error_m', 'yaw_error_rad', 'follower_position_error_m',
                'follower_yaw_error_rad', 'odometry_position_error_m', 'odometry_yaw_error_rad'):
        vals = [r[key] for r in rows if r.get(key) is not None]
        if vals:
            out[key] = {'median': statistics.median(vals), 'worst': max(vals)}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--seeds', type=int, nargs='*', default=list(range(20)))
    ap.add_argument('--stand-s', type=float, default=1.0)
    ap.add_argument('--max-s', type=float, default=120.0)
    ap.add_argument('--settle-s', type=float, default=2.0)
    ap.add_argument('--tag', default='')
    a = ap.parse_args(argv)
    rows = []
    print(f'{"seed":>4} {"goal x,y,yaw":>22} {"plan":>20} {"state":>8} {"time":>6} {"pos":>6} '
          f'{"yaw":>6} {"f_pos":>6} {"f_yaw":>6} {"o_pos":>6} {"o_yaw":>6} {"wall":>5}')
    for seed in a.seeds:
        w0 = time.monotonic()
        r = run_goal_inprocess(seed, a.stand_s, a.max_s, a.settle_s)
        r['wall_s'] = time.monotonic() - w0
        rows.append(r)
        g = ','.join(f'{v:+.2f}' for v in r['goal'])

        def f(k):
            v = r.get(k)
            return f'{v:6.3f}' if isinstance(v, float) else f'{"-":>6}'
        print(f'{seed:4d} {g:>22} {str(r["plan"]):>20} {r["state"] + ("/FELL" if r["fell"] else ""):>8} '
              f'{f("time_s")} {f("position_error_m")} {f("yaw_error_rad")} '
              f'{f("follower_position_error_m")} {f("follower_yaw_error_rad")} '
              f'{f("odometry_position_error_m")} {f("odometry_yaw_error_rad")} {r["wall_s"]:5.0f}',
              flush=True)
    summary = summarise(rows)
    print(json.dumps(summary, indent=1))
    RESULTS.mkdir(parents=True, exist_ok=True)
    path = RESULTS / f'goal_walk{"_" + a.tag if a.tag else ""}.json'
    path.write_text(json.dumps({'summary': summary, 'rows': rows}, indent=1))
    print(path)
    return 0


if __name__ == '__main__':
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    raise SystemExit(main())
