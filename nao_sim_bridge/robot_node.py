"""The ROS side shared by the real-robot bridges (``lola_bridge``, ``naoqi_bridge``).

:class:`RobotBridgeNode` declares the common parameters (defaults: ``config/robot_bridge.yaml``),
publishes what ``sim_bridge`` publishes for the controller -- /joint_states (26 joints, JOINT_NAMES,
position [rad], velocity [rad/s] = encoder difference / cycle, effort empty: the robots report
currents, not torques), /imu (frame 'imu', gyro [rad/s], proper acceleration [m/s^2], no
orientation), /fsr (JointState, effort = cell force [N], LFsrFL..RFsrRR) -- plus /diagnostics
(battery, joint temperatures, link and safety state) about once a second, and optionally /clock.
It subscribes /joint_commands and /joint_stiffness and hands them to :meth:`handle_command`.

Stamps are robot time: ``stamp_source`` 'receive' = the node clock when the robot's sample
arrived (on the robot: its system clock), 'cycle' = robot cycle count x cycle (for fakes that run
faster or slower than real time; then ``publish_clock`` lets use_sim_time controllers follow).
"""
from __future__ import annotations

import math
import signal
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu, JointState
from trajectory_msgs.msg import JointTrajectory

from nao_walk.description.resources import load_config
from nao_walk.interfaces.parameters import refuse_live_changes
from nao_walk.description.robot_model import JOINT_NAMES, RobotModel
from nao_sim_bridge.dcm_engine import Channel
from nao_walk.interfaces.stamps import ns_to_stamp
from nao_sim_bridge.ros_convert import (MessageError, SensorMessages, TrajectoryCommand,
                                        trajectory_command)
from nao_sim_bridge.safety import SafetyConfig

Array = NDArray[np.float64]
FSR_NAMES = ('LFsrFL', 'LFsrFR', 'LFsrRL', 'LFsrRR', 'RFsrFL', 'RFsrFR', 'RFsrRL', 'RFsrRR')
SAFETY_KEYS = ('ramp_up_s', 'ramp_down_s', 'fall_ramp_down_s', 'silence_s', 'hold_s',
               'fall_angle_rad', 'start_stiffness')


@dataclass(frozen=True)
class RobotSample:
    """One robot sample in the conventions of /joint_states, /imu, /fsr (see module docstring)."""

    joint_position: Array      # (26,) [rad]
    joint_velocity: Array      # (26,) [rad/s]
    joint_stiffness: Array     # (26,) measured 0..1
    gyro: Array                # (3,) [rad/s]
    accel: Array               # (3,) [m/s^2]
    angles: Array              # (2,) torso x, y [rad]
    fsr: Array                 # (8,) [N]
    joint_temperature: Array   # (26,) [deg C] (NaN = not reported)
    battery_charge: float      # 0..1 (NaN = not reported)
    battery_current_a: float
    charging: bool
    joint_effort: Array = field(default_factory=lambda: np.zeros(0))   # not reported: effort empty


STOP = {'requested': False, 'signal': ''}


def request_stop(signum, frame) -> None:
    """SIGINT/SIGTERM handler: only a flag (the loop ramps the stiffness down, then exits)."""
    STOP['requested'] = True
    STOP['signal'] = signal.Signals(signum).name


def install_signal_handlers() -> None:
    STOP['requested'] = False
    signal.signal(signal.SIGINT, request_stop)
    signal.signal(signal.SIGTERM, request_stop)


def joint_limits() -> tuple[Array, Array]:
    """(lower, upper) [rad] of the 26 joints from the URDF (hands: opening 0..1)."""
    model = RobotModel.load()
    return model.lower.copy(), model.upper.copy()


class RobotBridgeNode(Node):
    """Common node part; subclasses implement :meth:`handle_command` and their loop."""

    def __init__(self, name: str, section: str, hardware_id: str, **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        refuse_live_changes(self)      # parameters are read at start
        cfg = load_config('robot_bridge')
        defaults = {**cfg['common'], **cfg[section]}
        self.params: dict[str, Any] = {}
        for key, default in {**defaults, **cfg['safety']}.items():
            self.params[key] = self.declare_parameter(key, default).value
        p = self.params
        self.safety_config = SafetyConfig(**{k: float(p[k]) for k in SAFETY_KEYS})
        self.cycle_s = float(p['cycle_s'])
        if not self.cycle_s > 0:
            raise ValueError(f'cycle_s must be > 0, got {self.cycle_s}')
        if p['stamp_source'] not in ('receive', 'cycle'):
            raise ValueError(f"stamp_source must be 'receive' or 'cycle', got "
                             f"{p['stamp_source']!r}")
        self.dry_run = bool(p['dry_run'])
        self.hardware_id = hardware_id
        self.lower, self.upper = joint_limits()
        qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                         history=HistoryPolicy.KEEP_LAST)
        self.pub_joints = self.create_publisher(JointState, '/joint_states', qos)
        self.pub_imu = self.create_publisher(Imu, '/imu', qos)
        self.pub_fsr = self.create_publisher(JointState, '/fsr', qos)
        self.pub_diag = self.create_publisher(DiagnosticArray, '/diagnostics', qos)
        self.pub_clock = (self.create_publisher(ClockMsg, '/clock', qos)
                          if p['publish_clock'] else None)
        self.create_subscription(JointTrajectory, '/joint_stiffness',
                                 lambda m: self._on_trajectory(m, Channel.STIFFNESS), qos)
        self.create_subscription(JointTrajectory, '/joint_commands',
                                 lambda m: self._on_trajectory(m, Channel.POSITION), qos)
        self.msgs = SensorMessages(JOINT_NAMES, FSR_NAMES, int(p['gyro_axes']), 0.0, 0.0)
        self._clock_msg = ClockMsg()
        self.cycles = 0
        self.answered = 0
        self.late = 0
        self.rejected = 0
        self._waiting_ns: int | None = None
        self._got_answer = False
        self._callbacks = 0
        self._controller = False
        self._controller_check = 0
        self._t0_ns: int | None = None
        self._last_temperature_warn = -math.inf

    # --------------------------------------------------------------- commands
    def _on_trajectory(self, msg: JointTrajectory, channel: Channel) -> None:
        self._callbacks += 1
        try:
            cmd = trajectory_command(msg)
        except MessageError as exc:
            self.reject(f'{channel.value} command ignored: {exc}')
            return
        if channel is Channel.POSITION and cmd.stamp_ns == self._waiting_ns:
            self._got_answer = True
        self.handle_command(cmd, channel)

    def handle_command(self, cmd: TrajectoryCommand, channel: Channel) -> None:
        raise NotImplementedError

    def reject(self, text: str) -> None:
        self.rejected += 1
        self.get_logger().error(text, throttle_duration_sec=1.0)

    # --------------------------------------------------------------- stamps
    def stamp_ns(self, cycle: int) -> int:
        """Robot time of a sample [ns] (see ``stamp_source``)."""
        if self.params['stamp_source'] == 'cycle':
            return int(round(cycle * self.cycle_s * 1e9))
        return self.get_clock().now().nanoseconds

    # --------------------------------------------------------------- publishing
    def publish_sample(self, sample: RobotSample, ns: int) -> Time:
        stamp = ns_to_stamp(ns)
        if self.pub_clock is not None:
            self._clock_msg.clock = stamp
            self.pub_clock.publish(self._clock_msg)
        self.msgs.fill(sample, stamp)
        self.pub_joints.publish(self.msgs.joint_state)
        self.pub_imu.publish(self.msgs.imu)
        self.pub_fsr.publish(self.msgs.fsr)
        self.cycles += 1
        return stamp

    def publish_diagnostics(self, stamp: Time, sample: RobotSample, link: str,
                            safety_state: str, safety_reason: str, warn: bool) -> None:
        temps = np.asarray(sample.joint_temperature, dtype=float)
        hottest = int(np.nanargmax(temps)) if np.any(np.isfinite(temps)) else -1
        values = {
            'link': link, 'cycles': str(self.cycles), 'answered': str(self.answered),
            'late_answers': str(self.late), 'rejected': str(self.rejected),
            'dry_run': str(self.dry_run), 'safety_state': safety_state,
            'safety_reason': safety_reason,
            'battery_charge': f'{sample.battery_charge:.3f}',
            'battery_current_a': f'{sample.battery_current_a:.3f}',
            'charging': str(sample.charging),
            'hottest_joint': JOINT_NAMES[hottest] if hottest >= 0 else 'n/a',
            'hottest_joint_temperature_c': f'{temps[hottest]:.1f}' if hottest >= 0 else 'nan'}
        for name, temp in zip(JOINT_NAMES, temps):
            values[f'temperature_c/{name}'] = f'{temp:.1f}'
        status = DiagnosticStatus(name=self.get_name(), hardware_id=self.hardware_id,
                                  message=f'{link}, safety {safety_state}')
        status.level = DiagnosticStatus.WARN if warn else DiagnosticStatus.OK
        status.values = [KeyValue(key=k, value=v) for k, v in values.items()]
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = stamp
        self.pub_diag.publish(msg)

    # --------------------------------------------------------------- waiting
    def controller_connected(self) -> bool:
        """A publisher on /joint_commands exists (graph query every 10 cycles)."""
        if self._controller_check <= 0:
            self._controller = self.count_publishers('/joint_commands') > 0
            self._controller_check = 10
        self._controller_check -= 1
        return self._controller

    def wait_for_answer(self, executor: SingleThreadedExecutor, ns: int,
                        wait_s: float) -> bool:
        """Run callbacks until the /joint_commands answer stamped ``ns`` arrived or ``wait_s``
        wall seconds passed (0: only what is ready now). True if it arrived."""
        self._waiting_ns, self._got_answer = ns, False
        deadline = time.monotonic() + max(0.0, wait_s)
        if wait_s > 0 and self.controller_connected():
            while not self._got_answer:
                remaining = deadline - time.monotonic()
                if remaining <= 0.0:
                    break
                executor.spin_once(timeout_sec=remaining)
        self.drain(executor)
        self._waiting_ns = None
        if self._got_answer:
            self.answered += 1
        elif self._controller:
            self.late += 1
        return self._got_answer

    def drain(self, executor: SingleThreadedExecutor) -> None:
        """Run every callback that is ready now."""
        for _ in range(100):
            before = self._callbacks
            executor.spin_once(timeout_sec=0.0)
            if self._callbacks == before:
                return


def run_bridge_node(factory, name: str, args: list[str] | None = None) -> int:
    """Console-script body of a real-robot bridge: init rclpy (own signal handlers, so SIGINT
    ramps the stiffness down instead of killing the context), build the node (exit 2 on a bad
    configuration), ``node.run(executor)``, then ``node.close_link()`` and log
    ``node.summary()``; returns the exit code of ``run``."""
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.signals import SignalHandlerOptions
    from nao_walk.interfaces.discovery import default_to_localhost
    default_to_localhost()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    install_signal_handlers()
    try:
        node = factory()
    except (ValueError, KeyError) as exc:
        rclpy.logging.get_logger(name).fatal(f'bad configuration: {exc}')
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
        node.get_logger().info(f'{name} stopped: {node.summary()}')
        node.close_link()
        executor.remove_node(node)
        node.destroy_node()
        rclpy.try_shutdown()
    return code
