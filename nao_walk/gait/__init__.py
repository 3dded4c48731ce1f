"""Gait logic: the walking engine state machine, swing foot trajectory, speed (torso tilt) control.
"""
from nao_walk.gait.swing_foot import (SwingFootError, SwingParams, FootPose, blend, swing_pose, phase_progress)
from nao_walk.gait.speed_controller import (SpeedControllerError, SpeedParams, SpeedController, PhaseVelocityMean)
from nao_walk.gait.engine import (GaitError, GaitState, GaitParams, CommandResult, WalkTargets, WalkingEngine)

__all__ = ['CommandResult', 'FootPose', 'GaitError', 'GaitParams', 'GaitState', 'PhaseVelocityMean', 'SpeedController', 'SpeedControllerError', 'SpeedParams', 'SwingFootError', 'SwingParams', 'WalkTargets', 'WalkingEngine', 'blend', 'phase_progress', 'swing_pose']
