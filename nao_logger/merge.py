"""``nao_bag merge``: copy a segmented bag into a bag with ONE MCAP file (for tools that open single files).

``ros2 bag play``, rosbags and Foxglove (several files at once) read a split bag directly; PlotJuggler and
the ``mcap`` CLI open one ``.mcap`` at a time, so merging helps there (the logger splits only when
``max_bag_size_mb`` / ``max_bag_duration_s`` are set). The output is a new
rosbag2 directory (default ``<bag>_merged``) with ``<name>.mcap`` + metadata.yaml; messages are copied as
raw CDR in time order with their definitions, RIHS01 hashes and offered QoS; zstd chunks; metadata as
``nao_logger`` writes it (rosbag2 Jazzy layout, :mod:`nao_logger.bag_meta`).
"""
from __future__ import annotations

from pathlib import Path

from nao_logger.bag_meta import FileEntry, TopicInfo, bag_metadata, embedded_record, write_metadata
from nao_logger.bag_read import BagError, open_bag
from nao_logger.mcap_file import McapFile


class MergeError(RuntimeError):
    """Output exists or the input cannot be read."""


def merge(bag: str | Path, out: str | Path | None = None) -> tuple[Path, int]:
    """Write the merged bag; returns (path of the new bag directory, message count)."""
    bag = Path(bag)
    out = Path(out) if out else bag.with_name(bag.name + '_merged')
    if out.exists():
        raise MergeError(f'{out} exists already, not overwriting')
    count = 0
    with open_bag(bag) as reader:
        out.mkdir(parents=True)
        mcap = McapFile(out / f'{out.name}_0.mcap')
        try:
            topics: dict[str, tuple[TopicInfo, int]] = {}
            schemas: dict[str, int] = {}
            channel: dict[int, str] = {}
            for c in reader.connections:
                if c.topic not in topics:
                    info = TopicInfo(c.topic, c.msgtype, c.msgdef.data, c.digest,
                                     list(getattr(c.ext, 'offered_qos_profiles', []) or []))
                    if c.msgtype not in schemas:
                        schemas[c.msgtype] = mcap.add_schema(c.msgtype, info.schema_encoding, info.msgdef.encode())
                    topics[c.topic] = (info, mcap.add_channel(c.topic, 'cdr', schemas[c.msgtype],
                                                              info.channel_metadata()))
                channel[c.id] = c.topic
            counts = {name: 0 for name in topics}
            for c, t_ns, raw in reader.messages():
                topic = channel[c.id]
                mcap.add_message(topics[topic][1], t_ns, bytes(raw))
                counts[topic] += 1
                count += 1
            mcap.flush()
            entry = FileEntry(mcap.path.name, mcap.t_min, mcap.t_max, mcap.message_count)
            metadata = bag_metadata([entry], [(info, counts[name]) for name, (info, _cid) in topics.items()],
                                    {'merged_from': bag.name})
            mcap.set_metadata('rosbag2', embedded_record(metadata))
            mcap.close()
            write_metadata(out, metadata)
        except BagError:
            mcap.abort()
            raise
        except Exception as err:  # noqa: BLE001
            mcap.abort()
            raise MergeError(f'merging {bag} failed: {err}') from err
    return out, count
