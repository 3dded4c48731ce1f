"""Write-error episodes of the recorder: one log line when writes start failing, one when they work again.

An episode starts with the first write error (logged through ``on_error`` with what happens next);
further errors are only counted; it ends when chunks and metadata reach the disk again and no error
came for ``backoff_s`` (logged through ``on_info`` with the duration and the messages lost). While an
episode runs the recorder tries a new file every ``backoff_s``. A log callback that raises is
reported on stderr and never propagates (the writer thread must survive it).
"""
from __future__ import annotations

import sys
import time
from typing import Callable

Log = Callable[[str], None]


def emit(callback: Log, msg: str) -> None:
    """Call a log callback; an exception in it goes to stderr instead of the caller."""
    try:
        callback(msg)
    except Exception as err:  # noqa: BLE001 - e.g. the logger of a node being destroyed
        print(f'[nao_logger] {msg} (log callback failed: {err!r})', file=sys.stderr)


class WriteErrors:
    """State of the write-error episodes (all times monotonic [s])."""

    def __init__(self, backoff_s: float) -> None:
        self.backoff_s = float(backoff_s)
        self.retry_at = 0.0               # no new file before this
        self.last_error = ''
        self.recent: list[str] = []       # the last 20 error texts
        self.episodes = 0
        self._since: float | None = None
        self._last_at = -1e9
        self._errors_in_episode = 0
        self._lost_at_start = 0

    @property
    def failing(self) -> bool:
        return self._since is not None

    def report(self, msg: str, lost_so_far: int, on_error: Log) -> None:
        """A write error; ``lost_so_far`` = the recorder's lost-message counter now."""
        now = time.monotonic()
        self.retry_at = now + self.backoff_s
        self._last_at = now
        self.last_error = msg
        self.recent = (self.recent + [msg])[-20:]
        if self._since is not None:
            self._errors_in_episode += 1
            return
        self._since, self._errors_in_episode, self._lost_at_start = now, 0, lost_so_far
        self.episodes += 1
        emit(on_error, f'{msg}; messages are dropped (counted) until writes succeed again, '
                       f'retrying every {self.backoff_s:g} s')

    def written(self, lost_so_far: int, on_info: Log) -> None:
        """Chunks and metadata reached the disk: ends an episode once no error came for ``backoff_s``."""
        now = time.monotonic()
        if self._since is None or now - self._last_at < self.backoff_s:
            return
        duration, self._since = now - self._since, None
        emit(on_info, f'writing again after {duration:.1f} s of write errors: '
                      f'{lost_so_far - self._lost_at_start} messages lost, {self._errors_in_episode} further errors')
