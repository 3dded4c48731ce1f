"""Scenario data: the command in force, the walking interval, pushes in world axes, the timeline
cursor (objects built directly and by the parser; no ROS)."""
from __future__ import annotations

import math

import pytest
import yaml

from nao_walk.scenario import spec
from nao_walk.scenario.spec import parse_scenario
from nao_walk.scenario.types import CmdVel, Event, Push, Scenario, Timeline

from scenario_cases import GOOD, good


def test_command_at_and_walking_interval():
    s = parse_scenario(yaml.safe_load(GOOD))
    assert s.command_at(0.0).is_zero and s.command_at(1.99).is_zero
    assert s.command_at(2.0).vx_mps == 0.2
    assert s.command_at(10.0) == CmdVel(0.3, 0.0, 0.1)
    assert s.command_at(18.0).is_zero and s.command_at(20.0).is_zero
    assert s.walking_interval() == (2.0, 18.0)
    # no stop: walking to the end; never moving: None; start event counts as walking
    assert parse_scenario(good(timeline=[{'t_s': 1, 'cmd_vel': {'vx_mps': 0.1}}])) \
        .walking_interval() == (1.0, 20.0)
    assert parse_scenario(good(timeline=[])).walking_interval() is None
    assert parse_scenario(good(timeline=[{'t_s': 1, 'start': True}, {'t_s': 9, 'stop': True}])) \
        .walking_interval() == (1.0, 9.0)
    # zero cmd_vel ends the interval, a later non-zero one re-opens it
    tl = [{'t_s': 1, 'cmd_vel': {'vx_mps': 0.1}}, {'t_s': 5, 'cmd_vel': {}},
          {'t_s': 7, 'cmd_vel': {'vy_mps': 0.05}}, {'t_s': 15, 'stop': True}]
    assert parse_scenario(good(timeline=tl)).walking_interval() == (1.0, 15.0)


def test_timeline_hands_out_each_event_once_in_order():
    s = parse_scenario(yaml.safe_load(GOOD))
    tl = Timeline(s.events)
    assert tl.due(1.0) == []
    assert [e.t_s for e in tl.due(8.0)] == [2.0, 8.0]
    assert tl.due(8.0) == [] and tl.remaining == 2
    assert [e.kind for e in tl.due(100.0)] == ['push', 'stop'] and tl.remaining == 0


def test_push_directions_impulse_and_world_force():
    s = parse_scenario(yaml.safe_load(GOOD))
    push = s.pushes[0].push
    assert push.impulse_Ns == pytest.approx(3.0)
    assert push.force_world(0.0) == pytest.approx((0.0, 30.0, 0.0))
    # heading frame: robot turned +90 deg -> its left is world -x
    assert push.force_world(math.pi / 2) == pytest.approx((-30.0, 0.0, 0.0), abs=1e-12)
    assert push.frame_id() == 'base_link@0.1@heading'          # the bridge turns it with the torso
    assert push.force_vector() == pytest.approx((0.0, 30.0, 0.0))
    frontal = spec._push({'force_N': 20, 'duration_s': 0.2, 'direction': 'frontal'}, 'p')
    assert frontal.force_world(0.0) == pytest.approx((-20.0, 0.0, 0.0))
    vec = spec._push({'force_N': 10, 'duration_s': 0.1, 'direction': [3, 4, 0], 'frame': 'world',
                      'body': 'r_sole'}, 'p')
    assert vec.direction == 'vector' and vec.force_world(1.0) == pytest.approx((6.0, 8.0, 0.0))
    assert vec.frame_id() == 'r_sole@0.1'


def test_scenario_defaults_and_direct_construction():
    s = Scenario(name='bare', duration_s=5.0, events=())
    assert s.clock_mode == 'lockstep' and s.survive_window_s == 3.0 and s.goal_pose is None
    assert s.nodes == ('sim_bridge', 'state_estimator', 'lipm_model', 'walking_engine',
                       'kinematics', 'nao_logger')
    assert s.pushes == [] and s.walking_interval() is None and s.command_at(3.0).is_zero
    assert CmdVel().is_zero and not CmdVel(wz_radps=0.1).is_zero


def test_push_world_frame_ignores_the_heading():
    push = Push(12.0, 0.25, 'vector', (0.6, 0.0, 0.8), frame='world', body='torso')
    assert push.impulse_Ns == pytest.approx(3.0)
    assert push.force_world(1.3) == pytest.approx((7.2, 0.0, 9.6))
    assert push.frame_id() == 'torso@0.25'


def test_timeline_keeps_file_order_at_equal_times():
    events = [Event(1.0, 'stop', index=2), Event(1.0, 'start', index=1),
              Event(0.5, 'cmd_vel', cmd_vel=CmdVel(0.1), index=3)]
    tl = Timeline(events)
    assert tl.remaining == 3 and tl.due(0.4999) == []
    assert [e.kind for e in tl.due(1.0 - 1e-10)] == ['cmd_vel', 'start', 'stop']   # 1 ns slack
    assert tl.remaining == 0 and tl.due(5.0) == []
