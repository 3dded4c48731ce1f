"""Hold a sensor cycle until the previous cycle's feedback is in (lockstep determinism).

The data flow of a cycle is one-way: sensors → estimator → model → engine → kinematics → bridge.
The engine's walk/gait_command of cycle k is feedback for the estimator and the model in cycle
k+1. In lockstep the engine publishes it before the bridge can produce cycle k+1, but DDS does
not order deliveries across topics, so on a loaded machine the estimator or the model may
receive cycle k+1's input before the feedback of cycle k. Running then with the feedback of
cycle k-1 makes a run depend on the load.

:class:`FeedbackHold` keeps such a cycle back until the feedback arrives, so the result is the
same on an idle and on a loaded machine. It never blocks, sleeps or starts a timer: the held
cycle runs from the feedback callback, or -- if the feedback never comes -- when the next cycle
arrives (then it runs stale and is counted). It holds only while the feedback chain is live
(the feedback of the cycle before the previous one arrived), so with a silent engine, before the
first command and after a lost message nothing is delayed.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable


@dataclass
class HoldCounts:
    """What the hold did so far [cycles]."""
    held: int = 0       # cycles that waited for their feedback and then ran with it
    stale: int = 0      # cycles that ran without the previous cycle's feedback


class FeedbackHold:
    """Runs each cycle's callback once the feedback of the previous cycle is in.

    ``offer(ns, run)`` is called with a complete input cycle (stamp ``ns`` [ns]);
    ``feedback(ns)`` with the stamp of the cycle a feedback message answers. ``run`` gets a
    bool ``fresh``: False if feedback has started but the previous cycle's was not in when it
    ran.
    """

    def __init__(self, hold: bool = True) -> None:
        self.hold = hold          # False: never hold, only count the stale cycles
        self.counts = HoldCounts()
        self._feedback_ns: int | None = None
        self._cycles: list[int] = []           # the last two stamps that ran, oldest first
        self._held: tuple[int, Callable[[bool], None]] | None = None

    @property
    def feedback_ns(self) -> int | None:
        """Stamp of the newest cycle whose feedback arrived [ns]."""
        return self._feedback_ns

    @property
    def holding(self) -> bool:
        return self._held is not None

    def _has_feedback_of(self, ns: int | None) -> bool:
        return ns is None or (self._feedback_ns is not None and self._feedback_ns >= ns)

    def _start(self, ns: int, run: Callable[[bool], None]) -> None:
        previous = self._cycles[-1] if self._cycles else None
        # before the first feedback (engine not running yet) nothing is stale
        fresh = self._feedback_ns is None or self._has_feedback_of(previous)
        if not fresh:
            self.counts.stale += 1
        self._cycles = (self._cycles + [ns])[-2:]
        run(fresh)

    def offer(self, ns: int, run: Callable[[bool], None]) -> None:
        """A complete input cycle: run it now, or hold it for the previous cycle's feedback."""
        if self._cycles and ns <= self._cycles[-1]:
            self.reset()                    # the clock restarted (simulation reset)
        if self._held is not None:          # its feedback never came: run it stale first
            held_ns, held_run = self._held
            self._held = None
            self._start(held_ns, held_run)
        previous = self._cycles[-1] if self._cycles else None
        before_previous = self._cycles[-2] if len(self._cycles) == 2 else None
        live = (self.hold and before_previous is not None
                and self._has_feedback_of(before_previous))
        if live and not self._has_feedback_of(previous):
            self._held = (ns, run)
            self.counts.held += 1
            return
        self._start(ns, run)

    def feedback(self, ns: int) -> None:
        """Feedback answering cycle ``ns`` arrived (call after storing its value)."""
        if self._feedback_ns is None or ns > self._feedback_ns:
            self._feedback_ns = ns
        if self._held is not None and self._has_feedback_of(self._cycles[-1]
                                                            if self._cycles else None):
            held_ns, held_run = self._held
            self._held = None
            self._start(held_ns, held_run)

    def reset(self) -> None:
        """Forget the chain (a simulation reset starts the stamps again); a held cycle is
        dropped, it belongs to the old run."""
        self._feedback_ns = None
        self._cycles = []
        self._held = None
