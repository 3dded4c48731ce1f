"""The NAO as data: URDF loading (RobotModel), rigid transforms, resource paths, the MuJoCo spec.

A leaf: imports numpy/yaml only, so the simulator and the logger may use it.
"""
from nao_walk.description.resources import (ResourceNotFoundError)
from nao_walk.description.robot_model import (UrdfError, Joint, Link, RobotModel)

__all__ = ['Joint', 'Link', 'ResourceNotFoundError', 'RobotModel', 'UrdfError']
