"""Leg IK (nao_walk.kinematics.leg_ik) against the independent URDF FK (nao_walk.kinematics.body).

Geometry/FK: test_leg_geometry.py; closed-form branches: test_leg_closed_form.py; unreachable
targets: test_leg_nearest.py."""
from __future__ import annotations

import math

import numpy as np
import pytest

from nao_walk.kinematics import leg_geometry
from nao_walk.kinematics import leg_ik
from nao_walk.kinematics import leg_nearest
from nao_walk.kinematics.leg_ik import LEG_JOINTS, LegIk, LegIkError

from leg_cases import SIDES, limits, pose_error, sole

IK_CLASS = LegIk                # conftest `ik` fixture
N_ROUND_TRIP = 1000


@pytest.mark.parametrize('side', SIDES)
def test_round_trip_random_in_limit_angles(ik, kin, model, side):
    rng = np.random.default_rng(11 if side == 'left' else 12)
    lo, hi = limits(model, side)
    worst_p = worst_r = 0.0
    for _ in range(N_ROUND_TRIP):
        target = sole(kin, side, rng.uniform(lo, hi))
        res = ik.solve_leg(target, side)
        assert res.reachable
        assert np.all(res.angles >= lo) and np.all(res.angles <= hi)
        dp, dr = pose_error(sole(kin, side, res.angles), target)
        worst_p, worst_r = max(worst_p, dp), max(worst_r, dr)
    assert worst_p < 1e-6 and worst_r < 1e-6, (worst_p, worst_r)


@pytest.mark.parametrize('support', SIDES)
def test_coupled_solve_reproduces_both_soles_with_shared_hyp(ik, kin, model, support):
    rng = np.random.default_rng(21 if support == 'left' else 22)
    legs = [kin.joint_names.index(n) for n in LEG_JOINTS['left'] + LEG_JOINTS['right']]
    worst = 0.0
    for _ in range(N_ROUND_TRIP // 2):
        q = np.zeros(26)
        q[legs] = rng.uniform(kin.lower[legs], kin.upper[legs])
        q = kin.with_mimic(q)                     # RHipYawPitch = LHipYawPitch (one motor)
        frames = kin.frames(q, ['l_sole', 'r_sole'])
        res = ik.solve_legs(frames['l_sole'], frames['r_sole'], support=support)
        assert res.reachable
        assert res.left.angles[0] == res.right.angles[0] == res.hip_yaw_pitch
        q2 = kin.with_mimic(kin.vector(res.as_mapping()))
        got = kin.frames(q2, ['l_sole', 'r_sole'])
        for frame in ('l_sole', 'r_sole'):
            dp, dr = pose_error(got[frame], frames[frame])
            worst = max(worst, dp, dr)
    assert worst < 1e-6, worst


@pytest.mark.parametrize('side', SIDES)
def test_fixed_hyp_matches_position_and_sole_normal_exactly(ik, kin, model, side):
    """Independent HipYawPitch per leg: the 5-DoF solve keeps position and sole normal; only a
    rotation about the sole normal remains."""
    rng = np.random.default_rng(31 if side == 'left' else 32)
    lo, hi = limits(model, side)
    worst = 0.0
    n_ok = 0
    for _ in range(300):
        angles = rng.uniform(lo, hi)
        target = sole(kin, side, angles)
        hyp = float(np.clip(angles[0] + rng.uniform(-0.1, 0.1), lo[0], hi[0]))
        res = ik.solve_leg_with_fixed_hyp(target, side, hyp)
        assert res.angles[0] == hyp
        got = sole(kin, side, res.angles)
        if not res.reachable:
            continue
        n_ok += 1
        dp = np.linalg.norm(got[:3, 3] - target[:3, 3])
        dn = math.acos(min(1.0, float(got[:3, 2] @ target[:3, 2])))
        residual = got[:3, :3].T @ target[:3, :3]        # must be a pure rotation about z
        worst = max(worst, dp, dn, abs(residual[2, 2] - 1.0))
        assert res.rotation_error_rad == pytest.approx(
            math.atan2(residual[1, 0], residual[0, 0]).__abs__(), abs=1e-9)
    assert n_ok > 200
    assert worst < 1e-6, worst


def test_out_of_range_hyp_is_clamped(ik, kin, model):
    lo, hi = limits(model, 'right')
    target = sole(kin, 'right', np.array([0.0, 0.0, -0.4, 0.8, -0.4, 0.0]))
    res = ik.solve_leg_with_fixed_hyp(target, 'right', 5.0)
    assert res.angles[0] == hi[0]


def test_bad_input_raises_value_error(ik):
    good = np.eye(4)
    good[:3, 3] = (0.0, 0.05, -0.3)
    bad_nan = good.copy()
    bad_nan[0, 3] = np.nan
    bad_inf = good.copy()
    bad_inf[1, 1] = np.inf
    bad_rot = good.copy()
    bad_rot[:3, :3] *= 2.0
    for pose in (bad_nan, bad_inf, np.eye(3), np.zeros((4, 4, 1)), [[1, 2], [3, 4]], 'pose',
                 bad_rot):
        with pytest.raises(ValueError):
            ik.solve_leg(pose, 'left')
    with pytest.raises(LegIkError):
        ik.solve_leg(good, 'middle')
    with pytest.raises(ValueError):
        ik.solve_leg_with_fixed_hyp(good, 'left', float('nan'))
    with pytest.raises(ValueError):
        ik.solve_legs(good, bad_nan, support='left')
    with pytest.raises(ValueError):
        ik.solve_legs(good, good, support='both')
    with pytest.raises(ValueError):
        ik.forward(np.zeros(5), 'left')


@pytest.mark.parametrize('support', SIDES)
def test_coupled_solve_with_independent_hyp_targets(ik, kin, model, support):
    """Targets from independent HipYawPitch values: the support sole is exact, the other sole's
    position and normal are exact (where reachable), only its yaw about the normal is off."""
    rng = np.random.default_rng(61 if support == 'left' else 62)
    other = 'right' if support == 'left' else 'left'
    n_exact = 0
    for _ in range(200):
        angles = {s: rng.uniform(*limits(model, s)) for s in SIDES}
        poses = {s: sole(kin, s, angles[s]) for s in SIDES}
        res = ik.solve_legs(poses['left'], poses['right'], support=support)
        got = {s: sole(kin, s, getattr(res, s).angles) for s in SIDES}
        dp, dr = pose_error(got[support], poses[support])
        assert dp < 1e-6 and dr < 1e-6
        sec = getattr(res, other)
        assert sec.angles[0] == getattr(res, support).angles[0]
        if sec.reachable:
            n_exact += 1
            dp = np.linalg.norm(got[other][:3, 3] - poses[other][:3, 3])
            dn = math.acos(min(1.0, float(got[other][:3, 2] @ poses[other][:3, 2])))
            assert dp < 1e-6 and dn < 1e-6
            assert sec.rotation_error_rad == pytest.approx(
                pose_error(got[other], poses[other])[1], abs=1e-9)
    assert n_exact > 100


def test_public_names_stay_importable_from_leg_ik():
    """The split into leg_geometry / leg_closed_form / leg_nearest keeps the old import paths."""
    for name in ('SIDES', 'LEG_JOINTS', 'SOLE_FRAMES', 'LegIkError', 'LegGeometry'):
        assert getattr(leg_ik, name) is getattr(leg_geometry, name)
    assert leg_ik.MAX_REFINED_SEEDS is leg_nearest.MAX_REFINED_SEEDS
    for name in leg_ik.__all__:
        assert hasattr(leg_ik, name), name
    assert (leg_ik.POSITION_TOL_M, leg_ik.ROTATION_TOL_RAD) == (1e-7, 1e-7)
    assert leg_ik.DEFAULT_ROTATION_WEIGHT_M == 0.1
    assert leg_ik.UNREACHABLE_MODES == ('global', 'local', 'clamp')


def test_ik_uses_the_urdf_geometry_of_both_legs(ik, model):
    for side in SIDES:
        assert ik.geometry[side] == leg_geometry.LegGeometry.from_model(model, side)
