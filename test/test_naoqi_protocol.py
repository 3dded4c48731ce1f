"""NAOqi DCM/ALMemory facts: device keys, the sample layout, setAlias argument builders."""
from __future__ import annotations

import numpy as np
import pytest

from nao_walk.description.robot_model import JOINT_NAMES
from nao_sim_bridge.dcm_engine import Channel, Mode
from nao_sim_bridge.naoqi import protocol as nq


def test_actuator_keys_round_trip_and_reject_unknown():
    key = nq.actuator_key('LKneePitch', Channel.STIFFNESS)
    assert key == 'Device/SubDeviceList/LKneePitch/Hardness/Actuator/Value'
    assert nq.parse_actuator_key(key) == ('LKneePitch', Channel.STIFFNESS)
    for bad in ('Device/SubDeviceList/RHipYawPitch/Position/Actuator/Value',   # no motor
                'Device/SubDeviceList/LKneePitch/Position/Sensor/Value', 42):
        with pytest.raises(ValueError, match='unknown actuator key'):
            nq.parse_actuator_key(bad)


def test_sample_layout_and_units():
    keys = nq.SENSOR_KEYS
    assert keys[0] == 'DCM/Time' and len(keys) == 1 + 3 * 25 + 8 + 8 + 2
    values = [123456.0] + list(np.arange(25.0)) + [1.0] * 25 + [40.0] * 25 \
        + [0.1, 0.2, 0.3, 0.0, 0.0, 9.81, 0.01, -0.02] + [1.0] * 8 + [0.9, -1.1]
    s = nq.decode_sample(values)
    assert s['time_s'] == pytest.approx(123.456)
    q = s['joint_position']
    assert q[JOINT_NAMES.index('RHipYawPitch')] == q[JOINT_NAMES.index('LHipYawPitch')]
    assert q[JOINT_NAMES.index('RHand')] == 24.0
    np.testing.assert_allclose(s['fsr'], nq.GRAVITY_M_S2)        # kg -> N
    np.testing.assert_allclose(s['angles'], [0.01, -0.02])
    with pytest.raises(nq.NaoqiProtocolError, match='values for'):
        nq.decode_sample(values[:-1])
    with pytest.raises(nq.NaoqiProtocolError, match='non-number'):
        nq.decode_sample(values[:-1] + ['x'])


def test_set_alias_layouts():
    sep = nq.time_separate('a', Mode.CLEAR_AFTER, [10, 20], [[0.1, 0.2], [0.3, 0.4]])
    assert sep == ['a', 'ClearAfter', 'time-separate', 0, [10, 20], [[0.1, 0.2], [0.3, 0.4]]]
    mixed = nq.time_mixed('a', Mode.MERGE, [[(0.5, 10)], [(0.6, 20)]])
    assert mixed == ['a', 'Merge', 'time-mixed', [[[0.5, 10]], [[0.6, 20]]]]
