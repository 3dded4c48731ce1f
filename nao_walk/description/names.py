"""Names and constants of the NAO that several layers share, each defined once.

Joint names and geometry come from the URDF (:mod:`nao_walk.description.robot_model`); the
facts here come from ``config/robot.yaml``: the FSR cell names, the sole frames of the two
sides (REP-120 ``l_sole``/``r_sole``), the standing posture and the DCM cycle.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from nao_walk.description.resources import load_config
from nao_walk.description.robot_model import JOINT_NAMES

_ROBOT = load_config('robot')

FSR_NAMES: tuple[str, ...] = tuple(_ROBOT['fsr']['cells'])
"""The 8 FSR cells, left foot front-left, front-right, rear-left, rear-right, then right foot."""

DCM_CYCLE_S: float = float(_ROBOT['timing']['dcm_cycle_s'])
"""Nominal controller/DCM cycle [s] (V3.3-V5: 10 ms). The nodes take their time steps from the
message stamps; this is the fallback before the first stamp and the watchdog period."""

SIDES = ('left', 'right')
SOLE_FRAME: dict[str, str] = {'left': 'l_sole', 'right': 'r_sole'}
"""Sole frame (REP-120) of each side; the support-foot ground frame is named after it."""
FRAME_SIDE: dict[str, str] = {frame: side for side, frame in SOLE_FRAME.items()}


def standing_posture() -> NDArray[np.float64]:
    """The 26 standing joint angles [rad] of ``config/robot.yaml`` in JOINT_NAMES order."""
    joints = _ROBOT['standing_posture']['joints_rad']
    return np.array([float(joints[n]) for n in JOINT_NAMES])
