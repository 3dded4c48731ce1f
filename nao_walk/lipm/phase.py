"""NAO-specific 3D linear inverted pendulum (thesis 5.3.2, 8.2): the planner of one support phase.

This module is the entry point: the support switch times, the adaptive y and x updates, the
commanded step and the evaluation of a planned phase. The pieces live in
  :mod:`nao_walk.lipm.types`       -- parameters, side, status flags, states, steps, phases,
  :mod:`nao_walk.lipm.exact_flow`        -- the exact pendulum flow (eq. 5.7/5.8) and the ZMP (eq. 5.1),
  :mod:`nao_walk.lipm.alternative` -- the alternative x update of 8.4.
Their public names are re-exported here (``from nao_walk.lipm.phase import Side, flow`` keeps working).

Frame: the **support-foot ground frame** -- origin on the floor below the support ankle (the
``l_sole``/``r_sole`` origin projected to the floor), x forward along the foot, y left, z up.
All positions [m], velocities [m/s], times [s].

Per axis the CoM moves relative to the pendulum origin ``r`` (= the ZMP, see :func:`zmp`) as
(eq. 5.7, 5.8), with ``k = sqrt(g / z_c)`` [1/s]::

    u(t)  = u0 cosh(k t) + u0' sinh(k t) / k,    u'(t) = u0 k sinh(k t) + u0' cosh(k t)

y: t = 0 at the lateral velocity reversal, so ``y(t) = y0 cosh(k t)`` (eq. 5.9/5.10). ``y0`` is
negative in left support (the CoM lies right of the left foot) and positive in right support.
x: ``x0, x0'`` and the origin ``r_x`` from the closed-form solution of eq. 5.15.

A phase runs from ``t_b < 0`` to ``t_e > 0``. The **step** ``(s_x, s_y, s_theta)`` is the pose of
the next support foot in the current support-foot frame. The support switch conditions
(eq. 5.11-5.14, in the current frame, next-phase quantities overlined)::

    r + u(t_e) - s - r_bar - u_bar(t_bar_b) = 0,     u'(t_e) = u_bar'(t_bar_b)

API (per 10 ms cycle: ``update_from_measurement`` -> ``predict``; at ``t >= t_e`` switch support
and re-frame the CoM with :func:`to_next_frame`):
- types (:mod:`nao_walk.lipm.types`): :class:`LipmParams` (config ``lipm``), :class:`Side`,
  :class:`Status`, :class:`ComState`, :class:`Step`, :class:`StepCommand`,
  :class:`PendulumPhase` (current + planned next phase);
- :func:`solve_switch_times` (eq. 8.7/8.8), :func:`fit_y` (eq. 8.20/8.21), :func:`plan_x`
  (eq. 5.15), :func:`commanded_step`, :func:`update_from_measurement` (all of 8.2's update);
- :func:`com_at` (model CoM at a model time), :func:`predict` (eq. 8.22), :func:`to_next_frame`;
  :func:`zmp` (eq. 5.1) and :func:`flow` from :mod:`nao_walk.lipm.exact_flow`;
- 8.4 (:mod:`nao_walk.lipm.alternative`): :func:`fit_x_window`, :func:`alternative_step`,
  :func:`plan_x_alternative`, :class:`AlternativeXEstimator`.

Thesis slips handled here (derived, not transcribed):
- 5.3.2 text places the next origin at ``r_bar - s_bar - r``; eq. 5.13 (``r_bar + s_bar - r``) is
  right and used.
- Eq. 5.15 row 3 has ``[0, 0]^T`` on the right; it is the scalar 0.
- Eq. 8.7/8.8 come from squaring eq. 8.1/8.2, which admits spurious roots; every solution is
  checked against the unsquared eq. 8.1 and the acosh domain (argument >= 1) is checked. The
  sign of ``a`` flips with the support side -- the formula is used with signed values.
- Eq. 8.20 needs ``y_f^2 >= y_f'^2 / k^2`` (overswing otherwise, Fig. 8.2): clamped to a minimum
  ``|y0|`` with a status flag.
- Eq. 8.26-8.29 (mixed position and velocity) and eq. 8.34 (missing dt): see
  :mod:`nao_walk.lipm.alternative`.
- Rotated steps (``s_theta``) are beyond the thesis: the switch conditions are evaluated in the
  current axes and every new phase is re-fitted to the (rotated) CoM state at the switch.
Nothing here raises per cycle: bad or degenerate situations set :class:`Status` flags and use a
safe fallback. :class:`LipmError` is raised only for an invalid static configuration.
"""
from __future__ import annotations

import functools
import math
from dataclasses import replace

from nao_walk.lipm.alternative import (AlternativeXEstimator, alternative_step, fit_x_window,
                                       plan_x_alternative)
from nao_walk.lipm.exact_flow import flow, zmp
from nao_walk.lipm.types import (MAX_POSITION_M, MAX_SPEED_MPS, ComState, LipmError, LipmParams,
                                 PendulumPhase, Side, Status, Step, StepCommand, SwitchTimes,
                                 XPlan)

__all__ = [
    # lipm_types
    'MAX_POSITION_M', 'MAX_SPEED_MPS', 'LipmError', 'Side', 'Status', 'LipmParams', 'ComState',
    'Step', 'StepCommand', 'SwitchTimes', 'XPlan', 'PendulumPhase',
    # lipm_flow
    'flow', 'zmp',
    # lipm_alternative
    'fit_x_window', 'alternative_step', 'plan_x_alternative', 'AlternativeXEstimator',
    # this module
    'solve_switch_times', 'widen_lateral_offset', 'fit_y', 'plan_x', 'commanded_step',
    'half_phase_s', 'side_step_extra',
    'origin_y', 'lateral_origin_shift', 'update_from_measurement', 'com_at',
    'next_phase_com_in_current', 'predict', 'to_next_frame',
]


def solve_switch_times(y0: float, next_y0: float, a: float, k: float) -> SwitchTimes:
    """Analytic support switch times [s] (eq. 8.6-8.8) from eq. 5.11/5.12.

    ``y0``, ``next_y0`` [m] are the lateral reversal offsets of this and the next phase, ``k``
    [1/s]. ``a = r_bar + s_bar - r`` [m] is the lateral offset of the next origin from the
    current one (in the current frame). With
    ``cosh(k t_bar_b) = (y0^2 - a^2 - y0_bar^2) / (2 a y0_bar)`` (acosh argument >= 1 required),
    ``t_bar_b = -acosh(.) / k`` and
    ``t_e = asinh(y0_bar sinh(k t_bar_b) / y0) / k``. The root is accepted only if it satisfies
    the unsquared eq. 8.1 and ``t_e >= 0``. Fallback: ``t_e = t_bar_b = 0`` with
    ``NO_SWITCH_SOLUTION`` (switch at once, the new phase starts at its reversal point).
    """
    fail = SwitchTimes(0.0, 0.0, float('nan'), Status.NO_SWITCH_SOLUTION)
    if not all(math.isfinite(v) for v in (y0, next_y0, a, k)) or k <= 0:
        return fail
    if y0 == 0.0 or next_y0 == 0.0 or a == 0.0:
        return fail
    arg = (y0 * y0 - a * a - next_y0 * next_y0) / (2.0 * a * next_y0)
    if not arg >= 1.0:
        return SwitchTimes(0.0, 0.0, arg, Status.NO_SWITCH_SOLUTION)
    next_t_b = -math.acosh(arg) / k
    t_e = math.asinh(next_y0 * math.sinh(k * next_t_b) / y0) / k
    residual = y0 * math.cosh(k * t_e) - next_y0 * math.cosh(k * next_t_b) - a
    scale = abs(a) + abs(y0) + abs(next_y0)
    if t_e < 0.0 or abs(residual) > 1e-9 * scale * max(1.0, arg):
        return SwitchTimes(0.0, 0.0, arg, Status.NO_SWITCH_SOLUTION)
    return SwitchTimes(t_e, next_t_b, arg, Status.OK)


def widen_lateral_offset(y0: float, next_y0: float, a: float, k: float,
                         min_half_phase_s: float) -> float:
    """Smallest |a| [m] (same sign as ``a``) giving ``acosh arg >= cosh(k * min_half_phase_s)``.

    Solves ``a^2 + 2 a y0_bar C + y0_bar^2 - y0^2 = 0`` with ``C = cosh(k t_min)`` (eq. 8.6 with
    ``t_bar_b = -t_min``): used for an outward push, where the CoM swings too far from the
    support foot for the nominal step width (the robot steps wider instead of falling).
    """
    c = math.cosh(k * min_half_phase_s)
    disc = (next_y0 * c) ** 2 - next_y0 ** 2 + y0 ** 2
    roots = [-next_y0 * c + sgn * math.sqrt(max(disc, 0.0)) for sgn in (1.0, -1.0)]
    same = [r for r in roots if r * a > 0]
    return max(same, key=abs) if same else a


def fit_y(y: float, yd: float, k: float, side: Side, min_y0: float) -> tuple[float, float, Status]:
    """Adaptive y update (eq. 8.18-8.21): ``y0' = sign * sqrt(y^2 - y'^2/k^2)``,
    ``t' = asinh(y' / (k y0')) / k``, with ``y`` [m] rel. to the origin, ``yd`` [m/s].
    Returns (y0' [m], t' [s], status).

    The CoM must lie on the inner side (``sign = -side``) with ``|y0'| >= min_y0``. Otherwise
    (overswing, Fig. 8.2 b): ``|y0'| = min_y0`` and ``t'`` matches the position
    (``cosh(k t') = |y| / min_y0``, sign of ``t'`` from the velocity), or ``t' = 0`` if
    ``|y| < min_y0`` -- status ``OVERSWING``.
    """
    sign = -float(side)
    disc = y * y - yd * yd / (k * k)
    if y * sign > 0 and disc >= min_y0 * min_y0:
        y0 = sign * math.sqrt(disc)
        return y0, math.asinh(yd / (k * y0)) / k, Status.OK
    y0 = sign * min_y0
    if y * sign >= min_y0:
        t_abs = math.acosh(abs(y) / min_y0) / k
        return y0, math.copysign(t_abs, yd * sign) if yd != 0 else 0.0, Status.OVERSWING
    return y0, 0.0, Status.OVERSWING


def plan_x(k: float, t: float, t_e: float, next_t_b: float, x: float, xd: float,
           step_x: float, origin_now: float, params: LipmParams,
           next_x0: float = 0.0, next_origin_x: float = 0.0) -> XPlan:
    """Closed-form solution of eq. 5.15 for ``r_x, x0, x0'`` (and ``x0'_bar``).

    With ``u = x - r`` (CoM rel. origin now), ``tau = t_e - t``, ``c = cosh(k tau)``,
    ``s = sinh(k tau)``, ``T = tanh(k t_bar_b)``, ``C = cosh(k t_bar_b)``, rows 3 and 4 give::

        x0'_bar = (u k s + x' c - x0_bar k sinh(k t_bar_b)) / C
        u (c - 1 - s T) = s_bar + r_bar - x - x' (s - c T) / k + x0_bar / C

    (rows 1, 2 then give ``x0, x0'`` by flowing the state back by ``t``). The factor
    ``c - 1 - s T`` is > 0 for ``tau > 0`` (``T < 0``) and vanishes at ``t = t_e``: closer than
    ``origin_freeze_s`` the origin is kept. If ``r`` leaves ``[origin_x_min, origin_x_max]`` it is
    clipped and the step recomputed from row 4 with the clipped origin (5.3.2). The step is then
    clipped to the step limits; if so, the next phase follows from state continuity at t_e.
    """
    status = Status.OK
    tau = max(t_e - t, 0.0)
    lo, hi = params.origin_x_min_m, params.origin_x_max_m
    sb, cb = math.sinh(k * next_t_b), math.cosh(k * next_t_b)
    c, s = math.cosh(k * tau), math.sinh(k * tau)
    if tau < params.origin_freeze_s:
        r, free = min(max(origin_now, lo), hi), False
        status |= Status.ORIGIN_FROZEN
    else:
        den = c - 1.0 - s * (sb / cb)
        u = (step_x + next_origin_x - x - xd * (s - c * sb / cb) / k + next_x0 / cb) / den
        r, free = x - u, True
        if not (lo <= r <= hi):
            r, free = min(max(r, lo), hi), False
            status |= Status.ORIGIN_LIMITED
    u = x - r
    xe, xde = flow(u, xd, k, tau)
    nxd0 = (xde - next_x0 * k * sb) / cb
    step = step_x if free else r + xe - (next_x0 * cb + nxd0 * sb / k) - next_origin_x
    nx0 = next_x0
    if not params.step_x_min_m <= step <= params.step_x_max_m:
        step = min(max(step, params.step_x_min_m), params.step_x_max_m)
        status |= Status.STEP_LIMITED
        nx0, nxd0 = flow(r + xe - step - next_origin_x, xde, k, -next_t_b)
    x0, xd0 = flow(u, xd, k, -t)
    return XPlan(r, x0, xd0, step, nx0, nxd0, status)


def half_phase_s(params: LipmParams, separation_m: float) -> float:
    """Time [s] from the lateral reversal to the switch onto a foot ``separation_m`` [m] away
    (eq. 8.7 for a symmetric reversal at ``|y0| = lateral_y0_m``): ``cosh(k t) = D / (2 |y0|)``."""
    return math.acosh(max(separation_m / (2.0 * params.lateral_y0_m), 1.0)) / params.k


def side_step_extra(params: LipmParams, vy: float) -> float:
    """Lateral step beyond ``foot_separation_m`` [m] (signed like ``vy``) that walks ``vy``
    [m/s] sideways. A side step opens by ``e`` and the next one closes it; the lateral pendulum,
    not the clock, sets how long these two phases last: each phase runs from the switch onto
    one step to the switch onto the next, ``t_half(D) + t_half(D + e)``
    (:func:`half_phase_s`), so the mean speed is ``e / (2 (t_half(D) + t_half(D + e)))``.
    Solved for ``e`` by bisection (the right side grows more slowly than ``e``) and bounded by
    ``step_y_extra_max_m``. ``2 |vy| T_nominal`` (thesis 8.2) ignores that the wide step
    lengthens both phases: at 0.05 m/s it walked 0.040 m/s (in-process loop, 30 s, 3 seeds)."""
    return math.copysign(_side_step_width(params, abs(vy)), vy)


@functools.lru_cache(maxsize=256)
def _side_step_width(params: LipmParams, speed: float) -> float:
    """|e| of :func:`side_step_extra` for ``speed`` = |vy| (cached: the planner asks every
    cycle with the same command)."""
    cap = params.step_y_extra_max_m
    if speed == 0.0 or cap <= 0.0:
        return 0.0
    sep = params.foot_separation_m
    t_sep = half_phase_s(params, sep)

    def short(e: float) -> float:   # > 0 once e walks faster than |vy|
        return e - 2.0 * speed * (t_sep + half_phase_s(params, sep + e))

    if short(cap) <= 0.0:
        return cap
    lo, hi = 0.0, cap
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if short(mid) < 0.0 else (lo, mid)
    return hi


def commanded_step(params: LipmParams, side: Side, cmd: StepCommand,
                   fixed_phase: bool = False) -> Step:
    """Step for a commanded velocity with the nominal phase duration ``T`` (8.2
    'Laufgeschwindigkeit'): ``s_x = v_x T``; turns open with the foot on the side of motion
    (``2 w_z T``) and close with the other one, so the mean over two phases equals the command.
    Side steps open by :func:`side_step_extra` (the phases a wide step takes), or with
    ``fixed_phase`` (phases of a fixed duration, e.g. the preview strategy) by ``2 v_y T``.
    Clipped to the step limits.
    """
    period = params.nominal_phase_s
    toward = -float(side)  # lateral direction of the next support foot
    sx = min(max(cmd.vx * period, params.step_x_min_m), params.step_x_max_m)
    if cmd.vy * toward > 0:
        if fixed_phase:
            extra = 2.0 * cmd.vy * period
            extra = math.copysign(min(abs(extra), params.step_y_extra_max_m), extra)
        else:
            extra = side_step_extra(params, cmd.vy)
    else:
        extra = 0.0
    theta = 2.0 * cmd.wz * period if cmd.wz * toward > 0 else 0.0
    theta = min(max(theta, -params.step_theta_max_rad), params.step_theta_max_rad)
    return Step(sx, toward * params.foot_separation_m + extra, theta)


def origin_y(params: LipmParams, side: Side) -> float:
    """Pendulum origin y [m] in the support-foot frame (inward = towards the other foot)."""
    return -float(side) * params.origin_y_inward_m


def lateral_origin_shift(params: LipmParams, side: Side, y: float, vy: float) -> float:
    """Lateral ankle strategy (beyond the thesis, which keeps ``r_y`` fixed): in the overswing
    case move the origin (= ZMP) outwards inside the support foot, just far enough that the
    CoM reverses ``min_lateral_y0_m`` from it: ``side (r_y - y) = sqrt(y0_min^2 + y'^2/k^2)``,
    limited to ``origin_y_outward_max_m`` beyond the nominal origin. Returns ``r_y`` [m].
    """
    k = params.k
    nominal = origin_y(params, side)
    need = math.sqrt(params.min_lateral_y0_m ** 2 + (vy / k) ** 2)
    shift = float(side) * (y + float(side) * need - nominal)   # outward distance needed
    shift = min(max(shift, 0.0), params.origin_y_outward_max_m)
    return nominal + float(side) * shift


def update_from_measurement(params: LipmParams, side: Side, com: ComState, cmd: StepCommand,
                            previous: PendulumPhase | None = None, final: bool = False,
                            step_override: Step | None = None,
                            x_fit: tuple[float, float] | None = None,
                            alt_speed_gain: float = 0.0) -> PendulumPhase:
    """Re-plan the current phase from a filtered CoM state (adaptive update, 8.2).

    y: eq. 8.20/8.21 then eq. 8.7/8.8 (widening the lateral step if needed, then 'switch now').
    x: eq. 5.15 via :func:`plan_x`, or -- with ``x_fit = (x0, x0')`` from
    :func:`fit_x_window` -- the 8.4 alternative (:func:`plan_x_alternative`, speed blend
    ``alt_speed_gain``). ``final`` plans a next phase whose lateral reversal lies on the midline
    between the feet (CoM comes to rest there: used for stopping). A non-finite
    ``com`` (or one beyond +-5 m / +-50 m/s) returns ``previous`` flagged ``BAD_INPUT`` (or a
    neutral phase if there is none).
    """
    k = params.k
    if not com.is_plausible():
        if previous is not None:
            return _replace_status(previous, previous.status | Status.BAD_INPUT)
        com = ComState(0.0, origin_y(params, side) - float(side) * params.lateral_y0_m, 0.0, 0.0)
    status = Status.OK
    ry = origin_y(params, side)
    y0, t, st = fit_y(com.y - ry, com.vy, k, side, params.min_lateral_y0_m)
    if st & Status.OVERSWING and params.origin_y_outward_max_m > 0:
        ry = lateral_origin_shift(params, side, com.y, com.vy)
        y0, t, st = fit_y(com.y - ry, com.vy, k, side, params.min_lateral_y0_m)
        status |= Status.ORIGIN_LIMITED if ry != origin_y(params, side) else Status.OK
    status |= st
    step = step_override if step_override is not None else commanded_step(params, side, cmd)
    nside = side.other
    nry = origin_y(params, nside)
    if final:
        next_y0 = -float(nside) * (0.5 * abs(step.y) - params.origin_y_inward_m)
    else:
        next_y0 = -float(nside) * params.lateral_y0_m
    a = step.y + nry - ry
    sw = solve_switch_times(y0, next_y0, a, k)
    if sw.status & Status.NO_SWITCH_SOLUTION:
        wide = widen_lateral_offset(y0, next_y0, a, k, params.min_half_phase_s)
        extra = min(abs(wide - a), params.step_y_extra_max_m)
        a_new = a + math.copysign(extra, a)
        sw2 = solve_switch_times(y0, next_y0, a_new, k)
        if extra > 0 and not sw2.status & Status.NO_SWITCH_SOLUTION:
            # an overridden step is a foot that stays where it is (final phase): only the
            # plan assumes the wider stance (the rest point moves by half the widening)
            if step_override is None:
                step = Step(step.x, step.y + (a_new - a), step.theta)
            sw, status = sw2, status | Status.STEP_WIDENED
        else:
            sw = SwitchTimes(t, -params.nominal_half_phase_s, sw.acosh_arg,
                             Status.NO_SWITCH_SOLUTION)
    status |= sw.status
    t_e = sw.t_e
    if t >= t_e:
        status |= Status.SWITCH_NOW
        t_e = t
    rx_now = previous.origin[0] if previous is not None and previous.side == side else 0.0
    if x_fit is not None and all(math.isfinite(v) for v in x_fit) and step_override is None:
        xp = plan_x_alternative(k, t_e, sw.next_t_b, x_fit[0], x_fit[1], cmd.vx, params,
                                alt_speed_gain)
    else:
        xp = plan_x(k, t, t_e, sw.next_t_b, com.x, com.vx, step.x, rx_now, params)
    status |= xp.status
    t_b = previous.t_b if previous is not None and previous.side == side else min(t, 0.0)
    return PendulumPhase(side=side, origin=(xp.origin, ry), x0=xp.x0, xd0=xp.xd0, y0=y0, t=t,
                         t_b=t_b, t_e=t_e, step=Step(xp.step, step.y, step.theta),
                         next_origin=(0.0, nry), next_x0=xp.next_x0, next_xd0=xp.next_xd0,
                         next_y0=next_y0, next_t_b=sw.next_t_b, status=status)


def _replace_status(phase: PendulumPhase, status: Status) -> PendulumPhase:
    """Copy of ``phase`` with ``status``."""
    return replace(phase, status=status)


def com_at(phase: PendulumPhase, t: float, k: float) -> ComState:
    """Model CoM state of this phase at model time ``t`` [s] in its support-foot frame
    (r + x(t)) [m, m/s]; ``k`` [1/s]."""
    x, vx = flow(phase.x0, phase.xd0, k, t)
    y, vy = flow(phase.y0, 0.0, k, t)
    return ComState(phase.origin[0] + x, phase.origin[1] + y, vx, vy)


def next_phase_com_in_current(phase: PendulumPhase, t_next: float, k: float) -> ComState:
    """Next phase's model CoM at its time ``t_next`` [s] in the current frame:
    ``s_bar + r_bar + x_bar(t_next)`` (eq. 8.22).

    The next phase is planned in the current axes (the switch conditions hold there, see the
    module docstring), so it is not rotated by ``s_theta`` here: rotating the planned offsets
    broke the model's continuity at ``t_e`` for a turning step, and the CoM target jumped
    40 ms before each switch (2.0 cm and 0.08 m/s at ``s_theta`` = 0.42 rad, turning in place
    at 0.8 rad/s). At the switch the next phase is re-fitted in its own, rotated frame."""
    x, vx = flow(phase.next_x0, phase.next_xd0, k, t_next)
    y, vy = flow(phase.next_y0, 0.0, k, t_next)
    return ComState(phase.step.x + phase.next_origin[0] + x, phase.step.y + phase.next_origin[1] + y,
                    vx, vy)


def predict(phase: PendulumPhase, dt: float, k: float) -> tuple[ComState, bool]:
    """Dead-time prediction (eq. 8.22): CoM at model time ``t + dt`` [s] in the current frame.

    Beyond ``t_e`` the next phase is used: ``s_bar + r_bar + x_bar(t_bar_b + t + dt - t_e)``.
    Returns (state, crossed_switch).
    """
    tp = phase.t + dt
    if tp <= phase.t_e:
        return com_at(phase, tp, k), False
    return next_phase_com_in_current(phase, phase.next_t_b + tp - phase.t_e, k), True


def to_next_frame(step: Step, com: ComState) -> ComState:
    """Express a CoM state of the current support frame in the next one:
    ``p' = R(-theta) (p - s)``, ``v' = R(-theta) v``."""
    c, s = math.cos(step.theta), math.sin(step.theta)
    dx, dy = com.x - step.x, com.y - step.y
    return ComState(c * dx + s * dy, -s * dx + c * dy, c * com.vx + s * com.vy,
                    -s * com.vx + c * com.vy)
