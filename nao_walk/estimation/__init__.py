"""State estimation (thesis 8.2): torso tilt and CoM Kalman filters, support foot, odometry, falls.
"""
from nao_walk.estimation.tilt_filter import (TiltFilterError, TiltFilterParams, TiltFilter, accelerometer_tilt, ground_rotation, project_com)
from nao_walk.estimation.support_foot import (SupportFootError, Contact, SupportParams, SupportEstimate, foot_cop, foot_forces, SupportFootDetector)
from nao_walk.estimation.odometry import (OdometryError, compose, planar_step, FootstepOdometry)
from nao_walk.estimation.load_odometry import (LoadOdometry, OdometryParams, invert, world_yaw_rate)
from nao_walk.estimation.com_filter import (ComFilterError, ComFilterParams, lipm_transition, ComKalman1D, ComFilter, ComEstimate, ComEstimator)
from nao_walk.estimation.state_estimation import (Estimate, StateEstimator, filter_prior_origin)
from nao_walk.estimation.fall_detector import (FallParams, FallDetector)

__all__ = ['ComEstimate', 'ComEstimator', 'ComFilter', 'ComFilterError', 'ComFilterParams', 'ComKalman1D', 'Contact', 'Estimate', 'FallDetector', 'FallParams', 'FootstepOdometry', 'LoadOdometry', 'OdometryParams', 'foot_forces', 'invert', 'world_yaw_rate', 'OdometryError', 'StateEstimator', 'SupportEstimate', 'SupportFootDetector', 'SupportFootError', 'SupportParams', 'TiltFilter', 'TiltFilterError', 'TiltFilterParams', 'accelerometer_tilt', 'compose', 'filter_prior_origin', 'foot_cop', 'ground_rotation', 'lipm_transition', 'planar_step', 'project_com']
