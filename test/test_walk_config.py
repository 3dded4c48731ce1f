"""WalkConfig overlays: a partial walk.yaml file (the tuner's output) read strictly, also by the
nodes through the ROS parameter config_overlay."""
import random

import pytest
import rclpy

from nao_walk.controller.walk_config import WalkConfig, WalkConfigError, read_overrides
from nao_walk.nodes.ros_io import walk_config_parameters


def test_overlay_file_is_read_strictly(tmp_path):
    good = tmp_path / 'tuned.yaml'
    good.write_text('# a tuned set\nswing:\n  step_height_m: 0.035\nspeed:\n  ki_rad_per_m: 0.4\n')
    over = read_overrides(good)
    cfg = WalkConfig.load(over)
    assert cfg.swing.step_height_m == 0.035 and cfg.speed.ki_rad_per_m == 0.4
    assert cfg.swing.reach_fraction == WalkConfig.load().swing.reach_fraction   # untouched
    bad = tmp_path / 'bad.yaml'
    bad.write_text('swing:\n  step_hieght_m: 0.035\n')
    with pytest.raises(WalkConfigError):
        read_overrides(bad)
    flat = tmp_path / 'flat.yaml'
    flat.write_text('step_height_m: 0.035\n')
    with pytest.raises(WalkConfigError):
        read_overrides(flat)


def test_nodes_apply_the_overlay_before_their_parameters(tmp_path, monkeypatch):
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    monkeypatch.setenv('ROS_LOG_DIR', str(tmp_path / 'ros_log'))
    path = tmp_path / 'tuned.yaml'
    path.write_text('swing:\n  step_height_m: 0.035\n  reach_fraction: 0.85\n')
    rclpy.init(domain_id=random.randint(1, 100))
    try:
        node = rclpy.create_node('overlay_test', parameter_overrides=[
            rclpy.parameter.Parameter('config_overlay', value=str(path)),
            rclpy.parameter.Parameter('swing.reach_fraction', value=0.8)])
        cfg = walk_config_parameters(node, ('swing',))
        # the overlay sets the default, an explicit parameter still wins
        assert cfg.swing.step_height_m == 0.035
        assert cfg.swing.reach_fraction == 0.8
        assert node.get_parameter('swing.step_height_m').value == 0.035
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
