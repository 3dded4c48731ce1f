"""Property-based fuzzing of the DCM command decoding (hypothesis): ALValue-style commands, JointTrajectory
commands and their serialized bytes never raise past the decoders, and the engine's targets stay finite and
within the joint limits / stiffness 0..1 whatever was sent."""
from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings, strategies as st
from rclpy.serialization import serialize_message
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from nao_sim_bridge.bridge_inputs import InputLimits, InputRejected, check_serialized_trajectory, trajectory_prefix
from nao_sim_bridge.dcm_commands import nao_aliases
from nao_sim_bridge.dcm_engine import CommandResult, DcmEngine
from nao_sim_bridge.ros_convert import MessageError, trajectory_command
from nao_walk.description.robot_model import JOINT_NAMES

NAMES = list(JOINT_NAMES)
LO, HI = np.full(26, -2.0), np.full(26, 2.0)
MODES = ['ClearAll', 'Merge', 'ClearAfter', 'ClearBefore', 'clearall', 'Bogus', '']
FUZZ = settings(max_examples=200, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**20, 10**20),
                    st.floats(-5.0, 5.0), st.just(1e300), st.just(-0.0))
atoms = st.one_of(numbers, st.none(), st.booleans(), st.text(max_size=4),
                  st.sampled_from(NAMES + list(nao_aliases(NAMES)) + MODES + ['time-separate', 'time-mixed']))
garbage = st.recursive(atoms, lambda inner: st.lists(inner, max_size=5), max_leaves=40)
point = st.lists(numbers, min_size=1, max_size=3)
shaped = st.one_of(
    st.tuples(st.sampled_from(NAMES + ['Nope', 3]), st.sampled_from(MODES), st.lists(point, max_size=6)),
    st.tuples(st.sampled_from(['Head', 'LLeg', 'Body', 'HeadYaw']), st.sampled_from(MODES),
              st.just('time-separate'), numbers, st.lists(numbers, max_size=4),
              st.lists(st.lists(numbers, max_size=4), max_size=26)),
    st.tuples(st.sampled_from(['Head', 'LArm']), st.sampled_from(MODES), st.just('time-mixed'),
              st.lists(st.lists(point, max_size=4), max_size=6)),
).map(list)


def _engine() -> DcmEngine:
    return DcmEngine(NAMES, LO, HI, aliases=nao_aliases(NAMES))


def _targets_are_sane(engine: DcmEngine) -> None:
    for t in (0.005, 0.5, 3.0, 1e6):
        q, k = engine.step(t)
        assert np.isfinite(q).all() and np.isfinite(k).all()
        assert (q >= LO).all() and (q <= HI).all() and (k >= 0.0).all() and (k <= 1.0).all()


@FUZZ
@given(cmd=st.one_of(garbage, shaped), stiffness=st.booleans())
def test_alvalue_commands_never_raise_and_targets_stay_in_limits(cmd, stiffness):
    engine = _engine()
    res = engine.apply_alvalue(cmd, channel='stiffness' if stiffness else 'position')
    assert isinstance(res, CommandResult) and (res.accepted or res.reason)
    _targets_are_sane(engine)


@FUZZ
@given(names=st.lists(st.sampled_from(NAMES + ['Nope']), max_size=5),
       tfs=st.lists(numbers, max_size=6), values=st.lists(st.lists(numbers, max_size=5), max_size=6),
       stamp=numbers, mode=st.sampled_from(MODES), stiffness=st.booleans())
def test_trajectory_commands_never_raise_and_targets_stay_in_limits(names, tfs, values, stamp, mode, stiffness):
    engine = _engine()
    res = engine.command_trajectory(names, tfs, values, stamp, mode, 'stiffness' if stiffness else 'position')
    assert isinstance(res, CommandResult)
    _targets_are_sane(engine)


durations = st.tuples(st.integers(-2**31, 2**31 - 1), st.integers(0, 2**32 - 1))


@FUZZ
@given(names=st.lists(st.text(max_size=12), max_size=6), frame=st.text(max_size=12),
       stamp=durations, points=st.lists(st.tuples(st.lists(numbers.filter(lambda v: isinstance(v, float)),
                                                           max_size=6), durations), max_size=8))
def test_joint_trajectory_messages_decode_or_reject(names, frame, stamp, points):
    msg = JointTrajectory()
    msg.joint_names, msg.header.frame_id = names, frame
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp[0], min(stamp[1], 999_999_999)
    for positions, (sec, nanosec) in points:
        p = JointTrajectoryPoint(positions=positions)
        p.time_from_start.sec, p.time_from_start.nanosec = sec, min(nanosec, 999_999_999)
        msg.points.append(p)
    data = serialize_message(msg)
    assert trajectory_prefix(data) == (msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec, len(points))
    try:
        check_serialized_trajectory(data, InputLimits(max_points=3))
    except InputRejected as exc:
        assert exc.kind == 'too_many_points' and len(points) > 3
    try:
        cmd = trajectory_command(msg)
    except MessageError as exc:
        assert exc.kind in ('malformed', 'negative_time_from_start', 'too_many_points')
        return
    assert len(cmd.values) == len(points) and all(t >= 0 and math.isfinite(t) for t in cmd.times_from_start)


@FUZZ
@given(data=st.binary(max_size=200))
def test_serialized_trajectory_reader_never_raises_other_errors(data):
    try:
        stamp_ns, n_points = trajectory_prefix(data)
    except InputRejected as exc:
        assert exc.kind == 'malformed'
        return
    assert isinstance(stamp_ns, int) and 0 <= n_points < 2**32
