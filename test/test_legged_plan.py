"""Plan choice by time in nao_walk.planning.legged_plan (Dubins vs turn in place vs shift)."""
import math

import pytest

from nao_walk.planning.legged_plan import (PlannerParams, best_plan, candidate_plans,
                                           plan_duration_s)
from nao_walk.planning.pose2d import Pose2D, wrap_angle
from nao_walk.planning.segments import SegmentError, SpeedLimits

LIM = SpeedLimits(forward_mps=0.15, backward_mps=0.04, side_mps=0.06, yaw_rate_radps=0.4)
P = PlannerParams(turning_radius_m=0.4, switch_s=0.5, use_dubins=True, use_turn_in_place=True,
                  use_shift=True)


def test_far_goal_with_heading_change_is_a_dubins_path():
    # 1.5 m ahead, 0.5 m left, +90 deg: LSL walked forwards beats turning on the spot
    plan = best_plan(Pose2D(), Pose2D(1.5, 0.5, math.pi / 2), P, LIM)
    assert plan.name == 'dubins-LSL'
    tst = next(p for p in candidate_plans(Pose2D(), Pose2D(1.5, 0.5, math.pi / 2), P, LIM)
               if p.name == 'turn-straight-turn')
    assert plan.duration_s < tst.duration_s


def test_short_sideways_goal_is_a_side_step():
    # 0.3 m to the left, same heading: 5 s of side steps; turn-straight-turn needs
    # 2 x 90 deg at 0.4 rad/s + 2 s + 2 switches = 9.85 s
    goal = Pose2D(0.0, 0.3, 0.0)
    plan = best_plan(Pose2D(), goal, P, LIM)
    assert plan.name == 'shift' and plan.duration_s == pytest.approx(5.0)
    tst = next(p for p in candidate_plans(Pose2D(), goal, P, LIM) if p.name == 'turn-straight-turn')
    assert tst.duration_s == pytest.approx(math.pi / 0.4 + 0.3 / 0.15 + 1.0)


def test_turn_on_the_spot_wins_for_a_reversal():
    # 1 m ahead, arriving reversed: a Dubins path needs a loop; walking there and turning takes
    # 1/0.15 + pi/0.4 + one switch
    plan = best_plan(Pose2D(), Pose2D(1.0, 0.0, math.pi), P, LIM)
    assert plan.word == 'ST'
    assert plan.duration_s == pytest.approx(1.0 / 0.15 + math.pi / 0.4 + 0.5)
    assert best_plan(Pose2D(), Pose2D(0.0, 0.0, 2.0), P, LIM).word in ('T', 'X')


def test_goal_straight_ahead_is_walked_straight():
    plan = best_plan(Pose2D(), Pose2D(2.0, 0.0, 0.0), P, LIM)
    assert plan.word == 'S' and plan.duration_s == pytest.approx(2.0 / 0.15)


def test_every_candidate_ends_at_the_goal_and_best_is_fastest():
    start, goal = Pose2D(0.3, -0.2, 0.4), Pose2D(-1.2, 0.9, -2.5)
    plans = candidate_plans(start, goal, P, LIM)
    assert {'shift', 'turn-straight-turn'} <= {p.name for p in plans}
    for p in plans:
        assert p.end.distance(goal) < 1e-9 and abs(wrap_angle(p.end.yaw - goal.yaw)) < 1e-9
        assert p.duration_s == pytest.approx(plan_duration_s(p.segments, P, LIM))
    assert best_plan(start, goal, P, LIM).duration_s == min(p.duration_s for p in plans)


def test_families_can_be_disabled():
    only_dubins = PlannerParams(use_turn_in_place=False, use_shift=False)
    assert best_plan(Pose2D(), Pose2D(0.0, 0.3, 0.0), only_dubins, LIM).name.startswith('dubins-')
    with pytest.raises(SegmentError):
        PlannerParams(use_dubins=False, use_turn_in_place=False, use_shift=False)
    with pytest.raises(SegmentError):
        candidate_plans(Pose2D(), Pose2D(float('inf'), 0, 0), P, LIM)
