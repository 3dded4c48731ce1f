"""``sim_bridge``: the simulated NAO as a ROS 2 node (thin layer over :class:`SimRobot`).

Every DCM cycle it publishes /clock, /joint_states, /imu, /fsr and /sim/ground_truth/* stamped
with the sim time of the cycle (topics without subscribers are skipped), then steps the
simulation one cycle; /diagnostics (lockstep answered/missed/rejected counters, rejections per kind,
MuJoCo instabilities) every 100 cycles and at once when MuJoCo reports an instability. Input contracts
(rejected whole, counted, logged at most once a second): :mod:`nao_sim_bridge.bridge_inputs`. Commands arrive on
/joint_commands and /joint_stiffness (JointTrajectory, see :mod:`nao_sim_bridge.ros_convert` for
the mapping and the header.frame_id mode convention), pushes on /sim/push (format in
:mod:`nao_walk.interfaces.push`; a push stamped in the future starts at the first cycle that
reaches its stamp, so scheduled pushes act at the same cycle in every run), /sim/reset
(std_srvs/Trigger) puts the robot back into the standing pose (the clock keeps running). With
``start_on_request`` the clock holds at 0 until /sim/start (std_srvs/Trigger) is called.

Clock modes (ROS parameter ``clock_mode``):

* ``lockstep`` (default): after publishing cycle k the node waits for the /joint_commands message
  whose header.stamp equals the stamp of cycle k (an empty trajectory is a valid answer). The
  wait is ``executor.spin_once(timeout)`` on the subscription (event driven, no sleep); after
  ``lockstep_timeout_s`` wall seconds the cycle counts as a miss and the last command holds.
  With no publisher on /joint_commands (no controller) it does not wait and runs as fast as it
  can, holding the standing pose; after ``lockstep_free_after_misses`` consecutive misses it also
  stops waiting until an answer to a recent stamp arrives again.
* ``realtime``: a steady-clock wall timer (``dcm_cycle_s / realtime_factor``) drives the cycles;
  this is the only wall timer, it paces the simulation itself (the node is the clock source).
"""
from __future__ import annotations

import bisect
import os
import signal
import time
from collections import deque
from typing import Any

if not os.environ.get('DISPLAY'):
    os.environ.setdefault('MUJOCO_GL', 'egl')   # read when mujoco is imported: headless rendering

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rclpy.signals import SignalHandlerOptions
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Bool
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

from nao_walk.interfaces.parameters import refuse_live_changes
from nao_walk.description.resources import load_config
from nao_walk.description.transforms import yaw_of_quaternion_wxyz
from nao_walk.interfaces.discovery import default_to_localhost, links_matched
from nao_walk.interfaces.push import heading_to_world
from nao_sim_bridge.bridge_inputs import (InputLimits, InputRejected, InstabilityWatch, RejectionLog,
                                          check_push, check_serialized_trajectory, check_stamp,
                                          check_stiffness)
from nao_sim_bridge.dcm_engine import Channel
from nao_sim_bridge.ros_convert import (GroundTruthMessages, SensorMessages,
                                        PushCommand, diagnostics_message,
                                        push_command, trajectory_command)
from nao_walk.interfaces.stamps import ns_to_stamp, stamp_to_ns
from nao_sim_bridge.sim_config import NODE_KEYS, SimConfigError, from_mapping
from nao_sim_bridge.sim_model import SimModelError
from nao_sim_bridge.sim_robot import SimRobot

RECENT_STAMPS = 100
MAX_PENDING_PUSHES = 1000    # scheduled pushes held at once (more are rejected)


class SimBridgeNode(Node):
    """The bridge node; :meth:`run` drives it (lockstep loop or realtime timer)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('sim_bridge', **kwargs)
        refuse_live_changes(self)      # parameters are read at start
        defaults = load_config('sim')
        values: dict[str, Any] = {}
        for key, default in defaults.items():
            if isinstance(default, dict):
                continue                          # motor table: config file only
            if isinstance(default, list):
                default = [float(v) for v in default]
            values[key] = self.declare_parameter(key, default).value
        node_only = {k: values.pop(k) for k in NODE_KEYS}
        self.config = from_mapping({**{k: v for k, v in defaults.items() if k not in NODE_KEYS},
                                    **values})
        self.robot = SimRobot(self.config)
        c = self.config
        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                              history=HistoryPolicy.KEEP_LAST)
        self.pub_clock = self.create_publisher(ClockMsg, '/clock', reliable)
        self.pub_joints = self.create_publisher(JointState, '/joint_states', reliable)
        self.pub_imu = self.create_publisher(Imu, '/imu', reliable)
        self.pub_fsr = self.create_publisher(JointState, '/fsr', reliable)
        # ground truth is for recorders, which may lag on a loaded machine: a reliable writer
        # keeps 10 s of it so a slow reader loses nothing (the control topics stay shallow)
        reliable = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                              history=HistoryPolicy.KEEP_LAST)
        self.pub_gt = {
            'torso': self.create_publisher(Odometry, '/sim/ground_truth/torso', reliable),
            'com': self.create_publisher(PointStamped, '/sim/ground_truth/com', reliable),
            'com_velocity': self.create_publisher(Vector3Stamped, '/sim/ground_truth/com_velocity',
                                                  reliable),
            'zmp': self.create_publisher(PointStamped, '/sim/ground_truth/zmp', reliable),
            'cop_left': self.create_publisher(PointStamped, '/sim/ground_truth/cop_left', reliable),
            'cop_right': self.create_publisher(PointStamped, '/sim/ground_truth/cop_right',
                                               reliable),
            'fallen': self.create_publisher(Bool, '/sim/ground_truth/fallen', reliable),
        }
        self.pub_diag = self.create_publisher(DiagnosticArray, '/diagnostics', reliable)
        self._all_pubs = {'joints': self.pub_joints, 'imu': self.pub_imu, 'fsr': self.pub_fsr,
                          **self.pub_gt}
        self._listeners = {name: False for name in self._all_pubs}
        self._listen_check = 0
        self._sent_joints = False
        # Creation order = execution order of messages that are ready in the same wait:
        # stiffness and pushes before the position answer that triggers the step.
        # Inputs are 1000 deep: a burst of bad messages must not push the controller's answer out
        # of the queue (a KEEP_LAST reader drops the oldest, whoever sent it); trajectories arrive
        # serialized: the point limit is checked before rclpy converts the points.
        inputs = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
        self.create_subscription(JointTrajectory, '/joint_stiffness', self._on_stiffness, inputs, raw=True)
        self.create_subscription(WrenchStamped, '/sim/push', self._on_push, inputs)
        self.create_service(Trigger, '/sim/start', self._on_start)
        self.sub_commands = self.create_subscription(JointTrajectory, '/joint_commands',
                                                     self._on_commands, inputs, raw=True)
        self.create_service(Trigger, '/sim/reset', self._on_reset)
        self.sensor_msgs = SensorMessages(self.robot.joint_names, self.robot.fsr_names,
                                          c.gyro_axes, c.gyro_noise_std_rad_s ** 2,
                                          c.accel_noise_std_m_s2 ** 2)
        self.gt_msgs = GroundTruthMessages()
        self._clock_msg = ClockMsg()
        self._fallen_msg = Bool()
        self.misses = 0
        self.answered = 0
        self.rejected = 0
        self._consecutive_misses = 0
        self._free = False
        self._waiting_ns: int | None = None
        self._got_answer = False
        self._recent: deque[int] = deque(maxlen=RECENT_STAMPS)
        self._callbacks = 0
        self._controller_check = 0
        self._controller = False
        self._others = False
        self._recorder = None
        self._record_every = max(1, int(node_only['record_every_n']))
        self._startup_wait_s = float(node_only['startup_wait_s'])
        self._start_on_request = bool(node_only['start_on_request'])
        self._start_peers = tuple(n.strip() for n in str(node_only['start_peers']).split(',') if n.strip())
        self._start_requested = False
        self._pending_pushes: list[tuple[int, int, PushCommand]] = []   # (stamp_ns, seq, push)
        self.limits = InputLimits(max_push_force_n=float(node_only['max_push_force_n']),
                                  max_push_torque_nm=float(node_only['max_push_torque_nm']),
                                  max_command_age_s=float(node_only['max_command_age_s']))
        self.rejections = RejectionLog()
        self.instability = InstabilityWatch()
        self._push_seq = 0
        if node_only['record_path']:
            from nao_sim_bridge.render import RenderError, RunRecorder
            try:
                self._recorder = RunRecorder(self.robot.model, node_only['record_path'])
                self.get_logger().info(f'recording every {self._record_every} cycles to '
                                       f'{self._recorder.path} ({self._recorder.mode})')
            except (RenderError, OSError) as exc:
                self.get_logger().error(f'recording disabled: {exc}')
        self._viewer = None
        if c.viewer:
            if os.environ.get('DISPLAY'):
                try:
                    import glfw
                    if not glfw.init():      # the viewer would hang on an unusable display
                        raise RuntimeError(f'cannot open display {os.environ["DISPLAY"]!r}')
                    import mujoco.viewer
                    self._viewer = mujoco.viewer.launch_passive(self.robot.model, self.robot.data)
                except Exception as exc:  # noqa: BLE001 - no usable X server / GL
                    self.get_logger().error(f'viewer unavailable, headless: {exc}')
            else:
                self.get_logger().warning('viewer requested but DISPLAY is not set; headless')
        self.get_logger().info(
            f'sim_bridge: {c.clock_mode}, cycle {c.dcm_cycle_s * 1e3:.0f} ms, physics '
            f'{c.physics_timestep_s * 1e3:g} ms, dead time {c.dead_time_s * 1e3:g} ms, '
            f'noise {"on (seed %d)" % c.noise_seed if c.noise_enabled else "off"}')

    # ------------------------------------------------------------------------ callbacks
    def _on_commands(self, data: bytes) -> None:
        self._callbacks += 1
        stamp_ns = self._apply_trajectory(data, Channel.POSITION)
        if stamp_ns == self._waiting_ns:
            self._got_answer = True
        elif self._free and stamp_ns in self._recent:
            self._free = False
            self._consecutive_misses = 0
            self.get_logger().info('lockstep: controller answers again, waiting resumed')

    def _on_stiffness(self, data: bytes) -> None:
        self._callbacks += 1
        self._apply_trajectory(data, Channel.STIFFNESS)

    def _apply_trajectory(self, data: bytes, channel: Channel) -> int | None:
        """Check a serialized JointTrajectory against the input contracts and hand it to the DCM
        engine; returns its stamp [ns] (also when rejected: the controller did answer that cycle;
        None if unreadable)."""
        msg = None
        try:
            check_serialized_trajectory(data, self.limits)
            msg = deserialize_message(data, JointTrajectory)
            cmd = trajectory_command(msg, self.limits)
            if cmd.times_from_start:
                check_stamp(cmd.stamp_ns, self.robot.time_ns, self.limits)
                if channel is Channel.STIFFNESS:
                    check_stiffness(cmd.names, cmd.values)
        except InputRejected as exc:
            self._reject(f'{channel.value} command rejected, holding: {exc}', exc.kind)
            return stamp_to_ns(msg.header.stamp) if msg is not None else exc.stamp_ns
        except Exception as exc:  # noqa: BLE001 - bytes rclpy cannot deserialize
            self._reject(f'{channel.value} command ignored: cannot deserialize ({exc})')
            return None
        if not cmd.times_from_start:
            self.robot.keepalive()
            return cmd.stamp_ns
        t0 = cmd.stamp_ns * 1e-9 if cmd.stamp_ns else None
        res = self.robot.command_trajectory(cmd.names, cmd.times_from_start, cmd.values, t0,
                                            cmd.mode, channel)
        if not res.accepted:
            self._reject(f'{channel.value} command rejected, holding: {res.reason}')
        elif res.clamped:
            self.get_logger().warning(f'{channel.value} command clamped: {"; ".join(res.clamped)}',
                                      throttle_duration_sec=2.0)
        return cmd.stamp_ns

    def _reject(self, text: str, kind: str = 'malformed') -> None:
        """Count a rejected input; log it unless a line was written less than a second ago."""
        self.rejected += 1
        line = self.rejections.record(kind, text, time.monotonic())
        if line is not None:
            self.get_logger().error(line)

    def _on_push(self, msg: WrenchStamped) -> None:
        self._callbacks += 1
        try:
            push = push_command(msg, self.config.default_push_body)
            check_push(push.force, push.torque, self.limits)
        except InputRejected as exc:
            self._reject(f'push rejected: {exc}', exc.kind)
            return
        if push.stamp_ns > self.robot.time_ns:
            if len(self._pending_pushes) >= MAX_PENDING_PUSHES:
                self._reject(f'push ignored: {MAX_PENDING_PUSHES} pushes already scheduled', 'push_queue_full')
                return
            self._push_seq += 1
            bisect.insort(self._pending_pushes, (push.stamp_ns, self._push_seq, push))
            return
        self._start_push(push)

    def _start_push(self, push: PushCommand) -> None:
        """Apply a push now (a heading-frame force turns with the torso's current yaw)."""
        if push.is_clear:
            self.robot.clear_push()
            return
        force, torque = push.force, push.torque
        if push.axes == 'heading':
            yaw = yaw_of_quaternion_wxyz(self.robot.data.xquat[self.robot.sim.base_body])
            force, torque = heading_to_world(force, yaw), heading_to_world(torque, yaw)
        try:
            self.robot.push(force, push.body, push.duration_s, torque)
        except KeyError as exc:
            self._reject(f'push ignored: {exc}')
            return
        self.get_logger().info(f'push {tuple(round(f, 3) for f in force)} N at {push.body} for '
                               f'{push.duration_s if push.duration_s else "until cleared"} '
                               f'at t = {self.robot.time_s:.3f} s')

    def _start_due_pushes(self) -> None:
        """Scheduled pushes whose stamp the simulation time has reached act in this cycle."""
        now = self.robot.time_ns
        while self._pending_pushes and self._pending_pushes[0][0] <= now:
            self._start_push(self._pending_pushes.pop(0)[2])

    def _on_start(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        self._callbacks += 1
        response.success = not self._start_requested
        response.message = ('simulation starts' if response.success
                            else f'already running (t = {self.robot.time_s:.3f} s)')
        self._start_requested = True
        return response

    def _on_reset(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        self._callbacks += 1
        self.robot.reset()
        response.success = True
        response.message = f'standing pose at t = {self.robot.time_s:.3f} s'
        self.get_logger().info(f'/sim/reset: {response.message}')
        return response

    # ---------------------------------------------------------------------------- cycle
    def publish_cycle(self) -> int:
        """Publish /clock, sensors and ground truth of the current cycle; returns its stamp [ns].

        Topics without subscribers are skipped (message conversion is most of the cost); the
        subscriber counts are refreshed every 10 cycles, so a new subscriber gets data within
        10 cycles of discovery."""
        robot = self.robot
        ns = robot.time_ns
        stamp = ns_to_stamp(ns)
        self._clock_msg.clock = stamp
        self.pub_clock.publish(self._clock_msg)
        if self._listen_check <= 0:
            self._listeners = {name: pub.get_subscription_count() > 0
                               for name, pub in self._all_pubs.items()}
            self._listen_check = 10
        self._listen_check -= 1
        on = self._listeners
        self._sent_joints = on['joints']
        if on['joints'] or on['imu'] or on['fsr']:
            self.sensor_msgs.fill(robot.sensors, stamp)
            if on['joints']:
                self.pub_joints.publish(self.sensor_msgs.joint_state)
            if on['imu']:
                self.pub_imu.publish(self.sensor_msgs.imu)
            if on['fsr']:
                self.pub_fsr.publish(self.sensor_msgs.fsr)
        if self.config.publish_ground_truth and any(on[k] for k in self.pub_gt):
            gt = robot.ground_truth()
            self.gt_msgs.fill(gt, stamp)
            g = self.gt_msgs
            self._fallen_msg.data = bool(gt.fallen)
            for key, msg in (('torso', g.torso), ('com', g.com), ('com_velocity', g.com_velocity),
                             ('zmp', g.zmp), ('cop_left', g.cop_left), ('cop_right', g.cop_right),
                             ('fallen', self._fallen_msg)):
                if on[key]:
                    self.pub_gt[key].publish(msg)
        self._recent.append(ns)
        if self.robot.cycle % 100 == 0:
            self._publish_diagnostics(stamp)
        return ns

    def _publish_diagnostics(self, stamp) -> None:
        """/diagnostics once per 100 cycles: lockstep counters and state."""
        mode = 'free running' if (self._free or not self._controller) else 'lockstep'
        values = {'sim_time_s': f'{self.robot.time_s:.3f}', 'cycle': str(self.robot.cycle),
                  'answered': str(self.answered), 'misses': str(self.misses),
                  'rejected': str(self.rejected), **self.rejections.values(),
                  'mujoco_instabilities': str(self.instability.count), 'fallen': str(self.robot.fallen)}
        message = 'realtime' if self.config.clock_mode == 'realtime' else mode
        if self.instability.count:
            message += f'; MuJoCo unstable {self.instability.count} times (state reset by MuJoCo)'
        self.pub_diag.publish(diagnostics_message(
            stamp, message, bool(self.misses or self.rejected), values, error=bool(self.instability.count)))

    def advance(self) -> None:
        """Step the simulation one DCM cycle (and feed viewer / recorder)."""
        self.robot.step()
        if self.instability.check(self.robot.data):
            self.get_logger().error(
                f'MuJoCo reported an unstable simulation at t = {self.robot.time_s:.3f} s '
                f'({self.instability.count} so far; MuJoCo reset the state)', throttle_duration_sec=1.0)
            self._publish_diagnostics(ns_to_stamp(self.robot.time_ns))
        if self._recorder is not None and self.robot.cycle % self._record_every == 0:
            self._recorder.add(self.robot.data)
        if self._viewer is not None and self._viewer.is_running():
            self._viewer.sync()

    def controller_connected(self) -> bool:
        """A publisher on /joint_commands exists (graph queries every 10 cycles; also notes
        whether anything publishes stiffness or pushes)."""
        if self._controller_check <= 0:
            self._controller = self.count_publishers('/joint_commands') > 0
            self._others = (self.count_publishers('/joint_stiffness')
                            + self.count_publishers('/sim/push')) > 0
            self._controller_check = 10
        self._controller_check -= 1
        return self._controller

    def _drain(self, executor: SingleThreadedExecutor) -> None:
        """Run every callback that is ready now."""
        for _ in range(100):
            before = self._callbacks
            executor.spin_once(timeout_sec=0.0)
            if self._callbacks == before:
                return

    def lockstep_cycle(self, executor: SingleThreadedExecutor) -> None:
        """One lockstep cycle: publish, wait for the matching answer (or not), step."""
        ns = self.publish_cycle()
        # Wait only if a controller exists and it was sent this cycle's /joint_states.
        if self.controller_connected() and not self._free and self._sent_joints:
            self._waiting_ns, self._got_answer = ns, False
            deadline = time.monotonic() + self.config.lockstep_timeout_s
            while not self._got_answer:
                remaining = deadline - time.monotonic()
                if remaining <= 0.0:
                    break
                executor.spin_once(timeout_sec=remaining)
            self._waiting_ns = None
            if self._got_answer:
                self.answered += 1
                self._consecutive_misses = 0
            else:
                self.misses += 1
                self._consecutive_misses += 1
                self.get_logger().warning(
                    f'lockstep: no answer for stamp {ns * 1e-9:.3f} s within '
                    f'{self.config.lockstep_timeout_s} s (miss {self.misses}), holding',
                    throttle_duration_sec=1.0)
                if self._consecutive_misses >= self.config.lockstep_free_after_misses:
                    self._free = True
                    self.get_logger().warning('lockstep: controller silent, running free')
        # Messages other than the answer (stiffness, pushes, a non-lockstep publisher, /sim/reset
        # requests) are run before the step; without such publishers only every 10th cycle
        # (an empty spin costs ~0.2 ms).
        if self._others or (self._controller and self._free) or self.robot.cycle % 10 == 0:
            self._drain(executor)
        self._start_due_pushes()
        self.advance()

    def run(self, executor: SingleThreadedExecutor) -> None:
        """Drive the node until shutdown."""
        if self.config.clock_mode == 'realtime':
            period = self.config.dcm_cycle_s / max(1e-3, self.config.realtime_factor)
            self.create_timer(period, self._realtime_tick,
                              clock=Clock(clock_type=ClockType.STEADY_TIME))
            while rclpy.ok() and not _STOP['requested']:
                executor.spin_once(timeout_sec=0.1)
            return
        if self._start_on_request:
            self.wait_for_start(executor)
        else:
            self.wait_for_controller(executor, self._startup_wait_s)
        while rclpy.ok() and not _STOP['requested']:
            self.lockstep_cycle(executor)

    def wait_for_start(self, executor: SingleThreadedExecutor) -> None:
        """Before cycle 0: hold the clock at 0 until /sim/start is called (the caller has checked
        that the whole graph is matched), so every run starts from the same state."""
        self.get_logger().info('holding cycle 0 until /sim/start')
        while not self._start_requested and rclpy.ok() and not _STOP['requested']:
            executor.spin_once(timeout_sec=0.05)
        # the caller sees discovery, not matching: both ends of the chain at this bridge must be
        # matched too, or cycle 0 is lost on the way and stepped unanswered (bounded wait)
        deadline = time.monotonic() + max(self._startup_wait_s, 10.0)
        while (not (self._sensors_matched(self._start_peers) and self.sub_commands.get_publisher_count() > 0
                    and self.count_publishers('/joint_commands') <= self.sub_commands.get_publisher_count())
               and time.monotonic() < deadline and not _STOP['requested']):
            executor.spin_once(timeout_sec=0.02)
        self.get_logger().info('/sim/start: starting lockstep')

    def wait_for_controller(self, executor: SingleThreadedExecutor, timeout_s: float) -> bool:
        """Before cycle 0: wait up to ``timeout_s`` wall seconds until a controller publishes
        /joint_commands and subscribes /joint_states (deterministic starts; 0 = do not wait)."""
        if timeout_s <= 0:
            return False
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and not _STOP['requested']:
            if (self.count_publishers('/joint_commands') > 0
                    and self.pub_joints.get_subscription_count() > 0
                    and self._sensors_matched(self._start_peers)):
                self.get_logger().info('controller connected, starting lockstep')
                return True
            executor.spin_once(timeout_sec=0.02)
        self.get_logger().warning(f'no controller after {timeout_s} s, starting anyway')
        return False

    def _sensors_matched(self, peers: tuple[str, ...] = ()) -> bool:
        """Every discovered subscriber of the sensor topics is also matched (a controller that
        listens to /imu and /fsr would otherwise miss the first cycles of lockstep), and the
        nodes ``peers`` are among the discovered ones (this participant may not have discovered a
        reader that another one already sees)."""
        return links_matched(self, [(pub, peers) for pub in (self.pub_joints, self.pub_imu,
                                                             self.pub_fsr)], at_least=0)

    def _realtime_tick(self) -> None:
        self.publish_cycle()
        self._start_due_pushes()
        self.advance()

    def close(self) -> None:
        """Finish recordings and the viewer."""
        if self._recorder is not None:
            path = self._recorder.close()
            self.get_logger().info(f'recording written to {path} ({self._recorder.frames} frames)')
            self._recorder = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None


_STOP = {'requested': False}


def _executor():
    """rclpy's events executor: per message it costs a fraction of the default executor's wait
    set rebuild, which dominated the bridge's cycle. Only ``spin_once`` is used (the Jazzy rclpy
    7.1 events executor's ``spin()`` never ran a callback here); the default executor works the
    same way with :meth:`SimBridgeNode.run` (tests use it)."""
    from rclpy.experimental import EventsExecutor
    return EventsExecutor()


def _request_stop(signum, frame) -> None:
    # Only set a flag: raising from a signal handler while rclpy is inside a C++ call (e.g.
    # take_message) surfaces as a RuntimeError from pybind11 and a non-zero exit code.
    _STOP['requested'] = True


def main(args: list[str] | None = None) -> None:
    """Console script ``sim_bridge``."""
    # Own signal handling: SIGINT/SIGTERM set a flag the loop checks every cycle, so the context
    # is still valid for the final log line and the recorder is closed properly.
    default_to_localhost()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, _request_stop)
    signal.signal(signal.SIGTERM, _request_stop)
    try:
        node = SimBridgeNode()
    except (SimConfigError, SimModelError) as exc:
        rclpy.logging.get_logger('sim_bridge').fatal(f'bad configuration: {exc}')
        rclpy.try_shutdown()
        raise SystemExit(2) from None
    executor = _executor()
    executor.add_node(node)
    try:
        node.run(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.get_logger().info(f'sim_bridge stopped at t = {node.robot.time_s:.2f} s, '
                               f'{node.answered} answered, {node.misses} missed, '
                               f'{node.rejected} rejected')
        node.close()
        executor.remove_node(node)
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
