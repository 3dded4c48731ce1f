"""Kinematics-node core: lean after the IK, arm swing, seeding from the previous solution."""
import numpy as np
import pytest

from nao_walk.description import transforms as tf
from nao_walk.description.robot_model import JOINT_NAMES
from nao_walk.kinematics.walk_kinematics import WalkKinematics, apply_torso_lean

I = {n: i for i, n in enumerate(JOINT_NAMES)}


@pytest.fixture(scope='module')
def core():
    return WalkKinematics()


def test_lean_changes_only_hip_pitch_and_tilts_torso_forward(core):
    q0 = core.solve('left', (0.01, -0.05, 0.26), tf.translation([0, -0.1, 0]))
    q1 = apply_torso_lean(q0, 0.1)
    diff = np.nonzero(q1 - q0)[0]
    assert set(diff) == {I['LHipPitch'], I['RHipPitch']}
    # with the left sole fixed on the floor the torso pitches forward by the lean
    t0 = tf.inverse(core.ik.kin.frame(q0, 'l_sole'))
    t1 = tf.inverse(core.ik.kin.frame(q1, 'l_sole'))
    pitch0 = tf.rotation_to_rpy(t0[:3, :3])[1]
    pitch1 = tf.rotation_to_rpy(t1[:3, :3])[1]
    assert pitch1 - pitch0 == pytest.approx(0.1, abs=1e-9)


def test_arm_swing_offsets_shoulder_pitch(core):
    q = core.solve('right', (0.01, 0.05, 0.26), tf.translation([0, 0.1, 0]), arm_swing=(0.2, -0.2))
    assert q[I['LShoulderPitch']] == pytest.approx(core.posture[I['LShoulderPitch']] + 0.2)
    assert q[I['RShoulderPitch']] == pytest.approx(core.posture[I['RShoulderPitch']] - 0.2)


def test_solution_seeds_the_next_cycle():
    core = WalkKinematics()
    core.solve('left', (0.02, -0.04, 0.26), tf.translation([0.03, -0.1, 0.01]))
    again = core.solve('left', (0.02, -0.04, 0.26), tf.translation([0.03, -0.1, 0.01]))
    assert core.last.iterations == 1       # already converged from the previous solution
    assert core.last.com_error_m < 1e-4
    assert np.isfinite(again).all()


def _swing_cycle(k: int):
    """Targets of cycle k of a smooth 0.5 s swing: CoM sways, the swing foot moves 6 cm."""
    s = min(1.0, k / 50.0)
    com = (0.01 + 0.02 * s, -0.05 + 0.01 * np.sin(np.pi * s), 0.26)
    return com, tf.translation([-0.03 + 0.06 * s, -0.1, 0.02 * np.sin(np.pi * s)])


def test_extrapolated_com_guess_needs_fewer_iterations_for_the_same_tolerance():
    """Along a smooth swing the guess from the last three cycles meets the tolerance in one
    iteration in most cycles; seeding from the previous c_T alone (the thesis' scheme, here a
    fresh core each cycle) needs more, and both end within the tolerance."""
    smooth, fresh_q = WalkKinematics(), None
    smooth_iters, fresh_iters = [], []
    for k in range(50):
        com, swing = _swing_cycle(k)
        smooth.solve('left', com, swing)
        smooth_iters.append(smooth.last.iterations)
        assert smooth.last.residual_m < 1e-4 and smooth.last.com_error_m < 1e-4
        fresh = WalkKinematics()
        if fresh_q is not None:
            fresh.q_ik = fresh_q
        fresh.solve('left', com, swing)
        fresh_q = fresh.last.q
        fresh_iters.append(fresh.last.iterations)
    assert sum(smooth_iters[3:]) < 0.75 * sum(fresh_iters[3:])
    assert np.mean(np.array(smooth_iters[3:]) == 1) > 0.6


def test_unreachable_episodes_give_one_line_at_start_and_end():
    from nao_walk.kinematics.walk_kinematics import UnreachableEpisodes
    ep = UnreachableEpisodes()
    lines = [ep.update(r, e, 0.01 * k) for k, (r, e) in enumerate(
        [(True, 1e-4), (False, 0.2), (False, 0.5), (False, 0.3), (True, 1e-4), (True, 1e-4),
         (False, 0.1), (True, 1e-4)])]
    said = [(k, ln) for k, ln in enumerate(lines) if ln is not None]
    assert [k for k, _ in said] == [1, 4, 6, 7]
    assert 'episode 1' in said[0][1] and '200.0 mm' in said[0][1]
    assert 'after 3 unreachable cycles' in said[1][1] and 'worst CoM error 500.0 mm' in said[1][1]
    assert 'episode 2' in said[2][1]
    assert ep.count == 2 and not ep.active
