"""The case runner: one (walking parameters, case) → a dict of metrics, in process, no rclpy.

A :class:`Case` is one closed-loop run of :func:`nao_walk.controller.closed_loop.run`
(WalkController + SimRobot, the same core as the nodes; ``config/sim.yaml``: noise on, 40 ms dead
time) with its own noise seed: stand until ``walk_from_s``, then the command (vx, vy, wz) (ramped
by the engine's acceleration limits), optionally one push, for ``duration_s`` of sim time. A run
stops at the fall.

The push (:class:`Push`) acts on the torso for ``duration_s`` with force = impulse / duration in
a world direction; it starts at the first cycle after ``after_s`` in which the support foot is
the left one and its phase progress (WalkTargets.progress, 0 at the switch, 1 at the planned end)
has reached ``phase`` (so the phase of a push is defined by the gait, not by the clock).

Metrics (all floats, ``nan`` where undefined)::

    fallen              1 if the robot fell, else 0
    survived_s          sim time from the command to the fall or the end [s]
    v_true_mps          forward speed over the window (ramp + 1 s .. end): displacement of the torso
                        along the world x axis / window length [m/s] (x of the start pose)
    v_lat_mps           the same along world y [m/s]
    yaw_rate_radps      torso yaw change / window length [rad/s]
    tracking_error_mps  |(v_true, v_lat) − (vx, vy)| [m/s]
    push_applied        1 if the push started, 0 otherwise (nan: case without push)
    push_survived       1 if the push started and the robot did not fall, 0 if it fell, nan if
                        the case has no push or the push never started
    power_w             mean positive mechanical joint power Σ_j max(0, τ_j q̇_j) [W] over the
                        walking time (sensors: motor torque, encoder velocity)
    cycles, cpu_s       control cycles simulated and process CPU time of the case [s]

``run_cases(jobs, processes)`` (or a :class:`CasePool` kept for many calls) evaluates many
(overrides, case) pairs, in parallel with ``multiprocessing`` when processes > 1; the result order is the input order and every result
depends only on its own pair (deterministic, whatever the number of processes).
"""
from __future__ import annotations

import math
import multiprocessing
import time
from dataclasses import asdict, dataclass, replace
from typing import Iterable, Mapping

import numpy as np

from nao_sim_bridge.sim_config import SimConfig
from nao_sim_bridge.sim_robot import SimRobot
from nao_walk.controller.closed_loop import RunLog, WalkController, run
from nao_walk.gait.command_envelope import passing_limits
from nao_walk.controller.walk_config import WalkConfig
from nao_walk.lipm.types import Side

PUSH_DIRECTIONS = {'left': (0.0, 1.0), 'right': (0.0, -1.0), 'front': (-1.0, 0.0),
                   'back': (1.0, 0.0)}
"""Direction the push comes *from* → unit force (x, y) in world axes ('front': pushed
backwards)."""
Overrides = Mapping[str, Mapping[str, float]]
METRICS = ('fallen', 'survived_s', 'v_true_mps', 'v_lat_mps', 'yaw_rate_radps',
           'tracking_error_mps', 'push_applied', 'push_survived', 'power_w', 'cycles', 'cpu_s')


class CaseError(ValueError):
    """An invalid case (unknown push direction, non-positive duration, ...)."""


@dataclass(frozen=True)
class Push:
    """A push at the torso (see module docstring); impulse [N s], phase 0..1 of left support."""

    direction: str = 'left'
    impulse_ns: float = 1.0
    after_s: float = 5.0
    phase: float = 0.5
    duration_s: float = 0.1

    def force(self) -> tuple[float, float, float]:
        ux, uy = PUSH_DIRECTIONS[self.direction]
        f = self.impulse_ns / self.duration_s
        return (f * ux, f * uy, 0.0)


@dataclass(frozen=True)
class Case:
    """One closed-loop run (see module docstring)."""

    seed: int = 0
    vx_mps: float = 0.2
    vy_mps: float = 0.0
    wz_radps: float = 0.0
    duration_s: float = 12.0
    walk_from_s: float = 1.0
    push: Push | None = None

    def check(self) -> None:
        if not (self.duration_s > self.walk_from_s >= 0.0):
            raise CaseError('need duration_s > walk_from_s >= 0')
        if self.push is not None:
            if self.push.direction not in PUSH_DIRECTIONS:
                raise CaseError(f'push direction must be one of {sorted(PUSH_DIRECTIONS)}')
            if not (self.push.duration_s > 0.0 and 0.0 <= self.push.phase <= 1.0):
                raise CaseError('push needs duration_s > 0 and 0 <= phase <= 1')

    def as_dict(self) -> dict:
        return asdict(self)


def _ramp_s(config: WalkConfig, case: Case) -> float:
    """Time the engine needs to reach the command [s] (acceleration limits) + 1 s to settle."""
    g = config.gait
    ramps = [abs(case.vx_mps) / g.accel_x_mps2, abs(case.vy_mps) / g.accel_y_mps2,
             abs(case.wz_radps) / g.accel_yaw_radps2]
    return max(ramps) + 1.0


def lift_speed_limits(config: WalkConfig, case: Case) -> WalkConfig:
    """``config`` with the engine's speed limits raised where they are below ``n`` times the
    case's command component, ``n`` = its number of non-zero axes (a case asks how a speed
    walks; the clamp would test a slower one). The envelope sums the axis ratios
    (nao_walk.gait.command_envelope), so ``n x`` each component lets a combined command pass
    unchanged."""
    g = config.gait
    need = passing_limits(case.vx_mps, case.vy_mps, case.wz_radps)
    lifted = replace(g, max_forward_speed_mps=max(g.max_forward_speed_mps, need.forward_mps),
                     max_backward_speed_mps=max(g.max_backward_speed_mps, need.backward_mps),
                     max_side_speed_mps=max(g.max_side_speed_mps, need.side_mps),
                     max_yaw_rate_radps=max(g.max_yaw_rate_radps, need.yaw_radps))
    return config if lifted == g else replace(config, gait=lifted)


def run_case(overrides: Overrides, case: Case) -> dict[str, float]:
    """Metrics of one case with ``overrides`` ({section: {key: value}} of config/walk.yaml,
    read through :meth:`WalkConfig.load`, so unknown keys raise) — see the module docstring."""
    case.check()
    c0 = time.process_time()
    config = lift_speed_limits(WalkConfig.load({s: dict(v) for s, v in overrides.items()}), case)
    sim = SimRobot(replace(SimConfig.load(), noise_seed=int(case.seed)))
    ctl = WalkController(config)
    dt = sim.config.dcm_cycle_s
    state = {'push_t': None, 'energy_j': 0.0}

    def schedule(t, sim, ctl):
        if abs(t - case.walk_from_s) < 0.5 * dt:
            ctl.walker.set_command(case.vx_mps, case.vy_mps, case.wz_radps)
        if t > case.walk_from_s:
            s = sim.sensors
            state['energy_j'] += dt * float(np.maximum(s.joint_effort * s.joint_velocity,
                                                       0.0).sum())
        p = case.push
        if (p is not None and state['push_t'] is None and t >= p.after_s
                and ctl.last is not None and ctl.last.targets.support == Side.LEFT
                and ctl.last.targets.progress >= p.phase):
            sim.push(p.force(), duration_s=p.duration_s)
            state['push_t'] = t
        if sim.fallen:
            raise StopIteration

    log = RunLog()
    try:
        run(sim, ctl, case.duration_s, schedule, log)
    except StopIteration:
        pass
    metrics = _metrics(log, case, _ramp_s(config, case), state['push_t'], state['energy_j'])
    metrics['cpu_s'] = time.process_time() - c0
    return metrics


def _metrics(log: RunLog, case: Case, ramp_s: float, push_t: float | None,
             energy_j: float) -> dict[str, float]:
    t = np.asarray(log.t)
    torso = np.asarray(log.torso).reshape(-1, 4)
    fallen = bool(log.fallen)
    end_s = float(log.fall_time_s) if fallen else case.duration_s
    out = dict.fromkeys(METRICS, math.nan)
    out['fallen'] = float(fallen)
    out['survived_s'] = max(0.0, end_s - case.walk_from_s)
    out['cycles'] = float(len(t))
    start = case.walk_from_s + ramp_s
    window = (t >= start) & (t <= end_s)
    if window.sum() >= 2:
        k0, k1 = np.flatnonzero(window)[[0, -1]]
        span = float(t[k1] - t[k0])
        out['v_true_mps'] = float(torso[k1, 0] - torso[k0, 0]) / span
        out['v_lat_mps'] = float(torso[k1, 1] - torso[k0, 1]) / span
        yaw = np.unwrap(torso[k0:k1 + 1, 3])
        out['yaw_rate_radps'] = float(yaw[-1] - yaw[0]) / span
        out['tracking_error_mps'] = math.hypot(out['v_true_mps'] - case.vx_mps,
                                               out['v_lat_mps'] - case.vy_mps)
    walking_s = out['survived_s']
    out['power_w'] = energy_j / walking_s if walking_s > 0 else 0.0
    if case.push is not None:
        out['push_applied'] = float(push_t is not None)
        if push_t is not None:
            out['push_survived'] = float(not fallen)
    return out


def _run_job(job: tuple[Overrides, Case]) -> dict[str, float]:
    return run_case(*job)


class CasePool:
    """A pool of ``processes`` workers kept for many :meth:`map` calls (the workers import
    MuJoCo and the controller once); ``processes`` <= 1 runs in this process. Use as a context
    manager."""

    def __init__(self, processes: int = 1) -> None:
        self.processes = max(1, int(processes))
        self._pool = None
        if self.processes > 1:
            self._pool = multiprocessing.get_context('spawn').Pool(self.processes)

    def map(self, jobs: Iterable[tuple[Overrides, Case]]) -> list[dict[str, float]]:
        """:func:`run_case` of every (overrides, case), in input order."""
        jobs = list(jobs)
        if self._pool is None or len(jobs) <= 1:
            return [_run_job(j) for j in jobs]
        return self._pool.map(_run_job, jobs, chunksize=1)

    def close(self) -> None:
        if self._pool is not None:
            self._pool.close()
            self._pool.join()
            self._pool = None

    def __enter__(self) -> 'CasePool':
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def run_cases(jobs: Iterable[tuple[Overrides, Case]], processes: int = 1) -> list[dict[str, float]]:
    """:func:`run_case` for every (overrides, case), in input order; ``processes`` > 1 runs them in
    a ``multiprocessing`` pool (each case in a fresh controller and simulator, so the results do
    not depend on the number of processes). For many calls keep a :class:`CasePool`."""
    jobs = list(jobs)
    with CasePool(processes if len(jobs) > 1 else 1) as pool:
        return pool.map(jobs)


__all__ = ['Case', 'CaseError', 'CasePool', 'METRICS', 'PUSH_DIRECTIONS', 'Push', 'run_case', 'run_cases']
