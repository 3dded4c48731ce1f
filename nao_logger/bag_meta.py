"""rosbag2 metadata as ROS 2 Jazzy writes it: ``metadata.yaml``, the embedded ``rosbag2`` record, channel metadata.

Field by field from rosbag2 ``jazzy`` (``rosbag2_storage/yaml.hpp``, ``bag_metadata.hpp``, ``qos.cpp``,
``rosbag2_storage_mcap/src/mcap_storage.cpp``), BagMetadata version 9:

* ``metadata.yaml`` = ``{rosbag2_bagfile_information: BagMetadata}`` with, in this order, ``version``,
  ``storage_identifier`` ('mcap'), ``duration.nanoseconds``, ``starting_time.nanoseconds_since_epoch``,
  ``message_count``, ``topics_with_message_count[]`` = ``{topic_metadata: {name, type, serialization_format,
  offered_qos_profiles, type_description_hash}, message_count}``, ``compression_format``, ``compression_mode``
  ('' both: zstd is MCAP chunk compression, not rosbag2 file/message compression), ``relative_file_paths``,
  ``files[]`` = ``{path, starting_time.nanoseconds_since_epoch, duration.nanoseconds, message_count}``,
  ``custom_data`` (string map), ``ros_distro``. Version 9 writes ``offered_qos_profiles`` as a YAML sequence
  of ``{history, depth, reliability, durability, deadline{sec,nsec}, lifespan{sec,nsec}, liveliness,
  liveliness_lease_duration{sec,nsec}, avoid_ros_namespace_conventions}`` with policy names as strings
  ('keep_last', 'reliable', 'transient_local', 'automatic', ...).
* The MCAP Metadata record ``rosbag2`` = ``{serialized_metadata: <BagMetadata YAML without the root key>}``
  (``MCAPStorage::update_metadata``); rosbag2's reader decodes it on open/seek (every key above is required).
* Channel metadata = ``{offered_qos_profiles: <YAML string of the same sequence>, topic_type_hash: RIHS01}``
  (``MCAPStorage::create_topic``); Schema = ``{name: pkg/msg/Type, encoding: ros2msg|ros2idl, data: definition}``.

``metadata.yaml`` is replaced atomically (write ``.tmp``, ``os.replace``), so a reader never sees half a file.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable

import yaml
from rosbags.interfaces import Qos
from rosbags.rosbag2.metadata import dump_qos_v9

try:
    _Dumper = yaml.CSafeDumper          # libyaml: ~5x faster than the pure-Python dumper for the per-second rewrite
except AttributeError:  # pragma: no cover - PyYAML built without libyaml
    _Dumper = yaml.SafeDumper

VERSION = 9
STORAGE = 'mcap'
DISTRO = 'jazzy'
BAGFILE_KEYS = ('version', 'storage_identifier', 'duration', 'starting_time', 'message_count',
                'topics_with_message_count', 'compression_format', 'compression_mode', 'relative_file_paths',
                'files', 'custom_data', 'ros_distro')
"""Keys of rosbag2 Jazzy's BagMetadata YAML in the order ``convert<BagMetadata>::encode`` writes them."""
TOPIC_KEYS = ('name', 'type', 'serialization_format', 'offered_qos_profiles', 'type_description_hash')
FILE_KEYS = ('path', 'starting_time', 'duration', 'message_count')
QOS_KEYS = ('history', 'depth', 'reliability', 'durability', 'deadline', 'lifespan', 'liveliness',
            'liveliness_lease_duration', 'avoid_ros_namespace_conventions')
IDL_PREFIX = '=' * 80 + '\nIDL: '


@dataclass
class TopicInfo:
    """A recorded topic: name, ROS 2 type ``pkg/msg/Type``, definition text, RIHS01 hash and offered QoS."""

    name: str
    msgtype: str
    msgdef: str
    rihs01: str
    qos: list[Qos] = field(default_factory=list)
    _qos_text: str | None = field(default=None, repr=False, compare=False)

    @property
    def qos_list(self) -> list[dict]:
        """offered_qos_profiles as rosbag2 v9 writes it into metadata.yaml (a sequence of mappings)."""
        return dump_qos_v9(list(self.qos))

    @property
    def qos_text(self) -> str:
        """The same sequence as a YAML string (channel metadata), computed once."""
        if self._qos_text is None:
            self._qos_text = _dump(self.qos_list).strip() if self.qos else '[]'
        return self._qos_text

    @property
    def schema_encoding(self) -> str:
        return 'ros2idl' if self.msgdef.startswith(IDL_PREFIX) else 'ros2msg'

    def channel_metadata(self) -> dict[str, str]:
        return {'offered_qos_profiles': self.qos_text, 'topic_type_hash': self.rihs01}


@dataclass
class FileEntry:
    """One MCAP file of the bag: name, bag-time range [ns] and message count (of what is on disk)."""

    path: str
    start_ns: int = 0
    end_ns: int = 0
    count: int = 0


def _dump(obj) -> str:
    return yaml.dump(obj, Dumper=_Dumper, default_flow_style=False, sort_keys=False)


def bag_metadata(files: list[FileEntry], topics: Iterable[tuple[TopicInfo, int]],
                 custom_data: dict[str, str] | None = None) -> dict:
    """BagMetadata mapping (keys in rosbag2's order); ``topics`` = (topic, message count in the bag)."""
    nonempty = [f for f in files if f.count > 0]
    start = min((f.start_ns for f in nonempty), default=0)
    end = max((f.end_ns for f in nonempty), default=0)
    topics = list(topics)
    return {
        'version': VERSION,
        'storage_identifier': STORAGE,
        'duration': {'nanoseconds': max(0, end - start)},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': sum(int(n) for _t, n in topics),
        'topics_with_message_count': [
            {'topic_metadata': {'name': t.name, 'type': t.msgtype, 'serialization_format': 'cdr',
                                'offered_qos_profiles': t.qos_list, 'type_description_hash': t.rihs01},
             'message_count': int(n)} for t, n in topics],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [f.path for f in files],
        'files': [{'path': f.path,
                   'starting_time': {'nanoseconds_since_epoch': f.start_ns if f.count else 0},
                   'duration': {'nanoseconds': max(0, f.end_ns - f.start_ns) if f.count else 0},
                   'message_count': f.count} for f in files],
        'custom_data': dict(custom_data or {}),
        'ros_distro': DISTRO,
    }


def embedded_record(metadata: dict) -> dict[str, str]:
    """Content of the MCAP Metadata record named ``rosbag2`` for a BagMetadata mapping."""
    return {'serialized_metadata': _dump(metadata)}


def write_metadata(bag_dir: Path, metadata: dict) -> Path:
    """Write ``bag_dir/metadata.yaml`` atomically; returns its path."""
    text = _dump({'rosbag2_bagfile_information': metadata})
    path = Path(bag_dir) / 'metadata.yaml'
    tmp = path.with_suffix('.yaml.tmp')
    tmp.write_text(text, encoding='utf-8')
    os.replace(tmp, path)
    return path
