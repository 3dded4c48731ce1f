"""The node processes of one scenario run: start each node from its launch entry, watch for
exits, fault-injection kills, the SIGINT -> SIGTERM -> SIGKILL stop; and the probe that picks a
free ROS_DOMAIN_ID.

Every child runs in its own session with its output in ``<run>/logs/<node>.log`` and gets
SIGTERM when the runner dies (Linux ``PR_SET_PDEATHSIG``). Only our own children are signalled.
The launch data (argv, parameters, environment) comes from :mod:`nao_walk.scenario.launch`.
"""
from __future__ import annotations

import ctypes
import importlib.util
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from nao_walk.scenario import launch
from nao_walk.scenario.launch import NodeEntry


class GraphError(RuntimeError):
    """The graph cannot be started (e.g. the bridge module is missing)."""


def _die_with_parent() -> None:
    """preexec: SIGTERM the child when the runner dies (Linux prctl PR_SET_PDEATHSIG)."""
    try:
        ctypes.CDLL('libc.so.6', use_errno=True).prctl(1, signal.SIGTERM)
    except OSError:
        pass


class Graph:
    """The node processes of one run: ``procs`` (name -> process) and ``info`` (name -> what
    happened to it, written to summary.json)."""

    def __init__(self, run_dir: Path, domain_id: int) -> None:
        """Logs go to ``run_dir/logs``; every child runs in ROS_DOMAIN_ID ``domain_id``."""
        self.run_dir = run_dir
        self.log_dir = run_dir / 'logs'
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.env = launch.child_env(dict(os.environ), domain_id, self.log_dir / 'ros')
        self.procs: dict[str, subprocess.Popen] = {}
        self.info: dict[str, dict] = {}
        self.killed: set[str] = set()
        self._files: list = []

    def start(self, entry: NodeEntry, params: dict) -> bool:
        """Start one node; False (with a warning) if its module is not importable."""
        try:
            found = importlib.util.find_spec(entry.module) is not None
        except (ImportError, ValueError):
            found = False
        if not found:
            print(f'WARNING: {entry.name}: module {entry.module} not importable, not started',
                  flush=True)
            self.info[entry.name] = {'module': entry.module, 'started': False,
                                     'reason': 'module not importable'}
            return False
        pfile = self.run_dir / 'params' / f'{entry.name}.yaml'
        pfile.parent.mkdir(exist_ok=True)
        pfile.write_text(launch.params_yaml(params))
        log = open(self.log_dir / f'{entry.name}.log', 'wb')
        self._files.append(log)
        argv = launch.node_command(entry, sys.executable, pfile)
        self.procs[entry.name] = subprocess.Popen(
            argv, env=self.env, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
            cwd=self.run_dir, preexec_fn=_die_with_parent, start_new_session=True)
        self.info[entry.name] = {'module': entry.module, 'started': True,
                                 'pid': self.procs[entry.name].pid,
                                 'log': f'logs/{entry.name}.log', 'params': params}
        return True

    def dead(self) -> list[str]:
        """Names of started processes that have exited (except the ones killed on purpose)."""
        return [n for n, p in self.procs.items() if p.poll() is not None and n not in self.killed]

    def kill(self, name: str, t_s: float) -> bool:
        """Fault injection at scenario time ``t_s`` [s]: SIGKILL one node (False if it does not
        run)."""
        proc = self.procs.get(name)
        if proc is None or proc.poll() is not None:
            return False
        self.killed.add(name)
        proc.kill()
        self.info[name]['killed_at_s'] = round(t_s, 4)
        return True

    def stop(self, names: list[str], grace_s: float) -> None:
        """SIGINT, wait ``grace_s`` [s], SIGTERM, wait 3 s, SIGKILL (only our own children)."""
        procs = {n: self.procs[n] for n in names if n in self.procs}
        for sig, wait_s in ((signal.SIGINT, grace_s), (signal.SIGTERM, 3.0), (signal.SIGKILL, 3.0)):
            alive = [p for p in procs.values() if p.poll() is None]
            if not alive:
                break
            for p in alive:
                p.send_signal(sig)
            deadline = time.monotonic() + wait_s
            for p in alive:
                try:
                    p.wait(timeout=max(0.0, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    pass
            if sig != signal.SIGINT:
                for n, p in procs.items():
                    if p in alive:
                        self.info[n].setdefault('escalated', []).append(sig.name)
        for n, p in procs.items():
            self.info[n]['returncode'] = p.poll()

    def close(self) -> None:
        """Close the log files of the children."""
        for f in self._files:
            f.close()


class DomainSharedError(GraphError):
    """Another graph runs in our ROS_DOMAIN_ID (its messages would mix with ours)."""


def pick_domain_id(probe_s: float = 0.3, attempts: int = 5) -> int:
    """A random ROS_DOMAIN_ID in which no other node is seen within ``probe_s`` [s] wall time
    (up to ``attempts`` candidates; a temporary rclpy context per candidate, shut down before
    any child is forked)."""
    import rclpy
    from rclpy.context import Context
    from rclpy.signals import SignalHandlerOptions
    domain = launch.random_domain_id()
    for _ in range(attempts):
        ctx = Context()
        rclpy.init(args=['nao_scenario_probe'], context=ctx, domain_id=domain,
                   signal_handler_options=SignalHandlerOptions.NO)
        try:
            probe = rclpy.create_node('nao_scenario_probe', context=ctx)
            deadline = time.monotonic() + probe_s
            busy = False
            while time.monotonic() < deadline and not busy:
                time.sleep(0.05)          # discovery runs in DDS threads; nothing to spin
                busy = any(n != 'nao_scenario_probe' for n in probe.get_node_names())
            probe.destroy_node()
        finally:
            ctx.try_shutdown()
        if not busy:
            return domain
        print(f'ROS_DOMAIN_ID {domain} is in use, trying another', flush=True)
        domain = launch.random_domain_id()
    return domain

