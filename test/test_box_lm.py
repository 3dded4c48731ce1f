"""box_lm: the one box-constrained Levenberg–Marquardt loop of the kinematics."""
import numpy as np

from nao_walk.kinematics.box_lm import box_lm


def _linear(a, b):
    return lambda q: (a @ q - b, a)


def test_reaches_the_unconstrained_minimum_inside_the_box():
    rng = np.random.default_rng(1)
    a, q_true = rng.normal(size=(5, 3)), np.array([0.1, -0.2, 0.3])
    q, cost = box_lm(_linear(a, a @ q_true), np.zeros(3), -np.ones(3), np.ones(3), 50)
    assert np.allclose(q, q_true, atol=1e-9) and cost < 1e-18


def test_a_minimum_outside_the_box_ends_on_the_bound():
    q, cost = box_lm(_linear(np.eye(2), np.array([2.0, 0.5])), np.zeros(2), -np.ones(2),
                     np.ones(2), 50)
    assert np.allclose(q, [1.0, 0.5], atol=1e-9) and abs(cost - 1.0) < 1e-9


def test_frozen_joints_do_not_move_and_the_cost_never_rises():
    rng = np.random.default_rng(2)
    a, b = rng.normal(size=(4, 3)), rng.normal(size=4)
    q0 = np.array([0.3, 0.0, 0.0])
    r0 = a @ q0 - b
    q, cost = box_lm(_linear(a, b), q0, -np.ones(3), np.ones(3), 30,
                     free=np.array([False, True, True]))
    assert q[0] == 0.3 and cost <= float(r0 @ r0)
