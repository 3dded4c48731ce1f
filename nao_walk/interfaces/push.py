"""The push request on ``/sim/push`` (geometry_msgs/WrenchStamped): one definition of its format.

``header.frame_id`` = ``<body>[@<duration_s>][@<axes>]``:

- ``body``: the MuJoCo/URDF body whose CoM is pushed (empty = the bridge's default, base_link);
- ``duration_s`` [s] > 0: how long the wrench acts; without it, until a zero wrench arrives;
- ``axes``: ``world`` (default) -- force/torque in world axes; ``heading`` -- in the robot's
  heading frame (world z, x along the torso's yaw at the moment the push starts), so a
  scheduled "push from the left" stays from the left whatever the robot's heading then is.

``header.stamp``: when the push starts (sim time). A stamp in the future is held by the bridge
and applied at the first cycle whose time reaches it; zero or a past stamp acts at once.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

AXES = ('world', 'heading')


class PushFormatError(ValueError):
    """A frame_id that does not follow ``body[@duration_s][@axes]``."""


@dataclass(frozen=True)
class PushFrame:
    """The parts of a push's frame_id."""

    body: str                   # '' = the receiver's default body
    duration_s: float | None    # None = until cleared
    axes: str = 'world'         # 'world' | 'heading'

    def frame_id(self) -> str:
        """The frame_id text (inverse of :func:`parse_push_frame`)."""
        parts = [self.body]
        if self.duration_s is not None:
            parts.append(repr(float(self.duration_s)))
        if self.axes != 'world':
            parts.append(self.axes)
        return '@'.join(parts)


def parse_push_frame(frame_id: str) -> PushFrame:
    """Split a frame_id; :class:`PushFormatError` names the bad part."""
    body, *rest = frame_id.strip().split('@')
    if len(rest) > 2:
        raise PushFormatError(f'push frame_id {frame_id!r}: at most body@duration_s@axes')
    duration, axes = None, 'world'
    for part in rest:
        part = part.strip()
        if part in AXES:
            axes = part
            continue
        try:
            duration = float(part)
        except ValueError:
            raise PushFormatError(f'push frame_id {frame_id!r}: {part!r} is neither a duration '
                                  f'[s] nor one of {AXES}') from None
        if not math.isfinite(duration) or duration <= 0:
            raise PushFormatError(f'push duration must be > 0 s, got {part!r}')
    return PushFrame(body.strip(), duration, axes)


def heading_to_world(vector: tuple[float, float, float], yaw_rad: float
                     ) -> tuple[float, float, float]:
    """A heading-frame vector in world axes: rotation by ``yaw_rad`` [rad] about z."""
    x, y, z = vector
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    return (c * x - s * y, s * x + c * y, z)
