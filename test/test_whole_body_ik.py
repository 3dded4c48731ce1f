"""CoM-iterated whole-body IK: the commanded CoM is met within 1 mm (thesis 8.2)."""
import numpy as np
import pytest

from nao_walk.description import transforms as tf
from nao_walk.kinematics.whole_body_ik import BodyTargets, WholeBodyIk, WholeBodyIkError
from nao_walk.description.names import standing_posture


@pytest.fixture(scope='module')
def wbik():
    return WholeBodyIk(iterations=5, tolerance_m=1e-4)


def _sole(wbik, q, name):
    return wbik.kin.frame(q, name)


@pytest.mark.parametrize('support', ['left', 'right'])
@pytest.mark.parametrize('com,swing', [
    ((0.01, 0.0, 0.26), (0.0, 0.10, 0.0, 0.0)),
    ((0.03, 0.02, 0.25), (0.05, 0.10, 0.02, 0.1)),
    ((-0.01, 0.05, 0.255), (-0.04, 0.11, 0.015, -0.1)),
])
def test_com_target_and_swing_pose_are_met(wbik, support, com, swing):
    sign = 1.0 if support == 'left' else -1.0
    com = (com[0], -sign * com[1], com[2])
    swing_sole = tf.translation([swing[0], -sign * swing[1], swing[2]]) @ tf.rot_z(swing[3])
    # turning is shared by both hips (one HipYawPitch motor): torso yaw = half the swing yaw
    res = wbik.solve(BodyTargets(support, com, swing_sole, (0.0, 0.0, 0.5 * swing[3])),
                     standing_posture())
    assert res.reachable
    # from the standing posture (a jump no walking cycle makes) within 5 iterations; seeded
    # from the previous cycle it takes 1-3 (test_walk_kinematics, closed-loop runs)
    assert res.com_error_m < 1e-3
    sup = 'l_sole' if support == 'left' else 'r_sole'
    oth = 'r_sole' if support == 'left' else 'l_sole'
    t_sup = _sole(wbik, res.q, sup)
    # CoM, measured independently by FK, in the support sole frame
    _, c_t = wbik.kin.com(res.q)
    c_sup = tf.apply(tf.inverse(t_sup), c_t)
    assert np.linalg.norm(c_sup - np.array(com)) < 1e-3
    rel = tf.inverse(t_sup) @ _sole(wbik, res.q, oth)
    assert np.linalg.norm(rel[:3, 3] - swing_sole[:3, 3]) < 1e-6
    # the swing sole stays flat (normal matched exactly); its yaw is what the shared
    # HipYawPitch allows with an even torso-yaw split: exact without turning, 0.033 rad short
    # of a 0.1 rad turn (measured; a search for the best split is still open)
    assert np.linalg.norm(rel[:3, 2] - swing_sole[:3, 2]) < 1e-6
    yaw_err = tf.rotation_angle_between(rel[:3, :3], swing_sole[:3, :3])
    assert yaw_err < (1e-6 if swing[3] == 0.0 else 0.035)
    # torso: upright, yawed by half the turn relative to the support sole
    expected = tf.rot_z(-0.5 * swing[3])[:3, :3]
    assert tf.rotation_angle_between(t_sup[:3, :3], expected) < 1e-6


def test_more_iterations_reduce_the_error(wbik):
    target = BodyTargets('left', (0.03, -0.02, 0.25), tf.translation([0.05, -0.1, 0.02]))
    one = WholeBodyIk(wbik.kin, iterations=1, tolerance_m=0.0).solve(target, standing_posture())
    five = WholeBodyIk(wbik.kin, iterations=5, tolerance_m=0.0).solve(target, standing_posture())
    assert five.com_error_m < one.com_error_m
    assert five.com_error_m < 1e-4


def test_arm_angles_are_applied(wbik):
    q = wbik.solve(BodyTargets('left', (0.01, -0.05, 0.26), tf.translation([0, -0.1, 0]),
                               arm_angles={'LShoulderPitch': 1.2}), standing_posture()).q
    assert q[2] == pytest.approx(1.2)


@pytest.mark.parametrize('bad', [
    dict(support='middle'),
    dict(com_m=(np.nan, 0.0, 0.26)),
    dict(swing_sole=np.eye(3)),
    dict(torso_rpy_rad=(0.0, np.inf, 0.0)),
    dict(arm_angles={'Tail': 0.1}),
])
def test_bad_targets_raise(wbik, bad):
    base = dict(support='left', com_m=(0.0, -0.05, 0.26), swing_sole=tf.translation([0, -0.1, 0]))
    base.update(bad)
    with pytest.raises(WholeBodyIkError):
        wbik.solve(BodyTargets(**base), standing_posture())


UNREACHABLE = [
    # (support, CoM target [m], swing sole position [m]): achieved CoM error measured from FK
    ('left', (0.0, -0.05, 1.0), (0.0, -0.1, 0.0)),       # CoM 1 m high: legs 0.2 m long
    ('right', (0.0, 0.05, 0.40), (0.0, 0.1, 0.0)),       # above the stretched legs
    ('left', (0.20, -0.05, 0.26), (0.0, -0.1, 0.0)),     # 0.2 m ahead of the support foot
]


@pytest.mark.parametrize('support,com,swing', UNREACHABLE)
def test_unreachable_target_reports_the_achieved_error(wbik, support, com, swing):
    res = wbik.solve(BodyTargets(support, com, tf.translation(swing)), standing_posture())
    assert not res.reachable
    # achieved CoM in the support sole where FK puts it, computed here independently
    t_sup = _sole(wbik, res.q, 'l_sole' if support == 'left' else 'r_sole')
    _, c_t = wbik.kin.com(res.q)
    achieved = np.linalg.norm(tf.apply(tf.inverse(t_sup), c_t) - np.array(com))
    assert res.com_error_m == pytest.approx(achieved, abs=1e-12)
    assert res.com_error_m > 0.1                     # a real miss, not the residual
    assert res.com_error_m > 5 * res.residual_m     # the residual alone would hide it


def test_target_1_m_high_misses_by_0p73_m(wbik):
    res = wbik.solve(BodyTargets('left', (0.0, -0.05, 1.0), tf.translation([0.0, -0.1, 0.0])),
                     standing_posture())
    assert res.com_error_m == pytest.approx(0.729, abs=0.005)
    assert res.residual_m < 1e-3                     # what the old report said: "met"


def test_reachable_error_equals_the_residual(wbik):
    res = wbik.solve(BodyTargets('left', (0.01, -0.05, 0.26), tf.translation([0, -0.1, 0])),
                     standing_posture())
    assert res.reachable
    assert res.com_error_m == pytest.approx(res.residual_m, abs=1e-6)


@pytest.mark.parametrize('support,com,swing', UNREACHABLE)
def test_unreachable_solve_work_is_bounded(monkeypatch, support, com, swing):
    """Every LM step evaluates one residual: count them (no timing in tests)."""
    from nao_walk.kinematics import leg_nearest
    calls = []
    original = leg_nearest.residual

    def counted(*args, **kw):
        calls.append(1)
        return original(*args, **kw)

    monkeypatch.setattr(leg_nearest, 'residual', counted)
    ik = WholeBodyIk(iterations=3)
    ik.solve(BodyTargets(support, com, tf.translation(swing)), standing_posture())
    # LM only in the last iteration, both legs, 1 start x 8 steps (+1 evaluation at the start)
    bound = 2 * ik.leg_ik.refined_seeds * (ik.leg_ik.refine_iterations + 1)
    assert 0 < len(calls) <= bound == 18


def test_com_guess_changes_only_the_work_not_the_fixed_point():
    """A first c_T guess anywhere near ends at the same CoM within the tolerance; the guess at
    the solution itself needs one iteration."""
    ik = WholeBodyIk(iterations=8, tolerance_m=1e-6)
    targets = BodyTargets('left', (0.02, -0.05, 0.255), tf.translation([0.04, -0.1, 0.01]))
    plain = ik.solve(targets, standing_posture())
    assert plain.reachable and plain.com_error_m < 1e-6
    for offset in ((0.01, 0.0, 0.0), (0.0, -0.02, 0.0), (0.0, 0.0, 0.03)):
        res = ik.solve(targets, standing_posture(),
                       com_torso_guess=plain.com_torso_m + np.array(offset))
        assert res.com_error_m < 1e-6
        assert np.max(np.abs(res.q - plain.q)) < 1e-4
    exact = ik.solve(targets, plain.q, com_torso_guess=plain.com_torso_m)
    assert exact.iterations == 1


@pytest.mark.parametrize('guess', [(np.nan, 0.0, 0.0), (0.0, 0.0), (np.inf, 1.0, 2.0)])
def test_bad_com_guess_raises(wbik, guess):
    targets = BodyTargets('left', (0.01, 0.0, 0.26), tf.translation([0.0, -0.1, 0.0]))
    with pytest.raises(WholeBodyIkError):
        wbik.solve(targets, standing_posture(), com_torso_guess=guess)


def test_aitken_step_converges_faster_than_the_plain_iteration(monkeypatch):
    """From the standing posture to a shifted CoM: with the extrapolated guess (ρ̂ 0.25) the
    tolerance is met in fewer iterations than with the plain one (ρ̂ 0)."""
    import nao_walk.kinematics.whole_body_ik as module
    targets = BodyTargets('left', (0.03, -0.04, 0.25), tf.translation([0.05, -0.1, 0.02]))
    counts = {}
    for rho in (0.0, module.CONTRACTION):
        monkeypatch.setattr(module, 'CONTRACTION', rho)
        res = WholeBodyIk(iterations=10, tolerance_m=1e-7).solve(targets, standing_posture())
        assert res.com_error_m < 1e-6
        counts[rho] = res.iterations
    assert counts[module.CONTRACTION] < counts[0.0]
