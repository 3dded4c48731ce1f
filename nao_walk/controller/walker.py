"""Walking engine and pendulum model chained in one process, as the node graph chains them.

Per cycle (the ``lipm_model`` and ``walking_engine`` nodes do the same over /walk/lipm and
/walk/gait_command)::

    output  = model.update(t, com, com_side, command)   # LIPM phase, switch, prediction
    targets = engine.update(t, output)                  # swing foot, PI tilt, targets
    command = engine.gait_command()                     # feedback for the next cycle

The command is taken right after the engine's cycle, as the engine node publishes it: start,
stop and velocity requests that arrive between two cycles reach the model one cycle after the
engine, in process as in the graph. The first cycle runs with the model node's initial
command (idle).

Used by :mod:`nao_walk.controller.closed_loop`, tests and benchmarks. No rclpy here.
"""
from __future__ import annotations

from nao_walk.gait.engine import CommandResult, GaitParams, GaitState, WalkingEngine, WalkTargets
from nao_walk.lipm.phase import ComState, LipmParams, PendulumPhase, Side
from nao_walk.lipm.pendulum_model import (FootLoad, GaitCommand, PendulumModel, PendulumModelParams,
                                          PendulumOutput)
from nao_walk.gait.speed_controller import SpeedParams
from nao_walk.gait.swing_foot import SwingParams


class Walker:
    """:class:`WalkingEngine` + :class:`PendulumModel` (see the module docstring)."""

    def __init__(self, lipm_params: LipmParams | None = None, gait: GaitParams | None = None,
                 swing: SwingParams | None = None, speed: SpeedParams | None = None,
                 model: PendulumModelParams | None = None) -> None:
        self.engine = WalkingEngine(lipm_params, gait, swing, speed)
        self.model = PendulumModel(self.engine.lp, model)
        self.output: PendulumOutput | None = None
        self.command = GaitCommand()

    def update(self, t: float, com: ComState | None, com_side: Side | None = None,
               fallen: bool = False, load: FootLoad | None = None) -> WalkTargets:
        """One cycle at ``t`` [s] with the filtered CoM state in the ground frame of
        ``com_side`` (default: the model's support side)."""
        self.output = self.model.update(t, com, com_side, self.command, load)
        targets = self.engine.update(t, self.output, fallen=fallen)
        self.command = self.engine.gait_command()
        return targets

    def set_command(self, vx: float, vy: float = 0.0, wz: float = 0.0) -> CommandResult:
        return self.engine.set_command(vx, vy, wz)

    def request_start(self) -> None:
        self.engine.request_start()

    def request_stop(self, reason: str = 'stop requested') -> None:
        self.engine.request_stop(reason)

    def reset(self) -> None:
        self.engine.reset()
        self.model.reset(self.engine.i.side)
        self.command = self.engine.gait_command()

    @property
    def state(self) -> GaitState:
        return self.engine.state

    @property
    def support(self) -> Side:
        """Support side the model plans with (what /walk/lipm tells the estimator)."""
        return self.model.side

    @property
    def phase(self) -> PendulumPhase | None:
        return self.model.phase

    @property
    def gp(self) -> GaitParams:
        return self.engine.gp

    @property
    def sp(self) -> SwingParams:
        return self.engine.sp

    @property
    def lp(self) -> LipmParams:
        return self.engine.lp
