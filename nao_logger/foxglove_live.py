"""``nao_foxglove`` node: the running graph live in Foxglove (WebSocket server of the ``foxglove-sdk`` package).

Open Foxglove, "Open connection" -> ``ws://<host>:<port>`` (default ``ws://127.0.0.1:8765``), and load
``config/foxglove_layout.json``. Channels:

==================  ================================  =====================================================
channel             schema (encoding)                 content
==================  ================================  =====================================================
/tf                 foxglove.FrameTransforms (proto)  world->odom->base_footprint->base_link and every URDF
                                                      joint (:class:`nao_logger.robot_tf.RobotTf`, our FK),
                                                      at most every ``tf_period_s`` of the joint_states stamps
/tf_static          foxglove.FrameTransforms (proto)  fixed URDF joints (every 2 s, steady clock)
/robot_description  std_msgs/msg/String (json)        ``{"data": URDF}`` (every 2 s, steady clock)
/walk/lipm          nao_walk.lipm (json)              the named pendulum fields (``LipmRecord``)
/walk/com_state     nao_walk.com_state (json)         filtered CoM x, y [m], vx, vy [m/s], support frame
/walk/support_foot  nao_walk.support_foot (json)      ``{"data": +1 left / -1 right / 0 both / 2 none}``
/walk/torso_tilt    nao_walk.torso_tilt (json)        ``{"data": rad}``
/cmd_vel            nao_walk.cmd_vel (json)           ``{"vx", "vy" [m/s], "wz" [rad/s]}``
/sim/push           nao_walk.push (json)              ``{"fx", "fy", "fz" [N], "frame_id"}``
==================  ================================  =====================================================

Parameters: ``host`` ('127.0.0.1': local only), ``port`` (8765), ``tf_period_s`` (0.02). The node is a viewer:
it only subscribes; the server runs in the SDK's own threads.
"""
from __future__ import annotations

import json

import numpy as np

import rclpy
from foxglove import Channel, Schema, start_server
from foxglove.channels import FrameTransformsChannel
from foxglove.messages import FrameTransform, FrameTransforms, Quaternion, Timestamp, Vector3
from geometry_msgs.msg import Twist, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Int8

from nao_logger.robot_tf import RobotTf, quat_from_matrices
from nao_walk.interfaces.parameters import refuse_live_changes
from nao_walk.interfaces import topics as W
from nao_walk.interfaces.records import LipmRecord, RecordCodec, RecordError

STRING_SCHEMA = Schema(name='std_msgs/msg/String', encoding='jsonschema',
                       data=json.dumps({'type': 'object', 'properties': {'data': {'type': 'string'}}}).encode())


def _json_channel(topic: str, name: str, fields: dict[str, str]) -> Channel:
    schema = {'type': 'object', 'properties': {k: {'type': v} for k, v in fields.items()}}
    return Channel(topic, message_encoding='json',
                   schema=Schema(name=name, encoding='jsonschema', data=json.dumps(schema).encode()))


def frame_transforms(t_ns: int, transforms) -> FrameTransforms:
    """foxglove FrameTransforms of (parent, child, 4×4) at ``t_ns``."""
    sec, nsec = divmod(int(t_ns), 1_000_000_000)
    stamp = Timestamp(sec=sec, nsec=nsec)
    mats = np.array([m for _p, _c, m in transforms]).reshape(-1, 4, 4)
    quats = quat_from_matrices(mats[:, :3, :3])
    return FrameTransforms(transforms=[
        FrameTransform(timestamp=stamp, parent_frame_id=p, child_frame_id=c,
                       translation=Vector3(x=float(m[0, 3]), y=float(m[1, 3]), z=float(m[2, 3])),
                       rotation=Quaternion(x=float(q[1]), y=float(q[2]), z=float(q[3]), w=float(q[0])))
        for (p, c, m), q in zip(transforms, quats)])


class FoxgloveNode(Node):
    """Thin node: ROS subscriptions -> RobotTf / JSON -> foxglove-sdk channels."""

    def __init__(self, **kwargs) -> None:
        super().__init__('nao_foxglove', **kwargs)
        refuse_live_changes(self)      # parameters are read at start
        host = str(self.declare_parameter('host', '127.0.0.1').value)
        port = int(self.declare_parameter('port', 8765).value)
        self.period_ns = int(float(self.declare_parameter('tf_period_s', 0.02).value) * 1e9)
        self.robot = RobotTf(get_typestore(Stores.ROS2_JAZZY))
        self._lipm_codec = RecordCodec(LipmRecord)
        self.ch_tf = FrameTransformsChannel('/tf')
        self.ch_static = FrameTransformsChannel('/tf_static')
        self.ch_urdf = Channel('/robot_description', message_encoding='json', schema=STRING_SCHEMA)
        self.ch = {
            W.LIPM: _json_channel(W.LIPM, 'nao_walk.lipm', {n: 'number' for n in LipmRecord.names()}),
            W.COM_STATE: _json_channel(W.COM_STATE, 'nao_walk.com_state',
                                       {'x': 'number', 'y': 'number', 'vx': 'number', 'vy': 'number',
                                        'frame_id': 'string'}),
            W.SUPPORT_FOOT: _json_channel(W.SUPPORT_FOOT, 'nao_walk.support_foot', {'data': 'number'}),
            W.TORSO_TILT: _json_channel(W.TORSO_TILT, 'nao_walk.torso_tilt', {'data': 'number'}),
            W.CMD_VEL: _json_channel(W.CMD_VEL, 'nao_walk.cmd_vel', {'vx': 'number', 'vy': 'number', 'wz': 'number'}),
            W.PUSH: _json_channel(W.PUSH, 'nao_walk.push', {'fx': 'number', 'fy': 'number', 'fz': 'number',
                                                            'frame_id': 'string'}),
        }
        self.server = start_server(name='nao_walk', host=host, port=port)
        self.get_logger().info(f'Foxglove WebSocket server on ws://{host}:{self.server.port}')
        self._next_tf = -1
        self._last_t = 0
        qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        # /tf_static and the URDF again every 2 s (steady clock): clients that connect later get them too
        self.create_timer(2.0, self.send_latched, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.create_subscription(JointState, '/joint_states', self._on_joints, qos)
        self.create_subscription(Odometry, '/odom', self._on_odom, qos)
        self.create_subscription(Odometry, W.GT_TORSO, self._on_ground_truth, qos)
        self.create_subscription(JointState, W.LIPM, self._on_lipm, qos)
        self.create_subscription(Odometry, W.COM_STATE, self._on_com, qos)
        self.create_subscription(Int8, W.SUPPORT_FOOT, lambda m: self._log(W.SUPPORT_FOOT, {'data': m.data}), qos)
        self.create_subscription(Float64, W.TORSO_TILT, lambda m: self._log(W.TORSO_TILT, {'data': m.data}), qos)
        self.create_subscription(Twist, W.CMD_VEL, lambda m: self._log(W.CMD_VEL, {
            'vx': m.linear.x, 'vy': m.linear.y, 'wz': m.angular.z}), qos)
        self.create_subscription(WrenchStamped, W.PUSH, lambda m: self._log(W.PUSH, {
            'fx': m.wrench.force.x, 'fy': m.wrench.force.y, 'fz': m.wrench.force.z,
            'frame_id': m.header.frame_id}), qos)

    # ------------------------------------------------------------------ inputs
    @staticmethod
    def _t(stamp) -> int:
        return stamp.sec * 1_000_000_000 + stamp.nanosec

    def _on_joints(self, msg: JointState) -> None:
        self.robot.set_joint_positions(msg.name, msg.position)
        t = self._t(msg.header.stamp)
        self._last_t = t
        if t < self._next_tf and t >= self._next_tf - 10 * self.period_ns:
            return
        self._next_tf = t + self.period_ns
        joints = self.robot.joint_transforms()
        self.ch_tf.log(frame_transforms(t, self.robot.base_transforms() + joints), log_time=t)

    def _on_odom(self, msg: Odometry) -> None:
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        self.robot.set_odom(p.x, p.y, q.w, q.x, q.y, q.z)

    def _on_ground_truth(self, msg: Odometry) -> None:
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        self.robot.set_ground_truth((p.x, p.y, p.z), (q.w, q.x, q.y, q.z))

    def _on_lipm(self, msg: JointState) -> None:
        try:
            rec = self._lipm_codec.from_msg(msg)[0]
        except RecordError as exc:
            self.get_logger().warning(f'{W.LIPM}: {exc}; not forwarded', throttle_duration_sec=5.0)
            return
        self._log(W.LIPM, dict(zip(rec.names(), rec.values())))

    def _on_com(self, msg: Odometry) -> None:
        p, v = msg.pose.pose.position, msg.twist.twist.linear
        self._log(W.COM_STATE, {'x': p.x, 'y': p.y, 'vx': v.x, 'vy': v.y, 'frame_id': msg.header.frame_id})

    def _log(self, topic: str, payload: dict) -> None:
        self.ch[topic].log(payload, log_time=self._last_t or None)

    def send_latched(self) -> None:
        """/tf_static and /robot_description (the SDK drops them when nobody subscribes)."""
        t = self._last_t
        self.ch_static.log(frame_transforms(t, self.robot.static_transforms()), log_time=t or None)
        self.ch_urdf.log({'data': self.robot.kin.model.urdf_text}, log_time=t or None)

    def shutdown(self) -> None:
        self.server.stop()


def main(args=None) -> None:
    from rclpy.executors import ExternalShutdownException
    from nao_walk.interfaces.discovery import default_to_localhost
    default_to_localhost()
    rclpy.init(args=args)
    node = FoxgloveNode()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.shutdown()
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
