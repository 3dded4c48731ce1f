"""Closest leg configuration for unreachable sole targets (nao_walk.kinematics.leg_nearest), through LegIk
and directly, against the independent URDF FK (nao_walk.kinematics.body)."""
from __future__ import annotations

import numpy as np
import pytest

from nao_walk.description import transforms as tf
from nao_walk.kinematics.leg_geometry import LegGeometry
from nao_walk.kinematics.leg_ik import LegIk
from nao_walk.kinematics import leg_nearest as ln

from leg_cases import SIDES, limits, pose_error, sole

IK_CLASS = LegIk                # conftest `ik` fixture
N_SAMPLES = 1000


def _sample_poses(kin, model, side, n, rng, hyp=None):
    lo, hi = limits(model, side)
    angles = rng.uniform(lo, hi, size=(n, 6))
    if hyp is not None:
        angles[:, 0] = hyp
    poses = np.array([sole(kin, side, a) for a in angles])
    return poses


def _costs(poses, target, rho, normal_only):
    dp2 = np.sum((poses[:, :3, 3] - target[:3, 3]) ** 2, axis=1)
    if normal_only:
        e2 = np.sum((poses[:, :3, 2] - target[:3, 2]) ** 2, axis=1)
    else:
        rel = np.einsum('nji,jk->nik', poses[:, :3, :3], target[:3, :3])
        cos = np.clip((np.trace(rel, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
        e2 = np.arccos(cos) ** 2
    return dp2 + rho * rho * e2


def _unreachable_targets(kin, model, side, rng, n):
    lo, hi = limits(model, side)
    out = []
    for i in range(n):
        kind = i % 3
        if kind == 0:       # beyond the joint limits
            span = hi - lo
            a = rng.uniform(lo - 0.4 * span, hi + 0.4 * span)
            out.append(sole(kin, side, a))
        elif kind == 1:     # too far away
            t = sole(kin, side, rng.uniform(lo, hi))
            d = rng.normal(size=3)
            t[:3, 3] += d / np.linalg.norm(d) * rng.uniform(0.1, 0.3)
            out.append(t)
        else:               # impossible orientation
            t = sole(kin, side, rng.uniform(lo, hi))
            t[:3, :3] = t[:3, :3] @ tf.axis_angle_matrix(rng.normal(size=3), rng.uniform(1.0, 2.5))
            out.append(t)
    return out


def _split(pose):
    return tuple(pose[:3, :3].ravel().tolist()), tuple(pose[:3, 3].tolist())


@pytest.mark.parametrize('side', SIDES)
def test_unreachable_targets_give_the_closest_pose(ik, kin, model, side):
    rng = np.random.default_rng(41 if side == 'left' else 42)
    lo, hi = limits(model, side)
    samples = _sample_poses(kin, model, side, N_SAMPLES, rng)
    n_flagged = 0
    for target in _unreachable_targets(kin, model, side, rng, 45):
        res = ik.solve_leg(target, side)
        assert np.all(np.isfinite(res.angles))
        assert np.all(res.angles >= lo) and np.all(res.angles <= hi)
        got = sole(kin, side, res.angles)
        dp, dr = pose_error(got, target)
        assert res.position_error_m == pytest.approx(dp, abs=1e-12)
        assert res.rotation_error_rad == pytest.approx(dr, abs=1e-9)
        cost = _costs(got[None], target, ik.rotation_weight_m, False)[0]
        assert cost == pytest.approx(res.cost, rel=1e-9, abs=1e-15)
        best_sample = _costs(samples, target, ik.rotation_weight_m, False).min()
        if not res.reachable:
            n_flagged += 1
            assert cost > 1e-12
        assert cost <= best_sample + 1e-9, (cost, best_sample)
    assert n_flagged >= 40


@pytest.mark.parametrize('side', SIDES)
def test_unreachable_with_fixed_hyp_is_closest(ik, kin, model, side):
    rng = np.random.default_rng(51 if side == 'left' else 52)
    lo, hi = limits(model, side)
    hyp = -0.3
    samples = _sample_poses(kin, model, side, N_SAMPLES, rng, hyp=hyp)
    for target in _unreachable_targets(kin, model, side, rng, 30):
        res = ik.solve_leg_with_fixed_hyp(target, side, hyp)
        assert np.all(res.angles >= lo) and np.all(res.angles <= hi) and res.angles[0] == hyp
        got = sole(kin, side, res.angles)
        cost = _costs(got[None], target, ik.rotation_weight_m, True)[0]
        assert cost <= _costs(samples, target, ik.rotation_weight_m, True).min() + 1e-9


@pytest.mark.parametrize('mode', ['local', 'clamp'])
def test_fast_unreachable_modes_stay_in_limits(model, kin, mode):
    fast = LegIk(model, unreachable=mode)
    best = LegIk(model)
    rng = np.random.default_rng(71)
    lo, hi = limits(model, 'left')
    for target in _unreachable_targets(kin, model, 'left', rng, 15):
        res = fast.solve_leg(target, 'left')
        assert np.all(res.angles >= lo) and np.all(res.angles <= hi)
        assert np.isfinite(res.cost) and not res.reachable
        assert res.cost >= best.solve_leg(target, 'left').cost - 1e-12
    with pytest.raises(ValueError):
        LegIk(model, unreachable='never')


@pytest.mark.parametrize('fixed_hyp', [False, True])
def test_residual_norm_is_the_cost_and_its_jacobian_is_exact(model, kin, fixed_hyp):
    """|r|² equals cost(pose_errors) and J matches central differences of r."""
    g = LegGeometry.from_model(model, 'right')
    rng = np.random.default_rng(91 + fixed_hyp)
    lo, hi = limits(model, 'right')
    rho = 0.1
    for target in _unreachable_targets(kin, model, 'right', rng, 12):
        rot_t, pos_t = _split(target)
        q = rng.uniform(lo, hi)
        res, jac = ln.residual(g, q.tolist(), rot_t, pos_t, rho, fixed_hyp)
        want = ln.cost(ln.pose_errors(g, q.tolist(), rot_t, pos_t), rho, fixed_hyp)
        assert float(res @ res) == pytest.approx(want, rel=1e-9, abs=1e-15)
        h = 1e-6
        for i in range(6):
            dq = np.zeros(6)
            dq[i] = h
            rp, _ = ln.residual(g, (q + dq).tolist(), rot_t, pos_t, rho, fixed_hyp)
            rm, _ = ln.residual(g, (q - dq).tolist(), rot_t, pos_t, rho, fixed_hyp)
            # pose mode: ρ·a_i is the derivative of rotvec(R·R_tᵀ) only at R = R_t (next test);
            # away from it the position rows are exact
            rows = slice(0, 6) if fixed_hyp else slice(0, 3)
            assert np.abs((rp - rm)[rows] / (2 * h) - jac[rows, i]).max() < 1e-6


def test_rotation_rows_of_the_jacobian_near_the_target(model):
    """Close to the target rotation, d rotvec(R·R_tᵀ)/dq_i = ρ·a_i (the pose-mode Jacobian)."""
    g = LegGeometry.from_model(model, 'left')
    rng = np.random.default_rng(93)
    lo, hi = np.array(g.lower), np.array(g.upper)
    for _ in range(20):
        q = rng.uniform(lo, hi)
        rot_t, pos_t = g.sole(q.tolist())
        res, jac = ln.residual(g, q.tolist(), rot_t, pos_t, 0.1, False)
        assert np.abs(res).max() < 1e-12
        for i in range(6):
            dq = np.zeros(6)
            dq[i] = 1e-6
            rp, _ = ln.residual(g, (q + dq).tolist(), rot_t, pos_t, 0.1, False)
            rm, _ = ln.residual(g, (q - dq).tolist(), rot_t, pos_t, 0.1, False)
            assert np.abs((rp - rm) / 2e-6 - jac[:, i]).max() < 1e-6


def test_rotvec_angle_and_axis():
    rng = np.random.default_rng(94)
    for angle in np.concatenate([rng.uniform(0.0, np.pi, 30), [0.0, 1e-12, np.pi]]):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        v = ln.rotvec(tf.axis_angle_matrix(axis, angle))
        assert np.linalg.norm(v) == pytest.approx(angle, abs=1e-9)
        if 1e-6 < angle < np.pi - 1e-6:
            assert np.abs(v / angle - axis).max() < 1e-9


@pytest.mark.parametrize('fixed_hyp', [False, True])
def test_refine_stays_in_the_box_and_never_increases_the_cost(model, kin, fixed_hyp):
    g = LegGeometry.from_model(model, 'left')
    rng = np.random.default_rng(95 + fixed_hyp)
    lo, hi = np.array(g.lower), np.array(g.upper)
    for target in _unreachable_targets(kin, model, 'left', rng, 9):
        rot_t, pos_t = _split(target)
        seed = rng.uniform(lo - 0.2, hi + 0.2)
        start = np.clip(seed, lo, hi).tolist()
        q = ln.refine(g, seed.tolist(), rot_t, pos_t, 0.1, fixed_hyp)
        assert np.all(np.array(q) >= lo) and np.all(np.array(q) <= hi)
        if fixed_hyp:
            assert q[0] == start[0]
        before = ln.cost(ln.pose_errors(g, start, rot_t, pos_t), 0.1, fixed_hyp)
        after = ln.cost(ln.pose_errors(g, q, rot_t, pos_t), 0.1, fixed_hyp)
        assert after <= before * (1.0 + 1e-12)


@pytest.mark.parametrize('fixed_hyp', [False, True])
def test_grid_seeds_are_the_best_grid_points(model, kin, fixed_hyp):
    g = LegGeometry.from_model(model, 'right')
    rng = np.random.default_rng(97 + fixed_hyp)
    target = _unreachable_targets(kin, model, 'right', rng, 2)[1]
    rot_t, pos_t = _split(target)
    seeds = ln.grid_seeds(g, rot_t, pos_t, 0.1, fixed_hyp, -0.2, count=4)
    assert len(seeds) == 4
    lo, hi = np.array(g.lower), np.array(g.upper)
    for s in seeds:
        frac = (np.array(s) - lo) / (hi - lo)
        if fixed_hyp:
            assert s[0] == -0.2
            frac = frac[1:]
        assert np.abs(frac * 3.0 - np.round(frac * 3.0)).max() < 1e-9       # on the 4-level grid
    costs = [ln.cost(ln.pose_errors(g, s, rot_t, pos_t), 0.1, fixed_hyp) for s in seeds]
    assert all(a <= b + 1e-9 for a, b in zip(costs, costs[1:]))
    corner = (lo if not fixed_hyp else np.concatenate([[-0.2], lo[1:]])).tolist()
    assert costs[-1] <= ln.cost(ln.pose_errors(g, corner, rot_t, pos_t), 0.1, fixed_hyp) + 1e-12
