"""/walk/lipm and /walk/gait_command codecs: round trips of real model outputs, the layout,
exact stamps, rejection of malformed arrays."""
from __future__ import annotations

import math

import pytest

from nao_walk.interfaces import topics as wt
from nao_walk.lipm import phase as lipm
from nao_walk.lipm.phase import ComState, Side, Status, Step, StepCommand
from nao_walk.nodes.lipm_msg import (FLAG_BITS, LipmMessageError, pack, pack_command, unpack,
                               unpack_command)
from nao_walk.lipm.pendulum_model import (GaitCommand, GaitMode, PendulumModel, PendulumOutput,
                                     inverse_step)

DT = 0.01
K = lipm.LipmParams().k
FIRST_13 = ('t', 't_b', 't_e', 'origin_x', 'origin_y', 's_x', 's_y', 's_theta',
            'predicted_vx', 'predicted_vy', 'com_target_x', 'com_target_y', 'support')


def _walk_outputs(n_cycles=120, vx=0.1) -> list[PendulumOutput]:
    """Outputs of a model walking on an ideal LIPM plant (includes support switches)."""
    m = PendulumModel()
    com = ComState(0.0, -0.05, vx, 0.1)
    other = Step(0.0, -0.1, 0.0)
    outs = []
    for n in range(n_cycles):
        out = m.update(1.0 + n * DT, com, None,
                       GaitCommand(GaitMode.WALK, StepCommand(vx), Side.LEFT, other))
        outs.append(out)
        if out.switched:
            com = lipm.to_next_frame(out.last_step, com)
            other = inverse_step(out.last_step)
        ox, oy = out.origin
        x, vx_ = lipm.flow(com.x - ox, com.vx, K, DT)
        y, vy = lipm.flow(com.y - oy, com.vy, K, DT)
        com = ComState(ox + x, oy + y, vx_, vy)
    return outs


def _assert_same(a: PendulumOutput, b: PendulumOutput, tol=1e-12):
    for name in ('phase_time', 't_b', 't_e', 'elapsed_s'):
        assert getattr(b, name) == pytest.approx(getattr(a, name), abs=tol), name
    for name in ('side', 'active', 'closed_loop', 'switched', 'final_phase', 'stood', 'status'):
        assert getattr(b, name) == getattr(a, name), name
    for name in ('prediction', 'model_now', 'measured'):
        sa, sb = getattr(a, name), getattr(b, name)
        assert (sb.x, sb.y, sb.vx, sb.vy) == pytest.approx((sa.x, sa.y, sa.vx, sa.vy),
                                                           abs=tol), name
    assert (b.step.x, b.step.y, b.step.theta) == pytest.approx(
        (a.step.x, a.step.y, a.step.theta), abs=tol)
    assert b.origin == pytest.approx(a.origin, abs=tol)
    if a.last_step is None:
        assert b.last_step is None
    else:
        assert (b.last_step.x, b.last_step.y, b.last_step.theta) == pytest.approx(
            (a.last_step.x, a.last_step.y, a.last_step.theta), abs=tol)
    assert b.phase is None


def test_layout_size_and_stable_first_indices():
    assert wt.LIPM_SIZE == len(wt.LIPM_FIELDS) == 29
    assert wt.LIPM_FIELDS[:13] == FIRST_13
    assert all(wt.LIPM_INDEX[name] == i for i, name in enumerate(FIRST_13))
    assert len(set(wt.LIPM_FIELDS)) == wt.LIPM_SIZE
    assert set(wt.LIPM_UNITS) == set(wt.LIPM_FIELDS)
    assert wt.GAIT_COMMAND_SIZE == len(wt.GAIT_COMMAND_FIELDS) == 11
    assert FLAG_BITS == {'active': 1, 'switched': 2, 'final_phase': 4, 'stood': 8,
                         'closed_loop': 16}


def test_pack_places_values_at_their_indices():
    outs = _walk_outputs()
    out = next(o for o in outs if o.switched)
    data = pack(out, 1_234_567_890_123)
    assert len(data) == wt.LIPM_SIZE and all(isinstance(v, float) for v in data)
    i = wt.LIPM_INDEX
    assert data[i['t']] == out.phase_time and data[i['t_b']] == out.t_b
    assert data[i['t_e']] == out.t_e
    assert (data[i['origin_x']], data[i['origin_y']]) == out.origin
    assert (data[i['s_x']], data[i['s_y']], data[i['s_theta']]) == (
        out.step.x, out.step.y, out.step.theta)
    assert (data[i['predicted_vx']], data[i['predicted_vy']]) == (out.model_now.vx,
                                                                   out.model_now.vy)
    assert (data[i['com_target_x']], data[i['com_target_y']]) == (out.prediction.x,
                                                                   out.prediction.y)
    assert data[i['support']] == float(int(out.side))
    assert (data[i['target_vx']], data[i['target_vy']]) == (out.prediction.vx, out.prediction.vy)
    assert (data[i['measured_x']], data[i['measured_y']], data[i['measured_vx']],
            data[i['measured_vy']]) == (out.measured.x, out.measured.y, out.measured.vx,
                                        out.measured.vy)
    assert data[i['elapsed']] == out.elapsed_s
    assert data[i['flags']] == 1 + 2 + 16                      # active, switched, closed loop
    assert (data[i['last_s_x']], data[i['last_s_y']], data[i['last_s_theta']]) == (
        out.last_step.x, out.last_step.y, out.last_step.theta)
    assert data[i['status']] == float(int(out.status))
    assert (data[i['model_x']], data[i['model_y']]) == (out.model_now.x, out.model_now.y)
    assert (data[i['stamp_sec']], data[i['stamp_nanosec']]) == (1234.0, 567_890_123.0)


@pytest.mark.parametrize('stamp', [1_234_567_890_123, 1_765_000_000_123_456_789, 0,
                                   999_999_999, 1_000_000_000])
def test_round_trip_of_running_model_outputs(stamp):
    outs = _walk_outputs()
    assert any(o.switched for o in outs) and any(not o.switched for o in outs)
    for out in outs[::7] + [o for o in outs if o.switched]:
        back, ns = unpack(pack(out, stamp))
        assert ns == stamp and isinstance(ns, int)
        assert back.t == pytest.approx(stamp * 1e-9, rel=1e-15)
        _assert_same(out, back)


def test_round_trip_flags_of_idle_open_loop_final_and_stood():
    m = PendulumModel()
    idle = m.update(0.0, None, None, GaitCommand(GaitMode.IDLE, support=Side.RIGHT))
    back, _ = unpack(pack(idle, 5))
    assert not back.active and not back.closed_loop and back.side == Side.RIGHT
    assert int(pack(idle, 5)[wt.LIPM_INDEX['flags']]) == 0
    # a final phase / stood output with a non-trivial status
    out = PendulumOutput(
        t=3.0, side=Side.LEFT, active=False, phase_time=0.004, t_b=-0.09, t_e=0.04,
        step=Step(0.001, -0.1032, -0.02), origin=(0.012, 0.003),
        status=Status.STEP_WIDENED | Status.ORIGIN_FROZEN,
        prediction=ComState(0.001, -0.05, 0.0, -0.002), model_now=ComState(0.001, -0.05, 0.0, 0.0),
        measured=ComState(0.0011, -0.0502, 0.001, 0.003), elapsed_s=0.1, closed_loop=False,
        switched=False, last_step=None, final_phase=True, stood=True)
    data = pack(out, 1_765_000_000_123_456_789)
    assert int(data[wt.LIPM_INDEX['flags']]) == 4 + 8
    back, ns = unpack(data)
    assert ns == 1_765_000_000_123_456_789
    _assert_same(out, back)
    assert back.status == Status.STEP_WIDENED | Status.ORIGIN_FROZEN


def test_unpack_rejects_malformed_arrays():
    data = pack(_walk_outputs(5)[-1], 1_000_000_000)
    for bad in (data[:-1], data + [0.0], [], data[:13]):
        with pytest.raises(LipmMessageError):
            unpack(bad)
    for name in ('t', 's_y', 'com_target_x', 'stamp_sec', 'flags'):
        for value in (math.nan, math.inf, -math.inf):
            broken = list(data)
            broken[wt.LIPM_INDEX[name]] = value
            with pytest.raises(LipmMessageError):
                unpack(broken)
    for support in (0.0, 2.0, -2.0, 0.5):
        broken = list(data)
        broken[wt.LIPM_INDEX['support']] = support
        with pytest.raises(LipmMessageError):
            unpack(broken)
    assert issubclass(LipmMessageError, ValueError)
    unpack(tuple(data))        # any sequence of the right length is fine


@pytest.mark.parametrize('cmd', [
    GaitCommand(),
    GaitCommand(GaitMode.WALK, StepCommand(0.2, -0.05, 0.3), Side.RIGHT, Step(0.03, 0.1, -0.1)),
    GaitCommand(GaitMode.STOP, StepCommand(0.0, 0.0, 0.0), Side.LEFT, Step(-0.02, -0.11, 0.2),
                final_allowed=True, stamp_ns=1_765_000_000_123_456_789),
])
def test_command_round_trip(cmd):
    data = pack_command(cmd)
    assert len(data) == wt.GAIT_COMMAND_SIZE and all(isinstance(v, float) for v in data)
    assert data[wt.GAIT_COMMAND_FIELDS.index('mode')] == float(int(cmd.mode))
    assert data[wt.GAIT_COMMAND_FIELDS.index('support')] == float(int(cmd.support))
    back = unpack_command(data)
    assert back == cmd
    assert isinstance(back.mode, GaitMode) and isinstance(back.support, Side)


def test_unpack_command_rejects_bad_mode_support_length_and_nan():
    good = pack_command(GaitCommand(GaitMode.WALK, StepCommand(0.1), Side.LEFT))
    assert unpack_command(good).mode == GaitMode.WALK
    for bad in (good[:-1], good + [0.0], []):
        with pytest.raises(LipmMessageError):
            unpack_command(bad)
    for mode in (3.0, -1.0, 0.5, 1.5):
        broken = list(good)
        broken[0] = mode
        with pytest.raises(LipmMessageError):
            unpack_command(broken)
    for support in (0.0, 2.0, -0.5):
        broken = list(good)
        broken[4] = support
        with pytest.raises(LipmMessageError):
            unpack_command(broken)
    for i in range(wt.GAIT_COMMAND_SIZE):
        for value in (math.nan, math.inf):
            broken = list(good)
            broken[i] = value
            with pytest.raises(LipmMessageError):
                unpack_command(broken)
