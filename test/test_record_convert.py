"""Core types ↔ records: running model outputs survive /walk/lipm exactly, the gait command
and the estimator hint follow the in-process rules, targets give the IK bit-identical inputs."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from nao_walk.controller.ik_targets import SIDE_NAME, swing_matrix, torso_rpy
from nao_walk.controller.walker import Walker
from nao_walk.estimation.state_estimation import filter_prior_origin
from nao_walk.interfaces.records import (GaitCommandRecord, LipmRecord, RecordCodec, RecordError,
                                         TargetsRecord)
from nao_walk.lipm import phase as lipm
from nao_walk.lipm.pendulum_model import GaitCommand, GaitMode, PendulumModel, inverse_step
from nao_walk.lipm.phase import ComState, Side, Step, StepCommand
from nao_walk.nodes.record_convert import (estimator_hint, gait_command, gait_command_record,
                                           gait_state, ik_inputs, lipm_record, pendulum_output,
                                           targets_record)

DT = 0.01
K = lipm.LipmParams().k


def _walk_outputs(n_cycles=120, vx=0.1):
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


def _walker_cycles(n=300):
    """(targets, gait command, model side) of a Walker walking in place on an ideal plant."""
    w = Walker()
    w.request_start()
    com, out = ComState(0.0, -0.05, 0.0, 0.0), []
    for k in range(n):
        tg = w.update(k * DT, com)
        out.append((tg, w.command, w.support))
        com = ComState(tg.com[0], tg.com[1], tg.com_velocity[0], tg.com_velocity[1])
    return out


def test_running_model_outputs_round_trip_exactly():
    outs = _walk_outputs()
    assert any(o.switched for o in outs)
    codec = RecordCodec(LipmRecord)
    for out in outs:
        ns = round(out.t * 1e9)
        rec, stamp, frame = codec.from_msg(codec.to_msg(lipm_record(out), ns, 'l_sole'))
        back = pendulum_output(rec, stamp)
        for name in ('side', 'active', 'phase_time', 't_b', 't_e', 'step', 'origin', 'status',
                     'prediction', 'model_now', 'measured', 'elapsed_s', 'closed_loop',
                     'switched', 'last_step', 'final_phase', 'stood'):
            assert getattr(back, name) == getattr(out, name), name
        assert back.t == ns * 1e-9 and back.phase is None


def test_gait_command_and_estimator_hint_follow_the_in_process_rules():
    seen_double = seen_single = False
    for tg, cmd, side in _walker_cycles():
        rec = gait_command_record(cmd, side, tg)
        assert gait_command(rec, 123) == GaitCommand(cmd.mode, cmd.command, cmd.support,
                                                     cmd.other_sole, cmd.final_allowed, 123)
        hint = estimator_hint(rec)
        assert hint.support == side
        assert hint.prior_origin == filter_prior_origin(tg.double_support, tg.com[:2], tg.origin)
        seen_double |= tg.double_support
        seen_single |= not tg.double_support
    assert seen_double and seen_single


def test_targets_give_the_ik_the_in_process_inputs_bit_for_bit():
    states = set()
    for tg, _, _ in _walker_cycles():
        rec = TargetsRecord.from_values(targets_record(tg).values())
        ik = ik_inputs(rec)
        assert ik.support == SIDE_NAME[tg.support] and ik.com == tg.com
        assert np.array_equal(ik.swing_sole, swing_matrix(tg))
        assert ik.torso_rpy == torso_rpy(tg)
        assert ik.hip_pitch_lean == tg.torso_pitch and ik.arm_swing == tg.arm_swing
        assert ik.stiffness == tg.stiffness and gait_state(rec) == tg.state
        states.add(tg.state.value)
    assert {'stand', 'starting', 'walking'} <= states


def test_codes_out_of_range_are_rejected():
    tg, cmd, side = _walker_cycles(3)[-1]
    rec = gait_command_record(cmd, side, tg)
    with pytest.raises(RecordError, match='mode'):
        gait_command(replace(rec, mode=7), 0)
    with pytest.raises(RecordError, match='support'):
        gait_command(replace(rec, support=0), 0)
    with pytest.raises(RecordError, match='model_support'):
        estimator_hint(replace(rec, model_support=2))
    with pytest.raises(RecordError, match='state'):
        gait_state(replace(targets_record(tg), state=9))
    with pytest.raises(RecordError, match='support'):
        ik_inputs(replace(targets_record(tg), support=0))
