"""Plans for a legged robot: Dubins paths against turn-in-place and side-step plans, by time.

A car must drive a Dubins path; a walking robot can also turn on the spot and step sideways.
Candidates from ``start`` to ``goal`` (all poses in one frame):

- ``dubins-<WORD>``: each of the six Dubins words that exists for ``turning_radius_m``, walked
  forwards (body heading = path tangent);
- ``turn-straight-turn``: turn in place towards the goal, walk straight, turn in place to the
  final heading (just a turn when the goal is within ``1e-9`` m);
- ``shift``: one omnidirectional step sequence along the straight line, turning on the way
  (:mod:`nao_walk.planning.segments`, kind ``X``).

Rule (the plan with the least time wins): each segment's duration at the walk's speed limits
(:meth:`Segment.duration_s`) plus ``switch_s`` for every change between segments (the ramps of
the gait's ``accel_*`` limits: a stop and a restart cost about ``v / a`` each)::

    T(plan) = sum_i duration_i + switch_s * (number of segments - 1)

Segments shorter than 1e-9 m and 1e-9 rad are dropped first. Ties go to the earlier candidate in
the order turn-straight-turn, Dubins (shortest first), shift (a goal straight ahead is walked as
a plain straight line, not as a shift). Consequences: short goals and large
heading changes give ``shift`` or ``turn-straight-turn`` (sideways and on the spot the robot does
not need the turning circles), far goals give a Dubins path (walking forwards is fastest).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from nao_walk.description.params import config_defaults
from nao_walk.planning.dubins import WORDS, all_dubins
from nao_walk.planning.pose2d import Pose2D, wrap_angle
from nao_walk.planning.segments import (Segment, SegmentError, SpeedLimits, shift, straight,
                                        turn_in_place)

TRIVIAL_M = 1e-9
TRIVIAL_RAD = 1e-9


@dataclass(frozen=True)
@config_defaults('goal', 'planner')
class PlannerParams:
    turning_radius_m: float
    switch_s: float
    use_dubins: bool
    use_turn_in_place: bool
    use_shift: bool

    def __post_init__(self) -> None:
        if not (math.isfinite(self.turning_radius_m) and self.turning_radius_m > 0):
            raise SegmentError(f'turning_radius_m must be finite and > 0, got '
                               f'{self.turning_radius_m}')
        if not (math.isfinite(self.switch_s) and self.switch_s >= 0):
            raise SegmentError(f'switch_s must be finite and >= 0, got {self.switch_s}')
        if not (self.use_dubins or self.use_turn_in_place or self.use_shift):
            raise SegmentError('at least one plan family must be enabled')


@dataclass(frozen=True)
class Plan:
    name: str
    segments: tuple[Segment, ...]
    duration_s: float

    @property
    def start(self) -> Pose2D:
        return self.segments[0].start

    @property
    def end(self) -> Pose2D:
        return self.segments[-1].end

    @property
    def length_m(self) -> float:
        return sum(s.length_m for s in self.segments)

    @property
    def word(self) -> str:
        """Segment kinds in order, e.g. 'LSR' or 'TST'."""
        return ''.join(s.kind for s in self.segments)


def _nontrivial(segments: tuple[Segment, ...]) -> tuple[Segment, ...]:
    kept = tuple(s for s in segments
                 if s.length_m > TRIVIAL_M or abs(s.angle_rad) > TRIVIAL_RAD)
    return kept if kept else segments[:1]


def plan_duration_s(segments: tuple[Segment, ...], params: PlannerParams,
                    limits: SpeedLimits) -> float:
    """``T(plan)`` of the module docstring [s]."""
    return (sum(s.duration_s(limits) for s in segments)
            + params.switch_s * (len(segments) - 1))


def make_plan(name: str, segments: tuple[Segment, ...], params: PlannerParams,
              limits: SpeedLimits) -> Plan:
    kept = _nontrivial(segments)
    return Plan(name, kept, plan_duration_s(kept, params, limits))


def turn_straight_turn(start: Pose2D, goal: Pose2D) -> tuple[Segment, ...]:
    d = start.distance(goal)
    if d <= TRIVIAL_M:
        return (turn_in_place(start, wrap_angle(goal.yaw - start.yaw)),)
    bearing = math.atan2(goal.y - start.y, goal.x - start.x)
    first = turn_in_place(start, wrap_angle(bearing - start.yaw))
    middle = straight(first.end, d)
    last = turn_in_place(middle.end, wrap_angle(goal.yaw - bearing))
    return first, middle, last


def candidate_plans(start: Pose2D, goal: Pose2D, params: PlannerParams,
                    limits: SpeedLimits) -> list[Plan]:
    """Every enabled candidate in tie-break order (module docstring)."""
    if not (start.is_finite() and goal.is_finite()):
        raise SegmentError(f'non-finite pose: start {start}, goal {goal}')
    out: list[Plan] = []
    if params.use_turn_in_place:
        out.append(make_plan('turn-straight-turn', turn_straight_turn(start, goal), params,
                             limits))
    if params.use_dubins:
        paths = sorted(all_dubins(start, goal, params.turning_radius_m).values(),
                       key=lambda p: (p.length_m, WORDS.index(p.word)))
        out += [make_plan(f'dubins-{p.word}', p.segments, params, limits) for p in paths]
    if params.use_shift:
        out.append(make_plan('shift', (shift(start, goal),), params, limits))
    return out


def best_plan(start: Pose2D, goal: Pose2D, params: PlannerParams | None = None,
              limits: SpeedLimits | None = None) -> Plan:
    """The candidate with the least ``T(plan)`` (first one on ties); defaults: config/goal.yaml."""
    plans = candidate_plans(start, goal, params if params is not None else PlannerParams(),
                            limits if limits is not None else SpeedLimits())
    best = plans[0]
    for p in plans[1:]:
        if p.duration_s < best.duration_s - 1e-9:
            best = p
    return best
