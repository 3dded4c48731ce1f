"""The same scenario and noise seed give a bit-identical run, on an idle and on a loaded machine.

The whole walking graph (bridge, estimator, model, engine, kinematics as processes) walks,
turns and takes a heading-frame push twice; the second run has two busy-looping processes
beside it, so every node is scheduled differently. The timeline is stamped in sim time and
applied inside the lockstep, and the bridge holds cycle 0 until every link of the chain is
matched (each controller node reports ``chain_matched`` on /diagnostics; the bridge waits for the
estimator's sensor readers), so the ground truth must be equal to the last bit.
"""
from __future__ import annotations

import multiprocessing
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

pytestmark = pytest.mark.graph

SCENARIO = {
    'name': 'repro', 'duration_s': 4.0, 'survive_window_s': 1.0,
    'nodes': ['sim_bridge', 'state_estimator', 'lipm_model', 'walking_engine', 'kinematics'],
    'sim': {'noise_enabled': True, 'noise_seed': 7},
    'timeline': [
        {'t_s': 0.2, 'cmd_vel': {'vx_mps': 0.15, 'wz_radps': 0.2}},
        {'t_s': 2.0, 'push': {'force_N': 6.0, 'duration_s': 0.1, 'direction': 'lateral_left'}},
        {'t_s': 3.0, 'cmd_vel': {'vx_mps': 0.1}},
    ],
}


def _hog(stop) -> None:
    x = 0
    while not stop.is_set():
        x = (x * 1103515245 + 12345) % 2147483648


def _run(path: Path, runs: Path) -> Path:
    env = {k: v for k, v in os.environ.items() if k != '_ROS_WHEELS_BOOTSTRAP_COMPLETE'}
    proc = subprocess.run([sys.executable, '-m', 'nao_walk.scenario.cli', str(path),
                           '--runs-dir', str(runs), '--no-logger'], env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return Path(proc.stdout.strip().splitlines()[-1])


def test_same_scenario_same_seed_gives_identical_ground_truth_under_load(tmp_path):
    path = tmp_path / 'repro.yaml'
    path.write_text(yaml.safe_dump(SCENARIO))
    idle = _run(path, tmp_path / 'idle')
    stop = multiprocessing.Event()
    hogs = [multiprocessing.Process(target=_hog, args=(stop,), daemon=True) for _ in range(2)]
    for h in hogs:
        h.start()
    try:
        loaded = _run(path, tmp_path / 'loaded')
    finally:
        stop.set()
        for h in hogs:
            h.join(timeout=5)
    a = (idle / 'ground_truth.csv').read_bytes()
    b = (loaded / 'ground_truth.csv').read_bytes()
    rows = a.count(b'\n')
    assert rows > 350                           # 4 s at 100 Hz, header included
    if a != b:
        la, lb = a.splitlines(), b.splitlines()
        first = next(i for i, (x, y) in enumerate(zip(la + [b''], lb + [b''])) if x != y)
        pytest.fail(f'runs differ from row {first} of {rows}:\n{la[first - 1:first + 1]}\n'
                    f'{lb[first - 1:first + 1]}\nidle log: {idle}, loaded log: {loaded}')
    # and the robot did walk and was pushed: the run is not trivially identical
    summary = yaml.safe_load((idle / 'summary.json').read_text())
    assert summary['distance_m'] > 0.2 and summary['pushes'][0]['time_s'] == pytest.approx(2.0)
