"""Planar poses ``(x, y, yaw)`` [m, m, rad]: yaw counter-clockwise from the x axis (REP-103).

Frame composition: a pose ``b`` given in the frame of pose ``a`` has, in the parent frame::

    x = a.x + cos(a.yaw) b.x - sin(a.yaw) b.y,  y = a.y + sin(a.yaw) b.x + cos(a.yaw) b.y,
    yaw = a.yaw + b.yaw
"""
from __future__ import annotations

import math
from dataclasses import dataclass


def wrap_angle(angle_rad: float) -> float:
    """``angle_rad`` mapped to [-pi, pi) [rad]."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


def mod_two_pi(angle_rad: float) -> float:
    """``angle_rad`` mapped to [0, 2 pi) [rad]; values within 1e-12 of 2 pi become 0."""
    a = angle_rad % (2.0 * math.pi)
    return 0.0 if 2.0 * math.pi - a < 1e-12 else a


@dataclass(frozen=True)
class Pose2D:
    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0

    def is_finite(self) -> bool:
        return all(math.isfinite(v) for v in (self.x, self.y, self.yaw))

    def compose(self, other: 'Pose2D') -> 'Pose2D':
        """``other`` (given in this pose's frame) in the parent frame."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Pose2D(self.x + c * other.x - s * other.y, self.y + s * other.x + c * other.y,
                      wrap_angle(self.yaw + other.yaw))

    def relative(self, other: 'Pose2D') -> 'Pose2D':
        """``other`` (given in the parent frame) in this pose's frame."""
        dx, dy = other.x - self.x, other.y - self.y
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Pose2D(c * dx + s * dy, -s * dx + c * dy, wrap_angle(other.yaw - self.yaw))

    def distance(self, other: 'Pose2D') -> float:
        """Euclidean distance of the positions [m]."""
        return math.hypot(other.x - self.x, other.y - self.y)

