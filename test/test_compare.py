"""nao_compare end to end (--quick: one speed and one push per strategy) and the Ray runner
(two quick cases on a local Ray instance give the in-process results)."""
import json
import math

import pytest

from nao_walk.tools.compare import ROWS, Runner, main
from nao_walk.tools.compare_cases import Case, deterministic


def test_quick_battery_writes_a_row_per_strategy(tmp_path, capsys):
    assert main(['--quick', '--no-trace', '--runs-dir', str(tmp_path)]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    run_dir = tmp_path / out[-1].split('/')[-1]
    assert out[-1].endswith('_compare') and run_dir.is_dir()
    md = (run_dir / 'compare.md').read_text()
    data = json.loads((run_dir / 'compare.json').read_text())
    assert [r['strategy'] for r in data['table']] == list(ROWS)
    for name in ROWS:
        assert f'| {name} |' in md
    assert len(data['results']['walk']) == len(ROWS)
    for r in data['table']:
        assert r['model_us'] > 0 and r['cycle_us'] > r['model_us']
    lipm = data['table'][0]
    assert lipm['strategy'] == 'lipm' and lipm['max_speed_mps'] == pytest.approx(0.15)
    assert (run_dir / 'compare_bars.png').is_file()


def test_ray_local_gives_the_in_process_results():
    ray = pytest.importorskip('ray')
    cases = [Case('lipm', 'walk', 0, 0.15, 1.0, settle_s=0.5),
             Case('preview', 'walk', 1, 0.15, 1.0, settle_s=0.5, base='preview')]
    local = Runner(1).run(cases, 'in process')
    try:
        runner = Runner(1, 'local')
    except Exception as exc:  # noqa: BLE001 -- ray raises a bare Exception on a slow start
        if 'timed out during startup' in str(exc):
            # the raylet must register with the GCS within Ray's fixed 30 s; on 2 cores at a
            # load average of ~25 it did not
            ray.shutdown()
            pytest.skip(f'local Ray instance did not start: {exc}')
        raise
    try:
        remote = runner.run(cases, 'ray')
    finally:
        runner.close()
    assert not ray.is_initialized()
    assert [deterministic(r) for r in remote] == [deterministic(r) for r in local]
    assert all(math.isfinite(r['dist_m']) for r in local)
