"""HipPitch rate limit: the command moves at most f w0 dt per cycle, the sole keeps its
orientation (forward kinematics of the real robot description), other joints pass."""
from __future__ import annotations

import numpy as np
import pytest

from nao_walk.description.names import DCM_CYCLE_S, standing_posture
from nao_walk.description.robot_model import JOINT_NAMES, RobotModel
from nao_walk.kinematics.body import Kinematics
from nao_walk.kinematics.hip_pitch_rate import HipPitchRateLimiter, HipPitchRateError

IDX = {n: i for i, n in enumerate(JOINT_NAMES)}
MODEL = RobotModel.load()
KIN = Kinematics(MODEL)


def _sole_rotations(q):
    frames = KIN.frames(q, ('l_sole', 'r_sole'))
    return frames['l_sole'][:3, :3], frames['r_sole'][:3, :3]


def test_first_command_passes_and_a_hip_jump_is_spread_over_cycles():
    lim = HipPitchRateLimiter(MODEL, 0.75, DCM_CYCLE_S)
    q0 = standing_posture()
    assert np.array_equal(lim.limit(q0), q0)
    target = q0.copy()
    target[IDX['LHipPitch']] -= 0.3        # a 30 rad/s jump
    target[IDX['LKneePitch']] += 0.2       # knee and roll joints are not limited
    target[IDX['LHipRoll']] += 0.05
    step = 0.75 * MODEL.velocity_limit[IDX['LHipPitch']] * DCM_CYCLE_S
    out = lim.limit(target)
    assert out[IDX['LHipPitch']] == pytest.approx(q0[IDX['LHipPitch']] - step, abs=1e-12)
    assert out[IDX['LKneePitch']] == target[IDX['LKneePitch']]
    assert out[IDX['LHipRoll']] == target[IDX['LHipRoll']]
    # the right leg did not move and is untouched
    for name in ('RHipPitch', 'RKneePitch', 'RAnklePitch'):
        assert out[IDX[name]] == target[IDX[name]]
    cycles = 1
    while abs(out[IDX['LHipPitch']] - target[IDX['LHipPitch']]) > 1e-12:
        out = lim.limit(target)
        cycles += 1
    assert cycles == int(np.ceil(0.3 / step))
    assert np.allclose(out, target, atol=1e-12)     # converged: nothing left to compensate


def test_the_ankle_keeps_the_sole_orientation():
    lim = HipPitchRateLimiter(MODEL, 0.75, DCM_CYCLE_S)
    q0 = standing_posture()
    lim.limit(q0)
    target = q0.copy()
    for side in 'LR':
        target[IDX[side + 'HipYawPitch']] = -0.2
        target[IDX[side + 'HipRoll']] += 0.04
        target[IDX[side + 'HipPitch']] -= 0.25
        target[IDX[side + 'KneePitch']] += 0.3
        target[IDX[side + 'AnklePitch']] -= 0.05
    out = lim.limit(target)
    assert out[IDX['LHipPitch']] != pytest.approx(target[IDX['LHipPitch']])
    for want, got in zip(_sole_rotations(target), _sole_rotations(out)):
        assert np.allclose(got, want, atol=1e-9)     # parallel pitch axes: exact


def test_the_compensated_ankle_stays_in_its_range():
    lim = HipPitchRateLimiter(MODEL, 0.75, DCM_CYCLE_S)
    q0 = standing_posture()
    q0[IDX['LAnklePitch']] = MODEL.upper[IDX['LAnklePitch']] - 0.01
    lim.limit(q0)
    target = q0.copy()
    target[IDX['LHipPitch']] += 0.3       # the lost hip motion would push the ankle past its top
    out = lim.limit(target)
    assert out[IDX['LAnklePitch']] == MODEL.upper[IDX['LAnklePitch']]


def test_off_passes_unchanged():
    q0 = standing_posture()
    jump = q0.copy()
    jump[IDX['RHipPitch']] -= 0.5
    off = HipPitchRateLimiter(MODEL, 0.0, DCM_CYCLE_S)
    off.limit(q0)
    assert np.array_equal(off.limit(jump), jump)


@pytest.mark.parametrize('fraction, cycle', [(-0.1, 0.01), (float('nan'), 0.01), (3.0, 0.01),
                                             (0.75, 0.0)])
def test_bad_configuration_raises(fraction, cycle):
    with pytest.raises(HipPitchRateError):
        HipPitchRateLimiter(MODEL, fraction, cycle)
