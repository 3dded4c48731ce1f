"""Dubins paths of nao_walk.planning.dubins: the thesis example, hand cases and properties."""
import math
import random

import numpy as np
import pytest

from nao_walk.planning.dubins import WORDS, all_dubins, dubins_path, shortest_dubins
from nao_walk.planning.pose2d import Pose2D, wrap_angle
from nao_walk.planning.segments import SegmentError

R = 0.4


def _random_pairs(n, seed=5):
    rng = random.Random(seed)
    for _ in range(n):
        yield (Pose2D(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-4, 4)),
               Pose2D(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-4, 4)))


def test_thesis_example_goal_ahead_left_45_deg_clockwise_is_lsr():
    # Fig. 7.2: goal ahead and to the left, arriving turned 45 deg clockwise: LSR is shortest
    goal = Pose2D(1.5, 1.0, -math.pi / 4)
    best = shortest_dubins(Pose2D(), goal, R)
    assert best.word == 'LSR'
    paths = all_dubins(Pose2D(), goal, R)
    assert set(paths) >= set(('RSL', 'RSR', 'LSR', 'LSL'))
    assert all(p.length_m > best.length_m for w, p in paths.items() if w != 'LSR')


def test_straight_ahead_is_a_pure_straight():
    p = shortest_dubins(Pose2D(), Pose2D(2.0, 0.0, 0.0), R)
    assert p.length_m == pytest.approx(2.0)
    assert [s.length_m for s in p.segments] == pytest.approx([0.0, 2.0, 0.0], abs=1e-12)


def test_hand_derived_lsl():
    # r = 0.5, goal (1, 1) heading +90 deg: left circles centred at (0, 0.5) and (0.5, 1.0),
    # so S is their centre line: length sqrt(0.5), heading 45 deg; both arcs turn 45 deg
    r = 0.5
    p = dubins_path(Pose2D(), Pose2D(1.0, 1.0, math.pi / 2), r, 'LSL')
    assert p.segments[1].length_m == pytest.approx(math.sqrt(0.5))
    assert p.segments[0].angle_rad == pytest.approx(math.pi / 4)
    assert p.segments[2].angle_rad == pytest.approx(math.pi / 4)
    assert p.segments[1].start.yaw == pytest.approx(math.pi / 4)
    assert p.length_m == pytest.approx(math.sqrt(0.5) + r * math.pi / 2)


def test_hand_derived_lsr_and_ccc_existence():
    # LSR needs the centres 2r apart; RLR/LRL need them at most 4r apart
    assert dubins_path(Pose2D(), Pose2D(0.0, 0.2, 0.0), R, 'LSR') is None
    assert dubins_path(Pose2D(), Pose2D(5.0, 0.0, 0.0), R, 'RLR') is None
    # a U-turn to the left ending 2r to the left is one half circle of radius r
    u = dubins_path(Pose2D(), Pose2D(0.0, 2 * R, math.pi), R, 'LSL')
    assert u.length_m == pytest.approx(math.pi * R)


@pytest.mark.parametrize('start,goal', list(_random_pairs(150)))
def test_endpoints_tangents_and_lengths(start, goal):
    for word, path in all_dubins(start, goal, R).items():
        e = path.end
        assert abs(e.x - goal.x) < 1e-9 and abs(e.y - goal.y) < 1e-9
        assert abs(wrap_angle(e.yaw - goal.yaw)) < 1e-9
        a, b, c = path.segments
        for s1, s2 in ((a, b), (b, c)):   # position and tangent continuous at the joints
            assert abs(s1.end.x - s2.start.x) < 1e-9 and abs(s1.end.y - s2.start.y) < 1e-9
            assert abs(wrap_angle(s1.end.yaw - s2.start.yaw)) < 1e-9
        assert path.length_m == pytest.approx(sum(s.length_m for s in path.segments), abs=1e-12)
        assert ''.join(s.kind for s in path.segments) == word
        for s in path.segments:   # arc length = r |angle|, angles in [0, 2 pi)
            if s.kind in 'LR':
                assert s.length_m == pytest.approx(R * abs(s.angle_rad), abs=1e-12)
                assert 0.0 <= abs(s.angle_rad) < 2 * math.pi


def test_sampled_tangent_equals_direction_of_motion():
    path = shortest_dubins(Pose2D(), Pose2D(1.5, 1.0, -math.pi / 4), R)
    pts = [seg.pose_at(u) for seg in path.segments for u in np.linspace(0, 1, 200)]
    for p, q in zip(pts, pts[1:]):
        step = math.hypot(q.x - p.x, q.y - p.y)
        if step > 1e-6:
            assert abs(wrap_angle(math.atan2(q.y - p.y, q.x - p.x) - p.yaw)) < step / R + 1e-6


def test_every_word_is_the_shortest_for_some_goal():
    winners = {}
    for start, goal in _random_pairs(3000, seed=1):
        winners.setdefault(shortest_dubins(start, goal, R).word, goal)
    assert set(winners) == set(WORDS)


def test_shortest_is_never_longer_than_any_word():
    for start, goal in _random_pairs(300, seed=9):
        best = shortest_dubins(start, goal, R)
        assert all(best.length_m <= p.length_m + 1e-12 for p in all_dubins(start, goal, R).values())


def test_bad_input():
    with pytest.raises(SegmentError):
        dubins_path(Pose2D(), Pose2D(1, 0, 0), R, 'SSS')
    with pytest.raises(SegmentError):
        dubins_path(Pose2D(), Pose2D(1, 0, 0), float('nan'), 'LSL')
