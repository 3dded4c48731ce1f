"""nao_bag analyze on a synthetic walking bag (known phases, pushes, speeds) + the numpy analysis functions."""
from __future__ import annotations

import json

import numpy as np
import pytest

from nao_logger import analyze as A
from nao_logger.analyze_bag import AnalyzeError, analyze, parse_push_duration
from nao_logger.bag_cli import main
from nao_logger.synthetic import TS, walking_bag, write_bag


@pytest.fixture(scope='module')
def walk(tmp_path_factory):
    root = tmp_path_factory.mktemp('walk')
    return walking_bag(root / 'bags', duration_s=10.0), root


def test_summary_numbers(walk):
    bag, root = walk
    s = analyze(bag, root / 'out')
    assert s['duration_s'] == pytest.approx(9.99)
    # phases of 0.5 s, the one containing the lateral push at 5 s lasts 0.7 s -> 19 phases in 10 s
    assert s['step_count'] == 19
    assert s['phases']['max_s'] == pytest.approx(0.7) and s['phases']['min_s'] == pytest.approx(0.5)
    lat, fro = s['pushes']
    assert lat['direction'] == 'lateral' and lat['t_s'] == pytest.approx(5.0)
    assert lat['impulse_Ns'] == pytest.approx([0.0, 2.0, 0.0], abs=1e-9)        # 20 N for 0.1 s
    assert lat['phase_durations']['during_s'] == pytest.approx(0.7)
    assert lat['phase_durations']['median_before_s'] == pytest.approx(0.5)
    assert fro['direction'] == 'frontal' and fro['impulse_Ns'][0] == pytest.approx(-2.0)
    assert s['falls_t_s'] == []
    # the synthetic model predicts 1.2 x the true velocity (thesis Fig. 8.10: model over-predicts)
    assert s['prediction_vs_ground_truth']['rms_ratio'] == pytest.approx(1.2, rel=1e-3)
    assert s['prediction_vs_differentiated']['rms_ratio'] == pytest.approx(1.2, rel=0.05)
    assert s['mean_speed']['vx_mps'] == pytest.approx(0.2 * (9.99 - 2.0) / 9.99, rel=0.02)
    assert s['speed_tracking']['bias'] < 0
    assert json.loads((root / 'out' / 'summary.json').read_text())['step_count'] == 19
    for name in ('fig_8_4_lateral_push.png', 'fig_8_6_frontal_push.png', 'fig_8_8_speed_tracking.png',
                 'fig_8_10_prediction.png'):
        assert name in s['figures']
        assert (root / 'out' / name).read_bytes()[:4] == b'\x89PNG'


def test_cli_and_non_walking_bag(walk, tmp_path, capsys):
    bag, _ = walk
    assert main(['analyze', str(bag), '-o', str(tmp_path / 'a')]) == 0
    out = capsys.readouterr().out
    assert 'steps: 19' in out and 'push at 5.00 s (lateral)' in out
    F = TS.types['std_msgs/msg/Float64']
    other = write_bag(tmp_path / 'b', [('/x', 'std_msgs/msg/Float64', i, F(data=1.0)) for i in range(3)])
    with pytest.raises(AnalyzeError, match='no walking topics'):
        analyze(other, tmp_path / 'c')
    assert main(['analyze', str(other)]) == 2


def test_analysis_functions():
    t = np.arange(0, 2.0, 0.1)
    sup = np.where(t < 0.5, 1, np.where(t < 0.55, 0, np.where(t < 1.2, -1, 1)))
    ph = A.support_phases(t, sup)
    assert [(p.support, round(p.duration, 6)) for p in ph] == [(1, 0.5), (-1, 0.6), (1, 0.7)]
    assert A.step_count(ph) == 2
    f = np.zeros((len(t), 3))
    f[3:5, 0] = 10.0
    (p,) = A.find_pushes(t, f, 1.0)
    assert p.impulse == pytest.approx((2.0, 0.0, 0.0)) and p.t_start == pytest.approx(0.3) and p.direction == 'frontal'
    # one message with a duration (frame_id 'base_link@0.1'), as nao_scenario sends it
    (q,) = A.find_pushes(np.array([6.0, 9.0]), np.array([[0.0, 30.0, 0.0], [0.0, 0.0, 0.0]]), 1.0,
                         np.array([0.1, np.nan]))
    assert q.impulse == pytest.approx((0.0, 3.0, 0.0)) and q.t_end == pytest.approx(6.1) and q.direction == 'lateral'
    (r,) = A.find_pushes(np.array([6.0]), np.array([[5.0, 0.0, 0.0]]), 1.0, np.array([np.nan]))
    assert r.impulse == (0.0, 0.0, 0.0) and r.direction == 'frontal'       # never cleared in the bag: no length
    assert parse_push_duration('base_link@0.25') == 0.25 and np.isnan(parse_push_duration('base_link'))
    assert A.falls(t, t > 1.0) == [pytest.approx(1.1)]
    v = A.phase_velocity(t, 0.3 * t, [1.0])
    assert np.nanmax(np.abs(v - 0.3)) < 1e-9 and np.isnan(v[[0, 9, 10, 11, -1]]).all()
    e = A.error_stats(t, 2 * t, t, t)
    assert e['rms_ratio'] == pytest.approx(2.0) and e['bias'] == pytest.approx(np.mean(t))
    assert A.mean_speed(t, 0.25 * t)['vx_mps'] == pytest.approx(0.25)


def test_scenario_time_walking_frame_and_no_frontal_figure(tmp_path):
    """A bag in a nao_scenario run directory: times from its summary.json; without a frontal push no Fig. 8.6."""
    run = tmp_path / 'run'
    bag = walking_bag(run / 'bag', duration_s=7.0, frontal_push_t_s=100.0)
    (run / 'summary.json').write_text(json.dumps({'sim_start_s': 1.5}))
    s = analyze(bag, tmp_path / 'out')
    assert s['t0_s'] == 1.5 and s['t0_source'].endswith('summary.json')
    (lat,) = s['pushes']
    assert lat['t_s'] == pytest.approx(3.5)                            # bag time 5.0 s - start 1.5 s
    assert lat['title'] == 'lateral push 20 N x 0.10 s (2.00 N s, +y) at t = 3.50 s'
    assert 'fig_8_6_frontal_push.png' not in s['figures'] and not (tmp_path / 'out' / 'fig_8_6_frontal_push.png').exists()
    assert analyze(bag, tmp_path / 'o2', t0_s=0.0)['pushes'][0]['t_s'] == pytest.approx(5.0)


def test_walking_frame_chains_planned_steps():
    t = np.arange(6) * 0.1
    support = np.array([1, 1, -1, -1, 1, 1])
    s_x = np.full(6, 0.04)
    s_y = np.array([-0.1, -0.1, 0.1, 0.1, -0.1, -0.1])
    poses = A.walking_frame_poses(t, support, s_x, s_y, np.zeros(6))
    assert poses[:, 0].tolist() == pytest.approx([0, 0, 0.04, 0.04, 0.08, 0.08])
    assert poses[:, 1].tolist() == pytest.approx([0, 0, -0.1, -0.1, 0, 0])
    # CoM 0.05 m left of the right sole (support frame) = between the feet in the walking frame
    x, y = A.to_walking_frame(t, poses, np.array([0.25]), np.array([0.0]), np.array([0.05]))
    assert (x[0], y[0]) == pytest.approx((0.04, -0.05))
    # a message that still names the left sole a cycle after the switch keeps the left frame: no jump
    x2, y2 = A.to_walking_frame_by_side(t, support, poses, np.array([0.2]), np.array([1]), np.array([0.0]),
                                        np.array([-0.05]))
    assert (x2[0], y2[0]) == pytest.approx((0.0, -0.05))
    v = A.mask_switches(t, np.ones(6), [0.2], 0.05)
    assert np.isnan(v[2]) and np.isfinite(v[[0, 1, 3, 4, 5]]).all()
