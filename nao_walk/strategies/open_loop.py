"""The ``open_loop`` strategy: the 3D-LIPM without measurement feedback (the thesis' reference
point for "closed loop helps").

:class:`OpenLoopModel` runs the same :class:`PendulumModel` as the ``lipm`` strategy but never
hands it the estimator's CoM state: each cycle the model's own state at ``t + dt`` is its
measurement (the pendulum's open-loop branch), so phases, steps and switch times follow the
commanded pendulum only. The estimator is still alive, so the output says ``closed_loop``
(sensor alive: the engine keeps walking) exactly when a CoM state arrived; ``measured`` is the
model's own state, so the speed PI sees no measurement either.
"""
from __future__ import annotations

from dataclasses import replace

from nao_walk.lipm.pendulum_model import (FootLoad, GaitCommand, PendulumModel, PendulumModelParams,
                                          PendulumOutput)
from nao_walk.lipm.phase import ComState, LipmParams, Side


class OpenLoopModel:
    """:class:`PendulumModel` fed without measurements (module docstring)."""

    def __init__(self, params: LipmParams | None = None,
                 options: PendulumModelParams | None = None) -> None:
        self.inner = PendulumModel(params, replace(options or PendulumModelParams(),
                                                   alternative_x=False))

    @property
    def side(self) -> Side:
        return self.inner.side

    @property
    def phase(self):
        return self.inner.phase

    def reset(self, side: Side = Side.LEFT) -> None:
        self.inner.reset(side)

    def update(self, t: float, com: ComState | None, com_side: Side | None,
               command: GaitCommand, load: FootLoad | None = None) -> PendulumOutput:
        """One cycle; ``com`` only tells whether the estimator is alive (see module docstring);
        ``load`` (a measurement) is not used.
        While idle the measurement passes through (standing and starting use it)."""
        if self.inner.phase is None:
            out = self.inner.update(t, com, com_side, command)
            if self.inner.phase is None:
                return out
            # the first phase began from the measured state: from here on, none
            return replace(out, closed_loop=com is not None)
        out = self.inner.update(t, None, None, command)
        return replace(out, closed_loop=com is not None)
