"""The tuner: a tiny real run (CSV, best YAML loadable by the walking config), resume = one run."""
import csv

import numpy as np
import pytest
import yaml

from nao_walk.controller.walk_config import WalkConfig, read_overrides
from nao_walk.tuning.cases import Case
from nao_walk.tuning.optimizer import TuneError, TuneSettings, Tuner, default_cases
from nao_walk.tuning.space import ParameterSpace

SPACE = {'swing.step_height_m': (0.015, 0.04), 'speed.kp_rad_per_mps': (0.0, 0.3)}   # holds the shipped values


def test_tiny_real_run_writes_trials_and_a_loadable_best_set(tmp_path):
    settings = TuneSettings(evaluations=4, population=4, jobs=1)
    tuner = Tuner(settings, ParameterSpace(SPACE), cases=[Case(seed=0, duration_s=2.0)])
    lines = []
    result = tuner.run(tmp_path / 'trials.csv', tmp_path / 'best.yaml', progress=lines.append)
    rows = list(csv.DictReader(open(tmp_path / 'trials.csv')))
    assert [int(r['trial']) for r in rows] == [0, 1, 2, 3, 4]
    assert [int(r['generation']) for r in rows] == [0, 1, 1, 1, 1]
    assert rows[0]['swing.step_height_m'] == repr(WalkConfig.load().swing.step_height_m)
    assert all(np.isfinite(float(r['score'])) and float(r['cpu_s']) > 0 for r in rows)
    assert len(lines) == 2 and 'trials 4/4' in lines[1] and 'best so far' in lines[1]
    best = read_overrides(tmp_path / 'best.yaml')
    assert set(best) == {'swing', 'speed'}
    assert best['swing']['step_height_m'] == pytest.approx(result.best.values[0])
    header = (tmp_path / 'best.yaml').read_text().splitlines()[:5]
    assert any('Best of 4 CMA-ES candidates' in h for h in header)
    WalkConfig.load(best)


def _fake_evaluate(self, us):
    """A cheap analytic objective: minimum at step height 0.03 m, kp 0.1."""
    out = []
    for u in us:
        v = self.space.values(u)
        s = float(((v[0] - 0.03) / 0.01) ** 2 + ((v[1] - 0.1) / 0.1) ** 2)
        out.append(({'score': s, 'fall': 0.0, 'push': 0.0, 'speed': s, 'track': 0.0,
                     'power': 0.0}, 0.001))
    return out


def test_resume_continues_exactly_like_one_run(tmp_path, monkeypatch):
    monkeypatch.setattr(Tuner, 'evaluate', _fake_evaluate)
    space = ParameterSpace(SPACE)
    full = Tuner(TuneSettings(evaluations=24, population=6, seed=3), space).run(
        tmp_path / 'full.csv')
    Tuner(TuneSettings(evaluations=12, population=6, seed=3), space).run(tmp_path / 'part.csv')
    resumed = Tuner(TuneSettings(evaluations=24, population=6, seed=3), space).run(
        tmp_path / 'part.csv', resume=True)
    assert len(resumed.trials) == len(full.trials) == 25
    for a, b in zip(full.trials, resumed.trials):
        assert np.array_equal(a.u, b.u) and a.score == b.score
    assert (tmp_path / 'full.csv').read_text() == (tmp_path / 'part.csv').read_text()
    assert full.best.score < full.shipped.score
    # another optimizer seed cannot continue that log
    with pytest.raises(TuneError):
        Tuner(TuneSettings(evaluations=30, population=6, seed=4), space).run(
            tmp_path / 'part.csv', resume=True)


def test_settings_are_checked():
    with pytest.raises(TuneError):
        Tuner(TuneSettings(population=2))


def test_commands_add_one_unpushed_case_per_seed_and_command():
    s = TuneSettings(noise_seeds=(0, 1), push_phases=(0.5,),
                     commands=((0.0, 0.0, 0.0), (-0.1, 0.0, 0.0), (0.0, 0.0, 0.4)))
    cases = default_cases(s)
    assert len(cases) == 2 + 2 * 3
    assert all(c.push is not None and c.vx_mps == 0.2 for c in cases[:2])
    extra = cases[2:]
    assert all(c.push is None for c in extra)
    assert [(c.seed, c.vx_mps, c.vy_mps, c.wz_radps) for c in extra[:3]] == [
        (0, 0.0, 0.0, 0.0), (0, -0.1, 0.0, 0.0), (0, 0.0, 0.0, 0.4)]
    assert {c.seed for c in extra[3:]} == {1}
    with pytest.raises(TuneError):
        Tuner(TuneSettings(commands=((0.1, float('nan'), 0.0),)))
    with pytest.raises(TuneError):
        Tuner(TuneSettings(commands=((0.1, 0.0),)))
