"""Core types ↔ interface records (:mod:`nao_walk.interfaces.records`), for the walking nodes.

- :class:`PendulumOutput` ↔ :class:`LipmRecord` (/walk/lipm; everything but the in-process
  ``phase`` travels);
- engine state after a cycle → :class:`GaitCommandRecord` (/walk/gait_command) → the
  :class:`GaitCommand` the model uses next cycle, and the estimator's support hint and
  CoM-filter prior (the same rule :class:`nao_walk.controller.closed_loop.WalkController` uses);
- :class:`WalkTargets` → :class:`TargetsRecord` (/walk/targets) → whole-body IK inputs, built
  with the same functions as the in-process loop (bit-identical commands).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nao_walk.controller.ik_targets import SIDE_NAME, swing_pose_matrix, torso_orientation
from nao_walk.estimation.state_estimation import filter_prior_origin
from nao_walk.gait import GaitState, WalkTargets
from nao_walk.interfaces.records import (GAIT_STATES, GaitCommandRecord, LipmRecord, RecordError,
                                         TargetsRecord)
from nao_walk.interfaces.topics import SOLE_FRAMES
from nao_walk.lipm import (ComState, GaitCommand, GaitMode, PendulumOutput, Side, Status, Step,
                           StepCommand)

FRAME_SIDE = {frame: Side(code) for code, frame in SOLE_FRAMES.items()}


def sole_frame(side: Side) -> str:
    return SOLE_FRAMES[int(side)]


def _side(code: int, what: str) -> Side:
    if code not in SOLE_FRAMES:
        raise RecordError(f'{what} {code} is neither +1 nor -1')
    return Side(code)


# --------------------------------------------------------------------------- /walk/lipm
def lipm_record(out: PendulumOutput) -> LipmRecord:
    last = out.last_step if out.last_step is not None else Step(0.0, 0.0, 0.0)
    p, m, n = out.prediction, out.measured, out.model_now
    return LipmRecord(
        t=out.phase_time, t_b=out.t_b, t_e=out.t_e, origin_x=out.origin[0],
        origin_y=out.origin[1], s_x=out.step.x, s_y=out.step.y, s_theta=out.step.theta,
        predicted_vx=n.vx, predicted_vy=n.vy, com_target_x=p.x, com_target_y=p.y,
        target_vx=p.vx, target_vy=p.vy, model_x=n.x, model_y=n.y, measured_x=m.x,
        measured_y=m.y, measured_vx=m.vx, measured_vy=m.vy, elapsed=out.elapsed_s,
        support=int(out.side), active=out.active, switched=out.switched,
        final_phase=out.final_phase, stood=out.stood, closed_loop=out.closed_loop,
        status=int(out.status), last_s_x=last.x, last_s_y=last.y, last_s_theta=last.theta)


def pendulum_output(rec: LipmRecord, stamp_ns: int) -> PendulumOutput:
    """The model output a /walk/lipm record describes (``t`` = its stamp [s])."""
    return PendulumOutput(
        t=stamp_ns * 1e-9, side=_side(rec.support, 'support'), active=rec.active,
        phase_time=rec.t, t_b=rec.t_b, t_e=rec.t_e, step=Step(rec.s_x, rec.s_y, rec.s_theta),
        origin=(rec.origin_x, rec.origin_y), status=Status(rec.status),
        prediction=ComState(rec.com_target_x, rec.com_target_y, rec.target_vx, rec.target_vy),
        model_now=ComState(rec.model_x, rec.model_y, rec.predicted_vx, rec.predicted_vy),
        measured=ComState(rec.measured_x, rec.measured_y, rec.measured_vx, rec.measured_vy),
        elapsed_s=rec.elapsed, closed_loop=rec.closed_loop, switched=rec.switched,
        last_step=Step(rec.last_s_x, rec.last_s_y, rec.last_s_theta) if rec.switched else None,
        final_phase=rec.final_phase, stood=rec.stood)


# --------------------------------------------------------------------------- /walk/gait_command
def gait_command_record(cmd: GaitCommand, model_side: Side, targets: WalkTargets,
                        gait_reset: bool = False) -> GaitCommandRecord:
    """The engine's command for the next cycle plus the facts of this cycle the estimator needs
    (model support side, double support, CoM target, pendulum origin, a gait reset)."""
    c, o = cmd.command, cmd.other_sole
    return GaitCommandRecord(
        mode=int(cmd.mode), vx=c.vx, vy=c.vy, wz=c.wz, support=int(cmd.support), other_x=o.x,
        other_y=o.y, other_yaw=o.theta, final_allowed=cmd.final_allowed,
        model_support=int(model_side), double_support=targets.double_support,
        com_target_x=targets.com[0], com_target_y=targets.com[1], origin_x=targets.origin[0],
        origin_y=targets.origin[1], gait_reset=gait_reset)


def gait_command(rec: GaitCommandRecord, stamp_ns: int) -> GaitCommand:
    if rec.mode not in tuple(int(m) for m in GaitMode):
        raise RecordError(f'gait command mode {rec.mode} out of range')
    return GaitCommand(mode=GaitMode(rec.mode), command=StepCommand(rec.vx, rec.vy, rec.wz),
                       support=_side(rec.support, 'support'),
                       other_sole=Step(rec.other_x, rec.other_y, rec.other_yaw),
                       final_allowed=rec.final_allowed, stamp_ns=stamp_ns)


@dataclass(frozen=True)
class EstimatorHint:
    """What the estimator takes from the previous cycle: the model's support side, the
    CoM-filter prior origin (x, y) [m] and whether the gait was reset (restart the filters)."""

    support: Side
    prior_origin: tuple[float, float]
    gait_reset: bool = False


def estimator_hint(rec: GaitCommandRecord) -> EstimatorHint:
    return EstimatorHint(_side(rec.model_support, 'model_support'),
                         filter_prior_origin(rec.double_support,
                                             (rec.com_target_x, rec.com_target_y),
                                             (rec.origin_x, rec.origin_y)),
                         rec.gait_reset)


# --------------------------------------------------------------------------- /walk/targets
def targets_record(tg: WalkTargets) -> TargetsRecord:
    sw = tg.swing
    return TargetsRecord(
        support=int(tg.support), state=GAIT_STATES.index(tg.state.value), com_x=tg.com[0],
        com_y=tg.com[1], com_z=tg.com[2], com_vx=tg.com_velocity[0], com_vy=tg.com_velocity[1],
        swing_x=sw.x, swing_y=sw.y, swing_z=sw.z, swing_yaw=sw.yaw, torso_roll=tg.torso_roll,
        torso_pitch=tg.torso_pitch, arm_swing_left=tg.arm_swing[0],
        arm_swing_right=tg.arm_swing[1], stiffness=tg.stiffness,
        double_support=tg.double_support)


@dataclass(frozen=True)
class IkInputs:
    """Arguments of :meth:`nao_walk.kinematics.walk_kinematics.WalkKinematics.solve`."""

    support: str                          # 'left' | 'right'
    com: tuple[float, float, float]
    swing_sole: NDArray[np.float64]       # 4x4
    torso_rpy: tuple[float, float, float]
    hip_pitch_lean: float
    arm_swing: tuple[float, float]
    stiffness: float


def ik_inputs(rec: TargetsRecord) -> IkInputs:
    return IkInputs(
        support=SIDE_NAME[_side(rec.support, 'support')], com=(rec.com_x, rec.com_y, rec.com_z),
        swing_sole=swing_pose_matrix(rec.swing_x, rec.swing_y, rec.swing_z, rec.swing_yaw),
        torso_rpy=torso_orientation(rec.torso_roll, rec.swing_yaw),
        hip_pitch_lean=rec.torso_pitch, arm_swing=(rec.arm_swing_left, rec.arm_swing_right),
        stiffness=min(max(rec.stiffness, 0.0), 1.0))


def gait_state(rec: TargetsRecord) -> GaitState:
    if not 0 <= rec.state < len(GAIT_STATES):
        raise RecordError(f'gait state code {rec.state} out of range')
    return GaitState(GAIT_STATES[rec.state])
