"""/tf from our FK (nao_logger.robot_tf): chains compose to the FK, poses, quaternions, the bag messages."""
from __future__ import annotations

import math

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from nao_logger.robot_tf import (ROBOT_DESCRIPTION, TF, TF_STATIC, RobotRecorder, RobotTf, matrix_from_quat,
                                 quat_from_matrices)

TS = get_typestore(Stores.ROS2_JAZZY)


@pytest.fixture(scope='module')
def robot():
    return RobotTf(TS)


def _chain(transforms, child):
    """T_root_child by walking parent links of (parent, child, T) up to the root."""
    by_child = {c: (p, m) for p, c, m in transforms}
    t = np.eye(4)
    while child in by_child:
        parent, m = by_child[child]
        t = m @ t
        child = parent
    return child, t


def test_quaternion_round_trip():
    rng = np.random.default_rng(3)
    q = rng.normal(size=(20, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q[q[:, 0] < 0] *= -1
    back = quat_from_matrices(np.array([matrix_from_quat(x) for x in q]))
    back[back[:, 0] < 0] *= -1
    assert np.allclose(back, q, atol=1e-12)


def test_tree_composes_to_forward_kinematics_and_ground_truth(robot):
    robot.set_joint_positions(['LKneePitch', 'LHipPitch', 'HeadYaw', 'Nope'], [0.8, -0.4, 0.3, 9.0])
    yaw = 0.5
    robot.set_ground_truth((1.0, 2.0, 0.31), (math.cos(yaw / 2), 0.0, 0.05, math.sin(yaw / 2)))
    robot.set_odom(0.9, 2.1, math.cos(0.45 / 2), 0.0, 0.0, math.sin(0.45 / 2))
    tf = robot.base_transforms() + robot.joint_transforms() + robot.static_transforms()
    fk = robot.kin.forward_array(robot.q)
    gt = np.eye(4)
    gt[:3, :3] = matrix_from_quat(robot.ground_truth[1])
    gt[:3, 3] = (1.0, 2.0, 0.31)
    for link in ('l_sole', 'LTibia', 'Head', 'r_gripper'):
        root, t = _chain(tf, link)
        assert root == 'world'
        assert np.allclose(t, gt @ fk[robot.kin.index[link]], atol=1e-9), link   # world->odom->...->link
    root, t_ob = _chain([x for x in tf if x[0] != 'world'], 'base_link')
    assert root == 'odom' and t_ob[:2, 3] == pytest.approx((0.9, 2.1))             # odometry pose kept
    z = t_ob[2, 3]
    soles = [(t_ob[:3, :3] @ fk[robot.kin.index[s], :3, 3])[2] for s in ('l_sole', 'r_sole')]
    assert min(soles) + z == pytest.approx(0.0, abs=1e-12)                          # lower sole on the ground


def test_recorder_glue_writes_static_once_and_tf_at_the_period():
    class Rec:
        typestore = TS

        def __init__(self):
            self.names, self.pushed = [], []

        def add_topic(self, name, msgtype, qos):
            self.names.append((name, msgtype, qos[0].durability.name))
            return len(self.names) - 1

        def push(self, tid, t, data):
            self.pushed.append((self.names[tid][0], t, data))
    rec = Rec()
    rr = RobotRecorder(rec, period_s=0.02)
    assert rec.names == [(TF, 'tf2_msgs/msg/TFMessage', 'VOLATILE'), (TF_STATIC, 'tf2_msgs/msg/TFMessage',
                         'TRANSIENT_LOCAL'), (ROBOT_DESCRIPTION, 'std_msgs/msg/String', 'TRANSIENT_LOCAL')]
    feed = rr.feeder('/joint_states')
    assert rr.feeder('/imu') is None
    JS = TS.types['sensor_msgs/msg/JointState']
    for k in range(5):                                       # 100 Hz
        t = 10**9 + k * 10**7
        msg = JS(header=TS.types['std_msgs/msg/Header'](stamp=TS.types['builtin_interfaces/msg/Time'](
            sec=t // 10**9, nanosec=t % 10**9), frame_id=''), name=['LKneePitch'], position=np.array([0.1 * k]),
            velocity=np.zeros(1), effort=np.zeros(1))
        feed(t, bytes(TS.serialize_cdr(msg, 'sensor_msgs/msg/JointState')))
    feed(0, b'\x00\x01broken')                               # a malformed message is counted, not raised
    assert rr.errors == 1
    assert [(n, t) for n, t, _d in rec.pushed] == [(TF_STATIC, 10**9), (ROBOT_DESCRIPTION, 10**9), (TF, 10**9),
                                                   (TF, 1_020_000_000), (TF, 1_040_000_000)]
    last = TS.deserialize_cdr(rec.pushed[-1][2], 'tf2_msgs/msg/TFMessage')
    knee = next(t for t in last.transforms if t.child_frame_id == 'LTibia')
    assert knee.header.frame_id == 'LThigh' and knee.header.stamp.nanosec == 40_000_000
    urdf = TS.deserialize_cdr(rec.pushed[1][2], 'std_msgs/msg/String').data
    assert urdf.startswith('<') and 'NaoH25V33' in urdf
