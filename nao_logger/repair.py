"""``nao_bag repair``: reindex a bag (like ``ros2 bag reindex``): rebuild summaries and ``metadata.yaml``.

Every ``*.mcap`` file of the directory (in split order ``<bag>_<k>.mcap``) is opened with the rosbags reader;
a file that does not open (no footer: the writer was killed during a write, a copy was cut short, power was
lost) is *salvaged*: read record by record with the ``mcap`` stream reader up to the first incomplete or
corrupt record, and every complete chunk is written again into a complete, indexed MCAP file (same
schemas, channels with their ``offered_qos_profiles`` and ``topic_type_hash``, messages and log times). The
original is kept next to it as ``*.mcap.truncated`` (never deleted); a file without one complete record is
renamed ``*.mcap.corrupt``. ``metadata.yaml`` is then rebuilt
from all readable files, with each topic's QoS and RIHS01 type hash from its channel metadata.
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from rosbags.rosbag2.metadata import parse_qos
from rosbags.rosbag2.storage_mcap import McapReader
from rosbags.typesys import Stores, get_typestore

from nao_logger.bag_meta import FileEntry, TopicInfo, bag_metadata, embedded_record, write_metadata
from nao_logger.mcap_file import McapFile


class RepairError(RuntimeError):
    """The directory does not exist or holds no readable MCAP file."""


@dataclass
class RepairReport:
    """What ``repair`` found and did."""

    bag: Path
    files: list[str] = field(default_factory=list)
    salvaged: dict[str, int] = field(default_factory=dict)     # file -> messages recovered from it
    corrupt: list[str] = field(default_factory=list)
    messages: int = 0


def split_index(path: Path) -> tuple[int, str]:
    match = re.search(r'_(\d+)\.mcap$', path.name)
    return (int(match.group(1)) if match else 10**9, path.name)


def salvage(src: Path, dst: Path, rosbag2_record: dict[str, str] | None = None) -> int:
    """Copy every complete chunk/record of a truncated MCAP file ``src`` into a complete file ``dst``.

    ``rosbag2_record``: content of the ``rosbag2`` Metadata record to give ``dst``.
    Returns the number of messages recovered; ValueError if ``src`` is not MCAP at all."""
    schemas: dict[int, int] = {}
    channels: dict[int, int] = {}
    out = None
    count = 0
    with open(src, 'rb') as stream:
        records = StreamReader(stream, skip_magic=False).records
        try:
            for rec in records:
                if out is None:
                    out = McapFile(dst)
                if isinstance(rec, Schema):
                    schemas[rec.id] = out.add_schema(rec.name, rec.encoding, rec.data)
                elif isinstance(rec, Channel):
                    channels[rec.id] = out.add_channel(rec.topic, rec.message_encoding,
                                                       schemas.get(rec.schema_id, 0), rec.metadata)
                elif isinstance(rec, Message) and rec.channel_id in channels:
                    out.add_message(channels[rec.channel_id], rec.log_time, bytes(rec.data), rec.publish_time)
                    count += 1
        except Exception as err:  # noqa: BLE001 - end of the readable part: EndOfFile, bad CRC, zstd error
            if out is None:
                raise ValueError(f'{src.name} is not an MCAP file ({err})') from err
    if out is None:
        raise ValueError(f'{src.name} is empty')
    if rosbag2_record is not None:
        out.set_metadata('rosbag2', rosbag2_record)
    out.close()
    return count


def _topics_of(path: Path, typestore) -> tuple[list[tuple[TopicInfo, int]], FileEntry]:
    """Topics (with QoS and type hash from the channel metadata) and the file entry of a complete file."""
    reader = McapReader(path)
    reader.open()
    try:
        chans = dict(reader.channels)
        conns = list(reader.connections)
        meta = reader.metadata
    finally:
        reader.close()
    topics = []
    n = 0
    for conn in conns:
        md = _channel_metadata(chans[conn.id].metadata)
        rihs01 = md.get('topic_type_hash') or conn.digest
        if not rihs01.startswith('RIHS01_'):
            try:
                rihs01 = typestore.hash_rihs01(conn.msgtype)
            except Exception:  # noqa: BLE001 - a type this typestore does not know keeps an empty hash
                rihs01 = ''
        qos = parse_qos(md['offered_qos_profiles']) if md.get('offered_qos_profiles') else []
        topics.append((TopicInfo(conn.topic, conn.msgtype, conn.msgdef.data, rihs01, qos), conn.msgcount))
        n += conn.msgcount
    entry = FileEntry(path.name, meta.start_time if n else 0, max(meta.end_time - 1, 0) if n else 0, n)
    return topics, entry


def _channel_metadata(raw: bytes) -> dict[str, str]:
    """Decode the MCAP channel metadata map (u32-length-prefixed key/value strings)."""
    out, i = {}, 0
    while i + 4 <= len(raw):
        k = int.from_bytes(raw[i:i + 4], 'little')
        key = raw[i + 4:i + 4 + k].decode()
        i += 4 + k
        v = int.from_bytes(raw[i:i + 4], 'little')
        out[key] = raw[i + 4:i + 4 + v].decode()
        i += 4 + v
    return out


def repair(bag_dir: str | Path, *, dry_run: bool = False) -> RepairReport:
    """Reindex the bag; returns a report. RepairError if nothing readable is left."""
    bag = Path(bag_dir)
    if not bag.is_dir():
        raise RepairError(f'{bag} is not a directory')
    typestore = get_typestore(Stores.ROS2_JAZZY)
    report = RepairReport(bag)
    topics: dict[str, TopicInfo] = {}
    counts: dict[str, int] = {}
    files: list[FileEntry] = []
    for path in sorted(bag.glob('*.mcap'), key=split_index):
        try:
            found, entry = _topics_of(path, typestore)
        except Exception:  # noqa: BLE001 - no footer / summary: salvage the complete chunks
            if dry_run:
                report.salvaged[path.name] = -1
                continue
            tmp = path.with_name(path.name + '.reindex')
            tmp.unlink(missing_ok=True)
            try:
                n = salvage(path, tmp)
            except ValueError as err:
                report.corrupt.append(str(err))
                tmp.unlink(missing_ok=True)
                os.replace(path, path.with_name(path.name + '.corrupt'))
                continue
            os.replace(path, path.with_name(path.name + '.truncated'))
            os.replace(tmp, path)
            report.salvaged[path.name] = n
            found, entry = _topics_of(path, typestore)
        for info, n in found:
            topics.setdefault(info.name, info)
            counts[info.name] = counts.get(info.name, 0) + n
        files.append(entry)
        report.files.append(path.name)
        report.messages += entry.count
    if not files and not report.salvaged:
        raise RepairError(f'no readable MCAP file in {bag} (corrupt: {report.corrupt or "none"})')
    if not dry_run:
        metadata = bag_metadata(files, [(t, counts[name]) for name, t in topics.items()],
                                {'recorder': 'nao_logger', 'reindexed_by': 'nao_bag repair'})
        write_metadata(bag, metadata)
        for path_name in report.salvaged:
            _embed(bag / path_name, metadata)
    return report


def _embed(path: Path, metadata: dict) -> None:
    """Give a salvaged (now complete) file the bag's ``rosbag2`` record: copy it once more with the record."""
    tmp = path.with_name(path.name + '.reindex')
    salvage(path, tmp, embedded_record(metadata))
    os.replace(tmp, path)
