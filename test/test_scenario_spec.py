"""Scenario YAML parsing and validation, loading by path or name, re-exported names (no ROS)."""
from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from nao_walk.scenario import launch as scenario_launch
from nao_walk.scenario import node_table
from nao_walk.scenario import spec
from nao_walk.scenario import types as scenario_types
from nao_walk.scenario.spec import ScenarioError, parse_scenario

from scenario_cases import GOOD, good


def test_good_scenario_parses_with_types_and_sorted_events():
    s = parse_scenario(yaml.safe_load(GOOD))
    assert s.name == 't1' and s.duration_s == 20.0 and s.clock_mode == 'lockstep'
    assert [e.kind for e in s.events] == ['cmd_vel', 'cmd_vel', 'push', 'stop']
    assert [e.t_s for e in s.events] == [2.0, 8.0, 12.0, 18.0]
    assert s.events[0].cmd_vel == spec.CmdVel(0.2, 0.0, 0.0)
    # ints become floats where config/sim.yaml declares a float (rcl parameter types must match)
    assert s.sim == {'noise_enabled': False, 'dead_time_s': 0.0, 'noise_seed': 3,
                     'floor_friction': [1.0, 0.005, 0.0001]}
    assert isinstance(s.sim['dead_time_s'], float) and isinstance(s.sim['noise_seed'], int)
    assert s.params == {'walking_engine': {'step_duration_s': 0.5}}
    assert s.goal_pose == (3.0, 0.5, 0.0) and s.survive_window_s == 2.5
    assert s.nodes == tuple(n for n in spec.NODE_NAMES if n != 'goal_walker')


def test_kill_event():
    s = parse_scenario(good(timeline=[{'t_s': 4, 'kill': 'kinematics'}]))
    assert s.events[0].kind == 'kill' and s.events[0].node == 'kinematics'
    assert s.walking_interval() is None


@pytest.mark.parametrize('changes, message', [
    ({'duration_s': 0}, 'duration_s: must be > 0'),
    ({'duration_s': 'long'}, 'duration_s: expected a number'),
    ({'duration_s': float('nan')}, 'must be finite'),
    ({'speed': 3}, 'unknown key(s) speed'),
    ({'clock_mode': 'fast'}, 'clock_mode: expected one of'),
    ({'name': 'a b'}, 'name: expected a word'),
    ({'timeline': {'t_s': 1}}, 'timeline: expected a list'),
    ({'timeline': [{'cmd_vel': {}}]}, 'timeline[0]: missing t_s'),
    ({'timeline': [{'t_s': 30, 'stop': True}]}, 'after the end'),
    ({'timeline': [{'t_s': -1, 'stop': True}]}, 'must be >= 0'),
    ({'timeline': [{'t_s': 1}]}, 'needs exactly one of'),
    ({'timeline': [{'t_s': 1, 'stop': True, 'cmd_vel': {}}]}, 'needs exactly one of'),
    ({'timeline': [{'t_s': 1, 'stop': False}]}, 'stop: expected true'),
    ({'timeline': [{'t_s': 1, 'cmd_vel': {'vx': 0.2}}]}, 'unknown key(s) vx'),
    ({'timeline': [{'t_s': 1, 'cmd_vel': {'vx_mps': 'fast'}}]}, 'vx_mps: expected a number'),
    ({'timeline': [{'t_s': 1, 'push': {'force_N': 30, 'duration_s': 0.1}}]}, 'missing direction'),
    ({'timeline': [{'t_s': 1, 'push': {'force_N': -30, 'duration_s': 0.1,
                                       'direction': 'frontal'}}]}, 'force_N: must be > 0'),
    ({'timeline': [{'t_s': 1, 'push': {'force_N': 30, 'duration_s': 0,
                                       'direction': 'frontal'}}]}, 'duration_s: must be > 0'),
    ({'timeline': [{'t_s': 1, 'push': {'force_N': 30, 'duration_s': 0.1,
                                       'direction': 'up'}}]}, "unknown 'up'"),
    ({'timeline': [{'t_s': 1, 'push': {'force_N': 30, 'duration_s': 0.1,
                                       'direction': [0, 0, 0]}}]}, 'must not be zero'),
    ({'timeline': [{'t_s': 1, 'push': {'force_N': 30, 'duration_s': 0.1,
                                       'direction': [1, 0]}}]}, 'expected a name or [x, y, z]'),
    ({'timeline': [{'t_s': 1, 'push': {'force_N': 30, 'duration_s': 0.1, 'direction': 'frontal',
                                       'body': 'a@b'}}]}, 'body: expected a body name'),
    ({'timeline': [{'t_s': 1, 'push': {'force_N': 30, 'duration_s': 0.1, 'direction': 'frontal',
                                       'frame': 'robot'}}]}, "expected 'heading' or 'world'"),
    ({'sim': {'gravity': 9.81}}, 'sim: unknown key(s) gravity'),
    ({'sim': {'dead_time_s': True}}, 'sim.dead_time_s: expected a number'),
    ({'sim': {'noise_enabled': 1}}, 'sim.noise_enabled: expected true/false'),
    ({'sim': {'noise_seed': 1.5}}, 'sim.noise_seed: expected an integer'),
    ({'sim': {'floor_friction': [1, 2]}}, 'expected a list of 3 numbers'),
    ({'sim': {'clock_mode': 'realtime'}, 'clock_mode': 'lockstep'}, 'contradicts'),
    ({'params': {'planner': {}}}, 'params: unknown key(s) planner'),
    ({'params': {'walking_engine': {'gains': {'kp': 1}}}}, 'expected a scalar or a list'),
    ({'nodes': ['sim_bridge', 'rviz']}, 'nodes: unknown rviz'),
    ({'nodes': ['nao_logger']}, 'sim_bridge is required'),
    ({'goal_pose': {'x_m': 1, 'z_m': 0}}, 'goal_pose: unknown key(s) z_m'),
    ({'timeline': [{'t_s': 1, 'kill': 'sim_bridge'}]}, 'kill: expected a node name other than'),
    ({'timeline': [{'t_s': 1, 'kill': 'rviz'}]}, 'kill: expected a node name other than'),
    ({'nodes': ['sim_bridge'], 'timeline': [{'t_s': 1, 'kill': 'kinematics'}]},
     'kill: kinematics is not in nodes'),
    ({'services': {'start': '/walk/start'}}, 'unknown key'),
])
def test_bad_scenarios_are_rejected_with_the_field_named(changes, message):
    with pytest.raises(ScenarioError) as err:
        parse_scenario(good(**changes))
    assert message in str(err.value)


def test_top_level_must_be_a_mapping_with_duration():
    with pytest.raises(ScenarioError, match='expected a mapping'):
        parse_scenario(['duration_s', 3])
    with pytest.raises(ScenarioError, match='missing duration_s'):
        parse_scenario({'name': 'x'})


def test_sim_clock_mode_moves_to_the_scenario_and_nodes_keep_table_order():
    s = parse_scenario({'duration_s': 1, 'sim': {'clock_mode': 'realtime'},
                        'nodes': ['nao_logger', 'sim_bridge']}, default_name='stem')
    assert s.name == 'stem' and s.clock_mode == 'realtime' and 'clock_mode' not in s.sim
    assert s.nodes == ('sim_bridge', 'nao_logger')


def test_shipped_scenarios_are_valid():
    names = spec.available_scenarios()
    for required in ('demo', 'stand', 'walk_in_place', 'forward_0p2', 'push_lateral',
                     'push_frontal', 'goal_course'):
        assert required in names
    for name in names:
        s = spec.load_scenario(name)
        assert s.name == name
    demo = spec.load_scenario('demo')
    assert demo.walking_interval() == (2.0, 22.0) and demo.command_at(5.0).vx_mps == 0.3
    assert demo.pushes[0].push.direction == 'lateral_left' and demo.pushes[0].t_s == 12.0
    assert spec.load_scenario('stand.yaml').duration_s == 10.0
    assert spec.load_scenario('forward_0p2').walking_interval() == (1.0, 21.0)
    assert spec.load_scenario('push_frontal').pushes[0].push.force_world(0.0)[0] < 0
    course = [e.goal for e in spec.load_scenario('goal_course').events if e.kind == 'goal']
    assert len(course) >= 3 and (course[-1].x_m, course[-1].y_m) == (0.0, 0.0)


def test_load_errors_name_the_file(tmp_path: Path):
    with pytest.raises(ScenarioError, match='neither a file nor a shipped scenario'):
        spec.load_scenario('no_such_scenario')
    bad = tmp_path / 'bad.yaml'
    bad.write_text('duration_s: [1, 2\n')
    with pytest.raises(ScenarioError, match='not valid YAML'):
        spec.load_scenario(str(bad))
    bad.write_text('duration_s: -1\n')
    with pytest.raises(ScenarioError, match=r'bad\.yaml: duration_s: must be > 0'):
        spec.load_scenario(str(bad))
    ok = tmp_path / 'short.yaml'
    ok.write_text('duration_s: 3\n')
    assert spec.load_scenario(str(ok)).name == 'short'


def test_moved_names_are_re_exported_unchanged():
    """``from nao_walk.scenario.spec import X`` keeps working for the names that moved out."""
    moved = {scenario_types: ('CmdVel', 'Push', 'Event', 'Scenario',
                              'Timeline'),
             node_table: ('NodeEntry', 'DEFAULT_NODES', 'NODE_NAMES'),
             scenario_launch: ('select_nodes',
                               'node_parameters', 'params_yaml', 'node_command',
                               'random_domain_id', 'child_env', 'wall_timeout_s', 'run_dir_name',
                               'default_runs_dir')}
    for module, names in moved.items():
        for name in names:
            assert getattr(spec, name) is getattr(module, name), name
            assert name in spec.__all__, name
    assert all(hasattr(spec, name) for name in spec.__all__)


def test_goal_events_parse_and_start_the_goal_walker():
    s = parse_scenario({'duration_s': 30.0, 'timeline': [
        {'t_s': 2.0, 'goal': {'x_m': 1.5, 'y_m': 0.5, 'yaw_rad': 1.57, 'frame': 'base_footprint'}},
        {'t_s': 12.0, 'goal': {'x_m': 0.0, 'y_m': 0.0}}]})
    goals = [e.goal for e in s.events if e.kind == 'goal']
    assert goals[0].frame == 'base_footprint' and goals[0].yaw_rad == 1.57
    assert (goals[1].x_m, goals[1].yaw_rad, goals[1].frame) == (0.0, 0.0, 'odom')
    assert 'goal_walker' in s.nodes
    assert s.walking_interval() == (2.0, 30.0)
    assert 'goal_walker' not in parse_scenario({'duration_s': 1.0}).nodes


@pytest.mark.parametrize('goal,message', [
    ({'x_m': 1.0, 'y_m': 0.0, 'frame': 'map'}, 'goal.frame: expected one of odom, base_footprint'),
    ({'y_m': 0.0}, 'goal: missing x_m'),
    ({'x_m': 1.0, 'y_m': float('nan')}, 'goal.y_m: must be finite'),
    ({'x_m': 1.0, 'y_m': 0.0, 'z_m': 0.0}, 'goal: unknown key(s) z_m'),
])
def test_bad_goal_events(goal, message):
    with pytest.raises(ScenarioError, match=re.escape(message)):
        parse_scenario({'duration_s': 10.0, 'timeline': [{'t_s': 1.0, 'goal': goal}]})


def test_goal_event_needs_the_goal_walker():
    with pytest.raises(ScenarioError, match='needs goal_walker in nodes'):
        parse_scenario({'duration_s': 10.0, 'nodes': ['sim_bridge'],
                        'timeline': [{'t_s': 1.0, 'goal': {'x_m': 1.0, 'y_m': 0.0}}]})
