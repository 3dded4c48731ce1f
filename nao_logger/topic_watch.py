"""Which requested topics the logger has not seen yet (no rclpy).

Requested = every entry of the logger's ``topics`` parameter without wildcards; with wildcards only
(the default ``['*']``) the ``expected_topics`` (the bridge's topics) instead. After ``timeout_s`` the
missing ones are reported once; a topic that shows up later is reported once as found.
"""
from __future__ import annotations

from typing import Iterable

from nao_logger.selection import normalize_pattern

_WILDCARDS = set('*?[')


def requested_topics(topics: Iterable[str], expected: Iterable[str]) -> list[str]:
    """Topics to watch: the literal names in ``topics``, else (only globs) ``expected``."""
    literal = [normalize_pattern(t) for t in topics if t.strip() and not (_WILDCARDS & set(t))]
    return literal or [normalize_pattern(t) for t in expected if t.strip()]


class MissingTopics:
    """State of the watch: call :meth:`check` with the elapsed time and the topics seen so far."""

    def __init__(self, topics: Iterable[str], expected: Iterable[str], timeout_s: float = 5.0) -> None:
        self.watch = requested_topics(topics, expected)
        self.timeout_s = float(timeout_s)
        self.reported: set[str] = set()

    def check(self, elapsed_s: float, seen: Iterable[str]) -> tuple[list[str], list[str]]:
        """(newly missing, newly found since reported missing) topics."""
        if elapsed_s < self.timeout_s:
            return [], []
        seen = set(seen)
        missing = [t for t in self.watch if t not in seen and t not in self.reported]
        found = [t for t in self.watch if t in seen and t in self.reported]
        self.reported.update(missing)
        self.reported.difference_update(found)
        return missing, found
