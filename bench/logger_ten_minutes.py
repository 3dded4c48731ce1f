"""File count and size of a 10-minute recording by the real nao_logger (the graph's main topics at 100 Hz).

Publishes /clock, /joint_states (26 joints), /imu, /odom, /sim/ground_truth/torso, /walk/lipm (29 values),
/walk/com_state, /walk/support_foot at 100 Hz of wall time for ``--seconds`` (default 600) with the sim
clock advancing 10 ms per cycle, then stops the logger with SIGINT and prints the bag's files and sizes.

    .venv/bin/python bench/logger_ten_minutes.py [--seconds 600]
"""
from __future__ import annotations

import argparse
import random
import signal
import tempfile
import time
from pathlib import Path

import rclpy
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64MultiArray, Int8

from nao_logger import testing as T
from nao_walk.description.robot_model import JOINT_NAMES


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument('--seconds', type=float, default=600.0)
    a = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix='logger10_'))
    domain = random.randint(1, 100)
    env = T.ros_env(tmp / 'log', domain)
    proc = T.start(T.console_script('nao_logger') + ['--ros-args', '-p', f'output_dir:={tmp / "bags"}',
                                                      '-p', 'use_sim_time:=true'], env, tmp / 'logger.log')
    rclpy.init(domain_id=domain)
    node = rclpy.create_node('bench_pub')
    pubs = {'/clock': node.create_publisher(Clock, '/clock', 10),
            '/joint_states': node.create_publisher(JointState, '/joint_states', 10),
            '/imu': node.create_publisher(Imu, '/imu', 10), '/odom': node.create_publisher(Odometry, '/odom', 10),
            '/sim/ground_truth/torso': node.create_publisher(Odometry, '/sim/ground_truth/torso', 10),
            '/walk/lipm': node.create_publisher(Float64MultiArray, '/walk/lipm', 10),
            '/walk/com_state': node.create_publisher(Odometry, '/walk/com_state', 10),
            '/walk/support_foot': node.create_publisher(Int8, '/walk/support_foot', 10)}
    T.wait_until(lambda: all(p.get_subscription_count() for p in pubs.values()), 30.0, step=lambda: time.sleep(0.1))
    t_wall0 = time.monotonic()
    k = 0
    while time.monotonic() - t_wall0 < a.seconds:
        t_ns = 1_000_000_000 + k * 10_000_000
        sec, nsec = divmod(t_ns, 10**9)
        c = Clock()
        c.clock.sec, c.clock.nanosec = sec, nsec
        pubs['/clock'].publish(c)
        js = JointState(name=list(JOINT_NAMES), position=[0.01 * (k % 50)] * 26, velocity=[0.0] * 26,
                        effort=[0.0] * 26)
        js.header.stamp = c.clock
        pubs['/joint_states'].publish(js)
        imu = Imu()
        imu.header.stamp = c.clock
        pubs['/imu'].publish(imu)
        for name in ('/odom', '/sim/ground_truth/torso', '/walk/com_state'):
            o = Odometry()
            o.header.stamp = c.clock
            o.pose.pose.position.x = 0.001 * k
            o.pose.pose.position.z = 0.3
            o.pose.pose.orientation.w = 1.0
            pubs[name].publish(o)
        pubs['/walk/lipm'].publish(Float64MultiArray(data=[float(k)] * 29))
        pubs['/walk/support_foot'].publish(Int8(data=1 if (k // 50) % 2 else -1))
        k += 1
        time.sleep(max(0.0, t_wall0 + k * 0.01 - time.monotonic()))
    T.stop(proc, signal.SIGINT, timeout_s=30)
    (bag,) = list((tmp / 'bags').iterdir())
    files = sorted(bag.glob('*.mcap'))
    total = sum(f.stat().st_size for f in files)
    print(f'{a.seconds:g} s, {k} cycles: bag {bag}: {len(files)} MCAP file(s), {total / 1e6:.1f} MB '
          f'({", ".join(f"{f.name} {f.stat().st_size / 1e6:.1f} MB" for f in files)})')
    node.destroy_node()
    rclpy.shutdown()


if __name__ == '__main__':
    main()
