"""nao_walk.nodes.input_health: rejections counted on /diagnostics, at most one log line per second,
in a real rclpy node and in the kinematics node under a flood of malformed targets."""
from __future__ import annotations

import random
import time

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import Log
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

from nao_walk.nodes.input_health import InputHealth
from nao_walk.nodes.kinematics_node import KinematicsNode

QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)


@pytest.fixture
def ros():
    rclpy.init(domain_id=random.randint(1, 100))
    probe = rclpy.create_node('health_probe')
    ex = SingleThreadedExecutor()
    ex.add_node(probe)
    status: dict[str, DiagnosticStatus] = {}
    logs: list[Log] = []
    probe.create_subscription(DiagnosticArray, '/diagnostics',
                              lambda m: status.update({s.name: s for s in m.status}), QOS)
    probe.create_subscription(Log, '/rosout', logs.append, QOS)
    try:
        yield probe, ex, status, logs
    finally:
        ex.shutdown()
        rclpy.try_shutdown()


def spin_until(ex, cond, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if cond():
            return True
        ex.spin_once(timeout_sec=0.01)
    return cond()


def values(status: DiagnosticStatus) -> dict[str, str]:
    return {kv.key: kv.value for kv in status.values}


def test_counts_every_rejection_and_logs_at_most_one_line_per_second(ros):
    probe, ex, status, logs = ros
    dut = rclpy.create_node('health_dut')
    ex.add_node(dut)
    health = InputHealth(dut, period_s=0.1, extra=lambda: {'stale': '3'})
    assert spin_until(ex, lambda: '/health_dut' in status, 10.0)
    assert status['/health_dut'].level == DiagnosticStatus.OK
    t0 = time.monotonic()
    for i in range(2000):
        health.reject('cmd_vel_nonfinite', f'/cmd_vel: non-finite {i}')
    health.clamp('cmd_vel', '/cmd_vel clamped')
    burst_s = time.monotonic() - t0
    assert spin_until(ex, lambda: values(status['/health_dut']).get('rejected') == '2000', 10.0)
    v = values(status['/health_dut'])
    assert v['rejected_cmd_vel_nonfinite'] == '2000' and v['clamped_cmd_vel'] == '1'
    assert v['stale'] == '3' and status['/health_dut'].level == DiagnosticStatus.WARN
    lines = [m.msg for m in logs if m.name == 'health_dut']
    # one line per started second of the burst, each saying how many it stands for
    assert 1 <= len(lines) <= 2 + int(burst_s), lines
    assert lines[0] == 'rejected /cmd_vel: non-finite 0'
    dut.destroy_node()


def test_kinematics_node_survives_a_flood_of_malformed_targets(ros):
    probe, ex, status, logs = ros
    dut = KinematicsNode()
    ex.add_node(dut)
    commands: list[JointTrajectory] = []
    probe.create_subscription(JointTrajectory, '/joint_commands', commands.append, QOS)
    pub = probe.create_publisher(JointState, '/walk/targets', QOS)
    assert spin_until(ex, lambda: pub.get_subscription_count() > 0 and '/kinematics' in status, 10.0)
    bad = [JointState(name=['com_x'], position=[0.0]),
           JointState(name=['nonsense'] * 3, position=[float('nan')] * 3),
           JointState()]
    t0 = time.monotonic()
    for i in range(2000):
        pub.publish(bad[i % len(bad)])
        ex.spin_once(timeout_sec=0.0)
    # a flood can overrun the control queue (DDS drops the oldest): what arrives is rejected
    spin_until(ex, lambda: False, 2.0)
    flood_s = time.monotonic() - t0
    n = dut.errors
    assert n > 100 and spin_until(ex, lambda: values(status['/kinematics']).get('rejected') == str(n),
                                  5.0), (n, values(status['/kinematics']))
    # a rejected target of a new cycle answers with the last command (the lockstep bridge waits
    # for it); the flood's repeated stamp 0 is not a new cycle: one answer, not n
    assert spin_until(ex, lambda: len(commands) == 1, 10.0) and not spin_until(
        ex, lambda: len(commands) > 1, 1.0), len(commands)
    later = JointState(name=['com_x'], position=[0.0])
    later.header.stamp.sec = 5
    pub.publish(later)
    assert spin_until(ex, lambda: len(commands) == 2, 10.0), len(commands)
    assert commands[-1].header.stamp.sec == 5
    lines = [m.msg for m in logs if m.name == 'kinematics' and 'rejected' in m.msg]
    assert 1 <= len(lines) <= 2 + int(flood_s), (len(lines), flood_s)
    print(f'flood of 2000 in {flood_s:.1f} s: {n} arrived and were rejected, {len(lines)} log lines')
    dut.destroy_node()


def test_chain_matched_waits_for_the_named_reader_of_the_link(ros):
    """A writer of /walk/com_state matched by some other reader is not enough: the chain's reader
    (lipm_model) must be discovered and matched too."""
    from nav_msgs.msg import Odometry
    from nao_walk.nodes.input_health import chain_links
    probe, ex, status, logs = ros
    dut = rclpy.create_node('estimator_like')
    ex.add_node(dut)
    pub = dut.create_publisher(Odometry, '/walk/com_state', QOS)
    health = InputHealth(dut, period_s=0.1, chain=chain_links(pub))
    probe.create_subscription(Odometry, '/walk/com_state', lambda m: None, QOS)   # a recorder
    assert spin_until(ex, lambda: pub.get_subscription_count() == 1, 10.0)
    spin_until(ex, lambda: False, 0.5)
    assert not health.chain_matched
    assert values(status['/estimator_like'])['chain_matched'] == 'false'
    model = rclpy.create_node('lipm_model')
    model.create_subscription(Odometry, '/walk/com_state', lambda m: None, QOS)
    ex.add_node(model)
    assert spin_until(ex, lambda: values(status['/estimator_like']).get('chain_matched') == 'true', 10.0)
    assert health.chain_matched and pub.get_subscription_count() == 2
    model.destroy_node()
    dut.destroy_node()
