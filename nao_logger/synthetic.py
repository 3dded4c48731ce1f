"""Synthetic bags (no ROS): sample messages of every graph type and a walking run with pushes.

Used by the tests and the benchmark. Messages are built and CDR-serialized with the rosbags Jazzy typestore
(byte-identical to rclpy's serialization for these types).

Walking model of :func:`walking_bag` (a caricature with the thesis' signal shapes, not a simulation):
phases of ``phase_s`` alternate left/right; the lateral CoM swings as ``y = A cosh(k t)`` inside a phase
(t in [-T/2, T/2], k = sqrt(g / z_c)), the pendulum origin y = +-w/2; speed ramps to ``speed_mps`` with torso
tilt proportional to the speed error; a lateral push prolongs the phase containing it by ``push_extra_s``.
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
from rosbags.typesys import Stores, get_typestore

from nao_walk.interfaces import topics as W
from nao_walk.interfaces.records import LipmRecord, Record
from nao_logger.recorder import Recorder

TS = get_typestore(Stores.ROS2_JAZZY)


def _t(t_s: float):
    sec = int(np.floor(t_s))
    return TS.types['builtin_interfaces/msg/Time'](sec=sec, nanosec=int(round((t_s - sec) * 1e9)) % 1_000_000_000)


def _h(t_s: float, frame: str = ''):
    return TS.types['std_msgs/msg/Header'](stamp=_t(t_s), frame_id=frame)


def _v3(x=0.0, y=0.0, z=0.0):
    return TS.types['geometry_msgs/msg/Vector3'](x=float(x), y=float(y), z=float(z))


def _pt(x=0.0, y=0.0, z=0.0):
    return TS.types['geometry_msgs/msg/Point'](x=float(x), y=float(y), z=float(z))


def _q(w=1.0, x=0.0, y=0.0, z=0.0):
    return TS.types['geometry_msgs/msg/Quaternion'](x=float(x), y=float(y), z=float(z), w=float(w))


def odometry(t_s: float, pos=(0.0, 0.0, 0.0), vel=(0.0, 0.0, 0.0), frame='world', child='base_link'):
    T = TS.types
    pose = T['geometry_msgs/msg/PoseWithCovariance'](pose=T['geometry_msgs/msg/Pose'](position=_pt(*pos),
                                                                                        orientation=_q()),
                                                      covariance=np.zeros(36))
    twist = T['geometry_msgs/msg/TwistWithCovariance'](twist=T['geometry_msgs/msg/Twist'](linear=_v3(*vel),
                                                                                           angular=_v3()),
                                                       covariance=np.zeros(36))
    return T['nav_msgs/msg/Odometry'](header=_h(t_s, frame), child_frame_id=child, pose=pose, twist=twist)


def sample_messages(t_s: float = 1.25, joint_names: tuple[str, ...] = ('LKneePitch', 'RKneePitch')) -> dict:
    """topic -> (msgtype, message) for every standard type the graph uses."""
    T = TS.types
    n = len(joint_names)
    js = T['sensor_msgs/msg/JointState'](header=_h(t_s), name=list(joint_names),
                                          position=np.arange(n, dtype=float) * 0.1 + 0.5,
                                          velocity=np.arange(n, dtype=float) * -0.2,
                                          effort=np.arange(n, dtype=float) + 3.0)
    imu = T['sensor_msgs/msg/Imu'](header=_h(t_s, 'imu'), orientation=_q(), orientation_covariance=np.r_[-1.0, np.zeros(8)],
                                   angular_velocity=_v3(0.1, -0.2, 0.3), angular_velocity_covariance=np.zeros(9),
                                   linear_acceleration=_v3(0.0, 0.0, 9.81), linear_acceleration_covariance=np.zeros(9))
    pt = T['trajectory_msgs/msg/JointTrajectoryPoint'](
        positions=np.array([0.1 * (i + 1) for i in range(n)]), velocities=np.zeros(n), accelerations=np.zeros(0),
        effort=np.zeros(0), time_from_start=T['builtin_interfaces/msg/Duration'](sec=0, nanosec=10_000_000))
    traj = T['trajectory_msgs/msg/JointTrajectory'](header=_h(t_s), joint_names=list(joint_names), points=[pt])
    lipm = record_msg(LipmRecord, t_s, 'l_sole', {n: float(i) for i, n in enumerate(LipmRecord.names())})
    return {
        '/clock': ('rosgraph_msgs/msg/Clock', T['rosgraph_msgs/msg/Clock'](clock=_t(t_s))),
        '/joint_states': ('sensor_msgs/msg/JointState', js),
        '/imu': ('sensor_msgs/msg/Imu', imu),
        '/joint_commands': ('trajectory_msgs/msg/JointTrajectory', traj),
        W.GT_TORSO: ('nav_msgs/msg/Odometry', odometry(t_s, (1.0, 2.0, 0.3), (0.2, 0.0, 0.0))),
        W.GT_COM: ('geometry_msgs/msg/PointStamped',
                   T['geometry_msgs/msg/PointStamped'](header=_h(t_s, 'world'), point=_pt(0.01, 0.02, 0.26))),
        W.GT_COM_VELOCITY: ('geometry_msgs/msg/Vector3Stamped',
                            T['geometry_msgs/msg/Vector3Stamped'](header=_h(t_s, 'world'), vector=_v3(0.2, -0.1, 0))),
        W.PUSH: ('geometry_msgs/msg/WrenchStamped', T['geometry_msgs/msg/WrenchStamped'](
            header=_h(t_s, 'base_link'), wrench=T['geometry_msgs/msg/Wrench'](force=_v3(0, 15.0, 0), torque=_v3()))),
        W.CMD_VEL: ('geometry_msgs/msg/Twist', T['geometry_msgs/msg/Twist'](linear=_v3(0.2), angular=_v3(0, 0, 0.1))),
        '/goal_pose': ('geometry_msgs/msg/PoseStamped', T['geometry_msgs/msg/PoseStamped'](
            header=_h(t_s, 'odom'), pose=T['geometry_msgs/msg/Pose'](position=_pt(1, 0, 0), orientation=_q()))),
        W.GT_FALLEN: ('std_msgs/msg/Bool', T['std_msgs/msg/Bool'](data=True)),
        W.SUPPORT_FOOT: ('std_msgs/msg/Int8', T['std_msgs/msg/Int8'](data=-1)),
        W.TORSO_TILT: ('std_msgs/msg/Float64', T['std_msgs/msg/Float64'](data=0.05)),
        W.LIPM: ('sensor_msgs/msg/JointState', lipm),
        '/walk/state': ('std_msgs/msg/String', T['std_msgs/msg/String'](data='walking')),
    }


def record_msg(cls: type[Record], t_s: float, frame_id: str, values: dict[str, float]):
    """A record (all fields 0 but ``values``) as the rosbags JointState the nodes publish."""
    rec = replace(cls.from_values([0.0] * len(cls.names())), **values)
    return TS.types['sensor_msgs/msg/JointState'](header=_h(t_s, frame_id), name=list(cls.names()),
                                              position=np.array(rec.values()), velocity=np.zeros(0),
                                              effort=np.zeros(0))


def serialize(msg, msgtype: str) -> bytes:
    return bytes(TS.serialize_cdr(msg, msgtype))


def write_bag(output_dir: str | Path, messages: list[tuple[str, str, int, object]], **kwargs) -> Path:
    """Write (topic, msgtype, t_ns, message) into a new bag under ``output_dir``; returns the bag path."""
    rec = Recorder(output_dir, **kwargs)
    ids = {}
    for topic, msgtype, _t_ns, _m in messages:
        if topic not in ids:
            ids[topic] = rec.add_topic(topic, msgtype)
    path = rec.start()
    for topic, msgtype, t_ns, msg in messages:
        rec.push(ids[topic], t_ns, serialize(msg, msgtype))
    rec.stop()
    rec.close()
    return path


def walking_bag(output_dir: str | Path, *, duration_s: float = 12.0, rate_hz: float = 100.0,
                phase_s: float = 0.5, speed_mps: float = 0.2, z_c: float = 0.265, width_m: float = 0.1,
                push_t_s: float = 5.0, push_force_n: float = 20.0, push_len_s: float = 0.1,
                frontal_push_t_s: float = 8.0, push_extra_s: float = 0.2) -> Path:
    """A walking bag with the topics of ``walk_topics`` (see module doc); returns its path."""
    T = TS.types
    k = np.sqrt(9.81 / z_c)
    msgs: list = []
    # phase boundaries, the one containing the lateral push prolonged
    bounds = [0.0]
    while bounds[-1] < duration_s:
        nxt = bounds[-1] + phase_s
        if bounds[-1] <= push_t_s < nxt:
            nxt += push_extra_s
        bounds.append(nxt)
    dt = 1.0 / rate_hz
    x_world = 0.0
    for i in range(int(duration_s * rate_hz)):
        t = i * dt
        ns = int(round(t * 1e9))
        ph = int(np.searchsorted(bounds, t, side='right') - 1)
        tb, te = bounds[ph], bounds[ph + 1]
        tau = t - (tb + te) / 2
        side = 1 if ph % 2 == 0 else -1
        v_cmd = speed_mps if t >= 1.0 else 0.0
        v = speed_mps * min(max(t - 1.0, 0.0) / 2.0, 1.0)
        x_world += v * dt
        y = side * width_m / 2 - side * 0.02 * np.cosh(k * tau) / np.cosh(k * phase_s / 2)
        x_sup = v * tau
        lipm = record_msg(LipmRecord, t, 'l_sole' if side > 0 else 'r_sole', dict(
            t=tau, t_b=tb - (tb + te) / 2, t_e=te - (tb + te) / 2, origin_x=0.0, origin_y=side * width_m / 2,
            s_x=v * phase_s, predicted_vx=1.2 * v, support=side))
        f = (0.0, push_force_n, 0.0) if push_t_s <= t < push_t_s + push_len_s else \
            (-push_force_n, 0.0, 0.0) if frontal_push_t_s <= t < frontal_push_t_s + push_len_s else (0.0, 0.0, 0.0)
        wrench = T['geometry_msgs/msg/WrenchStamped'](
            header=_h(t, 'base_link'), wrench=T['geometry_msgs/msg/Wrench'](force=_v3(*f), torque=_v3()))
        msgs += [
            ('/clock', 'rosgraph_msgs/msg/Clock', ns, T['rosgraph_msgs/msg/Clock'](clock=_t(t))),
            (W.SUPPORT_FOOT, 'std_msgs/msg/Int8', ns, T['std_msgs/msg/Int8'](data=side)),
            (W.LIPM, 'sensor_msgs/msg/JointState', ns, lipm),
            (W.COM_STATE, 'nav_msgs/msg/Odometry', ns, odometry(t, (x_sup, y, z_c), (v, 0.0, 0.0), 'support', 'com')),
            (W.TORSO_TILT, 'std_msgs/msg/Float64', ns, T['std_msgs/msg/Float64'](data=0.5 * (v_cmd - v))),
            (W.CMD_VEL, 'geometry_msgs/msg/Twist', ns, T['geometry_msgs/msg/Twist'](linear=_v3(v_cmd), angular=_v3())),
            (W.PUSH, 'geometry_msgs/msg/WrenchStamped', ns, wrench),
            (W.GT_TORSO, 'nav_msgs/msg/Odometry', ns, odometry(t, (x_world, y, 0.33), (v, 0.0, 0.0))),
            (W.GT_COM, 'geometry_msgs/msg/PointStamped', ns, T['geometry_msgs/msg/PointStamped'](
                header=_h(t, 'world'), point=_pt(x_world, y, z_c))),
            (W.GT_COM_VELOCITY, 'geometry_msgs/msg/Vector3Stamped', ns, T['geometry_msgs/msg/Vector3Stamped'](
                header=_h(t, 'world'), vector=_v3(v, 0.0, 0.0))),
            (W.GT_FALLEN, 'std_msgs/msg/Bool', ns, T['std_msgs/msg/Bool'](data=False)),
        ]
    return write_bag(output_dir, msgs)
