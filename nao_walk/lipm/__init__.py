"""The 3D linear inverted pendulum (thesis 5.3.2, 8.2, 8.4) and the per-phase pendulum model.
"""
from nao_walk.lipm.types import (LipmError, Side, Status, LipmParams, ComState, Step, StepCommand, SwitchTimes, XPlan, PendulumPhase)
from nao_walk.lipm.exact_flow import (flow, zmp)
from nao_walk.lipm.phase import (solve_switch_times, widen_lateral_offset, fit_y, plan_x, commanded_step, origin_y, lateral_origin_shift, update_from_measurement, com_at, next_phase_com_in_current, predict, to_next_frame)
from nao_walk.lipm.alternative import (fit_x_window, alternative_step, plan_x_alternative, AlternativeXEstimator)
from nao_walk.lipm.pendulum_model import (PendulumModelError, GaitMode, PendulumModelParams, GaitCommand, PendulumOutput, inverse_step, PendulumModel)

__all__ = ['AlternativeXEstimator', 'ComState', 'GaitCommand', 'GaitMode', 'LipmError', 'LipmParams', 'PendulumModel', 'PendulumModelError', 'PendulumModelParams', 'PendulumOutput', 'PendulumPhase', 'Side', 'Status', 'Step', 'StepCommand', 'SwitchTimes', 'XPlan', 'alternative_step', 'com_at', 'commanded_step', 'fit_x_window', 'fit_y', 'flow', 'inverse_step', 'lateral_origin_shift', 'next_phase_com_in_current', 'origin_y', 'plan_x', 'plan_x_alternative', 'predict', 'solve_switch_times', 'to_next_frame', 'update_from_measurement', 'widen_lateral_offset', 'zmp']
