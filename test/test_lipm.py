"""Tests of nao_walk.lipm.phase (the planner) against hand-derived values, a numeric root finder and an
ideal LIPM; the re-exported names of lipm_types, lipm_flow and lipm_alternative."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import brentq

from nao_walk.lipm import alternative as lipm_alternative
from nao_walk.lipm import exact_flow as lipm_flow
from nao_walk.lipm import types as lipm_types
from nao_walk.lipm.phase import (ComState, LipmError, LipmParams, Side, Status, StepCommand, com_at,
                           commanded_step, fit_y, flow, half_phase_s, plan_x, predict,
                           side_step_extra, solve_switch_times,
                           to_next_frame, update_from_measurement)

P = LipmParams()
K = P.k


def _numeric_switch(y0, ny0, a, k):
    """Solve eq. 8.1/8.2 (unsquared) with nested brentq: t_e(t_b) from 8.2, then 8.1 in t_b."""
    def te_of(tb):
        target = ny0 * math.sinh(k * tb)
        return brentq(lambda te: y0 * math.sinh(k * te) - target, -5.0, 5.0, xtol=1e-15)

    def g(tb):
        return y0 * math.cosh(k * te_of(tb)) - ny0 * math.cosh(k * tb) - a
    tb = brentq(g, -1.5, -1e-9, xtol=1e-15)
    return te_of(tb), tb


@pytest.mark.parametrize('y0, ny0, a', [
    (-0.035, 0.035, -0.10),    # left support, symmetric
    (0.035, -0.035, 0.10),     # right support: a and both y0 flip sign
    (-0.020, 0.035, -0.10),    # CoM came closer to the support foot (lateral push inwards)
    (-0.045, 0.030, -0.12),    # wider step, asymmetric amplitudes
    (-0.035, 0.050, -0.10),    # final phase (reversal on the midline)
])
def test_switch_times_match_brentq(y0, ny0, a):
    sw = solve_switch_times(y0, ny0, a, K)
    assert sw.status == Status.OK
    te, tb = _numeric_switch(y0, ny0, a, K)
    assert sw.t_e == pytest.approx(te, abs=1e-10)
    assert sw.next_t_b == pytest.approx(tb, abs=1e-10)
    assert sw.t_e > 0 > sw.next_t_b
    # eq. 5.11 / 5.12 hold
    assert y0 * math.cosh(K * sw.t_e) - ny0 * math.cosh(K * sw.next_t_b) == pytest.approx(a, abs=1e-12)
    assert y0 * math.sinh(K * sw.t_e) == pytest.approx(ny0 * math.sinh(K * sw.next_t_b), abs=1e-12)


def test_symmetric_switch_hand_value():
    sw = solve_switch_times(-0.035, 0.035, -0.10, K)
    assert sw.acosh_arg == pytest.approx(0.10 / 0.07)
    assert sw.t_e == pytest.approx(-sw.next_t_b) and sw.t_e == pytest.approx(0.1458, abs=1e-4)


@pytest.mark.parametrize('y0, ny0, a', [
    (-0.07, 0.035, -0.10),          # |y0| + |y0_bar| > |a|: acosh argument < 1 (outward overswing)
    (0.035, 0.035, -0.10),          # CoM on the wrong side: squared root is spurious
    (0.0, 0.035, -0.10), (-0.035, 0.035, 0.0),
    (float('nan'), 0.035, -0.1), (-0.035, float('inf'), -0.1),
])
def test_switch_times_domain_checks_flag_and_fall_back(y0, ny0, a):
    sw = solve_switch_times(y0, ny0, a, K)
    assert sw.status & Status.NO_SWITCH_SOLUTION
    assert sw.t_e == 0.0 and sw.next_t_b == 0.0


def test_fit_y_roundtrip_and_overswing():
    for side, y0 in ((Side.LEFT, -0.03), (Side.RIGHT, 0.03)):
        for t in (-0.12, 0.0, 0.09):
            y, yd = flow(y0, 0.0, K, t)
            fy0, ft, st = fit_y(y, yd, K, side, 0.008)
            assert st == Status.OK and fy0 == pytest.approx(y0) and ft == pytest.approx(t, abs=1e-12)
    # radicand negative (eq. 8.20): CoM 2 cm right of the left foot moving left at 0.3 m/s
    y0, t, st = fit_y(-0.02, 0.3, K, Side.LEFT, 0.008)
    assert st & Status.OVERSWING and y0 == -0.008
    assert 0.008 * math.cosh(K * t) == pytest.approx(0.02) and t < 0   # position matched
    y0, t, st = fit_y(0.01, 0.0, K, Side.LEFT, 0.008)                   # beyond the origin
    assert st & Status.OVERSWING and (y0, t) == (-0.008, 0.0)


def _rows_515(xp, k, t, te, ntb, x, xd, nr=0.0):
    ce, se, cb, sb = math.cosh(k * te), math.sinh(k * te), math.cosh(k * ntb), math.sinh(k * ntb)
    c, s = math.cosh(k * t), math.sinh(k * t)
    return [xp.origin + xp.x0 * c + xp.xd0 * s / k - x,
            xp.x0 * k * s + xp.xd0 * c - xd,
            xp.x0 * k * se + xp.xd0 * ce - xp.next_x0 * k * sb - xp.next_xd0 * cb,
            xp.origin + xp.x0 * ce + xp.xd0 * se / k - xp.next_x0 * cb - xp.next_xd0 * sb / k
            - xp.step - nr]


@pytest.mark.parametrize('t, x, xd, step', [(-0.1, -0.01, 0.15, 0.04), (0.02, 0.005, 0.2, 0.06),
                                            (-0.14, 0.0, 0.0, 0.0)])
def test_plan_x_closed_form_satisfies_515(t, x, xd, step):
    te, ntb = 0.1458, -0.1458
    xp = plan_x(K, t, te, ntb, x, xd, step, 0.0, P)
    assert xp.status == Status.OK
    assert xp.next_x0 == 0.0 and xp.step == step
    assert np.max(np.abs(_rows_515(xp, K, t, te, ntb, x, xd))) < 1e-12


def test_plan_x_origin_limited_recomputes_step():
    te, ntb = 0.1458, -0.1458
    # frontal push while walking in place: CoM moves backwards at 0.3 m/s
    xp = plan_x(K, 0.0, te, ntb, 0.0, -0.2, 0.0, 0.0, P)
    assert xp.status == Status.ORIGIN_LIMITED
    assert xp.origin == P.origin_x_min_m
    assert xp.step < -0.03                      # a backward step (Fig. 8.6)
    assert np.max(np.abs(_rows_515(xp, K, 0.0, te, ntb, 0.0, -0.2))) < 1e-12
    assert xp.next_x0 == 0.0                    # still centred over the next origin at t = 0


def test_plan_x_step_limited_keeps_continuity():
    te, ntb = 0.1458, -0.1458
    xp = plan_x(K, 0.0, te, ntb, 0.0, -1.0, 0.0, 0.0, P)
    assert xp.status & Status.STEP_LIMITED and xp.step == P.step_x_min_m
    assert np.max(np.abs(_rows_515(xp, K, 0.0, te, ntb, 0.0, -1.0))) < 1e-12
    assert xp.next_x0 != 0.0


def test_commanded_step_side_and_turn():
    T = P.nominal_phase_s
    s = commanded_step(P, Side.RIGHT, StepCommand(0.2, 0.05, 0.3))  # next foot is the left one
    e = side_step_extra(P, 0.05)
    assert s.x == pytest.approx(0.2 * T) and s.y == pytest.approx(0.10 + e)
    assert s.theta == pytest.approx(0.6 * T)
    # the wide step lengthens the phases it joins, so it opens wider than 2 vy T
    assert e > 2 * 0.05 * T
    assert commanded_step(P, Side.RIGHT, StepCommand(0.0, 0.05, 0.0),
                          fixed_phase=True).y == pytest.approx(0.10 + 0.1 * T)
    s = commanded_step(P, Side.LEFT, StepCommand(0.2, 0.05, 0.3))   # closing step
    assert s.y == pytest.approx(-0.10) and s.theta == 0.0
    s = commanded_step(P, Side.LEFT, StepCommand(5.0, 0.0, 0.0))
    assert s.x == P.step_x_max_m


def test_side_step_extra_walks_the_commanded_side_speed():
    for vy in (0.02, 0.05, 0.07, -0.05):
        e = side_step_extra(P, vy)
        assert e * vy > 0 and abs(e) < P.step_y_extra_max_m
        pair = 2.0 * (half_phase_s(P, P.foot_separation_m)
                      + half_phase_s(P, P.foot_separation_m + abs(e)))
        assert abs(e) / pair == pytest.approx(abs(vy), rel=1e-9)
    assert side_step_extra(P, 1.0) == P.step_y_extra_max_m        # bounded by the reach
    assert side_step_extra(P, -1.0) == -P.step_y_extra_max_m
    assert side_step_extra(P, 0.0) == 0.0


def test_the_ideal_pendulum_walks_the_commanded_side_speed():
    # ideal LIPM, planner every cycle: the mean lateral speed over whole open/close pairs
    for vy in (0.03, 0.06):
        records, samples, _ = simulate(StepCommand(0.0, vy), 18)
        assert not any(r.get('fell') for r in records)
        t = np.array([s[0] for s in samples])
        y = np.array([s[2] for s in samples])
        ends = np.cumsum([r['duration'] for r in records])
        a, b = ends[3], ends[15]          # 12 phases = 6 pairs after the start
        ia, ib = np.searchsorted(t, [a, b])
        speed = (y[ib] - y[ia]) / (t[ib] - t[ia])
        assert speed == pytest.approx(vy, rel=0.02)   # 2 vy T: 17 % short at 0.06


def simulate(cmd, n_phases, push=None, dt=0.01, params=P):
    """Ideal LIPM with the planner in the loop every cycle; switches exactly at t_e.

    ``push = (phase_index, elapsed_s, dvx, dvy)`` adds a velocity step. Returns per-phase
    records and the world trajectory samples (t, x, y, vx, vy) and prediction errors.
    """
    k = params.k
    side = Side.LEFT
    com = ComState(0.0, -params.lateral_y0_m, 0.0, 0.0)
    foot = np.zeros(2)
    yaw = 0.0
    phase = update_from_measurement(params, side, com, cmd)
    records, samples, pred_pairs = [], [], []
    t_world, elapsed, idx, pushed = 0.0, 0.0, 0, False
    pending = []

    def world(c):
        cy, sy = math.cos(yaw), math.sin(yaw)
        return (foot[0] + cy * c.x - sy * c.y, foot[1] + sy * c.x + cy * c.y,
                cy * c.vx - sy * c.vy, sy * c.vx + cy * c.vy)

    flags = Status.OK
    cycles = 0
    while idx < n_phases:
        cycles += 1
        if cycles > 100 * n_phases or not (abs(com.x) < 1.0 and abs(com.y) < 1.0):
            records.append(dict(side=side, duration=float('nan'), step=phase.step,
                                flags=flags | Status.OVERSWING, t_b=phase.t_b, t_e=phase.t_e,
                                fell=True))
            break
        if push and not pushed and idx == push[0] and elapsed >= push[1]:
            com = ComState(com.x, com.y, com.vx + push[2], com.vy + push[3])
            pushed = True
        phase = update_from_measurement(params, side, com, cmd, phase)
        flags |= phase.status
        pred, _ = predict(phase, params.dead_time_s, k)
        pending.append((t_world + params.dead_time_s, world(pred)))
        samples.append((t_world,) + world(com))
        h = dt
        rem = phase.t_e - phase.t
        r = phase.origin
        if rem < dt:
            x, vx = flow(com.x - r[0], com.vx, k, rem)
            y, vy = flow(com.y - r[1], com.vy, k, rem)
            com = ComState(r[0] + x, r[1] + y, vx, vy)
            records.append(dict(side=side, duration=elapsed + rem, step=phase.step,
                                flags=flags, t_b=phase.t_b, t_e=phase.t_e))
            flags = Status.OK
            cy, sy = math.cos(yaw), math.sin(yaw)
            foot = foot + np.array([cy * phase.step.x - sy * phase.step.y,
                                    sy * phase.step.x + cy * phase.step.y])
            yaw += phase.step.theta
            com = to_next_frame(phase.step, com)
            side, idx, elapsed, h = side.other, idx + 1, 0.0, dt - rem
            t_world += rem
            phase = update_from_measurement(params, side, com, cmd, None)
            r = phase.origin
            t_world -= rem
        x, vx = flow(com.x - r[0], com.vx, k, h)
        y, vy = flow(com.y - r[1], com.vy, k, h)
        com = ComState(r[0] + x, r[1] + y, vx, vy)
        elapsed += h
        t_world += dt
        while pending and pending[0][0] <= t_world + 1e-9:
            tp, wp = pending.pop(0)
            if abs(tp - t_world) < 1e-9:
                pred_pairs.append((wp, world(com), pushed))
    return records, np.array(samples), pred_pairs


def test_ideal_gait_20_phases_periodic_continuous_and_at_speed():
    records, s, pairs = simulate(StepCommand(0.2), 20)
    durations = np.array([r['duration'] for r in records])
    assert np.allclose(durations[2:], P.nominal_phase_s, atol=1e-6)   # periodic
    # mean speed over the settled phases (world x over time)
    t0 = sum(durations[:4])
    sel = s[:, 0] >= t0
    ts, xs = s[sel, 0], s[sel, 1]
    mean_speed = (xs[-1] - xs[0]) / (ts[-1] - ts[0])
    assert mean_speed == pytest.approx(0.2, abs=0.004)
    assert all(r['step'].x == pytest.approx(0.2 * P.nominal_phase_s) for r in records[3:])
    # continuity in the world frame: no jumps of position or velocity between 10 ms samples
    dpos = np.hypot(np.diff(s[:, 1]), np.diff(s[:, 2]))
    dvel = np.hypot(np.diff(s[:, 3]), np.diff(s[:, 4]))
    assert dpos.max() < 0.006 and dvel.max() < 0.05
    # dead-time prediction (eq. 8.22, also across switches) matches the true state 40 ms later
    err = max(math.hypot(p[0] - q[0], p[1] - q[1]) for p, q, _ in pairs)
    verr = max(math.hypot(p[2] - q[2], p[3] - q[3]) for p, q, _ in pairs[60:])
    assert err < 1e-3 and verr < 0.02
    # lateral motion stays bounded and periodic: |vy| at the switch equals the nominal
    assert not any(r['flags'] & (Status.OVERSWING | Status.NO_SWITCH_SOLUTION) for r in records)


def test_lateral_push_lengthens_phase_and_recovers():
    base, _, _ = simulate(StepCommand(0.0), 12)
    # left support, at the reversal (t = 0): push to the left, i.e. towards the support foot
    pushed, _, _ = simulate(StepCommand(0.0), 12, push=(6, P.nominal_half_phase_s, 0.0, 0.15))
    d0 = np.array([r['duration'] for r in base])
    d1 = np.array([r['duration'] for r in pushed])
    assert d1[6] > 1.3 * d0[6]                       # Fig. 8.4: the pushed phase is longer
    assert np.allclose(d1[10:], P.nominal_phase_s, rtol=0.05)   # settles back
    # outward push shortens the phase (earlier support switch)
    out, _, _ = simulate(StepCommand(0.0), 12, push=(6, P.nominal_half_phase_s, 0.0, -0.15))
    assert out[6]['duration'] < d0[6]


def test_frontal_push_makes_backward_step():
    # -0.25 m/s: with the shipped origin range [-0.008, 0.040] m the ideal pendulum recovers
    # up to about -0.28 m/s at this phase (with the earlier [-0.010, 0.045]: -0.3)
    pushed, s, _ = simulate(StepCommand(0.0), 12, push=(6, P.nominal_half_phase_s, -0.25, 0.0))
    steps = np.array([r['step'].x for r in pushed])
    assert np.allclose(steps[:6], 0.0, atol=1e-9)
    assert steps[6] < -0.03                          # Fig. 8.6: step backwards
    assert pushed[6]['flags'] & Status.ORIGIN_LIMITED
    assert abs(steps[-1]) < 0.01 and abs(s[-1, 3]) < 0.05   # comes back to walking in place


def test_predict_across_switch_uses_next_phase():
    com = ComState(0.0, -P.lateral_y0_m, 0.1, 0.0)
    ph = update_from_measurement(P, Side.LEFT, com, StepCommand(0.1))
    t_end = ph.t_e
    y_te, vy_te = flow(ph.y0, 0.0, K, t_end)
    ph_late = update_from_measurement(P, Side.LEFT, ComState(*com_at(ph, t_end - 0.01, K).__dict__.values()),
                                      StepCommand(0.1), ph)
    pred, crossed = predict(ph_late, 0.04, K)
    assert crossed
    # equals s + r_bar + x_bar(t_bar_b + 0.03)
    yb = ph_late.step.y + ph_late.next_y0 * math.cosh(K * (ph_late.next_t_b + 0.03))
    assert pred.y == pytest.approx(yb, abs=1e-9)
    assert abs(pred.y - (ph.origin[1] + y_te)) < abs(vy_te) * 0.04 + 1e-3


@pytest.mark.parametrize('side, wz', [(Side.LEFT, -0.8), (Side.RIGHT, 0.8), (Side.RIGHT, 0.4)])
def test_prediction_is_continuous_at_the_switch_of_a_turning_step(side, wz):
    """The planned next phase starts where this one ends, also for a rotated step: the CoM
    target (dead-time prediction) does not jump when its horizon crosses t_e (it jumped
    2 cm when the planned next phase was rotated by s_theta)."""
    y = -float(side) * P.lateral_y0_m
    ph = update_from_measurement(P, side, ComState(0.01, y, 0.1, 0.0), StepCommand(0.2, 0.0, wz))
    assert abs(ph.step.theta) > 0.1
    before, crossed_before = predict(replace(ph, t=ph.t_e - 0.04 - 1e-6), 0.04, K)
    after, crossed_after = predict(replace(ph, t=ph.t_e - 0.04 + 1e-6), 0.04, K)
    assert not crossed_before and crossed_after
    assert (after.x, after.y) == pytest.approx((before.x, before.y), abs=1e-5)
    assert (after.vx, after.vy) == pytest.approx((before.vx, before.vy), abs=1e-4)


def test_to_next_frame_rotation():
    c = to_next_frame(type('S', (), {'x': 0.1, 'y': 0.1, 'theta': math.pi / 2})(),
                      ComState(0.1, 0.2, 1.0, 0.0))
    assert (c.x, c.y, c.vx, c.vy) == pytest.approx((0.1, 0.0, 0.0, -1.0))


def test_bad_inputs():
    ph = update_from_measurement(P, Side.LEFT, ComState(0.0, -0.035, 0.0, 0.0), StepCommand())
    bad = update_from_measurement(P, Side.LEFT, ComState(float('nan'), 0, 0, 0), StepCommand(), ph)
    assert bad.status & Status.BAD_INPUT and bad.t_e == ph.t_e
    for absurd in (ComState(0.0, -1e306, 0.0, 1e306), ComState(7.0, 0.0, 0.0, 0.0),
                   ComState(0.0, 0.0, 0.0, 60.0)):
        st = update_from_measurement(P, Side.LEFT, absurd, StepCommand(), ph).status
        assert st & Status.BAD_INPUT
    assert flow(1.0, 0.0, K, 1e6)[0] > 1e300        # clipped, no OverflowError
    first = update_from_measurement(P, Side.RIGHT, ComState(0, float('inf'), 0, 0), StepCommand())
    assert math.isfinite(first.t_e) and first.side == Side.RIGHT
    with pytest.raises(LipmError):
        LipmParams(com_height_m=-1.0)
    with pytest.raises(LipmError):
        LipmParams(lateral_y0_m=0.06)
    with pytest.raises(LipmError):
        LipmParams(dead_time_s=float('nan'))
    # an outward push that leaves no switch solution widens the step instead of failing
    wide = update_from_measurement(P, Side.LEFT, ComState(0.0, -0.07, 0.0, 0.0), StepCommand())
    assert wide.status & Status.STEP_WIDENED and wide.step.y < -P.foot_separation_m
    assert wide.t_e > 0


def test_lateral_ankle_strategy_shifts_origin_outwards():
    # left support, CoM 5 cm right of the foot moving left at 0.37 m/s: overswing for r_y = 0
    com = ComState(0.0, -0.05, 0.0, 0.37)
    thesis = update_from_measurement(LipmParams(origin_y_outward_max_m=0.0), Side.LEFT, com,
                                     StepCommand())
    assert thesis.status & Status.OVERSWING and thesis.origin[1] == 0.0
    ph = update_from_measurement(P, Side.LEFT, com, StepCommand())
    need = math.sqrt(P.min_lateral_y0_m ** 2 + (0.37 / K) ** 2)
    assert ph.origin[1] == pytest.approx(-0.05 + need)          # outwards (+y for the left foot)
    assert 0 < ph.origin[1] <= P.origin_y_outward_max_m
    assert not ph.status & Status.OVERSWING and ph.y0 == pytest.approx(-P.min_lateral_y0_m)
    # ideal model: an inward push right after the switch is survived only with the shift
    push = (6, 0.0, 0.0, 0.15)
    rec, s, _ = simulate(StepCommand(0.0), 12, push=push)
    assert not any(r['flags'] & Status.NO_SWITCH_SOLUTION for r in rec)
    assert np.allclose([r['duration'] for r in rec[-3:]], P.nominal_phase_s, rtol=0.05)
    rec0, s0, _ = simulate(StepCommand(0.0), 12, push=push,
                           params=LipmParams(origin_y_outward_max_m=0.0))
    assert any(r['flags'] & Status.OVERSWING for r in rec0[6:])
    assert rec0[-1].get('fell') and not rec[-1].get('fell')


def test_package_exports_every_public_name_of_its_modules():
    """``from nao_walk.lipm import X`` works for the public names of types, flow and 8.4."""
    import nao_walk.lipm as package
    moved = {lipm_types: ('LipmError', 'Side', 'Status', 'LipmParams', 'ComState', 'Step',
                          'StepCommand', 'SwitchTimes', 'XPlan', 'PendulumPhase'),
             lipm_flow: ('flow', 'zmp'),
             lipm_alternative: ('fit_x_window', 'alternative_step', 'plan_x_alternative',
                                'AlternativeXEstimator')}
    for module, names in moved.items():
        for name in names:
            assert getattr(package, name) is getattr(module, name), name
            assert name in package.__all__, name
    assert all(hasattr(package, name) for name in package.__all__)
