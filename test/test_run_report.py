"""Run report from synthetic recordings: CSV format, summary numbers, push survival, plots."""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from nao_walk.scenario import report as rr
from nao_walk.scenario.report import PushRecord, Recording, ReportError

PNG = b'\x89PNG\r\n\x1a\n'


def walking_recording(vx: float = 0.2, t_end: float = 10.0, walk=(2.0, 8.0), yaw: float = 0.0,
                      fall_at: float | None = None) -> Recording:
    """Torso at 100 Hz: stands, walks forward along ``yaw`` at vx with a 2 cm, 0.5 Hz lateral
    sway (zero at every whole second of the walk), stands again."""
    rec = Recording()
    c, s = math.cos(yaw), math.sin(yaw)
    for k in range(int(round(t_end * 100)) + 1):
        t = k / 100
        fwd = vx * (min(max(t, walk[0]), walk[1]) - walk[0])
        lat = 0.02 * math.sin(math.pi * (t - walk[0])) if walk[0] <= t <= walk[1] else 0.0
        rec.torso.append((t, 1.0 + c * fwd - s * lat, -0.5 + s * fwd + c * lat, 0.31, yaw))
        rec.fallen.append((t, fall_at is not None and t >= fall_at))
        rec.com.append((t, 1.0 + c * fwd, -0.5 + s * fwd))
        rec.zmp.append((t, 1.0 + c * fwd, -0.5 + s * fwd + 0.05 * math.copysign(1, lat or 1)))
    return rec


def test_resample_is_identity_on_the_grid_and_interpolates_off_it():
    rows = [(k / 100, k * 0.001, 0.0, 0.3, 0.0) for k in range(50)]
    out = rr.resample(rows)
    assert out.shape == (50, 5) and np.allclose(out, rows)
    # 12 ms samples (V6 cycle) with one missing, unsorted and one duplicate -> 10 ms grid
    src = [(k * 0.012, k * 0.012 * 0.5, 0.0, 0.3, 0.0) for k in range(0, 101) if k != 40]
    src = src[::-1] + [src[3]]
    out = rr.resample(src)
    assert out[0, 0] == 0.0 and out[-1, 0] == pytest.approx(1.2) and out.shape[0] == 121
    assert np.allclose(np.diff(out[:, 0]), 0.01)
    assert np.allclose(out[:, 1], 0.5 * out[:, 0])
    # yaw across +-pi interpolates the short way
    out = rr.resample([(0.0, 0, 0, 0, 3.1), (0.02, 0, 0, 0, -3.1)])
    assert out[1, 4] == pytest.approx(math.pi, abs=1e-9) or out[1, 4] == pytest.approx(-math.pi)
    with pytest.raises(ReportError):
        rr.resample([])


def test_ground_truth_csv_format(tmp_path: Path):
    rows = rr.resample(walking_recording().torso)
    path = tmp_path / 'gt.csv'
    rr.write_ground_truth_csv(path, rows)
    lines = path.read_text().splitlines()
    assert lines[0] == 't_s;x_m;y_m;z_m;yaw_rad'
    assert len(lines) == 1 + 1001
    parsed = list(csv.reader(lines[1:], delimiter=';'))
    assert all(len(r) == 5 for r in parsed)
    assert parsed[0] == ['0.000', '1.000000', '-0.500000', '0.310000', '0.000000']
    assert float(parsed[500][0]) == 5.0 and float(parsed[500][1]) == pytest.approx(1.6)


def test_motion_summary_numbers():
    rows = rr.resample(walking_recording(vx=0.2).torso)
    m = rr.motion_summary(rows, (2.0, 8.0))
    assert m['forward_distance_m'] == pytest.approx(1.2, abs=1e-6)
    assert m['lateral_distance_m'] == pytest.approx(0.0, abs=1e-6)
    assert m['mean_speed_mps'] == pytest.approx(0.2, abs=1e-6)
    assert m['distance_m'] == pytest.approx(1.2, abs=1e-6)
    assert m['path_length_m'] > 1.2          # the sway adds path, not displacement
    assert m['walking_interval_s'] == [2.0, 8.0]
    # heading 90 deg: forward is world +y
    rows = rr.resample(walking_recording(vx=0.1, yaw=math.pi / 2).torso)
    m = rr.motion_summary(rows, (2.0, 8.0))
    assert m['forward_distance_m'] == pytest.approx(0.6, abs=1e-6)
    assert m['mean_speed_mps'] == pytest.approx(0.1, abs=1e-6)
    # interval clipped to the recorded span; never walking -> None
    m = rr.motion_summary(rows, (2.0, 50.0))
    assert m['walking_interval_s'] == [2.0, 10.0]
    assert m['mean_speed_mps'] == pytest.approx(0.6 / 8.0, abs=1e-6)
    assert rr.motion_summary(rows, None)['mean_speed_mps'] is None


def test_push_survival_logic():
    push = PushRecord(5.0, 0.1, 30.0, 'lateral_left', (0.0, 30.0, 0.0))
    assert push.impulse_Ns == pytest.approx(3.0)
    out = rr.push_outcome(push, None, 10.0, 3.0)
    assert out['survived'] is True and out['window_complete'] is True
    assert out['impulse_Ns'] == pytest.approx(3.0) and out['direction'] == 'lateral_left'
    assert rr.push_outcome(push, 6.0, 10.0, 3.0)['survived'] is False
    assert rr.push_outcome(push, 8.1, 10.0, 3.0)['survived'] is False     # inside 5.1 + 3
    assert rr.push_outcome(push, 8.2, 10.0, 3.0)['survived'] is True      # fell later
    assert rr.push_outcome(push, 4.0, 10.0, 3.0)['survived'] is None      # lay already
    short = rr.push_outcome(push, None, 7.0, 3.0)
    assert short['survived'] is True and short['window_complete'] is False
    assert rr.first_fall([(0.0, False), (2.5, True), (2.6, True)]) == 2.5
    assert rr.first_fall([(0.0, False)]) is None


def test_write_report_files_and_summary(tmp_path: Path):
    rec = walking_recording(fall_at=9.0)
    rec.pushes = [PushRecord(4.0, 0.1, 30.0, 'lateral_left', (0.0, 30.0, 0.0)),
                  PushRecord(7.0, 0.2, 20.0, 'frontal', (-20.0, 0.0, 0.0))]
    summary = rr.write_report(tmp_path, 'synthetic', 10.0, rec, walking=(2.0, 8.0),
                              goal_pose=(2.0, -0.5, 0.0), extra={'completed': True})
    on_disk = json.loads((tmp_path / 'summary.json').read_text())
    assert on_disk == json.loads(json.dumps(summary))
    for key in ('scenario', 'duration_s', 'distance_m', 'mean_speed_mps', 'fell', 'pushes'):
        assert key in on_disk
    assert on_disk['scenario'] == 'synthetic' and on_disk['duration_s'] == 10.0
    assert on_disk['fell'] is True and on_disk['fall_time_s'] == pytest.approx(9.0)
    assert on_disk['mean_speed_mps'] == pytest.approx(0.2, abs=1e-6)
    assert on_disk['distance_m'] == pytest.approx(1.2, abs=1e-6)
    assert [p['survived'] for p in on_disk['pushes']] == [True, False]
    assert on_disk['pushes'][1]['impulse_Ns'] == pytest.approx(4.0)
    assert on_disk['goal_error_m'] == pytest.approx(0.2, abs=1e-6)   # end x 2.2
    assert on_disk['ground_truth_rows'] == 1001 and on_disk['completed'] is True
    assert on_disk['plot_source'] == 'ground_truth'
    assert (tmp_path / 'ground_truth.csv').read_text().startswith('t_s;x_m;y_m;z_m;yaw_rad\n')
    for name in ('com_origin.png', 'trajectory.png'):
        data = (tmp_path / name).read_bytes()
        assert data.startswith(PNG) and len(data) > 5000


def test_plot_prefers_walk_topics(tmp_path: Path):
    rec = Recording()
    for k in range(300):
        t = k / 100
        rec.com_state.append((t, 0.01 * t, 0.05 * math.sin(math.pi * t)))
        rec.lipm.append((t, 0.0, 0.05 * math.copysign(1, math.sin(math.pi * t)), 0.01 * t,
                         0.04 * math.sin(math.pi * t)))
    assert rr.plot_com_origin(tmp_path / 'a.png', rec) == 'walk'
    assert (tmp_path / 'a.png').read_bytes().startswith(PNG)
    assert rr.plot_com_origin(tmp_path / 'b.png', Recording()) == 'ground_truth'
    assert (tmp_path / 'b.png').stat().st_size > 1000


def test_no_torso_data_writes_a_summary_and_raises(tmp_path: Path):
    rec = Recording(fallen=[(0.0, True)])
    with pytest.raises(ReportError, match='no torso'):
        rr.write_report(tmp_path, 'empty', 3.0, rec, walking=None, extra={'completed': False})
    summary = json.loads((tmp_path / 'summary.json').read_text())
    assert summary['fell'] is True and summary['distance_m'] is None
    assert summary['completed'] is False and 'no torso' in summary['report_error']
    assert not (tmp_path / 'ground_truth.csv').exists()


def test_phase_switches_and_push_phase_lengthening():
    """0.5 s phases, the one starting at 5.0 s (push at 5.2 s) lasts 0.8 s."""
    switch_times = [0.5 * k for k in range(1, 11)] + [5.8, 6.3, 6.8]
    rec_lipm, side, k = [], 1.0, 0
    for i in range(0, 720):
        t = i / 100
        while k < len(switch_times) and t >= switch_times[k] - 1e-9:
            side, k = -side, k + 1
        rec_lipm.append((t, 0.0, 0.05 * side, 0.0, 0.04 * side, side))
    rec_lipm.insert(100, (1.0, 0.0, 0.0, 0.0, 0.0, 0.0))     # both-feet sample: ignored
    switches = rr.phase_switches(rec_lipm)
    assert switches == pytest.approx([0.5 * k for k in range(1, 11)] + [5.8, 6.3, 6.8])
    push = PushRecord(5.2, 0.1, 30.0, 'lateral_left', (0.0, 30.0, 0.0))
    summary, per_push = rr.phase_stats(switches, [push])
    assert summary['switches'] == 13 and summary['median_phase_s'] == pytest.approx(0.5)
    assert per_push[0]['phase_s'] == pytest.approx(0.8)
    assert per_push[0]['phase_before_s'] == pytest.approx(0.5)
    late = PushRecord(7.0, 0.1, 30.0, 'frontal', (-30.0, 0.0, 0.0))
    assert rr.phase_stats(switches, [late])[1][0]['phase_s'] is None     # phase never ended
