"""Closest arm configuration for unreachable target points (nao_walk.kinematics.arm_nearest), through ArmIk
and directly, against the independent URDF FK (nao_walk.kinematics.body)."""
from __future__ import annotations

import numpy as np
import pytest

from nao_walk.kinematics.arm_ik import ArmIk
from nao_walk.kinematics.arm_nearest import lm_position, nearest

from arm_cases import POINTS, SIDES, limits, point_pose

IK_CLASS = ArmIk                # conftest `ik` fixture
N_SAMPLES = 1000


def _unreachable_targets(ik, side, point, rng, n):
    g = ik.geometry[side]
    lo, hi = limits(ik.geometry[side])
    shoulder = np.array(g.shoulder)
    out = []
    for i in range(n):
        kind = i % 3
        if kind == 0:           # far away
            d = rng.normal(size=3)
            out.append(shoulder + d / np.linalg.norm(d) * rng.uniform(0.25, 0.5))
        elif kind == 1:         # too close to the shoulder
            out.append(shoulder + rng.normal(size=3) * 0.02)
        else:                   # inside the shell but behind the joint limits
            span = hi - lo
            a = rng.uniform(lo - 0.5 * span, hi + 0.5 * span)
            out.append(g.forward(a, point)[:3, 3])
    return out


@pytest.mark.parametrize('side', SIDES)
@pytest.mark.parametrize('point', POINTS)
def test_unreachable_targets_give_the_closest_position(ik, kin, side, point):
    rng = np.random.default_rng(200 + 10 * SIDES.index(side) + POINTS.index(point))
    lo, hi = limits(ik.geometry[side])
    samples = np.array([point_pose(kin, ik, side, a, point)[:3, 3]
                        for a in rng.uniform(lo, hi, size=(N_SAMPLES, 5))])
    flagged = 0
    for target in _unreachable_targets(ik, side, point, rng, 18):
        res = ik.solve_arm(target, side, point=point)
        assert np.all(np.isfinite(res.angles))
        assert np.all(res.angles >= lo) and np.all(res.angles <= hi)
        got = point_pose(kin, ik, side, res.angles, point)[:3, 3]
        dist = float(np.linalg.norm(got - target))
        assert res.position_error_m == pytest.approx(dist, abs=1e-12)
        best = float(np.linalg.norm(samples - target, axis=1).min())
        assert dist <= best + 1e-9, (dist, best)
        if not res.reachable:
            flagged += 1
            assert dist > 1e-7
    assert flagged >= 12


@pytest.mark.parametrize('point', POINTS)
def test_lm_stays_in_the_box_and_never_increases_the_distance(ik, kin, point):
    g = ik.geometry['left']
    rng = np.random.default_rng(230 + POINTS.index(point))
    n = 5 if point == 'gripper' else 4
    lo, hi = limits(ik.geometry['left'])
    lo, hi = lo[:n], hi[:n]
    for target in _unreachable_targets(ik, 'left', point, rng, 9):
        seed = rng.uniform(lo - 0.3, hi + 0.3)
        q, cost = lm_position(g, seed, target, point, lo, hi)
        assert q.shape == (n,) and np.all(q >= lo) and np.all(q <= hi)
        full = np.concatenate([q, np.zeros(5 - n)])
        got = point_pose(kin, ik, 'left', full, point)[:3, 3]
        assert cost == pytest.approx(float(np.sum((got - target) ** 2)), rel=1e-9, abs=1e-18)
        start = np.concatenate([np.clip(seed, lo, hi), np.zeros(5 - n)])
        before = point_pose(kin, ik, 'left', start, point)[:3, 3]
        assert cost <= float(np.sum((before - target) ** 2)) * (1.0 + 1e-12)


@pytest.mark.parametrize('point', POINTS)
def test_nearest_is_no_worse_than_its_seed(ik, kin, point):
    g = ik.geometry['right']
    rng = np.random.default_rng(240 + POINTS.index(point))
    n = 5 if point == 'gripper' else 4
    lo, hi = limits(ik.geometry['right'])
    for target in _unreachable_targets(ik, 'right', point, rng, 6):
        seed = rng.uniform(lo, hi)
        q = nearest(g, target, point, seed)
        assert q.shape == (n,) and np.all(q >= lo[:n]) and np.all(q <= hi[:n])
        full = np.concatenate([q, np.zeros(5 - n)])
        start = np.concatenate([seed[:n], np.zeros(5 - n)])
        dist = np.linalg.norm(point_pose(kin, ik, 'right', full, point)[:3, 3] - target)
        seed_dist = np.linalg.norm(point_pose(kin, ik, 'right', start, point)[:3, 3] - target)
        assert dist <= seed_dist + 1e-12
