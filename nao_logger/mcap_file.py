"""An MCAP file that is complete and indexed after every chunk (crash-safe recording).

Built from the record types of the ``mcap`` package (:mod:`mcap.records`); the layout is plain MCAP:
``magic, Header(profile 'ros2'), {Schema, Channel, Message}* in zstd Chunks + MessageIndex records,
Metadata, DataEnd, summary (Schemas, Channels, Statistics, ChunkIndexes, MetadataIndexes,
SummaryOffsets), Footer, magic``.

Crash safety: a chunk is closed when it exceeds ``chunk_size`` bytes or at :meth:`McapFile.flush`
(the recorder calls it at least every second). Every closed chunk is written together with a fresh
*tail* (Metadata + DataEnd + summary + footer) in ONE ``write`` at the end of the last chunk,
overwriting the previous tail; the tail only grows, so nothing stale remains behind it. Between two
writes the file on disk is a complete MCAP file holding every closed chunk: after a SIGKILL every
reader (rosbags, ``mcap``, Foxglove, rosbag2) opens it as is and only the open chunk (<= one flush
interval) is lost. If the kill hits the single write itself, the file ends in a partial chunk and
``nao_bag repair`` salvages every complete chunk (:mod:`nao_logger.repair`).
"""
from __future__ import annotations

import contextlib
import os
import struct
import zlib
from pathlib import Path

import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (Channel, Chunk, ChunkIndex, DataEnd, Footer, Header, MessageIndex,
                          Metadata, MetadataIndex, Schema, Statistics, SummaryOffset)

MAGIC = b'\x89MCAP0\r\n'
PROFILE = 'ros2'
LIBRARY = 'nao_logger'
_MESSAGE = struct.Struct('<BQHIQQ')


class McapFile:
    """Append-only MCAP writer with a valid summary after every chunk.

    Args:
        path: file to create (must not exist).
        chunk_size: close the open chunk when its uncompressed records exceed this [bytes].
        compress: zstd chunk compression (rosbag2's ``zstd_fast``-like preset); else uncompressed chunks.
    """

    def __init__(self, path: str | Path, *, chunk_size: int = 1024 * 1024, compress: bool = True,
                 library: str = LIBRARY) -> None:
        self.path = Path(path)
        self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        self.chunk_size = int(chunk_size)
        self._zstd = zstandard.ZstdCompressor(level=1) if compress else None
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, Channel] = {}
        self.channel_counts: dict[int, int] = {}
        self.chunk_indexes: list[ChunkIndex] = []
        self.message_count = 0          # messages in closed chunks (= on disk)
        self.t_min = 0
        self.t_max = 0
        self._metadata: dict[str, dict[str, str]] = {}
        self._chunk = bytearray()       # records of the open chunk (uncompressed)
        self._chunk_index: dict[int, list[tuple[int, int]]] = {}
        self._chunk_n = 0
        self._chunk_t = (0, 0)
        header = RecordBuilder()
        header.write(MAGIC)
        Header(PROFILE, library).write(header)
        data = header.end()
        self._data_end = len(data)    # where the next chunk goes (the tail starts here)
        self._tail_on_disk = b''      # the tail as last written at _data_end (restored after a failed write)
        try:
            tail = self._tail()
            self._write_at(0, data + tail)
        except OSError:
            self.abort()              # no file descriptor leaks per failed attempt (disk full: one a second)
            raise
        self._tail_on_disk = tail

    # ----------------------------------------------------------------- writing
    @property
    def size(self) -> int:
        """Bytes of closed chunks on disk [bytes] (the split criterion)."""
        return self._data_end

    @property
    def pending(self) -> int:
        """Messages in the open chunk (lost on a crash until the next flush)."""
        return self._chunk_n

    def add_schema(self, name: str, encoding: str, data: bytes) -> int:
        sid = len(self.schemas) + 1
        schema = Schema(id=sid, name=name, encoding=encoding, data=data)
        self.schemas[sid] = schema
        self._append(schema)
        return sid

    def add_channel(self, topic: str, message_encoding: str, schema_id: int, metadata: dict[str, str]) -> int:
        cid = len(self.channels) + 1
        channel = Channel(id=cid, topic=topic, message_encoding=message_encoding, schema_id=schema_id,
                          metadata=dict(metadata))
        self.channels[cid] = channel
        self.channel_counts[cid] = 0
        self._append(channel)
        return cid

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int | None = None) -> None:
        """Append a message to the open chunk; closes it (one write) when it exceeds ``chunk_size``."""
        if self._chunk_n == 0:
            self._chunk_t = (log_time, log_time)
        else:
            lo, hi = self._chunk_t
            self._chunk_t = (min(lo, log_time), max(hi, log_time))
        chunk = self._chunk
        self._chunk_index.setdefault(channel_id, []).append((log_time, len(chunk)))
        # Message record: opcode, length, channel_id u16, sequence u32, log_time u64, publish_time u64, data
        chunk += _MESSAGE.pack(Opcode.MESSAGE, 22 + len(data), channel_id, 0, log_time,
                               log_time if publish_time is None else publish_time)
        chunk += data
        self._chunk_n += 1
        self.channel_counts[channel_id] += 1
        if len(chunk) > self.chunk_size:
            self.flush()

    def set_metadata(self, name: str, data: dict[str, str]) -> None:
        """The Metadata record ``name`` (one per name, rewritten with every tail)."""
        self._metadata[name] = dict(data)

    def flush(self) -> None:
        """Close the open chunk (if any) and write it with a new tail; the file is complete afterwards.

        If the write fails (disk full: ``pwrite`` may have written part of it over the old tail), the old
        tail is written back where it was and the file cut behind it, so the file on disk stays the
        complete file of the chunks closed before; the open chunk stays pending and the error is raised.
        """
        if self._chunk_n == 0 and not self._chunk:
            tail = self._tail()
            self._write_tail_safely(self._data_end, tail, tail)
            return
        records = bytes(self._chunk)
        lo, hi = self._chunk_t if self._chunk_n else (0, 0)
        body = self._zstd.compress(records) if self._zstd else records
        chunk = Chunk(compression='zstd' if self._zstd else '', data=body, message_start_time=lo,
                      message_end_time=hi, uncompressed_crc=zlib.crc32(records), uncompressed_size=len(records))
        out = RecordBuilder()
        chunk.write(out)
        chunk_length = out.count
        offsets = {}
        for cid, entries in self._chunk_index.items():
            offsets[cid] = self._data_end + out.count
            MessageIndex(channel_id=cid, records=entries).write(out)
        index = ChunkIndex(message_start_time=lo, message_end_time=hi, chunk_start_offset=self._data_end,
                           chunk_length=chunk_length, message_index_offsets=offsets,
                           message_index_length=out.count - chunk_length, compression=chunk.compression,
                           compressed_size=len(body), uncompressed_size=len(records))
        data = out.end()
        saved = (self._data_end, self.message_count, self.t_min, self.t_max)
        self.chunk_indexes.append(index)
        if self._chunk_n:
            self.t_min = lo if self.message_count == 0 else min(self.t_min, lo)
            self.t_max = max(self.t_max, hi)
        self.message_count += self._chunk_n
        self._data_end += len(data)
        pending = (self._chunk_index, self._chunk_n)
        self._chunk_index, self._chunk_n = {}, 0
        tail = self._tail()
        try:
            self._write_tail_safely(saved[0], data + tail, tail)
        except OSError:
            # the chunk is not on disk: back to the state before (its messages stay pending)
            self.chunk_indexes.pop()
            self._data_end, self.message_count, self.t_min, self.t_max = saved
            self._chunk_index, self._chunk_n = pending
            raise
        self._chunk = bytearray()

    def _write_tail_safely(self, offset: int, data: bytes, tail: bytes) -> None:
        """``data`` (ending in ``tail``) at ``offset``; on OSError restore the previous tail and re-raise."""
        try:
            self._write_at(offset, data)
        except OSError:
            with contextlib.suppress(OSError):
                # the previous tail started at ``offset`` too: rewriting it needs no new space
                self._write_at(offset, self._tail_on_disk)
                os.ftruncate(self._fd, offset + len(self._tail_on_disk))
            raise
        self._tail_on_disk = tail

    def close(self) -> None:
        """Flush and close the file descriptor (the file stays complete)."""
        if self._fd < 0:
            return
        self.flush()
        os.close(self._fd)
        self._fd = -1

    def abort(self) -> None:
        """Close without writing (after an I/O error); what is on disk stays as it was."""
        if self._fd >= 0:
            try:
                os.close(self._fd)
            finally:
                self._fd = -1

    # ------------------------------------------------------------------ layout
    def _append(self, record) -> None:
        out = RecordBuilder()
        record.write(out)
        self._chunk += out.end()

    def _write_at(self, offset: int, data: bytes) -> None:
        view = memoryview(data)
        while view:
            n = os.pwrite(self._fd, view, offset)
            offset += n
            view = view[n:]

    def _tail(self) -> bytes:
        """Metadata records, DataEnd, summary and footer for the closed chunks (starts at ``_data_end``)."""
        out = RecordBuilder()
        meta_indexes = []
        for name, data in self._metadata.items():
            start = out.count
            Metadata(name=name, metadata=data).write(out)
            meta_indexes.append(MetadataIndex(offset=self._data_end + start, length=out.count - start, name=name))
        DataEnd(data_section_crc=0).write(out)
        summary_start = self._data_end + out.count
        groups: list[SummaryOffset] = []

        def group(opcode: int, records) -> None:
            start = out.count
            for rec in records:
                rec.write(out)
            if out.count > start:
                groups.append(SummaryOffset(group_opcode=opcode, group_start=self._data_end + start,
                                            group_length=out.count - start))
        group(Opcode.SCHEMA, self.schemas.values())
        group(Opcode.CHANNEL, self.channels.values())
        closed_counts = self.closed_counts()
        group(Opcode.STATISTICS, [Statistics(
            message_count=self.message_count, schema_count=len(self.schemas), channel_count=len(self.channels),
            attachment_count=0, metadata_count=len(self._metadata), chunk_count=len(self.chunk_indexes),
            message_start_time=self.t_min, message_end_time=self.t_max,
            channel_message_counts=closed_counts)])
        group(Opcode.CHUNK_INDEX, self.chunk_indexes)
        group(Opcode.METADATA_INDEX, meta_indexes)
        summary_offset_start = self._data_end + out.count
        for g in groups:
            g.write(out)
        body = out.end()
        summary = body[summary_start - self._data_end:]
        crc = zlib.crc32(summary)
        crc = zlib.crc32(struct.pack('<BQQQ', Opcode.FOOTER, 20, summary_start, summary_offset_start), crc)
        foot = RecordBuilder()
        Footer(summary_start=summary_start, summary_offset_start=summary_offset_start, summary_crc=crc).write(foot)
        return body + foot.end() + MAGIC

    def closed_counts(self) -> dict[int, int]:
        """Per-channel counts of the messages in closed chunks (the open chunk's are not on disk yet)."""
        counts = dict(self.channel_counts)
        for cid, entries in self._chunk_index.items():
            counts[cid] -= len(entries)
        return {cid: n for cid, n in counts.items() if n}
