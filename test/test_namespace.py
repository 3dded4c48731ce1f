"""The four controller nodes run in a namespace (``--ros-args -r __ns:=/nao1``): every topic and
service moves below /nao1, the chain answers a simulated NAO's sensor cycles there, and nothing
is published in the root namespace (real processes -- four node executables or the composed
``walking_controller`` -- and a lockstep loop in the test process)."""
from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time

import pytest
import rclpy
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

from nao_sim_bridge.ros_convert import SensorMessages
from nao_sim_bridge.sim_robot import SimRobot
from nao_walk.interfaces import topics as wt
from nao_walk.interfaces.stamps import ns_to_stamp

pytestmark = pytest.mark.graph

NS = '/nao1'
NODES = ('state_estimator', 'lipm_model', 'walking_engine', 'kinematics')
# (publishers, DDS subscribers) below /nao1; composed, the chain topics are handed over in process
SEPARATE = {wt.COM_STATE: (1, 1), wt.LIPM: (1, 1), wt.GAIT_COMMAND: (1, 2), wt.TARGETS: (1, 1),
            wt.JOINT_COMMANDS: (1, 1), wt.JOINT_STATES: (1, 1), wt.FSR: (1, 1), wt.IMU: (1, 2)}
COMPOSED = {**{t: (1, 0) for t in (wt.COM_STATE, wt.LIPM, wt.GAIT_COMMAND, wt.TARGETS)},
            wt.JOINT_COMMANDS: (1, 1), wt.JOINT_STATES: (1, 1), wt.FSR: (1, 1), wt.IMU: (1, 2)}
QOS = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)


@pytest.mark.parametrize('executables', [NODES, ('walking_controller',)],
                         ids=['four_processes', 'walking_controller'])
def test_controller_nodes_run_in_a_namespace(tmp_path, executables):
    domain = random.randint(120, 220)
    env = {k: v for k, v in os.environ.items() if k != '_ROS_WHEELS_BOOTSTRAP_COMPLETE'}
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_LOG_DIR=str(tmp_path / 'log'))
    bindir = os.path.dirname(sys.executable)
    procs = [subprocess.Popen([os.path.join(bindir, n), '--ros-args', '-r', f'__ns:={NS}',
                               '-p', 'use_sim_time:=true'], env=env,
                              stdout=open(tmp_path / f'{n}.log', 'w'), stderr=subprocess.STDOUT)
             for n in executables]
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node('namespace_test', context=ctx,
                             parameter_overrides=[Parameter('use_sim_time', value=True)])
    ex = rclpy.executors.SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    answers: dict[int, list[float]] = {}
    node.create_subscription(JointTrajectory, NS + wt.JOINT_COMMANDS, lambda m: answers.setdefault(
        m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec, list(m.points[0].positions)),
        QOS)
    pub = {'clock': node.create_publisher(Clock, '/clock', QOS),
           'js': node.create_publisher(JointState, NS + wt.JOINT_STATES, QOS),
           'imu': node.create_publisher(Imu, NS + wt.IMU, QOS),
           'fsr': node.create_publisher(JointState, NS + wt.FSR, QOS)}
    start = node.create_client(Trigger, NS + wt.WALK_START)

    def spin_until(cond, timeout_s):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and not cond():
            ex.spin_once(timeout_sec=0.01)
        return cond()

    try:
        counts = SEPARATE if executables == NODES else COMPOSED
        expected = {NS + t: c for t, c in counts.items()}
        def names() -> set[str]:
            return {f'{ns_}/{n}'.replace('//', '/') for n, ns_ in node.get_node_names_and_namespaces()}

        # node names are discovered separately from (and sometimes after) their endpoints
        assert spin_until(lambda: all(node.count_publishers(t) >= p and node.count_subscribers(t) >= s
                                      for t, (p, s) in expected.items())
                          and start.service_is_ready()
                          and {f'{NS}/{n}' for n in NODES} <= names(), 120.0), \
            f'nodes not up below /nao1: {sorted(names())}'
        # every topic and service of our nodes is below /nao1 (another test's graph may share
        # the domain: look at our nodes only); /rosout and /parameter_events are global
        for name in NODES:
            pubs = {t for t, _ in node.get_publisher_names_and_types_by_node(name, NS)}
            subs = {t for t, _ in node.get_subscriber_names_and_types_by_node(name, NS)}
            srvs = {t for t, _ in node.get_service_names_and_types_by_node(name, NS)}
            outside = {t for t in pubs | subs | srvs if not t.startswith(NS + '/')} - {
                '/rosout', '/parameter_events', '/clock'}
            assert pubs and not outside, (name, sorted(outside))
        assert {'/nao1/walk/start', '/nao1/walk/stop', '/nao1/walk/reset'} <= {
            t for t, _ in node.get_service_names_and_types_by_node('walking_engine', NS)}
        # a few lockstep cycles of a simulated NAO: every sensor cycle gets its command
        robot = SimRobot()
        msgs = SensorMessages(robot.joint_names, robot.fsr_names, 2, 0.0, 0.0)
        stamps = []
        for _ in range(30):
            ns = round(robot.sensors.stamp_s * 1e9)
            stamp = ns_to_stamp(ns)
            msgs.fill(robot.sensors, stamp)
            for _attempt in range(10):   # the first messages may go out before every reader matched
                pub['clock'].publish(Clock(clock=stamp))
                pub['js'].publish(msgs.joint_state)
                pub['imu'].publish(msgs.imu)
                pub['fsr'].publish(msgs.fsr)
                if spin_until(lambda: ns in answers, 3.0):
                    break
            assert ns in answers, f'no /nao1/joint_commands for {ns}'
            robot.step(answers[ns])
            stamps.append(ns)
        assert all(len(answers[s]) == len(robot.joint_names) for s in stamps)
        fut = start.call_async(Trigger.Request())
        assert spin_until(fut.done, 10.0) and fut.result().success
    finally:
        for p in procs:
            p.send_signal(signal.SIGINT)
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
        ex.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)
