"""Node processes of a run (start, missing module, kill, stop escalation) and the domain probe."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from nao_walk.scenario import graph as scenario_graph
from nao_walk.scenario.graph import Graph, pick_domain_id
from nao_walk.scenario.launch import NodeEntry


def clean_env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != '_ROS_WHEELS_BOOTSTRAP_COMPLETE'}
    env.setdefault('MUJOCO_GL', 'egl')
    return env


def test_missing_node_module_is_skipped_with_a_warning(tmp_path: Path, capsys):
    graph = Graph(tmp_path, 7)
    ok = graph.start(NodeEntry('planner', 'nao_walk.no_such_node_module', 'walking'), {})
    assert ok is False and graph.procs == {}
    assert graph.info['planner'] == {'module': 'nao_walk.no_such_node_module', 'started': False,
                                     'reason': 'module not importable'}
    assert 'WARNING: planner: module nao_walk.no_such_node_module not importable' \
        in capsys.readouterr().out
    assert graph.env['ROS_DOMAIN_ID'] == '7' and (tmp_path / 'logs').is_dir()
    graph.close()


def test_graph_kill_and_stop_escalation(tmp_path: Path):
    """Fault injection kill is not a failure; a process ignoring SIGINT gets SIGTERM."""
    graph = Graph(tmp_path, 9)
    sleeper = [sys.executable, '-c', 'import time; time.sleep(30)']
    stubborn = [sys.executable, '-c', 'import signal, sys, time; '
                'signal.signal(signal.SIGINT, signal.SIG_IGN); print("up", flush=True); '
                'time.sleep(30)']
    for name, argv in (('victim', sleeper), ('stubborn', stubborn)):
        graph.procs[name] = subprocess.Popen(argv, env=clean_env(), stdout=subprocess.PIPE)
        graph.info[name] = {'started': True}
    graph.procs['stubborn'].stdout.readline()           # SIGINT handler installed
    assert graph.kill('victim', 1.5) is True
    graph.procs['victim'].wait(timeout=10)
    assert graph.dead() == [] and graph.info['victim']['killed_at_s'] == 1.5
    assert graph.kill('victim', 2.0) is False
    graph.stop(['victim', 'stubborn'], grace_s=0.3)
    assert graph.info['victim']['returncode'] == -9
    assert graph.info['stubborn']['escalated'] == ['SIGTERM']
    assert graph.info['stubborn']['returncode'] == -15
    for p in graph.procs.values():
        p.stdout.close()
    graph.close()


def test_pick_domain_id_skips_a_domain_in_use(monkeypatch):
    """A node already running in the first candidate domain makes the probe pick the next one."""
    env = clean_env()
    env.update(ROS_DOMAIN_ID='97', ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    other = subprocess.Popen([sys.executable, '-c', (
        'import rclpy, sys; rclpy.init(); n = rclpy.create_node("other_graph"); '
        'print("up", flush=True); rclpy.spin(n)')], env=env, stdout=subprocess.PIPE, text=True)
    try:
        assert other.stdout.readline().strip() == 'up'
        candidates = iter([97, 98])
        monkeypatch.setattr(scenario_graph.launch, 'random_domain_id', lambda *a: next(candidates))
        monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        assert pick_domain_id(probe_s=3.0) == 98
    finally:
        other.terminate()
        try:
            other.wait(timeout=10)
        except subprocess.TimeoutExpired:     # a loaded machine: rclpy.spin saw no SIGTERM in time
            other.kill()
            other.wait(timeout=10)
        other.stdout.close()
