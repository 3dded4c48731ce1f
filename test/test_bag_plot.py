"""PNG plots: files exist, are PNGs with content, panels share the time axis, units in labels."""
from __future__ import annotations

import numpy as np
import pytest

from nao_logger.bag_cli import main
from nao_logger.bag_read import Series
from nao_logger.plot import PlotError, panel_unit, plot_panels
from nao_logger.synthetic import walking_bag
from nao_logger.units import unit

PNG = b'\x89PNG\r\n\x1a\n'


def test_cli_plot_panels(tmp_path):
    bag = walking_bag(tmp_path / 'bags', duration_s=2.0)
    out = tmp_path / 'p.png'
    assert main(['plot', str(bag), '/walk/torso_tilt', '--panel', '/sim/push.wrench.force,/cmd_vel.linear.x',
                 '-o', str(out)]) == 0
    data = out.read_bytes()
    assert data.startswith(PNG) and len(data) > 10_000
    assert main(['plot', str(bag), '/walk/lipm.position[nope]', '-o', str(tmp_path / 'q.png')]) == 2
    assert not (tmp_path / 'q.png').exists()


def test_plot_panels_and_units(tmp_path):
    t = np.linspace(0, 1, 50)
    a = Series('/imu.angular_velocity.x', '/imu', t, np.sin(t), 'sensor_msgs/msg/Imu')
    b = Series('/imu.angular_velocity.y', '/imu', t, np.cos(t), 'sensor_msgs/msg/Imu')
    assert panel_unit([a, b]) == 'rad/s'
    out = plot_panels([[a, b], [a]], tmp_path / 'x' / 'f.png', title='t')
    assert out.read_bytes().startswith(PNG)
    with pytest.raises(PlotError):
        plot_panels([[]], tmp_path / 'e.png')


@pytest.mark.parametrize('topic, msgtype, field, expected', [
    ('/joint_states', 'sensor_msgs/msg/JointState', '/joint_states.position[LKneePitch]', 'rad'),
    ('/joint_states', 'sensor_msgs/msg/JointState', '/joint_states.effort[LKneePitch]', 'N m'),
    ('/fsr', 'sensor_msgs/msg/JointState', '/fsr.effort[LFsrFL]', 'N'),
    ('/imu', 'sensor_msgs/msg/Imu', '/imu.linear_acceleration.z', 'm/s^2'),
    ('/sim/ground_truth/torso', 'nav_msgs/msg/Odometry', '/sim/ground_truth/torso.twist.twist.linear.x', 'm/s'),
    ('/sim/push', 'geometry_msgs/msg/WrenchStamped', '/sim/push.wrench.force.y', 'N'),
    ('/walk/lipm', 'sensor_msgs/msg/JointState', '/walk/lipm.position[predicted_vx]', 'm/s'),
    ('/walk/torso_tilt', 'std_msgs/msg/Float64', '/walk/torso_tilt.data', 'rad'),
])
def test_units(topic, msgtype, field, expected):
    assert unit(topic, msgtype, field) == expected
