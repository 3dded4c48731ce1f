"""Localhost discovery by default: the rule, and that every node entry point applies it before
rclpy creates its context; plus the measured fact that DDS security is not in these wheels."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest
import rclpy

from nao_walk.interfaces.discovery import RANGE_VARIABLE, default_to_localhost


def test_localhost_unless_the_environment_says_otherwise():
    env: dict[str, str] = {}
    assert default_to_localhost(env) == 'LOCALHOST' and env == {RANGE_VARIABLE: 'LOCALHOST'}
    env = {RANGE_VARIABLE: ''}
    assert default_to_localhost(env) == 'LOCALHOST' and env[RANGE_VARIABLE] == 'LOCALHOST'
    env = {RANGE_VARIABLE: 'SUBNET'}
    assert default_to_localhost(env) == 'SUBNET' and env == {RANGE_VARIABLE: 'SUBNET'}
    env = {'ROS_LOCALHOST_ONLY': '0'}                       # the deprecated switch, set explicitly
    assert default_to_localhost(env) == '' and RANGE_VARIABLE not in env


class _Init(Exception):
    """Raised by the patched rclpy.init: the entry point got that far."""


def _entry_points():
    from nao_logger import foxglove_live, logger_node
    from nao_sim_bridge import bridge_node, robot_node
    from nao_walk.nodes import ros_io, walking_controller
    return {
        'spin_node (state_estimator, lipm_model, walking_engine, kinematics, goal_walker)':
            lambda: ros_io.spin_node(lambda: None, []),
        'walking_controller': lambda: walking_controller.main([]),
        'sim_bridge': lambda: bridge_node.main([]),
        'lola_bridge / naoqi_bridge': lambda: robot_node.run_bridge_node(lambda: None, 'x', []),
        'nao_logger': lambda: logger_node.main([]),
        'nao_foxglove': lambda: foxglove_live.main([]),
    }


@pytest.mark.parametrize('name', list(_entry_points()))
@pytest.mark.parametrize('preset', [None, 'SUBNET'])
def test_entry_points_default_to_localhost_before_rclpy_init(name, preset, monkeypatch):
    seen = []

    def init(*args, **kwargs):
        seen.append(os.environ.get(RANGE_VARIABLE))
        raise _Init
    monkeypatch.setattr(rclpy, 'init', init)
    monkeypatch.delenv('ROS_LOCALHOST_ONLY', raising=False)
    if preset is None:
        monkeypatch.delenv(RANGE_VARIABLE, raising=False)
    else:
        monkeypatch.setenv(RANGE_VARIABLE, preset)
    with pytest.raises(_Init):
        _entry_points()[name]()
    assert seen == [preset or 'LOCALHOST']


def test_dds_security_is_not_available_in_these_wheels(tmp_path):
    """SROS2 needs Fast DDS built with -DSECURITY=ON; the pip wheels' is not (measured: the same error
    with a complete keystore made with openssl). If this starts failing, security works: ship a keystore."""
    (tmp_path / 'keystore' / 'enclaves' / 'probe').mkdir(parents=True)
    env = {k: v for k, v in os.environ.items() if k != '_ROS_WHEELS_BOOTSTRAP_COMPLETE'}
    env.update(ROS_DOMAIN_ID='77', ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_LOG_DIR=str(tmp_path),
               ROS_SECURITY_ENABLE='true', ROS_SECURITY_STRATEGY='Enforce',
               ROS_SECURITY_KEYSTORE=str(tmp_path / 'keystore'), ROS_SECURITY_ENCLAVE_OVERRIDE='/probe')
    code = ('import rclpy\nrclpy.init()\ntry:\n    rclpy.create_node("probe")\n    print("CREATED")\n'
            'except Exception as exc:\n    print("FAILED", exc)\n')
    out = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True, text=True, timeout=60)
    assert "This Fast DDS version doesn't have the security libraries" in out.stdout, out.stdout + out.stderr


def test_links_matched_needs_the_named_readers_discovered_and_every_discovered_one_matched():
    from types import SimpleNamespace as NS
    from nao_walk.interfaces.discovery import links_matched

    class FakeNode:
        def __init__(self, readers):
            self.readers = readers

        def get_subscriptions_info_by_topic(self, topic):
            return [NS(node_name=n) for n in self.readers.get(topic, [])]

    pub = NS(topic_name='/walk/com_state', get_subscription_count=lambda: 1)
    recorder_only = FakeNode({'/walk/com_state': ['nao_scenario']})
    both = FakeNode({'/walk/com_state': ['nao_scenario', 'lipm_model']})
    assert not links_matched(recorder_only, [(pub, ('lipm_model',))])   # the model not seen yet
    assert not links_matched(both, [(pub, ('lipm_model',))])            # seen, 1 of 2 matched
    pub2 = NS(topic_name='/walk/com_state', get_subscription_count=lambda: 2)
    assert links_matched(both, [(pub2, ('lipm_model',))])
    nobody = NS(topic_name='/imu', get_subscription_count=lambda: 0)
    assert not links_matched(FakeNode({}), [(nobody, ())])
    assert links_matched(FakeNode({}), [(nobody, ())], at_least=0)      # the bridge's /imu rule
