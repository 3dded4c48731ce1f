"""Tune the walking parameters with CMA-ES over the in-process closed loop (nao_walk.tuning).

Every candidate runs every case: noise seeds × push phases (default 2 × 2 = 4 cases of 10 s at
0.2 m/s, a 1.2 N s push from the left, right, front and back at 25 % / 75 % of a left-support
phase), plus ``--commands`` cases without a push (per noise seed: backward, sideways, turning,
in place); the objective (nao_walk/tuning/objective.py) weighs falls, pushes not survived, speed
not reached, tracking error and joint power. Trials go to a CSV (one row per candidate, the
shipped configuration first), the best set to a partial config/walk.yaml that the nodes load
with ``--ros-args -p config_overlay:=tuned/walk`` and the in-process loop with
``WalkConfig.load(read_overrides('tuned/walk'))``.

Examples:
  .venv/bin/python bench/tune.py --evaluations 160 --jobs 2          # a full run
  .venv/bin/python bench/tune.py --evaluations 160 --jobs 2 --resume  # continue it
  .venv/bin/python bench/tune.py --space config/tuned/space_v3.yaml --evaluations 80 --sigma 0.2 \\
      --commands 0,0,0 0.1,0,0 ' -0.1,0,0' 0,0.1,0 0,0,0.4 0.25,0,0 --jobs 2  # every direction
  .venv/bin/python bench/tune.py --evaluations 8 --population 4 --duration 3 --push-after 2 \\
      --seeds 0 --phases 0.5 --csv /tmp/t.csv --out /tmp/t.yaml     # a smoke test
"""
from __future__ import annotations

import argparse
import os
import shlex
import sys
import time

from nao_walk.description.resources import share_root
from nao_walk.tuning import Objective, ParameterSpace, TuneSettings, Tuner


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    d = TuneSettings()
    root = share_root()
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0], epilog=__doc__.split(
        '\n\n', 1)[1], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--evaluations', type=int, default=d.evaluations,
                   help=f'CMA-ES candidates (default {d.evaluations}; + the shipped config)')
    p.add_argument('--population', type=int, default=d.population,
                   help=f'candidates per generation (default {d.population})')
    p.add_argument('--sigma', type=float, default=d.sigma,
                   help=f'initial step in unit coordinates (default {d.sigma})')
    p.add_argument('--seed', type=int, default=d.seed, help='optimizer seed (default 0)')
    p.add_argument('--seeds', type=int, nargs='+', default=list(d.noise_seeds),
                   help='sensor noise seeds of the cases (default 0 1)')
    p.add_argument('--phases', type=float, nargs='+', default=list(d.push_phases),
                   help='push phases, fraction of a left-support phase (default 0.25 0.75)')
    p.add_argument('--push', type=float, default=d.push_impulse_ns,
                   help=f'push impulse [N s] over 0.1 s, 0 = no push (default {d.push_impulse_ns})')
    p.add_argument('--push-after', type=float, default=d.push_after_s,
                   help=f'earliest push time [s] (default {d.push_after_s})')
    p.add_argument('--vx', type=float, default=d.vx_mps,
                   help=f'forward command [m/s] (default {d.vx_mps})')
    p.add_argument('--commands', nargs='+', default=[], metavar='VX,VY,WZ',
                   help="extra cases without a push, per noise seed: 'vx,vy,wz' [m/s, m/s, "
                        "rad/s]; write ' -0.1,0,0' for a negative vx (default none)")
    p.add_argument('--duration', type=float, default=d.duration_s,
                   help=f'sim time per case [s] (default {d.duration_s})')
    p.add_argument('--space', help='YAML file section.key: [low, high] (default: built-in)')
    p.add_argument('--jobs', type=int, default=os.cpu_count() or 1,
                   help='processes (default: all cores)')
    p.add_argument('--csv', default=str(root / 'bench' / 'results' / 'tune_trials.csv'),
                   help='trial log (default bench/results/tune_trials.csv)')
    p.add_argument('--out', default=str(root / 'config' / 'tuned' / 'walk.yaml'),
                   help='best set, a partial walk.yaml (default config/tuned/walk.yaml)')
    p.add_argument('--resume', action='store_true',
                   help='continue the run logged in --csv (same settings required)')
    return p.parse_args(argv)


def parse_command(text: str) -> tuple[float, float, float]:
    """'vx,vy,wz' -> three floats (argparse error otherwise)."""
    try:
        vx, vy, wz = (float(v) for v in text.split(','))
    except ValueError:
        raise SystemExit(f"tune.py: --commands takes 'vx,vy,wz', got {text!r}") from None
    return vx, vy, wz


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    settings = TuneSettings(evaluations=args.evaluations, population=args.population,
                            sigma=args.sigma, seed=args.seed, noise_seeds=tuple(args.seeds),
                            push_phases=tuple(args.phases), push_impulse_ns=args.push,
                            push_after_s=args.push_after, vx_mps=args.vx,
                            commands=tuple(parse_command(c) for c in args.commands),
                            duration_s=args.duration, jobs=args.jobs)
    space = ParameterSpace.from_file(args.space) if args.space else ParameterSpace()
    tuner = Tuner(settings, space, Objective())
    command = ' '.join(shlex.quote(a) for a in ['bench/tune.py', *(argv if argv is not None
                                                                   else sys.argv[1:])])
    print(f'{len(space)} parameters, {len(tuner.cases)} cases per candidate, '
          f'{settings.evaluations} candidates, {settings.jobs} processes '
          f'[load average {os.getloadavg()[0]:.1f}]', flush=True)
    t0 = time.monotonic()
    result = tuner.run(args.csv, args.out, resume=args.resume,
                       progress=lambda line: print(line, flush=True), command=command)
    best = result.best
    cpu = sum(t.cpu_s for t in result.trials)
    print(f'best trial {best.trial}: score {best.score:.4f} (shipped {result.shipped.score:.4f}); '
          f'{len(result.trials)} trials, {cpu:.0f} s CPU in all, '
          f'{cpu / len(result.trials):.1f} s CPU per candidate, this session '
          f'{time.monotonic() - t0:.0f} s wall; best set in {args.out}, trials in {args.csv}')
    for name, value in zip(space.names, best.values):
        print(f'  {name}: {value:.6g}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
