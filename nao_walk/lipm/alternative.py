"""Alternative x update of the NAO 3D-LIPM (thesis 8.4): origin fixed at ``r_x = 0``, the x
pendulum fitted to a window of filtered positions, the step from the end state.

Frame: the support-foot ground frame of :mod:`nao_walk.lipm.types`; positions [m], velocities
[m/s], times [s], ``k = sqrt(g / z_c)`` [1/s].

- :func:`fit_x_window` -- least-squares ``x0, x0'`` of eq. 8.23/8.24;
- :func:`alternative_step` -- step and next phase from ``x(t_e), x'(t_e)`` (eq. 8.26-8.33,
  corrected) with an optional speed-holding blend (beyond the thesis);
- :func:`plan_x_alternative` -- the :class:`~nao_walk.lipm.types.XPlan` that
  :func:`nao_walk.lipm.phase.update_from_measurement` uses when given an ``x_fit``;
- :class:`AlternativeXEstimator` -- the sample window across support switches (eq. 8.34).

Thesis slips handled here: eq. 8.26-8.29 mix position and velocity (see
:func:`alternative_step`); eq. 8.34 lacks dt (see :class:`AlternativeXEstimator`).
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from nao_walk.lipm.exact_flow import flow
from nao_walk.lipm.types import LipmError, LipmParams, Status, XPlan


def fit_x_window(times: ArrayLike, positions: ArrayLike, k: float,
                 origin: float = 0.0) -> tuple[float, float]:
    """Fit ``x0 [m], x0' [m/s]`` of eq. 8.23/8.24 to >= 2 filtered positions [m] at model times
    ``times`` [s] (``origin`` [m] = r_x, ``k`` [1/s]).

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
    """Step of the 8.4 approach from the end state ``x(t_e)`` [m], ``x'(t_e)`` [m/s] (rel. origin).

    ``next_t_b`` [s] < 0 is the next phase's start time, ``v_cmd`` [m/s] the commanded speed,
    ``origin``/``next_origin`` [m] the two pendulum origins, ``period`` [s] the phase duration of
    the speed blend (default ``-2 next_t_b``).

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
    Returns (step [m], next_x0 [m], next_xd0 [m/s]); the caller clips the step.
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
    """8.4 x plan: origin fixed at ``r_x = 0``, ``x0`` [m], ``x0'`` [m/s] fitted (eq. 8.23/8.24),
    step from :func:`alternative_step` at ``x(t_e)`` (``t_e``, ``next_t_b`` [s], ``v_cmd``
    [m/s]), clipped to the step limits (then the next phase follows from continuity)."""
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
        """``window``: number of samples kept (>= 2)."""
        if window < 2:
            raise LipmError('window must be >= 2')
        self.window = int(window)
        self._t: list[float] = []
        self._x: list[float] = []

    def add(self, t_wall: float, x: float) -> None:
        """Store position ``x`` [m] at wall time ``t_wall`` [s] (non-finite samples ignored)."""
        if not (math.isfinite(t_wall) and math.isfinite(x)):
            return
        self._t.append(t_wall)
        self._x.append(x)
        del self._t[:-self.window], self._x[:-self.window]

    def seed(self, t_wall: float, x: float, v: float, k: float, dt: float,
             origin: float = 0.0) -> None:
        """Refill the window with ``x(t_wall - j dt)`` [m] of the LIPM through ``(x [m], v [m/s])``
        about ``origin`` [m], sample spacing ``dt`` [s]."""
        self._t, self._x = [], []
        for j in range(self.window - 1, -1, -1):
            u, _ = flow(x - origin, v, k, -j * dt)
            self.add(t_wall - j * dt, u + origin)

    def reframe(self, offset_x: float) -> None:
        """Shift every stored position by ``-offset_x`` [m] (new frame origin at ``offset_x``)."""
        self._x = [x - offset_x for x in self._x]

    def fit(self, t_wall_now: float, t_model_now: float, k: float,
            origin: float = 0.0) -> tuple[float, float]:
        """:func:`fit_x_window` of the window at model times aligned to ``t_model_now`` [s];
        returns (x0 [m], x0' [m/s])."""
        times = [t_model_now - (t_wall_now - tw) for tw in self._t]
        return fit_x_window(times, self._x, k, origin)
