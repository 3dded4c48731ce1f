"""Fake hardware helpers: torso angles, parameter files of scenario-started fakes."""
from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from nao_sim_bridge.fake_robot import ros_params_file, torso_angles


def test_torso_angles_of_roll_and_pitch():
    a = 0.3
    roll = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    pitch = np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])
    np.testing.assert_allclose(torso_angles(roll.ravel()), [a, 0.0], atol=1e-12)
    np.testing.assert_allclose(torso_angles(pitch.ravel()), [0.0, a], atol=1e-12)


def test_ros_params_file(tmp_path):
    f = tmp_path / 'p.yaml'
    f.write_text(yaml.safe_dump({'/**': {'ros__parameters': {'pace': 'lockstep', 'x': 1.5}}}))
    rest = ['--ros-args', '-r', '__node:=fake_lola', '--params-file', str(f)]
    assert ros_params_file(rest) == {'pace': 'lockstep', 'x': 1.5}
    assert ros_params_file(['--ros-args']) == {}
