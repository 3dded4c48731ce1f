"""Launch plan of a run: node table, node selection, ROS parameters and params file, argv,
environment, domain id, wall budget and run directory name (no ROS)."""
from __future__ import annotations

import random
from pathlib import Path

import yaml

from nao_walk.scenario import launch, node_table
from nao_walk.scenario.spec import parse_scenario

from scenario_cases import good


def test_default_node_table():
    assert [(n.name, n.module, n.role, n.use_sim_time) for n in launch.DEFAULT_NODES] == [
        ('sim_bridge', 'nao_sim_bridge.bridge_node', 'bridge', False),
        ('state_estimator', 'nao_walk.nodes.state_estimator_node', 'walking', True),
        ('lipm_model', 'nao_walk.nodes.lipm_model_node', 'walking', True),
        ('walking_engine', 'nao_walk.nodes.walking_engine_node', 'walking', True),
        ('kinematics', 'nao_walk.nodes.kinematics_node', 'walking', True),
        ('goal_walker', 'nao_walk.nodes.goal_walker_node', 'goal', True),
        ('nao_logger', 'nao_logger.logger_node', 'logger', True)]
    assert node_table.NODE_NAMES == tuple(n.name for n in launch.DEFAULT_NODES)


def test_node_selection_parameters_and_params_file(tmp_path: Path):
    s = parse_scenario(good(nodes=['sim_bridge', 'walking_engine', 'nao_logger']))
    assert [n.name for n in launch.select_nodes(s)] == \
        ['sim_bridge', 'walking_engine', 'nao_logger']
    assert [n.name for n in launch.select_nodes(s, logger=False)] == \
        ['sim_bridge', 'walking_engine']
    bridge, engine, logger = launch.select_nodes(s)
    pb = launch.node_parameters(bridge, s, tmp_path)
    assert 'use_sim_time' not in pb and pb['clock_mode'] == 'lockstep' and pb['dead_time_s'] == 0.0
    assert launch.node_parameters(bridge, s, tmp_path, realtime=True)['realtime_factor'] == 1.0
    assert launch.node_parameters(engine, s, tmp_path) == {'use_sim_time': True,
                                                         'step_duration_s': 0.5}
    assert launch.node_parameters(logger, s, tmp_path)['output_dir'] == str(tmp_path / 'bag')
    text = launch.params_yaml(pb)
    back = yaml.safe_load(text)['/**']['ros__parameters']
    assert back == pb
    assert 'dead_time_s: 0.0' in text          # a decimal point: rcl reads a double


def test_command_env_and_helpers(tmp_path: Path):
    entry = launch.DEFAULT_NODES[0]
    argv = launch.node_command(entry, '/venv/bin/python', tmp_path / 'p.yaml')
    assert argv[:2] == ['/venv/bin/python', '-c']
    assert 'from nao_sim_bridge.bridge_node import main' in argv[2]
    assert argv[3:] == ['--ros-args', '-r', '__node:=sim_bridge', '--params-file',
                        str(tmp_path / 'p.yaml')]
    env = launch.child_env({'_ROS_WHEELS_BOOTSTRAP_COMPLETE': '1', 'PATH': '/bin',
                          'ROS_DOMAIN_ID': '5'}, 42, tmp_path)
    assert '_ROS_WHEELS_BOOTSTRAP_COMPLETE' not in env and env['PATH'] == '/bin'
    assert env['ROS_DOMAIN_ID'] == '42' and env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert env['ROS_LOG_DIR'] == str(tmp_path)
    ids = {launch.random_domain_id(random.Random(k)) for k in range(200)}
    assert min(ids) >= 1 and max(ids) <= 101 and len(ids) > 50
    assert launch.wall_timeout_s(30.0, 10.0) == 360.0
    assert launch.wall_timeout_s(3.0, 0.0, 5.0) == 5.0
    assert launch.run_dir_name('demo', '20261213T120000Z') == '20261213T120000Z_demo'


def test_realtime_bridge_parameters_and_command_without_params_file(tmp_path: Path):
    s = parse_scenario(good(clock_mode='realtime', realtime_factor=0.5, nodes=['sim_bridge']))
    (bridge,) = launch.select_nodes(s)
    p = launch.node_parameters(bridge, s, tmp_path)
    assert p['clock_mode'] == 'realtime' and p['realtime_factor'] == 0.5
    argv = launch.node_command(bridge, 'py')
    assert argv[-1] == '__node:=sim_bridge' and '--params-file' not in argv
    assert launch.wall_timeout_s(10.0, -3.0) == 60.0                 # negative factor: no budget
