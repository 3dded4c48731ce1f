"""Shared by the test_scenario_* files: a valid scenario document and variants of it."""
from __future__ import annotations

import yaml

GOOD = """
name: t1
description: a test
duration_s: 20
sim: {noise_enabled: false, dead_time_s: 0, noise_seed: 3, floor_friction: [1, 0.005, 0.0001]}
params: {walking_engine: {step_duration_s: 0.5}}
survive_window_s: 2.5
goal_pose: {x_m: 3.0, y_m: 0.5}
timeline:
  - {t_s: 12, push: {force_N: 30, duration_s: 0.1, direction: lateral_left}}
  - {t_s: 2, cmd_vel: {vx_mps: 0.2}}
  - {t_s: 8, cmd_vel: {vx_mps: 0.3, wz_radps: 0.1}}
  - {t_s: 18, stop: true}
"""


def good(**changes) -> dict:
    """GOOD parsed, with top-level keys replaced or added."""
    data = yaml.safe_load(GOOD)
    data.update(changes)
    return data
