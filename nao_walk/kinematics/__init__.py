"""Kinematics core (thesis 6): forward kinematics and CoM, analytic leg and arm IK, whole-body IK.
"""
from nao_walk.kinematics.body import (Kinematics)
from nao_walk.kinematics.leg_geometry import (LegIkError, LegGeometry)
from nao_walk.kinematics.leg_ik import (LegIkResult, LegPairIkResult, LegIk)
from nao_walk.kinematics.arm_geometry import (ArmIkError, ArmGeometry)
from nao_walk.kinematics.arm_ik import (ArmIkResult, ArmIk)
from nao_walk.kinematics.whole_body_ik import (WholeBodyIkError, BodyTargets, WholeBodyResult, WholeBodyIk)
from nao_walk.kinematics.walk_kinematics import (WalkKinematics)

__all__ = ['ArmGeometry', 'ArmIk', 'ArmIkError', 'ArmIkResult', 'BodyTargets', 'Kinematics', 'LegGeometry', 'LegIk', 'LegIkError', 'LegIkResult', 'LegPairIkResult', 'WalkKinematics', 'WholeBodyIk', 'WholeBodyIkError', 'WholeBodyResult']
