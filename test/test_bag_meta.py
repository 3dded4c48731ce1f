"""Conformance of metadata.yaml, the embedded ``rosbag2`` record and the channel metadata with rosbag2 Jazzy.

The field lists are rosbag2 ``jazzy``'s: ``rosbag2_storage/yaml.hpp`` (``convert<BagMetadata>::encode``,
``convert<TopicMetadata>``, ``convert<FileInformation>``), ``qos.cpp`` (v9 QoS with policy names from
``rmw_qos_*_policy_to_str``) and ``rosbag2_storage_mcap/src/mcap_storage.cpp`` (``update_metadata``:
record ``rosbag2`` with key ``serialized_metadata``; ``create_topic``: channel keys ``offered_qos_profiles``,
``topic_type_hash``; schema encoding ``ros2msg``; header profile ``ros2``).
"""
from __future__ import annotations

import numpy as np
import yaml
from mcap.reader import make_reader
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime

from nao_logger.recorder import Recorder
from nao_logger.synthetic import TS, serialize

JAZZY_BAG_KEYS = ['version', 'storage_identifier', 'duration', 'starting_time', 'message_count',
                  'topics_with_message_count', 'compression_format', 'compression_mode', 'relative_file_paths',
                  'files', 'custom_data', 'ros_distro']
JAZZY_TOPIC_KEYS = ['name', 'type', 'serialization_format', 'offered_qos_profiles', 'type_description_hash']
JAZZY_FILE_KEYS = ['path', 'starting_time', 'duration', 'message_count']
JAZZY_QOS_KEYS = ['history', 'depth', 'reliability', 'durability', 'deadline', 'lifespan', 'liveliness',
                  'liveliness_lease_duration', 'avoid_ros_namespace_conventions']
RMW_NAMES = {'history': {'system_default', 'keep_last', 'keep_all', 'unknown'},
             'reliability': {'system_default', 'reliable', 'best_effort', 'unknown', 'best_available'},
             'durability': {'system_default', 'transient_local', 'volatile', 'unknown', 'best_available'},
             'liveliness': {'system_default', 'automatic', 'manual_by_topic', 'unknown', 'best_available'}}
INF = QosTime(sec=9223372036, nsec=854775807)


def _bag(tmp_path):
    qos = Qos(history=QosHistory.KEEP_LAST, depth=10, reliability=QosReliability.RELIABLE,
              durability=QosDurability.TRANSIENT_LOCAL, deadline=INF, lifespan=INF,
              liveliness=QosLiveliness.AUTOMATIC, liveliness_lease_duration=INF,
              avoid_ros_namespace_conventions=False)
    rec = Recorder(tmp_path, max_bag_duration_s=0.5)
    a = rec.add_topic('/a', 'std_msgs/msg/Float64', [qos])
    b = rec.add_topic('/b', 'sensor_msgs/msg/JointState')
    bag = rec.start()
    F, J = TS.types['std_msgs/msg/Float64'], TS.types['sensor_msgs/msg/JointState']
    for i in range(10):
        rec.push(a, 5 * 10**9 + i * 10**8, serialize(F(data=float(i)), 'std_msgs/msg/Float64'))
    rec.push(b, 5 * 10**9 + 3 * 10**8, serialize(J(header=TS.types['std_msgs/msg/Header'](
        stamp=TS.types['builtin_interfaces/msg/Time'](sec=5, nanosec=3 * 10**8), frame_id=''),
        name=[], position=np.zeros(0), velocity=np.zeros(0), effort=np.zeros(0)), 'sensor_msgs/msg/JointState'))
    rec.stop()
    rec.close()
    return bag


def _check_bag_metadata(m: dict, files: list[str]) -> None:
    assert list(m) == JAZZY_BAG_KEYS
    assert m['version'] == 9 and m['storage_identifier'] == 'mcap' and m['ros_distro'] == 'jazzy'
    assert m['compression_format'] == '' and m['compression_mode'] == ''
    assert m['starting_time'] == {'nanoseconds_since_epoch': 5 * 10**9}
    assert m['duration'] == {'nanoseconds': 9 * 10**8} and m['message_count'] == 11
    assert m['relative_file_paths'] == files and [f['path'] for f in m['files']] == files
    assert isinstance(m['custom_data'], dict) and all(isinstance(v, str) for v in m['custom_data'].values())
    for f in m['files']:
        assert list(f) == JAZZY_FILE_KEYS
        assert list(f['starting_time']) == ['nanoseconds_since_epoch'] and list(f['duration']) == ['nanoseconds']
    assert sum(f['message_count'] for f in m['files']) == 11 and len(m['files']) == 2
    topics = {t['topic_metadata']['name']: t for t in m['topics_with_message_count']}
    assert {k: t['message_count'] for k, t in topics.items()} == {'/a': 10, '/b': 1}
    for name, t in topics.items():
        tm = t['topic_metadata']
        assert list(t) == ['topic_metadata', 'message_count'] and list(tm) == JAZZY_TOPIC_KEYS
        assert tm['serialization_format'] == 'cdr'
        assert tm['type_description_hash'] == TS.hash_rihs01(tm['type'])          # never blanked
        assert isinstance(tm['offered_qos_profiles'], list)                       # v9: a sequence
    (q,) = topics['/a']['topic_metadata']['offered_qos_profiles']
    assert list(q) == JAZZY_QOS_KEYS
    assert all(q[k] in RMW_NAMES[k] for k in RMW_NAMES)
    assert (q['history'], q['depth'], q['reliability'], q['durability']) == ('keep_last', 10, 'reliable',
                                                                           'transient_local')
    assert q['deadline'] == {'sec': 9223372036, 'nsec': 854775807}


def test_metadata_yaml_has_every_jazzy_field(tmp_path):
    bag = _bag(tmp_path)
    files = sorted(p.name for p in bag.glob('*.mcap'))
    doc = yaml.safe_load((bag / 'metadata.yaml').read_text())
    assert list(doc) == ['rosbag2_bagfile_information']
    _check_bag_metadata(doc['rosbag2_bagfile_information'], files)


def test_embedded_record_channels_and_schemas_as_rosbag2_writes_them(tmp_path):
    bag = _bag(tmp_path)
    files = sorted(p.name for p in bag.glob('*.mcap'))
    with open(bag / files[-1], 'rb') as stream:
        reader = make_reader(stream)
        assert reader.get_header().profile == 'ros2'
        (record,) = [m for m in reader.iter_metadata() if m.name == 'rosbag2']
        summary = reader.get_summary()
    assert list(record.metadata) == ['serialized_metadata']
    # the record of the last file describes the whole bag (as rosbag2 writes it on close)
    _check_bag_metadata(yaml.safe_load(record.metadata['serialized_metadata']), files)
    for channel in summary.channels.values():
        assert sorted(channel.metadata) == ['offered_qos_profiles', 'topic_type_hash']
        schema = summary.schemas[channel.schema_id]
        assert channel.metadata['topic_type_hash'] == TS.hash_rihs01(schema.name)
        assert schema.encoding == 'ros2msg' and channel.message_encoding == 'cdr'
        qos = yaml.safe_load(channel.metadata['offered_qos_profiles'])
        assert isinstance(qos, list) and all(list(q) == JAZZY_QOS_KEYS for q in qos)
