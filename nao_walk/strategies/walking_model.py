"""What the ``lipm_model`` node (and :class:`nao_walk.controller.walker.Walker`) run: a walking
model. Every strategy has the interface of :class:`nao_walk.lipm.pendulum_model.PendulumModel`:

- ``update(t, com, com_side, command) -> PendulumOutput`` once per cycle at node time ``t``
  [s] with the estimator's CoM state (support-foot ground frame of ``com_side``; None = no
  measurement) and the engine's :class:`GaitCommand`;
- ``reset(side)``; ``side`` (support side it plans with); ``phase`` (None while idle).

So the walking engine, kinematics, logger and analysis see the same /walk/lipm whatever runs.
"""
from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

from nao_walk.lipm.pendulum_model import FootLoad, GaitCommand, PendulumOutput
from nao_walk.lipm.phase import ComState, Side


@runtime_checkable
class WalkingModel(Protocol):
    side: Side

    @property
    def phase(self) -> Any: ...

    def reset(self, side: Side = Side.LEFT) -> None: ...

    def update(self, t: float, com: ComState | None, com_side: Side | None,
               command: GaitCommand, load: FootLoad | None = None) -> PendulumOutput: ...
