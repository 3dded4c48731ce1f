"""Property-based fuzzing of the /walk/* record decoders (hypothesis): any sensor_msgs/JointState decodes into
a record with finite values and integral int fields, or raises RecordError; valid records round-trip."""
from __future__ import annotations

import math

from hypothesis import HealthCheck, given, settings, strategies as st
from sensor_msgs.msg import JointState

from nao_walk.interfaces.records import GaitCommandRecord, LipmRecord, RecordCodec, RecordError, TargetsRecord

RECORDS = [LipmRecord, GaitCommandRecord, TargetsRecord]
FUZZ = settings(max_examples=200, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
values = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.floats(-10.0, 10.0),
                   st.integers(-3, 3).map(float), st.just(1e300), st.just(-0.0))


@st.composite
def joint_states(draw):
    cls = draw(st.sampled_from(RECORDS))
    names = list(cls.names())
    pick = draw(st.sampled_from(['exact', 'shuffled', 'extra', 'missing', 'garbage']))
    if pick == 'shuffled':
        names = draw(st.permutations(names))
    elif pick == 'extra':
        names = names + draw(st.lists(st.text(min_size=1, max_size=6), max_size=4))
    elif pick == 'missing':
        names = draw(st.lists(st.sampled_from(names), max_size=len(names)))
    elif pick == 'garbage':
        names = draw(st.lists(st.text(max_size=6), max_size=8))
    n_values = len(names) + draw(st.sampled_from([0, 0, 0, -1, 1]))
    msg = JointState(name=names, position=draw(st.lists(values, min_size=max(0, n_values),
                                                        max_size=max(0, n_values))))
    msg.header.stamp.sec = draw(st.integers(-2**31, 2**31 - 1))
    msg.header.stamp.nanosec = draw(st.integers(0, 999_999_999))
    return cls, msg


@FUZZ
@given(case=joint_states())
def test_decoders_return_finite_records_or_record_error(case):
    cls, msg = case
    try:
        record, stamp_ns, frame = RecordCodec(cls).from_msg(msg)
    except RecordError:
        return
    assert isinstance(record, cls) and frame == msg.header.frame_id
    assert stamp_ns == msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
    assert all(math.isfinite(v) for v in record.values())
    for name, kind in zip(cls.names(), (type(getattr(record, n)) for n in cls.names())):
        assert kind in (float, int, bool), name


@FUZZ
@given(cls=st.sampled_from(RECORDS), data=st.data())
def test_valid_records_round_trip(cls, data):
    fields = {}
    for name in cls.names():
        kind = type(getattr(cls.from_values([0.0] * len(cls.names())), name))
        fields[name] = data.draw(st.booleans() if kind is bool else st.integers(-3, 3) if kind is int
                                 else st.floats(-1e6, 1e6))
    record = cls(**fields)
    codec = RecordCodec(cls)
    decoded, stamp_ns, frame = codec.from_msg(codec.to_msg(record, 1_234_567_890, 'odom'))
    assert decoded == record and stamp_ns == 1_234_567_890 and frame == 'odom'
