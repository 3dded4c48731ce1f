"""sim_bridge as a real process: topics, sim-time stamps, lockstep against an echo controller,
a JointTrajectory the joint follows, /sim/reset, /sim/push, garbage commands, determinism."""
from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, WrenchStamped
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Bool
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from nao_walk.description.robot_model import JOINT_NAMES

QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
HEAD = JOINT_NAMES.index('HeadYaw')


def _ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class Graph:
    """Test-side ROS node plus the bridge process."""

    def __init__(self, tmp_path, monkeypatch):
        self.domain = random.randint(101, 230)
        self.env = {k: v for k, v in os.environ.items() if k != '_ROS_WHEELS_BOOTSTRAP_COMPLETE'}
        self.env.update(ROS_DOMAIN_ID=str(self.domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                        ROS_LOG_DIR=str(tmp_path / 'ros_log'), MUJOCO_GL='egl')
        monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=self.domain)
        self.node = rclpy.create_node('bridge_test', context=self.ctx)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)
        self.procs: list[subprocess.Popen] = []
        self.tmp = tmp_path

    def start_bridge(self, *params: str) -> subprocess.Popen:
        cmd = [sys.executable, '-m', 'nao_sim_bridge.bridge_node', '--ros-args']
        for p in params:
            cmd += ['-p', p]
        log = open(self.tmp / f'bridge{len(self.procs)}.log', 'w')
        proc = subprocess.Popen(cmd, env=self.env, stdout=log, stderr=subprocess.STDOUT)
        self.procs.append(proc)
        return proc

    def spin_until(self, cond, timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if cond():
                return True
            self.ex.spin_once(timeout_sec=0.01)
        return cond()

    def stop(self, proc: subprocess.Popen) -> int:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        return proc.returncode

    def close(self):
        for p in self.procs:
            if p.poll() is None:
                p.terminate()
                try:
                    p.wait(timeout=5)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
        self.ex.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.ctx)


@pytest.fixture
def graph(tmp_path, monkeypatch):
    g = Graph(tmp_path, monkeypatch)
    yield g
    g.close()


class EchoController:
    """Answers every /joint_states stamp on /joint_commands; ``plan(stamp_ns)`` may return a
    JointTrajectory to send instead of the empty answer."""

    def __init__(self, node, plan=None):
        self.states: list[JointState] = []
        self.plan = plan
        self.pub = node.create_publisher(JointTrajectory, '/joint_commands', QOS)
        self.sub = node.create_subscription(JointState, '/joint_states', self._on_state, QOS)

    def _on_state(self, msg: JointState) -> None:
        self.states.append(msg)
        out = self.plan(_ns(msg.header.stamp)) if self.plan else None
        if out is None:
            out = JointTrajectory()
        out.header.stamp = msg.header.stamp
        self.pub.publish(out)


def head_plan(start_ns: int):
    def plan(ns):
        if ns == start_ns:
            traj = JointTrajectory()
            traj.joint_names = ['HeadYaw']
            point = JointTrajectoryPoint(positions=[0.5])
            point.time_from_start.nanosec = 300_000_000        # 0.3 s after the stamp
            traj.points = [point]
            return traj
        return None
    return plan


def test_lockstep_echo_topics_stamps_and_trajectory(graph):
    node = graph.node
    got = {'clock': [], 'imu': [], 'fsr': [], 'com': [], 'fallen': []}
    node.create_subscription(Clock, '/clock', lambda m: got['clock'].append(_ns(m.clock)), QOS)
    node.create_subscription(Imu, '/imu', got['imu'].append, QOS)
    node.create_subscription(JointState, '/fsr', got['fsr'].append, QOS)
    node.create_subscription(PointStamped, '/sim/ground_truth/com', got['com'].append, QOS)
    node.create_subscription(Bool, '/sim/ground_truth/fallen', got['fallen'].append, QOS)
    got['diag'] = []
    node.create_subscription(DiagnosticArray, '/diagnostics', got['diag'].append, QOS)
    echo = EchoController(node, head_plan(1_000_000_000))     # move the head at t = 1.0 s
    push_pub = node.create_publisher(WrenchStamped, '/sim/push', QOS)
    bad_pub = node.create_publisher(JointTrajectory, '/joint_stiffness', QOS)
    proc = graph.start_bridge('startup_wait_s:=20.0', 'lockstep_timeout_s:=2.0')
    assert graph.spin_until(lambda: len(echo.states) > 0, 30.0), 'no /joint_states'
    assert graph.spin_until(lambda: _ns(echo.states[-1].header.stamp) >= 2_000_000_000, 60.0)
    stamps = np.array([_ns(m.header.stamp) for m in echo.states])
    # Lockstep: every cycle published once, 10 ms apart in sim time, nothing skipped.
    assert np.all(np.diff(stamps) == 10_000_000)
    assert stamps[0] % 10_000_000 == 0
    assert set(stamps.tolist()) <= set(got['clock'])
    js = echo.states[-1]
    assert list(js.name) == list(JOINT_NAMES) and len(js.effort) == 26
    # The head followed the trajectory: 0.5 rad by 1.3 s (+ 40 ms dead time + servo lag).
    head = {(_ns(m.header.stamp)): m.position[HEAD] for m in echo.states}
    assert abs(head[1_000_000_000]) < 0.01
    assert abs(head[1_030_000_000] - head[1_000_000_000]) < 0.005    # dead time: not yet moving
    assert head[2_000_000_000] == pytest.approx(0.5, abs=0.01)
    imu = got['imu'][-1]
    assert imu.header.frame_id == 'imu' and imu.orientation_covariance[0] == -1.0
    assert imu.linear_acceleration.z == pytest.approx(9.81, abs=0.3)
    fsr = got['fsr'][-1]
    assert len(fsr.name) == 8 and fsr.name[0] == 'LFsrFL' and len(fsr.position) == 0
    assert sum(fsr.effort) == pytest.approx(5.006 * 9.81, rel=0.25)  # noise on: +-20 % cells
    assert got['com'][-1].point.z == pytest.approx(0.26, abs=0.01)
    assert got['com'][-1].header.frame_id == 'world'
    assert got['fallen'] and not got['fallen'][-1].data
    diag = {kv.key: kv.value for kv in got['diag'][-1].status[0].values}
    assert int(diag['answered']) >= 100 and got['diag'][-1].status[0].message == 'lockstep'

    # Garbage stiffness command: rejected with a log line, robot keeps standing.
    bad = JointTrajectory()
    bad.joint_names = ['NoSuchJoint']
    bad.points = [JointTrajectoryPoint(positions=[0.0])]
    bad_pub.publish(bad)
    # A hard push knocks it over; /sim/reset stands it up again, the clock keeps running.
    wrench = WrenchStamped()
    wrench.header.frame_id = 'base_link@0.3'
    wrench.wrench.force.x = 120.0
    assert graph.spin_until(lambda: push_pub.get_subscription_count() > 0, 10.0)
    push_pub.publish(wrench)
    n_before = len(got['fallen'])
    assert graph.spin_until(lambda: any(m.data for m in got['fallen'][n_before:]), 30.0), \
        'push did not knock the robot over'
    client = node.create_client(Trigger, '/sim/reset')
    assert client.wait_for_service(timeout_sec=10.0)
    future = client.call_async(Trigger.Request())
    graph.ex.spin_until_future_complete(future, timeout_sec=10.0)
    assert future.done() and future.result().success
    t_reset = echo.states[-1].header.stamp
    assert graph.spin_until(lambda: _ns(echo.states[-1].header.stamp) > _ns(t_reset) + 300_000_000,
                            30.0)
    assert not got['fallen'][-1].data
    assert got['com'][-1].point.z == pytest.approx(0.26, abs=0.01)
    assert graph.stop(proc) == 0
    log = (graph.tmp / 'bridge0.log').read_text()
    assert 'NoSuchJoint' in log and 'controller connected' in log


def test_free_run_without_controller(graph):
    node = graph.node
    states: list[JointState] = []
    node.create_subscription(JointState, '/joint_states', states.append, QOS)
    graph.start_bridge('noise_enabled:=false')
    assert graph.spin_until(lambda: len(states) > 100, 40.0), 'bridge does not run free'
    stamps = np.array([_ns(m.header.stamp) for m in states])
    assert np.all(np.diff(stamps) > 0) and np.all(stamps % 10_000_000 == 0)
    assert np.median(np.diff(stamps)) == 10_000_000           # 100 Hz in sim time
    standing = np.array(states[-1].position)
    assert standing[JOINT_NAMES.index('LKneePitch')] == pytest.approx(0.7524, abs=0.02)


def test_silent_controller_counts_misses_then_runs_free(graph):
    node = graph.node
    states: list[JointState] = []
    diags: list[DiagnosticArray] = []
    node.create_subscription(JointState, '/joint_states', states.append, QOS)
    node.create_subscription(DiagnosticArray, '/diagnostics', diags.append, QOS)
    node.create_publisher(JointTrajectory, '/joint_commands', QOS)    # never answers
    graph.start_bridge('lockstep_timeout_s:=0.1', 'lockstep_free_after_misses:=3',
                       'startup_wait_s:=20.0')
    assert graph.spin_until(lambda: len(states) > 150 and diags, 60.0)
    values = {kv.key: kv.value for kv in diags[-1].status[0].values}
    assert int(values['misses']) >= 3 and int(values['answered']) == 0
    assert diags[-1].status[0].message == 'free running'
    assert values['fallen'] == 'False'                          # held the standing pose


def _recorded_run(graph, tag):
    echo = EchoController(graph.node, head_plan(500_000_000))
    proc = graph.start_bridge('startup_wait_s:=20.0', 'lockstep_timeout_s:=2.0', 'noise_seed:=11')
    assert graph.spin_until(lambda: echo.states and
                            _ns(echo.states[-1].header.stamp) >= 1_000_000_000, 60.0), tag
    graph.stop(proc)
    graph.node.destroy_subscription(echo.sub)
    graph.node.destroy_publisher(echo.pub)
    return {(_ns(m.header.stamp)): tuple(m.position) for m in echo.states
            if _ns(m.header.stamp) <= 1_000_000_000}


def test_lockstep_determinism_through_the_node(graph):
    a = _recorded_run(graph, 'first run')
    b = _recorded_run(graph, 'second run')
    common = sorted(set(a) & set(b))
    assert common and common[-1] == 1_000_000_000 and len(common) > 50
    assert all(a[k] == b[k] for k in common)
    assert a[1_000_000_000][HEAD] > 0.3                         # the command was executed


def test_realtime_mode_runs_and_follows(graph):
    states: list[JointState] = []
    graph.node.create_subscription(JointState, '/joint_states', states.append, QOS)
    pub = graph.node.create_publisher(JointTrajectory, '/joint_commands', QOS)
    proc = graph.start_bridge('clock_mode:=realtime', 'noise_enabled:=false',
                              'realtime_factor:=4.0')
    assert graph.spin_until(lambda: len(states) > 5 and pub.get_subscription_count() > 0, 30.0)
    traj = JointTrajectory()                    # zero stamp = now; ClearAll via frame_id
    traj.header.frame_id = 'ClearAll'
    traj.joint_names = ['HeadYaw']
    point = JointTrajectoryPoint(positions=[-0.4])
    point.time_from_start.nanosec = 200_000_000
    traj.points = [point]
    pub.publish(traj)
    n0 = len(states)
    assert graph.spin_until(lambda: len(states) > n0 + 60, 30.0)
    assert states[-1].position[HEAD] == pytest.approx(-0.4, abs=0.01)
    stamps = np.array([_ns(m.header.stamp) for m in states])
    assert np.all(np.diff(stamps) > 0) and np.all(stamps % 10_000_000 == 0)
    assert graph.stop(proc) == 0
