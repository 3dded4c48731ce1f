"""Topic selection by name or glob (the logger's and the bag tools' topic filter).

Patterns use ``fnmatch`` syntax on the full topic name: ``*`` matches any characters including ``/``,
``?`` one character, ``[..]`` a set. A pattern without a leading ``/`` is matched against the name with and
without the leading slash (``joint_states`` == ``/joint_states``). A topic is selected when it matches at
least one ``include`` pattern and no ``exclude`` pattern.
"""
from __future__ import annotations

import fnmatch
from dataclasses import dataclass
from typing import Iterable, Sequence


class SelectionError(ValueError):
    """A pattern is empty or selects nothing where something was required."""


def normalize_pattern(pattern: str) -> str:
    """Pattern with a leading slash (``joint_states`` -> ``/joint_states``); SelectionError if empty."""
    pattern = pattern.strip()
    if not pattern:
        raise SelectionError('empty topic pattern')
    return pattern if pattern.startswith(('/', '*', '?', '[')) else '/' + pattern


@dataclass(frozen=True)
class TopicSelection:
    """Include/exclude glob lists."""

    include: tuple[str, ...] = ('*',)
    exclude: tuple[str, ...] = ()

    @classmethod
    def from_lists(cls, include: Iterable[str] | None, exclude: Iterable[str] | None = None) -> 'TopicSelection':
        inc = tuple(normalize_pattern(p) for p in (include or []) if p.strip()) or ('*',)
        exc = tuple(normalize_pattern(p) for p in (exclude or []) if p.strip())
        return cls(inc, exc)

    def matches(self, topic: str) -> bool:
        return (any(fnmatch.fnmatchcase(topic, p) for p in self.include)
                and not any(fnmatch.fnmatchcase(topic, p) for p in self.exclude))

    def filter(self, topics: Iterable[str]) -> list[str]:
        return [t for t in topics if self.matches(t)]

    def require(self, topics: Sequence[str]) -> list[str]:
        """Like :meth:`filter` but every include pattern must match a topic (clear error otherwise)."""
        topics = list(topics)
        for pattern in self.include:
            if not any(fnmatch.fnmatchcase(t, pattern) for t in topics):
                raise SelectionError(f'no topic matches {pattern!r}; available: {", ".join(sorted(topics))}')
        return self.filter(topics)


def split_patterns(text: str | Sequence[str] | None) -> list[str]:
    """``'/a,/b /c'`` or ``['/a', '/b,/c']`` -> ``['/a', '/b', '/c']``."""
    if text is None:
        return []
    items = [text] if isinstance(text, str) else list(text)
    out: list[str] = []
    for item in items:
        out.extend(p for p in item.replace(',', ' ').split() if p)
    return out
