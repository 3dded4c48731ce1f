"""Real-robot bridges against their fakes at the robot's rate, and the walk at the V6 cycle.

  python bench/bridges.py lola  [--duration 60]   fake_lola (real time, 12 ms) + lola_bridge +
        an echo controller (answers every /joint_states with an empty /joint_commands of the
        same stamp, like the lockstep answer of the walking graph): cycles answered within their
        12 ms cycle, sensor map -> actuator map latency at the fake (median, p99), CPU share of
        the bridge process;
  python bench/bridges.py naoqi [--duration 60]   fake_naoqi (real time, 10 ms DCM) + naoqi_bridge
        + the echo controller sending one HeadYaw point per sample: sample rate (new DCM samples
        per second on /joint_states), getListData / setAlias round trips (median, p99, from this
        process), DCM time from a sample to the arrival of its answer at the fake, CPU share;
  python bench/bridges.py walk  [--duration 20]   in-process closed-loop walk (no ROS) with the
        SimRobot at 10 ms and at 12 ms cycle, forward speeds 0.1/0.2/0.3 m/s, seeds 0 1
        (``--speeds``, ``--seeds``); pushes are not part of it (bench/walk_push.py has them).

Results: stdout and bench/results/bridges_<mode>.json. The machine load (os.getloadavg) is
recorded with every result: these numbers only mean something on an idle machine.
"""
from __future__ import annotations

import argparse
import json
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
RESULTS = HERE / 'results'
BIN = Path(sys.executable).parent


def _env(domain: int, tmp: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != '_ROS_WHEELS_BOOTSTRAP_COMPLETE'}
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_LOG_DIR=str(tmp / 'ros_log'), PYTHONUNBUFFERED='1', MUJOCO_GL='egl')
    return env


def _cpu_s(pid: int) -> float:
    """utime + stime of a process [s]."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def _pct(values, q) -> float:
    return float(np.percentile(np.asarray(values, dtype=float), q)) if len(values) else float('nan')


class EchoController:
    """rclpy node answering each /joint_states (stamp copied); ``head`` adds one HeadYaw point."""

    def __init__(self, domain: int, head: bool) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from sensor_msgs.msg import JointState
        from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
        self.rclpy = rclpy
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        self.node = rclpy.create_node('bench_echo', context=self.ctx)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)
        self.pub = self.node.create_publisher(JointTrajectory, '/joint_commands', 10)
        self.stamps: list[int] = []
        self._traj, self._point, self.head = JointTrajectory, JointTrajectoryPoint, head
        self.node.create_subscription(JointState, '/joint_states', self._on, 10)

    def _on(self, msg) -> None:
        self.stamps.append(msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec)
        out = self._traj()
        out.header.stamp = msg.header.stamp
        if self.head:
            out.joint_names = ['HeadYaw']
            out.points = [self._point(positions=[0.1 * np.sin(len(self.stamps) * 0.01)])]
        self.pub.publish(out)

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.ex.spin_once(timeout_sec=0.01)

    def close(self) -> None:
        self.ex.shutdown()
        self.node.destroy_node()
        self.rclpy.shutdown(context=self.ctx)


def bench_lola(duration_s: float) -> dict:
    tmp = Path(tempfile.mkdtemp(prefix='bench_lola_'))
    domain = random.randint(120, 220)
    env = _env(domain, tmp)
    sock, stats = tmp / 'robocup', tmp / 'stats.json'
    fake = subprocess.Popen([str(BIN / 'fake_lola'), '--socket', str(sock), '--pace', 'realtime',
                             '--stats-json', str(stats)], env=env,
                            stdout=open(tmp / 'fake.log', 'w'), stderr=subprocess.STDOUT)
    echo = EchoController(domain, head=False)
    bridge = subprocess.Popen([str(BIN / 'lola_bridge'), '--ros-args', '-p',
                               f'socket_path:={sock}'], env=env,
                              stdout=open(tmp / 'bridge.log', 'w'), stderr=subprocess.STDOUT)
    try:
        echo.spin(15.0)                              # start-up (rclpy, discovery)
        c0, t0, n0 = _cpu_s(bridge.pid), time.monotonic(), len(echo.stamps)
        echo.spin(duration_s)
        c1, t1, n1 = _cpu_s(bridge.pid), time.monotonic(), len(echo.stamps)
    finally:
        bridge.send_signal(signal.SIGINT)
        echo.spin(3.0)
        bridge.wait(timeout=30)
        fake.send_signal(signal.SIGINT)
        fake.wait(timeout=30)
        echo.close()
    s = json.loads(stats.read_text())
    lat = np.array(s['latencies_s'])
    in_time = int(np.sum(lat <= 0.012))
    return {'mode': 'lola', 'duration_s': duration_s, 'load_avg': os.getloadavg(),
            'fake_cycles': s['cycles'], 'answered': s['answered'], 'missed': s['missed'],
            'answered_in_time_fraction': in_time / max(1, s['cycles']),
            'latency_median_ms': _pct(lat, 50) * 1e3, 'latency_p99_ms': _pct(lat, 99) * 1e3,
            'joint_states_per_s': (n1 - n0) / (t1 - t0),
            'bridge_cpu_share': (c1 - c0) / (t1 - t0), 'logs': str(tmp)}


def bench_naoqi(duration_s: float) -> dict:
    import qi
    from nao_sim_bridge.naoqi import protocol as nq
    from nao_sim_bridge.naoqi.fake import FakeDcm
    tmp = Path(tempfile.mkdtemp(prefix='bench_naoqi_'))
    domain = random.randint(120, 220)
    env = _env(domain, tmp)
    port = random.randint(20000, 40000)
    url = f'tcp://127.0.0.1:{port}'
    fake = subprocess.Popen([str(BIN / 'fake_naoqi'), '--url', url], env=env,
                            stdout=open(tmp / 'fake.log', 'w'), stderr=subprocess.STDOUT)
    time.sleep(8.0)
    echo = EchoController(domain, head=True)
    bridge = subprocess.Popen([str(BIN / 'naoqi_bridge'), '--ros-args', '-p', f'url:={url}'],
                              env=env, stdout=open(tmp / 'bridge.log', 'w'),
                              stderr=subprocess.STDOUT)
    session = qi.Session()
    session.connect(url)
    mem, dcm = session.service('ALMemory'), session.service('DCM')
    dcm.createAlias(['bench', [nq.actuator_key('HeadPitch', 'position')]])
    rtt_mem, rtt_dcm = [], []
    try:
        echo.spin(15.0)
        c0, t0, n0 = _cpu_s(bridge.pid), time.monotonic(), len(echo.stamps)
        end = t0 + duration_s
        while time.monotonic() < end:
            a = time.perf_counter()
            mem.getListData(list(nq.SENSOR_KEYS))
            b = time.perf_counter()
            now = dcm.getTime(0)
            c = time.perf_counter()
            dcm.setAlias(['bench', 'ClearAll', 'time-separate', 0, [now + 20], [[0.0]]])
            d = time.perf_counter()
            rtt_mem.append(b - a)
            rtt_dcm.append(d - c)
            echo.spin(0.1)
        c1, t1 = _cpu_s(bridge.pid), time.monotonic()
        stamps = echo.stamps[n0:]
    finally:
        bridge.send_signal(signal.SIGINT)
        echo.spin(3.0)
        bridge.wait(timeout=30)
        session.close()
        fake.send_signal(signal.SIGINT)
        fake.wait(timeout=30)
        echo.close()
    dcm_s = np.unique(np.array(stamps)) * 1e-9
    span = dcm_s[-1] - dcm_s[0] if len(dcm_s) > 1 else float('nan')
    gaps = np.diff(dcm_s) * 1e3
    return {'mode': 'naoqi', 'duration_s': duration_s, 'load_avg': os.getloadavg(),
            'samples_per_dcm_s': (len(dcm_s) - 1) / span if span == span else float('nan'),
            'sample_gap_median_ms': _pct(gaps, 50), 'sample_gap_p99_ms': _pct(gaps, 99),
            'getListData_rtt_median_ms': _pct(rtt_mem, 50) * 1e3,
            'getListData_rtt_p99_ms': _pct(rtt_mem, 99) * 1e3,
            'setAlias_rtt_median_ms': _pct(rtt_dcm, 50) * 1e3,
            'setAlias_rtt_p99_ms': _pct(rtt_dcm, 99) * 1e3,
            'bridge_cpu_share': (c1 - c0) / (t1 - t0), 'logs': str(tmp)}


def bench_walk(duration_s: float, speeds=(0.1, 0.2, 0.3), seeds=(0, 1)) -> dict:
    sys.path.insert(0, str(HERE))
    from walk_sweep import run_walk
    rows = []
    for cycle in (0.010, 0.012):
        for vx in speeds:
            for seed in seeds:
                r = run_walk({}, seed, vx, duration_s, sim_overrides={'dcm_cycle_s': cycle})
                r.update(cycle_s=cycle, vx=vx, seed=seed)
                rows.append(r)
                print(f"cycle {cycle * 1e3:.0f} ms vx {vx:.1f} seed {seed}: survived "
                      f"{r['survived']} v_true {r.get('v_true_mps', float('nan')):.3f}",
                      flush=True)
    return {'mode': 'walk', 'duration_s': duration_s, 'load_avg': os.getloadavg(), 'runs': rows}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('mode', choices=('lola', 'naoqi', 'walk'), nargs='?', default='lola')
    ap.add_argument('--duration', type=float, default=None)
    ap.add_argument('--speeds', type=float, nargs='+', default=[0.1, 0.2, 0.3], help='walk [m/s]')
    ap.add_argument('--seeds', type=int, nargs='+', default=[0, 1], help='walk')
    args = ap.parse_args(argv)
    duration = args.duration or (20.0 if args.mode == 'walk' else 60.0)
    if args.mode == 'walk':
        result = bench_walk(duration, args.speeds, args.seeds)
    else:
        result = {'lola': bench_lola, 'naoqi': bench_naoqi}[args.mode](duration)
    RESULTS.mkdir(exist_ok=True)
    out = RESULTS / f'bridges_{args.mode}.json'
    out.write_text(json.dumps(result, indent=1, default=float))
    print(json.dumps({k: v for k, v in result.items() if k != 'runs'}, indent=1, default=float))
    return 0


if __name__ == '__main__':
    sys.exit(main())
