"""Box-constrained Levenberg–Marquardt: the one least-squares loop of the kinematics.

Minimises |r(q)|² over joint angles q [rad] within [lo, hi]. Each iteration solves the damped
normal equations on the active set (free joints not pressed against a bound by the gradient):

    (JᵀJ + λ (diag(JᵀJ) + 1e-9 I)) Δq = −Jᵀ r

clips the step to the box, and accepts it only if the cost falls (λ ← max(0.3 λ, 1e-9)),
otherwise λ ← 10 λ (stop above 1e8). It stops when the accepted decrease is below
``tol · max(floor, cost)`` or the step below 1e-12 rad, so the cost never increases. Used by the
unreachable-leg search (:mod:`nao_walk.kinematics.leg_nearest`) and the arm's nearest reachable
point (:mod:`nao_walk.kinematics.arm_nearest`).
"""
from __future__ import annotations

from typing import Callable

import numpy as np

Residual = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]   # q -> (r, ∂r/∂q)


def box_lm(residual: Residual, q0: np.ndarray, lo: np.ndarray, hi: np.ndarray,
           iterations: int, *, free: np.ndarray | None = None, tol: float = 1e-12,
           floor: float = 0.0) -> tuple[np.ndarray, float]:
    """(angles, cost |r|²) after at most ``iterations`` LM steps from ``q0`` (clipped to the
    box); ``free`` masks the joints that may move (default all)."""
    q = np.clip(np.asarray(q0, dtype=float), lo, hi)
    free = np.ones(q.size, dtype=bool) if free is None else free
    res, jac = residual(q)
    cost = float(res @ res)
    lam = 1e-3
    for _ in range(iterations):
        grad = jac.T @ res
        act = free & ~((q <= lo + 1e-12) & (grad > 0.0)) & ~((q >= hi - 1e-12) & (grad < 0.0))
        if not act.any():
            break
        ja = jac[:, act]
        h = ja.T @ ja
        step = -np.linalg.solve(h + lam * (np.diag(np.diag(h)) + 1e-9 * np.eye(h.shape[0])),
                                ja.T @ res)
        qn = q.copy()
        qn[act] += step
        qn = np.clip(qn, lo, hi)
        res_n, jac_n = residual(qn)
        cost_n = float(res_n @ res_n)
        if cost_n < cost:
            done = cost - cost_n < tol * max(floor, cost) or np.abs(qn - q).max() < 1e-12
            q, res, jac, cost = qn, res_n, jac_n, cost_n
            lam = max(lam * 0.3, 1e-9)
            if done:
                break
        else:
            lam *= 10.0
            if lam > 1e8:
                break
    return q, cost
