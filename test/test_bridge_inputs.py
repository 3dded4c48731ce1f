"""Input contracts of sim_bridge: the checks (no ROS), MuJoCo instability counting, and the bridge process
fed stiffness -5, negative stamps and times, 5000 points, a 1e9 N push and 2000 bad messages in a burst."""
from __future__ import annotations

import math
import re
import time

import pytest
from builtin_interfaces.msg import Duration
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, WrenchStamped
from std_msgs.msg import Bool
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from nao_sim_bridge import bridge_inputs as B
from nao_sim_bridge.ros_convert import MessageError, trajectory_command
from nao_walk.description.robot_model import JOINT_NAMES

LIMITS = B.InputLimits()


def _traj(names, rows, tfs_s=0.0, stamp_sec=0) -> JointTrajectory:
    msg = JointTrajectory()
    msg.joint_names = list(names)
    msg.header.stamp.sec = stamp_sec
    for row in rows:
        point = JointTrajectoryPoint(positions=list(row))
        point.time_from_start = Duration(sec=math.floor(tfs_s), nanosec=int((tfs_s % 1) * 1e9))
        msg.points.append(point)
    return msg


def _kind(fn, *args) -> str:
    with pytest.raises(B.InputRejected) as info:
        fn(*args)
    return info.value.kind


def test_point_limit_is_checked_before_any_point_is_converted():
    # ragged points: converting even one of them would raise 'point 0 has 2 positions'
    msg = _traj(['HeadYaw'], [[0.0, 1.0]] * 20_000)
    with pytest.raises(MessageError, match='20000 points exceed the DCM buffer limit 512') as info:
        trajectory_command(msg)
    assert info.value.kind == 'too_many_points'
    assert len(trajectory_command(_traj(['HeadYaw'], [[0.1]] * 512)).values) == 512


def test_point_limit_on_the_serialized_bytes_before_rclpy_deserializes():
    from rclpy.serialization import serialize_message
    msg = _traj(['HeadYaw', 'HeadPitch'], [[0.1, 0.2]] * 20_000, stamp_sec=-100)
    msg.header.stamp.nanosec = 5
    msg.header.frame_id = 'ClearAll'
    data = serialize_message(msg)
    assert B.trajectory_prefix(data) == (-100 * 10**9 + 5, 20_000)
    with pytest.raises(B.InputRejected, match='20000 points exceed') as info:
        B.check_serialized_trajectory(data, LIMITS)
    assert info.value.kind == 'too_many_points' and info.value.stamp_ns == -100 * 10**9 + 5
    small = serialize_message(_traj(JOINT_NAMES, [[0.1] * 26] * 3))
    assert B.trajectory_prefix(small)[1] == 3
    B.check_serialized_trajectory(small, LIMITS)                # short messages are not even read
    B.check_serialized_trajectory(serialize_message(_traj(['HeadYaw'], [[0.1]] * 512)), LIMITS)
    with pytest.raises(B.InputRejected, match='ends'):
        B.trajectory_prefix(data[:30])


def test_negative_time_from_start_and_stamps_before_the_sim_time():
    with pytest.raises(MessageError) as info:
        trajectory_command(_traj(['HeadYaw'], [[0.1]], tfs_s=-1000.0))
    assert info.value.kind == 'negative_time_from_start'
    now = 5_000_000_000                                         # sim time 5 s
    assert _kind(B.check_stamp, 1_000_000_000, now, LIMITS) == 'stale_stamp'
    assert _kind(B.check_stamp, -100_000_000_000, now, LIMITS) == 'negative_stamp'
    B.check_stamp(0, now, LIMITS)                               # 0 = now
    B.check_stamp(now - 400_000_000, now, LIMITS)               # 0.4 s latency: accepted
    B.check_stamp(now + 10_000_000_000, now, LIMITS)            # scheduled ahead: accepted


def test_stiffness_outside_0_1_is_rejected_not_clamped_and_nan_keeps():
    names = ['HeadYaw', 'HeadPitch']
    for bad in (-5.0, 7.0, -1e-6, 1.000001, math.inf):
        assert _kind(B.check_stiffness, names, [[0.5, bad]]) == 'stiffness_range'
    B.check_stiffness(names, [[0.0, 1.0], [math.nan, 0.3]])


def test_push_limits():
    assert _kind(B.check_push, (1e9, 1e9, 0.0), (0.0, 0.0, 0.0), LIMITS) == 'push_force'
    assert _kind(B.check_push, (0.0, 0.0, 0.0), (0.0, 0.0, 500.0), LIMITS) == 'push_torque'
    B.check_push((120.0, 0.0, 0.0), (0.0, 0.0, 0.0), LIMITS)    # the graph tests' hard push
    B.check_push((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), LIMITS)      # a clear


def test_instability_watch_counts_mujoco_warnings_of_an_absurd_push():
    from nao_sim_bridge.sim_config import SimConfig
    from nao_sim_bridge.sim_robot import SimRobot
    robot = SimRobot(SimConfig.load(noise_enabled=False))
    watch = B.InstabilityWatch()
    robot.step()
    assert watch.check(robot.data) == 0
    robot.push((1e9, 1e9, 1e9), 'base_link', 0.1)
    new = sum(watch.check(robot.data) for _ in range(5) if robot.step() is not None)
    assert new >= 1 and watch.count == new


@pytest.fixture
def graph(tmp_path, monkeypatch):
    from test_bridge_node import Graph
    g = Graph(tmp_path, monkeypatch)
    yield g
    g.close()


def test_bridge_rejects_bad_inputs_counts_them_and_keeps_standing(graph):
    from test_bridge_node import QOS, _ns
    node = graph.node
    fallen, com, diag = [], [], []
    node.create_subscription(Bool, '/sim/ground_truth/fallen', lambda m: fallen.append(m.data), QOS)
    node.create_subscription(PointStamped, '/sim/ground_truth/com', com.append, QOS)
    node.create_subscription(DiagnosticArray, '/diagnostics',
                             lambda m: diag.extend(s for s in m.status if s.name == 'sim_bridge'), QOS)
    stiffness = node.create_publisher(JointTrajectory, '/joint_stiffness', QOS)
    push = node.create_publisher(WrenchStamped, '/sim/push', QOS)
    proc = graph.start_bridge('noise_enabled:=false')
    assert graph.spin_until(lambda: len(com) > 0 and _ns(com[-1].header.stamp) >= 1_000_000_000, 60.0)
    assert graph.spin_until(lambda: stiffness.get_subscription_count() > 0
                            and push.get_subscription_count() > 0, 10.0)
    stiffness.publish(_traj(JOINT_NAMES, [[-5.0] * len(JOINT_NAMES)]))      # the typo of the issue
    stiffness.publish(_traj(JOINT_NAMES, [[0.0] * len(JOINT_NAMES)], stamp_sec=0, tfs_s=-1000.0))
    stiffness.publish(_traj(JOINT_NAMES, [[0.0] * len(JOINT_NAMES)], stamp_sec=-100))
    stiffness.publish(_traj(['HeadYaw'], [[1.0]] * 5_000))
    wrench = WrenchStamped()
    wrench.wrench.force.x = wrench.wrench.force.y = 1e9
    push.publish(wrench)

    def counters() -> dict[str, str]:
        return {kv.key: kv.value for kv in diag[-1].values} if diag else {}
    kinds = ('stiffness_range', 'negative_time_from_start', 'negative_stamp', 'too_many_points', 'push_force')
    assert graph.spin_until(lambda: all(f'rejected_{k}' in counters() for k in kinds), 30.0), counters()
    t_burst = time.monotonic()
    limp = _traj(['LKneePitch'], [[-5.0]])
    for _ in range(2000):                                                     # as fast as possible
        stiffness.publish(limp)
    burst_s = time.monotonic() - t_burst
    t_end = _ns(com[-1].header.stamp) + 3_000_000_000
    assert graph.spin_until(lambda: _ns(com[-1].header.stamp) >= t_end, 60.0)   # 3 s of sim time
    assert not any(fallen[-300:]) and com[-1].point.z == pytest.approx(0.26, abs=0.01)   # still standing
    assert graph.spin_until(lambda: int(counters()['rejected_stiffness_range']) >= 2, 20.0)
    values = counters()
    assert values['rejected_negative_time_from_start'] == '1' and values['rejected_negative_stamp'] == '1'
    assert values['rejected_too_many_points'] == '1' and values['rejected_push_force'] == '1'
    assert values['mujoco_instabilities'] == '0'
    wall_s = time.monotonic() - t_burst
    assert graph.stop(proc) == 0
    log = (graph.tmp / 'bridge0.log').read_text()
    lines = [ln for ln in log.splitlines() if 'rejected' in ln and ln.startswith('[ERROR]')]
    print(f'burst of 2000 published in {burst_s:.2f} s; {values["rejected"]} rejections counted, '
          f'{len(lines)} log lines in {wall_s:.1f} s')
    assert len(lines) <= wall_s + 3, lines                                    # <= 1 line per second
    assert re.search(r'stiffness -5 for HeadYaw .* outside \[0, 1\]', log)
