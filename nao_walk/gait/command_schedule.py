"""Gait requests scheduled at sim-time stamps (``cmd_vel_stamped``, geometry_msgs/TwistStamped).

A request carries the cycle at which it acts: the walking engine applies every request whose
stamp the sensor cycle it is answering has reached, before computing that cycle. Requests sent
ahead of time therefore act at the same cycle in every run, however late the messages arrive
under load (as long as they arrive before their stamp). A stamp of 0 or in the past acts at
the next cycle.

Kinds (``header.frame_id`` of the message): ``''`` / ``'velocity'`` -- a velocity command like
``/cmd_vel`` (linear.x, linear.y [m/s], angular.z [rad/s]); ``'start'`` -- walk (in place while
the velocity is zero); ``'stop'`` -- zero velocity, stop and stand.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

KINDS = ('velocity', 'start', 'stop')
MAX_PENDING = 10_000          # requests held at once; more are refused


class CommandScheduleError(ValueError):
    """A request that cannot be scheduled (unknown kind, non-finite value, queue full)."""


@dataclass(frozen=True)
class GaitRequest:
    """One scheduled request: act at ``stamp_ns`` [ns of sim time]."""

    stamp_ns: int
    kind: str
    vx_mps: float = 0.0
    vy_mps: float = 0.0
    wz_radps: float = 0.0


def request_kind(frame_id: str) -> str:
    """The request kind of a frame_id ('' means velocity); CommandScheduleError if unknown."""
    kind = frame_id.strip() or 'velocity'
    if kind not in KINDS:
        raise CommandScheduleError(f'unknown request {frame_id!r} (frame_id one of '
                                   f"'', {', '.join(KINDS)})")
    return kind


class CommandSchedule:
    """Requests ordered by stamp; equal stamps keep their arrival order."""

    def __init__(self) -> None:
        self._pending: list[tuple[int, int, GaitRequest]] = []
        self._seq = 0

    def __len__(self) -> int:
        return len(self._pending)

    def add(self, request: GaitRequest) -> None:
        """Hold ``request`` until its cycle."""
        if request.kind not in KINDS:
            raise CommandScheduleError(f'unknown request kind {request.kind!r}')
        if not all(math.isfinite(v) for v in (request.vx_mps, request.vy_mps, request.wz_radps)):
            raise CommandScheduleError('non-finite velocity in a scheduled request')
        if len(self._pending) >= MAX_PENDING:
            raise CommandScheduleError(f'{MAX_PENDING} requests already scheduled')
        self._seq += 1
        bisect.insort(self._pending, (request.stamp_ns, self._seq, request))

    def due(self, cycle_ns: int) -> list[GaitRequest]:
        """Remove and return the requests with ``stamp_ns <= cycle_ns``, oldest first."""
        n = bisect.bisect_right(self._pending, (cycle_ns, math.inf))
        out = [entry[2] for entry in self._pending[:n]]
        del self._pending[:n]
        return out

    def clear(self) -> None:
        self._pending.clear()
