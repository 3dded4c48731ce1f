"""``lola_bridge``: the NAO V6 (LoLA) behind the topics of ``sim_bridge``.

Per LoLA cycle (12 ms): read one 896-byte sensor packet, publish /joint_states, /imu, /fsr (and
/clock with ``publish_clock``), wait up to ``answer_wait_s`` wall seconds for the controller's
/joint_commands answer to this stamp, then answer LoLA with one actuator packet: the timed-command
engine's positions at this cycle (same DCM semantics as the simulation, clamped to the URDF
limits) and the safety supervisor's ramped stiffness (:mod:`nao_sim_bridge.safety`). With
``dry_run`` nothing is sent. /diagnostics about once a second.

Faults: garbage or a malformed sensor packet, a packet cut short, a closed socket or no packet
within ``read_timeout_s`` end the connection with an error line; with ``reconnect`` the bridge
connects again every ``reconnect_period_s`` (a new connection ramps up from the measured posture
again) and exits with code 1 after ``reconnect_timeout_s`` without LoLA; without ``reconnect``
it exits with code 1 at once. SIGINT/SIGTERM ramp the stiffness down, then exit 0.
"""
from __future__ import annotations

import time
from typing import Any

import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

from nao_sim_bridge.dcm_engine import Channel
from nao_sim_bridge.lola.link import LinkError, LolaClient
from nao_sim_bridge.lola.protocol import (LolaSensors, ProtocolError, decode_sensors,
                                          encode_actuators)
from nao_sim_bridge.robot_core import RobotBridgeCore
from nao_sim_bridge.robot_node import (STOP, RobotBridgeNode, RobotSample,
                                       install_signal_handlers)
from nao_sim_bridge.ros_convert import TrajectoryCommand


def sample_of(s: LolaSensors, q_prev: np.ndarray | None, cycle_s: float) -> RobotSample:
    """A LoLA sensor map in the topics' conventions (velocity = encoder difference / cycle)."""
    dq = np.zeros_like(s.joint_position) if q_prev is None else \
        (s.joint_position - q_prev) / cycle_s
    return RobotSample(joint_position=s.joint_position, joint_velocity=dq,
                       joint_stiffness=s.joint_stiffness, gyro=s.gyro, accel=s.accel,
                       angles=s.angles, fsr=s.fsr, joint_temperature=s.joint_temperature,
                       battery_charge=float(s.battery[0]),
                       battery_current_a=float(s.battery[2]), charging=s.charging)


class LolaBridgeNode(RobotBridgeNode):
    """See module docstring."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('lola_bridge', 'lola', 'nao_v6_lola', **kwargs)
        p = self.params
        self.client = LolaClient(str(p['socket_path']), float(p['read_timeout_s']))
        self.core: RobotBridgeCore | None = None
        self.exit_code = 0
        self.get_logger().info(
            f"lola_bridge: socket {p['socket_path']}, cycle {self.cycle_s * 1e3:g} ms, stamps "
            f"{p['stamp_source']}, answer wait {float(p['answer_wait_s']) * 1e3:g} ms"
            f"{', DRY RUN (no actuator packets)' if self.dry_run else ''}")

    def handle_command(self, cmd: TrajectoryCommand, channel: Channel) -> None:
        core = self.core
        if core is None:
            self.reject(f'{channel.value} command ignored: no LoLA connection')
            return
        res = core.command(cmd.names, cmd.times_from_start, cmd.values,
                           cmd.stamp_ns * 1e-9 if cmd.stamp_ns else None, cmd.mode, channel)
        if not res.accepted:
            self.reject(f'{channel.value} command rejected, holding: {res.reason}')
        elif res.clamped:
            self.get_logger().warning(f'{channel.value} command clamped to the joint limits: '
                                      f'{"; ".join(res.clamped[:3])}', throttle_duration_sec=2.0)

    # ------------------------------------------------------------------ loop
    def run(self, executor: SingleThreadedExecutor) -> int:
        """Connect, serve, reconnect; returns the exit code."""
        p = self.params
        lost_since: float | None = None
        while rclpy.ok():
            if STOP['requested']:
                return self.exit_code
            try:
                self.client.connect()
            except LinkError as exc:
                now = time.monotonic()
                lost_since = now if lost_since is None else lost_since
                if not p['reconnect'] or now - lost_since > float(p['reconnect_timeout_s']):
                    self.get_logger().fatal(f'LoLA unavailable: {exc}; exiting')
                    return 1
                self.get_logger().warning(f'{exc}; retrying', throttle_duration_sec=5.0)
                end = time.monotonic() + float(p['reconnect_period_s'])
                while time.monotonic() < end and not STOP['requested']:
                    executor.spin_once(timeout_sec=0.05)
                continue
            lost_since = None
            self.get_logger().info(f'connected to LoLA at {self.client.path}')
            try:
                if self.serve(executor):
                    return 0
            except (LinkError, ProtocolError) as exc:
                self.get_logger().error(f'LoLA link lost: {exc}')
                self.client.close()
                self.core = None
                if not p['reconnect']:
                    return 1
        return self.exit_code

    def serve(self, executor: SingleThreadedExecutor) -> bool:
        """One connection; True when a stop finished (stiffness ramped to 0)."""
        core = RobotBridgeCore(self.lower, self.upper, self.cycle_s, self.safety_config)
        self.core = core
        wait_s = float(self.params['answer_wait_s'])
        diag_every = max(1, int(round(1.0 / self.cycle_s)))
        q_prev = None
        state = ''
        while True:
            cycle = self.cycles           # counts on across reconnects: stamps never go back
            s = decode_sensors(self.client.read_sensors())
            ns = self.stamp_ns(cycle)
            core.sensors(ns * 1e-9, s.joint_position, s.joint_stiffness)
            if STOP['requested']:
                if self.dry_run:
                    return True
                core.stop(f"{STOP['signal'] or 'stop'} received")
            sample = sample_of(s, q_prev, self.cycle_s)
            q_prev = s.joint_position
            stamp = self.publish_sample(sample, ns)
            self.wait_for_answer(executor, ns, wait_s)
            out = core.output(s.angles)
            if out.safety.state != state:
                state = out.safety.state
                if state in ('hold', 'ramp_down', 'off'):
                    self.get_logger().warning(f'safety: {state} ({out.safety.reason})')
                else:
                    self.get_logger().info(f'safety: {state} ({out.safety.reason})')
            if not self.dry_run:
                self.client.send(encode_actuators(out.positions, out.stiffness))
            if cycle % diag_every == 0:
                self.publish_diagnostics(stamp, sample, 'connected', out.safety.state,
                                         out.safety.reason,
                                         warn=out.safety.state not in ('active', 'ramp_up'))
            if core.supervisor.finished:
                self.get_logger().info('stiffness ramped down to 0, stopping')
                return True


def main(args: list[str] | None = None) -> int:
    """Console script ``lola_bridge``."""
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    install_signal_handlers()
    try:
        node = LolaBridgeNode()
    except (ValueError, KeyError) as exc:
        rclpy.logging.get_logger('lola_bridge').fatal(f'bad configuration: {exc}')
        rclpy.try_shutdown()
        return 2
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    code = 0
    try:
        code = node.run(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.get_logger().info(f'lola_bridge stopped: {node.cycles} cycles, {node.answered} '
                               f'answered, {node.late} late, {node.rejected} rejected')
        node.client.close()
        executor.remove_node(node)
        node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    raise SystemExit(main())
