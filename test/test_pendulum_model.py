"""PendulumModel (the lipm_model node's core) with an ideal LIPM plant in the loop: idle, start,
in-place and forward walking, prediction, open loop, stopping, frames, bad input, options."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from nao_walk.lipm import phase as lipm
from nao_walk.lipm.phase import ComState, LipmParams, Side, Status, Step, StepCommand
from nao_walk.lipm.pendulum_model import (GaitCommand, GaitMode, PendulumModel, PendulumModelError,
                                     PendulumModelParams, PendulumOutput, inverse_step)

DT = 0.01
LP = LipmParams()
# the thesis' phase rule (lateral amplitude sets the phase); the shipped config sets the phase
# duration as a parameter instead, tested in test_phase_duration_* below
THESIS = PendulumModelParams(phase_duration_s=0.0, phase_shorten_s_per_mps=0.0,
                             cadence_ratio_max=1.0)
K = LP.k
# CoM right of the left sole, moving towards it (before the lateral reversal: t < 0)
START_LEFT = ComState(0.0, -0.05, 0.0, 0.1)


def _cmd(mode=GaitMode.WALK, vx=0.0, support=Side.LEFT, other=None, final_allowed=False):
    if other is None:
        other = Step(0.0, -float(support) * LP.foot_separation_m, 0.0)
    return GaitCommand(mode=mode, command=StepCommand(vx), support=support, other_sole=other,
                       final_allowed=final_allowed)


def _max_diff(a: ComState, b: ComState) -> float:
    return max(abs(a.x - b.x), abs(a.y - b.y), abs(a.vx - b.vx), abs(a.vy - b.vy))


class IdealPlant:
    """CoM in the model's support-foot frame, integrated exactly (lipm.flow) about the model's
    origin; at a model switch the state is re-framed with the completed step."""

    def __init__(self, com: ComState, side: Side = Side.LEFT) -> None:
        self.com = com
        self.other = Step(0.0, -float(side) * LP.foot_separation_m, 0.0)  # other sole pose
        self.foot_x = 0.0                                               # world x of support sole

    def apply(self, out: PendulumOutput) -> None:
        if out.switched:
            self.com = lipm.to_next_frame(out.last_step, self.com)
            self.other = inverse_step(out.last_step)
            self.foot_x += out.last_step.x      # straight walking only (theta = 0)
        if out.active:
            ox, oy = out.origin
            x, vx = lipm.flow(self.com.x - ox, self.com.vx, K, DT)
            y, vy = lipm.flow(self.com.y - oy, self.com.vy, K, DT)
            self.com = ComState(ox + x, oy + y, vx, vy)


def _run(model, plant, n_cycles, command_at, t0=0.0):
    """Closed loop; ``command_at(n, plant, last_output)`` gives the GaitCommand of cycle n.
    Returns [(output, measured plant state, world CoM x)]."""
    log, last = [], None
    for n in range(n_cycles):
        cmd = command_at(n, plant, last)
        com = plant.com
        last = model.update(t0 + n * DT, com, None, cmd)
        log.append((last, com, plant.foot_x + com.x))
        plant.apply(last)
    return log


# --- idle and start ----------------------------------------------------------------------------

@pytest.mark.parametrize('support', [Side.LEFT, Side.RIGHT])
def test_idle_is_inactive_and_follows_command_support(support):
    m = PendulumModel(options=THESIS)
    com = ComState(0.01, -float(support) * 0.05, 0.0, 0.0)
    for n in range(5):
        out = m.update(n * DT, com, support, _cmd(GaitMode.IDLE, 0.2, support))
        assert not out.active and out.side == support and m.side == support
        assert m.phase is None
        assert (out.t_b, out.t_e, out.phase_time, out.elapsed_s) == (0.0, 0.0, 0.0, 0.0)
        assert out.step == Step(0.0, 0.0, 0.0) and out.origin == (0.0, 0.0)
        assert out.closed_loop and out.measured == com
        assert not (out.switched or out.final_phase or out.stood) and out.last_step is None
    # no measurement while idle: still inactive, flagged open loop, rest state reported
    out = m.update(0.05, None, None, _cmd(GaitMode.IDLE, 0.0, support.other))
    assert not out.active and out.side == support.other and not out.closed_loop
    assert out.measured == ComState(0.0, 0.0, 0.0, 0.0)


def test_stop_while_idle_does_not_start_a_phase():
    m = PendulumModel(options=THESIS)
    for n in range(3):
        out = m.update(n * DT, START_LEFT, Side.LEFT,
                       _cmd(GaitMode.STOP, 0.0, Side.RIGHT, final_allowed=True))
        assert not out.active and m.phase is None


@pytest.mark.parametrize('support', [Side.LEFT, Side.RIGHT])
def test_walk_in_place_from_idle_begins_phase_on_command_support(support):
    m = PendulumModel(options=THESIS)
    s = float(support)
    com = ComState(0.0, -s * 0.05, 0.0, s * 0.1)   # moving towards the support sole
    m.update(0.99, com, support, _cmd(GaitMode.IDLE, 0.0, support))
    out = m.update(1.0, com, support, _cmd(GaitMode.WALK, 0.0, support))
    assert out.active and out.side == support and out.phase is not None
    assert out.t_b < 0.0 < out.t_e
    assert out.phase_time == pytest.approx(out.t_b)      # the phase begins now
    assert out.elapsed_s == 0.0 and out.closed_loop and not out.switched
    # fit of eq. 8.20/8.21: y0 = -side sqrt(y^2 - y'^2/k^2), t = asinh(y'/(k y0))/k
    y0 = -s * math.sqrt(0.05 ** 2 - 0.1 ** 2 / K ** 2)
    assert out.phase.y0 == pytest.approx(y0, abs=1e-12)
    assert out.phase_time == pytest.approx(math.asinh(s * 0.1 / (K * y0)) / K, abs=1e-12)
    # in place: no sagittal step, next sole one foot separation to the other side
    assert out.step.x == pytest.approx(0.0, abs=1e-12)
    assert out.step.y == pytest.approx(-s * LP.foot_separation_m, abs=1e-12)
    assert out.step.theta == 0.0
    assert out.status == Status.OK
    # the model state now is the measurement
    assert _max_diff(out.model_now, com) < 1e-12


def test_walk_from_a_resting_com_starts_at_the_reversal():
    m = PendulumModel(options=THESIS)
    com = ComState(0.0, -0.05, 0.0, 0.0)
    out = m.update(0.0, com, Side.LEFT, _cmd())
    assert out.active and out.t_b == 0.0 and out.phase_time == 0.0     # t_b = min(t, 0)
    # eq. 8.7/8.8 by hand: y0 = -0.05, next y0 = +0.035, a = -0.1
    y0, ny0, a = -0.05, LP.lateral_y0_m, -LP.foot_separation_m
    next_t_b = -math.acosh((y0 ** 2 - a ** 2 - ny0 ** 2) / (2 * a * ny0)) / K
    t_e = math.asinh(ny0 * math.sinh(K * next_t_b) / y0) / K
    assert out.t_e == pytest.approx(t_e, abs=1e-12) and out.t_e > 0.05
    assert out.phase.next_t_b == pytest.approx(next_t_b, abs=1e-12)


def _phase_s(vx: float) -> float:
    """Phase duration [s] at forward speed ``vx``: |y0| grows with speed (lateral_y0_gain_s),
    then eq. 8.7 for the symmetric gait."""
    mp = PendulumModelParams()
    y0 = min(LP.lateral_y0_m + mp.lateral_y0_gain_s * abs(vx), mp.lateral_y0_max_m)
    return 2 * math.acosh(LP.foot_separation_m / (2 * y0)) / LP.k


def test_walk_without_measurement_starts_on_the_nominal_orbit():
    m = PendulumModel(options=THESIS)
    out = m.update(0.0, None, None, _cmd(support=Side.RIGHT))
    assert out.active and out.side == Side.RIGHT and not out.closed_loop
    assert out.phase.y0 == pytest.approx(LP.lateral_y0_m, abs=1e-12)
    # nominal symmetric phase from the reversal: t_e = half the nominal phase
    assert out.t_e == pytest.approx(LP.nominal_half_phase_s, abs=1e-9)


def test_forward_command_plans_step_of_speed_times_phase():
    m = PendulumModel(options=THESIS)
    out = m.update(0.0, ComState(0.0, -0.05, 0.1, 0.1), Side.LEFT, _cmd(vx=0.1))
    assert out.active and out.t_b < 0.0 < out.t_e
    # s_x = v T (0.029 m), origin clipped to the foot region from this start: within 10 %
    assert out.step.x == pytest.approx(0.1 * _phase_s(0.1), rel=0.1)
    assert LP.origin_x_min_m <= out.origin[0] <= LP.origin_x_max_m


# --- ideal plant in the loop ----------------------------------------------------------------

def test_walk_in_place_alternates_with_nominal_phase_durations():
    m = PendulumModel(options=THESIS)
    plant = IdealPlant(START_LEFT)
    log = _run(m, plant, 600, lambda n, p, o: _cmd(other=p.other))
    outs = [o for o, _, _ in log]
    assert all(o.active and o.closed_loop for o in outs)
    sw = [n for n, o in enumerate(outs) if o.switched]
    assert len(sw) >= 18                                       # ~0.29 s phases for 6 s
    sides = [int(outs[n].side) for n in sw]
    assert sides[0] == int(Side.RIGHT)
    assert all(a == -b for a, b in zip(sides, sides[1:]))      # strict alternation
    # the completed step is the in-place step; the new phase starts before its reversal
    for n in sw:
        o = outs[n]
        assert o.last_step.x == pytest.approx(0.0, abs=1e-9)
        assert o.last_step.y == pytest.approx(float(o.side) * LP.foot_separation_m, abs=1e-12)
        assert o.t_b < 0.0 < o.t_e and o.phase_time == o.t_b
    # phase durations. The switch happens on the 10 ms grid (+-5 ms off t_e), which changes the
    # next phase's lateral amplitude: measured deviations reach ~0.03 s, so 0.035 s here; the
    # mean stays on the nominal duration.
    intervals = np.diff(sw) * DT
    assert abs(intervals.mean() - LP.nominal_phase_s) < 0.01
    assert np.all(np.abs(intervals - LP.nominal_phase_s) < 0.035)
    phase_len = np.array([outs[n - 1].t_e - outs[n - 1].t_b for n in sw[1:]])
    assert np.all(np.abs(phase_len - LP.nominal_phase_s) < 0.035)
    # in place the CoM stays between the feet: never over a sole, no forward drift
    for o, com, _ in log:
        assert 0.01 < -float(o.side) * com.y < LP.foot_separation_m - 0.01 or o.switched
        assert abs(com.x) < 1e-9
    assert not any(o.status & (Status.OVERSWING | Status.NO_SWITCH_SOLUTION) for o in outs)


@pytest.mark.parametrize('vx', [0.0, 0.1])
def test_prediction_is_the_model_dead_time_ahead_and_the_plant_follows_it(vx):
    m = PendulumModel(options=THESIS)
    plant = IdealPlant(START_LEFT)
    log = _run(m, plant, 400, lambda n, p, o: _cmd(vx=vx, other=p.other))
    n_checked = 0
    ahead = int(round(LP.dead_time_s / DT))
    for n, (o, com, _) in enumerate(log[:-ahead]):
        assert _max_diff(o.model_now, o.measured if not o.switched else
                         lipm.to_next_frame(o.last_step, o.measured)) < 1e-12
        if o.phase_time + LP.dead_time_s > o.t_e:
            pred, crossed = lipm.predict(o.phase, LP.dead_time_s, K)
            assert crossed and _max_diff(o.prediction, pred) < 1e-15
            continue
        assert _max_diff(o.prediction,
                         lipm.com_at(o.phase, o.phase_time + LP.dead_time_s, K)) < 1e-15
        # no switch before then: the ideal plant is where the model said, dead time later
        if not any(log[j][0].switched for j in range(n + 1, n + ahead + 1)):
            assert _max_diff(log[n + ahead][1], o.prediction) < 1e-9
            n_checked += 1
    assert n_checked > 200


def test_forward_walk_reaches_commanded_speed():
    m = PendulumModel(options=THESIS)
    plant = IdealPlant(ComState(0.0, -0.05, 0.1, 0.1))
    log = _run(m, plant, 600, lambda n, p, o: _cmd(vx=0.1, other=p.other))
    x = np.array([w for _, _, w in log])
    assert (x[-1] - x[200]) / ((len(x) - 1 - 200) * DT) == pytest.approx(0.1, rel=0.05)
    last = log[-1][0]
    assert last.step.x == pytest.approx(0.1 * _phase_s(0.1), abs=1e-6)


def test_open_loop_advances_the_phase_by_dt():
    m = PendulumModel(options=THESIS)
    o = m.update(0.0, START_LEFT, Side.LEFT, _cmd())
    prev = o
    for n in range(1, 6):
        out = m.update(n * DT, None, None, _cmd())
        assert out.active and not out.closed_loop and not out.switched
        assert out.phase_time - prev.phase_time == pytest.approx(DT, abs=1e-12)
        assert out.elapsed_s == pytest.approx(n * DT, abs=1e-12)
        # the measurement used is the model's own state dt later
        assert _max_diff(out.measured, lipm.com_at(prev.phase, prev.phase_time + DT, K)) < 1e-12
        assert out.t_b == pytest.approx(o.t_b, abs=1e-12)
        prev = out
    # back to a measurement: closed loop again
    out = m.update(6 * DT, START_LEFT, Side.LEFT, _cmd())
    assert out.closed_loop and out.measured == START_LEFT


def test_open_loop_keeps_walking_in_place():
    m = PendulumModel(options=THESIS)
    m.update(0.0, START_LEFT, Side.LEFT, _cmd())
    outs = [m.update(n * DT, None, None, _cmd()) for n in range(1, 301)]
    assert all(o.active and not o.closed_loop for o in outs)
    sides = [int(o.side) for o in outs if o.switched]
    assert len(sides) >= 9 and all(a == -b for a, b in zip(sides, sides[1:]))


@pytest.mark.parametrize('bad', [
    ComState(math.nan, -0.05, 0.0, 0.0), ComState(0.0, math.inf, 0.0, 0.0),
    ComState(1e6, -0.05, 0.0, 0.0), ComState(0.0, -0.05, 0.0, -1e6)])
def test_implausible_com_is_treated_as_no_measurement(bad):
    m = PendulumModel(options=THESIS)
    o0 = m.update(0.0, START_LEFT, Side.LEFT, _cmd())
    out = m.update(DT, bad, Side.LEFT, _cmd())
    assert out.active and not out.closed_loop
    assert _max_diff(out.measured, lipm.com_at(o0.phase, o0.phase_time + DT, K)) < 1e-12
    assert all(math.isfinite(v) for v in (out.phase_time, out.t_e, out.prediction.x,
                                           out.prediction.y, out.step.x, out.step.y))
    # idle with a bad state: inactive, open loop, no exception
    out = m.update(2 * DT, bad, Side.LEFT, _cmd(GaitMode.IDLE))
    assert not out.active and not out.closed_loop
    # starting a walk from a bad state: nominal start (as without a measurement)
    out = m.update(3 * DT, bad, Side.LEFT, _cmd())
    assert out.active and not out.closed_loop
    assert out.phase.y0 == pytest.approx(-LP.lateral_y0_m, abs=1e-12)


def test_non_finite_time_does_not_raise_and_keeps_the_clock():
    m = PendulumModel(options=THESIS)
    m.update(0.0, START_LEFT, Side.LEFT, _cmd())
    out = m.update(math.nan, START_LEFT, Side.LEFT, _cmd())     # dt = 0, previous time kept
    assert out.active and math.isfinite(out.phase_time) and out.elapsed_s == 0.0
    nxt = m.update(DT, None, None, _cmd())                      # dt from t = 0.0
    assert nxt.phase_time - out.phase_time == pytest.approx(DT, abs=1e-12)
    assert nxt.elapsed_s == pytest.approx(DT, abs=1e-12)
    # a clock jump advances the model by at most 0.1 s
    m = PendulumModel(options=THESIS)
    o = m.update(0.0, ComState(0.0, -0.06, 0.0, 0.25), Side.LEFT, _cmd())   # t = -0.134
    far = m.update(5.0, None, None, _cmd())
    assert not far.switched and far.elapsed_s == pytest.approx(0.1, abs=1e-12)
    assert far.phase_time - o.phase_time == pytest.approx(0.1, abs=1e-12)


def test_com_in_other_sole_frame_is_transformed_with_other_sole():
    other = Step(0.015, -0.105, 0.12)
    cmd = _cmd(other=other)
    com_left = ComState(0.004, -0.047, 0.05, 0.12)
    # the same physical state in the ground frame of the sole at ``other``
    com_right = lipm.to_next_frame(other, com_left)
    assert _max_diff(com_right, com_left) > 0.01
    a, b = PendulumModel(options=THESIS), PendulumModel(options=THESIS)
    a.update(0.0, START_LEFT, Side.LEFT, cmd)
    b.update(0.0, START_LEFT, Side.LEFT, cmd)
    oa = a.update(DT, com_left, Side.LEFT, cmd)
    ob = b.update(DT, com_right, Side.RIGHT, cmd)
    assert _max_diff(oa.measured, com_left) == 0.0
    assert _max_diff(ob.measured, com_left) < 1e-12
    assert ob.phase_time == pytest.approx(oa.phase_time, abs=1e-12)
    assert ob.t_e == pytest.approx(oa.t_e, abs=1e-12)
    assert _max_diff(ob.prediction, oa.prediction) < 1e-12
    assert ob.origin == pytest.approx(oa.origin, abs=1e-12)
    # com_side None means: already in the model's frame
    c = PendulumModel(options=THESIS)
    c.update(0.0, START_LEFT, Side.LEFT, cmd)
    assert c.update(DT, com_left, None, cmd).measured == com_left


def _stop_run(v0, stop_at, n_cycles, plant_cls=None):
    """Walk at ``v0``, from cycle ``stop_at`` STOP with the command ramped to zero (as the
    engine does) and ``final_allowed`` once it is zero."""
    m = PendulumModel(options=THESIS)
    plant = (plant_cls or IdealPlant)(ComState(0.0, -0.05, v0, 0.1))

    def command(n, p, last):
        if n < stop_at:
            return _cmd(vx=v0, other=p.other)
        v = max(0.0, v0 - (n - stop_at) * 0.002)
        return _cmd(GaitMode.STOP, v, other=p.other, final_allowed=v == 0.0)

    log = _run(m, plant, n_cycles, command)
    return m, plant, log


@pytest.mark.parametrize('v0, stop_at', [(0.1, 300), (0.0, 200), (0.1, 227)])
def test_stop_plans_final_phase_then_stands_and_goes_idle(v0, stop_at):
    m, plant, log = _stop_run(v0, stop_at, stop_at + 200)
    outs = [o for o, _, _ in log]
    assert all(o.active for o in outs[:stop_at])
    # first cycle where the stop is allowed and the planned step is short
    first = next(n for n in range(stop_at, len(outs))
                 if v0 - (n - stop_at) * 0.002 <= 0.0
                 and abs(outs[n - 1].step.x) < m.opt.final_step_max_m)
    assert outs[first - 1].active and not outs[first - 1].final_phase
    stood = [n for n, o in enumerate(outs) if o.stood]
    assert len(stood) == 1
    n_stood = stood[0]
    fin = [n for n, o in enumerate(outs) if o.final_phase and o.active]
    assert fin and fin[0] >= first
    switches = [n for n in range(first, fin[0] + 1) if outs[n].switched]
    assert 1 <= len(switches) <= 2 and outs[fin[0]].switched
    # final phase: the swing foot stays down, the step is (about) where the old support sole is
    f0 = outs[fin[0]]
    down = inverse_step(f0.last_step)
    assert f0.step.x == pytest.approx(down.x, abs=1e-12)
    assert f0.step.y == pytest.approx(down.y, abs=1e-12)
    assert all(outs[n].final_phase and not outs[n].switched for n in range(fin[0] + 1, n_stood + 1))
    assert n_stood - fin[0] < LP.nominal_phase_s / DT
    # stood: inactive, final phase flagged, CoM at rest on the midline between the feet
    s = outs[n_stood]
    assert s.stood and s.final_phase and not s.active and s.phase_time >= 0.0
    com = log[n_stood][1]
    assert abs(com.vy) < 0.02 and abs(com.vx) < 0.01
    assert com.y == pytest.approx(down.y / 2, abs=0.002)
    # afterwards idle (STOP without a phase does not restart), no more switches
    for o in outs[n_stood + 1:]:
        assert not o.active and not o.stood and not o.switched and not o.final_phase
        assert o.side == s.side
    assert m.phase is None and len(outs) - n_stood > 20


def test_final_phase_step_is_exactly_the_sole_that_stays_down():
    # walking in place, STOP from cycle 255: the final phase begins with the CoM just past
    # the midline, eq. 8.7 to a rest on the midline has no root and the step gets widened
    m, plant, log = _stop_run(0.0, 255, 320)
    fin = [o for o, _, _ in log if o.final_phase and o.active]
    assert fin
    down = inverse_step(fin[0].last_step)
    assert (down.x, down.y) == pytest.approx((0.0, -LP.foot_separation_m), abs=1e-12)
    # the plan may assume a wider stance (STEP_WIDENED: the rest point moves), the reported
    # step stays the sole that stays down
    assert any(o.status & Status.STEP_WIDENED for o in fin)
    for o in fin:
        assert (o.step.x, o.step.y, o.step.theta) == pytest.approx(
            (down.x, down.y, down.theta), abs=1e-9)


class FrozenInFinalPlant(IdealPlant):
    """Ideal plant whose CoM stops moving once the final phase begins (held off the midline)."""

    def apply(self, out):
        if out.final_phase:
            if out.switched:
                self.com = lipm.to_next_frame(out.last_step, self.com)
                self.other = inverse_step(out.last_step)
            return
        super().apply(out)


def test_final_phase_timeout_stands_anyway():
    m, plant, log = _stop_run(0.0, 200, 300, FrozenInFinalPlant)
    outs = [o for o, _, _ in log]
    fin = next(n for n, o in enumerate(outs) if o.final_phase)
    stood = [n for n, o in enumerate(outs) if o.stood]
    assert len(stood) == 1
    held = outs[fin + 1:stood[0]]
    assert held and all(o.active and o.phase_time < 0.0 for o in held)   # never reversed
    limit = m.opt.final_timeout_phases * LP.nominal_phase_s
    s = outs[stood[0]]
    assert s.elapsed_s > limit and s.elapsed_s - DT <= limit + 1e-9
    assert not s.active and s.phase_time == 0.0
    assert all(not o.active for o in outs[stood[0] + 1:])


# --- options and helpers ------------------------------------------------------------------------

@pytest.mark.parametrize('name', ['lateral_y0_gain_s', 'lateral_y0_max_m', 'phase_duration_s',
                                  'phase_shorten_s_per_mps', 'phase_duration_min_s',
                                  'final_step_max_m',
                                  'final_timeout_phases', 'alternative_speed_gain',
                                  'open_loop_after_s'])
@pytest.mark.parametrize('value', [-1e-3, math.nan, math.inf])
def test_params_reject_negative_and_non_finite(name, value):
    with pytest.raises(PendulumModelError):
        PendulumModelParams(**{name: value})
    PendulumModelParams(**{name: 0.0})    # zero is allowed


def test_params_window_and_error_type():
    with pytest.raises(PendulumModelError):
        PendulumModelParams(alternative_window=1)
    with pytest.raises(ValueError):
        PendulumModelParams(alternative_window=0)
    assert PendulumModelParams(alternative_window=2).alternative_window == 2


def test_planning_params_grow_lateral_amplitude_with_speed():
    m = PendulumModel(options=PendulumModelParams(lateral_y0_gain_s=0.035, lateral_y0_max_m=0.048,
                                                  phase_duration_s=0.0, phase_duration_min_s=0.0))
    assert m.planning_params(StepCommand(0.0)) is m.lp
    assert m.planning_params(StepCommand(0.2)).lateral_y0_m == pytest.approx(0.042, abs=1e-9)
    assert m.planning_params(StepCommand(-0.2)).lateral_y0_m == pytest.approx(0.042, abs=1e-9)
    assert m.planning_params(StepCommand(1.0)).lateral_y0_m == pytest.approx(0.048, abs=1e-9)


def test_lateral_rule_never_makes_the_phase_shorter_than_the_bound():
    # 0.035 + 0.035 * 0.4 = 0.049 m alone would give a 0.09 s phase
    m = PendulumModel(options=PendulumModelParams(lateral_y0_gain_s=0.035, lateral_y0_max_m=0.048,
                                                  phase_duration_s=0.0, phase_duration_min_s=0.2))
    assert m.planning_params(StepCommand(0.4)).nominal_phase_s == pytest.approx(0.2, abs=1e-4)
    assert m.planning_params(StepCommand(0.0)).nominal_phase_s == pytest.approx(
        LP.nominal_phase_s, abs=1e-9)


@pytest.mark.parametrize('phase_s, shorten, vx, expected', [
    (0.25, 0.0, 0.0, 0.25), (0.25, 0.0, 0.4, 0.25), (0.3, 0.2, 0.4, 0.22), (0.3, 0.2, -0.3, 0.24),
    (0.3, 1.0, 0.4, 0.2)])
def test_phase_duration_is_a_parameter_shortened_with_speed_to_the_bound(phase_s, shorten, vx,
                                                                          expected):
    m = PendulumModel(options=PendulumModelParams(phase_duration_s=phase_s,
                                                  phase_shorten_s_per_mps=shorten,
                                                  phase_duration_min_s=0.2))
    lp = m.planning_params(StepCommand(vx))
    # |y0| is kept to 10 um (the planning parameters are cached per value): 0.1 ms of phase
    assert lp.nominal_phase_s == pytest.approx(expected, abs=1e-4)
    # the commanded step follows the phase: s_x = v T
    step = lipm.commanded_step(lp, Side.LEFT, StepCommand(vx))
    assert step.x == pytest.approx(vx * expected, abs=1e-4)


def test_walk_with_a_set_phase_duration_switches_at_that_period():
    m = PendulumModel(options=PendulumModelParams(phase_duration_s=0.24))
    plant = IdealPlant(START_LEFT)
    log = _run(m, plant, 400, lambda n, p, o: _cmd(other=p.other))
    sw = [n for n, (o, _, _) in enumerate(log) if o.switched]
    intervals = np.diff(sw[1:]) * DT
    assert abs(intervals.mean() - 0.24) < 0.01


@pytest.mark.parametrize('step', [Step(0.0, -0.1, 0.0), Step(0.03, 0.1, 0.2),
                                  Step(-0.05, 0.12, -0.35), Step(1.3, -2.7, 3.0)])
def test_inverse_step_is_an_involution_and_inverts_frames(step):
    inv = inverse_step(step)
    back = inverse_step(inv)
    assert abs(back.x - step.x) < 1e-12 and abs(back.y - step.y) < 1e-12
    assert abs(back.theta - step.theta) < 1e-12
    # a point expressed in the frame at ``step`` and back with the inverse is unchanged
    p = ComState(0.02, -0.04, 0.3, -0.1)
    q = lipm.to_next_frame(inv, lipm.to_next_frame(step, p))
    assert _max_diff(p, q) < 1e-12
    # the current sole's origin seen from the sole at ``step``
    o = lipm.to_next_frame(step, ComState(0.0, 0.0, 0.0, 0.0))
    assert (o.x, o.y) == pytest.approx((inv.x, inv.y), abs=1e-12)


# --- support switch on measured load transfer ---------------------------------------------

def _load_model(**kw) -> PendulumModel:
    from dataclasses import replace
    opt = replace(PendulumModelParams(), switch_on_load=True, **kw)
    return PendulumModel(LP, opt)


def _walk_with_load(model, load_at, n_cycles=60):
    """In-place walk on an ideal plant; ``load_at(elapsed_s, output)`` gives the FootLoad of a
    cycle. Returns the outputs up to and including the first switch."""
    from nao_walk.lipm.pendulum_model import FootLoad
    plant = IdealPlant(START_LEFT)
    outs, out = [], None
    for n in range(n_cycles):
        elapsed = model.elapsed if model.phase is not None else 0.0
        load = load_at(elapsed, out) if out is not None else FootLoad(0.0, 0.0)
        out = model.update(n * DT, plant.com, Side.LEFT, _cmd(), load)
        outs.append(out)
        if out.switched:
            return outs
        plant.apply(out)
    return outs


def test_load_switch_waits_past_t_e_until_the_new_foot_carries_the_weight():
    from nao_walk.lipm.pendulum_model import FootLoad
    clock = _walk_with_load(PendulumModel(LP), lambda e, o: FootLoad(0.0, 0.0))
    t_clock = len(clock) * DT           # model-time switch (option off)
    late = t_clock + 0.05

    loaded = _walk_with_load(_load_model(max_overtime_s=0.5),
                             lambda e, o: FootLoad(0.9, 80.0) if e >= late - 1e-9 else FootLoad(0.1, 2.0))
    assert loaded[-1].switched
    assert len(loaded) * DT == pytest.approx(late + DT, abs=1.5 * DT)
    waiting = [o for o in loaded if o.overtime_s > 0]
    assert waiting and max(o.overtime_s for o in waiting) >= 0.04


def test_load_switch_gives_up_waiting_after_the_overtime_cap():
    from nao_walk.lipm.pendulum_model import FootLoad
    clock = _walk_with_load(PendulumModel(LP), lambda e, o: FootLoad(0.0, 0.0))
    capped = _walk_with_load(_load_model(max_overtime_s=0.08),
                             lambda e, o: FootLoad(0.0, 0.0))
    assert capped[-1].switched
    extra = (len(capped) - len(clock)) * DT
    assert 0.06 <= extra <= 0.11


def test_early_touchdown_does_not_switch_before_the_minimum_phase():
    from nao_walk.lipm.pendulum_model import FootLoad
    clock = _walk_with_load(PendulumModel(LP), lambda e, o: FootLoad(0.0, 0.0))
    planned = len(clock) * DT
    outs = _walk_with_load(_load_model(min_phase_fraction=0.5),
                           lambda e, o: FootLoad(0.9, 80.0))     # loaded from the start
    assert outs[-1].switched
    switch_elapsed = len(outs) * DT
    assert 0.5 * planned - 2 * DT <= switch_elapsed < planned - 2 * DT
    # the completed step is where the swing sole is (the command's other sole), not the plan
    assert outs[-1].last_step == _cmd().other_sole


def test_a_plain_weight_share_below_the_threshold_does_not_switch_early():
    """The old swing foot touching with little weight (share 0.3) is no switch."""
    from nao_walk.lipm.pendulum_model import FootLoad
    clock = _walk_with_load(PendulumModel(LP), lambda e, o: FootLoad(0.0, 0.0))
    outs = _walk_with_load(_load_model(max_overtime_s=0.05), lambda e, o: FootLoad(0.3, 40.0))
    assert len(outs) >= len(clock)
    assert outs[-1].swing_contact


# --- cadence ----------------------------------------------------------------------------------

def _walk_with_durations(model: PendulumModel, durations: tuple[float, ...], vx: float, wz: float):
    """Replan once after phases of the given durations ended (set as the model records them)."""
    moving = ComState(-0.01, -0.05, 0.1, 0.1)      # walking at the command's speed
    model.update(0.0, moving, Side.LEFT, _cmd(vx=vx))
    model.phase_durations = durations
    cmd = GaitCommand(mode=GaitMode.WALK, command=StepCommand(vx, 0.0, wz), support=Side.LEFT,
                      other_sole=Step(0.0, -LP.foot_separation_m, 0.0))
    return model.update(DT, moving, Side.LEFT, cmd)


@pytest.mark.parametrize('scale, expected', [(1.1, 1.1), (0.9, 0.9), (1.6, 1.25), (0.5, 0.8)])
def test_step_and_turn_follow_the_measured_cadence_within_the_bound(scale, expected):
    # after phases that ran `scale` x the nominal phase the model plans what the thesis model
    # plans for the command with v_x and w_z scaled by the bounded ratio (same CoM state; a
    # lateral amplitude that does not grow with v_x, so both plan with the same pendulum)
    fixed = replace(THESIS, lateral_y0_gain_s=0.0)
    m = PendulumModel(options=replace(fixed, cadence_ratio_max=1.25))
    t_nom = m.planning_params(StepCommand(0.1)).nominal_phase_s
    out = _walk_with_durations(m, (scale * t_nom, scale * t_nom), 0.1, -0.3)
    assert m.cadence_ratio(m.planning_params(StepCommand(0.1))) == pytest.approx(expected)
    ref = _walk_with_durations(PendulumModel(options=fixed), (), 0.1 * expected,
                               -0.3 * expected)
    assert out.step.x == pytest.approx(ref.step.x, abs=1e-12)
    assert out.step.theta == pytest.approx(ref.step.theta, abs=1e-12)
    # the turn opens with the right foot (next support) by 2 w_z r T
    assert out.step.theta == pytest.approx(2 * -0.3 * expected * t_nom, abs=1e-9)
    plain = _walk_with_durations(PendulumModel(options=fixed), (), 0.1, -0.3)
    assert abs(out.step.theta - plain.step.theta) > 1e-3


def test_cadence_needs_two_phases_and_ratio_one_is_the_thesis():
    on = PendulumModel(options=replace(THESIS, cadence_ratio_max=1.25))
    t_nom = on.lp.nominal_phase_s
    assert on.cadence_ratio(on.lp) == 1.0                     # nothing measured yet
    on.phase_durations = (1.2 * t_nom,)
    assert on.cadence_ratio(on.lp) == 1.0                     # one phase is not a cadence
    off = PendulumModel(options=THESIS)
    out = _walk_with_durations(off, (1.2 * t_nom, 1.2 * t_nom), 0.1, 0.3)
    assert off.cadence_ratio(off.lp) == 1.0
    fresh = _walk_with_durations(PendulumModel(options=THESIS), (), 0.1, 0.3)
    assert out.step == fresh.step


def test_the_model_records_the_durations_of_the_phases_it_ran():
    m = PendulumModel(options=replace(THESIS, cadence_ratio_max=1.25))
    plant = IdealPlant(START_LEFT)
    log = _run(m, plant, 200, lambda n, p, o: _cmd(other=p.other))
    sw = [n for n, (o, _, _) in enumerate(log) if o.switched]
    assert len(m.phase_durations) == 2
    assert m.phase_durations[-1] == pytest.approx((sw[-1] - sw[-2]) * DT, abs=1e-9)
    m.update(10.0, None, None, _cmd(mode=GaitMode.IDLE))
    assert m.phase_durations == ()                             # idle forgets the cadence


@pytest.mark.parametrize('value', [0.99, 0.0, math.nan, math.inf])
def test_cadence_ratio_bound_must_be_at_least_one(value):
    with pytest.raises(PendulumModelError):
        PendulumModelParams(cadence_ratio_max=value)
