"""kinematics node in the test process: /walk/targets in; /joint_commands, /walk/ik_com_error
(achieved error) and /walk/ik_reachable out; one log line per unreachable episode."""
from __future__ import annotations

import random
import time

import numpy as np
import pytest
import rclpy
from rcl_interfaces.msg import Log
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Bool, Float64
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

from nao_walk.interfaces.records import RecordCodec, TargetsRecord
from nao_walk.nodes.kinematics_node import KinematicsNode

QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
REACHABLE_COM = (0.01, -0.05, 0.26)
UNREACHABLE_COM = (0.0, -0.05, 1.0)       # 1 m above the sole: the legs are 0.2 m long


class Harness:
    def __init__(self) -> None:
        rclpy.init(domain_id=random.randint(1, 100))
        self.dut = KinematicsNode()
        self.node = rclpy.create_node('kinematics_test')
        self.ex = SingleThreadedExecutor()
        self.ex.add_node(self.dut)
        self.ex.add_node(self.node)
        self.commands: list[JointTrajectory] = []
        self.errors: list[float] = []
        self.reachable: list[bool] = []
        self.logs: list[Log] = []
        self.node.create_subscription(JointTrajectory, '/joint_commands', self.commands.append,
                                      QOS)
        self.node.create_subscription(Float64, '/walk/ik_com_error',
                                      lambda m: self.errors.append(m.data), QOS)
        self.node.create_subscription(Bool, '/walk/ik_reachable',
                                      lambda m: self.reachable.append(m.data), QOS)
        self.node.create_subscription(
            Log, '/rosout', lambda m: self.logs.append(m) if m.name == 'kinematics' else None, QOS)
        self.pub = self.node.create_publisher(JointState, '/walk/targets', QOS)
        self.codec = RecordCodec(TargetsRecord)
        self.n = 0

    def spin_until(self, cond, timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if cond():
                return True
            self.ex.spin_once(timeout_sec=0.005)
        return cond()

    def connected(self) -> bool:
        # every topic the test reads, matched both ways (a message sent before the match is
        # lost: the loaded test machine takes seconds to discover)
        return (self.pub.get_subscription_count() > 0
                and all(getattr(self.dut, pub).get_subscription_count() > 0
                        for pub in ('pub_cmd', 'pub_err', 'pub_reachable'))
                and any(i.node_name == 'kinematics'
                        for i in self.node.get_publishers_info_by_topic('/rosout')))

    def send(self, com) -> None:
        """One /walk/targets (left support, swing foot beside it) and wait for all answers."""
        self.n += 1
        ns = 1_000_000_000 + 10_000_000 * self.n
        rec = TargetsRecord(support=1, state=2, com_x=com[0], com_y=com[1], com_z=com[2],
                            com_vx=0.0, com_vy=0.0, swing_x=0.0, swing_y=-0.1, swing_z=0.0,
                            swing_yaw=0.0, torso_roll=0.0, torso_pitch=0.0, arm_swing_left=0.0,
                            arm_swing_right=0.0, stiffness=1.0, double_support=False)
        msg = self.codec.to_msg(rec, ns, 'l_sole')
        n = self.n
        self.pub.publish(msg)
        assert self.spin_until(lambda: len(self.reachable) >= n and len(self.commands) >= n, 5.0)

    def close(self) -> None:
        self.ex.shutdown()
        self.dut.destroy_node()
        self.node.destroy_node()
        rclpy.try_shutdown()


@pytest.fixture
def harness(monkeypatch, tmp_path):
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    monkeypatch.setenv('ROS_LOG_DIR', str(tmp_path / 'ros_log'))
    h = Harness()
    try:
        assert h.spin_until(h.connected, 10.0), 'topics not connected'
        yield h
    finally:
        h.close()


def test_reachability_and_achieved_error_are_published_and_episodes_logged_once(harness):
    h = harness
    for com in [REACHABLE_COM] * 3 + [UNREACHABLE_COM] * 4 + [REACHABLE_COM] * 3:
        h.send(com)
    assert h.reachable == [True] * 3 + [False] * 4 + [True] * 3
    errors = np.array(h.errors)
    assert np.all(errors[:3] < 1e-3)                 # met within a millimetre
    # the achieved miss, not the iteration's residual (≈ 0): the stretched legs put the CoM
    # ≈ 0.73 m below a target 1 m above the sole
    assert np.all((errors[3:7] > 0.7) & (errors[3:7] < 0.76))
    assert np.all(errors[7:] < 1e-3)
    assert all(len(c.points[0].positions) == 26 and np.isfinite(c.points[0].positions).all()
               for c in h.commands)
    assert h.spin_until(lambda: len(h.logs) >= 2, 10.0)
    warnings = [m.msg for m in h.logs if 'unreachable at' in m.msg]
    recovered = [m.msg for m in h.logs if 'reachable again' in m.msg]
    assert len(warnings) == 1 and 'episode 1' in warnings[0]
    assert len(recovered) == 1 and 'after 4 unreachable cycles' in recovered[0]
