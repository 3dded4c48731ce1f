"""Lockstep ordering: hold a node's input of cycle k until the feedback of cycle k-1 is in.

Two loops in the walking graph feed a node's output back into an earlier node for the next
cycle: /walk/lipm (support side, pendulum origin) into ``state_estimator`` and
/walk/gait_command into ``lipm_model``. Both feedbacks are published long before the next
sensor cycle exists, but a loaded machine may deliver the next cycle's input to the node
first, and the executor would then run the cycle with the feedback of two cycles ago. The
result depended on the load -- not acceptable for a lockstep simulation that must be
repeatable. :class:`CycleGate` releases input ``k`` only once feedback stamped at least with
the previously released input's stamp has arrived.

A feedback source that stops (node killed) must not stall the graph: a newer input releases
the held one, and after ``bypass_after`` such misses in a row the gate passes inputs straight
through until feedback for a released cycle arrives again. Stamps are integer nanoseconds.
"""
from __future__ import annotations

from typing import Generic, TypeVar

T = TypeVar('T')


class CycleGate(Generic[T]):
    """See the module docstring. ``offer``/``feedback`` return the inputs to process now, in
    stamp order."""

    def __init__(self, bypass_after: int = 2) -> None:
        self.bypass_after = bypass_after
        self._last_ns: int | None = None        # stamp of the last released input
        self._prev_ns: int | None = None        # and of the one before it
        self._feedback_ns: int | None = None    # newest feedback stamp
        self._pending: tuple[int, T] | None = None
        self._misses = 0
        self.released_late = 0                  # inputs released without their feedback

    @property
    def bypassing(self) -> bool:
        return self._misses >= self.bypass_after

    @property
    def holding(self) -> bool:
        return self._pending is not None

    def _ready(self) -> bool:
        if self._last_ns is None or self.bypassing:
            return True
        return self._feedback_ns is not None and self._feedback_ns >= self._last_ns

    def _take(self, stamp_ns: int, item: T) -> T:
        self._prev_ns, self._last_ns = self._last_ns, stamp_ns
        return item

    def offer(self, stamp_ns: int, item: T) -> list[T]:
        """Input of the cycle stamped ``stamp_ns``."""
        out: list[T] = []
        if self._pending is not None:
            held_ns, held = self._pending
            self._pending = None
            if stamp_ns <= held_ns:           # not newer: the held one stays the newest
                self._pending = (held_ns, held)
                return out
            out.append(self._take(held_ns, held))   # the feedback did not come in time
            self._misses += 1
            self.released_late += 1
        if self._ready():
            out.append(self._take(stamp_ns, item))
        else:
            self._pending = (stamp_ns, item)
        return out

    def feedback(self, stamp_ns: int) -> list[T]:
        """Feedback answering the cycle stamped ``stamp_ns`` arrived."""
        if self._feedback_ns is None or stamp_ns > self._feedback_ns:
            self._feedback_ns = stamp_ns
        alive_ref = self._prev_ns if self.bypassing else self._last_ns
        if alive_ref is None or self._feedback_ns >= alive_ref:
            self._misses = 0
        if self._pending is not None and self._ready():
            held_ns, held = self._pending
            self._pending = None
            return [self._take(held_ns, held)]
        return []
