"""Benchmark: compute time per cycle of each controller stage, sensor→command latency through
the node graph, and the real-time factor of the whole graph in lockstep.

    .venv/bin/python bench/graph.py [--sim-s 20] [--composed] [--skip-core]

Part 1 runs the core objects the nodes wrap (StateEstimator.update, WalkingEngine.update,
WalkKinematics.solve) in-process on a walk-in-place run and times each call.
Part 2 starts sim_bridge + state_estimator + lipm_model + walking_engine + kinematics as processes (lockstep,
fresh ROS_DOMAIN_ID, localhost discovery), starts walking in place and records, in this
process, the wall receive time of every /joint_states and /joint_commands message by stamp:
latency = receive(/joint_commands stamped t_k) − receive(/joint_states stamped t_k), i.e. three
hops plus three nodes' compute, seen from a fourth process. ``--composed`` runs the four
nodes as one ``walking_controller`` process (chain handed over in process, two process hops per
cycle) instead of four processes. The load average is printed before and after: the machine is
shared, and the figures mean little without it.
"""
from __future__ import annotations

import argparse
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def stats(values) -> str:
    a = np.asarray(values) * 1e3
    return f'median {np.median(a):7.3f} ms  p99 {np.percentile(a, 99):7.3f} ms  (n={a.size})'


def core_timing(sim_s: float) -> None:
    from nao_sim_bridge.sim_robot import SimRobot
    from nao_walk.controller.closed_loop import WalkController
    from nao_walk.controller.ik_targets import SIDE_NAME, swing_matrix, torso_rpy
    sim, ctl = SimRobot(), WalkController()
    t_est, t_mod, t_eng, t_kin = [], [], [], []
    w = ctl.walker
    for _ in range(int(sim_s / 0.01)):
        s = sim.sensors
        if abs(s.stamp_s - 1.0) < 1e-6:
            ctl.walker.request_start()
        a = time.perf_counter()
        est = ctl.estimator.update(s.stamp_s, s.joint_position, s.gyro, s.accel, s.fsr,
                                   w.support, ctl._filter_origin())
        b = time.perf_counter()
        w.output = w.model.update(s.stamp_s, est.com, est.support, w.command)
        b2 = time.perf_counter()
        tg = w.engine.update(s.stamp_s, w.output)
        w.command = w.engine.gait_command()
        c = time.perf_counter()
        q = ctl.kinematics.solve(SIDE_NAME[tg.support], tg.com, swing_matrix(tg), torso_rpy(tg),
                                 tg.torso_pitch, tg.arm_swing)
        d = time.perf_counter()
        from nao_walk.controller.closed_loop import ControllerOutput
        ctl.last = ControllerOutput(q, tg.stiffness, est, tg, ctl.kinematics.last.com_error_m)
        t_est.append(b - a), t_mod.append(b2 - b), t_eng.append(c - b2), t_kin.append(d - c)
        sim.step(q, tg.stiffness)
    print(f'core compute per cycle, {sim_s:.0f} s walking in place (fell: {sim.fallen})')
    print(f'  state_estimator : {stats(t_est)}')
    print(f'  lipm_model      : {stats(t_mod)}   (3D-LIPM update, switch, prediction)')
    print(f'  walking_engine  : {stats(t_eng)}   (gait, swing foot, PI tilt)')
    print(f'  kinematics      : {stats(t_kin)}   (whole-body IK, CoM iteration)')


def cpu_s(pid: int) -> float:
    """User + system CPU time of a process so far [s] (Linux /proc)."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def graph_timing(sim_s: float, composed: bool = False, profile: bool = False) -> None:
    import rclpy
    from rclpy.parameter import Parameter
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    from std_srvs.srv import Trigger
    from trajectory_msgs.msg import JointTrajectory
    tmp = Path(tempfile.mkdtemp(prefix='bench_graph_'))
    domain = random.randint(120, 220)
    env = {k: v for k, v in os.environ.items() if k != '_ROS_WHEELS_BOOTSTRAP_COMPLETE'}
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_LOG_DIR=str(tmp / 'log'), MUJOCO_GL='egl')
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    bindir = Path(sys.executable).parent
    procs, names = [], []

    def start(name, *params):
        script = [str(bindir / name)]
        if profile:      # cProfile writes <name>.prof when the node exits on SIGINT
            script = [sys.executable, '-m', 'cProfile', '-o', str(tmp / f'{name}.prof')] + script
        args = script + ['--ros-args'] + [x for p in params for x in ('-p', p)]
        out = open(tmp / f'{name}.log', 'w')
        procs.append(subprocess.Popen(args, env=env, stdout=out, stderr=subprocess.STDOUT))
        names.append(name)

    for name in (('walking_controller',) if composed else
                 ('state_estimator', 'lipm_model', 'walking_engine', 'kinematics')):
        start(name, 'use_sim_time:=true')
    rclpy.init(domain_id=domain)
    node = rclpy.create_node('bench_graph', parameter_overrides=[Parameter('use_sim_time',
                                                                            value=True)])
    from rclpy.experimental import EventsExecutor     # spin_once only (see nodes.ros_io)
    executor = EventsExecutor()
    executor.add_node(node)
    qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                     reliability=ReliabilityPolicy.RELIABLE)
    js, cmd = {}, {}

    def key(stamp):
        return stamp.sec * 1_000_000_000 + stamp.nanosec

    node.create_subscription(JointState, '/joint_states',
                             lambda m: js.setdefault(key(m.header.stamp), time.perf_counter()), qos)
    node.create_subscription(JointTrajectory, '/joint_commands',
                             lambda m: cmd.setdefault(key(m.header.stamp), time.perf_counter()), qos)
    try:
        t_wait = time.monotonic()
        while node.count_publishers('/joint_commands') < 1 and time.monotonic() - t_wait < 120:
            executor.spin_once(timeout_sec=0.1)
        start('sim_bridge', 'startup_wait_s:=3.0')
        cli = node.create_client(Trigger, '/walk/start')
        cli.wait_for_service(timeout_sec=30)
        fut = cli.call_async(Trigger.Request())
        executor.spin_until_future_complete(fut, timeout_sec=10)
        while not js and time.monotonic() - t_wait < 60:
            executor.spin_once(timeout_sec=0.1)
        w0, s0 = time.perf_counter(), min(js)
        cpu0 = [cpu_s(p.pid) for p in procs]
        while (max(js) - s0) * 1e-9 < sim_s and time.perf_counter() - w0 < 20 * sim_s:
            executor.spin_once(timeout_sec=0.1)
        wall = time.perf_counter() - w0
        sim = (max(js) - s0) * 1e-9
        cpu = [cpu_s(p.pid) - c for p, c in zip(procs, cpu0)]
        lat = [cmd[k] - js[k] for k in js if k in cmd and cmd[k] >= js[k]]
        mode = 'one walking_controller process' if composed else 'four node processes'
        print(f'graph in lockstep ({mode}): {sim:.1f} sim s in {wall:.1f} wall s -> real-time '
              f'factor {sim / wall:.2f}')
        print(f'  sensor->command latency through the 4 nodes: {stats(lat)}')
        print(f'  cycles answered: {len(lat)} of {len(js)} sensor cycles seen')
        cycles = max(1.0, sim / 0.01)
        print('  CPU per cycle [ms] (user+system, less sensitive to load than wall time): '
              + ', '.join(f'{n} {c / cycles * 1e3:.2f}' for n, c in zip(names, cpu))
              + f', sum {sum(cpu) / cycles * 1e3:.2f}')
    finally:
        for p in procs:
            p.send_signal(signal.SIGINT)
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
        node.destroy_node()
        rclpy.shutdown()
    if profile:
        import pstats
        for prof in sorted(tmp.glob('*.prof')):
            print(f'--- profile of {prof.stem} (tottime) ---')
            pstats.Stats(str(prof)).sort_stats('tottime').print_stats(20)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--sim-s', type=float, default=20.0)
    ap.add_argument('--skip-graph', action='store_true')
    ap.add_argument('--skip-core', action='store_true')
    ap.add_argument('--composed', action='store_true',
                    help='the four nodes in one walking_controller process')
    ap.add_argument('--profile', action='store_true',
                    help='run the node processes under cProfile and print their tables')
    args = ap.parse_args()
    print(f'machine: {os.cpu_count()} cores; python {sys.version.split()[0]}; load average '
          f'{os.getloadavg()[0]:.1f}')
    if not args.skip_core:
        core_timing(args.sim_s)
    if not args.skip_graph:
        graph_timing(args.sim_s, args.composed, args.profile)
    print(f'load average after: {os.getloadavg()[0]:.1f}')


if __name__ == '__main__':
    main()
