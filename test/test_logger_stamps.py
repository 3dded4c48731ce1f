"""Bag time from the CDR header stamp (nao_logger.stamps)."""
from __future__ import annotations

from nao_logger.stamps import has_leading_stamp, make_stamper, stamp_ns
from nao_logger.synthetic import TS, sample_messages, serialize


def test_stamp_read_from_cdr_for_every_stamped_type():
    stamped = []
    for topic, (msgtype, msg) in sample_messages(1.25).items():
        data = serialize(msg, msgtype)
        if has_leading_stamp(TS, msgtype):
            stamped.append(msgtype)
            assert stamp_ns(data) == 1_250_000_000, msgtype
    assert set(stamped) == {'rosgraph_msgs/msg/Clock', 'sensor_msgs/msg/JointState', 'sensor_msgs/msg/Imu',
                            'trajectory_msgs/msg/JointTrajectory', 'nav_msgs/msg/Odometry',
                            'geometry_msgs/msg/PointStamped', 'geometry_msgs/msg/Vector3Stamped',
                            'geometry_msgs/msg/WrenchStamped', 'geometry_msgs/msg/PoseStamped'}
    assert not has_leading_stamp(TS, 'std_msgs/msg/Float64') and not has_leading_stamp(TS, 'nope/msg/X')


def test_big_endian_zero_and_short_fall_back():
    assert stamp_ns(b'\x00\x00\x00\x00' + (7).to_bytes(4, 'big') + (5).to_bytes(4, 'big')) == 7_000_000_005
    receive = make_stamper(True, lambda: 42)
    zero = serialize(TS.types['rosgraph_msgs/msg/Clock'](clock=TS.types['builtin_interfaces/msg/Time'](
        sec=0, nanosec=0)), 'rosgraph_msgs/msg/Clock')
    assert receive(zero) == 42 and receive(b'\x00\x01') == 42
    five_s = b'\x00\x01\x00\x00\x05\x00\x00\x00\x00\x00\x00\x00'
    assert make_stamper(False, lambda: 7)(five_s) == 7
    assert make_stamper(True, lambda: 4_000_000_000)(five_s) == 5_000_000_000
    # another time base (wall-stamped /rosout in a sim-time bag): receive time instead
    assert make_stamper(True, lambda: 20_000_000_000, max_offset_ns=10**10)(five_s) == 20_000_000_000


def test_no_clock_yet_means_hold_not_zero():
    """Before the first /clock the node clock reads 0: the stamper says 'hold' (None) instead of stamping 0."""
    five_s = b'\x00\x01\x00\x00\x05\x00\x00\x00\x00\x00\x00\x00'
    clock = [0]
    header = make_stamper(True, lambda: clock[0])
    receive = make_stamper(False, lambda: clock[0])
    assert header(five_s) is None and receive(b'\x00\x01\x00\x00') is None
    clock[0] = 4_900_000_000
    assert header(five_s) == 5_000_000_000 and receive(b'\x00\x01\x00\x00') == 4_900_000_000


def test_scheduled_stamp_kept_other_time_base_not():
    """A push stamped 12 s ahead (scheduled) keeps its stamp; a wall-clock stamp in a sim-time bag does not."""
    twelve = b'\x00\x01\x00\x00\x0c\x00\x00\x00\x00\x00\x00\x00'
    wall = b'\x00\x01\x00\x00' + (1_797_000_000).to_bytes(4, 'little') + bytes(4)
    stamp = make_stamper(True, lambda: 500_000_000, max_offset_ns=3600 * 10**9)
    assert stamp(twelve) == 12_000_000_000 and stamp(wall) == 500_000_000
    in_wall_bag = make_stamper(True, lambda: 1_797_000_001_000_000_000, max_offset_ns=3600 * 10**9)
    assert in_wall_bag(twelve) == 1_797_000_001_000_000_000
