"""Motion primitives of a walking plan and their durations at the walk's speed limits.

Kinds (one letter each):

- ``L`` / ``R``: arc walked forwards, turning left (counter-clockwise) / right, radius ``r`` [m],
  heading change ``a`` [rad] (signed, + = left): length ``r |a|``; the body heading is the tangent;
- ``S``: straight line walked forwards, length ``l`` [m];
- ``T``: turn in place by ``a`` [rad] (signed), no translation;
- ``X``: omnidirectional shift (side step / diagonal step) along the straight line from the start
  to the end position while the heading changes linearly by ``a`` [rad].

Durations at the limits ``v_f`` (forward), ``v_b`` (backward), ``v_s`` (side) [m/s] and ``w``
[rad/s]: ``S``: ``l / v_f``; ``L``/``R``: ``r |a| / min(v_f, w r)``; ``T``: ``|a| / w``; ``X`` with
world direction ``phi`` and body heading ``yaw(u)``: the body-frame velocity
``(l/T) (cos(phi - yaw), sin(phi - yaw))`` must stay inside the box limits at every ``u``, so
``T = max(|a| / w, max_u l c+(u)/v_f, l c-(u)/v_b, l |sin(phi - yaw(u))|/v_s)``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nao_walk.description.params import config_defaults
from nao_walk.planning.pose2d import Pose2D, wrap_angle

FORWARD_KINDS = ('L', 'R', 'S')
KINDS = ('L', 'R', 'S', 'T', 'X')
SHIFT_DURATION_SAMPLES = 129


class SegmentError(ValueError):
    """A segment with invalid parameters."""


@dataclass(frozen=True)
@config_defaults('goal', 'limits')
class SpeedLimits:
    """Speeds a plan may use [m/s, rad/s] (at or below the gait's ``max_*`` limits)."""

    forward_mps: float
    backward_mps: float
    side_mps: float
    yaw_rate_radps: float

    def __post_init__(self) -> None:
        for name in ('forward_mps', 'backward_mps', 'side_mps', 'yaw_rate_radps'):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise SegmentError(f'{name} must be finite and > 0, got {v}')


@dataclass(frozen=True)
class Segment:
    kind: str
    start: Pose2D
    end: Pose2D
    length_m: float          # translation along the segment [m] (0 for T)
    angle_rad: float         # signed heading change [rad] (0 for S)
    radius_m: float = 0.0    # arcs only

    @property
    def forward(self) -> bool:
        return self.kind in FORWARD_KINDS

    def pose_at(self, u: float) -> Pose2D:
        """Pose at the fraction ``u`` in [0, 1] of the segment (body heading included)."""
        u = min(max(float(u), 0.0), 1.0)
        s = self.start
        if self.kind == 'S':
            d = u * self.length_m
            return Pose2D(s.x + d * math.cos(s.yaw), s.y + d * math.sin(s.yaw), s.yaw)
        if self.kind in ('L', 'R'):
            return _arc_end(s, self.radius_m, u * self.angle_rad)
        if self.kind == 'T':
            return Pose2D(s.x, s.y, wrap_angle(s.yaw + u * self.angle_rad))
        return Pose2D(s.x + u * (self.end.x - s.x), s.y + u * (self.end.y - s.y),
                      wrap_angle(s.yaw + u * self.angle_rad))

    def duration_s(self, limits: SpeedLimits) -> float:
        """Time to walk the segment at ``limits`` [s] (module docstring)."""
        if self.kind == 'S':
            return self.length_m / limits.forward_mps
        if self.kind in ('L', 'R'):
            v = min(limits.forward_mps, limits.yaw_rate_radps * self.radius_m)
            return self.length_m / v
        if self.kind == 'T':
            return abs(self.angle_rad) / limits.yaw_rate_radps
        t_turn = abs(self.angle_rad) / limits.yaw_rate_radps
        if self.length_m == 0.0:
            return t_turn
        phi = math.atan2(self.end.y - self.start.y, self.end.x - self.start.x)
        yaw = self.start.yaw + np.linspace(0.0, 1.0, SHIFT_DURATION_SAMPLES) * self.angle_rad
        c, sn = np.cos(phi - yaw), np.abs(np.sin(phi - yaw))
        need = self.length_m * np.maximum.reduce([np.maximum(c, 0.0) / limits.forward_mps,
                                                  np.maximum(-c, 0.0) / limits.backward_mps,
                                                  sn / limits.side_mps])
        return max(t_turn, float(need.max()))


def _arc_end(start: Pose2D, radius_m: float, angle_rad: float) -> Pose2D:
    """End of an arc of signed heading change ``angle_rad``: centre
    ``c = p + sigma r (-sin yaw, cos yaw)``, end ``c - sigma r (-sin yaw', cos yaw')``."""
    sigma = 1.0 if angle_rad >= 0 else -1.0
    cx = start.x - sigma * radius_m * math.sin(start.yaw)
    cy = start.y + sigma * radius_m * math.cos(start.yaw)
    yaw = start.yaw + angle_rad
    return Pose2D(cx + sigma * radius_m * math.sin(yaw), cy - sigma * radius_m * math.cos(yaw),
                  wrap_angle(yaw))


def arc(start: Pose2D, turn: str, radius_m: float, angle_rad: float) -> Segment:
    """Arc ``turn`` in 'L'/'R' of unsigned turning angle ``angle_rad`` >= 0 [rad]."""
    if turn not in ('L', 'R') or not (radius_m > 0 and angle_rad >= 0):
        raise SegmentError(f'bad arc {turn} r={radius_m} a={angle_rad}')
    signed = angle_rad if turn == 'L' else -angle_rad
    return Segment(turn, start, _arc_end(start, radius_m, signed), radius_m * angle_rad, signed,
                   radius_m)


def straight(start: Pose2D, length_m: float) -> Segment:
    if not length_m >= 0:
        raise SegmentError(f'bad straight length {length_m}')
    end = Pose2D(start.x + length_m * math.cos(start.yaw),
                 start.y + length_m * math.sin(start.yaw), start.yaw)
    return Segment('S', start, end, length_m, 0.0)


def turn_in_place(start: Pose2D, angle_rad: float) -> Segment:
    return Segment('T', start, Pose2D(start.x, start.y, wrap_angle(start.yaw + angle_rad)), 0.0,
                   angle_rad)


def shift(start: Pose2D, goal: Pose2D) -> Segment:
    """Straight omnidirectional shift to ``goal`` turning by the shortest angle on the way."""
    delta = wrap_angle(goal.yaw - start.yaw)
    return Segment('X', start, Pose2D(goal.x, goal.y, wrap_angle(start.yaw + delta)),
                   start.distance(goal), delta)
