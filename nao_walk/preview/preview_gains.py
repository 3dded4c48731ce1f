"""Preview-control gains of thesis eq. 5.4/5.5 (Katayama et al. 1985, Kajita et al. 2003).

The cart-table model (:mod:`nao_walk.preview.cart_table`) is augmented with the ZMP error and
written in increments, ``X~(k) = [e(k), dX(k)]`` with ``e = p - p_ref`` [m] and
``dX(k) = X(k) - X(k-1)``::

    A~ = [[1, C A], [0, A]],  B~ = [[C B], [B]],  Q~ = diag(Qe, Qx),  R

and the performance index J = sum Qe e^2 + dX^T Qx dX + R du^2 (eq. 5.4) is minimised by the
stationary solution P of the discrete algebraic Riccati equation (scipy
``solve_discrete_are``). With ``S = R + B~^T P B~`` and ``K = S^-1 B~^T P A~ = [G_i, G_x]``
the optimal jerk is (eq. 5.5)

    u(k) = -G_i sum_{i<=k} e(i) - G_x X(k) - sum_{j=1..N} G_p(j) p_ref(k + j)

with ``G_p(j) = -S^-1 B~^T (A_c^T)^(j-1) P I1``, ``A_c = A~ - B~ K``, ``I1 = [1, 0, 0, 0]^T``
(so ``G_p(1) = -G_i``). Units: G_i [1/(m s^3) * m] = [1/s^3], G_x [1/s^3, 1/s^2, 1/s],
G_p [1/s^3].
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import solve_discrete_are

from nao_walk.description.params import build_params, config_defaults
from nao_walk.preview.cart_table import CartTable, CartTableError

Array = NDArray[np.float64]


@dataclass(frozen=True)
@config_defaults('preview', 'preview')
class PreviewParams:
    """Preview-control parameters, defaults from ``config/preview.yaml`` section ``preview``
    (the thesis' Fig. 5.8 values except ``com_height_m``, our pendulum height): sample time T
    [s], table height z_c [m], gravity [m/s^2], horizon N [samples], weights R (on du^2),
    Qx = qx_weight I3 (on dX^T dX), Qe (on e^2)."""

    sample_time_s: float
    com_height_m: float
    gravity_mps2: float
    horizon_steps: int
    r_weight: float
    qx_weight: float
    qe_weight: float

    def __post_init__(self) -> None:
        for f in fields(self):
            val = getattr(self, f.name)
            if not (isinstance(val, (int, float)) and math.isfinite(val)):
                raise CartTableError(f'{f.name} must be finite, got {val!r}')
        if self.horizon_steps < 1 or int(self.horizon_steps) != self.horizon_steps:
            raise CartTableError('horizon_steps must be an integer >= 1')
        if self.r_weight <= 0 or self.qe_weight <= 0 or self.qx_weight < 0:
            raise CartTableError('need r_weight > 0, qe_weight > 0, qx_weight >= 0')

    @property
    def model(self) -> CartTable:
        return CartTable(self.sample_time_s, self.com_height_m, self.gravity_mps2)

    @classmethod
    def from_dict(cls, cfg: dict) -> 'PreviewParams':
        """Shipped defaults overridden by ``cfg``; unknown keys raise (ParamsError)."""
        return build_params(cls, cfg, 'preview')


@dataclass(frozen=True)
class PreviewGains:
    """Gains of eq. 5.5: ``integral`` G_i, ``state`` G_x (3,), ``preview`` G_p(1..N) (N,),
    for ``params``."""

    integral: float
    state: Array
    preview: Array
    params: PreviewParams
    spectral_radius: float     # largest |eigenvalue| of A_c (< 1: the servo is stable)


def augmented_system(model: CartTable) -> tuple[Array, Array]:
    """(A~ (4x4), B~ (4x1)) of the incremental form (module docstring)."""
    a, b, c = model.a, model.b, model.c
    at = np.zeros((4, 4))
    at[0, 0] = 1.0
    at[0, 1:] = (c @ a)[0]
    at[1:, 1:] = a
    bt = np.vstack([c @ b, b])
    return at, bt


def preview_gains(params: PreviewParams | None = None) -> PreviewGains:
    """Solve the DARE and return the gains of eq. 5.5 (module docstring)."""
    p = params or PreviewParams()
    at, bt = augmented_system(p.model)
    q = np.diag([p.qe_weight, p.qx_weight, p.qx_weight, p.qx_weight])
    r = np.array([[p.r_weight]])
    ric = solve_discrete_are(at, bt, q, r)
    s = r + bt.T @ ric @ bt
    k = np.linalg.solve(s, bt.T @ ric @ at)
    ac = at - bt @ k
    x = ric @ np.array([[1.0], [0.0], [0.0], [0.0]])
    gp = np.empty(int(p.horizon_steps))
    for j in range(gp.size):
        gp[j] = -float(np.linalg.solve(s, bt.T @ x)[0, 0])
        x = ac.T @ x
    rho = float(np.max(np.abs(np.linalg.eigvals(ac))))
    return PreviewGains(float(k[0, 0]), k[0, 1:].copy(), gp, p, rho)
