"""/walk/targets codec round trip and rejection of malformed messages."""
import math

import numpy as np
import pytest
from builtin_interfaces.msg import Time

from nao_walk.description import transforms as tf
from nao_walk.nodes.targets_msg import NAMES, TargetsMessageError, decode, encode


def _msg():
    swing = tf.translation([0.05, -0.1, 0.02]) @ tf.rot_z(0.2)
    return encode(Time(sec=3, nanosec=10_000_000), 'left', (0.01, -0.04, 0.26), (0.2, -0.1),
                  swing, (0.05, 0.0, 0.1), 0.07, (0.1, -0.1), 0.9), swing


def test_round_trip():
    msg, swing = _msg()
    assert msg.header.frame_id == 'l_sole' and tuple(msg.joint_names) == NAMES
    d = decode(msg)
    assert d.support == 'left'
    assert d.com == pytest.approx((0.01, -0.04, 0.26))
    assert np.allclose(d.swing_sole, swing, atol=1e-12)
    assert d.torso_rpy == pytest.approx((0.05, 0.0, 0.1), abs=1e-12)
    assert d.hip_pitch_lean == pytest.approx(0.07, abs=1e-12)
    assert d.arm_swing == pytest.approx((0.1, -0.1))
    assert d.stiffness == pytest.approx(0.9)
    assert msg.points[0].velocities[0].linear.x == pytest.approx(0.2)


def test_rejects_wrong_frame_names_and_nan():
    msg, _ = _msg()
    msg.header.frame_id = 'base_link'
    with pytest.raises(TargetsMessageError):
        decode(msg)
    msg, _ = _msg()
    msg.joint_names = ['com']
    with pytest.raises(TargetsMessageError):
        decode(msg)
    msg, _ = _msg()
    msg.points[0].transforms[0].translation.x = math.nan
    with pytest.raises(TargetsMessageError):
        decode(msg)


def test_com_and_double_support_reads_only_those():
    from builtin_interfaces.msg import Time
    from nao_walk.nodes.targets_msg import TargetsMessageError, com_and_double_support, encode
    msg = encode(Time(sec=3), 'left', (0.01, -0.05, 0.26), (0.0, 0.0), np.eye(4), (0, 0, 0),
                 0.0, (0.0, 0.0), 1.0, double_support=True)
    assert com_and_double_support(msg) == ((0.01, -0.05), True)
    msg = encode(Time(sec=3), 'right', (0.02, 0.05, 0.26), (0.0, 0.0), np.eye(4), (0, 0, 0),
                 0.0, (0.0, 0.0), 1.0)
    assert com_and_double_support(msg) == ((0.02, 0.05), False)
    msg.points[0].transforms[0].translation.x = math.nan
    with pytest.raises(TargetsMessageError):
        com_and_double_support(msg)
    msg.header.frame_id = 'map'
    with pytest.raises(TargetsMessageError):
        com_and_double_support(msg)
