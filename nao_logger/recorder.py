"""Crash-safe rosbag2/MCAP recorder core (no rclpy).

A recording is one rosbag2 directory as ``ros2 bag record -s mcap`` (Jazzy) writes it: ``metadata.yaml`` +
``<bag>_0.mcap``, ``<bag>_1.mcap``, ... — one MCAP file per split. A new file starts when the current one
holds ``max_bag_size_mb`` of data or ``max_bag_duration_s`` of bag time (both 0 = never, rosbag2's
defaults), or on :meth:`Recorder.split`.

Crash safety comes from MCAP chunking (:class:`nao_logger.mcap_file.McapFile`): the open chunk is written
at least every ``flush_period_s`` (wall time, default 1 s) together with a new summary, and
``metadata.yaml`` is rewritten (atomically) after it. A SIGKILL therefore loses at most the last flush
period (plus the writer queue), and the bag stays readable by every reader without repair.

Threading: :meth:`Recorder.push` only appends ``(topic_id, t_ns, bytes)`` to a deque (O(1)); a worker
thread drains it, writes, flushes and splits. Write errors (disk full, unwritable path) are reported
through ``on_error`` once per episode (the first error; the rest are counted), the failed file is closed as
it is (its flushed chunks stay readable: a partly written chunk is cut off again), messages arriving while
writes fail are counted as lost, a new file is tried every ``ERROR_BACKOFF_S``, and the first chunk that
reaches the disk again ends the episode with one ``on_info`` line (duration, messages lost). No exception
ends the writer thread. The queue is bounded by ``max_queue`` messages and ``max_queue_mb`` bytes; beyond
either, new messages are dropped and counted (memory stays bounded when the writer falls behind).
"""
from __future__ import annotations

import collections
import contextlib
import datetime as _dt
import errno
import os
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from rosbags.interfaces import Qos
from rosbags.typesys import Stores, get_typestore

from nao_logger.bag_meta import FileEntry, TopicInfo, bag_metadata, embedded_record, write_metadata
from nao_logger.mcap_file import McapFile
from nao_logger.write_errors import WriteErrors, emit

__all__ = ['Recorder', 'RecorderError', 'RecorderStats', 'TopicInfo', 'bag_name']


class RecorderError(RuntimeError):
    """Recording could not be started or a topic could not be registered."""


@dataclass
class RecorderStats:
    """Counters of the current (or last) recording."""

    bag: Path | None = None
    written: int = 0
    dropped: int = 0
    lost_on_error: int = 0
    error_episodes: int = 0
    files: int = 0
    bytes: int = 0
    errors: list[str] = field(default_factory=list)


def bag_name(now: _dt.datetime | None = None, prefix: str = 'nao_') -> str:
    """Directory name from the UTC start time, e.g. ``nao_20261213T140720_123Z``."""
    now = now or _dt.datetime.now(_dt.timezone.utc)
    return f'{prefix}{now:%Y%m%dT%H%M%S}_{now.microsecond // 1000:03d}Z'


class _File:
    """The open MCAP file of the bag and the channel of each topic in it."""

    def __init__(self, path: Path, compress: bool, chunk_size: int) -> None:
        self.mcap = McapFile(path, chunk_size=chunk_size, compress=compress)
        self.entry = FileEntry(path.name)
        self.channels: dict[int, int] = {}      # topic id -> channel id
        self.schemas: dict[str, int] = {}       # msgtype -> schema id
        self.topic_of: dict[int, int] = {}      # channel id -> topic id
        self.first_t: int | None = None

    def write(self, tid: int, topic: TopicInfo, t_ns: int, data: bytes) -> None:
        cid = self.channels.get(tid)
        if cid is None:
            sid = self.schemas.get(topic.msgtype)
            if sid is None:
                sid = self.mcap.add_schema(topic.msgtype, topic.schema_encoding, topic.msgdef.encode())
                self.schemas[topic.msgtype] = sid
            cid = self.mcap.add_channel(topic.name, 'cdr', sid, topic.channel_metadata())
            self.channels[tid] = cid
            self.topic_of[cid] = tid
        if self.first_t is None:
            self.first_t = t_ns
        self.mcap.add_message(cid, t_ns, data)

    def sync_entry(self) -> None:
        m = self.mcap
        self.entry.count, self.entry.start_ns, self.entry.end_ns = m.message_count, m.t_min, m.t_max

    def counts_on_disk(self) -> dict[int, int]:
        """topic id -> messages of this file on disk (closed chunks)."""
        counts = self.mcap.closed_counts()
        return {self.topic_of[cid]: n for cid, n in counts.items()}


class Recorder:
    """Thread-backed writer: ``push`` from any thread, writing happens in the worker.

    Args:
        output_dir: parent directory of the bag directories.
        flush_period_s: the open chunk is written at least this often (wall time) [s]: the most a SIGKILL loses.
        max_bag_size_mb: start a new MCAP file after this many MB in the current one (0 = never) [MB].
        max_bag_duration_s: ... or after this much bag time in it (0 = never) [s].
        chunk_size_kb: close a chunk earlier when it holds this much (uncompressed) [KiB].
        compress: zstd chunk compression.
        max_queue: messages waiting for the writer before new ones are dropped (counted).
        max_queue_mb: ... or this many MB of message bytes waiting [MB].
        on_error / on_info: callbacks for log lines (called from the worker thread).
    """

    ERROR_BACKOFF_S = 1.0       # while writes fail: a new file is tried this often [s, wall time]

    def __init__(self, output_dir: str | Path, *, flush_period_s: float = 1.0, max_bag_size_mb: float = 0.0,
                 max_bag_duration_s: float = 0.0, chunk_size_kb: float = 1024.0, compress: bool = True,
                 max_queue: int = 1_000_000, max_queue_mb: float = 256.0, prefix: str = 'nao_',
                 on_error: Callable[[str], None] | None = None,
                 on_info: Callable[[str], None] | None = None) -> None:
        if not flush_period_s > 0:
            raise RecorderError(f'flush_period_s must be > 0, got {flush_period_s}')
        self.output_dir = Path(output_dir)
        self.flush_period_s = float(flush_period_s)
        self.max_bytes = max(0.0, float(max_bag_size_mb)) * 1e6
        self.max_duration_ns = int(max(0.0, float(max_bag_duration_s)) * 1e9)
        self.chunk_size = max(1024, int(chunk_size_kb * 1024))
        self.compress = compress
        self.max_queue = int(max_queue)
        self.max_queue_bytes = max(0.0, float(max_queue_mb)) * 1e6
        self.prefix = prefix
        self.on_error = on_error or (lambda msg: None)
        self.on_info = on_info or (lambda msg: None)
        self.custom_data: dict[str, str] = {'recorder': 'nao_logger'}
        self.typestore = get_typestore(Stores.ROS2_JAZZY)
        self.topics: list[TopicInfo] = []
        self._topic_ids: dict[str, int] = {}
        self._queue: collections.deque = collections.deque()
        self._queued_bytes = 0
        self._bytes_lock = threading.Lock()    # push (several threads) and the worker both change _queued_bytes
        self._lock = threading.Lock()          # guards bag/file state between worker and control calls
        self._wake = threading.Event()
        self._stop_worker = False
        self._bag: Path | None = None
        self._file: _File | None = None
        self._files: list[FileEntry] = []
        self._closed_counts: dict[int, int] = collections.defaultdict(int)   # topic id -> count in closed files
        self._recording = False
        self._flushed_at = 0.0
        self.write_errors = WriteErrors(self.ERROR_BACKOFF_S)
        self.stats = RecorderStats()
        self._worker = threading.Thread(target=self._run, name='nao_logger_writer', daemon=True)
        self._worker.start()

    # ----------------------------------------------------------------- topics
    def add_topic(self, name: str, msgtype: str, qos: list[Qos] | None = None) -> int:
        """Register a topic (idempotent); returns its id. RecorderError if the type is unknown."""
        if name in self._topic_ids:
            return self._topic_ids[name]
        try:
            msgdef, _ = self.typestore.generate_msgdef(msgtype, ros_version=2)
            rihs01 = self.typestore.hash_rihs01(msgtype)
        except Exception as err:  # noqa: BLE001 - rosbags raises several types for unknown types
            raise RecorderError(f'type {msgtype!r} of topic {name!r} is not in the Jazzy typestore: {err}') from err
        with self._lock:
            self.topics.append(TopicInfo(name, msgtype, msgdef, rihs01, list(qos or [])))
            tid = len(self.topics) - 1
            self._topic_ids[name] = tid
        return tid

    def topic_id(self, name: str) -> int | None:
        return self._topic_ids.get(name)

    # ---------------------------------------------------------------- control
    @property
    def recording(self) -> bool:
        return self._recording

    @property
    def bag_path(self) -> Path | None:
        return self._bag

    def start(self) -> Path:
        """Create a new bag directory and start recording. RecorderError if it cannot be created."""
        with self._lock:
            if self._recording:
                raise RecorderError(f'already recording into {self._bag}')
            self._bag = self._new_bag_dir()
            self._files, self._file = [], None
            self._closed_counts = collections.defaultdict(int)
            self.stats = RecorderStats(bag=self._bag)
            self.write_errors = WriteErrors(self.ERROR_BACKOFF_S)
            self._recording = True
            self._write_metadata()
        self.on_info(f'recording into {self._bag}')
        return self._bag

    def stop(self) -> RecorderStats:
        """Flush the queue, close the open file, write metadata.yaml."""
        if not self._recording:
            raise RecorderError('not recording')
        self._recording = False
        with self._lock:
            self._safely(self._drain)
            self._safely(self._close_file)
            self._write_metadata()
        self.on_info(f'closed {self.stats.bag}: {self.stats.written} messages in {self.stats.files} files')
        return self.stats

    def split(self) -> Path:
        """Close the current MCAP file and continue in the next one (same bag); returns the bag path."""
        if not self._recording:
            raise RecorderError('not recording')
        with self._lock:
            self._safely(self._drain)
            self._safely(self._close_file)
            self._write_metadata()
        return self._bag

    def push(self, topic_id: int, t_ns: int, data: bytes) -> None:
        """Enqueue one serialized message (called from subscription callbacks; never blocks)."""
        if not self._recording:
            return
        n = len(data)
        with self._bytes_lock:
            if len(self._queue) >= self.max_queue or self._queued_bytes + n > self.max_queue_bytes:
                self.stats.dropped += 1
                return
            self._queued_bytes += n
        self._queue.append((topic_id, t_ns, data))

    @property
    def queue_messages(self) -> int:
        return len(self._queue)

    @property
    def queue_bytes(self) -> int:
        """Message bytes waiting for the writer [bytes]."""
        return self._queued_bytes

    @property
    def failing(self) -> bool:
        """True while writes fail (from the first error until a chunk reaches the disk again)."""
        return self.write_errors.failing

    @property
    def last_error(self) -> str:
        return self.write_errors.last_error

    def flush(self, timeout_s: float = 5.0) -> bool:
        """Wait until the queue is empty (True) or the timeout passed (False)."""
        deadline = time.monotonic() + timeout_s
        while self._queue and time.monotonic() < deadline:
            self._wake.set()
            time.sleep(0.005)
        return not self._queue

    def close(self) -> None:
        """Stop recording (if any) and end the worker thread."""
        if self._recording:
            self.stop()
        self._stop_worker = True
        self._wake.set()
        self._worker.join(timeout=10.0)

    # ----------------------------------------------------------------- worker
    def _new_bag_dir(self) -> Path:
        try:
            self.output_dir.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise RecorderError(f'cannot create output_dir {self.output_dir}: {err.strerror or err}') from err
        if not os.access(self.output_dir, os.W_OK):
            raise RecorderError(f'output_dir {self.output_dir} is not writable')
        base = bag_name(prefix=self.prefix)
        path = self.output_dir / base
        k = 1
        while path.exists():
            path = self.output_dir / f'{base}-{k}'
            k += 1
        try:
            path.mkdir()
        except OSError as err:
            raise RecorderError(f'cannot create bag directory {path}: {err.strerror or err}') from err
        return path

    def _run(self) -> None:
        while not self._stop_worker:
            self._wake.wait(0.02)
            self._wake.clear()
            with self._lock:
                self._safely(self._drain)
                if self._file is not None and time.monotonic() - self._flushed_at >= self.flush_period_s:
                    self._safely(self._flush_file)

    def _safely(self, step: Callable[[], None]) -> None:
        """Run a writer step (lock held); an error other than OSError gives up the open file, is
        reported like a write error, and the writer goes on (the thread never ends on an error)."""
        try:
            step()
        except Exception as err:  # noqa: BLE001 - the writer thread must outlive any error
            try:
                if self._file is not None:
                    self._file_failed(err)
                else:
                    self._report(f'writer error: {type(err).__name__}: {err}')
            except Exception as again:  # noqa: BLE001 - last resort: the thread goes on
                self._file = None
                emit(self.on_error, f'writer error while handling {err!r}: {again!r}')

    def _drain(self) -> None:
        queue = self._queue
        while queue:
            tid, t_ns, data = queue.popleft()
            with self._bytes_lock:
                self._queued_bytes -= len(data)
            if self._bag is None:
                continue
            if self._file is not None and self._should_split(t_ns):
                self._close_file()
            if self._file is None and (time.monotonic() < self.write_errors.retry_at or not self._open_file()):
                self.stats.lost_on_error += 1
                continue
            mcap = self._file.mcap
            before = mcap.message_count + mcap.pending
            try:
                self._file.write(tid, self.topics[tid], t_ns, data)
                self.stats.written += 1
            except OSError as err:
                # the message is in the chunk that failed (not yet counted as written), or never got there
                in_chunk = mcap.message_count + mcap.pending > before
                self._file_failed(err, uncounted_pending=int(in_chunk), unwritten=int(not in_chunk))

    def _should_split(self, t_ns: int) -> bool:
        f = self._file
        too_big = self.max_bytes > 0 and f.mcap.size >= self.max_bytes
        too_long = self.max_duration_ns > 0 and f.first_t is not None and t_ns - f.first_t > self.max_duration_ns
        return too_big or too_long

    def _open_file(self) -> bool:
        path = self._bag / f'{self._bag.name}_{len(self._files)}.mcap'
        try:
            self._file = _File(path, self.compress, self.chunk_size)
        except OSError as err:
            self._report(f'cannot open {path}: {err.strerror or err}')
            self._file = None
            if err.errno != errno.EEXIST:
                # a file that got no complete header: the next attempt creates it again
                with contextlib.suppress(OSError):
                    path.unlink()
            return False
        self._files.append(self._file.entry)
        self._flushed_at = time.monotonic()
        self.stats.files = len(self._files)
        return True

    def _metadata(self) -> dict:
        counts = collections.defaultdict(int, self._closed_counts)
        if self._file is not None:
            for tid, n in self._file.counts_on_disk().items():
                counts[tid] += n
        topics = [(t, counts.get(tid, 0)) for tid, t in enumerate(self.topics) if tid in counts]
        return bag_metadata(self._files, topics, self.custom_data)

    def _write_metadata(self) -> bool:
        if self._bag is None:
            return False
        try:
            write_metadata(self._bag, self._metadata())
        except OSError as err:
            self._report(f'cannot write {self._bag / "metadata.yaml"}: {err.strerror or err}')
            return False
        return True

    def _flush_file(self, closing: bool = False) -> None:
        """Write the open chunk with a fresh summary + rosbag2 record, then metadata.yaml."""
        f = self._file
        try:
            # the embedded record describes the bag as it will be once this chunk is on disk
            f.mcap.flush()
            f.sync_entry()
            f.mcap.set_metadata('rosbag2', embedded_record(self._metadata()))
            if closing:
                f.mcap.close()
            else:
                f.mcap.flush()
        except OSError as err:
            self._file_failed(err)
            return
        self._flushed_at = time.monotonic()
        if self._write_metadata() and f.mcap.message_count:
            self.write_errors.written(self.stats.lost_on_error, self.on_info)

    def _close_file(self) -> None:
        f = self._file
        if f is None:
            return
        self._flush_file(closing=True)
        if self._file is None:          # failed while closing: already accounted
            return
        for tid, n in f.counts_on_disk().items():
            self._closed_counts[tid] += n
        self.stats.bytes += f.mcap.size
        self._file = None

    def _file_failed(self, err: Exception, uncounted_pending: int = 0, unwritten: int = 0) -> None:
        """Give up the open file after ``err``: its open chunk is lost (``uncounted_pending`` of its messages
        were not counted as written yet; ``unwritten`` more never reached it)."""
        f, self._file = self._file, None
        pending = f.mcap.pending
        lost = pending + unwritten
        self.stats.lost_on_error += lost
        self.stats.written -= pending - uncounted_pending
        f.mcap.abort()
        f.sync_entry()
        for tid, n in f.counts_on_disk().items():
            self._closed_counts[tid] += n
        what = str(err) if isinstance(err, OSError) else f'{type(err).__name__}: {err}'
        self._report(f'write error in {f.entry.path} ({what}); {lost} messages lost, '
                     'the chunks written before stay readable')

    def _report(self, msg: str) -> None:
        """A write error (one log line per episode, see :mod:`nao_logger.write_errors`)."""
        we = self.write_errors
        we.backoff_s = self.ERROR_BACKOFF_S
        we.report(msg, self.stats.lost_on_error, self.on_error)
        self.stats.errors, self.stats.error_episodes = list(we.recent), we.episodes
