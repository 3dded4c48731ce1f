"""The preview servo of thesis eq. 5.5 driving the cart-table model (Fig. 5.8).

Per sample k, for each horizontal axis at once (state ``X`` (3, n_axes): CoM position [m],
velocity [m/s], acceleration [m/s^2]):

    e(k)    = C X(k) - p_ref(k)                        ZMP error [m]
    E(k)    = E(k-1) + e(k)                            summed error [m]
    u(k)    = -G_i E(k) - G_x X(k) - sum_j G_p(j) p_ref(k + j)    jerk [m/s^3]
    X(k+1)  = A X(k) + B u(k)

The reference window passed per sample is ``p_ref(k .. k+N)`` (N + 1 rows).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nao_walk.preview.preview_gains import PreviewGains

Array = NDArray[np.float64]


class PreviewController:
    """Cart-table state and summed ZMP error of the preview servo (module docstring)."""

    def __init__(self, gains: PreviewGains, n_axes: int = 2) -> None:
        self.gains = gains
        self.model = gains.params.model
        self.n_axes = int(n_axes)
        self.state = np.zeros((3, self.n_axes))
        self.error_sum = np.zeros(self.n_axes)

    @property
    def horizon(self) -> int:
        """N: preview samples."""
        return int(self.gains.preview.size)

    def reset(self, state: ArrayLike | None = None, error_sum: ArrayLike | None = None) -> None:
        """Set the state (3, n_axes) [m, m/s, m/s^2] and the summed error (n_axes,) [m]."""
        self.state = np.zeros((3, self.n_axes)) if state is None \
            else np.array(state, float).reshape(3, self.n_axes)
        self.error_sum = np.zeros(self.n_axes) if error_sum is None \
            else np.array(error_sum, float).reshape(self.n_axes)

    def zmp(self) -> Array:
        """ZMP of the current state (n_axes,) [m] (eq. 5.1)."""
        return self.model.zmp(self.state)

    def jerk(self, reference: ArrayLike) -> Array:
        """u(k) [m/s^3] for the window ``p_ref(k .. k+N)`` (N + 1, n_axes) [m]; updates the
        summed error."""
        ref = np.asarray(reference, float).reshape(self.horizon + 1, self.n_axes)
        self.error_sum = self.error_sum + (self.zmp() - ref[0])
        g = self.gains
        return -g.integral * self.error_sum - g.state @ self.state - g.preview @ ref[1:]

    def step(self, reference: ArrayLike) -> Array:
        """One sample: jerk from the window, state advanced; returns the new state (copy)."""
        self.state = self.model.step(self.state, self.jerk(reference))
        return self.state.copy()


def track_reference(gains: PreviewGains, reference: ArrayLike,
                    initial: ArrayLike | None = None) -> tuple[Array, Array]:
    """Run the servo along a whole reference (n, n_axes) [m] (the last row is held for the
    preview beyond the end). Returns (states (n, 3, n_axes) X(k), model ZMP (n, n_axes))."""
    ref = np.asarray(reference, float)
    ref = ref.reshape(ref.shape[0], -1)
    n, axes = ref.shape
    ctl = PreviewController(gains, axes)
    if initial is not None:
        ctl.reset(initial)
    padded = np.vstack([ref, np.repeat(ref[-1:], ctl.horizon, axis=0)])
    states = np.empty((n, 3, axes))
    zmp = np.empty((n, axes))
    for k in range(n):
        states[k] = ctl.state
        zmp[k] = ctl.zmp()
        ctl.step(padded[k:k + ctl.horizon + 1])
    return states, zmp
