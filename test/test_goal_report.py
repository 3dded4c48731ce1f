"""Goal arrival figures by ground truth and the goal plot (nao_walk.scenario.goal_report),
on synthetic recordings."""
import math

import pytest

from nao_walk.scenario.goal_report import (GoalRecord, goal_results, plot_goal_paths,
                                           relative_goal, truth_in_odom)


def _line(t0, t1, p0, p1, n=50):
    """Samples (t, x, y, yaw) moving linearly from pose p0 to p1."""
    return [(t0 + (t1 - t0) * k / n, *[a + (b - a) * k / n for a, b in zip(p0, p1)])
            for k in range(n + 1)]


def test_errors_use_the_true_displacement_since_the_goal():
    # world frame rotated by 90 deg and shifted against odom; the robot walks 1.5 m ahead,
    # 0.5 m left and turns 90 deg; odometry says it arrived exactly, truth is 0.1 m short in x
    goal = GoalRecord(1.0, 1.5, 0.5, math.pi / 2, 'base_footprint', truth_start=(3.0, 2.0, math.pi / 2),
                      odom_start=(0.0, 0.0, 0.0))
    torso = [(t, x, y, 0.31, yaw) for t, x, y, yaw in
             _line(1.0, 11.0, (3.0, 2.0, math.pi / 2), (3.0 - 0.5, 2.0 + 1.4, math.pi))]
    odom = _line(1.0, 11.0, (0.0, 0.0, 0.0), (1.5, 0.5, math.pi / 2))
    states = [(0.5, 'idle'), (1.1, 'walking'), (10.0, 'arrived')]
    row, = goal_results([goal], states, torso, odom, 12.0)
    assert row['reached'] is True and row['time_s'] == pytest.approx(9.0)
    assert row['state'] == 'arrived'
    assert row['position_error_m'] == pytest.approx(0.1, abs=1e-4)
    assert row['yaw_error_rad'] == pytest.approx(0.0, abs=1e-4)
    assert row['odometry_position_error_m'] == pytest.approx(0.0, abs=1e-4)


def test_odom_goals_and_windows():
    # an odom-frame goal given when odometry was at (1, 0, 0): relative goal (1, 1, 0)
    g1 = GoalRecord(0.0, 2.0, 1.0, 0.0, 'odom', (0.0, 0.0, 0.0), (1.0, 0.0, 0.0))
    rel = relative_goal(g1)
    assert (rel.x, rel.y, rel.yaw) == pytest.approx((1.0, 1.0, 0.0))
    g2 = GoalRecord(5.0, 0.0, 0.0, 0.0, 'odom', (1.0, 1.0, 0.0), None)
    torso = [(t, 0.0, 0.0, 0.3, 0.0) for t in range(11)]
    states = [(1.0, 'walking'), (4.0, 'aborted'), (5.0, 'walking'), (6.0, 'arrived')]
    r1, r2 = goal_results([g1, g2], states, torso, [], 10.0)
    assert r1['reached'] is False and r1['state'] == 'aborted' and r1['time_s'] is None
    assert r1['position_error_m'] == pytest.approx(math.sqrt(2), abs=1e-4)   # never moved
    assert r2['state'] == 'arrived' and r2['reached'] and r2['time_s'] == pytest.approx(1.0)
    assert r2['position_error_m'] is None   # no odom pose when the goal was sent


def test_truth_is_aligned_with_odometry_and_plot_is_written(tmp_path):
    g = GoalRecord(0.0, 1.0, 0.0, 0.0, 'odom', truth_start=(5.0, 5.0, math.pi), odom_start=(0.0, 0.0, 0.0))
    torso = [(0.0, 5.0, 5.0, 0.3, math.pi), (1.0, 4.0, 5.0, 0.3, math.pi)]   # 1 m ahead
    pts = truth_in_odom([g], torso)
    assert pts[0] == pytest.approx((0.0, 0.0), abs=1e-12)
    assert pts[1] == pytest.approx((1.0, 0.0), abs=1e-12)
    plot_goal_paths(tmp_path / 'goals.png', [g], [(0.0, [0.0, 1.0], [0.0, 0.0])],
                    [(0.0, 0.0, 0.0, 0.0), (1.0, 0.9, 0.0, 0.0)], torso)
    assert (tmp_path / 'goals.png').stat().st_size > 1000
