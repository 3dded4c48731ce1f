"""The cart-table model of thesis 5.3.1 (eq. 5.1-5.3).

A cart of mass M on a massless table of height ``z_c`` [m]: the ZMP on the floor is

    p = x - (z_c / g) * x''                                                      (5.1)

per horizontal axis (x: CoM position [m], x'': CoM acceleration [m/s^2], g [m/s^2]). With the
jerk ``u = x'''`` [m/s^3] as input and the state ``X = [x, x', x'']`` the model is a triple
integrator; sampled with period T [s] and ``u`` held over a sample it is exactly

    X(k+1) = A X(k) + B u(k),   p(k) = C X(k)                                    (5.3)

    A = [[1, T, T^2/2], [0, 1, T], [0, 0, 1]],  B = [T^3/6, T^2/2, T]^T,  C = [1, 0, -z_c/g].
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


class CartTableError(ValueError):
    """Invalid cart-table parameters."""


@dataclass(frozen=True)
class CartTable:
    """Discrete cart-table model (eq. 5.3): sample time ``sample_time_s`` [s], table height
    ``com_height_m`` [m], gravity ``gravity_mps2`` [m/s^2]."""

    sample_time_s: float = 0.01
    com_height_m: float = 0.26
    gravity_mps2: float = 9.81

    def __post_init__(self) -> None:
        for name in ('sample_time_s', 'com_height_m', 'gravity_mps2'):
            val = getattr(self, name)
            if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
                raise CartTableError(f'{name} must be finite and > 0, got {val!r}')

    @property
    def a(self) -> Array:
        """State matrix A (3x3)."""
        T = self.sample_time_s
        return np.array([[1.0, T, T * T / 2.0], [0.0, 1.0, T], [0.0, 0.0, 1.0]])

    @property
    def b(self) -> Array:
        """Input matrix B (3x1) for the jerk [m/s^3]."""
        T = self.sample_time_s
        return np.array([[T ** 3 / 6.0], [T * T / 2.0], [T]])

    @property
    def c(self) -> Array:
        """Output matrix C (1x3): the ZMP [m] of eq. 5.1."""
        return np.array([[1.0, 0.0, -self.com_height_m / self.gravity_mps2]])

    @property
    def omega_sq(self) -> float:
        """g / z_c [1/s^2] (the LIPM's k^2)."""
        return self.gravity_mps2 / self.com_height_m

    def zmp(self, state: ArrayLike) -> Array:
        """ZMP [m] of states ``[x, x', x'']`` stacked along the first axis (any trailing axes,
        e.g. (3, 2) for the x and y axes at once)."""
        s = np.asarray(state, float)
        return s[0] - s[2] / self.omega_sq

    def step(self, state: ArrayLike, jerk: ArrayLike) -> Array:
        """X(k+1) = A X(k) + B u(k) for a state (3,) or (3, n_axes) and jerk () or (n_axes,)."""
        s = np.asarray(state, float)
        u = np.asarray(jerk, float)
        return self.a @ s + self.b[:, 0].reshape((3,) + (1,) * (s.ndim - 1)) * u


def zmp_of_trajectory(com: ArrayLike, sample_time_s: float, com_height_m: float,
                      gravity_mps2: float = 9.81) -> Array:
    """ZMP [m] of a sampled CoM trajectory by eq. 5.1 with the central second difference
    ``x''(k) = (x(k+1) - 2 x(k) + x(k-1)) / T^2``; ``com`` (n, ...) [m], returns (n - 2, ...)
    for samples 1 .. n-2. Independent of any controller state: the check of Fig. 5.8."""
    x = np.asarray(com, float)
    if x.shape[0] < 3:
        raise CartTableError('need at least 3 CoM samples')
    acc = (x[2:] - 2.0 * x[1:-1] + x[:-2]) / sample_time_s ** 2
    return x[1:-1] - com_height_m / gravity_mps2 * acc
