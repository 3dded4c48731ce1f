import json
import math

from nao_walk.tools.compare_report import markdown_table, write_report

ROW = {'strategy': 'lipm', 'max_speed_mps': 0.25, 'track_err_0.1_mps': 0.01, 'fell_0.1': 0,
       'track_err_0.2_mps': 0.02, 'fell_0.2': 1, 'track_err_0.3_mps': math.nan, 'fell_0.3': 2,
       'drift_mps': 0.02, 'fell_in_place': 0, 'push_0_Ns': 1.5, 'push_0.2_Ns': 1.0,
       'zmp_margin_median_mm': 20.0, 'zmp_margin_p5_mm': 3.0, 'energy_j_per_m': 900.0,
       'model_us': 150.0, 'cycle_us': 4000.0}


def test_markdown_table_marks_falls():
    md = markdown_table([ROW])
    lines = md.splitlines()
    assert lines[0].startswith('| strategy | max stable v [m/s]')
    assert '| lipm | 0.25 | 0.010 | 0.020 (1 fell) | fell (2) | 0.020 |' in lines[2]


def test_write_report_files(tmp_path):
    cfg = {'seeds': [0], 'speeds': [0.2], 'walk_s': 2.0, 'impulses': [0.5],
           'directions': ['left'], 'phases': 1, 'push_modes': [0.0]}
    results = {'walk': [], 'push': [], 'push_passed': [], 'trace': [{
        'case': {'strategy': 'lipm', 'push_time_s': 1.0}, 'survived': True, 'fall_time_s': None,
        'trace': {'t': [0.0, 1.0, 2.0], 'com': [[0, 0], [0, 0.01], [0, 0]],
                  'zmp': [[0, 0], [0, float('nan')], [0, 0]]}}]}
    md = write_report(tmp_path, 'nao_compare --quick', cfg, [ROW], results, 1.0)
    assert (tmp_path / 'compare.md').read_text() == md
    data = json.loads((tmp_path / 'compare.json').read_text())
    assert data['table'][0]['track_err_0.3_mps'] is None
    assert '"t": [' not in json.dumps(data['results'])
    assert (tmp_path / 'compare_bars.png').stat().st_size > 1000
    assert (tmp_path / 'compare_push_traces.png').stat().st_size > 1000
