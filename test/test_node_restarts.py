"""Node restarts mid-walk (SIGKILL, then started again by hand): the graph walks again without
restarting the others.

- ``sim_bridge``: its clock starts at 0 again; the estimator and the model notice time going back
  and restart, the engine goes on, and the robot (standing again in the new simulation) walks.
- ``lipm_model`` (and the other controller nodes): the engine stands while it is missing; after
  the restart the robot has not fallen and walks on the next /walk/start.
"""
from __future__ import annotations

import pytest

from walking_graph import WalkingGraph

pytestmark = pytest.mark.graph


@pytest.fixture
def graph(tmp_path):
    g = WalkingGraph(tmp_path)
    try:
        g.bring_up(90.0, 'lockstep_timeout_s:=1.5')
        yield g
    finally:
        g.close()


def test_sim_bridge_restarted_the_controllers_resynchronise_and_walk(graph):
    g = graph
    t0 = g.now_ns()
    res = g.call('/walk/start')
    assert res is not None and res.success
    assert g.spin_until(lambda: 'walking' in g.states_since(t0), 60.0), g.tails()
    assert g.spin_sim(1.0), g.tails()
    g.kill('sim_bridge')
    n_clock = len(g.clock)
    t_killed = g.clock[-1]
    # the test node is a start peer too: the new bridge steps only once this node's sensor
    # readers are matched (a CI run saw the new clock first after it had passed 1 s)
    g.start('sim_bridge', 'startup_wait_s:=10.0', 'lockstep_timeout_s:=1.5',
            'start_peers:=state_estimator,walking_graph_test')
    # the new bridge's clock restarts near 0: time goes back below the old bridge's last time
    assert g.spin_until(lambda: any(c < t_killed for c in g.clock[n_clock:]), 90.0), g.tails()
    restart = len(g.clock)
    assert g.spin_until(lambda: g.clock[-1] > int(3e9), 120.0), g.tails()
    new_states = [s for t, s in g.gait[-200:] if t < int(3e9)]
    assert new_states and new_states[-1] in ('walking', 'stand'), new_states[-10:]
    if new_states[-1] == 'stand':                  # stands safely: walks on the next command
        t1 = g.now_ns()
        res = g.call('/walk/start')
        assert res is not None and res.success
        assert g.spin_until(lambda: 'walking' in g.states_since(t1), 60.0)
        assert g.spin_sim(2.0)
    fell_after = [f for t, f in g.fallen[-400:] if f]
    assert not fell_after, f'fell after the bridge restart\n{g.tails()}'
    assert 'time went back' in g.log('state_estimator') and 'time went back' in g.log('lipm_model')
    assert restart > n_clock


def test_lipm_model_restarted_the_robot_stands_or_walks_and_walks_on(graph):
    # the node whose restart made the robot fall before; the estimator, engine and kinematics
    # restart the same way (each passed this test; left out to keep the suite short)
    g, name = graph, 'lipm_model'
    t0 = g.now_ns()
    res = g.call('/walk/start')
    assert res is not None and res.success
    assert g.spin_until(lambda: 'walking' in g.states_since(t0), 60.0), g.tails()
    assert g.spin_sim(1.0), g.tails()
    t_kill = g.now_ns()
    g.kill(name)
    g.start(name, 'use_sim_time:=true')
    assert g.spin_until(lambda: g.alive(name) and g.now_ns() > t_kill + int(3e9), 120.0), g.tails()
    assert not g.fallen_since(t_kill), f'{name} restarted: {g.fall_report(t_kill)}\n{g.tails()}'
    t1 = g.now_ns()
    res = g.call('/walk/start')
    assert res is not None and res.success, g.tails()
    assert g.spin_until(lambda: 'walking' in g.states_since(t1), 60.0), g.tails()
    assert g.spin_sim(2.0), g.tails()
    assert not g.fallen_since(t_kill), f'{name} restarted: {g.fall_report(t_kill)}\n{g.tails()}'
