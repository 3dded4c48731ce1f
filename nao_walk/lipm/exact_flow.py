"""Closed-form motion of the linear inverted pendulum: the exact flow (eq. 5.7/5.8) and the ZMP
of a point mass at constant height (eq. 5.1).

Per axis the CoM moves relative to the pendulum origin ``r`` as, with ``k = sqrt(g / z_c)``
[1/s]::

    u(t)  = u0 cosh(k t) + u0' sinh(k t) / k,    u'(t) = u0 k sinh(k t) + u0' cosh(k t)

Positions [m], velocities [m/s], accelerations [m/s^2], times [s]. Shared by the planner
(:mod:`nao_walk.lipm.phase`) and the 8.4 alternative (:mod:`nao_walk.lipm.alternative`).
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

_MAX_KT = 700.0  # |k t| bound keeping cosh/sinh finite (e^700 ~ 1e304)


def flow(u: float, v: float, k: float, tau: float) -> tuple[float, float]:
    """Exact LIPM flow of (position rel. origin [m], velocity [m/s]) over ``tau`` [s]
    (eq. 5.7/5.8), ``k`` [1/s]; returns (position [m], velocity [m/s]).

    ``k tau`` is clipped to +-700 so absurd inputs give huge numbers instead of raising."""
    kt = min(max(k * tau, -_MAX_KT), _MAX_KT) if math.isfinite(k * tau) else k * tau
    c, s = math.cosh(kt), math.sinh(kt)
    return u * c + v * s / k, u * k * s + v * c


def zmp(position: ArrayLike, acceleration: ArrayLike, com_height_m: float,
        gravity_mps2: float = 9.81) -> NDArray[np.float64]:
    """ZMP of a point mass at constant height (eq. 5.1): ``p = x - (z_c / g) * x''`` [m].

    ``position`` [m], ``acceleration`` [m/s^2], ``com_height_m`` [m], ``gravity_mps2`` [m/s^2].
    For the LIPM ``x'' = k^2 (x - r)`` with ``k^2 = g / z_c``, so ``p = r``: the ZMP is the
    pendulum origin (the thesis' proof after eq. 5.16).
    """
    return np.asarray(position, float) - com_height_m / gravity_mps2 * np.asarray(acceleration, float)
