"""``walking_engine``: gait state machine + swing foot + PI speed control.

Runs :class:`nao_walk.gait.engine.WalkingEngine` once per /walk/lipm message (the pendulum model's
output from ``lipm_model``) and publishes, with the stamp of the sensor cycle it answers:

- /walk/gait_command (std_msgs/Float64MultiArray, layout
  ``nao_walk.interfaces.topics.GAIT_COMMAND_FIELDS``) for ``lipm_model``'s next cycle;
- /walk/targets (trajectory_msgs/MultiDOFJointTrajectory, layout in :mod:`nao_walk.nodes.targets_msg`)
  for the kinematics node;
- /walk/torso_tilt (std_msgs/Float64): the speed controller's torso lean [rad];
- /walk/gait_state (std_msgs/String): stand | starting | walking | stopping | fallen.

Services (std_srvs/Trigger): /walk/start (walk in place until a /cmd_vel arrives), /walk/stop,
/walk/reset (leave 'fallen' for 'stand', e.g. after /sim/reset).

Commands: /cmd_vel (geometry_msgs/Twist: linear.x, linear.y [m/s], angular.z [rad/s]);
non-finite values are ignored with a warning, large ones clamped to the gait limits. If the
model's output is open loop (no CoM state) for ``sensor_timeout_s`` the engine stops walking; if
no /walk/lipm arrives at all for ``sensor_timeout_s`` (node clock, 100 Hz check) it stands at
once with both feet down.

Faults: /imu feeds :class:`nao_walk.estimation.fall_detector.FallDetector` (accelerometer tilt above
``fall.tilt_limit_rad`` for ``fall.hold_s``): a fall stops walking and requests
``gait.fallen_stiffness``.
"""
from __future__ import annotations

import math
from dataclasses import replace

from geometry_msgs.msg import Twist, TwistStamped
from sensor_msgs.msg import Imu
from rclpy.node import Node
from std_msgs.msg import Float64, Float64MultiArray, MultiArrayDimension, String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import MultiDOFJointTrajectory

from nao_walk.interfaces import topics as wt
from nao_walk.estimation.fall_detector import FallDetector
from nao_walk.gait.command_schedule import (CommandSchedule, CommandScheduleError, GaitRequest,
                                            request_kind)
from nao_walk.gait.engine import WalkingEngine, WalkTargets
from nao_walk.controller.ik_targets import SIDE_NAME, swing_matrix, torso_rpy
from nao_walk.nodes.lipm_msg import LipmMessageError, pack_command, unpack
from nao_walk.nodes.ros_io import CONTROL_QOS, SCHEDULE_QOS, spin_node, walk_config_parameters
from nao_walk.interfaces.stamps import ns_to_stamp, stamp_to_ns, stamp_to_s
from nao_walk.nodes.targets_msg import encode

class WalkingEngineNode(Node):
    def __init__(self) -> None:
        super().__init__('walking_engine')
        cfg = walk_config_parameters(self, ('lipm', 'gait', 'swing', 'speed', 'fall'))
        self.fall = FallDetector(cfg.fall)
        self._imu_t: float | None = None
        self._last_clamped: tuple[float, float, float] | None = None
        self.engine = WalkingEngine(cfg.lipm, cfg.gait, cfg.swing, cfg.speed)
        self.sensor_timeout_s = cfg.gait.sensor_timeout_s
        self._last_state_t: float | None = None
        self._last_gait_state = None
        self.pub_targets = self.create_publisher(MultiDOFJointTrajectory, '/walk/targets',
                                                 CONTROL_QOS)
        self.pub_command = self.create_publisher(Float64MultiArray, wt.GAIT_COMMAND, CONTROL_QOS)
        self.pub_tilt = self.create_publisher(Float64, wt.TORSO_TILT, CONTROL_QOS)
        self.pub_state = self.create_publisher(String, '/walk/gait_state', CONTROL_QOS)
        self.create_subscription(Float64MultiArray, wt.LIPM, self._on_lipm, CONTROL_QOS)
        self.create_subscription(Twist, wt.CMD_VEL, self._on_cmd_vel, CONTROL_QOS)
        self.schedule = CommandSchedule()
        self.create_subscription(TwistStamped, wt.CMD_VEL_STAMPED, self._on_cmd_vel_stamped,
                                 SCHEDULE_QOS)
        self.create_subscription(Imu, '/imu', self._on_imu, CONTROL_QOS)
        self.create_service(Trigger, '/walk/start', self._on_start)
        self.create_service(Trigger, '/walk/stop', self._on_stop)
        self.create_service(Trigger, '/walk/reset', self._on_reset)
        self.create_timer(0.01, self._watchdog)      # node clock: follows /clock on sim time

    def _on_start(self, request, response):
        self.engine.request_start()
        response.success, response.message = True, f'start requested in {self.engine.state.value}'
        return response

    def _on_reset(self, request, response):
        self.engine.reset()
        self.fall.reset()
        response.success, response.message = True, 'gait reset to stand'
        return response

    def _on_stop(self, request, response):
        self.engine.request_stop('stop service')
        response.success, response.message = True, f'stop requested in {self.engine.state.value}'
        return response

    def _on_cmd_vel(self, msg: Twist) -> None:
        self._command(msg.linear.x, msg.linear.y, msg.angular.z)

    def _on_cmd_vel_stamped(self, msg: TwistStamped) -> None:
        t = msg.twist
        try:
            self.schedule.add(GaitRequest(stamp_to_ns(msg.header.stamp),
                                          request_kind(msg.header.frame_id),
                                          t.linear.x, t.linear.y, t.angular.z))
        except CommandScheduleError as exc:
            self.get_logger().warning(f'cmd_vel_stamped ignored: {exc}', throttle_duration_sec=1.0)

    def _apply_due_requests(self, cycle_ns: int) -> None:
        for req in self.schedule.due(cycle_ns):
            if req.kind == 'start':
                self.engine.request_start()
            elif req.kind == 'stop':
                self.engine.set_command(0.0, 0.0, 0.0)
                self.engine.request_stop('scheduled stop')
            else:
                self._command(req.vx_mps, req.vy_mps, req.wz_radps)

    def _command(self, vx: float, vy: float, wz: float) -> None:
        vals = (vx, vy, wz)
        if not all(math.isfinite(v) for v in vals):
            self.get_logger().warning(f'/cmd_vel ignored: non-finite {vals}')
            return
        res = self.engine.set_command(*vals)
        if res.clamped and vals != self._last_clamped:   # each new out-of-range command once
            self.get_logger().warning(f'/cmd_vel {vals} clamped to ({res.command.vx:.3f}, '
                                      f'{res.command.vy:.3f}, {res.command.wz:.3f})')
        self._last_clamped = vals if res.clamped else None

    def _on_imu(self, msg: Imu) -> None:
        t = stamp_to_s(msg.header.stamp)
        dt = 0.0 if self._imu_t is None else max(t - self._imu_t, 0.0)
        self._imu_t = t
        a = msg.linear_acceleration
        was = self.fall.fallen
        if self.fall.update((a.x, a.y, a.z), dt) and not was:
            self.get_logger().error(f'fall detected (torso tilt {self.fall.tilt_rad:.2f} rad from '
                                    'the accelerometer): walking stopped, stiffness lowered')

    def _on_lipm(self, msg: Float64MultiArray) -> None:
        try:
            out, ns = unpack(msg.data)
        except LipmMessageError as exc:
            self.get_logger().warning(f'rejected /walk/lipm: {exc}', throttle_duration_sec=2.0)
            return
        self._last_state_t = out.t
        self._apply_due_requests(ns)
        targets = self.engine.update(out.t, out, fallen=self.fall.fallen)
        stamp = ns_to_stamp(ns)
        self._publish(stamp, targets)

    def _watchdog(self) -> None:
        now = self.get_clock().now().nanoseconds * 1e-9
        if self._last_state_t is None or now - self._last_state_t <= self.sensor_timeout_s:
            return
        if self.engine.state.value in ('walking', 'starting', 'stopping'):
            self.get_logger().warning(f'no /walk/lipm for {now - self._last_state_t:.2f} s: '
                                      'standing', throttle_duration_sec=2.0)
        targets = self.engine.update(now, None, fallen=self.fall.fallen)
        self._publish(self.get_clock().now().to_msg(), targets)

    def _publish(self, stamp, tg: WalkTargets) -> None:
        # targets first (the sensor->command path); the gait command is needed next cycle
        self.pub_targets.publish(encode(stamp, SIDE_NAME[tg.support], tg.com, tg.com_velocity,
                                        swing_matrix(tg), torso_rpy(tg), tg.torso_pitch,
                                        tg.arm_swing, tg.stiffness, tg.double_support))
        command = Float64MultiArray()
        command.layout.dim = [MultiArrayDimension(label='gait_command', size=wt.GAIT_COMMAND_SIZE,
                                                  stride=wt.GAIT_COMMAND_SIZE)]
        command.data = pack_command(replace(self.engine.gait_command(), stamp_ns=stamp_to_ns(stamp)))
        self.pub_command.publish(command)
        self.pub_tilt.publish(Float64(data=float(tg.torso_pitch)))
        self.pub_state.publish(String(data=tg.state.value))
        if tg.state != self._last_gait_state:
            self.get_logger().info(f'gait {getattr(self._last_gait_state, "value", "-")} -> '
                                   f'{tg.state.value}: {tg.reason}')
            self._last_gait_state = tg.state


def main(args=None) -> int:
    return spin_node(WalkingEngineNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
