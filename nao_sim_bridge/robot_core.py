"""What a real-robot bridge does between the controller and the motors, without I/O (numpy only).

:class:`RobotBridgeCore` owns the timed-command engine (:class:`~nao_sim_bridge.dcm_engine.DcmEngine`,
the same DCM semantics as the simulation: /joint_commands' frame_id selects the combination
mode, points are interpolated, values clamped to the URDF joint limits) and the stiffness
supervisor (:mod:`nao_sim_bridge.safety`). Per robot cycle at robot time t [s]:

1. :meth:`sensors` with the measured joint positions and stiffness: on the first cycle the
   engine is anchored at the measured posture (nothing moves on connect), later it is stepped
   to t;
2. :meth:`command` for each controller message (any time between cycles);
3. :meth:`output`: positions = engine output at t clamped into [lower, upper], stiffness =
   the supervisor's ramped value; re-anchors at the measurement when the supervisor re-arms and
   drops pending points when it starts to hold.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from nao_walk.description.robot_model import JOINT_NAMES
from nao_sim_bridge.dcm_engine import Channel, CommandResult, DcmEngine, Mode
from nao_sim_bridge.safety import SafetyConfig, SafetyOutput, StiffnessSupervisor

Array = NDArray[np.float64]
STAMP_RESOLUTION_S = 1e-9   # stamps are integer nanoseconds


@dataclass(frozen=True)
class CycleOutput:
    """Set-points of one cycle (26 each, JOINT_NAMES order) and the supervisor's decision."""

    positions: Array
    stiffness: Array
    safety: SafetyOutput


class RobotBridgeCore:
    """Engine + limits + safety of one robot (see module docstring)."""

    def __init__(self, lower: Sequence[float], upper: Sequence[float], cycle_s: float,
                 safety: SafetyConfig | None = None) -> None:
        self.lower = np.asarray(lower, dtype=float).reshape(len(JOINT_NAMES))
        self.upper = np.asarray(upper, dtype=float).reshape(len(JOINT_NAMES))
        self.cycle_s = float(cycle_s)
        self.safety_config = safety or SafetyConfig()
        self.engine = DcmEngine(JOINT_NAMES, self.lower, self.upper,
                                initial_stiffness=self.safety_config.start_stiffness,
                                cycle_s=self.cycle_s)
        self.supervisor = StiffnessSupervisor(self.safety_config, len(JOINT_NAMES), self.cycle_s)
        self.started = False
        self.time_s = 0.0
        self._q_meas = np.zeros(len(JOINT_NAMES))
        self._k_meas = np.zeros(len(JOINT_NAMES))

    def clamp(self, positions: Array) -> Array:
        """Positions clamped into the joint limits [rad]."""
        return np.clip(np.asarray(positions, dtype=float), self.lower, self.upper)

    def sensors(self, t: float, joint_position: Array, joint_stiffness: Array) -> None:
        """A new robot cycle at time ``t`` [s] with its measurements."""
        self._q_meas = np.nan_to_num(np.asarray(joint_position, dtype=float))
        self._k_meas = np.clip(np.nan_to_num(np.asarray(joint_stiffness, dtype=float)), 0, 1)
        if not self.started or t < self.time_s:
            self.engine.reset(self.clamp(self._q_meas), self.safety_config.start_stiffness, t=t)
            self.started = True
        else:
            self.engine.step(t)
        self.time_s = t

    def command(self, names: Sequence[str], times_from_start: Sequence[float],
                values: Sequence[Sequence[float]], stamp_s: float | None, mode: Mode,
                channel: Channel) -> CommandResult:
        """A controller command (JointTrajectory layout; ``stamp_s`` None/0 = now)."""
        t0 = self.time_s if not stamp_s else float(stamp_s)
        if abs(t0 - self.time_s) <= STAMP_RESOLUTION_S:
            t0 = self.time_s
        self.supervisor.command_seen(self.time_s)
        if not times_from_start:
            return CommandResult(True, 'empty answer')
        return self.engine.command_trajectory(names, times_from_start, values, t0, mode, channel)

    def keepalive(self) -> None:
        """An empty answer: the controller is alive."""
        self.supervisor.command_seen(self.time_s)

    def stop(self, reason: str) -> None:
        self.supervisor.request_stop(reason)

    def output(self, angles_rad: Array) -> CycleOutput:
        """Set-points for the present cycle (``angles_rad`` = torso x, y angles for the fall
        check)."""
        _, k_cmd = self.engine.current()
        so = self.supervisor.update(self.time_s, self._k_meas, k_cmd, angles_rad)
        if so.rearm:
            self.engine.reset(self.clamp(self._q_meas), None)
        elif so.hold:
            self.engine.reset(None, None)       # drop pending points, hold the set-points
        q, _ = self.engine.current()
        return CycleOutput(self.clamp(q), so.stiffness, so)
