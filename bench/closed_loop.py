"""Benchmark of the in-process closed loop (WalkController + SimRobot): real-time factor.

One case = the shipped config (config/walk.yaml, config/sim.yaml: noise on, 40 ms dead time),
stand 1 s, then walk forward at ``--vx`` m/s, a 0.1 s lateral push of ``--push-n`` N at 6 s (0 =
none), for ``--seconds`` of sim time. Each of ``--runs`` runs builds a fresh controller and robot
(construction not timed) and reports

    RTF_wall = sim seconds / wall seconds,   RTF_cpu = sim seconds / process CPU seconds

(the CPU figure is the one-core speed and is less sensitive to other processes on the machine);
the median over the runs is printed with the load average, so a figure says how loaded the
machine was.

``--record FILE.npz`` stores the trajectory of the last run (per cycle: joint command, simulator
qpos/qvel, estimator and target fields of the run log); ``--compare FILE.npz`` runs the same case
and prints the largest difference to the recording (0 = bit-for-bit identical), so a speed-up can
be shown not to change results. ``--profile`` prints the cProfile table of one run.

Run: ``.venv/bin/python bench/closed_loop.py [--seconds 20] [--runs 3]``.
"""
from __future__ import annotations

import argparse
import cProfile
import io
import os
import pstats
import statistics
import time
from dataclasses import dataclass

import numpy as np

from nao_sim_bridge.sim_robot import SimRobot
from nao_walk.controller.closed_loop import RunLog, WalkController, run

PUSH_AT_S = 6.0
PUSH_DURATION_S = 0.1
WALK_FROM_S = 1.0
LOG_FIELDS = ('t', 'torso', 'com_world', 'com_est', 'com_target', 'origin', 'support', 'state',
              't_e', 'phase_time', 'step_x', 'torso_pitch')


@dataclass(frozen=True)
class Case:
    seconds: float = 20.0
    vx_mps: float = 0.2
    push_n: float = 15.0


def run_case(case: Case, record: bool = False) -> tuple[dict, dict | None]:
    """One closed-loop run; (timing figures, trajectory arrays or None)."""
    sim = SimRobot()
    ctl = WalkController()
    trace: dict[str, list] = {'q_cmd': [], 'qpos': [], 'qvel': []}

    def schedule(t, sim, ctl):
        if abs(t - WALK_FROM_S) < 1e-6:
            ctl.walker.set_command(case.vx_mps, 0.0, 0.0)
        if case.push_n and abs(t - PUSH_AT_S) < 1e-6:
            sim.push((0.0, case.push_n, 0.0), duration_s=PUSH_DURATION_S)
        if record:
            trace['qpos'].append(sim.data.qpos.copy())
            trace['qvel'].append(sim.data.qvel.copy())
            if ctl.last is not None:
                trace['q_cmd'].append(ctl.last.q.copy())

    log = RunLog()
    w0, c0 = time.perf_counter(), time.process_time()
    run(sim, ctl, case.seconds, schedule, log)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    if record and ctl.last is not None:
        trace['q_cmd'].append(ctl.last.q.copy())
    figures = {'rtf_wall': case.seconds / wall, 'rtf_cpu': case.seconds / cpu,
               'fallen': log.fallen, 'x_end_m': float(log.torso[-1][0])}
    if not record:
        return figures, None
    arrays = {k: np.asarray(v, dtype=float) for k, v in trace.items()}
    for name in LOG_FIELDS:
        values = getattr(log, name)
        arrays[name] = np.asarray(values, dtype=str if values and isinstance(values[0], str)
                                  else float)
    return figures, arrays


def compare(recorded: dict, arrays: dict) -> dict[str, float]:
    """Largest absolute difference per array (labels: number that differ; inf if the shapes
    differ)."""
    out = {}
    for name, ref in recorded.items():
        new = arrays.get(name)
        if new is None or new.shape != ref.shape:
            out[name] = float('inf')
        elif ref.dtype.kind in 'US':
            out[name] = float(np.count_nonzero(new != ref))     # differing labels
        else:
            out[name] = float(np.max(np.abs(new - ref))) if ref.size else 0.0
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seconds', type=float, default=20.0, help='sim time per run [s]')
    parser.add_argument('--runs', type=int, default=3, help='timed runs (median reported)')
    parser.add_argument('--vx', type=float, default=0.2, help='forward command [m/s]')
    parser.add_argument('--push-n', type=float, default=15.0,
                        help='lateral push force at 6 s for 0.1 s [N]; 0 = none')
    parser.add_argument('--record', help='store the last run\'s trajectory (.npz)')
    parser.add_argument('--compare', help='compare the last run with a recording (.npz)')
    parser.add_argument('--profile', action='store_true', help='print a cProfile table of one run')
    parser.add_argument('--sort', default='tottime', choices=('tottime', 'cumulative'),
                        help='order of the --profile table')
    args = parser.parse_args(argv)
    case = Case(args.seconds, args.vx, args.push_n)
    if args.profile:
        prof = cProfile.Profile()
        prof.enable()
        run_case(case)
        prof.disable()
        text = io.StringIO()
        pstats.Stats(prof, stream=text).sort_stats(args.sort).print_stats(35)
        print(text.getvalue())
        return 0
    load0 = os.getloadavg()[0]
    results, arrays = [], None
    for k in range(max(1, args.runs)):
        last = k == max(1, args.runs) - 1
        figures, arrays = run_case(case, record=last and bool(args.record or args.compare))
        results.append(figures)
        print(f"run {k + 1}: RTF wall {figures['rtf_wall']:.2f}x, cpu {figures['rtf_cpu']:.2f}x, "
              f"fallen={figures['fallen']}, x_end={figures['x_end_m']:.4f} m", flush=True)
    load1 = os.getloadavg()[0]
    print(f"closed loop {case.seconds:.0f} s (vx {case.vx_mps} m/s, push {case.push_n} N): "
          f"median RTF wall {statistics.median(r['rtf_wall'] for r in results):.2f}x, "
          f"cpu {statistics.median(r['rtf_cpu'] for r in results):.2f}x over {len(results)} runs "
          f"(target >= 10x on one core) [load average {load0:.1f} -> {load1:.1f}, "
          f"{os.cpu_count()} cores]")
    if args.record:
        np.savez_compressed(args.record, **arrays)
        print(f'recorded {len(arrays["t"])} cycles to {args.record}')
    if args.compare:
        with np.load(args.compare) as data:
            recorded = {k: data[k] for k in data.files}
        diff = compare(recorded, arrays)
        worst = max(diff.values()) if diff else 0.0
        print('largest difference to the recording: ' + ', '.join(
            f'{k} {v:.3g}' for k, v in diff.items()))
        print('bit-for-bit identical' if worst == 0.0 else f'max abs difference {worst:.3g}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
