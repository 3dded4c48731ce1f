"""Test fixture module: the whole walking graph (sim_bridge, state_estimator, lipm_model,
walking_engine, kinematics) as real processes, plus a recording rclpy node in the test process.

Each graph gets a random ROS_DOMAIN_ID (discovery limited to localhost), its own ROS_LOG_DIR and
one log file per process in ``tmp``. The processes are the venv's console scripts (next to
``sys.executable``), started with a clean copy of the environment. :meth:`WalkingGraph.close`
stops everything (SIGINT, wait, SIGKILL) and is safe to call twice.
"""
from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

from nao_walk.description.transforms import yaw_of_quaternion_wxyz
from nao_walk.interfaces.records import LipmRecord, RecordCodec, RecordError

BIN = Path(sys.executable).parent
CONTROLLERS = ('state_estimator', 'lipm_model', 'walking_engine', 'kinematics')
QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=200,
                 reliability=ReliabilityPolicy.RELIABLE)


def ns(stamp) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


class GraphError(RuntimeError):
    """The graph did not come up (the message holds the process log tails)."""


class WalkingGraph:
    """The five nodes as processes and a recorder node; all records are (stamp_ns, value)."""

    def __init__(self, tmp: Path) -> None:
        self.tmp = Path(tmp)
        self.domain = random.randint(120, 220)
        self.env = {k: v for k, v in os.environ.items() if k != '_ROS_WHEELS_BOOTSTRAP_COMPLETE'}
        self.env.update(ROS_DOMAIN_ID=str(self.domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                        ROS_LOG_DIR=str(self.tmp / 'ros_log'), MUJOCO_GL='egl',
                        PYTHONUNBUFFERED='1', RCUTILS_LOGGING_BUFFERED_STREAM='0')
        self._old_range = os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE')
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'   # the test process too
        self.procs: dict[str, subprocess.Popen] = {}
        self.logs: dict[str, Path] = {}
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=self.domain)
        self.node = rclpy.create_node('walking_graph_test', context=self.ctx,
                                      parameter_overrides=[Parameter('use_sim_time', value=True)])
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)
        self.clock: list[int] = []
        self.joint_states: list[int] = []
        self.commands: list[tuple[int, list[float]]] = []
        self.stiffness: list[tuple[int, list[float]]] = []
        self.lipm: list[tuple[int, LipmRecord]] = []    # (time of the last /clock [ns], record)
        self._lipm_codec = RecordCodec(LipmRecord)
        self.gait: list[tuple[int, str]] = []        # (time of the last /clock [ns], state)
        self.com_state: list[int] = []
        self.fallen: list[tuple[int, bool]] = []
        self.torso_z: list[tuple[int, float]] = []
        self.torso_x: list[tuple[int, float]] = []
        self.torso_planar: list[tuple[int, float, float, float]] = []   # (stamp, x, y, yaw)
        self.last_positions: list[float] = []
        self.health: dict[str, dict[str, str]] = {}   # /diagnostics: status name -> newest values
        n = self.node
        n.create_subscription(Clock, '/clock', lambda m: self.clock.append(ns(m.clock)), QOS)
        n.create_subscription(JointState, '/joint_states', self._on_joints, QOS)
        n.create_subscription(JointTrajectory, '/joint_commands', lambda m: self.commands.append(
            (ns(m.header.stamp), list(m.points[0].positions) if m.points else [])), QOS)
        n.create_subscription(JointTrajectory, '/joint_stiffness', lambda m: self.stiffness.append(
            (ns(m.header.stamp), list(m.points[0].positions) if m.points else [])), QOS)
        n.create_subscription(JointState, '/walk/lipm', self._on_lipm, QOS)
        n.create_subscription(String, '/walk/gait_state', lambda m: self.gait.append(
            (self.now_ns(), m.data)), QOS)
        n.create_subscription(Odometry, '/walk/com_state',
                              lambda m: self.com_state.append(ns(m.header.stamp)), QOS)
        n.create_subscription(Bool, '/sim/ground_truth/fallen', lambda m: self.fallen.append(
            (self.now_ns(), bool(m.data))), QOS)
        n.create_subscription(Odometry, '/sim/ground_truth/torso', self._on_torso, QOS)
        n.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics, QOS)
        self.pub_cmd_vel = n.create_publisher(Twist, '/cmd_vel', QOS)
        self.pub_push = n.create_publisher(WrenchStamped, '/sim/push', QOS)
        self.srv = {name: n.create_client(Trigger, name)
                    for name in ('/walk/start', '/walk/stop', '/walk/reset', '/sim/reset',
                                 '/sim/start')}

    # -------------------------------------------------------------------- recording
    def _on_joints(self, msg: JointState) -> None:
        self.joint_states.append(ns(msg.header.stamp))
        self.last_positions = list(msg.position)

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            self.health[status.name] = {kv.key: kv.value for kv in status.values}

    def _on_torso(self, msg: Odometry) -> None:
        p = msg.pose.pose.position
        self.torso_z.append((ns(msg.header.stamp), p.z))
        self.torso_x.append((ns(msg.header.stamp), p.x))
        q = msg.pose.pose.orientation
        self.torso_planar.append((ns(msg.header.stamp), p.x, p.y,
                                  yaw_of_quaternion_wxyz((q.w, q.x, q.y, q.z))))

    def _on_lipm(self, msg: JointState) -> None:
        try:
            self.lipm.append((self.now_ns(), self._lipm_codec.from_msg(msg)[0]))
        except RecordError:
            pass

    def now_ns(self) -> int:
        """Latest sim time seen on /clock (0 before the first message)."""
        return self.clock[-1] if self.clock else 0

    def sim_s(self) -> float:
        return self.now_ns() * 1e-9

    # -------------------------------------------------------------------- processes
    def start(self, name: str, *params: str) -> subprocess.Popen:
        cmd = [str(BIN / name), '--ros-args']
        for p in params:
            cmd += ['-p', p]
        log_path = self.tmp / f'{name}.log'
        with open(log_path, 'ab') as log:
            proc = subprocess.Popen(cmd, env=self.env, stdout=log, stderr=subprocess.STDOUT)
        self.procs[name] = proc
        self.logs[name] = log_path
        return proc

    def log(self, name: str) -> str:
        path = self.logs.get(name)
        return path.read_text(errors='replace') if path and path.exists() else ''

    def tails(self, lines: int = 15) -> str:
        out = []
        for name in self.logs:
            text = self.log(name).splitlines()[-lines:]
            rc = self.procs[name].poll()
            out.append(f'--- {name} (rc {rc}) ---\n' + '\n'.join(text))
        return '\n'.join(out)

    def kill(self, name: str) -> None:
        """SIGKILL one node (a crash, no clean shutdown)."""
        proc = self.procs[name]
        proc.kill()
        proc.wait(timeout=10)

    def alive(self, name: str) -> bool:
        return self.procs[name].poll() is None

    def bring_up(self, discovery_timeout_s: float = 90.0, *bridge_params: str,
                 before_bridge=None, composed: bool = False, hold: bool = False) -> None:
        """Start the four controller nodes (``composed``: as one walking_controller process),
        wait until the test node sees their endpoints (a loaded 2-core machine needs ~40 s to
        start them), call ``before_bridge()``, then start the bridge (it waits for the
        controller itself) and wait for the first /walk/lipm. ``hold``: the bridge holds cycle 0
        until every subscription of the test node on the sensors and /joint_commands is matched,
        then /sim/start releases it (so a recorder sees the graph's first cycle)."""
        for name in ('walking_controller',) if composed else CONTROLLERS:
            self.start(name, 'use_sim_time:=true')
        n = self.node

        def chain_subscribed() -> bool:     # composed, the chain is handed over in process
            return composed or (
                n.count_subscribers('/walk/gait_command') > 1 and n.count_subscribers('/walk/lipm') > 1
                and n.count_subscribers('/walk/targets') > 0 and n.count_subscribers('/walk/com_state') > 0)

        ready = self.spin_until(lambda: (
            n.count_publishers('/joint_commands') > 0 and n.count_publishers('/walk/targets') > 0
            and n.count_publishers('/walk/com_state') > 0 and n.count_publishers('/walk/lipm') > 0
            and n.count_publishers('/walk/gait_command') > 0 and chain_subscribed()
            and n.count_subscribers('/joint_states') > 0 and n.count_subscribers('/imu') > 0
            and n.count_subscribers('/fsr') > 0
            and all(c.service_is_ready() for name, c in self.srv.items()
                    if name.startswith('/walk/'))), discovery_timeout_s)
        if not ready:
            raise GraphError('controller nodes not discovered\n' + self.tails())
        # the inner links matched (each node's /diagnostics chain_matched; kinematics' link is the
        # bridge, not started yet), or cycle 0 is lost between two nodes and stepped unanswered
        inner = ('state_estimator', 'lipm_model', 'walking_engine')
        if not self.spin_until(lambda: all(self.health.get(f'/{name}', {}).get('chain_matched') == 'true'
                                           for name in inner), discovery_timeout_s):
            raise GraphError(f'chain links not matched: {self.health}\n' + self.tails())
        if before_bridge is not None:
            before_bridge()
        self.start('sim_bridge', 'startup_wait_s:=10.0', 'start_peers:=state_estimator', *bridge_params,
                   *(('start_on_request:=true',) if hold else ()))
        if hold:
            watched = ('/joint_states', '/imu', '/fsr', '/joint_commands')

            def recorder_matched() -> bool:
                return (self.srv['/sim/start'].service_is_ready()
                        and all(s.get_publisher_count() > 0 for s in n.subscriptions
                                if s.topic_name in watched))
            if not self.spin_until(recorder_matched, discovery_timeout_s):
                raise GraphError('the bridge\'s sensors never matched the recorder\n' + self.tails())
            # discovery is not matching: give every reader/writer pair of the chain a moment
            # (as nao_scenario does), so the first cycles are answered too
            self.spin_until(lambda: False, 2.0)
            res = self.call('/sim/start', 30.0)
            if res is None or not res.success:
                raise GraphError(f'/sim/start failed: {res}\n' + self.tails())
        if not self.spin_until(lambda: self.lipm and self.gait and self.clock, discovery_timeout_s):
            raise GraphError('no /walk/lipm from the running graph\n' + self.tails())

    def close(self) -> None:
        for name, proc in reversed(list(self.procs.items())):
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
        for proc in self.procs.values():
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout=10)
        if self.ctx.ok():
            self.ex.shutdown()
            self.node.destroy_node()
            rclpy.shutdown(context=self.ctx)
        if self._old_range is None:
            os.environ.pop('ROS_AUTOMATIC_DISCOVERY_RANGE', None)
        else:
            os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = self._old_range

    # -------------------------------------------------------------------- interaction
    def spin_until(self, cond, timeout_s: float) -> bool:
        """Spin the recorder until ``cond()`` holds or ``timeout_s`` wall seconds passed."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if cond():
                return True
            self.ex.spin_once(timeout_sec=0.01)
        return bool(cond())

    def spin_sim(self, duration_s: float, timeout_s: float | None = None) -> bool:
        """Spin until the sim clock advanced ``duration_s``; False on wall timeout (default
        60 s + 20 x duration: the lockstep graph runs down to 0.1x real time on a loaded
        2-core machine)."""
        end = self.now_ns() + int(duration_s * 1e9)
        return self.spin_until(lambda: self.now_ns() >= end,
                               timeout_s if timeout_s is not None else 60.0 + 20.0 * duration_s)

    def call(self, service: str, timeout_s: float = 10.0) -> Trigger.Response | None:
        fut = self.srv[service].call_async(Trigger.Request())
        self.spin_until(fut.done, timeout_s)
        return fut.result() if fut.done() else None

    def recover(self, timeout_s: float = 30.0, gap_s: float = 0.0) -> bool:
        """/sim/reset (standing pose), ``gap_s`` sim seconds later /walk/reset (gait 'stand');
        True once the engine publishes 'stand' again."""
        for service in ('/sim/reset', '/walk/reset'):
            res = self.call(service)
            if res is None or not res.success:
                return False
            if service == '/sim/reset' and gap_s > 0 and not self.spin_sim(gap_s):
                return False
        t = self.now_ns()
        return self.spin_until(lambda: 'stand' in self.states_since(t + 1), timeout_s)

    def cmd_vel(self, vx: float, vy: float = 0.0, wz: float = 0.0) -> None:
        msg = Twist()
        msg.linear.x, msg.linear.y, msg.angular.z = float(vx), float(vy), float(wz)
        self.pub_cmd_vel.publish(msg)

    def push(self, fx: float, fy: float, fz: float = 0.0, duration_s: float = 0.3,
             body: str = 'base_link') -> None:
        msg = WrenchStamped()
        msg.header.frame_id = f'{body}@{duration_s:g}'
        msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = fx, fy, fz
        self.pub_push.publish(msg)

    # -------------------------------------------------------------------- views
    def states_since(self, t_ns: int) -> list[str]:
        return [s for t, s in self.gait if t >= t_ns]

    def supports_since(self, t_ns: int) -> list[int]:
        return [r.support for t, r in self.lipm if t >= t_ns]

    def fallen_since(self, t_ns: int) -> bool:
        return any(f for t, f in self.fallen if t >= t_ns)

    def fall_report(self, t_ns: int = 0) -> str:
        """Where the first fall after ``t_ns`` happened, with the pendulum data before it."""
        falls = [t for t, f in self.fallen if f and t >= t_ns]
        if not falls:
            return 'no fall'
        tf = falls[0]
        rows = [f'{t * 1e-9:.2f}s s_x={r.s_x:+.3f} s_y={r.s_y:+.3f} vx={r.predicted_vx:+.3f} '
                f'vy={r.predicted_vy:+.3f} sup={r.support:+d}'
                for t, r in self.lipm if tf - int(1.5e9) <= t <= tf][::10]
        states = sorted(set(s for t, s in self.gait if t >= tf))
        return (f'sim fell at {tf * 1e-9:.2f} s (window from {t_ns * 1e-9:.2f} s); engine states '
                f'after: {states}\n' + '\n'.join(rows))
