"""NAO-specific 3D linear inverted pendulum (thesis 5.3.2, 8.2; alternative x update of 8.4).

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
- :class:`LipmParams` (config ``lipm``), :class:`Side`, :class:`Status`, :class:`ComState`,
  :class:`Step`, :class:`StepCommand`, :class:`PendulumPhase` (current + planned next phase);
- :func:`solve_switch_times` (eq. 8.7/8.8), :func:`fit_y` (eq. 8.20/8.21), :func:`plan_x`
  (eq. 5.15), :func:`commanded_step`, :func:`update_from_measurement` (all of 8.2's update);
- :func:`com_at` (model CoM at a model time), :func:`predict` (eq. 8.22), :func:`zmp` (eq. 5.1),
  :func:`flow`, :func:`to_next_frame`;
- 8.4: :func:`fit_x_window`, :func:`alternative_step`, :func:`plan_x_alternative`,
  :class:`AlternativeXEstimator`.

Thesis slips handled here (derived, not transcribed):
- 5.3.2 text places the next origin at ``r_bar - s_bar - r``; eq. 5.13 (``r_bar + s_bar - r``) is
  right and used.
- Eq. 5.15 row 3 has ``[0, 0]^T`` on the right; it is the scalar 0.
- Eq. 8.7/8.8 come from squaring eq. 8.1/8.2, which admits spurious roots; every solution is
  checked against the unsquared eq. 8.1 and the acosh domain (argument >= 1) is checked. The
  sign of ``a`` flips with the support side -- the formula is used with signed values.
- Eq. 8.20 needs ``y_f^2 >= y_f'^2 / k^2`` (overswing otherwise, Fig. 8.2): clamped to a minimum
  ``|y0|`` with a status flag.
- Eq. 8.26-8.29 mix position and velocity (see :func:`alternative_step`); eq. 8.34 lacks dt
  (see :class:`AlternativeXEstimator`).
- Rotated steps (``s_theta``) are beyond the thesis: the switch conditions are evaluated in the
  current axes and every new phase is re-fitted to the (rotated) CoM state at the switch.
Nothing here raises per cycle: bad or degenerate situations set :class:`Status` flags and use a
safe fallback. :class:`LipmError` is raised only for an invalid static configuration.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum, IntFlag

import numpy as np
from numpy.typing import ArrayLike, NDArray


class LipmError(ValueError):
    """Invalid static LIPM configuration (raised only at construction)."""


class Side(IntEnum):
    """Support side; the value is the sign used in the formulas (left = +1)."""

    LEFT = 1
    RIGHT = -1

    @property
    def other(self) -> 'Side':
        return Side(-int(self))


class Status(IntFlag):
    """Flags describing how a plan was obtained (0 = nominal)."""

    OK = 0
    ORIGIN_LIMITED = 1       # r_x clipped to the foot region, step recomputed (5.3.2)
    STEP_LIMITED = 2         # step clipped to the kinematic step limits
    OVERSWING = 4            # eq. 8.20 radicand below the |y0| limit (Fig. 8.2 b)
    NO_SWITCH_SOLUTION = 8   # eq. 8.7 without valid root even after widening: switch now
    STEP_WIDENED = 16        # lateral step widened so that eq. 8.7 has a root
    SWITCH_NOW = 32          # model time reached t_e
    BAD_INPUT = 64           # non-finite measurement ignored (model state kept)
    ORIGIN_FROZEN = 128      # too close to t_e to move the origin (eq. 5.15 singular)


@dataclass(frozen=True)
class LipmParams:
    """Static pendulum parameters (``config/walk.yaml`` section ``lipm``)."""

    com_height_m: float = 0.26
    gravity_mps2: float = 9.81
    lateral_y0_m: float = 0.035          # |x_0,y|: CoM-origin distance at the lateral reversal
    min_lateral_y0_m: float = 0.008      # overswing limit for |y0| (Fig. 8.2)
    foot_separation_m: float = 0.10      # nominal lateral distance of the two sole frames
    origin_x_min_m: float = -0.025       # allowed pendulum origin (ZMP) region inside the foot
    origin_x_max_m: float = 0.045
    origin_y_inward_m: float = 0.0       # origin y offset towards the other foot
    origin_y_outward_max_m: float = 0.025  # lateral ankle strategy: max outward origin shift
    step_x_min_m: float = -0.08
    step_x_max_m: float = 0.12
    step_y_extra_max_m: float = 0.06     # lateral step beyond foot_separation (side step, push)
    step_theta_max_rad: float = 0.35
    min_half_phase_s: float = 0.04       # shortest t_e - 0 allowed when widening a lateral step
    origin_freeze_s: float = 0.015       # keep r_x when t_e - t is below this (5.15 singular)
    dead_time_s: float = 0.04

    def __post_init__(self) -> None:
        vals = [getattr(self, f) for f in self.__dataclass_fields__]
        if not all(math.isfinite(v) for v in vals):
            raise LipmError('LipmParams must be finite')
        if self.com_height_m <= 0 or self.gravity_mps2 <= 0:
            raise LipmError('com_height_m and gravity_mps2 must be > 0')
        if not 0 < self.min_lateral_y0_m < self.lateral_y0_m:
            raise LipmError('need 0 < min_lateral_y0_m < lateral_y0_m')
        if self.foot_separation_m <= 2 * self.lateral_y0_m:
            raise LipmError('foot_separation_m must exceed 2 * lateral_y0_m (eq. 8.7 domain)')
        if not self.origin_x_min_m <= 0 <= self.origin_x_max_m:
            raise LipmError('origin x range must contain 0')
        if not self.step_x_min_m <= 0 <= self.step_x_max_m:
            raise LipmError('step x range must contain 0')

    @property
    def k(self) -> float:
        """Pendulum constant k = sqrt(g / z_c) [1/s]."""
        return math.sqrt(self.gravity_mps2 / self.com_height_m)

    @property
    def nominal_half_phase_s(self) -> float:
        """Symmetric walking: cosh(k t_e) = D / (2 |y0|) (eq. 8.7 with y0 = -y0_bar, a = -D)."""
        return math.acosh(self.foot_separation_m / (2 * self.lateral_y0_m)) / self.k

    @property
    def nominal_phase_s(self) -> float:
        """Nominal single-support phase duration t_e - t_b [s]."""
        return 2 * self.nominal_half_phase_s

    @classmethod
    def from_dict(cls, cfg: dict) -> 'LipmParams':
        """Build from a config mapping, ignoring unknown keys."""
        return cls(**{k: float(v) for k, v in cfg.items() if k in cls.__dataclass_fields__})


@dataclass(frozen=True)
class ComState:
    """CoM ground projection and velocity in a support-foot ground frame [m, m/s]."""

    x: float
    y: float
    vx: float
    vy: float

    def is_finite(self) -> bool:
        return all(math.isfinite(v) for v in (self.x, self.y, self.vx, self.vy))

    def is_plausible(self) -> bool:
        """Finite, positions within +-5 m and speeds within +-50 m/s of the support foot."""
        return (self.is_finite() and abs(self.x) <= MAX_POSITION_M and abs(self.y) <= MAX_POSITION_M
                and abs(self.vx) <= MAX_SPEED_MPS and abs(self.vy) <= MAX_SPEED_MPS)


@dataclass(frozen=True)
class Step:
    """Pose of the next support sole in the current support-foot frame [m, m, rad]."""

    x: float
    y: float
    theta: float


@dataclass(frozen=True)
class StepCommand:
    """Commanded walking velocity (REP-103 body frame) [m/s, m/s, rad/s]."""

    vx: float = 0.0
    vy: float = 0.0
    wz: float = 0.0


@dataclass(frozen=True)
class SwitchTimes:
    """Solution of eq. 8.7/8.8: ``t_e`` of this phase, ``t_b`` of the next one [s]."""

    t_e: float
    next_t_b: float
    acosh_arg: float
    status: Status


@dataclass(frozen=True)
class XPlan:
    """Solution of eq. 5.15 for the x pendulum."""

    origin: float
    x0: float
    xd0: float
    step: float
    next_x0: float
    next_xd0: float
    status: Status


@dataclass(frozen=True)
class PendulumPhase:
    """One single-support pendulum phase plus the planned next phase (needed by eq. 8.22).

    ``origin`` and ``next_origin`` are each in their own support-foot frame; ``t`` is the model
    time of the latest update (not wall time: the adaptive update may move it, 5.3.2).
    """

    side: Side
    origin: tuple[float, float]
    x0: float
    xd0: float
    y0: float
    t: float
    t_b: float
    t_e: float
    step: Step
    next_origin: tuple[float, float]
    next_x0: float
    next_xd0: float
    next_y0: float
    next_t_b: float
    status: Status = Status.OK

    @property
    def remaining_s(self) -> float:
        """Model time until the support switch, >= 0 [s]."""
        return max(self.t_e - self.t, 0.0)


_MAX_KT = 700.0  # |k t| bound keeping cosh/sinh finite (e^700 ~ 1e304)
MAX_POSITION_M = 5.0
MAX_SPEED_MPS = 50.0


def flow(u: float, v: float, k: float, tau: float) -> tuple[float, float]:
    """Exact LIPM flow of (position rel. origin, velocity) over ``tau`` [s] (eq. 5.7/5.8).

    ``k tau`` is clipped to +-700 so absurd inputs give huge numbers instead of raising."""
    kt = min(max(k * tau, -_MAX_KT), _MAX_KT) if math.isfinite(k * tau) else k * tau
    c, s = math.cosh(kt), math.sinh(kt)
    return u * c + v * s / k, u * k * s + v * c


def zmp(position: ArrayLike, acceleration: ArrayLike, com_height_m: float,
        gravity_mps2: float = 9.81) -> NDArray[np.float64]:
    """ZMP of a point mass at constant height (eq. 5.1): ``p = x - (z_c / g) * x''`` [m].

    For the LIPM ``x'' = k^2 (x - r)`` with ``k^2 = g / z_c``, so ``p = r``: the ZMP is the
    pendulum origin (the thesis' proof after eq. 5.16).
    """
    return np.asarray(position, float) - com_height_m / gravity_mps2 * np.asarray(acceleration, float)


def solve_switch_times(y0: float, next_y0: float, a: float, k: float) -> SwitchTimes:
    """Analytic support switch times (eq. 8.6-8.8) from eq. 5.11/5.12.

    ``a = r_bar + s_bar - r`` [m] is the lateral offset of the next origin from the current one
    (in the current frame). With ``cosh(k t_bar_b) = (y0^2 - a^2 - y0_bar^2) / (2 a y0_bar)``
    (acosh argument >= 1 required), ``t_bar_b = -acosh(.) / k`` and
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
    """Smallest |a| (same sign as ``a``) giving ``acosh arg >= cosh(k * min_half_phase_s)``.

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
    ``t' = asinh(y' / (k y0')) / k``, with ``y`` rel. to the origin.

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


def commanded_step(params: LipmParams, side: Side, cmd: StepCommand) -> Step:
    """Step for a commanded velocity with the nominal phase duration ``T`` (8.2
    'Laufgeschwindigkeit'): ``s_x = v_x T``; side steps and turns open with the foot on the
    side of motion (``2 v_y T``, ``2 w_z T``) and close with the other one, so the mean over two
    phases equals the command. Clipped to the step limits.
    """
    period = params.nominal_phase_s
    toward = -float(side)  # lateral direction of the next support foot
    sx = min(max(cmd.vx * period, params.step_x_min_m), params.step_x_max_m)
    extra = 2.0 * cmd.vy * period if cmd.vy * toward > 0 else 0.0
    extra = math.copysign(min(abs(extra), params.step_y_extra_max_m), extra)
    theta = 2.0 * cmd.wz * period if cmd.wz * toward > 0 else 0.0
    theta = min(max(theta, -params.step_theta_max_rad), params.step_theta_max_rad)
    return Step(sx, toward * params.foot_separation_m + extra, theta)


def origin_y(params: LipmParams, side: Side) -> float:
    """Pendulum origin y in the support-foot frame (inward = towards the other foot)."""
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
    :func:`fit_x_window` -- the 8.4 alternative (:func:`plan_x_alternative`). ``final`` plans a next phase whose lateral reversal lies on
    the midline between the feet (CoM comes to rest there: used for stopping). A non-finite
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
    from dataclasses import replace
    return replace(phase, status=status)


def com_at(phase: PendulumPhase, t: float, k: float) -> ComState:
    """Model CoM state of this phase at model time ``t`` in its support-foot frame (r + x(t))."""
    x, vx = flow(phase.x0, phase.xd0, k, t)
    y, vy = flow(phase.y0, 0.0, k, t)
    return ComState(phase.origin[0] + x, phase.origin[1] + y, vx, vy)


def next_phase_com_in_current(phase: PendulumPhase, t_next: float, k: float) -> ComState:
    """Next phase's model CoM at its time ``t_next``, expressed in the current frame:
    ``s_bar + R(theta) (r_bar + x_bar(t_next))`` (eq. 8.22)."""
    x, vx = flow(phase.next_x0, phase.next_xd0, k, t_next)
    y, vy = flow(phase.next_y0, 0.0, k, t_next)
    px, py = phase.next_origin[0] + x, phase.next_origin[1] + y
    c, s = math.cos(phase.step.theta), math.sin(phase.step.theta)
    return ComState(phase.step.x + c * px - s * py, phase.step.y + s * px + c * py,
                    c * vx - s * vy, s * vx + c * vy)


def predict(phase: PendulumPhase, dt: float, k: float) -> tuple[ComState, bool]:
    """Dead-time prediction (eq. 8.22): CoM at model time ``t + dt`` in the current frame.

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


# --- alternative x update (thesis 8.4) -------------------------------------------------------

def fit_x_window(times: ArrayLike, positions: ArrayLike, k: float,
                 origin: float = 0.0) -> tuple[float, float]:
    """Fit ``x0, x0'`` of eq. 8.23/8.24 to >= 2 filtered positions at model times ``times``.

    Least squares of ``[cosh(k t_j), sinh(k t_j)/k] [x0, x0']^T = x_j - r``; with two samples
    this is the thesis' exact two-point solve, with more it is the noise-robust variant (the
    thesis left 'suitable filtering' open: two-point velocities amplify position noise by
    ~sqrt(2)/dt). Returns (nan, nan) for fewer than 2 finite samples or a singular fit.
    """
    tt = np.asarray(times, float).ravel()
    xx = np.asarray(positions, float).ravel() - origin
    ok = np.isfinite(tt) & np.isfinite(xx)
    tt, xx = tt[ok], xx[ok]
    if tt.size < 2 or np.ptp(tt) <= 0:
        return float('nan'), float('nan')
    design = np.column_stack([np.cosh(k * tt), np.sinh(k * tt) / k])
    sol, *_ = np.linalg.lstsq(design, xx, rcond=None)
    return float(sol[0]), float(sol[1])


def alternative_step(x_te: float, xd_te: float, next_t_b: float, k: float, v_cmd: float,
                     origin: float = 0.0, next_origin: float = 0.0, speed_gain: float = 0.0,
                     period: float | None = None) -> tuple[float, float, float]:
    """Step of the 8.4 approach from the end state ``x(t_e), x'(t_e)`` (rel. origin).

    Default (corrected eq. 8.26-8.30, MISSION 'Known slips'): with ``x0_bar = 0`` the next
    phase is ``x_bar(t) = (x0'_bar / k) sinh(k t)``; velocity continuity gives
    ``x0'_bar = x'(t_e) / cosh(k t_bar_b)`` and ``x_bar(t_bar_b) = x0'_bar sinh(k t_bar_b) / k``.
    If ``v_cmd > 0`` and ``x'(t_e) < 0`` (eq. 8.31-8.33): ``x0'_bar = 0``,
    ``x0_bar = x'(t_e) / (k sinh(k t_bar_b))``, ``x_bar(t_bar_b) = x0_bar cosh(k t_bar_b)``.
    ``s_bar = r + x(t_e) - r_bar - x_bar(t_bar_b)`` (eq. 8.30 with origins).

    Beyond the thesis: the thesis' step keeps the orbital energy, so the speed is only neutrally
    stable and noise makes it drift (the ideal-LIPM loop falls within seconds at 3 mm noise).
    ``speed_gain`` g in [0, 1] blends the start point with the one giving the next phase (of
    duration ``T = period``) the mean speed ``v_cmd``:
    ``x_bar_b* = (v_cmd T - x'(t_e) sinh(k T) / k) / (cosh(k T) - 1)``,
    ``x_bar(t_bar_b) = (1 - g) x_bar_b + g x_bar_b*``.
    Returns (step, next_x0, next_xd0); the caller clips the step.
    """
    sb, cb = math.sinh(k * next_t_b), math.cosh(k * next_t_b)
    if v_cmd > 0 and xd_te < 0 and sb != 0.0:
        nx0, nxd0 = xd_te / (k * sb), 0.0
        xb = nx0 * cb
    else:
        nx0, nxd0 = 0.0, xd_te / cb
        xb = nxd0 * sb / k
    g = min(max(speed_gain, 0.0), 1.0) if math.isfinite(speed_gain) else 0.0
    if g > 0.0:
        T = period if period is not None and period > 0 else -2.0 * next_t_b
        if T > 0:
            target = (v_cmd * T - xd_te * math.sinh(k * T) / k) / (math.cosh(k * T) - 1.0)
            xb = (1.0 - g) * xb + g * target
            nx0, nxd0 = flow(xb, xd_te, k, -next_t_b)
    return origin + x_te - next_origin - xb, nx0, nxd0


def plan_x_alternative(k: float, t_e: float, next_t_b: float, x0: float, xd0: float,
                       v_cmd: float, params: LipmParams, speed_gain: float = 0.0) -> XPlan:
    """8.4 x plan: origin fixed at ``r_x = 0``, ``x0, x0'`` fitted (eq. 8.23/8.24), step from
    :func:`alternative_step` at ``x(t_e)``, clipped to the step limits (then the next phase
    follows from continuity)."""
    status = Status.OK
    xe, xde = flow(x0, xd0, k, t_e)
    step, nx0, nxd0 = alternative_step(xe, xde, next_t_b, k, v_cmd, speed_gain=speed_gain,
                                       period=params.nominal_phase_s)
    if not params.step_x_min_m <= step <= params.step_x_max_m:
        step = min(max(step, params.step_x_min_m), params.step_x_max_m)
        status |= Status.STEP_LIMITED
        nx0, nxd0 = flow(xe - step, xde, k, -next_t_b)
    return XPlan(0.0, x0, xd0, step, nx0, nxd0, status)


class AlternativeXEstimator:
    """Window of filtered x positions for :func:`fit_x_window` (8.4).

    Samples are stored with wall time; model times are ``t_model - (t_wall_now - t_wall_j)``
    so jumps of the adaptive y time do not distort the fit. At a support switch the old samples
    belong to another pendulum (other origin): :meth:`seed` replaces them by the new-frame state
    flowed back in time about the new origin -- the exact form of eq. 8.34
    (``x(t_-1) = x(t) - x'(t)`` there also lacks the factor dt). :meth:`reframe` only shifts
    the stored samples by a measured frame offset.
    """

    def __init__(self, window: int = 8) -> None:
        if window < 2:
            raise LipmError('window must be >= 2')
        self.window = int(window)
        self._t: list[float] = []
        self._x: list[float] = []

    def add(self, t_wall: float, x: float) -> None:
        if not (math.isfinite(t_wall) and math.isfinite(x)):
            return
        self._t.append(t_wall)
        self._x.append(x)
        del self._t[:-self.window], self._x[:-self.window]

    def seed(self, t_wall: float, x: float, v: float, k: float, dt: float,
             origin: float = 0.0) -> None:
        """Refill the window with ``x(t_wall - j dt)`` of the LIPM through ``(x, v)``."""
        self._t, self._x = [], []
        for j in range(self.window - 1, -1, -1):
            u, _ = flow(x - origin, v, k, -j * dt)
            self.add(t_wall - j * dt, u + origin)

    def reframe(self, offset_x: float) -> None:
        self._x = [x - offset_x for x in self._x]

    def fit(self, t_wall_now: float, t_model_now: float, k: float,
            origin: float = 0.0) -> tuple[float, float]:
        times = [t_model_now - (t_wall_now - tw) for tw in self._t]
        return fit_x_window(times, self._x, k, origin)
