"""Dubins paths: shortest forward paths of bounded curvature between two planar poses.

A path is three segments with one turning radius ``r`` [m] (thesis 7.6, Fig. 7.1/7.2): circle–
straight–circle (CSC: ``RSL``, ``RSR``, ``LSR``, ``LSL``; the thesis' WalkingEngine used these)
or circle–circle–circle (CCC: ``RLR``, ``LRL``). ``L`` turns counter-clockwise, ``R`` clockwise.

Construction (turn sign ``sigma`` = +1 for L, -1 for R; left normal ``n(psi) = (-sin psi, cos
psi)``): a circle's centre is ``c = p + sigma r n(yaw)`` for a pose ``p`` on it.

- CSC: with ``v = c2 - c1``, ``D = |v|``, ``phi = atan2(v)``, the straight line of heading ``psi``
  and length ``l`` satisfies ``v = l u(psi) + (sigma2 - sigma1) r n(psi)``: equal turns give
  ``psi = phi``, ``l = D``; ``LSR`` gives ``l = sqrt(D^2 - 4 r^2)``, ``psi = phi + atan2(2r, l)``;
  ``RSL`` the same ``l`` and ``psi = phi - atan2(2r, l)`` (both need ``D >= 2r``).
- CCC: the middle circle touches both end circles: ``|c2 - c1| = |c3 - c2| = 2r``, so
  ``c2 = c1 + 2r u(phi +- acos(D / 4r))`` (needs ``D <= 4r``; the shorter of the two is kept).
  Tangent headings at the contact points ``(c1 + c2)/2`` and ``(c2 + c3)/2``:
  ``psi12 = gamma12 + sigma pi/2``, ``psi23 = gamma23 - sigma pi/2`` (``gamma`` = direction of
  the centre line).

Arc angles ``t, p, q`` in [0, 2 pi) follow from the headings; the length is
``r (t + q) + l`` (CSC) or ``r (t + p + q)`` (CCC).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from nao_walk.planning.pose2d import Pose2D, mod_two_pi
from nao_walk.planning.segments import Segment, SegmentError, arc, straight

CSC_WORDS = ('RSL', 'RSR', 'LSR', 'LSL')
CCC_WORDS = ('RLR', 'LRL')
WORDS = CSC_WORDS + CCC_WORDS
SIGN = {'L': 1.0, 'R': -1.0}


@dataclass(frozen=True)
class DubinsPath:
    word: str
    radius_m: float
    segments: tuple[Segment, Segment, Segment]

    @property
    def length_m(self) -> float:
        return sum(s.length_m for s in self.segments)

    @property
    def start(self) -> Pose2D:
        return self.segments[0].start

    @property
    def end(self) -> Pose2D:
        return self.segments[-1].end


def _centre(p: Pose2D, turn: str, r: float) -> tuple[float, float]:
    s = SIGN[turn]
    return p.x - s * r * math.sin(p.yaw), p.y + s * r * math.cos(p.yaw)


def _arc_angle(turn: str, yaw_from: float, yaw_to: float) -> float:
    return mod_two_pi(SIGN[turn] * (yaw_to - yaw_from))


def _csc(start: Pose2D, goal: Pose2D, r: float, word: str) -> DubinsPath | None:
    a, b = word[0], word[2]
    c1, c2 = _centre(start, a, r), _centre(goal, b, r)
    vx, vy = c2[0] - c1[0], c2[1] - c1[1]
    d = math.hypot(vx, vy)
    phi = math.atan2(vy, vx) if d > 0 else start.yaw
    if a == b:
        length, psi = d, phi
    else:
        if d < 2.0 * r:
            return None
        length = math.sqrt(max(d * d - 4.0 * r * r, 0.0))
        psi = phi + (1.0 if a == 'L' else -1.0) * math.atan2(2.0 * r, length)
    first = arc(start, a, r, _arc_angle(a, start.yaw, psi))
    middle = straight(first.end, length)
    last = arc(middle.end, b, r, _arc_angle(b, psi, goal.yaw))
    return DubinsPath(word, r, (first, middle, last))


def _ccc(start: Pose2D, goal: Pose2D, r: float, word: str) -> DubinsPath | None:
    a, m = word[0], word[1]
    sigma = SIGN[a]
    c1, c3 = _centre(start, a, r), _centre(goal, a, r)
    vx, vy = c3[0] - c1[0], c3[1] - c1[1]
    d = math.hypot(vx, vy)
    if d > 4.0 * r:
        return None
    phi = math.atan2(vy, vx) if d > 0 else start.yaw
    best: DubinsPath | None = None
    for side in (1.0, -1.0):
        g = phi + side * math.acos(min(d / (4.0 * r), 1.0))
        c2 = (c1[0] + 2.0 * r * math.cos(g), c1[1] + 2.0 * r * math.sin(g))
        psi12 = g + sigma * math.pi / 2.0
        psi23 = math.atan2(c3[1] - c2[1], c3[0] - c2[0]) - sigma * math.pi / 2.0
        first = arc(start, a, r, _arc_angle(a, start.yaw, psi12))
        middle = arc(first.end, m, r, _arc_angle(m, psi12, psi23))
        last = arc(middle.end, a, r, _arc_angle(a, psi23, goal.yaw))
        path = DubinsPath(word, r, (first, middle, last))
        if best is None or path.length_m < best.length_m:
            best = path
    return best


def dubins_path(start: Pose2D, goal: Pose2D, radius_m: float, word: str) -> DubinsPath | None:
    """The path of one ``word`` from ``start`` to ``goal``, or None when it does not exist."""
    if word not in WORDS:
        raise SegmentError(f'unknown Dubins word {word!r} (one of {", ".join(WORDS)})')
    if not (math.isfinite(radius_m) and radius_m > 0):
        raise SegmentError(f'turning radius must be finite and > 0, got {radius_m}')
    return _csc(start, goal, radius_m, word) if word[1] == 'S' else _ccc(start, goal, radius_m, word)


def all_dubins(start: Pose2D, goal: Pose2D, radius_m: float) -> dict[str, DubinsPath]:
    """Every existing word's path, by word."""
    out = {}
    for word in WORDS:
        path = dubins_path(start, goal, radius_m, word)
        if path is not None:
            out[word] = path
    return out


def shortest_dubins(start: Pose2D, goal: Pose2D, radius_m: float,
                    words: tuple[str, ...] = WORDS) -> DubinsPath:
    """The shortest path among ``words`` (CSC always exists, so with the default there is one)."""
    paths = [p for p in (dubins_path(start, goal, radius_m, w) for w in words) if p is not None]
    if not paths:
        raise SegmentError(f'no Dubins path among {words}')
    return min(paths, key=lambda p: p.length_m)
