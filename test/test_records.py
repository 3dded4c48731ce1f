"""Interface records: field names are the layout, units per field, exact float64 round trips
through sensor_msgs/JointState, lookup by name (extra fields, other order), rejection of
malformed messages."""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState

from nao_walk.interfaces import topics
from nao_walk.interfaces.records import (GAIT_STATES, RECORD_TOPICS, GaitCommandRecord,
                                         LipmRecord, Record, RecordCodec, RecordError,
                                         TargetsRecord, channel)


def _filled(cls, start=0.1):
    """A record with a distinct, non-round value in every field (ints and bools valid)."""
    vals = []
    for i, f in enumerate(fields(cls)):
        vals.append({'int': -1 if i % 2 else 1, 'bool': i % 2 == 0}.get(f.type, start + i / 7.0))
    return cls(*vals)


@pytest.mark.parametrize('cls', [LipmRecord, GaitCommandRecord, TargetsRecord])
def test_names_units_and_docs_come_from_the_fields(cls):
    names = cls.names()
    assert names == tuple(f.name for f in fields(cls)) and len(set(names)) == len(names)
    assert set(cls.units()) == set(names) and all(cls.units().values())
    assert all(cls.docs()[n] for n in names)
    assert RECORD_TOPICS[{LipmRecord: topics.LIPM, GaitCommandRecord: topics.GAIT_COMMAND,
                          TargetsRecord: topics.TARGETS}[cls]] is cls


def test_lipm_layout_names_the_fields_the_analyses_read():
    assert {'support', 'origin_y', 's_x', 'predicted_vx', 'com_target_x', 't_e'} <= set(
        LipmRecord.names())
    assert LipmRecord.units()['origin_y'] == 'm' and LipmRecord.units()['t_e'] == 's'
    assert TargetsRecord.units()['com_vx'] == 'm/s'
    assert GAIT_STATES == ('stand', 'starting', 'walking', 'stopping', 'fallen')


@pytest.mark.parametrize('cls', [LipmRecord, GaitCommandRecord, TargetsRecord])
def test_round_trip_through_serialised_joint_state_is_exact(cls):
    rec = _filled(cls)
    codec = RecordCodec(cls)
    stamp = 1_797_000_123_456_789_012
    wire = serialize_message(codec.to_msg(rec, stamp, 'r_sole'))
    msg = deserialize_message(wire, JointState)
    assert list(msg.name) == list(cls.names()) and not msg.velocity and not msg.effort
    back, ns, frame = codec.from_msg(msg)
    assert back == rec and ns == stamp and frame == 'r_sole'
    assert dict(zip(msg.name, msg.position))['%s' % cls.names()[2]] == rec.values()[2]


def test_fields_are_found_by_name_in_any_order_and_extra_fields_are_ignored():
    rec = _filled(LipmRecord)
    msg = RecordCodec(LipmRecord).to_msg(rec, 5, 'l_sole')
    pairs = list(zip(msg.name, msg.position))[::-1] + [('fsr_switch', 1.0)]
    other = JointState(header=msg.header, name=[n for n, _ in pairs],
                       position=[v for _, v in pairs])
    assert RecordCodec(LipmRecord).from_msg(other)[0] == rec


def test_rejects_missing_fields_nan_non_integral_codes_and_ragged_arrays():
    codec = RecordCodec(GaitCommandRecord)
    good = codec.to_msg(_filled(GaitCommandRecord), 0, 'l_sole')
    names, values = list(good.name), list(good.position)
    i_mode, i_vx = names.index('mode'), names.index('vx')
    cases = {
        'missing fields': JointState(name=names[1:], position=values[1:]),
        'not finite': JointState(name=names, position=values[:i_vx] + [math.nan] + values[i_vx + 1:]),
        'not an integer': JointState(name=names,
                                     position=values[:i_mode] + [1.5] + values[i_mode + 1:]),
        'names but': JointState(name=names, position=values[:-1]),
    }
    for why, msg in cases.items():
        with pytest.raises(RecordError, match=why):
            codec.from_msg(msg)
    with pytest.raises(RecordError, match='values'):
        GaitCommandRecord.from_values([0.0] * 3)


def test_adding_a_field_is_one_line_and_old_readers_still_decode():
    @dataclass(frozen=True)
    class LipmRecordWithFsr(LipmRecord):
        fsr_support: int = channel('1', 'support side from the FSRs')

    assert LipmRecordWithFsr.names() == LipmRecord.names() + ('fsr_support',)
    rec = replace(_filled(LipmRecordWithFsr), fsr_support=-1)
    msg = RecordCodec(LipmRecordWithFsr).to_msg(rec, 7, 'l_sole')
    old = RecordCodec(LipmRecord).from_msg(msg)[0]
    assert old.values() == rec.values()[:-1]


def test_record_fields_must_be_typed_channels_without_defaults():
    @dataclass(frozen=True)
    class Bad(Record):
        x: float = 0.0

    with pytest.raises(TypeError, match='channels'):
        Bad.names()
