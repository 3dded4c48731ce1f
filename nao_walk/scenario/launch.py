"""Launch plan of a scenario run (pure, no ROS): per node of the table its ROS parameters,
parameters file, argv and environment; the ROS domain id, the wall-clock budget and the run
directory name.

:mod:`nao_walk.scenario.graph` starts the processes from this plan.
"""
from __future__ import annotations

import os
import random
from pathlib import Path
from typing import Any, Iterable

import yaml

import zlib

from nao_walk.scenario.node_table import DEFAULT_NODES, ROBOT_BRIDGES, NodeEntry
from nao_walk.scenario.types import Scenario




def select_nodes(scenario: Scenario, *, logger: bool = True,
                 table: Iterable[NodeEntry] = DEFAULT_NODES, bridge: str = 'sim') -> list[NodeEntry]:
    """Entries to start: the scenario's list, without the logger if ``logger`` is False; with
    ``bridge`` 'lola' or 'naoqi' the sim_bridge entry becomes that fake + bridge pair."""
    out = []
    for n in table:
        if n.name not in scenario.nodes or not (logger or n.role != 'logger'):
            continue
        out.extend(ROBOT_BRIDGES[bridge] if n.name == 'sim_bridge' and bridge != 'sim' else (n,))
    return out


def _fake_link(run_dir: Path) -> tuple[str, str]:
    """(LoLA socket path, NAOqi url) shared by a fake and its bridge: short (a unix socket path
    has at most 107 bytes) and distinct per run directory."""
    key = zlib.crc32(str(run_dir).encode())
    return f'/tmp/nao_walk_lola_{key:08x}.sock', f'tcp://127.0.0.1:{20000 + key % 20000}'


def node_parameters(entry: NodeEntry, scenario: Scenario, run_dir: Path,
                    realtime: bool = False) -> dict[str, Any]:
    """ROS parameters of one process (written to its params file)."""
    params: dict[str, Any] = {}
    if entry.use_sim_time:
        params['use_sim_time'] = True
    if entry.role == 'bridge':
        params.update(scenario.sim)
        params['clock_mode'] = 'realtime' if realtime else scenario.clock_mode
        # lockstep: cycle 0 waits for the runner's /sim/start, so every run starts alike
        params['start_on_request'] = params['clock_mode'] == 'lockstep'
        # ... and cycle 0 only once the estimator's sensor readers are matched (not just seen)
        if 'state_estimator' in scenario.nodes or 'walking_controller' in scenario.nodes:
            params['start_peers'] = 'state_estimator'
        params.setdefault('lockstep_timeout_s', 2.0)   # a slow cycle under load is not a miss
        if params['clock_mode'] == 'realtime':
            params['realtime_factor'] = scenario.realtime_factor
    if entry.role in ('fake', 'robot_bridge'):
        # fake_lola runs lockstep (as fast as the graph answers) unless --realtime; fake_naoqi
        # has no lockstep (NAOqi has no answer per cycle) and runs DCM time at 1/20 of wall time;
        # the bridges stamp robot cycles and publish /clock for the use_sim_time controllers
        socket_path, url = _fake_link(run_dir)
        lockstep = not realtime and scenario.clock_mode == 'lockstep'
        # fake_lola holds cycle 0 until /sim/start: the bridge waits up to 70 s for its first packet
        lola = entry.name.startswith(('fake_lola', 'lola_bridge'))
        link = {'socket_path': socket_path} if lola else {'url': url}
        if entry.role == 'fake':
            params.update(link, ground_truth=True, start_on_request=lockstep)
            if lola:
                params.update(pace='lockstep' if lockstep else 'realtime', answer_timeout_s=2.0)
            else:
                params['realtime_factor'] = scenario.realtime_factor if realtime else 0.05
        else:
            params.update(link, publish_clock=True)
            if lola:
                params.update(stamp_source='cycle', read_timeout_s=70.0,
                              answer_wait_s=2.0 if lockstep else 0.006)
            else:
                params['silence_s'] = 0.5      # DCM time slowed down: a busy graph is not silent
    if entry.role == 'logger':
        params['output_dir'] = str(run_dir / 'bag')
    params.update(scenario.params.get(entry.name, {}))
    return params


def params_yaml(params: dict[str, Any]) -> str:
    """A ROS 2 parameters file for whatever node runs in the process (``/**`` wildcard).
    Floats are written with a decimal point, so rcl reads them as doubles."""
    return yaml.safe_dump({'/**': {'ros__parameters': params}}, default_flow_style=False)


def node_command(entry: NodeEntry, python: str, params_file: Path | None = None) -> list[str]:
    """argv that runs ``entry.module.main()`` with ``python`` (works without a ``__main__``
    guard and in every install layout where the module is importable)."""
    code = f'import sys; from {entry.module} import main; sys.exit(main())'
    argv = [python, '-c', code, '--ros-args', '-r', f'__node:={entry.name}']
    if params_file is not None:
        argv += ['--params-file', str(params_file)]
    return argv


def random_domain_id(rng: random.Random | None = None) -> int:
    """A ROS_DOMAIN_ID in 1..101 (valid for every participant index on Linux)."""
    return (rng or random).randint(1, 101)


def child_env(base: dict[str, str], domain_id: int, log_dir: Path) -> dict[str, str]:
    """Clean environment copy for a node process: no inherited bootstrap guard, isolated domain,
    localhost discovery, ROS logs in the run directory, headless MuJoCo, unbuffered output."""
    env = {k: v for k, v in base.items() if k != '_ROS_WHEELS_BOOTSTRAP_COMPLETE'}
    env['ROS_DOMAIN_ID'] = str(int(domain_id))
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['ROS_LOG_DIR'] = str(log_dir)
    env.setdefault('MUJOCO_GL', 'egl')
    env.setdefault('MPLBACKEND', 'Agg')
    env['PYTHONUNBUFFERED'] = '1'
    return env


def wall_timeout_s(duration_s: float, factor: float, startup_s: float = 60.0) -> float:
    """Wall-clock budget of a run [s]: startup allowance + ``factor`` x the scenario length."""
    return startup_s + max(0.0, factor) * duration_s


def run_dir_name(scenario_name: str, utc_stamp: str) -> str:
    """``<UTC timestamp>_<scenario>``."""
    return f'{utc_stamp}_{scenario_name}'


def default_runs_dir() -> Path:
    """``$NAO_RUNS_DIR`` or ``./runs``."""
    return Path(os.environ.get('NAO_RUNS_DIR', 'runs'))
