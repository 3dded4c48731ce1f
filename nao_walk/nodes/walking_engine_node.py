"""``walking_engine``: gait state machine + swing foot + PI speed control.

Runs :class:`nao_walk.gait.engine.WalkingEngine` once per walk/lipm message (the pendulum model's
output from ``lipm_model``) and publishes, with the stamp of the sensor cycle it answers, in
this order:

- walk/gait_command (:class:`GaitCommandRecord`): the command for ``lipm_model``'s next cycle
  and this cycle's support side, double-support flag, CoM target and pendulum origin for
  ``state_estimator``'s next cycle (feedback: published first, so it is delivered before the
  targets start the next sensor cycle; nobody waits for it);
- walk/targets (:class:`TargetsRecord`) for the kinematics node;
- walk/torso_tilt (std_msgs/Float64): the speed controller's torso lean [rad];
- walk/gait_state (std_msgs/String): stand | starting | walking | stopping | fallen.

Services (std_srvs/Trigger): walk/start (walk in place until a cmd_vel arrives), walk/stop,
walk/reset (leave 'fallen' for 'stand', e.g. after /sim/reset). All names are relative (the
node's namespace applies).

Commands: cmd_vel (geometry_msgs/Twist: linear.x, linear.y [m/s], angular.z [rad/s]);
non-finite values are ignored with a warning, large ones clamped to the gait limits; they take
effect in the engine's next cycle. cmd_vel_stamped (geometry_msgs/TwistStamped) carries
requests scheduled in sim time (:mod:`nao_walk.gait.command_schedule`: velocity, start, stop),
applied before the engine computes the cycle whose stamp reaches theirs -- the same cycle in
every run, which is what makes scenario runs reproducible. Either way commands take effect and reach the model one cycle later through the gait
command. If the model's output is open loop (no CoM state) for ``sensor_timeout_s`` the engine
stops walking; if no walk/lipm arrives at all for ``sensor_timeout_s`` (node clock, 100 Hz
check) it stands at once with both feet down.

Faults: imu feeds :class:`nao_walk.estimation.fall_detector.FallDetector` (accelerometer tilt
above ``fall.tilt_limit_rad`` for ``fall.hold_s``): a fall stops walking and requests
``gait.fallen_stiffness``.
"""
from __future__ import annotations

import math

from geometry_msgs.msg import Twist, TwistStamped
from rclpy.node import Node
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64, String
from std_srvs.srv import Trigger

from nao_walk.interfaces.parameters import refuse_live_changes
from nao_walk.description.names import DCM_CYCLE_S
from nao_walk.estimation.fall_detector import FallDetector
from nao_walk.gait.command_schedule import (CommandSchedule, CommandScheduleError, GaitRequest,
                                            request_kind)
from nao_walk.gait.engine import WalkingEngine, WalkTargets
from nao_walk.interfaces import topics as wt
from nao_walk.interfaces.stamps import stamp_to_ns, stamp_to_s
from nao_walk.interfaces.records import (GaitCommandRecord, LipmRecord, RecordCodec, RecordError,
                                         TargetsRecord)
from nao_walk.lipm import Side
from nao_walk.nodes.input_health import InputHealth, chain_links
from nao_walk.nodes.record_convert import (gait_command_record, pendulum_output, sole_frame,
                                           targets_record)
from nao_walk.nodes.ros_io import CONTROL_QOS, SCHEDULE_QOS, spin_node, walk_config_parameters


class WalkingEngineNode(Node):
    def __init__(self, local_chain: bool = False, **node_kwargs) -> None:
        super().__init__('walking_engine', **node_kwargs)
        refuse_live_changes(self)      # parameters are read at start
        cfg = walk_config_parameters(self, ('lipm', 'gait', 'swing', 'speed', 'fall'))
        self.fall = FallDetector(cfg.fall)
        self._imu_t: float | None = None
        self.engine = WalkingEngine(cfg.lipm, cfg.gait, cfg.swing, cfg.speed)
        self.sensor_timeout_s = cfg.gait.sensor_timeout_s
        self._last_state_t: float | None = None
        self._last_gait_state = None
        self._gait_reset = False
        self._model_side = Side.LEFT             # support side of the last model output
        self._lipm = RecordCodec(LipmRecord)
        self._gait = RecordCodec(GaitCommandRecord)
        self._targets = RecordCodec(TargetsRecord)
        rel = wt.relative
        self.pub_command = self.create_publisher(JointState, rel(wt.GAIT_COMMAND), CONTROL_QOS)
        self.pub_targets = self.create_publisher(JointState, rel(wt.TARGETS), CONTROL_QOS)
        self.pub_tilt = self.create_publisher(Float64, rel(wt.TORSO_TILT), CONTROL_QOS)
        self.pub_state = self.create_publisher(String, rel(wt.GAIT_STATE), CONTROL_QOS)
        # imu before walk/lipm: the fall detector sees the sensor cycle the model output answers
        self.create_subscription(Imu, rel(wt.IMU), self._on_imu, CONTROL_QOS)
        self.create_subscription(Twist, rel(wt.CMD_VEL), self._on_cmd_vel, CONTROL_QOS)
        self.schedule = CommandSchedule()
        self.create_subscription(TwistStamped, rel(wt.CMD_VEL_STAMPED), self._on_cmd_vel_stamped,
                                 SCHEDULE_QOS)
        if not local_chain:      # else the walking_controller process hands it over
            self.create_subscription(JointState, rel(wt.LIPM), self.on_lipm, CONTROL_QOS)
        self.create_service(Trigger, rel(wt.WALK_START), self._on_start)
        self.create_service(Trigger, rel(wt.WALK_STOP), self._on_stop)
        self.create_service(Trigger, rel(wt.WALK_RESET), self._on_reset)
        self.create_timer(DCM_CYCLE_S, self._watchdog)   # node clock: follows /clock on sim time
        self.health = InputHealth(self, chain=() if local_chain else chain_links(
            self.pub_command, self.pub_targets))

    def _on_start(self, request, response):
        if self.engine.state.value == 'fallen':
            response.success = False
            response.message = 'fallen: stand the robot up (/sim/reset in simulation), then /walk/reset'
            return response
        self.engine.request_start()
        response.success, response.message = True, f'start requested in {self.engine.state.value}'
        return response

    def _on_reset(self, request, response):
        self.engine.reset()
        self.fall.reset()
        self._gait_reset = True         # told to the estimator with the next feedback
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
            self.health.reject('cmd_vel_stamped', f'cmd_vel_stamped: {exc}')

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
            self.health.reject('cmd_vel_nonfinite', f'/cmd_vel: non-finite {vals}')
            return
        res = self.engine.set_command(*vals)
        if res.clamped:
            self.health.clamp('cmd_vel', f'/cmd_vel {vals} clamped to ({res.command.vx:.3f}, '
                                         f'{res.command.vy:.3f}, {res.command.wz:.3f})')

    def _on_imu(self, msg: Imu) -> None:
        t = stamp_to_s(msg.header.stamp)
        dt = 0.0 if self._imu_t is None else max(t - self._imu_t, 0.0)
        self._imu_t = t
        a = msg.linear_acceleration
        was = self.fall.fallen
        if self.fall.update((a.x, a.y, a.z), dt) and not was:
            self.get_logger().error(f'fall detected (torso tilt {self.fall.tilt_rad:.2f} rad from '
                                    'the accelerometer): walking stopped, stiffness lowered')

    def on_lipm(self, msg: JointState) -> None:
        try:
            rec, ns, _ = self._lipm.from_msg(msg)
            out = pendulum_output(rec, ns)
        except RecordError as exc:
            self.health.reject('walk_lipm', f'walk/lipm: {exc}')
            return
        self._last_state_t = out.t
        self._model_side = out.side
        self._apply_due_requests(ns)
        self._publish(ns, self.engine.update(out.t, out, fallen=self.fall.fallen))

    def _watchdog(self) -> None:
        now_ns = self.get_clock().now().nanoseconds
        now = now_ns * 1e-9
        if self._last_state_t is None or now - self._last_state_t <= self.sensor_timeout_s:
            return
        if self.engine.state.value in ('walking', 'starting', 'stopping'):
            self.get_logger().warning(f'no walk/lipm for {now - self._last_state_t:.2f} s: '
                                      'standing', throttle_duration_sec=2.0)
        self._publish(now_ns, self.engine.update(now, None, fallen=self.fall.fallen))

    def _publish(self, ns: int, tg: WalkTargets) -> None:
        # feedback first (see the module docstring), then the sensor->command path
        frame = sole_frame(tg.support)
        feedback = gait_command_record(self.engine.gait_command(), self._model_side, tg,
                                       gait_reset=self._gait_reset)
        self._gait_reset = False
        self.pub_command.publish(self._gait.to_msg(feedback, ns, sole_frame(self._model_side)))
        self.pub_targets.publish(self._targets.to_msg(targets_record(tg), ns, frame))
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
