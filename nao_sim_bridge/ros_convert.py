"""Translation between ROS messages and the simulation core (message classes only, no rclpy node).

Conventions (documented in the README interface table):

* stamps: integer nanoseconds of sim time (``stamp_to_ns`` / ``ns_to_stamp``), so lockstep
  matching is exact;
* /joint_commands, /joint_stiffness (trajectory_msgs/JointTrajectory): ``joint_names`` x
  ``points[k].positions`` at ``header.stamp + points[k].time_from_start``; a zero stamp means
  "now" (the latest sensor stamp). The combination mode is ``header.frame_id``: '' or
  'ClearAfter' (default, joint_trajectory_controller semantics), 'ClearAll', 'Merge',
  'ClearBefore' (case and '_' insensitive). A trajectory without points is a valid answer that
  changes nothing (lockstep acknowledgement). NaN positions keep that joint;
* /sim/push (geometry_msgs/WrenchStamped): ``header.frame_id`` = ``<body>`` or
  ``<body>@<duration_s>`` (e.g. ``base_link@0.1``; empty body = base_link), force [N] / torque
  [N m] in world axes; without a duration it acts until a zero wrench arrives.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PointStamped, Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, JointState
from trajectory_msgs.msg import JointTrajectory

from nao_sim_bridge.bridge_inputs import InputLimits, InputRejected, check_point_count, check_times_from_start
from nao_sim_bridge.dcm_engine import Mode
from nao_walk.interfaces.push import PushFormatError, parse_push_frame
from nao_walk.interfaces.stamps import stamp_to_ns

_MODES = {m.value.lower(): m for m in Mode}


class MessageError(InputRejected):
    """A message cannot be translated (the reason is in the text; ``kind`` as in
    :mod:`nao_sim_bridge.bridge_inputs`)."""

    def __init__(self, text: str, kind: str = 'malformed') -> None:
        super().__init__(text, kind)


def duration_to_s(duration) -> float:
    """Seconds of a builtin_interfaces/Duration."""
    return float(duration.sec) + 1e-9 * float(duration.nanosec)


def parse_mode(frame_id: str) -> Mode:
    """DCM combination mode named by ``header.frame_id`` ('' = ClearAfter)."""
    key = frame_id.strip().replace('_', '').lower()
    if key == '':
        return Mode.CLEAR_AFTER
    if key not in _MODES:
        raise MessageError(f"header.frame_id {frame_id!r} is not a mode (expected '', "
                           f"{', '.join(m.value for m in Mode)})")
    return _MODES[key]


@dataclass(frozen=True)
class TrajectoryCommand:
    """A JointTrajectory as DCM engine arguments."""

    names: list[str]
    times_from_start: list[float]
    values: list[list[float]]
    stamp_ns: int            # 0 = now
    mode: Mode


def _as_message_error(check, *args) -> None:
    try:
        check(*args)
    except InputRejected as exc:
        raise MessageError(str(exc), exc.kind) from None


def trajectory_command(msg: JointTrajectory, limits: InputLimits = InputLimits()) -> TrajectoryCommand:
    """Translate; InputRejected for more than ``limits.max_points`` points (checked before any point
    is converted), negative ``time_from_start``, an unknown mode or ragged points (the engine checks
    the rest)."""
    _as_message_error(check_point_count, len(msg.points), limits)
    mode = parse_mode(msg.header.frame_id)
    names = list(msg.joint_names)
    times, values = [], []
    for k, point in enumerate(msg.points):
        pos = list(point.positions)
        if len(pos) != len(names):
            raise MessageError(f'point {k} has {len(pos)} positions for {len(names)} joint names')
        times.append(duration_to_s(point.time_from_start))
        values.append(pos)
    _as_message_error(check_times_from_start, times)
    return TrajectoryCommand(names, times, values, stamp_to_ns(msg.header.stamp), mode)


@dataclass(frozen=True)
class PushCommand:
    """A push at ``body``: force [N] / torque [N m] in ``axes`` ('world' or 'heading', see
    :mod:`nao_walk.interfaces.push`); ``duration_s`` None = until cleared; ``stamp_ns`` = start
    [ns of sim time] (0 = at once)."""

    body: str
    force: tuple[float, float, float]
    torque: tuple[float, float, float]
    duration_s: float | None
    axes: str = 'world'
    stamp_ns: int = 0

    @property
    def is_clear(self) -> bool:
        return not any(self.force) and not any(self.torque)


def push_command(msg: WrenchStamped, default_body: str = 'base_link') -> PushCommand:
    """Translate a WrenchStamped (frame_id ``body[@duration_s][@axes]``)."""
    try:
        frame = parse_push_frame(msg.header.frame_id)
    except PushFormatError as exc:
        raise MessageError(str(exc)) from None
    f = (msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z)
    t = (msg.wrench.torque.x, msg.wrench.torque.y, msg.wrench.torque.z)
    if not all(math.isfinite(v) for v in f + t):
        raise MessageError('push wrench is not finite')
    stamp_ns = stamp_to_ns(msg.header.stamp)
    return PushCommand(frame.body or default_body, f, t, frame.duration_s, frame.axes, stamp_ns)


class SensorMessages:
    """Preallocated sensor messages of the bridge, refilled every cycle."""

    def __init__(self, joint_names, fsr_names, gyro_axes: int, gyro_var: float,
                 accel_var: float) -> None:
        self.joint_state = JointState()
        self.joint_state.name = list(joint_names)
        self.fsr = JointState()
        self.fsr.name = list(fsr_names)
        self.imu = Imu()
        self.imu.header.frame_id = 'imu'
        self.imu.orientation_covariance[0] = -1.0
        gyro_cov = [0.0] * 9
        gyro_cov[0] = gyro_cov[4] = gyro_var
        gyro_cov[8] = gyro_var if gyro_axes == 3 else 1e6   # 2-axis gyro: z unknown (reported 0)
        self.imu.angular_velocity_covariance = gyro_cov
        acc_cov = [0.0] * 9
        acc_cov[0] = acc_cov[4] = acc_cov[8] = accel_var
        self.imu.linear_acceleration_covariance = acc_cov

    def fill(self, frame, stamp: Time) -> None:
        """Fill from a :class:`nao_sim_bridge.sim_robot.SensorFrame`."""
        js = self.joint_state
        js.header.stamp = stamp
        js.position = frame.joint_position.tolist()
        js.velocity = frame.joint_velocity.tolist()
        js.effort = frame.joint_effort.tolist()
        self.fsr.header.stamp = stamp
        self.fsr.effort = frame.fsr.tolist()
        imu = self.imu
        imu.header.stamp = stamp
        g, a = frame.gyro, frame.accel
        imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z = \
            float(g[0]), float(g[1]), float(g[2])
        imu.linear_acceleration.x, imu.linear_acceleration.y, imu.linear_acceleration.z = \
            float(a[0]), float(a[1]), float(a[2])


def _set_point(msg, xyz) -> None:
    msg.x, msg.y, msg.z = float(xyz[0]), float(xyz[1]), float(xyz[2])


class GroundTruthMessages:
    """Preallocated /sim/ground_truth/* messages (frame 'world'; odometry twist in base_link)."""

    def __init__(self) -> None:
        self.torso = Odometry()
        self.torso.header.frame_id = 'world'
        self.torso.child_frame_id = 'base_link'
        self.com = PointStamped()
        self.com_velocity = Vector3Stamped()
        self.zmp = PointStamped()
        self.cop_left = PointStamped()
        self.cop_right = PointStamped()
        for m in (self.com, self.com_velocity, self.zmp, self.cop_left, self.cop_right):
            m.header.frame_id = 'world'

    def fill(self, gt, stamp: Time) -> None:
        """Fill from a :class:`nao_sim_bridge.ground_truth.GroundTruth`."""
        o = self.torso
        o.header.stamp = stamp
        _set_point(o.pose.pose.position, gt.torso_position)
        q = o.pose.pose.orientation
        q.w, q.x, q.y, q.z = (float(v) for v in gt.torso_quat_wxyz)
        _set_point(o.twist.twist.linear, gt.torso_linear_velocity_local)
        _set_point(o.twist.twist.angular, gt.torso_angular_velocity_local)
        for msg, value in ((self.com, gt.com), (self.zmp, gt.contacts.zmp),
                           (self.cop_left, gt.contacts.cop_left),
                           (self.cop_right, gt.contacts.cop_right)):
            msg.header.stamp = stamp
            _set_point(msg.point, value)
        self.com_velocity.header.stamp = stamp
        _set_point(self.com_velocity.vector, gt.com_velocity)



def diagnostics_message(stamp: Time, message: str, warn: bool,
                        values: dict[str, str], error: bool = False) -> DiagnosticArray:
    """/diagnostics array with one status 'sim_bridge' (level ERROR if ``error``, else WARN if ``warn``)."""
    status = DiagnosticStatus(name='sim_bridge', hardware_id='nao_sim', message=message)
    status.level = (DiagnosticStatus.ERROR if error else
                    DiagnosticStatus.WARN if warn else DiagnosticStatus.OK)
    status.values = [KeyValue(key=k, value=v) for k, v in values.items()]
    msg = DiagnosticArray(status=[status])
    msg.header.stamp = stamp
    return msg
