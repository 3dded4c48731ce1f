"""nao_bag replay: pacing (fake clock, exact) and a real republish in a process (order, /clock, rate factor)."""
from __future__ import annotations

import random
import signal
import time

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

from nao_logger import testing as T
from nao_logger.replay import CLOCK, ReplayError, paced, wall_offsets
from nao_logger.synthetic import TS, write_bag


def test_paced_schedule_with_fake_clock():
    now = [100.0]
    waits = []

    def sleep(dt):
        waits.append(round(now[0] - 100.0 + dt, 9))
        now[0] += dt
    items = [('/a', 1_000_000_000, b'1'), ('/a', 1_030_000_000, b'2'), ('/b', 1_100_000_000, b'3')]
    out = list(paced(items, 2.0, clock_hz=20.0, sleep=sleep, now=lambda: now[0]))
    data = [(topic, t) for topic, t, d in out if d is not None]
    assert data == [('/a', 1_000_000_000), ('/a', 1_030_000_000), ('/b', 1_100_000_000)]
    ticks = [t for topic, t, d in out if topic == CLOCK]
    assert ticks == [1_000_000_000, 1_050_000_000, 1_100_000_000]   # 20 Hz of bag time, none per message
    assert waits == [0.015, 0.025, 0.05]           # bag offsets / rate 2
    assert wall_offsets([0, 10**9, 3 * 10**9], 4.0) == [0.0, 0.25, 0.75]
    with pytest.raises(ReplayError):
        wall_offsets([0], 0.0)


def test_replay_process_republishes_in_order_with_clock(tmp_path):
    F = TS.types['std_msgs/msg/Float64']
    n = 20
    bag = write_bag(tmp_path / 'bags', [('/x', 'std_msgs/msg/Float64', 50_000_000_000 + i * 50_000_000,
                                         F(data=float(i))) for i in range(n)])
    domain = random.randint(1, 100)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node('replay_test', context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    got, clocks = [], []
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    node.create_subscription(Float64, '/x', lambda m: got.append((m.data, time.monotonic())), qos)
    node.create_subscription(Clock, '/clock', lambda m: clocks.append(m.clock.sec + m.clock.nanosec * 1e-9), qos)
    proc = T.start(T.console_script('nao_bag') + ['replay', str(bag), '--rate', '2', '--wait-for-subscribers', '20'],
                   T.ros_env(tmp_path / 'log', domain), tmp_path / 'replay.log')
    try:
        T.wait_until(lambda: proc.poll() is not None and len(got) >= n, 30.0,
                     step=lambda: ex.spin_once(timeout_sec=0.02))
        for _ in range(20):
            ex.spin_once(timeout_sec=0.01)
        rc = T.stop(proc, signal.SIGINT)
        first, first_clocks = list(got), list(clocks)
        got.clear()
        loop = T.start(T.console_script('nao_bag') + ['replay', str(bag), '--rate', '10', '--loop',
                                                     '--wait-for-subscribers', '20'],
                       T.ros_env(tmp_path / 'log', domain), tmp_path / 'loop.log')
        T.wait_until(lambda: len(got) >= 2 * n + 5, 30.0, step=lambda: ex.spin_once(timeout_sec=0.02))
        rc_loop = T.stop(loop, signal.SIGTERM)                       # loops until stopped, exits cleanly
    finally:
        for p in (proc, locals().get('loop')):
            if p is not None and p.poll() is None:
                T.stop(p, signal.SIGKILL)
        ex.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)
    assert rc == 0, (tmp_path / 'replay.log').read_text()
    assert rc_loop == 0, (tmp_path / 'loop.log').read_text()
    assert [g[0] for g in got[:2 * n]] == [float(i) for i in range(n)] * 2
    got, clocks = first, first_clocks
    assert [g[0] for g in got] == [float(i) for i in range(n)]
    assert clocks and clocks == sorted(clocks) and 50.0 <= clocks[0] and clocks[-1] <= 50.95 + 1e-9
    # /clock at 100 Hz of bag time over the 0.95 s span, not one tick per message (pacing: the fake-clock test)
    assert clocks[-1] - clocks[0] == pytest.approx(0.95) and len(clocks) == 96
