"""The robot for 3D viewers: /tf, /tf_static and /robot_description computed from /joint_states (no rclpy).

rclpy has no tf2_msgs here, so nothing in the graph publishes /tf; the logger computes it and writes the
CDR of ``tf2_msgs/msg/TFMessage`` (serialised with rosbags' Jazzy typestore) into the bag, so Foxglove's 3D
panel (or RViz on a replay) shows the NAO walking from the bag alone.

Frames (REP 105/120):

* ``world`` -> ``odom`` (simulation only): ``T_world_odom = T_world_base(ground truth) · T_odom_base⁻¹``, so
  the robot drawn through ``odom`` stands where the simulator has it and the ``odom`` frame shows the
  odometry drift.
* ``odom`` -> ``base_footprint``: planar pose (x, y [m], yaw [rad]) of ``/odom`` (state_estimator); without
  /odom the planar part of the ground truth.
* ``base_footprint`` -> ``base_link``: torso height z [m] above the lower sole and torso roll/pitch:
  ``R_fp_base = Rz(-yaw)·R_world_base`` (ground truth, else level), ``z = -min_sole (R_fp_base · p_base_sole).z``
  with the soles' positions from FK.
* ``parent`` -> ``child`` of every moving URDF joint: ``T_parent_child = T_base_parent⁻¹ · T_base_child`` from
  :class:`nao_walk.kinematics.Kinematics` (the URDF in ``urdf/``) at the measured angles; fixed joints once
  on ``/tf_static``.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from rosbags.typesys.store import Typestore

from nao_walk.description.robot_model import MOVING_TYPES
from nao_walk.kinematics import Kinematics

TF = '/tf'
TF_STATIC = '/tf_static'
ROBOT_DESCRIPTION = '/robot_description'
TF_TYPE = 'tf2_msgs/msg/TFMessage'
STRING_TYPE = 'std_msgs/msg/String'

Pose = tuple[NDArray[np.float64], NDArray[np.float64]]     # (position (3,) [m], quaternion wxyz)


def quat_from_matrices(r: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unit quaternions (w, x, y, z), shape (n, 4), of rotations r (n, 3, 3) (vectorised Shepperd)."""
    r = np.asarray(r, float).reshape(-1, 3, 3)
    w = np.sqrt(np.maximum(0.0, 1.0 + r[:, 0, 0] + r[:, 1, 1] + r[:, 2, 2])) / 2
    x = np.sqrt(np.maximum(0.0, 1.0 + r[:, 0, 0] - r[:, 1, 1] - r[:, 2, 2])) / 2
    y = np.sqrt(np.maximum(0.0, 1.0 - r[:, 0, 0] + r[:, 1, 1] - r[:, 2, 2])) / 2
    z = np.sqrt(np.maximum(0.0, 1.0 - r[:, 0, 0] - r[:, 1, 1] + r[:, 2, 2])) / 2
    x = np.copysign(x, r[:, 2, 1] - r[:, 1, 2])
    y = np.copysign(y, r[:, 0, 2] - r[:, 2, 0])
    z = np.copysign(z, r[:, 1, 0] - r[:, 0, 1])
    q = np.stack([w, x, y, z], axis=1)
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def matrix_from_quat(q) -> NDArray[np.float64]:
    """3×3 rotation of a quaternion (w, x, y, z)."""
    w, x, y, z = np.asarray(q, float) / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _homogeneous(rot: NDArray[np.float64], pos) -> NDArray[np.float64]:
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = rot, pos
    return t


def _rz(yaw: float) -> NDArray[np.float64]:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class RobotTf:
    """Transforms of the NAO from joint angles and torso poses; CDR messages for the bag.

    Feed :meth:`set_odom` / :meth:`set_ground_truth` with the latest poses and call :meth:`tf_message` per
    /joint_states. Missing joints keep 0 rad (a real robot's hands, say).
    """

    def __init__(self, typestore: Typestore, kinematics: Kinematics | None = None) -> None:
        self.ts = typestore
        self.kin = kinematics or Kinematics()
        model = self.kin.model
        joints = list(model.joints.values())
        self.moving = [j for j in joints if j.type in MOVING_TYPES]
        self.fixed = [j for j in joints if j.type not in MOVING_TYPES]
        idx = self.kin.index
        self._par = np.array([idx[j.parent] for j in self.moving])
        self._chi = np.array([idx[j.child] for j in self.moving])
        self._soles = [idx[n] for n in ('l_sole', 'r_sole') if n in idx]
        self._q_index = {n: i for i, n in enumerate(self.kin.joint_names)}
        self.q = np.zeros(len(self.kin.joint_names))
        self.odom: tuple[float, float, float] | None = None        # x, y [m], yaw [rad]
        self.ground_truth: Pose | None = None

    # ------------------------------------------------------------------ inputs
    def set_joint_positions(self, names, positions) -> None:
        """Update the angles [rad] of the named joints (unknown names and non-finite values are ignored)."""
        for name, value in zip(names, positions):
            i = self._q_index.get(name)
            if i is not None and math.isfinite(value):
                self.q[i] = value

    def set_odom(self, x: float, y: float, qw: float, qx: float, qy: float, qz: float) -> None:
        yaw = math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
        self.odom = (float(x), float(y), yaw)

    def set_ground_truth(self, position, quat_wxyz) -> None:
        q = np.asarray(quat_wxyz, float)
        if np.all(np.isfinite(q)) and np.linalg.norm(q) > 0:
            self.ground_truth = (np.asarray(position, float), q / np.linalg.norm(q))

    # -------------------------------------------------------------- transforms
    def joint_transforms(self) -> list[tuple[str, str, NDArray[np.float64]]]:
        """(parent, child, T_parent_child 4×4) of every moving joint at the current angles."""
        f = self.kin.forward_array(self.q)
        fp, fc = f[self._par], f[self._chi]
        rp_t = np.transpose(fp[:, :3, :3], (0, 2, 1))
        rot = rp_t @ fc[:, :3, :3]
        pos = np.einsum('nij,nj->ni', rp_t, fc[:, :3, 3] - fp[:, :3, 3])
        local = np.tile(np.eye(4), (len(self.moving), 1, 1))
        local[:, :3, :3], local[:, :3, 3] = rot, pos
        self._frames = f
        return [(j.parent, j.child, local[k]) for k, j in enumerate(self.moving)]

    def base_transforms(self) -> list[tuple[str, str, NDArray[np.float64]]]:
        """world->odom (with ground truth), odom->base_footprint, base_footprint->base_link."""
        f = getattr(self, '_frames', None)
        if f is None:
            f = self.kin.forward_array(self.q)
        gt = self.ground_truth
        r_wb = matrix_from_quat(gt[1]) if gt is not None else np.eye(3)
        yaw_gt = math.atan2(r_wb[1, 0], r_wb[0, 0])
        r_fb = _rz(-yaw_gt) @ r_wb
        soles = [(r_fb @ f[i, :3, 3])[2] for i in self._soles]
        z = -min(soles) if soles else 0.0
        t_fb = _homogeneous(r_fb, (0.0, 0.0, z))
        if self.odom is not None:
            x, y, yaw = self.odom
        elif gt is not None:
            x, y, yaw = float(gt[0][0]), float(gt[0][1]), yaw_gt
        else:
            x, y, yaw = 0.0, 0.0, 0.0
        t_of = _homogeneous(_rz(yaw), (x, y, 0.0))
        out = [('odom', 'base_footprint', t_of), ('base_footprint', 'base_link', t_fb)]
        if gt is not None:
            t_wb = _homogeneous(r_wb, gt[0])
            t_ob = t_of @ t_fb
            r_ob_t = t_ob[:3, :3].T
            inv_ob = _homogeneous(r_ob_t, -r_ob_t @ t_ob[:3, 3])
            out.insert(0, ('world', 'odom', t_wb @ inv_ob))
        return out

    def static_transforms(self) -> list[tuple[str, str, NDArray[np.float64]]]:
        return [(j.parent, j.child, j.origin) for j in self.fixed]

    # ---------------------------------------------------------------- messages
    def _tf_cdr(self, t_ns: int, transforms) -> bytes:
        T = self.ts.types
        sec, nsec = divmod(int(t_ns), 1_000_000_000)
        stamp = T['builtin_interfaces/msg/Time'](sec=sec, nanosec=nsec)
        mats = np.array([m for _p, _c, m in transforms]).reshape(-1, 4, 4)
        quats = quat_from_matrices(mats[:, :3, :3])
        items = []
        for (parent, child, m), q in zip(transforms, quats):
            items.append(T['geometry_msgs/msg/TransformStamped'](
                header=T['std_msgs/msg/Header'](stamp=stamp, frame_id=parent), child_frame_id=child,
                transform=T['geometry_msgs/msg/Transform'](
                    translation=T['geometry_msgs/msg/Vector3'](x=float(m[0, 3]), y=float(m[1, 3]), z=float(m[2, 3])),
                    rotation=T['geometry_msgs/msg/Quaternion'](x=float(q[1]), y=float(q[2]), z=float(q[3]),
                                                               w=float(q[0])))))
        return bytes(self.ts.serialize_cdr(T[TF_TYPE](transforms=items), TF_TYPE))

    def tf_message(self, t_ns: int) -> bytes:
        """CDR of /tf at ``t_ns``: the moving joints and the base frames."""
        joints = self.joint_transforms()
        return self._tf_cdr(t_ns, self.base_transforms() + joints)

    def tf_static_message(self, t_ns: int) -> bytes:
        return self._tf_cdr(t_ns, self.static_transforms())

    def description_message(self) -> bytes:
        """CDR of std_msgs/String holding the URDF (for /robot_description)."""
        msg = self.ts.types[STRING_TYPE](data=self.kin.model.urdf_text)
        return bytes(self.ts.serialize_cdr(msg, STRING_TYPE))


def _generated_qos(durability: str, depth: int) -> list:
    """Offered QoS of a topic the logger writes itself (RELIABLE, KEEP_LAST(depth), infinite durations)."""
    from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
    inf = QosTime(sec=9223372036, nsec=854775807)
    return [Qos(history=QosHistory.KEEP_LAST, depth=depth, reliability=QosReliability.RELIABLE,
                durability=QosDurability.__members__[durability], deadline=inf, lifespan=inf,
                liveliness=QosLiveliness.AUTOMATIC, liveliness_lease_duration=inf,
                avoid_ros_namespace_conventions=False)]


class RobotRecorder:
    """Feeds :class:`RobotTf` from recorded CDR messages and pushes /tf, /tf_static, /robot_description.

    ``recorder`` is a :class:`nao_logger.recorder.Recorder` (``add_topic``, ``push``, ``typestore``).
    /tf_static and /robot_description are written once, stamped like the first /joint_states (so they
    precede every /tf in bag time); /tf at most every ``period_s`` of bag time.
    """

    JOINT_STATES = '/joint_states'
    ODOM = '/odom'
    GROUND_TRUTH = '/sim/ground_truth/torso'

    def __init__(self, recorder, period_s: float = 0.02, robot: RobotTf | None = None) -> None:
        self.rec = recorder
        self.ts = recorder.typestore
        self.robot = robot or RobotTf(self.ts)
        self.period_ns = int(max(0.0, period_s) * 1e9)
        self.ids = {TF: recorder.add_topic(TF, TF_TYPE, _generated_qos('VOLATILE', 100)),
                    TF_STATIC: recorder.add_topic(TF_STATIC, TF_TYPE, _generated_qos('TRANSIENT_LOCAL', 1)),
                    ROBOT_DESCRIPTION: recorder.add_topic(ROBOT_DESCRIPTION, STRING_TYPE,
                                                          _generated_qos('TRANSIENT_LOCAL', 1))}
        self.topics = set(self.ids)
        self._static_done = False
        self._next_tf = -1
        self.errors = 0

    def drop(self, topic: str) -> None:
        """The graph publishes ``topic`` itself: stop generating it."""
        self.topics.discard(topic)

    def feeder(self, topic: str):
        """Function (t_ns, cdr) for the topics the model needs, None for the others."""
        handlers = {self.JOINT_STATES: self._joint_states, self.ODOM: self._odom,
                    self.GROUND_TRUTH: self._ground_truth}
        handler = handlers.get(topic)
        if handler is None:
            return None

        def feed(t_ns: int, data: bytes) -> None:
            try:
                handler(t_ns, data)
            except Exception:  # noqa: BLE001 - a malformed message must not stop the recording
                self.errors += 1
        return feed

    def _odom(self, _t: int, data: bytes) -> None:
        m = self.ts.deserialize_cdr(data, 'nav_msgs/msg/Odometry')
        p, q = m.pose.pose.position, m.pose.pose.orientation
        self.robot.set_odom(p.x, p.y, q.w, q.x, q.y, q.z)

    def _ground_truth(self, _t: int, data: bytes) -> None:
        m = self.ts.deserialize_cdr(data, 'nav_msgs/msg/Odometry')
        p, q = m.pose.pose.position, m.pose.pose.orientation
        self.robot.set_ground_truth((p.x, p.y, p.z), (q.w, q.x, q.y, q.z))

    def _joint_states(self, t_ns: int, data: bytes) -> None:
        m = self.ts.deserialize_cdr(data, 'sensor_msgs/msg/JointState')
        self.robot.set_joint_positions(m.name, m.position)
        if not self._static_done:
            self._static_done = True
            if TF_STATIC in self.topics:
                self.rec.push(self.ids[TF_STATIC], t_ns, self.robot.tf_static_message(t_ns))
            if ROBOT_DESCRIPTION in self.topics:
                self.rec.push(self.ids[ROBOT_DESCRIPTION], t_ns, self.robot.description_message())
        if TF in self.topics and t_ns >= self._next_tf:
            self._next_tf = t_ns + self.period_ns
            self.rec.push(self.ids[TF], t_ns, self.robot.tf_message(t_ns))
