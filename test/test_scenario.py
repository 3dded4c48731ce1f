"""``nao_scenario`` as a real process: bridge + logger, a short stand with a small push."""
from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from nao_walk.scenario import cli as runner
from nao_walk.scenario import graph as scenario_graph
from nao_walk.scenario import runner_node as scenario_runner_node


def clean_env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != '_ROS_WHEELS_BOOTSTRAP_COMPLETE'}
    env.setdefault('MUJOCO_GL', 'egl')
    return env


def run_cli(args: list[str], timeout: float = 120.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, '-m', 'nao_walk.scenario.cli', *args], env=clean_env(),
                          capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope='module')
def stand_run(tmp_path_factory):
    """One 3 s stand run (sim_bridge + nao_logger) with a 5 N x 0.1 s push at 1 s. Realtime
    clock: without a controller a lockstep bridge runs free (several x real time), which on a
    loaded machine outpaces the subscribers; paced at 1x every stream keeps up."""
    tmp = tmp_path_factory.mktemp('scenario')
    path = tmp / 'stand_short.yaml'
    path.write_text(yaml.safe_dump({
        'name': 'stand_short', 'duration_s': 3.0, 'nodes': ['sim_bridge', 'nao_logger'],
        'clock_mode': 'realtime',
        'sim': {'noise_enabled': True, 'dead_time_s': 0.04},
        'survive_window_s': 1.0,
        'timeline': [{'t_s': 1.0, 'push': {'force_N': 5.0, 'duration_s': 0.1,
                                           'direction': 'lateral_left'}}]}))
    proc = run_cli([str(path), '--runs-dir', str(tmp / 'runs')])
    return proc, tmp / 'runs'


def test_stand_run_completes_and_prints_the_run_dir_last(stand_run):
    proc, runs = stand_run
    assert proc.returncode == 0, proc.stdout + proc.stderr
    lines = proc.stdout.strip().splitlines()
    run_dir = Path(lines[-1])
    assert run_dir.is_dir() and run_dir.parent == runs.resolve()
    assert run_dir.name.endswith('Z_stand_short')
    assert any(line.startswith('[t = ') for line in lines)          # progress
    assert any('graph ready' in line for line in lines)
    for name in ('summary.json', 'ground_truth.csv', 'com_origin.png', 'trajectory.png',
                 'scenario.yaml', 'logs/sim_bridge.log', 'logs/nao_logger.log'):
        assert (run_dir / name).is_file(), name


def test_stand_run_summary_and_ground_truth(stand_run):
    proc, _ = stand_run
    run_dir = Path(proc.stdout.strip().splitlines()[-1])
    s = json.loads((run_dir / 'summary.json').read_text())
    assert s['scenario'] == 'stand_short' and s['duration_s'] == 3.0
    assert s['completed'] is True and s['failure'] is None
    assert s['fell'] is False and s['mean_speed_mps'] is None
    assert s['distance_m'] < 0.05
    assert s['torso_samples'] >= 290                                 # received, before resampling
    assert len(s['pushes']) == 1
    push = s['pushes'][0]
    assert push['impulse_Ns'] == pytest.approx(0.5) and push['direction'] == 'lateral_left'
    assert push['survived'] is True and push['window_complete'] is True
    assert 0.99 <= push['time_s'] <= 1.2
    assert push['force_world_N'] == pytest.approx([0.0, 5.0, 0.0], abs=0.05)
    # every process stopped by SIGINT alone, exit code 0
    for name in ('sim_bridge', 'nao_logger'):
        info = s['nodes'][name]
        assert info['started'] is True and info['returncode'] == 0 and 'escalated' not in info
    with open(run_dir / 'ground_truth.csv', newline='') as f:
        rows = list(csv.reader(f, delimiter=';'))
    assert rows[0] == ['t_s', 'x_m', 'y_m', 'z_m', 'yaw_rad']
    t = [float(r[0]) for r in rows[1:]]
    assert 295 <= len(t) <= 302                                      # ~100 rows per sim second
    assert t[0] == 0.0 and t[-1] == pytest.approx(3.0, abs=0.05)
    assert all(abs((b - a) - 0.01) < 1e-6 for a, b in zip(t, t[1:]))
    z = [float(r[3]) for r in rows[1:]]
    assert min(z) > 0.25                                             # torso stays up
    # the bridge applied the push (frame_id body@duration@axes, nao_walk.interfaces.push)
    bridge_log = (run_dir / 'logs' / 'sim_bridge.log').read_text()
    pushes = [line for line in bridge_log.splitlines() if ' push (' in line]
    assert len(pushes) == 1 and ' N at base_link for 0.1 at t = ' in pushes[0]
    fx, fy, fz = (float(v) for v in pushes[0].split('push (')[1].split(')')[0].split(','))
    assert (fx, fy, fz) == pytest.approx((0.0, 5.0, 0.0), abs=1e-3)


def test_stand_run_bag_recorded_inside_the_run_dir(stand_run):
    proc, _ = stand_run
    run_dir = Path(proc.stdout.strip().splitlines()[-1])
    s = json.loads((run_dir / 'summary.json').read_text())
    assert len(s['bag']) == 1
    meta = yaml.safe_load((run_dir / s['bag'][0] / 'metadata.yaml').read_text())
    counts = {t['topic_metadata']['name']: t['message_count']
              for t in meta['rosbag2_bagfile_information']['topics_with_message_count']}
    assert counts.get('/sim/push') == 1
    assert counts.get('/sim/ground_truth/torso', 0) >= 290


def test_bad_scenario_exits_2_without_a_run_dir(tmp_path: Path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('duration_s: 3\ntimeline: [{t_s: 1, push: {force_N: 5}}]\n')
    proc = run_cli([str(bad), '--runs-dir', str(tmp_path / 'runs')], timeout=60)
    assert proc.returncode == 2
    assert 'timeline[0].push: missing duration_s' in proc.stderr
    assert not (tmp_path / 'runs').exists()


def test_sigint_stops_the_graph_cleanly_and_still_reports(tmp_path: Path):
    """Ctrl-C on the runner: every node stopped by SIGINT (exit 0), report written, exit 1."""
    path = tmp_path / 'long.yaml'
    path.write_text(yaml.safe_dump({'name': 'long', 'duration_s': 60.0, 'clock_mode': 'realtime',
                                    'nodes': ['sim_bridge']}))
    proc = subprocess.Popen([sys.executable, '-m', 'nao_walk.scenario.cli', str(path), '--runs-dir',
                             str(tmp_path / 'runs')], env=clean_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    lines = []
    try:
        for line in proc.stdout:
            lines.append(line.rstrip('\n'))
            if line.startswith('[t = '):                 # the scenario runs
                proc.send_signal(__import__('signal').SIGINT)
                break
        lines += proc.communicate(timeout=60)[0].splitlines()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 1
    run_dir = Path(lines[-1])
    assert 'FAILED: interrupted (SIGINT)' in lines
    s = json.loads((run_dir / 'summary.json').read_text())
    assert s['completed'] is False and s['failure'] == 'interrupted (SIGINT)'
    assert s['nodes']['sim_bridge']['returncode'] == 0 and s['sim_time_s'] < 30.0
    assert (run_dir / 'ground_truth.csv').is_file()


def test_moved_names_are_re_exported_unchanged():
    """``from nao_walk.scenario.cli import X`` keeps working for the names that moved out."""
    for name in ('GraphError', 'DomainSharedError', 'Graph', 'pick_domain_id'):
        assert getattr(runner, name) is getattr(scenario_graph, name), name
    for name in ('make_runner_node', 'PROGRESS_EVERY_S', 'CMD_PERIOD_S'):
        assert getattr(runner, name) is getattr(scenario_runner_node, name), name
    assert all(hasattr(runner, name) for name in runner.__all__)
    assert runner.parse_args([]).scenario == 'demo'
    opts = runner.parse_args(['stand', '--realtime', '--no-logger', '--timeout-factor', '3'])
    assert (opts.scenario, opts.realtime, opts.no_logger, opts.timeout_factor) == \
        ('stand', True, True, 3.0)
