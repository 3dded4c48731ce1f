"""Real-robot bridge core: anchored at the measured posture, DCM semantics, limits, hold, re-arm."""
from __future__ import annotations

import numpy as np
import pytest

from nao_walk.description.robot_model import JOINT_NAMES, RobotModel
from nao_sim_bridge.dcm_engine import Channel, Mode
from nao_sim_bridge.robot_core import RobotBridgeCore
from nao_sim_bridge.safety import SafetyConfig

DT = 0.012
N = len(JOINT_NAMES)
UP = np.zeros(2)


@pytest.fixture
def core():
    m = RobotModel.load()
    return RobotBridgeCore(m.lower, m.upper, DT, SafetyConfig(ramp_up_s=1.0, silence_s=0.1,
                                                             hold_s=0.2))


def test_first_output_is_the_measured_posture(core):
    q = np.clip(np.full(N, 0.1), core.lower, core.upper)
    core.sensors(5.0, q, np.zeros(N))
    out = core.output(UP)
    np.testing.assert_allclose(out.positions, q)
    assert out.stiffness.max() == 0.0                 # measured stiffness, then the ramp


def test_commands_interpolate_and_are_clamped(core):
    q0 = np.clip(np.zeros(N), core.lower, core.upper)
    core.sensors(0.0, q0, np.ones(N))
    i = JOINT_NAMES.index('HeadYaw')
    k = JOINT_NAMES.index('LKneePitch')
    res = core.command(['HeadYaw', 'LKneePitch'], [0.12, 0.24], [[0.6, 5.0], [1.2, 5.0]], 0.0,
                       Mode.CLEAR_AFTER, Channel.POSITION)
    assert res.accepted and res.clamped                 # knee 5 rad is beyond the URDF limit
    outs = []
    for c in range(1, 25):
        core.sensors(c * DT, q0, np.ones(N))
        core.keepalive()                                # the controller answers every cycle
        outs.append(core.output(UP).positions)
    assert outs[4][i] == pytest.approx(0.6 * 5 / 10)    # t = 0.06: half way to 0.6 at 0.12
    assert outs[19][i] == pytest.approx(1.2)
    assert max(o[k] for o in outs) == pytest.approx(core.upper[k])


def test_silence_drops_pending_points_and_holds(core):
    q0 = np.clip(np.zeros(N), core.lower, core.upper)
    core.sensors(0.0, q0, np.ones(N))
    core.command(['HeadYaw'], [1.0], [[1.0]], 0.0, Mode.CLEAR_ALL, Channel.POSITION)
    i = JOINT_NAMES.index('HeadYaw')
    states, qs = [], []
    for c in range(1, 40):
        core.sensors(c * DT, q0, np.ones(N))
        out = core.output(UP)
        states.append(out.safety.state)
        qs.append(out.positions[i])
    first_hold = states.index('hold')
    assert qs[-1] == pytest.approx(qs[first_hold], abs=1e-12)   # frozen, not going on to 1.0
    assert qs[first_hold] < 0.2
    assert 'ramp_down' in states


def test_malformed_command_is_rejected_not_raised(core):
    core.sensors(0.0, np.clip(np.zeros(N), core.lower, core.upper), np.ones(N))
    res = core.command(['Nose'], [0.1], [[0.0]], 0.0, Mode.CLEAR_AFTER, Channel.POSITION)
    assert not res.accepted and 'Nose' in res.reason
