"""rosbag2 ``metadata.yaml`` (version 8) for a bag made of several MCAP files.

The layout is the one rosbag2 (Jazzy) and ``rosbags`` write: ``rosbag2_bagfile_information`` with
``relative_file_paths``, ``files`` (per-file start [ns], duration [ns], count), ``topics_with_message_count``
(name, type, serialization_format 'cdr', offered_qos_profiles as a YAML string, type_description_hash RIHS01),
``storage_identifier: mcap`` and ``compression_mode: ''`` (zstd is inside the MCAP chunks).
The file is replaced atomically (write ``.tmp``, ``os.replace``), so a reader never sees half a file.
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Iterable, Protocol

import yaml

try:
    _Dumper = yaml.CSafeDumper          # libyaml: ~5x faster than ruamel for the per-second rewrite
except AttributeError:  # pragma: no cover - PyYAML built without libyaml
    _Dumper = yaml.SafeDumper



class TopicInfo(Protocol):
    """What the metadata needs of a recorded topic (:class:`nao_logger.recorder.TopicInfo`)."""

    name: str
    msgtype: str
    rihs01: str

    @property
    def qos_yaml(self) -> str: ...

VERSION = 8


def metadata_dict(files: list[dict], topics: Iterable[tuple[TopicInfo, int]]) -> dict:
    """Metadata mapping; ``files`` entries: {'path', 'start' [ns], 'end' [ns], 'count'}."""
    nonempty = [f for f in files if f['count'] > 0]
    start = min((f['start'] for f in nonempty), default=0)
    end = max((f['end'] for f in nonempty), default=0)
    count = sum(f['count'] for f in files)
    return {'rosbag2_bagfile_information': {
        'version': VERSION,
        'storage_identifier': 'mcap',
        'relative_file_paths': [f['path'] for f in files],
        'duration': {'nanoseconds': max(0, end - start)},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': count,
        'topics_with_message_count': [
            {'topic_metadata': {'name': t.name, 'type': t.msgtype, 'serialization_format': 'cdr',
                                'offered_qos_profiles': t.qos_yaml,
                                'type_description_hash': t.rihs01},
             'message_count': int(n)}
            for t, n in topics],
        'compression_format': '',
        'compression_mode': '',
        'files': [{'path': f['path'],
                   'starting_time': {'nanoseconds_since_epoch': f['start'] if f['count'] else 0},
                   'duration': {'nanoseconds': max(0, f['end'] - f['start']) if f['count'] else 0},
                   'message_count': f['count']} for f in files],
        'custom_data': {'writer': 'nao_logger'},
        'ros_distro': 'jazzy',
    }}


def segment_metadata(name: str, t_min: int, t_max: int, count: int) -> str:
    """The rosbag2 metadata record embedded in one segment file (informative; metadata.yaml is authoritative)."""
    return yaml.dump({'version': VERSION, 'storage_identifier': 'mcap', 'relative_file_paths': [name],
                      'starting_time': {'nanoseconds_since_epoch': t_min if count else 0},
                      'duration': {'nanoseconds': max(0, t_max - t_min) if count else 0},
                      'message_count': count, 'ros_distro': 'jazzy'},
                     Dumper=_Dumper, default_flow_style=False).strip()


def write_metadata(bag_dir: Path, files: list[dict], topics: Iterable[tuple[TopicInfo, int]]) -> Path:
    """Write ``bag_dir/metadata.yaml`` atomically; returns its path."""
    text = yaml.dump(metadata_dict(files, topics), Dumper=_Dumper, default_flow_style=False, sort_keys=True)
    path = Path(bag_dir) / 'metadata.yaml'
    tmp = path.with_suffix('.yaml.tmp')
    tmp.write_text(text, encoding='utf-8')
    os.replace(tmp, path)
    return path
