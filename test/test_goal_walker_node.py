"""goal_walker node in the test process against a test node that plays odometry and the walking
engine's walk/stop service: plans on /plan, follows to arrival, cancel, manual /cmd_vel, bad
goals and odometry loss."""
from __future__ import annotations

import math
import time

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry, Path
from rcl_interfaces.msg import Log
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_srvs.srv import Trigger

from nao_walk.nodes.goal_walker_node import GoalWalkerNode
from nao_walk.scenario.graph import pick_domain_id
from nao_walk.description.transforms import yaw_of_quaternion_wxyz
from nao_walk.planning.pose2d import Pose2D, wrap_angle

QOS = QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE)
SPEEDUP = 4.0    # odometry time runs this much faster than the wall clock (shorter tests)


class Harness:
    """Node under test + a test node: an ideal robot that integrates the last /cmd_vel and
    publishes /odom every 10 ms of wall time (stamps advance ``SPEEDUP`` x 10 ms)."""

    def __init__(self, odom_timeout_s: float) -> None:
        # a domain no other node uses (other test runs share this machine)
        rclpy.init(domain_id=pick_domain_id())
        self.dut = GoalWalkerNode(parameter_overrides=[
            Parameter('goal_walker.odom_timeout_s', value=odom_timeout_s)])
        self.node = rclpy.create_node('goal_walker_test')
        self.ex = SingleThreadedExecutor()
        self.ex.add_node(self.dut)
        self.ex.add_node(self.node)
        self.pose = Pose2D()
        self.twist = (0.0, 0.0, 0.0)
        self.moving = True
        self.t_ns = self.dut.get_clock().now().nanoseconds
        self.plans: list[Path] = []
        self.cmds: list[tuple[float, float, float]] = []
        self.progress: list[DiagnosticStatus] = []
        self.logs: list[str] = []
        self.stops = 0
        n = self.node
        n.create_subscription(Path, '/plan', self.plans.append, QOS)
        n.create_subscription(Twist, '/cmd_vel', self._on_cmd, QOS)
        n.create_subscription(DiagnosticStatus, '/goal_walker/progress', self.progress.append, QOS)
        n.create_subscription(Log, '/rosout', lambda m: self.logs.append(m.msg)
                              if m.name == 'goal_walker' else None, QOS)
        n.create_service(Trigger, '/walk/stop', self._on_stop)
        self.pub_goal = n.create_publisher(PoseStamped, '/goal_pose', QOS)
        self.pub_odom = n.create_publisher(Odometry, '/odom', QOS)
        self.pub_cmd = n.create_publisher(Twist, '/cmd_vel', QOS)
        self.cancel = n.create_client(Trigger, '/goal_walker/cancel')
        n.create_timer(0.01, self._tick)

    def _on_cmd(self, m: Twist) -> None:
        self.twist = (m.linear.x, m.linear.y, m.angular.z)
        self.cmds.append(self.twist)

    def _on_stop(self, request, response):
        self.stops += 1
        response.success = True
        return response

    def _tick(self) -> None:
        if not self.moving:
            return
        dt = 0.01 * SPEEDUP
        vx, vy, wz = self.twist
        self.pose = self.pose.compose(Pose2D(vx * dt, vy * dt, wz * dt))
        self.t_ns += int(dt * 1e9)
        m = Odometry()
        m.header.frame_id, m.child_frame_id = 'odom', 'base_footprint'
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(self.t_ns, 1_000_000_000)
        m.pose.pose.position.x, m.pose.pose.position.y = self.pose.x, self.pose.y
        m.pose.pose.orientation.z = math.sin(self.pose.yaw / 2)
        m.pose.pose.orientation.w = math.cos(self.pose.yaw / 2)
        self.pub_odom.publish(m)

    def goal(self, x, y, yaw, frame='odom', q=None) -> None:
        m = PoseStamped()
        m.header.frame_id = frame
        m.pose.position.x, m.pose.position.y = float(x), float(y)
        qx, qy, qz, qw = q if q is not None else (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
        o = m.pose.orientation
        o.x, o.y, o.z, o.w = float(qx), float(qy), float(qz), float(qw)
        self.pub_goal.publish(m)

    def spin_until(self, cond, timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if cond():
                return True
            self.ex.spin_once(timeout_sec=0.005)
        return bool(cond())

    def state(self) -> str:
        return self.progress[-1].message if self.progress else ''

    def value(self, key: str) -> str:
        return {kv.key: kv.value for kv in self.progress[-1].values}[key]

    def close(self) -> None:
        self.ex.shutdown()
        self.dut.destroy_node()
        self.node.destroy_node()
        rclpy.shutdown()


@pytest.fixture
def h(request, monkeypatch):
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    # a loaded machine can starve this process for a while: a long odometry timeout unless the
    # test is about the timeout itself
    harness = Harness(getattr(request, 'param', 5.0))
    try:
        assert harness.spin_until(lambda: harness.pub_goal.get_subscription_count() > 0
                                  and harness.cancel.service_is_ready()
                                  and harness.dut.stop_client.service_is_ready(), 10.0)
        n = harness.dut.odom_count
        assert harness.spin_until(lambda: harness.dut.odom_count > n + 5, 10.0)
        yield harness
    finally:
        harness.close()


def test_plans_publishes_plan_and_walks_to_the_goal(h):
    h.goal(0.4, 0.2, 0.5)
    assert h.spin_until(lambda: h.plans and h.cmds, 5.0)
    path = h.plans[-1]
    assert path.header.frame_id == 'odom' and len(path.poses) > 10
    last = path.poses[-1].pose
    assert (last.position.x, last.position.y) == pytest.approx((0.4, 0.2), abs=1e-9)
    o = last.orientation
    assert yaw_of_quaternion_wxyz((o.w, o.x, o.y, o.z)) == pytest.approx(0.5, abs=1e-9)
    first = path.poses[0].pose.position
    assert math.hypot(first.x - h.pose.x, first.y - h.pose.y) < 0.05
    assert h.spin_until(lambda: h.state() == 'walking', 2.0) and h.value('plan')
    assert h.spin_until(lambda: any(abs(c[0]) + abs(c[1]) + abs(c[2]) > 0 for c in h.cmds), 2.0), \
        (h.cmds[:5], h.logs)
    assert h.spin_until(lambda: h.state() == 'arrived', 30.0), h.logs[-3:]
    assert h.cmds[-1] == (0.0, 0.0, 0.0)
    assert h.spin_until(lambda: h.stops == 1, 2.0)
    assert h.pose.distance(Pose2D(0.4, 0.2, 0.5)) < 0.05
    assert abs(wrap_angle(h.pose.yaw - 0.5)) < 0.1
    assert float(h.value('distance_m')) < 0.05
    # the same node takes the next goal after an arrival and ends it with a cancel (an abort
    # logs at another severity than the arrival did)
    h.goal(1.0, 0.0, 0.0)
    assert h.spin_until(lambda: h.state() == 'walking', 5.0)
    fut = h.cancel.call_async(Trigger.Request())
    assert h.spin_until(fut.done, 5.0) and fut.result().success
    assert h.spin_until(lambda: h.state() == 'aborted' and h.stops == 2, 5.0)


def test_base_footprint_goal_is_relative_to_the_robot_and_replans(h):
    h.moving = False
    h.pose = Pose2D(1.0, 1.0, math.pi / 2)
    h.moving = True
    assert h.spin_until(lambda: h.dut.robot is not None and h.dut.robot.x > 0.99, 5.0)
    h.goal(1.0, 0.0, 0.0, frame='base_footprint')   # 1 m ahead of a robot facing +y: (1, 2)
    assert h.spin_until(lambda: h.plans, 5.0)
    end = h.plans[-1].poses[-1].pose.position
    assert (end.x, end.y) == pytest.approx((1.0, 2.0), abs=0.05)
    assert h.spin_until(lambda: h.dut.robot.y > 1.1, 10.0)
    h.goal(0.0, 0.5, 0.0, frame='base_footprint')   # new goal replaces the old one
    assert h.spin_until(lambda: len(h.plans) == 2, 5.0)
    start, end = h.plans[-1].poses[0].pose.position, h.plans[-1].poses[-1].pose.position
    first = h.plans[0].poses[0].pose.position
    # planned from where the robot is now (it moves up to 0.6 m per wall second here)
    assert math.hypot(start.x - first.x, start.y - first.y) > 0.01
    assert math.hypot(start.x - h.dut.robot.x, start.y - h.dut.robot.y) < 0.5
    assert h.spin_until(lambda: any('replaces the active goal' in line for line in h.logs), 2.0)


def test_cancel_stops(h):
    h.goal(2.0, 0.0, 0.0)
    assert h.spin_until(lambda: len(h.cmds) > 5, 5.0)
    fut = h.cancel.call_async(Trigger.Request())
    assert h.spin_until(fut.done, 5.0) and fut.result().success
    assert h.spin_until(lambda: h.stops == 1 and h.state() == 'aborted', 5.0)
    assert h.spin_until(lambda: h.cmds[-1] == (0.0, 0.0, 0.0), 2.0)
    n = len(h.cmds)
    h.spin_until(lambda: False, 0.3)
    assert len(h.cmds) == n                   # nothing more after the cancel
    assert h.pose.x < 2.0 - 0.5
    fut = h.cancel.call_async(Trigger.Request())
    assert h.spin_until(fut.done, 5.0) and not fut.result().success


def test_manual_cmd_vel_aborts_the_goal(h):
    h.goal(2.0, 0.0, 0.0)
    assert h.spin_until(lambda: len(h.cmds) > 5, 5.0)
    manual = Twist()
    manual.linear.x = 0.05
    h.pub_cmd.publish(manual)
    assert h.spin_until(lambda: h.state() == 'aborted', 5.0)
    assert 'manual /cmd_vel' in h.value('reason')
    h.spin_until(lambda: False, 0.3)
    n = len(h.cmds)
    h.spin_until(lambda: False, 0.3)
    assert len(h.cmds) == n                   # the goal walker fell silent
    assert h.stops == 0                       # the manual command wins: no stop, no zero twist
    assert (0.05, 0.0, 0.0) in h.cmds and (0.0, 0.0, 0.0) not in h.cmds


@pytest.mark.parametrize('kwargs,why', [
    ({'x': 1.0, 'y': 0.0, 'yaw': 0.0, 'frame': 'map'}, "frame 'map' not supported"),
    ({'x': float('nan'), 'y': 0.0, 'yaw': 0.0}, 'non-finite'),
    ({'x': 1.0, 'y': float('inf'), 'yaw': 0.0}, 'non-finite'),
    ({'x': 1.0, 'y': 0.0, 'yaw': 0.0, 'q': (0.0, 0.0, 0.0, 2.0)}, 'not normalised'),
    ({'x': 1000.0, 'y': 0.0, 'yaw': 0.0}, 'beyond max_goal_distance_m'),
])
def test_bad_goals_are_rejected_and_disturb_nothing(h, kwargs, why):
    h.goal(1.0, 0.0, 0.0)                     # an active goal that must survive
    assert h.spin_until(lambda: h.plans and len(h.cmds) > 3, 5.0)
    h.goal(**kwargs)
    assert h.spin_until(lambda: h.dut.rejected == 1, 5.0)
    assert h.spin_until(lambda: any('rejected goal' in s and why in s for s in h.logs), 5.0), h.logs
    n = len(h.cmds)
    assert h.spin_until(lambda: len(h.cmds) > n + 3, 5.0)        # still walking the first goal
    assert len(h.plans) == 1
    assert h.spin_until(lambda: h.state() == 'walking', 1.0)


@pytest.mark.parametrize('h', [0.5], indirect=True)
def test_lost_odometry_aborts(h):
    h.goal(2.0, 0.0, 0.0)
    assert h.spin_until(lambda: len(h.cmds) > 3, 5.0)
    h.moving = False
    assert h.spin_until(lambda: h.state() == 'aborted', 5.0)
    assert 'no odom' in h.value('reason')
    assert h.spin_until(lambda: h.cmds[-1] == (0.0, 0.0, 0.0) and h.stops == 1, 2.0)
