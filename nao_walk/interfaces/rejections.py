"""Counting rejected inputs without flooding the log (no rclpy).

Every node of the graph checks its inputs; a message that breaks a contract is rejected (or
clamped), counted per kind for /diagnostics, and logged at most once per ``LOG_PERIOD_S``: the
line that is logged says how many rejections it stands for, so 2000 bad messages sent as fast as
possible give a handful of lines, not 2000.
"""
from __future__ import annotations

import math
from collections import Counter

LOG_PERIOD_S = 1.0     # at most one line per this long [s, wall]


class RejectionLog:
    """Counts events per kind and decides which ones get a log line (<= one per ``period_s``)."""

    def __init__(self, period_s: float = LOG_PERIOD_S, prefix: str = 'rejected') -> None:
        self.period_s = float(period_s)
        self.prefix = prefix
        self.counts: Counter[str] = Counter()
        self._last_line_s = -math.inf
        self._since_line = 0

    @property
    def total(self) -> int:
        return sum(self.counts.values())

    def record(self, kind: str, text: str, now_s: float) -> str | None:
        """Count one event of ``kind`` at wall time ``now_s`` [s]; the line to log, or None (throttled)."""
        self.counts[kind] += 1
        self._since_line += 1
        if now_s - self._last_line_s < self.period_s:
            return None
        self._last_line_s = now_s
        also = self._since_line - 1
        self._since_line = 0
        return text + (f' (+{also} more since the last line)' if also else '')

    def values(self) -> dict[str, str]:
        """Diagnostics key/values: ``<prefix>_<kind>`` per kind seen."""
        return {f'{self.prefix}_{k}': str(n) for k, n in sorted(self.counts.items())}
