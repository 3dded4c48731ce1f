"""The ROS node of ``nao_scenario`` (node name ``nao_scenario``): plays a scenario's timeline in
sim time and records what the graph does.

Reproducible runs: the whole timeline is sent ahead, each event stamped with the sim time at
which it must act -- velocity, start and stop requests on /cmd_vel_stamped (TwistStamped, see
:mod:`nao_walk.gait.command_schedule`), pushes on /sim/push (WrenchStamped stamped with their
start, heading-frame forces turned by the bridge with the torso yaw of that cycle, see
:mod:`nao_walk.interfaces.push`). The walking engine and the bridge apply them at exactly that
cycle inside the lockstep, so a run does not depend on how fast this node (or anything else)
is. In lockstep mode the bridge holds cycle 0 until :meth:`start` has sent the timeline and
called /sim/start; scenario time 0 is then sim time ``START_S``. In realtime mode t = 0 is
``LEAD_S`` after the first ground-truth cycle seen once the node is ``armed``.
Fault-injection kills (:class:`~nao_walk.scenario.graph.Graph`) act when the node sees their
time pass (wall-time dependent by nature); /goal_pose is published once at t = 0; goal events
go out on /goal_pose (PoseStamped in their frame) when their time passes, and goal_walker then
drives /cmd_vel from /odom outside the lockstep (goal runs are not bit-reproducible).
In: /sim/ground_truth/*, /walk/*, /odom, /plan and /goal_walker/progress into a :class:`~nao_walk.scenario.report.Recording` with
scenario time [s].

rclpy is imported lazily in :func:`make_runner_node`, so the CLI's --help and validation need no
ROS.
"""
from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING

from nao_walk.description.transforms import yaw_of_quaternion_wxyz
from nao_walk.scenario.goal_report import GoalRecord
from nao_walk.scenario.report import LipmSample, PushRecord, Recording
from nao_walk.scenario.graph import Graph
from nao_walk.scenario.types import CmdVel, Event, Scenario, Timeline

if TYPE_CHECKING:
    from rclpy.node import Node

PROGRESS_EVERY_S = 2.0  # sim time between progress lines on stdout [s]
CMD_PERIOD_S = 0.1      # the command in force is recorded every 0.1 sim s [s]
START_S = 1.0           # lockstep: scenario t = 0 at this sim time (the standing robot settles) [s]
LEAD_S = 0.5            # realtime: t = 0 this long after the first cycle seen when armed [s]


def make_runner_node(scenario: Scenario, graph: Graph) -> Node:
    """The runner node for ``scenario``; kill events act on ``graph`` (rclpy must be initialised).

    The caller spins it, sets ``armed`` once the graph is ready (then, in lockstep mode, calls
    :meth:`start`) and stops at ``done``; ``rec``, ``executed``, ``gait_states`` and ``t0_ns``
    are read for the report.
    """
    import rclpy  # noqa: F401
    from geometry_msgs.msg import PointStamped, PoseStamped, TwistStamped, WrenchStamped
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from nav_msgs.msg import Odometry, Path
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Bool, String
    from std_srvs.srv import Trigger
    from nao_walk.interfaces import topics as wt
    from nao_walk.interfaces.records import LipmRecord, RecordCodec, RecordError
    from nao_walk.nodes.ros_io import SCHEDULE_QOS

    # deep queues: the runner records every sample even when it lags behind a loaded machine
    reliable = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    best_effort = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)
    lipm_codec = RecordCodec(LipmRecord)

    class ScenarioRunner(Node):
        """Thin node: timeline events -> messages; ground truth and /walk/* -> Recording."""

        def __init__(self) -> None:
            super().__init__('nao_scenario', parameter_overrides=[
                Parameter('use_sim_time', Parameter.Type.BOOL, True)])
            self.scenario = scenario
            self.rec = Recording()
            self.timeline = Timeline(scenario.events)
            self.t0_ns: int | None = None
            self.armed = False
            self.t = -1.0
            self.yaw = 0.0
            self.fallen = False
            self.done = False
            self.cmd = CmdVel()
            self.executed: list[dict] = []
            self.gt_count = 0
            self.last_gt_wall = time.monotonic()
            self._last_progress = -PROGRESS_EVERY_S
            self._progress_xy = None
            self._next_cmd_t = 0.0
            self.pub_sched = self.create_publisher(TwistStamped, wt.CMD_VEL_STAMPED, SCHEDULE_QOS)
            self.pub_push = self.create_publisher(WrenchStamped, wt.PUSH, QoSProfile(
                depth=1000, reliability=ReliabilityPolicy.RELIABLE))
            self.pub_goal = self.create_publisher(PoseStamped, '/goal_pose', QoSProfile(
                depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
            self.start_client = self.create_client(Trigger, wt.SIM_START)
            self.pub_goal_event = self.create_publisher(PoseStamped, '/goal_pose',
                                                        QoSProfile(depth=10))
            self.create_subscription(Odometry, wt.GT_TORSO, self._on_torso, reliable)
            self.create_subscription(Bool, wt.GT_FALLEN, self._on_fallen, reliable)
            self.create_subscription(PointStamped, wt.GT_COM,
                                     lambda m: self._point(self.rec.com, m), reliable)
            self.create_subscription(PointStamped, '/sim/ground_truth/zmp',
                                     lambda m: self._point(self.rec.zmp, m), reliable)
            self.create_subscription(Odometry, wt.COM_STATE, self._on_com_state, best_effort)
            self.create_subscription(JointState, wt.LIPM, self._on_lipm, best_effort)
            self.create_subscription(String, '/walk/gait_state', self._on_gait_state, best_effort)
            self.gait_states: list[list] = []
            self.goal_active = False
            self.odom_pose: tuple[float, float, float] | None = None
            self.create_subscription(Odometry, '/odom', self._on_odom, reliable)
            self.create_subscription(Path, '/plan', self._on_plan, reliable)
            self.create_subscription(DiagnosticStatus, '/goal_walker/progress',
                                     self._on_goal_progress, reliable)
            # controller node (base name) -> its chain writers matched every subscriber
            self.chain_matched: dict[str, bool] = {}
            self.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics,
                                     reliable)

        def _on_diagnostics(self, msg) -> None:
            for status in msg.status:
                for kv in status.values:
                    if kv.key == 'chain_matched':
                        self.chain_matched[status.name.rsplit('/', 1)[-1]] = kv.value == 'true'

        def schedule(self, t0_ns: int) -> None:
            """Send every timed request of the timeline, stamped ``t0_ns`` + its time."""
            self.t0_ns = t0_ns
            for ev in sorted(scenario.events, key=lambda e: (e.t_s, e.index)):
                stamp = _stamp(t0_ns + int(round(ev.t_s * 1e9)))
                if ev.kind in ('cmd_vel', 'start', 'stop'):
                    msg = TwistStamped()
                    msg.header.stamp = stamp
                    msg.header.frame_id = 'velocity' if ev.kind == 'cmd_vel' else ev.kind
                    if ev.kind == 'cmd_vel':
                        msg.twist.linear.x = ev.cmd_vel.vx_mps
                        msg.twist.linear.y = ev.cmd_vel.vy_mps
                        msg.twist.angular.z = ev.cmd_vel.wz_radps
                    self.pub_sched.publish(msg)
                elif ev.kind == 'push':
                    msg = WrenchStamped()
                    msg.header.stamp = stamp
                    msg.header.frame_id = ev.push.frame_id()
                    msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = \
                        ev.push.force_vector()
                    self.pub_push.publish(msg)

        def start(self) -> str | None:
            """Lockstep: send the timeline, then release the bridge's cycle 0 (/sim/start).
            Returns None, or why the start failed."""
            self.schedule(int(round(START_S * 1e9)))
            future = self.start_client.call_async(Trigger.Request())
            rclpy.spin_until_future_complete(self, future, timeout_sec=10.0)
            if not future.done():
                return f'{wt.SIM_START} did not answer'
            if not future.result().success:
                return f'{wt.SIM_START}: {future.result().message}'
            return None

        def _rel(self, stamp) -> float | None:
            if self.t0_ns is None:
                return None
            return (stamp.sec * 1_000_000_000 + stamp.nanosec - self.t0_ns) * 1e-9

        def _point(self, store: list, msg) -> None:
            t = self._rel(msg.header.stamp)
            if t is not None and t >= 0 and not self.done:
                store.append((t, msg.point.x, msg.point.y))

        def _on_com_state(self, msg) -> None:
            t = self._rel(msg.header.stamp)
            if t is not None and t >= 0 and not self.done:
                p = msg.pose.pose.position
                self.rec.com_state.append((t, p.x, p.y))

        def _on_lipm(self, msg) -> None:
            if self.t0_ns is None or self.done:
                return
            try:
                r = lipm_codec.from_msg(msg)[0]
            except RecordError:
                return
            self.rec.lipm.append(LipmSample(self.t, r.origin_x, r.origin_y, r.com_target_x,
                                            r.com_target_y, float(r.support)))

        def _on_gait_state(self, msg) -> None:
            if self.t0_ns is None or self.done:
                return
            if not self.gait_states or self.gait_states[-1][1] != msg.data:
                self.gait_states.append([round(max(self.t, 0.0), 3), msg.data])

        def _on_odom(self, msg) -> None:
            p, q = msg.pose.pose.position, msg.pose.pose.orientation
            self.odom_pose = (p.x, p.y, yaw_of_quaternion_wxyz((q.w, q.x, q.y, q.z)))
            t = self._rel(msg.header.stamp)
            if t is not None and t >= 0 and not self.done:
                self.rec.odom.append((t, *self.odom_pose))

        def _on_plan(self, msg) -> None:
            if self.t0_ns is not None and not self.done:
                self.rec.plans.append((max(self.t, 0.0), [ps.pose.position.x for ps in msg.poses],
                                       [ps.pose.position.y for ps in msg.poses]))

        def _on_goal_progress(self, msg) -> None:
            if self.t0_ns is None or self.done:
                return
            if not self.rec.goal_states or self.rec.goal_states[-1][1] != msg.message:
                self.rec.goal_states.append((max(self.t, 0.0), msg.message))

        def _on_fallen(self, msg) -> None:
            # std_msgs/Bool has no stamp: it belongs to the latest torso cycle (same publish cycle)
            self.fallen = self.fallen or bool(msg.data)
            if self.t0_ns is not None and not self.done:
                self.rec.fallen.append((max(self.t, 0.0), bool(msg.data)))

        def _on_torso(self, msg) -> None:
            self.gt_count += 1
            self.last_gt_wall = time.monotonic()
            stamp_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            if self.t0_ns is None:
                if not self.armed or scenario.clock_mode == 'lockstep':
                    return
                self.schedule(stamp_ns + int(round(LEAD_S * 1e9)))     # realtime mode
            if self.done or stamp_ns < self.t0_ns:
                return
            if not self.rec.torso:
                self._publish_goal()
            t = (stamp_ns - self.t0_ns) * 1e-9
            p, q = msg.pose.pose.position, msg.pose.pose.orientation
            self.yaw = yaw_of_quaternion_wxyz((q.w, q.x, q.y, q.z))
            self.t = t
            self.rec.torso.append((t, p.x, p.y, p.z, self.yaw))
            for ev in self.timeline.due(t):
                self._execute(ev, t)
            if t >= self._next_cmd_t - 1e-9:       # 10 Hz in sim time, exact at any sim speed
                self._record_cmd()
                self._next_cmd_t = (math.floor(t / CMD_PERIOD_S + 1e-6) + 1) * CMD_PERIOD_S
            if t - self._last_progress >= PROGRESS_EVERY_S - 1e-6:
                self._progress(t, p.x, p.y)
            if t >= scenario.duration_s - 1e-9:
                self.done = True

        def _progress(self, t: float, x: float, y: float) -> None:
            start = self.rec.torso[0]
            dist = ((x - start[1]) ** 2 + (y - start[2]) ** 2) ** 0.5
            speed = 0.0
            if self._progress_xy is not None and t > self._last_progress:
                px, py = self._progress_xy
                speed = ((x - px) ** 2 + (y - py) ** 2) ** 0.5 / (t - self._last_progress)
            print(f'[t = {t:6.2f} s] x {x:+.3f} m  y {y:+.3f} m  distance {dist:.3f} m  '
                  f'speed {speed:.3f} m/s  fallen {"YES" if self.fallen else "no"}', flush=True)
            self._last_progress, self._progress_xy = t, (x, y)

        def _record_cmd(self) -> None:
            if self.t0_ns is None or self.done or self.goal_active:
                return
            self.rec.cmd.append((self.t, self.cmd.vx_mps, self.cmd.vy_mps, self.cmd.wz_radps))

        def _publish_goal(self) -> None:
            if scenario.goal_pose is None:
                return
            g = PoseStamped()
            g.header.frame_id = 'world'
            g.header.stamp = self.get_clock().now().to_msg()
            g.pose.position.x, g.pose.position.y = scenario.goal_pose[0], scenario.goal_pose[1]
            g.pose.orientation.z = math.sin(scenario.goal_pose[2] / 2)
            g.pose.orientation.w = math.cos(scenario.goal_pose[2] / 2)
            self.pub_goal.publish(g)

        def _send_goal(self, ev: Event, t: float) -> None:
            g = ev.goal
            msg = PoseStamped()
            msg.header.frame_id = g.frame
            msg.header.stamp = self.get_clock().now().to_msg()
            msg.pose.position.x, msg.pose.position.y = g.x_m, g.y_m
            msg.pose.orientation.z = math.sin(g.yaw_rad / 2)
            msg.pose.orientation.w = math.cos(g.yaw_rad / 2)
            self.pub_goal_event.publish(msg)
            self.goal_active = True
            torso = self.rec.torso[-1] if self.rec.torso else None
            self.rec.goals.append(GoalRecord(
                t, g.x_m, g.y_m, g.yaw_rad, g.frame,
                (torso[1], torso[2], torso[4]) if torso else None, self.odom_pose))
            print(f'goal at t = {t:.2f} s: ({g.x_m:g}, {g.y_m:g}, {g.yaw_rad:g}) in {g.frame}',
                  flush=True)

        def _execute(self, ev: Event, t: float) -> None:
            """Note an event as its time passes (the graph acts on the scheduled copy)."""
            entry = {'t_s': round(t, 4), 'planned_t_s': ev.t_s, 'kind': ev.kind}
            if ev.kind in ('cmd_vel', 'stop'):
                self.goal_active = False
                self.cmd = ev.cmd_vel if ev.kind == 'cmd_vel' else CmdVel()
                entry['cmd_vel'] = [self.cmd.vx_mps, self.cmd.vy_mps, self.cmd.wz_radps]
                self._record_cmd()
            if ev.kind == 'goal':
                self._send_goal(ev, t)
                entry['goal'] = [ev.goal.x_m, ev.goal.y_m, ev.goal.yaw_rad, ev.goal.frame]
            if ev.kind == 'kill':
                entry['node'] = ev.node
                entry['killed'] = graph.kill(ev.node, t)
                print(f'kill at t = {t:.2f} s: {ev.node} '
                      f'{"SIGKILLed" if entry["killed"] else "not running"}', flush=True)
            if ev.kind == 'push':
                push = ev.push
                force = push.force_world(self.yaw)    # the torso yaw of this cycle, as the bridge
                self.rec.pushes.append(PushRecord(t, push.duration_s, push.force_N,
                                                  push.direction, force))
                entry.update(force_world_N=list(force), duration_s=push.duration_s)
                print(f'push at t = {t:.2f} s: {push.force_N:g} N {push.direction} for '
                      f'{push.duration_s:g} s ({push.impulse_Ns:g} N s)', flush=True)
            self.executed.append(entry)

    def _stamp(ns: int):
        from builtin_interfaces.msg import Time
        return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)

    return ScenarioRunner()
