"""Walking engine and pendulum model chained in one process, as the node graph chains them.

Per cycle (the ``walking_engine`` and ``lipm_model`` nodes do the same over
/walk/gait_command and /walk/lipm)::

    command = engine.gait_command()                     # from the engine's previous cycle
    output  = model.update(t, com, com_side, command)   # LIPM phase, switch, prediction
    targets = engine.update(t, output)                  # swing foot, PI tilt, targets

Used by :mod:`nao_walk.controller.closed_loop`, tests and benchmarks. No rclpy here.
"""
from __future__ import annotations

from nao_walk.gait.engine import CommandResult, GaitParams, GaitState, WalkingEngine, WalkTargets
from nao_walk.lipm.phase import ComState, LipmParams, PendulumPhase, Side
from nao_walk.lipm.pendulum_model import FootLoad, PendulumModel, PendulumModelParams, PendulumOutput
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

    def update(self, t: float, com: ComState | None, com_side: Side | None = None,
               fallen: bool = False, load: FootLoad | None = None) -> WalkTargets:
        """One cycle at ``t`` [s] with the filtered CoM state in the ground frame of
        ``com_side`` (default: the model's support side)."""
        self.output = self.model.update(t, com, com_side, self.engine.gait_command(), load)
        return self.engine.update(t, self.output, fallen=fallen)

    def set_command(self, vx: float, vy: float = 0.0, wz: float = 0.0) -> CommandResult:
        return self.engine.set_command(vx, vy, wz)

    def request_start(self) -> None:
        self.engine.request_start()

    def request_stop(self, reason: str = 'stop requested') -> None:
        self.engine.request_stop(reason)

    def reset(self) -> None:
        self.engine.reset()
        self.model.reset(self.engine.i.side)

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
