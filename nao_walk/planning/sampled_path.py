"""A plan as pose samples, with the progress look-ups a path follower needs.

Each segment is cut into ``n = max(1, ceil(l / ds), ceil(|a| / da))`` equal parts (``l``
translation [m], ``a`` heading change [rad]); samples hold ``x, y, yaw`` (body heading: the
tangent on forward segments), the segment index, and two running sums from the start:
``travel_m`` (translation) and ``progress_m``, the pose-space arclength with heading weight
``rho`` [m/rad]: ``d progress = sqrt(dx^2 + dy^2 + (rho d yaw)^2)``, so turning on the spot
also makes progress. The same weighted distance picks the nearest sample.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nao_walk.description.params import config_defaults
from nao_walk.planning.legged_plan import Plan
from nao_walk.planning.pose2d import Pose2D, wrap_angle
from nao_walk.planning.segments import Segment

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SampledPath:
    plan: Plan
    x: Array
    y: Array
    yaw: Array
    segment: NDArray[np.int64]
    travel_m: Array
    progress_m: Array
    heading_weight_m_per_rad: float

    def __len__(self) -> int:
        return len(self.x)

    @property
    def goal(self) -> Pose2D:
        return self.plan.end

    def pose(self, i: int) -> Pose2D:
        return Pose2D(float(self.x[i]), float(self.y[i]), float(self.yaw[i]))

    def segment_of(self, i: int) -> Segment:
        return self.plan.segments[int(self.segment[i])]

    def weighted_distance(self, pose: Pose2D, lo: int = 0, hi: int | None = None) -> Array:
        """``sqrt(dx^2 + dy^2 + (rho dyaw)^2)`` [m] from ``pose`` to samples ``lo:hi``."""
        sl = slice(lo, hi)
        dyaw = (self.yaw[sl] - pose.yaw + math.pi) % (2 * math.pi) - math.pi
        return np.sqrt((self.x[sl] - pose.x) ** 2 + (self.y[sl] - pose.y) ** 2
                       + (self.heading_weight_m_per_rad * dyaw) ** 2)

    def nearest(self, pose: Pose2D, start: int = 0, window_m: float = math.inf) -> int:
        """Index of the nearest sample at or after ``start`` whose progress is within
        ``window_m`` of sample ``start``'s (progress only moves forwards)."""
        start = min(max(start, 0), len(self) - 1)
        hi = int(np.searchsorted(self.progress_m, self.progress_m[start] + window_m, 'right'))
        hi = max(hi, start + 1)
        return start + int(np.argmin(self.weighted_distance(pose, start, hi)))

    def index_at_progress(self, progress_m: float) -> int:
        """First sample with progress >= ``progress_m`` (the last one beyond the end)."""
        return min(int(np.searchsorted(self.progress_m, progress_m, 'left')), len(self) - 1)


@dataclass(frozen=True)
@config_defaults('goal', 'sampling')
class SamplingParams:
    spacing_m: float
    spacing_rad: float
    heading_weight_m_per_rad: float

    def __post_init__(self) -> None:
        if not (self.spacing_m > 0 and self.spacing_rad > 0 and self.heading_weight_m_per_rad >= 0):
            raise ValueError('sample spacings must be > 0 and the heading weight >= 0')


def sample_plan(plan: Plan, sampling: SamplingParams | None = None) -> SampledPath:
    """Samples of ``plan`` (module docstring); the first is the start, the last the goal."""
    sp = sampling if sampling is not None else SamplingParams()
    spacing_m, spacing_rad = sp.spacing_m, sp.spacing_rad
    heading_weight_m_per_rad = sp.heading_weight_m_per_rad
    poses: list[Pose2D] = [plan.start]
    seg_index = [0]
    for k, seg in enumerate(plan.segments):
        n = max(1, math.ceil(seg.length_m / spacing_m), math.ceil(abs(seg.angle_rad) / spacing_rad))
        for j in range(1, n + 1):
            poses.append(seg.pose_at(j / n))
            seg_index.append(k)
    x = np.array([p.x for p in poses])
    y = np.array([p.y for p in poses])
    yaw = np.array([p.yaw for p in poses])
    step = np.hypot(np.diff(x), np.diff(y))
    dyaw = np.array([wrap_angle(b - a) for a, b in zip(yaw[:-1], yaw[1:])])
    travel = np.concatenate(([0.0], np.cumsum(step)))
    progress = np.concatenate(([0.0], np.cumsum(np.hypot(step, heading_weight_m_per_rad * dyaw))))
    return SampledPath(plan, x, y, yaw, np.array(seg_index, dtype=np.int64), travel, progress,
                       heading_weight_m_per_rad)
