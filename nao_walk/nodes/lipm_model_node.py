"""``lipm_model``: the NAO's 3D-LIPM, updated every cycle from the filtered CoM state.

Runs :class:`nao_walk.lipm.pendulum_model.PendulumModel` once per /walk/com_state message (thesis 8.2:
adaptive update eq. 8.16-8.21 and 5.15, support switch at ``t_e`` from eq. 8.7/8.8, dead-time
prediction eq. 8.22) and publishes /walk/lipm (std_msgs/Float64MultiArray, layout
``nao_walk.interfaces.topics.LIPM_FIELDS``: phase times, planned step, pendulum origin, CoM target,
model velocity, switch events; stamped through its ``stamp_sec``/``stamp_nanosec`` fields with
the sensor cycle it answers).

Inputs: /walk/com_state (nav_msgs/Odometry from ``state_estimator``; frame_id = support sole)
and /walk/gait_command (std_msgs/Float64MultiArray from ``walking_engine``, layout
``GAIT_COMMAND_FIELDS``: idle / walk / stop, ramped velocity command, other sole's pose). If no
CoM state arrives for ``lipm_model.open_loop_after_s`` while a phase runs, the model runs open
loop on the node clock (100 Hz) and flags its output ``closed_loop = 0``; the engine stops
after its ``gait.sensor_timeout_s``.

Ordering: the CoM state of cycle k is processed only once the engine's gait command answering
cycle k-1 is in (:class:`nao_walk.nodes.cycle_gate.CycleGate`), so a loaded machine cannot make the
model plan with a stale command; without gait commands (engine gone) it runs ungated.
"""
from __future__ import annotations

from nav_msgs.msg import Odometry
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from nao_walk.interfaces import topics as wt
from nao_walk.nodes.cycle_gate import CycleGate
from nao_walk.lipm.phase import ComState, Side

SIDE_OF_FRAME = {s.sole_frame: s for s in Side}
from nao_walk.nodes.lipm_msg import LipmMessageError, pack, unpack_command
from nao_walk.lipm.pendulum_model import GaitCommand, PendulumModel, PendulumOutput
from nao_walk.nodes.ros_io import CONTROL_QOS, spin_node, walk_config_parameters
from nao_walk.interfaces.stamps import stamp_to_ns



class LipmModelNode(Node):
    def __init__(self) -> None:
        super().__init__('lipm_model')
        cfg = walk_config_parameters(self, ('lipm', 'lipm_model'))
        self.model = PendulumModel(cfg.lipm, cfg.model)
        self.command = GaitCommand()
        self.open_loop_after_s = cfg.model.open_loop_after_s
        self._last_com_ns: int | None = None
        self.gate: CycleGate[tuple[int, ComState, Side]] = CycleGate()
        self.rejected = 0
        self.pub_lipm = self.create_publisher(Float64MultiArray, wt.LIPM, CONTROL_QOS)
        self.create_subscription(Odometry, wt.COM_STATE, self._on_com_state, CONTROL_QOS)
        self.create_subscription(Float64MultiArray, wt.GAIT_COMMAND, self._on_command,
                                 CONTROL_QOS)
        self.create_timer(0.01, self._watchdog)      # node clock: follows /clock on sim time

    def _reject(self, why: str) -> None:
        self.rejected += 1
        self.get_logger().warning(f'rejected input: {why}', throttle_duration_sec=2.0)

    def _on_command(self, msg: Float64MultiArray) -> None:
        try:
            self.command = unpack_command(msg.data)
        except LipmMessageError as exc:
            self._reject(f'/walk/gait_command: {exc}')
            return
        for item in self.gate.feedback(self.command.stamp_ns):
            self._run(*item)

    def _on_com_state(self, msg: Odometry) -> None:
        side = SIDE_OF_FRAME.get(msg.header.frame_id)
        p, v = msg.pose.pose.position, msg.twist.twist.linear
        com = ComState(p.x, p.y, v.x, v.y)
        if side is None or not com.is_plausible():
            self._reject(f'/walk/com_state (frame {msg.header.frame_id!r} or values)')
            return
        ns = stamp_to_ns(msg.header.stamp)
        self._last_com_ns = ns
        for item in self.gate.offer(ns, (ns, com, side)):
            self._run(*item)

    def _run(self, ns: int, com: ComState, side: Side) -> None:
        self._publish(self.model.update(ns * 1e-9, com, side, self.command), ns)

    def _watchdog(self) -> None:
        now = self.get_clock().now().nanoseconds
        if self._last_com_ns is None or self.model.phase is None or self.gate.holding:
            return
        if (now - self._last_com_ns) * 1e-9 <= self.open_loop_after_s:
            return
        self.get_logger().warning(f'no /walk/com_state for {(now - self._last_com_ns) * 1e-9:.2f} s:'
                                  ' pendulum model runs open loop', throttle_duration_sec=2.0)
        self._publish(self.model.update(now * 1e-9, None, None, self.command), now)

    def _publish(self, out: PendulumOutput, ns: int) -> None:
        msg = Float64MultiArray()
        msg.layout.dim = [MultiArrayDimension(label='lipm', size=wt.LIPM_SIZE,
                                              stride=wt.LIPM_SIZE)]
        msg.data = pack(out, ns)
        self.pub_lipm.publish(msg)


def main(args=None) -> int:
    return spin_node(LipmModelNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
