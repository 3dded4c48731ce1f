"""CMA-ES over the walking parameters, reproducible and resumable, trials logged as CSV.

One run (:class:`Tuner`):

1. trial 0 evaluates the shipped configuration (the reference score);
2. generations of ``population`` candidates: CMA-ES (package ``cmaes``, seeded) proposes unit
   coordinates u (:class:`~nao_walk.tuning.space.ParameterSpace`, start = shipped values, step
   ``sigma``), every candidate runs every case (:func:`~nao_walk.tuning.cases.run_cases`, one
   pool over candidates × cases), the objective (:class:`~nao_walk.tuning.objective.Objective`)
   scores it, CMA-ES is told the scores;
3. after each generation the trials are appended to the CSV and the best candidate so far is
   written as a partial ``config/walk.yaml`` (:func:`write_best`).

Resume: the CSV holds every evaluated u and score. A resumed run rebuilds the optimizer with the
same seed and replays the logged generations (ask → compare with the logged u → tell the logged
scores), so it continues exactly where the interrupted run stopped; a CSV from other settings
is refused. Same settings and seed → same trials, whatever ``jobs``.
"""
from __future__ import annotations

import csv
import math
import shlex
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np
import yaml
from cmaes import CMA

from nao_walk.tuning.cases import Case, CasePool, Push
from nao_walk.tuning.objective import Objective
from nao_walk.tuning.space import ParameterSpace

TERMS = ('fall', 'push', 'speed', 'track', 'power')


class TuneError(RuntimeError):
    """A CSV that does not belong to these settings, or bad settings."""


@dataclass(frozen=True)
class TuneSettings:
    """What a run evaluates (see :func:`default_cases`) and how the optimizer steps."""

    evaluations: int = 160          # CMA-ES candidates (the shipped config's trial 0 extra)
    population: int = 8
    # initial step in unit coordinates: at 0.25 every candidate of a first generation fell in
    # some case (the stable region around the shipped set is narrow), 0.1 stays near it
    sigma: float = 0.1
    seed: int = 0                   # optimizer seed
    noise_seeds: tuple[int, ...] = (0, 1)
    push_phases: tuple[float, ...] = (0.25, 0.75)
    push_directions: tuple[str, ...] = ('left', 'right', 'front', 'back')
    push_impulse_ns: float = 1.2
    push_after_s: float = 5.0
    vx_mps: float = 0.2
    # extra cases without a push, one per noise seed and command (vx [m/s], vy [m/s], wz
    # [rad/s]): the walk in other directions and in place, so that a set tuned for one speed
    # does not lose the others
    commands: tuple[tuple[float, float, float], ...] = ()
    duration_s: float = 10.0
    jobs: int = 1

    def check(self) -> None:
        if self.evaluations < 1 or self.population < 4 or not self.noise_seeds:
            raise TuneError('need evaluations >= 1, population >= 4 and a noise seed')
        if not (self.sigma > 0.0 and self.duration_s > self.push_after_s):
            raise TuneError('need sigma > 0 and duration_s > push_after_s')
        for cmd in self.commands:
            if len(cmd) != 3 or not all(math.isfinite(float(v)) for v in cmd):
                raise TuneError(f'a command is three finite numbers vx, vy, wz, got {cmd!r}')


def default_cases(s: TuneSettings) -> list[Case]:
    """noise seeds × push phases; the push direction cycles through ``push_directions`` over
    the cases (4 cases by default: 2 seeds × 2 phases, pushed from left, right, front, back);
    then noise seeds × ``commands`` without a push."""
    cases = []
    for seed in s.noise_seeds:
        for phase in s.push_phases:
            direction = s.push_directions[len(cases) % len(s.push_directions)]
            push = (Push(direction, s.push_impulse_ns, s.push_after_s, phase)
                    if s.push_impulse_ns > 0 else None)
            cases.append(Case(seed=seed, vx_mps=s.vx_mps, duration_s=s.duration_s, push=push))
    for seed in s.noise_seeds:
        for vx, vy, wz in s.commands:
            cases.append(Case(seed=seed, vx_mps=float(vx), vy_mps=float(vy), wz_radps=float(wz),
                              duration_s=s.duration_s))
    return cases


@dataclass
class Trial:
    trial: int
    generation: int                 # 0 = the shipped configuration
    u: np.ndarray
    values: np.ndarray
    terms: dict[str, float]
    cpu_s: float

    @property
    def score(self) -> float:
        return self.terms['score']


@dataclass
class TuneResult:
    trials: list[Trial] = field(default_factory=list)

    @property
    def best(self) -> Trial:
        return min(self.trials, key=lambda t: (t.score, t.trial))

    @property
    def shipped(self) -> Trial:
        return self.trials[0]


class Tuner:
    """See module docstring. ``progress(line)`` receives one line per generation."""

    def __init__(self, settings: TuneSettings = TuneSettings(),
                 space: ParameterSpace | None = None, objective: Objective = Objective(),
                 cases: Sequence[Case] | None = None) -> None:
        settings.check()
        self.settings = settings
        self.space = space if space is not None else ParameterSpace()
        self.objective = objective
        self.cases = list(cases) if cases is not None else default_cases(settings)
        for c in self.cases:
            c.check()
        self._pool: CasePool | None = None

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, us: Sequence[np.ndarray]) -> list[tuple[dict[str, float], float]]:
        """(objective terms, CPU seconds) per candidate u; all cases of all candidates in one
        pool of ``settings.jobs`` processes."""
        jobs = [(self.space.overrides(u), case) for u in us for case in self.cases]
        if self._pool is None:
            with CasePool(self.settings.jobs) as pool:
                metrics = pool.map(jobs)
        else:
            metrics = self._pool.map(jobs)
        n = len(self.cases)
        out = []
        for i in range(len(us)):
            ms = metrics[i * n:(i + 1) * n]
            out.append((self.objective.terms(self.cases, ms), sum(m['cpu_s'] for m in ms)))
        return out

    # ----------------------------------------------------------------------- CSV
    def header(self) -> list[str]:
        return (['trial', 'generation', 'score', *TERMS, 'cpu_s']
                + [f'u:{n}' for n in self.space.names] + self.space.names)

    def _row(self, t: Trial) -> list:
        return ([t.trial, t.generation, repr(t.score), *(repr(t.terms[k]) for k in TERMS),
                 f'{t.cpu_s:.3f}'] + [repr(float(v)) for v in t.u]
                + [repr(float(v)) for v in t.values])

    def read_csv(self, path: Path) -> list[Trial]:
        with open(path, newline='', encoding='utf-8') as fh:
            rows = list(csv.reader(fh))
        if not rows:
            return []
        if rows[0] != self.header():
            raise TuneError(f'{path}: columns differ from this parameter space; '
                            'use another --csv or the same --space')
        names = self.space.names
        trials = []
        for r in rows[1:]:
            d = dict(zip(rows[0], r))
            terms = {k: float(d[k]) for k in TERMS}
            terms['score'] = float(d['score'])
            trials.append(Trial(int(d['trial']), int(d['generation']),
                                np.array([float(d[f'u:{n}']) for n in names]),
                                np.array([float(d[n]) for n in names]), terms, float(d['cpu_s'])))
        return trials

    # ----------------------------------------------------------------------- run
    def run(self, csv_path: str | Path, best_path: str | Path | None = None,
            resume: bool = False, progress: Callable[[str], None] | None = None,
            command: str | None = None) -> TuneResult:
        """Run (or with ``resume`` continue) until ``settings.evaluations`` candidates are in
        the CSV; returns every trial."""
        with CasePool(self.settings.jobs) as pool:
            self._pool = pool
            try:
                return self._run(csv_path, best_path, resume, progress, command)
            finally:
                self._pool = None

    def _run(self, csv_path, best_path, resume, progress, command) -> TuneResult:
        s = self.settings
        csv_path = Path(csv_path)
        say = progress or (lambda line: None)
        done = self.read_csv(csv_path) if resume and csv_path.exists() else []
        if not resume or not done:
            csv_path.parent.mkdir(parents=True, exist_ok=True)
            with open(csv_path, 'w', newline='', encoding='utf-8') as fh:
                csv.writer(fh).writerow(self.header())
        result = TuneResult()
        optimizer = CMA(mean=self.space.start(), sigma=s.sigma,
                        bounds=np.tile([0.0, 1.0], (len(self.space), 1)), seed=s.seed,
                        population_size=s.population)
        self._replay(optimizer, done, result)
        if not result.trials:
            u0 = self.space.start()
            (terms, cpu), = self.evaluate([u0])
            self._append(csv_path, [Trial(0, 0, u0, self.space.values(u0), terms, cpu)], result)
            say(f'shipped configuration: score {terms["score"]:.4f} ({_terms(terms)}), '
                f'{cpu:.1f} s CPU for {len(self.cases)} cases')
        t_start = time.monotonic()
        evaluated_here = 0
        while len(result.trials) - 1 < s.evaluations:
            generation = optimizer.generation + 1
            us = [optimizer.ask() for _ in range(optimizer.population_size)]
            scored = self.evaluate(us)
            first = len(result.trials)
            batch = [Trial(first + i, generation, u, self.space.values(u), terms, cpu)
                     for i, (u, (terms, cpu)) in enumerate(zip(us, scored))]
            optimizer.tell([(t.u, t.score) for t in batch])
            self._append(csv_path, batch, result)
            evaluated_here += len(batch)
            if best_path is not None:
                write_best(best_path, self, result, command)
            best = result.best
            wall = time.monotonic() - t_start
            left = s.evaluations - (len(result.trials) - 1)
            scores = sorted(t.score for t in batch)
            say(f'generation {generation}: trials {len(result.trials) - 1}/{s.evaluations}, '
                f'this generation best {scores[0]:.4f} median {scores[len(scores) // 2]:.4f}; '
                f'best so far {best.score:.4f} (trial {best.trial}; shipped '
                f'{result.shipped.score:.4f}); {wall / evaluated_here:.1f} s wall per '
                f'candidate, ~{left * wall / evaluated_here / 60:.1f} min left')
        if best_path is not None:
            write_best(best_path, self, result, command)
        return result

    def _replay(self, optimizer: CMA, done: list[Trial], result: TuneResult) -> None:
        if not done:
            return
        if done[0].generation != 0:
            raise TuneError('CSV does not start with the shipped configuration (trial 0)')
        result.trials.append(done[0])
        rest = done[1:]
        pop = optimizer.population_size
        if len(rest) % pop:
            raise TuneError(f'CSV holds {len(rest)} CMA trials, not whole generations of {pop}')
        for g in range(0, len(rest), pop):
            batch = rest[g:g + pop]
            for t in batch:
                u = optimizer.ask()
                if not np.allclose(u, t.u, rtol=0.0, atol=1e-9):
                    raise TuneError(f'trial {t.trial}: the CSV was written with other settings '
                                    '(seed, population, sigma, space or shipped config differ)')
            optimizer.tell([(t.u, t.score) for t in batch])
            result.trials.extend(batch)

    def _append(self, path: Path, batch: list[Trial], result: TuneResult) -> None:
        with open(path, 'a', newline='', encoding='utf-8') as fh:
            w = csv.writer(fh)
            for t in batch:
                w.writerow(self._row(t))
        result.trials.extend(batch)


def _terms(terms: dict[str, float]) -> str:
    return ', '.join(f'{k} {terms[k]:.3f}' for k in TERMS)


def write_best(path: str | Path, tuner: Tuner, result: TuneResult,
               command: str | None = None) -> None:
    """The best trial as a partial config/walk.yaml (only the tuned keys), with a header that
    says which run produced it."""
    best, shipped = result.best, result.shipped
    s = tuner.settings
    command = command or ' '.join(shlex.quote(a) for a in sys.argv)
    cases = '; '.join(
        f'seed {c.seed} vx {c.vx_mps} m/s'
        + (f' vy {c.vy_mps} m/s' if c.vy_mps else '') + (f' wz {c.wz_radps} rad/s' if c.wz_radps else '')
        + f' {c.duration_s:g} s'
        + (f' push {c.push.impulse_ns} N s from {c.push.direction} at phase {c.push.phase}'
           if c.push else '') for c in tuner.cases)
    lines = [
        '# Tuned walking parameters: a partial config/walk.yaml (same sections and keys), applied',
        '# on top of it (WalkConfig.load(overrides) / ROS parameter config_overlay).',
        f'# Produced by: {command}',
        f'# Best of {len(result.trials) - 1} CMA-ES candidates (population {s.population}, sigma '
        f'{s.sigma}, seed {s.seed}): trial {best.trial}, score {best.score:.4f} '
        f'({_terms(best.terms)}); shipped configuration: {shipped.score:.4f} '
        f'({_terms(shipped.terms)}).',
        f'# Objective weights: {tuner.objective.as_dict()}; cases: {cases}.',
    ]
    body = tuner.space.overrides(best.u)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + '.tmp')
    tmp.write_text('\n'.join(lines) + '\n' + yaml.safe_dump(body, sort_keys=False),
                   encoding='utf-8')
    tmp.replace(path)


__all__ = ['TuneError', 'TuneResult', 'TuneSettings', 'Trial', 'Tuner', 'default_cases',
           'write_best']
