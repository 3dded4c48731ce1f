"""``goal_walker``: a goal pose → a plan (Dubins / turn in place / side step, by time) → velocity
commands that follow it closed loop on odometry.

Topics and services (relative names; in the root namespace ``/goal_pose`` etc.):

- sub ``goal_pose`` (geometry_msgs/PoseStamped): header.frame_id ``odom`` (absolute) or
  ``base_footprint`` (relative to the robot's odometry pose when the goal arrives); the yaw of the
  orientation is the final heading. Rejected with a warning (nothing else changes): other frames,
  NaN/inf, a quaternion whose norm is off by more than ``goal_walker.quaternion_tolerance``, a goal
  farther than ``goal_walker.max_goal_distance_m``, no /odom yet. A valid goal replaces the active
  one and is planned from where the robot is now.
- sub ``odom`` (nav_msgs/Odometry, ``odom`` → ``base_footprint``): each message runs one follower
  step (:class:`nao_walk.planning.path_follower.PathFollower`) and publishes one ``cmd_vel``.
- pub ``plan`` (nav_msgs/Path, frame ``odom``): the chosen plan's samples (tangent headings), once
  per goal.
- pub ``cmd_vel`` (geometry_msgs/Twist): linear.x, linear.y [m/s], angular.z [rad/s] while walking
  to a goal; one zero twist when the goal ends (arrived, cancelled, odometry lost).
- sub ``cmd_vel``: a Twist this node did not publish (compared with its last 100 commands) and
  sent after the goal (DDS source timestamps; one in flight from before does not count) while a
  goal is active aborts the goal: the manual command wins, this node sends nothing more (no zero
  twist, no stop) and the walking engine follows the manual command.
- pub ``~/progress`` (diagnostic_msgs/DiagnosticStatus), every ``goal_walker.progress_period_s``
  (node clock) and on every state change: name ``goal_walker``, level OK (idle, walking, arrived) or
  WARN (aborted), message = state, values (KeyValue): state, distance_m, yaw_error_rad (goal −
  robot, odometry), plan, segments, planned_s, elapsed_s, goal_x_m, goal_y_m, goal_yaw_rad (odom),
  mode (forward, turn, shift, approach, stop), reason.
- srv ``~/cancel`` (std_srvs/Trigger): aborts the active goal, zero twist, ``walk/stop``.
- client ``walk/stop`` (std_srvs/Trigger): called after arrival/abort/cancel when
  ``goal_walker.stop_on_arrival`` (not after a manual /cmd_vel).

Parameters: every key of config/goal.yaml as ``<section>.<key>`` (limits, planner, sampling,
follower, goal_walker). Node clock only (use_sim_time): the follower runs on /odom stamps, the progress and
odometry watchdog timer on the node clock.
"""
from __future__ import annotations

import math
from collections import deque

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry, Path
from rclpy.node import Node
from std_srvs.srv import Trigger

from nao_walk.interfaces.parameters import refuse_live_changes
from nao_walk.description.resources import load_config
from nao_walk.interfaces import topics as wt
from nao_walk.interfaces.stamps import stamp_to_s
from nao_walk.nodes.input_health import InputHealth
from nao_walk.nodes.ros_io import CONTROL_QOS, declare_section, spin_node
from nao_walk.planning.goal_config import SECTIONS, GoalConfig, goal_config_from_dict
from nao_walk.planning.legged_plan import Plan, best_plan
from nao_walk.planning.path_follower import FollowCommand, FollowState, PathFollower
from nao_walk.description.transforms import quaternion_wxyz_of_yaw, yaw_of_quaternion_wxyz
from nao_walk.planning.pose2d import Pose2D
from nao_walk.planning.sampled_path import SampledPath, sample_plan
from nao_walk.planning.segments import SegmentError

GOAL_FRAMES = ('odom', 'base_footprint')
OWN_COMMANDS_KEPT = 100


class GoalRejected(ValueError):
    """A goal that is not walked (the message says why)."""


def goal_in_odom(frame: str, px: float, py: float, q: tuple[float, float, float, float],
                 robot: Pose2D | None, max_distance_m: float, quaternion_tolerance: float) -> Pose2D:
    """The goal pose in ``odom`` or :class:`GoalRejected` (rules in the module docstring)."""
    if frame not in GOAL_FRAMES:
        raise GoalRejected(f'frame {frame!r} not supported (use {" or ".join(GOAL_FRAMES)})')
    values = (px, py) + tuple(q)
    if not all(math.isfinite(v) for v in values):
        raise GoalRejected(f'non-finite pose {values}')
    norm = math.sqrt(sum(v * v for v in q))
    if abs(norm - 1.0) > quaternion_tolerance:
        raise GoalRejected(f'orientation quaternion not normalised (|q| = {norm:.4f})')
    if robot is None:
        raise GoalRejected('no odom received yet')
    x, y, z, w = (v / norm for v in q)
    pose = Pose2D(px, py, yaw_of_quaternion_wxyz((w, x, y, z)))
    goal = robot.compose(pose) if frame == 'base_footprint' else pose
    d = robot.distance(goal)
    if d > max_distance_m:
        raise GoalRejected(f'goal {d:.2f} m away, beyond max_goal_distance_m = {max_distance_m:g}')
    return goal


def goal_walker_parameters(node: Node) -> GoalConfig:
    """Declare config/goal.yaml's keys as ``<section>.<key>`` parameters; build the config."""
    cfg = load_config('goal')
    for section in SECTIONS:
        values = cfg.get(section) or {}
        cfg[section] = {**values, **declare_section(node, section, values)}
    return goal_config_from_dict(cfg)


class GoalWalkerNode(Node):
    def __init__(self, **node_kwargs) -> None:
        super().__init__('goal_walker', **node_kwargs)
        refuse_live_changes(self)      # parameters are read at start
        self.cfg = goal_walker_parameters(self)
        self.robot: Pose2D | None = None
        self.follower: PathFollower | None = None
        self.path: SampledPath | None = None
        self.last: FollowCommand | None = None
        self.state = FollowState.IDLE
        self.reason = ''
        self.odom_count = 0
        self._goal_t = 0.0
        self._odom_t = 0.0
        self._last_odom_s: float | None = None       # node clock [s] at the last /odom
        self._stale_at_count: int | None = None      # odom_count when /odom first looked stale
        self._goal_sent_ns = 0                       # publisher's source stamp of the goal
        self._own: deque[tuple[float, float, float]] = deque(maxlen=OWN_COMMANDS_KEPT)
        self.pub_cmd = self.create_publisher(Twist, wt.relative(wt.CMD_VEL), CONTROL_QOS)
        self.pub_plan = self.create_publisher(Path, wt.relative(wt.PLAN), CONTROL_QOS)
        self.pub_progress = self.create_publisher(DiagnosticStatus, '~/progress', CONTROL_QOS)
        self.create_subscription(PoseStamped, wt.relative(wt.GOAL_POSE), self._on_goal,
                                 CONTROL_QOS)
        self.create_subscription(Odometry, wt.relative(wt.ODOM), self._on_odom, CONTROL_QOS)
        self.create_subscription(Twist, wt.relative(wt.CMD_VEL), self._on_cmd_vel, CONTROL_QOS)
        self.create_service(Trigger, '~/cancel', self._on_cancel)
        self.stop_client = self.create_client(Trigger, wt.relative(wt.WALK_STOP))
        self.create_timer(self.cfg.walker.progress_period_s, self._on_timer)
        self.health = InputHealth(self)

    # ------------------------------------------------------------------ helpers
    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _publish_twist(self, vx: float, vy: float, wz: float) -> None:
        msg = Twist()
        msg.linear.x, msg.linear.y, msg.angular.z = float(vx), float(vy), float(wz)
        self._own.append((msg.linear.x, msg.linear.y, msg.angular.z))
        self.pub_cmd.publish(msg)

    def _finish(self, state: FollowState, reason: str, stop_walk: bool, zero: bool) -> None:
        """End the active goal in ``state``."""
        if self.follower is not None and self.follower.state == FollowState.WALKING:
            self.follower.abort(reason)
        self.state, self.reason = state, reason
        # one call site per severity: rclpy refuses a severity change at the same call site
        if state == FollowState.ARRIVED:
            self.get_logger().info(f'goal {state.value}: {reason}')
        else:
            self.get_logger().warning(f'goal {state.value}: {reason}')
        if zero:
            self._publish_twist(0.0, 0.0, 0.0)
        if stop_walk and self.cfg.walker.stop_on_arrival:
            if self.stop_client.service_is_ready():
                self.stop_client.call_async(Trigger.Request())
            else:
                self.get_logger().warning('walk/stop not available: the walk keeps stepping in place')
        self._publish_progress()

    @property
    def rejected(self) -> int:
        """Goals rejected so far."""
        return self.health.rejected.total

    def _reject(self, why: str) -> None:
        self.reason = f'goal rejected: {why}'
        self.health.reject('goal', f'goal: {why}')
        self._publish_progress()

    # ------------------------------------------------------------------ inputs
    def _on_goal(self, msg: PoseStamped, info: dict) -> None:
        p, o = msg.pose.position, msg.pose.orientation
        try:
            goal = goal_in_odom(msg.header.frame_id, p.x, p.y, (o.x, o.y, o.z, o.w), self.robot,
                                self.cfg.walker.max_goal_distance_m,
                                self.cfg.walker.quaternion_tolerance)
            plan = best_plan(self.robot, goal, self.cfg.planner, self.cfg.limits)
        except (GoalRejected, SegmentError) as exc:
            self._reject(str(exc))
            return
        replaced = self.state == FollowState.WALKING
        self._goal_sent_ns = int(info['source_timestamp'])
        self.path = sample_plan(plan, self.cfg.sampling)
        self.follower = PathFollower(self.path, self._odom_t, self.cfg.follower, self.cfg.limits)
        self._goal_t = self._odom_t
        self.state, self.reason, self.last = FollowState.WALKING, '', None
        self.pub_plan.publish(self._path_msg(self.path))
        self.get_logger().info(
            f'goal ({goal.x:.2f}, {goal.y:.2f}, {goal.yaw:.2f}) in odom'
            f'{" replaces the active goal" if replaced else ""}: {plan.name} ({plan.word}), '
            f'{plan.length_m:.2f} m, planned {plan.duration_s:.1f} s')
        self._publish_progress()

    def _on_odom(self, msg: Odometry) -> None:
        p, o = msg.pose.pose.position, msg.pose.pose.orientation
        vals = (p.x, p.y, o.x, o.y, o.z, o.w)
        if not all(math.isfinite(v) for v in vals):
            self.get_logger().warning(f'odom ignored: non-finite {vals}', throttle_duration_sec=2.0)
            return
        self.robot = Pose2D(p.x, p.y, yaw_of_quaternion_wxyz((o.w, o.x, o.y, o.z)))
        self.odom_count += 1
        self._odom_t = stamp_to_s(msg.header.stamp)
        self._last_odom_s = self._now_s()
        if self.state != FollowState.WALKING or self.follower is None:
            return
        cmd = self.follower.update(self.robot, self._odom_t)
        self.last = cmd
        if cmd.state == FollowState.WALKING:
            self._publish_twist(*cmd.twist)
        else:
            self._finish(cmd.state, self.follower.reason, stop_walk=True, zero=True)

    def _on_cmd_vel(self, msg: Twist, info: dict) -> None:
        vals = (msg.linear.x, msg.linear.y, msg.angular.z)
        if vals in self._own:
            self._own.remove(vals)
            return
        # a command sent before the goal (still in flight when it arrived) does not override it
        if int(info['source_timestamp']) < self._goal_sent_ns:
            return
        if self.state == FollowState.WALKING and self.cfg.walker.foreign_cmd_vel_aborts:
            self._finish(FollowState.ABORTED, f'manual /cmd_vel {vals} from another node wins',
                         stop_walk=False, zero=False)

    def _on_cancel(self, request, response):
        if self.state != FollowState.WALKING:
            response.success, response.message = False, f'no active goal (state {self.state.value})'
            return response
        self._finish(FollowState.ABORTED, 'cancelled', stop_walk=True, zero=True)
        response.success, response.message = True, 'goal cancelled, walk stopped'
        return response

    def _on_timer(self) -> None:
        if (self.state == FollowState.WALKING and self._last_odom_s is not None
                and self._now_s() - self._last_odom_s > self.cfg.walker.odom_timeout_s):
            # judged on the second tick: after this process was starved, the clock jumps ahead
            # before the /odom already queued is delivered (a CI run aborted a goal with 'no odom
            # for 1.82 s' while the estimator published every cycle); a real loss stays stale
            if self._stale_at_count == self.odom_count:
                self._finish(FollowState.ABORTED,
                             f'no odom for {self._now_s() - self._last_odom_s:.2f} s',
                             stop_walk=True, zero=True)
                return
            self._stale_at_count = self.odom_count
        else:
            self._stale_at_count = None
        self._publish_progress()

    # ------------------------------------------------------------------ outputs
    def _path_msg(self, path: SampledPath) -> Path:
        out = Path()
        out.header.stamp = self.get_clock().now().to_msg()
        out.header.frame_id = 'odom'
        for i in range(len(path)):
            ps = PoseStamped()
            ps.header = out.header
            ps.pose.position.x, ps.pose.position.y = float(path.x[i]), float(path.y[i])
            w, x, y, z = quaternion_wxyz_of_yaw(float(path.yaw[i]))
            ps.pose.orientation.x, ps.pose.orientation.y = x, y
            ps.pose.orientation.z, ps.pose.orientation.w = z, w
            out.poses.append(ps)
        return out

    def _publish_progress(self) -> None:
        plan: Plan | None = self.path.plan if self.path is not None else None
        goal = plan.end if plan is not None else None
        values = {'state': self.state.value, 'reason': self.reason,
                  'plan': plan.name if plan else '', 'segments': plan.word if plan else ''}
        if goal is not None and self.robot is not None:
            dist = self.robot.distance(goal)
            yaw_err = math.remainder(goal.yaw - self.robot.yaw, 2 * math.pi)
            values.update(distance_m=f'{dist:.4f}', yaw_error_rad=f'{yaw_err:.4f}',
                          planned_s=f'{plan.duration_s:.2f}',
                          elapsed_s=f'{self._odom_t - self._goal_t:.2f}',
                          goal_x_m=f'{goal.x:.4f}', goal_y_m=f'{goal.y:.4f}',
                          goal_yaw_rad=f'{goal.yaw:.4f}',
                          mode=self.last.mode if self.last is not None else '')
        msg = DiagnosticStatus(name='goal_walker', message=self.state.value, hardware_id='')
        msg.level = DiagnosticStatus.WARN if self.state == FollowState.ABORTED else DiagnosticStatus.OK
        msg.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        self.pub_progress.publish(msg)


def main(args=None) -> int:
    return spin_node(GoalWalkerNode, args, events=False)


if __name__ == '__main__':
    raise SystemExit(main())
