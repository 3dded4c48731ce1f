"""Pose samples and progress look-ups of nao_walk.planning.sampled_path."""
import math

import numpy as np
import pytest

from nao_walk.planning.legged_plan import PlannerParams, best_plan, make_plan
from nao_walk.planning.pose2d import Pose2D, wrap_angle
from nao_walk.planning.sampled_path import SamplingParams, sample_plan
from nao_walk.planning.segments import SpeedLimits, straight, turn_in_place

P = PlannerParams()


def test_samples_start_and_end_at_the_plan_poses_with_tangent_headings():
    plan = best_plan(Pose2D(), Pose2D(1.5, 0.5, math.pi / 2), P)
    path = sample_plan(plan, SamplingParams(spacing_m=0.02))
    assert path.pose(0) == plan.start
    end = path.pose(len(path) - 1)
    assert end.distance(plan.end) < 1e-9 and abs(wrap_angle(end.yaw - plan.end.yaw)) < 1e-9
    assert path.travel_m[-1] == pytest.approx(plan.length_m, rel=1e-3)
    assert np.all(np.hypot(np.diff(path.x), np.diff(path.y)) <= 0.02 + 1e-12)
    heading = np.arctan2(np.diff(path.y), np.diff(path.x))
    mid_yaw = path.yaw[:-1] + 0.5 * np.array([wrap_angle(b - a) for a, b in
                                              zip(path.yaw[:-1], path.yaw[1:])])
    assert np.max(np.abs((heading - mid_yaw + np.pi) % (2 * np.pi) - np.pi)) < 1e-6


def test_turn_in_place_makes_progress_by_the_heading_weight():
    start = Pose2D()
    t = turn_in_place(start, math.pi / 2)
    plan = make_plan('t', (t, straight(t.end, 1.0)), P, SpeedLimits())
    path = sample_plan(plan, SamplingParams(spacing_m=0.05, spacing_rad=0.05,
                                                 heading_weight_m_per_rad=0.2))
    i = path.index_at_progress(0.2 * math.pi / 2)
    assert path.yaw[i] == pytest.approx(math.pi / 2, abs=0.06)
    assert path.progress_m[-1] == pytest.approx(0.2 * math.pi / 2 + 1.0, rel=1e-3)
    # the robot turned 45 deg on the spot: nearest sample is the middle of the turn
    j = path.nearest(Pose2D(0.0, 0.0, math.pi / 4))
    assert path.yaw[j] == pytest.approx(math.pi / 4, abs=0.03)


def test_nearest_only_moves_forward_within_the_window():
    plan = make_plan('s', (straight(Pose2D(), 2.0),), P, SpeedLimits())
    path = sample_plan(plan, SamplingParams(spacing_m=0.1))
    assert path.nearest(Pose2D(1.0, 0.05, 0.0)) == 10
    assert path.nearest(Pose2D(0.2, 0.0, 0.0), start=10) == 10      # never backwards
    assert path.nearest(Pose2D(1.9, 0.0, 0.0), start=0, window_m=0.5) == 5
