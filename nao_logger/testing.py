"""Helpers for process-level tests of the logger and the bag tools (clean env, random domain, waiting).

Child processes get a clean copy of the environment (PLAN: no inherited ``_ROS_WHEELS_BOOTSTRAP_COMPLETE``),
a random ``ROS_DOMAIN_ID``, ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and ``ROS_LOG_DIR`` in a temp dir.
"""
from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable, Sequence


def ros_env(log_dir: str | Path, domain_id: int | None = None) -> dict[str, str]:
    env = dict(os.environ)
    env.pop('_ROS_WHEELS_BOOTSTRAP_COMPLETE', None)
    env['ROS_DOMAIN_ID'] = str(domain_id if domain_id is not None else random.randint(1, 100))
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['ROS_LOG_DIR'] = str(log_dir)
    env['PYTHONUNBUFFERED'] = '1'
    return env


def console_script(name: str) -> list[str]:
    """Command running a console script of this package with the current interpreter."""
    modules = {'nao_logger': 'nao_logger.logger_node', 'nao_bag': 'nao_logger.bag_cli',
               'nao_foxglove': 'nao_logger.foxglove_live'}
    return [sys.executable, '-c', f'import sys; from {modules[name]} import main; sys.exit(main())']


def start(cmd: Sequence[str], env: dict[str, str], log: Path) -> subprocess.Popen:
    out = open(log, 'wb')  # noqa: SIM115 - closed by stop()
    proc = subprocess.Popen(list(cmd), env=env, stdout=out, stderr=subprocess.STDOUT)
    proc._log_file = out  # type: ignore[attr-defined]
    return proc


def stop(proc: subprocess.Popen, sig: int = signal.SIGTERM, timeout_s: float = 10.0) -> int:
    """Send ``sig``, wait, kill if needed; returns the exit code."""
    if proc.poll() is None:
        proc.send_signal(sig)
        try:
            proc.wait(timeout_s)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(5)
    getattr(proc, '_log_file').close()
    return proc.returncode


def wait_until(cond: Callable[[], bool], timeout_s: float, step: Callable[[], None] | None = None) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if cond():
            return True
        if step:
            step()
        else:
            time.sleep(0.02)
    return cond()


def mount_small_filesystem(path: Path, size_kb: int) -> bool:
    """Mount a tmpfs of ``size_kb`` KiB at ``path`` (created); False where mounting is not permitted
    (not root), then callers fall back to an injected quota. Unmount with :func:`unmount`."""
    path.mkdir(parents=True, exist_ok=True)
    if os.geteuid() != 0:
        return False
    done = subprocess.run(['mount', '-t', 'tmpfs', '-o', f'size={int(size_kb)}k', 'tmpfs', str(path)],
                          capture_output=True, check=False)
    return done.returncode == 0


def unmount(path: Path) -> None:
    subprocess.run(['umount', '-l', str(path)], capture_output=True, check=False)


def fill_filesystem(path: Path) -> Path:
    """Write a ballast file into ``path`` until the filesystem reports ENOSPC; returns the ballast."""
    import errno
    ballast = path / 'ballast'
    block = b'\0' * 4096
    with open(ballast, 'wb', buffering=0) as out:
        try:
            while True:
                out.write(block)
        except OSError as err:
            if err.errno != errno.ENOSPC:
                raise
    return ballast
