"""The whole controller in one process (walker, closed loop) and its configuration loader.
"""
from nao_walk.controller.walk_config import (WalkConfigError, WalkConfig)
from nao_walk.controller.ik_targets import (swing_matrix, torso_rpy)
from nao_walk.controller.walker import (Walker)
from nao_walk.controller.closed_loop import (ControllerOutput, WalkController, RunLog, run)

__all__ = ['ControllerOutput', 'RunLog', 'WalkConfig', 'WalkConfigError', 'WalkController', 'Walker', 'run', 'swing_matrix', 'torso_rpy']
