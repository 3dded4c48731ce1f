"""``nao_scenario``: launch-free runner. Starts the graph as processes, plays a scenario, reports.

Usage::

    nao_scenario [SCENARIO] [--runs-dir DIR] [--realtime] [--no-logger] [--timeout-factor F] [--video]

SCENARIO is a YAML path or the name of ``config/scenarios/<name>.yaml`` (default ``demo``; format
in :mod:`nao_walk.scenario.spec`). Every node of ``DEFAULT_NODES`` that the scenario lists and
whose module imports is started as ``python -c 'from <module> import main; main()'`` with the
venv's interpreter, a clean environment, a fresh ROS_DOMAIN_ID, localhost discovery and its
output in ``<run>/logs/<node>.log``; missing modules are skipped with a warning.

The graph is ready when every node name is discovered, the logger, the walking engine (on
/cmd_vel_stamped), the bridge (on /sim/push) and each link of the walking chain are matched, a
/joint_commands publisher exists and every controller node reports ``chain_matched`` on
/diagnostics (its chain writers have matched every discovered reader: discovery seen from here
is not matching between two other nodes); SETTLE_S wall seconds later the runner sends the whole
timeline stamped in sim time and (lockstep) releases the bridge's cycle 0 with /sim/start, so
the same scenario and noise seed give the same run on an idle or a loaded machine (see
:mod:`nao_walk.scenario.runner_node`). Fault-injection kills act when the runner sees their
time pass; it records /sim/ground_truth/* and /walk/*. It stops at duration_s sim seconds (failure: wall budget
60 s + F x duration_s exceeded, or 30 s without a sim cycle), stops every process (SIGINT,
then SIGTERM, SIGKILL; the logger last), writes the run directory via
:mod:`nao_walk.scenario.report` and prints its path as the last line of stdout. ``--video`` then renders
the recorded bag offscreen into ``<run>/run.mp4`` (+ ``run_t<T>s.png`` at the first push) with
``python -m nao_sim_bridge.render --bag`` in its own process (MUJOCO_GL=egl).

Exit code: 0 = the scenario ran to its end (even if the robot fell: see summary.json), 1 = an
infrastructure failure (a node died, no clock, timeout, interrupted), 2 = bad arguments/scenario.

This module is the CLI (argument parsing, graph bring-up, supervision, report); the pieces live in
  :mod:`nao_walk.scenario.graph`       -- the node processes and the ROS_DOMAIN_ID probe,
  :mod:`nao_walk.scenario.runner_node` -- the ROS node that plays the timeline and records,
  :mod:`nao_walk.scenario.spec`        -- the scenario files (with types and launch helpers).
Their public names are re-exported here (``from nao_walk.scenario.cli import Graph``).
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from datetime import datetime, timezone
from pathlib import Path
from typing import TYPE_CHECKING

from nao_walk.scenario import spec
from nao_walk.scenario.report import Recording, ReportError, write_report
from nao_walk.scenario.graph import DomainSharedError, Graph, GraphError, pick_domain_id
from nao_walk.scenario.node_table import BRIDGES
from nao_walk.scenario.runner_node import CMD_PERIOD_S, PROGRESS_EVERY_S, make_runner_node

if TYPE_CHECKING:
    from rclpy.node import Node

__all__ = ['STARTUP_TIMEOUT_S', 'STALL_S', 'SETTLE_S', 'PROGRESS_EVERY_S', 'CMD_PERIOD_S',
           'GraphError', 'DomainSharedError', 'Graph', 'pick_domain_id', 'make_runner_node',
           'parse_args', 'main']

STARTUP_TIMEOUT_S = 60.0  # wall time for the graph to come up [s]
STALL_S = 30.0      # wall time without any ground-truth cycle -> failure (sim clock stalled)
SETTLE_S = 1.0      # wall time after the graph is ready (chain matched) before the timeline is sent
CHAIN_NODES = ('state_estimator', 'lipm_model', 'walking_engine', 'kinematics')


def _ready(node: Node, graph: Graph, held: bool) -> str | None:
    """What the graph still waits for (None = ready); DomainSharedError if a second bridge
    (another graph in the same ROS_DOMAIN_ID) is visible. ``held``: the bridge holds cycle 0
    until /sim/start (lockstep), so no ground truth flows yet."""
    all_names = node.get_node_names()
    if all_names.count('sim_bridge') > 1 or node.count_publishers('/sim/ground_truth/torso') > 1:
        raise DomainSharedError(f'another sim_bridge runs in ROS_DOMAIN_ID '
                                f'{graph.env["ROS_DOMAIN_ID"]}: results would mix, aborted')
    names = set(all_names)
    missing = [n for n in graph.procs if n not in names]
    if missing:
        return f'nodes {", ".join(missing)}'
    if not held and node.gt_count == 0:
        return 'ground truth from sim_bridge'
    if node.pub_push.get_subscription_count() < 1:
        return 'sim_bridge matching /sim/push'
    if 'walking_engine' in graph.procs and node.pub_sched.get_subscription_count() < 1:
        return 'walking_engine matching /cmd_vel_stamped'
    for topic in ('/joint_states', '/walk/com_state', '/walk/lipm', '/walk/targets'):
        if 'state_estimator' in graph.procs and node.count_subscribers(topic) < 1:
            return f'a subscriber of {topic}'
    if 'goal_walker' in graph.procs and (node.pub_goal_event.get_subscription_count() < 1
                                         or node.count_subscribers('/odom') < 2):
        return 'goal_walker matching /goal_pose and /odom'
    if 'nao_logger' in graph.procs and node.count_subscribers('/sim/ground_truth/torso') < 2:
        return 'nao_logger subscriptions'
    if 'kinematics' in graph.procs and node.count_publishers('/joint_commands') < 1:
        return '/joint_commands publisher'
    chain = CHAIN_NODES if 'walking_controller' in graph.procs else \
        [n for n in CHAIN_NODES if n in graph.procs]
    unmatched = [n for n in chain if not node.chain_matched.get(n)]
    if unmatched:
        return f'{", ".join(unmatched)} matching their chain links (/diagnostics chain_matched)'
    return None


def _utc_stamp() -> str:
    """Current UTC time as ``YYYYmmddTHHMMSSZ``."""
    return datetime.now(timezone.utc).strftime('%Y%m%dT%H%M%SZ')


def _new_run_dir(parent: Path, name: str) -> Path:
    """Create ``parent/<UTC stamp>_<name>`` (``_2``, ``_3``, ... if it exists)."""
    base = parent / spec.run_dir_name(name, _utc_stamp())
    path, k = base, 1
    while path.exists():
        k += 1
        path = base.with_name(f'{base.name}_{k}')
    path.mkdir(parents=True)
    return path


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    """Command line of ``nao_scenario`` (see the module docstring)."""
    p = argparse.ArgumentParser(prog='nao_scenario', description=__doc__.split('\n')[0])
    p.add_argument('scenario', nargs='?', default='demo',
                   help='YAML path or shipped name (%s)' % ', '.join(spec.available_scenarios()))
    p.add_argument('--runs-dir', type=Path, default=None,
                   help='parent of the run directory (default runs/ or $NAO_RUNS_DIR)')
    p.add_argument('--realtime', action='store_true', help='bridge clock_mode realtime')
    p.add_argument('--no-logger', action='store_true', help='do not start nao_logger (no bag)')
    p.add_argument('--bridge', choices=BRIDGES, default='sim',
                   help='sim: sim_bridge; lola / naoqi: the real-robot bridge talking to its '
                        'fake (fake_lola / fake_naoqi, the MuJoCo NAO behind the protocol)')
    p.add_argument('--timeout-factor', type=float, default=20.0,
                   help='wall budget = 60 s + F x duration_s (default 20)')
    p.add_argument('--video', action='store_true', help='render the recorded run into <run>/run.mp4')
    return p.parse_args(argv)


def _render_video(run_dir: Path, bags: list[str], pushes: list, sim_start_s: float | None) -> None:
    """``<run>/run.mp4`` from the first bag (a frame PNG 50 ms into the first push); failures only warn."""
    if not bags:
        print('nao_scenario: --video: no bag recorded, no video', flush=True)
        return
    cmd = [sys.executable, '-m', 'nao_sim_bridge.render', '--bag', str(run_dir / bags[0]),
           str(run_dir / 'run.mp4')]
    for push in pushes[:1]:
        cmd += ['--png-at', f'{push["time_s"] + 0.05:.3f}']
    if sim_start_s is not None:
        cmd += ['--t0', f'{sim_start_s:.9f}']
    env = dict(os.environ, MUJOCO_GL=os.environ.get('MUJOCO_GL', 'egl'))
    with open(run_dir / 'logs' / 'render.log', 'wb') as log:
        rc = subprocess.call(cmd, env=env, stdout=log, stderr=subprocess.STDOUT)
    print(f'nao_scenario: video {run_dir / "run.mp4"}' if rc == 0 else
          f'nao_scenario: WARNING: rendering failed (see {run_dir / "logs" / "render.log"})', flush=True)


def _supervise(node: Node, graph: Graph, scenario: spec.Scenario, opts: argparse.Namespace,
               wall0: float, stop_requested: list[str]) -> tuple[str | None, float]:
    """Wait for the graph, then run the scenario; returns (failure or None, wall run time [s]).

    ``wall0`` [s]: monotonic start of the run; ``stop_requested`` collects signal names."""
    import rclpy
    deadline = time.monotonic() + STARTUP_TIMEOUT_S
    ready_at = None
    held = scenario.clock_mode == 'lockstep' and not opts.realtime
    while not node.armed:
        rclpy.spin_once(node, timeout_sec=0.05)
        waiting = _ready(node, graph, held)
        if waiting is None:
            ready_at = ready_at or time.monotonic()
            node.armed = time.monotonic() - ready_at >= SETTLE_S
        elif graph.dead():
            return f'node(s) exited during startup: {", ".join(graph.dead())}', 0.0
        elif stop_requested:
            return f'interrupted ({stop_requested[0]}) during startup', 0.0
        elif time.monotonic() > deadline:
            return f'graph not ready after {STARTUP_TIMEOUT_S:g} s: waiting for {waiting}', 0.0
    print(f'graph ready after {time.monotonic() - wall0:.1f} s ({", ".join(graph.procs)})',
          flush=True)
    if held:
        failure = node.start()
        if failure:
            return failure, 0.0
        node.last_gt_wall = time.monotonic()
    wall_run0 = time.monotonic()
    budget = spec.wall_timeout_s(scenario.duration_s, opts.timeout_factor, STARTUP_TIMEOUT_S)
    failure = None
    while not node.done and failure is None:
        rclpy.spin_once(node, timeout_sec=0.05)
        now = time.monotonic()
        if stop_requested:
            failure = f'interrupted ({stop_requested[0]})'
        elif graph.dead():
            failure = f'node(s) exited during the run: {", ".join(graph.dead())}'
        elif now - node.last_gt_wall > STALL_S:
            failure = (f'sim clock stalled: no ground truth for {STALL_S:g} s wall at scenario '
                       f'time {node.t:.2f} s')
        elif now - wall_run0 > budget:
            failure = f'wall-clock timeout after {budget:g} s at scenario time {node.t:.2f} s'
    return failure, time.monotonic() - wall_run0


def _bags(run_dir: Path) -> list[str]:
    """Bag directories recorded under ``run_dir/bag``, relative to ``run_dir``."""
    bag = run_dir / 'bag'
    return sorted(str(p.relative_to(run_dir)) for p in bag.glob('*') if p.is_dir()) \
        if bag.is_dir() else []


def main(args: list[str] | None = None) -> int:
    """Console script ``nao_scenario``; returns the exit code."""
    opts = parse_args(sys.argv[1:] if args is None else args)
    try:
        scenario = spec.load_scenario(opts.scenario)
    except (spec.ScenarioError, FileNotFoundError) as exc:
        print(f'nao_scenario: {exc}', file=sys.stderr)
        return 2
    run_dir = _new_run_dir(opts.runs_dir or spec.default_runs_dir(), scenario.name).resolve()
    shutil.copyfile(spec.resolve_path(opts.scenario), run_dir / 'scenario.yaml')
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'   # the runner's own context(s)
    os.environ['ROS_LOG_DIR'] = str(run_dir / 'logs' / 'ros')
    domain_id = pick_domain_id()
    clock_mode = 'realtime' if opts.realtime else scenario.clock_mode
    print(f'nao_scenario: {scenario.name} ({scenario.duration_s:g} s, {clock_mode}), '
          f'ROS_DOMAIN_ID {domain_id}, run directory {run_dir}', flush=True)
    wall0 = time.monotonic()
    graph = Graph(run_dir, domain_id)
    failure, node, wall_run = None, None, 0.0
    stop_requested: list[str] = []
    # SIGINT/SIGTERM: finish like a timeout (stop the graph, write the report); installed
    # explicitly, so it also works when the shell started us with SIGINT ignored (background job)
    old = {sig: signal.signal(sig, lambda num, _f: stop_requested.append(signal.Signals(num).name))
           for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        for entry in spec.select_nodes(scenario, logger=not opts.no_logger, bridge=opts.bridge):
            params = spec.node_parameters(entry, scenario, run_dir, opts.realtime)
            if not graph.start(entry, params) and entry.role in ('bridge', 'fake',
                                                                 'robot_bridge'):
                raise GraphError(f'{entry.module} not importable')
        os.environ.update({k: graph.env[k] for k in (
            'ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_LOG_DIR')})
        import rclpy
        from rclpy.signals import SignalHandlerOptions
        rclpy.init(args=['nao_scenario'], signal_handler_options=SignalHandlerOptions.NO)
        node = make_runner_node(scenario, graph)
        failure, wall_run = _supervise(node, graph, scenario, opts, wall0, stop_requested)
    except KeyboardInterrupt:
        failure = 'interrupted (SIGINT)'
    except GraphError as exc:
        failure = str(exc)
    except Exception as exc:  # noqa: BLE001 - never leave the node processes behind
        import traceback
        traceback.print_exc()
        failure = f'runner error: {exc!r}'
    finally:
        if node is not None:
            node.done = True
            node.destroy_node()
        if 'rclpy' in sys.modules:
            sys.modules['rclpy'].try_shutdown()
        for sig, handler in old.items():
            signal.signal(sig, handler)
        graph.stop([n for n in graph.procs if n != 'nao_logger'], grace_s=5.0)
        graph.stop(['nao_logger'], grace_s=15.0)
        graph.close()
    rec = node.rec if node is not None else Recording()
    sim_run = rec.torso[-1][0] if rec.torso else 0.0
    extra = {
        'completed': failure is None, 'failure': failure, 'clock_mode': clock_mode,
        'sim_start_s': node.t0_ns * 1e-9 if node is not None and node.t0_ns else None,
        'wall_time_s': round(time.monotonic() - wall0, 3), 'wall_run_s': round(wall_run, 3),
        'real_time_factor': round(sim_run / wall_run, 3) if wall_run > 0 else None,
        'ros_domain_id': domain_id, 'nodes': graph.info,
        'events': node.executed if node is not None else [],
        'gait_states': node.gait_states if node is not None else [],
        'bag': _bags(run_dir), 'description': scenario.description,
    }
    summary: dict = {}
    try:
        summary = write_report(run_dir, scenario.name, scenario.duration_s, rec,
                               walking=scenario.walking_interval(),
                               survive_window_s=scenario.survive_window_s,
                               goal_pose=scenario.goal_pose, extra=extra)
        print(json.dumps({k: summary[k] for k in ('scenario', 'completed', 'distance_m',
                                                   'mean_speed_mps', 'fell', 'pushes',
                                                   'real_time_factor')}, indent=2))
    except ReportError as exc:
        failure = failure or f'report: {exc}'
    if opts.video:
        _render_video(run_dir, extra['bag'], summary.get('pushes', []), extra['sim_start_s'])
    if failure:
        print(f'FAILED: {failure}', flush=True)
    print(run_dir, flush=True)
    return 0 if failure is None else 1


if __name__ == '__main__':
    sys.exit(main())
