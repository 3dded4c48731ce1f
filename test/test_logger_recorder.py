"""Recorder core (no ROS graph): round trip of every graph message type, segments, crash and error behaviour."""
from __future__ import annotations

import errno
import time
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from rclpy.serialization import deserialize_message
from rosbags.highlevel import AnyReader

from nao_walk.interfaces.records import LipmRecord
from nao_logger import recorder as R
from nao_logger.logger_node import message_class
from nao_logger.repair import repair
from nao_logger.synthetic import TS, sample_messages, serialize, write_bag


def _read_all(bag: Path):
    with AnyReader([bag]) as reader:
        return [(c.topic, c.msgtype, t, bytes(raw), c.digest) for c, t, raw in reader.messages()]


def test_round_trip_every_graph_type(tmp_path):
    samples = sample_messages(1.25)
    assert len(samples) == 15
    msgs = [(topic, mt, 1_250_000_000 + i, m) for i, (topic, (mt, m)) in enumerate(samples.items())]
    bag = write_bag(tmp_path, msgs)
    got = _read_all(bag)
    assert [g[0] for g in got] == list(samples)
    for topic, msgtype, t_ns, raw, digest in got:
        assert digest == TS.hash_rihs01(msgtype)
        assert raw == serialize(samples[topic][1], msgtype)
        ros_msg = deserialize_message(raw, message_class(msgtype))   # rclpy reads our bytes
        assert type(ros_msg).__name__ == msgtype.split('/')[-1]
    js = deserialize_message(got[1][3], message_class('sensor_msgs/msg/JointState'))
    assert list(js.name) == ['LKneePitch', 'RKneePitch']
    assert js.position.tolist() == pytest.approx([0.5, 0.6])
    assert js.header.stamp.sec == 1 and js.header.stamp.nanosec == 250_000_000
    lipm = deserialize_message(got[-2][3], message_class('sensor_msgs/msg/JointState'))
    assert list(lipm.name) == list(LipmRecord.names())
    assert lipm.position.tolist() == list(np.arange(float(len(LipmRecord.names()))))
    # the mcap reader (independent implementation) sees the same messages and schemas
    names = []
    for path in sorted(bag.glob('*.mcap')):
        with open(path, 'rb') as stream:
            for schema, channel, message in make_reader(stream).iter_messages():
                names.append((channel.topic, schema.name, schema.encoding, message.log_time))
    assert [n[0] for n in names] == list(samples)
    assert all(n[2] == 'ros2msg' for n in names)
    assert names[3][1] == 'trajectory_msgs/msg/JointTrajectory' and names[3][3] == 1_250_000_003
    meta = (bag / 'metadata.yaml').read_text()
    assert 'storage_identifier: mcap' in meta and 'version: 8' in meta and 'message_count: 15' in meta


def test_segments_rotate_and_chunks_are_zstd(tmp_path):
    rec = R.Recorder(tmp_path, segment_duration_s=0.05)
    tid = rec.add_topic('/x', 'std_msgs/msg/Float64')
    bag = rec.start()
    F = TS.types['std_msgs/msg/Float64']
    for i in range(40):
        rec.push(tid, i * 10_000_000, serialize(F(data=float(i)), 'std_msgs/msg/Float64'))
        if i % 10 == 9:
            rec.flush()
            time.sleep(0.08)
    stats = rec.stop()
    rec.close()
    files = sorted(bag.glob('*.mcap'))
    assert stats.written == 40 and stats.dropped == 0 and len(files) == stats.files >= 4
    assert files[0].name == f'{bag.name}_0.mcap'
    with open(files[0], 'rb') as stream:
        chunks = list(make_reader(stream).get_summary().chunk_indexes)
    assert chunks and all(c.compression == 'zstd' for c in chunks)
    values = [TS.deserialize_cdr(raw, 'std_msgs/msg/Float64').data for _, _, _, raw, _ in _read_all(bag)]
    assert values == [float(i) for i in range(40)]


def test_abandoned_recorder_keeps_closed_segments(tmp_path):
    """What a SIGKILL leaves: closed segments listed in metadata.yaml, the open one in a hidden dir."""
    rec = R.Recorder(tmp_path, segment_duration_s=0.05)
    tid = rec.add_topic('/x', 'std_msgs/msg/Float64')
    bag = rec.start()
    F = TS.types['std_msgs/msg/Float64']
    for i in range(20):
        rec.push(tid, i, serialize(F(data=float(i)), 'std_msgs/msg/Float64'))
    rec.flush()
    time.sleep(0.15)       # first segment closed by the worker
    rec.push(tid, 20, serialize(F(data=20.0), 'std_msgs/msg/Float64'))
    rec.flush()
    # simulate the kill: no stop(), the writer of segment 1 never closes
    rec._stop_worker = True
    rec._worker.join(2)
    assert len(_read_all(bag)) == 20
    assert list(bag.glob('.open_*'))
    report = repair(bag)
    assert report.messages == 20 and report.removed_open and not list(bag.glob('.open_*'))
    assert len(_read_all(bag)) == 20


def test_write_error_keeps_bag_readable_and_recorder_alive(tmp_path, monkeypatch):
    errors = []
    rec = R.Recorder(tmp_path, segment_duration_s=0.05, on_error=errors.append)
    rec.ERROR_BACKOFF_S = 0.2
    tid = rec.add_topic('/x', 'std_msgs/msg/Float64')
    bag = rec.start()
    F = TS.types['std_msgs/msg/Float64']
    data = serialize(F(data=1.0), 'std_msgs/msg/Float64')
    for i in range(5):
        rec.push(tid, i, data)
    rec.flush()
    time.sleep(0.15)
    real_write = R._Segment.write

    def disk_full(self, *a):
        raise OSError(errno.ENOSPC, 'No space left on device')
    monkeypatch.setattr(R._Segment, 'write', disk_full)
    for i in range(5, 10):
        rec.push(tid, i, data)
    rec.flush()
    time.sleep(0.1)
    assert len(errors) == 1 and 'No space left' in errors[0]   # one log line, not one per message
    assert len(_read_all(bag)) == 5                      # what was closed stays readable
    monkeypatch.setattr(R._Segment, 'write', real_write)  # disk space back: recording continues
    time.sleep(0.25)                                      # after the back-off
    for i in range(10, 13):
        rec.push(tid, i, data)
    stats = rec.stop()
    rec.close()
    assert stats.written == 8 and stats.lost_on_error == 5
    assert [t for _, _, t, _, _ in _read_all(bag)] == [0, 1, 2, 3, 4, 10, 11, 12]


def test_unwritable_output_dir_is_a_clear_error(tmp_path):
    blocker = tmp_path / 'file'
    blocker.write_text('x')
    rec = R.Recorder(blocker / 'bags')
    with pytest.raises(R.RecorderError, match='cannot create output_dir'):
        rec.start()
    assert not rec.recording
    rec.close()


def test_unknown_type_and_double_start(tmp_path):
    rec = R.Recorder(tmp_path)
    with pytest.raises(R.RecorderError, match='not in the Jazzy typestore'):
        rec.add_topic('/x', 'nao_msgs/msg/Nothing')
    assert rec.add_topic('/y', 'std_msgs/msg/Int8') == rec.add_topic('/y', 'std_msgs/msg/Int8') == 0
    rec.start()
    with pytest.raises(R.RecorderError, match='already recording'):
        rec.start()
    first = rec.bag_path
    second = rec.split()
    assert second != first and second.parent == first.parent
    rec.close()
    with pytest.raises(R.RecorderError, match='not recording'):
        rec.stop()


def test_split_by_duration_creates_new_bag(tmp_path):
    rec = R.Recorder(tmp_path, segment_duration_s=0.02, split_duration_s=0.1)
    tid = rec.add_topic('/x', 'std_msgs/msg/Int8')
    rec.start()
    I8 = TS.types['std_msgs/msg/Int8']
    for i in range(30):
        rec.push(tid, i, serialize(I8(data=i % 100), 'std_msgs/msg/Int8'))
        time.sleep(0.01)
    rec.stop()
    rec.close()
    bags = sorted(p for p in tmp_path.iterdir() if p.is_dir())
    assert len(bags) >= 2
    assert sum(len(_read_all(b)) for b in bags) == 30


def test_bag_name_is_utc_timestamp():
    import datetime as dt
    name = R.bag_name(dt.datetime(2026, 12, 13, 14, 7, 20, 123456, tzinfo=dt.timezone.utc))
    assert name == 'nao_20261213T140720_123Z'
