"""ROS message <-> core translation: stamps, modes, trajectories, pushes, sensor messages."""
import numpy as np
import pytest
from builtin_interfaces.msg import Time
from geometry_msgs.msg import WrenchStamped
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from nao_sim_bridge.dcm_engine import Mode
from nao_sim_bridge.ros_convert import (GroundTruthMessages, MessageError, SensorMessages,
                                        parse_mode, push_command, trajectory_command)
from nao_walk.interfaces.stamps import ns_to_stamp, stamp_to_ns
from nao_sim_bridge.sim_config import SimConfig
from nao_sim_bridge.sim_robot import SimRobot


def test_stamp_roundtrip_exact():
    for ns in (0, 10_000_000, 1_999_999_999, 123_456_789_000):
        assert stamp_to_ns(ns_to_stamp(ns)) == ns
    assert ns_to_stamp(2_010_000_000).sec == 2 and ns_to_stamp(2_010_000_000).nanosec == 10_000_000


@pytest.mark.parametrize('frame_id,mode', [('', Mode.CLEAR_AFTER), ('ClearAfter', Mode.CLEAR_AFTER),
                                           ('clear_all', Mode.CLEAR_ALL), ('MERGE', Mode.MERGE),
                                           ('ClearBefore', Mode.CLEAR_BEFORE)])
def test_modes(frame_id, mode):
    assert parse_mode(frame_id) is mode


def test_unknown_mode():
    with pytest.raises(MessageError):
        parse_mode('base_link')


def test_trajectory_command():
    msg = JointTrajectory()
    msg.header.stamp = Time(sec=1, nanosec=500_000_000)
    msg.header.frame_id = 'Merge'
    msg.joint_names = ['HeadYaw', 'HeadPitch']
    p1 = JointTrajectoryPoint(positions=[0.1, 0.2])
    p1.time_from_start.nanosec = 100_000_000
    p2 = JointTrajectoryPoint(positions=[0.3, float('nan')])
    p2.time_from_start.sec = 1
    msg.points = [p1, p2]
    cmd = trajectory_command(msg)
    assert cmd.names == ['HeadYaw', 'HeadPitch'] and cmd.mode is Mode.MERGE
    assert cmd.stamp_ns == 1_500_000_000
    assert cmd.times_from_start == pytest.approx([0.1, 1.0])
    assert cmd.values[0] == pytest.approx([0.1, 0.2]) and np.isnan(cmd.values[1][1])
    msg.points[1].positions = [0.3]
    with pytest.raises(MessageError):
        trajectory_command(msg)                                     # ragged


def test_push_command():
    w = WrenchStamped()
    w.header.frame_id = 'LThigh@0.25'
    w.wrench.force.y = 12.0
    p = push_command(w)
    assert p.body == 'LThigh' and p.duration_s == 0.25 and p.force == (0.0, 12.0, 0.0)
    assert not p.is_clear
    w.header.frame_id = ''
    w.wrench.force.y = 0.0
    p = push_command(w)
    assert p.body == 'base_link' and p.duration_s is None and p.is_clear
    for bad in ('base_link@x', 'base_link@-1'):
        w.header.frame_id = bad
        with pytest.raises(MessageError):
            push_command(w)
    w.header.frame_id = ''
    w.wrench.force.x = float('inf')
    with pytest.raises(MessageError):
        push_command(w)


def test_sensor_and_ground_truth_messages():
    robot = SimRobot(SimConfig.load(noise_enabled=False))
    frame = robot.step()
    msgs = SensorMessages(robot.joint_names, robot.fsr_names, 2, 1e-5, 4e-4)
    stamp = ns_to_stamp(robot.time_ns)
    msgs.fill(frame, stamp)
    assert list(msgs.joint_state.position) == pytest.approx(frame.joint_position.tolist())
    assert list(msgs.fsr.effort) == pytest.approx(frame.fsr.tolist())
    assert msgs.fsr.name[7] == 'RFsrRR' and len(msgs.joint_state.name) == 26
    assert msgs.imu.orientation_covariance[0] == -1.0
    assert msgs.imu.angular_velocity_covariance[8] == 1e6            # 2-axis: z unknown
    assert msgs.imu.linear_acceleration.z == pytest.approx(frame.accel[2])
    assert stamp_to_ns(msgs.imu.header.stamp) == 10_000_000
    gt = robot.ground_truth()
    g = GroundTruthMessages()
    g.fill(gt, stamp)
    assert g.torso.header.frame_id == 'world' and g.torso.child_frame_id == 'base_link'
    assert g.torso.pose.pose.position.z == pytest.approx(gt.torso_position[2])
    assert g.com.point.z == pytest.approx(gt.com[2])
    assert g.zmp.point.x == pytest.approx(gt.zmp[0])
    assert g.cop_left.point.y > 0 > g.cop_right.point.y
