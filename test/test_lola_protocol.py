"""LoLA codec: sizes, key sets, array lengths, joint and FSR orders both ways, malformed packets."""
from __future__ import annotations

import msgpack
import numpy as np
import pytest

from nao_walk.description.robot_model import JOINT_NAMES
from nao_sim_bridge.lola import protocol as p


def _sensors(**over) -> p.LolaSensors:
    n = len(JOINT_NAMES)
    base = dict(joint_position=np.linspace(-1.0, 1.0, n), joint_stiffness=np.linspace(0, 1, n),
                joint_current=np.full(n, 0.25), joint_temperature=np.full(n, 41.0),
                joint_status=np.zeros(n), accel=np.array([0.1, -0.2, 9.81]),
                gyro=np.array([0.01, 0.02, -0.03]), angles=np.array([0.05, -0.04]),
                fsr=np.arange(1.0, 9.0), battery=np.array([0.9, 0x80, -1.5, 30.0]),
                sonar=np.array([0.5, 0.7]), touch=np.zeros(14), robot_config=p.ROBOT_CONFIG_FAKE)
    base.update(over)
    # RHipYawPitch is not on the wire: it comes back as LHipYawPitch
    q = base['joint_position'].copy()
    q[JOINT_NAMES.index('RHipYawPitch')] = q[JOINT_NAMES.index('LHipYawPitch')]
    base['joint_position'] = q
    return p.LolaSensors(**base)


def test_joint_order_has_25_joints_without_rhipyawpitch():
    assert len(p.LOLA_JOINTS) == 25 and 'RHipYawPitch' not in p.LOLA_JOINTS
    assert p.LOLA_JOINTS[7] == 'LHipYawPitch' and p.LOLA_JOINTS[13] == 'RHipRoll'
    assert p.LOLA_JOINTS[23:] == ('LHand', 'RHand')
    assert p.LOLA_FSR == ('LFsrFL', 'LFsrFR', 'LFsrRL', 'LFsrRR', 'RFsrFL', 'RFsrFR', 'RFsrRL',
                          'RFsrRR')


def test_joint_mapping_both_ways():
    ours = np.arange(26.0)
    lola = p.to_lola(ours)
    assert lola.shape == (25,)
    for i, name in enumerate(p.LOLA_JOINTS):
        assert lola[i] == JOINT_NAMES.index(name)
    back = p.from_lola(lola)
    r, l = JOINT_NAMES.index('RHipYawPitch'), JOINT_NAMES.index('LHipYawPitch')
    expected = ours.copy()
    expected[r] = ours[l]
    np.testing.assert_array_equal(back, expected)
    with pytest.raises(p.ProtocolError, match='expected 25'):
        p.from_lola(np.zeros(26))


def test_sensor_packet_is_896_bytes_and_round_trips():
    s = _sensors()
    packet = p.encode_sensors(s)
    assert len(packet) == p.SENSOR_PACKET_BYTES == 896
    raw = msgpack.unpackb(packet)
    assert set(raw) == set(p.SENSOR_LENGTHS)
    assert {k: len(v) for k, v in raw.items()} == p.SENSOR_LENGTHS
    # FSR goes over the wire in kg, in the LoLA cell order
    np.testing.assert_allclose(raw['FSR'], np.arange(1.0, 9.0) / p.GRAVITY_M_S2, rtol=1e-6)
    # joint 8 of the wire is LHipRoll
    assert raw['Position'][8] == pytest.approx(s.joint_position[JOINT_NAMES.index('LHipRoll')],
                                               abs=1e-6)
    d = p.decode_sensors(packet)
    np.testing.assert_allclose(d.joint_position, s.joint_position, atol=1e-6)
    np.testing.assert_allclose(d.fsr, s.fsr, rtol=1e-6)
    np.testing.assert_allclose(d.accel, s.accel, rtol=1e-6)
    np.testing.assert_allclose(d.angles, s.angles, rtol=1e-6)
    assert d.charging and d.robot_config == p.ROBOT_CONFIG_FAKE


def test_actuator_packet_is_786_bytes_and_round_trips():
    q = np.linspace(-0.5, 0.5, 26)
    k = np.full(26, 0.7)
    packet = p.encode_actuators(q, k)
    assert len(packet) == p.ACTUATOR_PACKET_BYTES == 786
    raw = msgpack.unpackb(packet)
    assert {k_: len(v) for k_, v in raw.items()} == p.ACTUATOR_LENGTHS
    a = p.decode_actuators(packet)
    expected = q.copy()
    expected[JOINT_NAMES.index('RHipYawPitch')] = q[JOINT_NAMES.index('LHipYawPitch')]
    np.testing.assert_allclose(a.position, expected, atol=1e-6)
    np.testing.assert_allclose(a.stiffness, 0.7, atol=1e-6)
    with pytest.raises(p.ProtocolError, match='finite'):
        p.encode_actuators(np.full(26, np.nan), k)


@pytest.mark.parametrize('mutate, message', [
    (lambda d: d.pop('Gyroscope'), r"missing \['Gyroscope'\]"),
    (lambda d: d.update(Sonaz=d.pop('Sonar')), r"missing \['Sonar'\], unknown \['Sonaz'\]"),
    (lambda d: d.update(Position=[0.0] * 24), "expected 25 values, got 24"),
    (lambda d: d.update(FSR='heavy'), "expected an array of 8"),
    (lambda d: d.update(Touch=['x'] * 14), "values must be numbers"),
])
def test_malformed_sensor_maps_are_rejected(mutate, message):
    raw = msgpack.unpackb(p.encode_sensors(_sensors()))
    mutate(raw)
    packet = msgpack.packb(raw, use_single_float=True, use_bin_type=False)
    packet = packet[:896].ljust(896, b'\xc0')      # keep the framing, test the content
    with pytest.raises(p.ProtocolError, match=message):
        p.decode_sensors(packet)


def test_garbage_and_wrong_size_sensor_packets_are_rejected():
    with pytest.raises(p.ProtocolError, match='not msgpack|msgpack map'):
        p.decode_sensors(b'\xc1' * 896)
    with pytest.raises(p.ProtocolError, match='has 100 bytes'):
        p.decode_sensors(b'\x00' * 100)


@pytest.mark.parametrize('data, message', [
    ({'Position': [0.0] * 24}, "expected 25 values, got 24"),
    ({'Postion': [0.0] * 25}, r"unknown keys \['Postion'\]"),
    ({'Stiffness': 'full'}, "expected an array"),
    ({'Stiffness': [2.0] * 25}, "within 0..1"),
    ({'Sonar': [1.0, 0.0]}, "booleans"),
    ({'Chest': [True, 0.0, 0.0]}, "numbers"),
])
def test_malformed_actuator_maps_are_rejected(data, message):
    with pytest.raises(p.ProtocolError, match=message):
        p.decode_actuators(msgpack.packb(data))


def test_partial_actuator_map_keeps_missing_keys():
    a = p.decode_actuators(msgpack.packb({'Stiffness': [0.5] * 25}))
    assert a.position is None and a.stiffness is not None and a.sonar is None
