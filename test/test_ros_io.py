"""nao_walk.nodes.ros_io: QoS profiles and :func:`spin_nodes` (the events-executor spin loop of
every walking node process) in a real child process: it runs subscriptions and a node-clock
timer that follows /clock, and SIGINT/SIGTERM end it with exit code 0 and no error log; a SIGINT
that pybind11 turns into a RuntimeError inside take_message is a clean stop, other errors fail;
:class:`SkipUnheard` converts a message only for a matched subscriber."""
from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time

import pytest
import rclpy
from builtin_interfaces.msg import Time
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Int32

from nao_walk.interfaces import qos
from nao_walk.nodes import ros_io
from nao_walk.nodes.ros_io import CONTROL_QOS, SkipUnheard, qos_profile, skip_unheard

QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)

# The child: one node on sim time that echoes /ping + 1000 on /pong and counts its 10 ms timer
# (node clock) on /ticks; two nodes in one spin_nodes call, the second echoes /ping + 2000.
CHILD = '''
import sys
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import Int32
from nao_walk.nodes.ros_io import spin_nodes

class Echo(Node):
    def __init__(self, name, offset):
        super().__init__(name, parameter_overrides=[Parameter('use_sim_time', value=True)])
        self.pong = self.create_publisher(Int32, '/pong', 100)
        self.create_subscription(Int32, '/ping',
                                 lambda m: self.pong.publish(Int32(data=m.data + offset)), 100)
        if offset == 1000:
            self.ticks = self.create_publisher(Int32, '/ticks', 100)
            self.count = 0
            self.create_timer(0.01, self.tick)

    def tick(self):
        self.count += 1
        self.ticks.publish(Int32(data=self.count))

sys.exit(spin_nodes(lambda: (Echo('echo_a', 1000), Echo('echo_b', 2000))))
'''
PYBIND11_TEXT = ('Unable to convert function return value to a Python type! The signature was\n'
                 '\t(self: rclpy._rclpy_pybind11.Subscription, arg0: object, arg1: bool) -> object')


def test_qos_profile_maps_the_interface_values():
    assert CONTROL_QOS.depth == qos.CONTROL.depth
    assert (CONTROL_QOS.reliability == rclpy.qos.ReliabilityPolicy.RELIABLE) == qos.CONTROL.reliable


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_spin_nodes_runs_callbacks_sim_time_timers_and_stops_cleanly(tmp_path, sig):
    domain = random.randint(120, 220)
    env = {k: v for k, v in os.environ.items() if k != '_ROS_WHEELS_BOOTSTRAP_COMPLETE'}
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_LOG_DIR=str(tmp_path / 'log'))
    log = tmp_path / 'child.log'
    child = subprocess.Popen([sys.executable, '-c', CHILD], env=env, stdout=open(log, 'w'),
                             stderr=subprocess.STDOUT)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node('ros_io_test', context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    pongs: list[int] = []
    ticks: list[int] = []
    node.create_subscription(Int32, '/pong', lambda m: pongs.append(m.data), QOS)
    node.create_subscription(Int32, '/ticks', lambda m: ticks.append(m.data), QOS)
    ping = node.create_publisher(Int32, '/ping', QOS)
    clock = node.create_publisher(Clock, '/clock', QOS)

    def spin_until(cond, timeout_s: float) -> bool:
        end = time.monotonic() + timeout_s
        while not cond() and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.02)
        return cond()

    try:
        assert spin_until(lambda: ping.get_subscription_count() >= 2
                          and clock.get_subscription_count() >= 2
                          and node.count_publishers('/pong') >= 2
                          and node.count_publishers('/ticks') >= 1, 30.0), log.read_text()
        time.sleep(0.5)           # the child's readers matched the writers as well
        for k in range(5):
            ping.publish(Int32(data=k))
        assert spin_until(lambda: len(pongs) >= 10, 10.0), pongs
        assert sorted(pongs) == [1000, 1001, 1002, 1003, 1004, 2000, 2001, 2002, 2003, 2004]
        # the timer follows /clock: 0.05 s of sim time = 5 ticks (sim time starts at 1 s)
        for k in range(6):
            clock.publish(Clock(clock=Time(sec=1, nanosec=k * 10_000_000)))
            spin_until(lambda: False, 0.05)
        assert spin_until(lambda: len(ticks) >= 5, 5.0), ticks
        wall_idle_s = 0.5         # no /clock: a wall timer would tick 50 times meanwhile
        before = len(ticks)
        spin_until(lambda: False, wall_idle_s)
        assert len(ticks) - before <= 1
        child.send_signal(sig)
        assert child.wait(timeout=10) == 0
        text = log.read_text()
        assert 'Traceback' not in text and 'FATAL' not in text and 'ERROR' not in text, text
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
        ex.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)


def test_skip_unheard_publishes_only_to_matched_subscribers():
    domain = random.randint(120, 220)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node('skip_unheard_test', context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    try:
        node.pub_volatile = node.create_publisher(Int32, '/heard', QOS)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        node.pub_latched = node.create_publisher(Int32, '/latched', latched)
        real = node.pub_volatile
        skip_unheard(node)
        assert isinstance(node.pub_volatile, SkipUnheard)
        assert node.pub_latched.__class__.__name__ == 'Publisher'     # keeps its history
        assert node.pub_volatile.topic_name == '/heard'
        sent = []
        real_publish = real.publish
        real.publish = lambda msg: (sent.append(msg.data), real_publish(msg))
        node.pub_volatile.publish(Int32(data=1))           # nobody listens: not converted
        assert sent == []
        got: list[int] = []
        node.create_subscription(Int32, '/heard', lambda m: got.append(m.data), QOS)
        end = time.monotonic() + 10.0
        while real.get_subscription_count() == 0 and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.02)
        node.pub_volatile.publish(Int32(data=2))
        end = time.monotonic() + 5.0
        while not got and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.02)
        assert sent == [2] and got == [2]
    finally:
        ex.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)


class RaisingExecutor:
    """Stands in for the events executor: its first spin_once raises ``exc``."""

    def __init__(self, exc: BaseException) -> None:
        self.exc = exc
        self.nodes: list = []

    def add_node(self, node) -> None:
        self.nodes.append(node)

    def remove_node(self, node) -> None:
        self.nodes.remove(node)

    def spin_once(self, timeout_sec=None) -> None:
        raise self.exc

    def shutdown(self) -> None:
        pass


@pytest.fixture
def local_ros(monkeypatch):
    monkeypatch.setenv('ROS_DOMAIN_ID', str(random.randint(1, 100)))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    yield
    if rclpy.ok():
        rclpy.shutdown()


def _spin_raising(exc: BaseException, monkeypatch) -> tuple[list, object]:
    nodes = []
    monkeypatch.setattr(ros_io, 'events_executor', lambda context=None: RaisingExecutor(exc))

    def factory():
        nodes.append(rclpy.create_node('spin_probe'))
        return nodes[-1]
    return nodes, lambda: ros_io.spin_node(factory, [])


def test_interrupt_inside_take_message_exits_0_and_cleans_up(local_ros, monkeypatch):
    nodes, run = _spin_raising(RuntimeError(PYBIND11_TEXT), monkeypatch)
    assert run() == 0
    assert not rclpy.ok()                                   # context shut down
    with pytest.raises(Exception):
        nodes[0].get_name()                                 # node destroyed


def test_other_runtime_errors_still_fail(local_ros, monkeypatch):
    _, run = _spin_raising(RuntimeError('a real bug'), monkeypatch)
    with pytest.raises(RuntimeError, match='a real bug'):
        run()
