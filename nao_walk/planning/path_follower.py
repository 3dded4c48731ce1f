"""Closed-loop following of a sampled plan on odometry: pure pursuit, heading control near the
goal, slow-down before it, arrival tolerances.

Per call with the robot pose ``p = (x, y, yaw)`` (odometry) at time ``t`` [s]:

1. Progress: the nearest sample ``i`` (pose-space distance, :mod:`.sampled_path`) at or after the
   previous one, within ``2 L + 0.3`` m of progress, so a path crossing itself is not short-cut.
2. Speed cap from the remaining travel ``r = max(travel_end - travel_i, |goal - p|)`` [m]:
   ``v = max(v_min, min(v_f, sqrt(2 a_dec max(r - tol_p, 0))))`` [m/s].
3. Command by the kind of segment ``i`` belongs to (the last sample of a segment counts for the
   next one, so a finished turn hands over to the straight line), with the look-ahead sample
   ``j`` at progress ``progress_i + L`` given in the body frame as ``(bx, by, byaw)``:

   - forward (L, R, S; pure pursuit): ``alpha = atan2(by, bx)``, ``vx = v max(cos alpha, 0)``,
     ``wz = 2 max(vx, v_turn) sin(alpha) / sqrt(bx^2 + by^2)`` (curvature of the circle through
     the robot and the look-ahead point, tangent to the heading), ``vy = 0``;
   - turn in place (T): ``wz = k_yaw wrap(yaw_end - yaw)``, position held with
     ``(vx, vy) = k_pos (body-frame error to the segment's position)``;
   - shift (X): ``(vx, vy)`` of magnitude ``v`` towards ``(bx, by)``,
     ``wz = k_yaw byaw``.

   Near the goal (``|goal - p| < final_approach_m`` and ``i`` in the last segment, or ``i``
   the last sample) the heading control takes over: ``(vx, vy) = k_pos (goal in the body
   frame)`` capped by ``v``, ``wz = k_yaw wrap(yaw_goal - yaw)``.
4. ``(vx, vy)`` are scaled together into the box ``[-v_b, v_f] x [-v_s, v_s]`` (the direction is
   kept), ``wz`` is clipped to ``[-w, w]``.
5. Arrived (then zero commands) when ``|goal - p| <= tol_p`` and ``|wrap(yaw_goal - yaw)| <=
   tol_yaw``; aborted when ``t - t_start`` exceeds ``timeout_factor T(plan) + timeout_margin_s``.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from nao_walk.description.params import config_defaults
from nao_walk.planning.pose2d import Pose2D, wrap_angle
from nao_walk.planning.sampled_path import SampledPath
from nao_walk.planning.segments import SegmentError, SpeedLimits


class FollowState(enum.Enum):
    IDLE = 'idle'
    WALKING = 'walking'
    ARRIVED = 'arrived'
    ABORTED = 'aborted'


@dataclass(frozen=True)
@config_defaults('goal', 'follower')
class FollowerParams:
    lookahead_m: float
    final_approach_m: float
    position_tolerance_m: float
    yaw_tolerance_rad: float
    position_gain_per_s: float
    yaw_gain_per_s: float
    decel_mps2: float
    min_speed_mps: float
    turn_speed_mps: float
    timeout_factor: float
    timeout_margin_s: float

    def __post_init__(self) -> None:
        for name in ('lookahead_m', 'final_approach_m', 'position_tolerance_m',
                     'yaw_tolerance_rad', 'position_gain_per_s', 'yaw_gain_per_s', 'decel_mps2',
                     'turn_speed_mps', 'timeout_factor'):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise SegmentError(f'{name} must be finite and > 0, got {v}')
        for name in ('min_speed_mps', 'timeout_margin_s'):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise SegmentError(f'{name} must be finite and >= 0, got {v}')


@dataclass(frozen=True)
class FollowCommand:
    vx_mps: float
    vy_mps: float
    wz_radps: float
    state: FollowState
    distance_m: float        # |goal - p| [m]
    yaw_error_rad: float     # wrap(yaw_goal - yaw) [rad]
    index: int               # progress sample
    mode: str                # forward | turn | shift | approach | stop

    @property
    def twist(self) -> tuple[float, float, float]:
        return self.vx_mps, self.vy_mps, self.wz_radps


def box_scale(vx: float, vy: float, limits: SpeedLimits) -> tuple[float, float]:
    """``(vx, vy)`` scaled by one factor into the box limits (direction kept)."""
    k = 1.0
    if vx > limits.forward_mps:
        k = min(k, limits.forward_mps / vx)
    if vx < -limits.backward_mps:
        k = min(k, limits.backward_mps / -vx)
    if abs(vy) > limits.side_mps:
        k = min(k, limits.side_mps / abs(vy))
    return vx * k, vy * k


def _clip(v: float, limit: float) -> float:
    return min(max(v, -limit), limit)


class PathFollower:
    """Follows one :class:`SampledPath` (module docstring); ``update`` once per odometry pose."""

    def __init__(self, path: SampledPath, t_start_s: float, params: FollowerParams | None = None,
                 limits: SpeedLimits | None = None) -> None:
        self.path = path
        self.params = params if params is not None else FollowerParams()
        self.limits = limits if limits is not None else SpeedLimits()
        params = self.params
        self.t_start_s = t_start_s
        self.index = 0
        self.state = FollowState.WALKING
        self.timeout_s = params.timeout_factor * path.plan.duration_s + params.timeout_margin_s
        self.reason = ''

    def abort(self, reason: str) -> None:
        if self.state == FollowState.WALKING:
            self.state = FollowState.ABORTED
            self.reason = reason

    def update(self, pose: Pose2D, t_s: float) -> FollowCommand:
        p, path, lim = self.params, self.path, self.limits
        goal = path.goal
        dist = pose.distance(goal)
        yaw_err = wrap_angle(goal.yaw - pose.yaw)
        if self.state == FollowState.WALKING:
            if dist <= p.position_tolerance_m and abs(yaw_err) <= p.yaw_tolerance_rad:
                self.state = FollowState.ARRIVED
                self.reason = f'arrived: {dist:.3f} m, {yaw_err:+.3f} rad from the goal (odometry)'
            elif t_s - self.t_start_s > self.timeout_s:
                self.abort(f'timeout after {t_s - self.t_start_s:.1f} s '
                           f'(limit {self.timeout_s:.1f} s)')
        if self.state != FollowState.WALKING:
            return FollowCommand(0.0, 0.0, 0.0, self.state, dist, yaw_err, self.index, 'stop')
        window = 2.0 * p.lookahead_m + 0.3
        self.index = path.nearest(pose, self.index, window)
        i = self.index
        remaining = max(float(path.travel_m[-1] - path.travel_m[i]), dist)
        v = max(p.min_speed_mps, min(lim.forward_mps, math.sqrt(
            2.0 * p.decel_mps2 * max(remaining - p.position_tolerance_m, 0.0))))
        last_segment = int(path.segment[i]) == len(path.plan.segments) - 1
        if (dist < p.final_approach_m and last_segment) or i == len(path) - 1:
            b = pose.relative(goal)
            vx, vy = p.position_gain_per_s * b.x, p.position_gain_per_s * b.y
            speed = math.hypot(vx, vy)
            if speed > v:
                vx, vy = vx * v / speed, vy * v / speed
            wz, mode = p.yaw_gain_per_s * yaw_err, 'approach'
        else:
            seg = path.segment_of(min(i + 1, len(path) - 1))   # a joint sample starts the next
            j = path.index_at_progress(float(path.progress_m[i]) + p.lookahead_m)
            b = pose.relative(path.pose(j))
            if seg.forward:
                alpha = math.atan2(b.y, b.x)
                vx, vy = v * max(math.cos(alpha), 0.0), 0.0
                reach = max(math.hypot(b.x, b.y), 1e-6)
                wz, mode = 2.0 * max(vx, p.turn_speed_mps) * math.sin(alpha) / reach, 'forward'
            elif seg.kind == 'T':
                hold = pose.relative(seg.end)
                vx, vy = p.position_gain_per_s * hold.x, p.position_gain_per_s * hold.y
                wz, mode = p.yaw_gain_per_s * wrap_angle(seg.end.yaw - pose.yaw), 'turn'
            else:
                reach = math.hypot(b.x, b.y)
                vx, vy = (v * b.x / reach, v * b.y / reach) if reach > 1e-9 else (0.0, 0.0)
                wz, mode = p.yaw_gain_per_s * b.yaw, 'shift'
        vx, vy = box_scale(vx, vy, lim)
        wz = _clip(wz, lim.yaw_rate_radps)
        return FollowCommand(vx, vy, wz, self.state, dist, yaw_err, i, mode)
