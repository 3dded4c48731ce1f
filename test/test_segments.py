"""Motion primitives of nao_walk.planning.segments: end poses and durations."""
import math

import pytest

from nao_walk.planning.pose2d import Pose2D
from nao_walk.planning.segments import (SegmentError, SpeedLimits, arc, shift, straight,
                                        turn_in_place)

LIM = SpeedLimits(forward_mps=0.15, backward_mps=0.04, side_mps=0.06, yaw_rate_radps=0.4)


def test_quarter_arc_left_and_right():
    left = arc(Pose2D(), 'L', 0.5, math.pi / 2)
    assert (left.end.x, left.end.y, left.end.yaw) == pytest.approx((0.5, 0.5, math.pi / 2))
    right = arc(Pose2D(), 'R', 0.5, math.pi / 2)
    assert (right.end.x, right.end.y, right.end.yaw) == pytest.approx((0.5, -0.5, -math.pi / 2))
    assert left.length_m == pytest.approx(0.25 * math.pi)
    mid = left.pose_at(0.5)
    assert math.hypot(mid.x, mid.y - 0.5) == pytest.approx(0.5)   # on the circle


def test_durations():
    assert straight(Pose2D(), 1.5).duration_s(LIM) == pytest.approx(10.0)
    assert turn_in_place(Pose2D(), -2.0).duration_s(LIM) == pytest.approx(5.0)
    # r w = 0.12 < v_f: the arc is walked at 0.12 m/s
    assert arc(Pose2D(), 'L', 0.3, 1.0).duration_s(LIM) == pytest.approx(0.3 / 0.12)
    # pure side step 0.3 m left: 5 s at 0.06 m/s; backwards 0.2 m: 5 s at 0.04 m/s
    assert shift(Pose2D(), Pose2D(0.0, 0.3, 0.0)).duration_s(LIM) == pytest.approx(5.0)
    assert shift(Pose2D(), Pose2D(-0.2, 0.0, 0.0)).duration_s(LIM) == pytest.approx(5.0)
    # turning 180 deg on the spot through a shift of zero length
    assert shift(Pose2D(), Pose2D(0.0, 0.0, math.pi)).duration_s(LIM) == pytest.approx(math.pi / 0.4)


def test_shift_turning_on_the_way_takes_the_side_limit():
    # 0.6 m ahead while turning 90 deg left: at the end the motion is to the body's right
    seg = shift(Pose2D(), Pose2D(0.6, 0.0, math.pi / 2))
    assert seg.duration_s(LIM) == pytest.approx(0.6 / 0.06, rel=1e-3)
    assert seg.pose_at(0.5).yaw == pytest.approx(math.pi / 4)


def test_bad_parameters_raise():
    with pytest.raises(SegmentError):
        SpeedLimits(forward_mps=0.0)
    with pytest.raises(SegmentError):
        arc(Pose2D(), 'S', 0.5, 1.0)
    with pytest.raises(SegmentError):
        straight(Pose2D(), -1.0)
