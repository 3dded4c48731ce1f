"""The MuJoCo NAO as the hardware behind the protocol fakes (``fake_lola``, ``fake_naoqi``).

:class:`FakeHardware` wraps a :class:`~nao_sim_bridge.sim_robot.SimRobot` and reads it the way the
robot's firmware reports it: joint angles (encoder model), measured stiffness (the set-point acting
on the servos), torso angles x/y (the robot's own inertial estimate; here the true torso roll and
pitch), IMU, FSR [N], a charged battery at rest (charge 1.0, current 0 A: not modelled) and
joint temperatures (constant, not modelled).

:class:`GroundTruthPublisher` is the optional ROS side of a fake (never of a robot): it publishes
/sim/ground_truth/* like ``sim_bridge`` and serves /sim/push and /sim/reset, so the scenario runner
and the graph tests judge a walk through a fake by the simulator's truth.
"""
from __future__ import annotations

import math
from typing import Any
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nao_sim_bridge.sim_config import SimConfig
from nao_sim_bridge.sim_robot import SimRobot

Array = NDArray[np.float64]
JOINT_TEMPERATURE_C = 35.0


@dataclass(frozen=True)
class HardwareReading:
    """What the fake robot's firmware reports for one cycle (26 joints, JOINT_NAMES order)."""

    joint_position: Array
    joint_stiffness: Array
    joint_temperature: Array
    joint_current: Array
    gyro: Array
    accel: Array
    angles: Array       # torso (x, y) [rad]
    fsr: Array          # (8,) [N]
    battery: Array      # charge, status bits, current [A], temperature [deg C]


def torso_angles(xmat: Array) -> Array:
    """Torso roll (about x) and pitch (about y) [rad] of a 3x3 world rotation (row-major 9)."""
    r = np.asarray(xmat, dtype=float).reshape(3, 3)
    return np.array([math.atan2(r[2, 1], r[2, 2]),
                     math.atan2(-r[2, 0], math.hypot(r[2, 1], r[2, 2]))])


class FakeHardware:
    """SimRobot + firmware-style readings (see module docstring)."""

    def __init__(self, cycle_s: float, config: SimConfig | None = None) -> None:
        base = config if config is not None else SimConfig.load()
        self.robot = SimRobot(base.replace(dcm_cycle_s=float(cycle_s)))
        self.cycle_s = float(cycle_s)

    def read(self) -> HardwareReading:
        r = self.robot
        s = r.sensors
        _, stiff = r.setpoint
        n = len(r.joint_names)
        return HardwareReading(
            joint_position=s.joint_position.copy(), joint_stiffness=stiff,
            joint_temperature=np.full(n, JOINT_TEMPERATURE_C), joint_current=np.zeros(n),
            gyro=s.gyro.copy(), accel=s.accel.copy(),
            angles=torso_angles(r.data.xmat[r.sim.base_body]), fsr=s.fsr.copy(),
            battery=np.array([1.0, 0.0, 0.0, 30.0]))

    def step(self) -> None:
        self.robot.step()


class GroundTruthPublisher:
    """ROS side of a fake: /sim/ground_truth/*, /sim/push, /sim/reset (rclpy imported lazily,
    so the protocol fakes run without ROS when it is not wanted)."""

    def __init__(self, robot: SimRobot, node_name: str, hold: bool = False,
                 stamp_offset_ns: int = 0) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
        from geometry_msgs.msg import PointStamped, Vector3Stamped, WrenchStamped
        from nav_msgs.msg import Odometry
        from std_msgs.msg import Bool
        from std_srvs.srv import Trigger
        from nao_sim_bridge.ros_convert import GroundTruthMessages
        self._rclpy = rclpy
        if not rclpy.ok():
            from nao_walk.interfaces.discovery import default_to_localhost
            default_to_localhost()
            rclpy.init()
        self.robot = robot
        self.node = rclpy.create_node(node_name)
        qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                         history=HistoryPolicy.KEEP_LAST)
        n = self.node
        self.pubs = {
            'torso': n.create_publisher(Odometry, '/sim/ground_truth/torso', qos),
            'com': n.create_publisher(PointStamped, '/sim/ground_truth/com', qos),
            'com_velocity': n.create_publisher(Vector3Stamped, '/sim/ground_truth/com_velocity',
                                               qos),
            'zmp': n.create_publisher(PointStamped, '/sim/ground_truth/zmp', qos),
            'cop_left': n.create_publisher(PointStamped, '/sim/ground_truth/cop_left', qos),
            'cop_right': n.create_publisher(PointStamped, '/sim/ground_truth/cop_right', qos),
            'fallen': n.create_publisher(Bool, '/sim/ground_truth/fallen', qos)}
        n.create_subscription(WrenchStamped, '/sim/push', self._on_push, qos)
        n.create_service(Trigger, '/sim/reset', self._on_reset)
        n.create_service(Trigger, '/sim/start', self._on_start)
        self.held = bool(hold)          # lockstep scenario runs: cycle 0 waits for /sim/start
        self.stamp_offset_ns = int(stamp_offset_ns)   # robot clock - sim clock (NAOqi: DCM time)
        self.msgs = GroundTruthMessages()
        self._fallen = Bool()
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(n)

    def _on_push(self, msg) -> None:
        from nao_sim_bridge.ros_convert import MessageError, push_command
        try:
            push = push_command(msg, self.robot.config.default_push_body)
            if push.is_clear:
                self.robot.clear_push()
            else:
                self.robot.push(push.force, push.body, push.duration_s, push.torque)
                self.node.get_logger().info(f'push {push.force} N at {push.body}')
        except (MessageError, KeyError) as exc:
            self.node.get_logger().error(f'push ignored: {exc}')

    def _on_reset(self, request, response):
        self.robot.reset()
        response.success = True
        response.message = f'standing pose at t = {self.robot.time_s:.3f} s'
        return response

    def _on_start(self, request, response):
        self.held = False
        response.success = True
        response.message = 'started'
        return response

    def wait_for_start(self) -> None:
        """Run callbacks until /sim/start was called (returns at once when not held)."""
        while self.held and self._rclpy.ok():
            self.executor.spin_once(timeout_sec=0.05)

    def publish(self) -> None:
        """Publish the truth of the present cycle (stamp = the robot clock the bridge stamps with)
        and run ready callbacks."""
        from nao_walk.interfaces.stamps import ns_to_stamp
        stamp = ns_to_stamp(self.robot.time_ns + self.stamp_offset_ns)
        gt = self.robot.ground_truth()
        self.msgs.fill(gt, stamp)
        g = self.msgs
        self._fallen.data = bool(gt.fallen)
        for key, msg in (('torso', g.torso), ('com', g.com), ('com_velocity', g.com_velocity),
                         ('zmp', g.zmp), ('cop_left', g.cop_left), ('cop_right', g.cop_right),
                         ('fallen', self._fallen)):
            self.pubs[key].publish(msg)
        self.executor.spin_once(timeout_sec=0.0)

    def close(self) -> None:
        self.executor.remove_node(self.node)
        self.node.destroy_node()
        self._rclpy.try_shutdown()


def ros_params_file(rest: list[str]) -> dict[str, Any]:
    """ROS parameters of a ``--params-file`` among unparsed command-line arguments (the scenario
    runner starts every process with ``--ros-args ... --params-file F``); {} without one."""
    import yaml
    if '--params-file' not in rest:
        return {}
    path = rest[rest.index('--params-file') + 1]
    with open(path, encoding='utf-8') as f:
        data = yaml.safe_load(f) or {}
    out: dict[str, Any] = {}
    for section in data.values():
        if isinstance(section, dict):
            out.update(section.get('ros__parameters', {}))
    return out
