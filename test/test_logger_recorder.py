"""Recorder core (no ROS graph): round trip of every graph message type, segments, crash and error behaviour."""
from __future__ import annotations

import errno
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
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
    assert 'storage_identifier: mcap' in meta and 'version: 9' in meta and 'message_count: 15' in meta


def test_one_file_flushed_every_period_and_chunks_are_zstd(tmp_path):
    rec = R.Recorder(tmp_path, flush_period_s=0.05)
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
    assert stats.written == 40 and stats.dropped == 0 and len(files) == stats.files == 1     # no split by default
    assert files[0].name == f'{bag.name}_0.mcap'
    with open(files[0], 'rb') as stream:
        chunks = list(make_reader(stream).get_summary().chunk_indexes)
    assert len(chunks) >= 4 and all(c.compression == 'zstd' for c in chunks)          # one chunk per flush
    values = [TS.deserialize_cdr(raw, 'std_msgs/msg/Float64').data for _, _, _, raw, _ in _read_all(bag)]
    assert values == [float(i) for i in range(40)]


def test_abandoned_recorder_leaves_a_readable_bag(tmp_path):
    """What a SIGKILL leaves: every flushed chunk readable without repair, metadata.yaml up to date."""
    rec = R.Recorder(tmp_path, flush_period_s=0.05)
    tid = rec.add_topic('/x', 'std_msgs/msg/Float64')
    bag = rec.start()
    F = TS.types['std_msgs/msg/Float64']
    for i in range(20):
        rec.push(tid, i, serialize(F(data=float(i)), 'std_msgs/msg/Float64'))
    rec.flush()
    time.sleep(0.15)       # flushed by the worker
    # simulate the kill: the worker stops, the message after the flush stays in memory
    rec._stop_worker = True
    rec._worker.join(2)
    rec._recording = False
    assert len(_read_all(bag)) == 20
    assert 'message_count: 20' in (bag / 'metadata.yaml').read_text()
    report = repair(bag)
    assert report.messages == 20 and not report.salvaged


def test_write_error_keeps_bag_readable_and_recorder_alive(tmp_path, monkeypatch):
    errors = []
    rec = R.Recorder(tmp_path, flush_period_s=0.05, on_error=errors.append)
    rec.ERROR_BACKOFF_S = 0.2
    tid = rec.add_topic('/x', 'std_msgs/msg/Float64')
    bag = rec.start()
    F = TS.types['std_msgs/msg/Float64']
    data = serialize(F(data=1.0), 'std_msgs/msg/Float64')
    for i in range(5):
        rec.push(tid, i, data)
    rec.flush()
    time.sleep(0.15)
    real_write = R._File.write

    def disk_full(self, *a):
        raise OSError(errno.ENOSPC, 'No space left on device')
    monkeypatch.setattr(R._File, 'write', disk_full)
    for i in range(5, 10):
        rec.push(tid, i, data)
    rec.flush()
    time.sleep(0.1)
    assert len(errors) == 1 and 'No space left' in errors[0]   # one log line, not one per message
    assert len(_read_all(bag)) == 5                      # what was flushed stays readable
    monkeypatch.setattr(R._File, 'write', real_write)     # disk space back: recording continues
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
    assert rec.split() == first                 # split = next file of the same bag (rosbag2)
    rec.close()
    with pytest.raises(R.RecorderError, match='not recording'):
        rec.stop()


def test_split_by_bag_time_and_size_make_files_of_one_bag(tmp_path):
    rec = R.Recorder(tmp_path, max_bag_duration_s=0.1)
    tid = rec.add_topic('/x', 'std_msgs/msg/Int8')
    bag = rec.start()
    I8 = TS.types['std_msgs/msg/Int8']
    for i in range(30):                                      # 0.29 s of bag time
        rec.push(tid, i * 10_000_000, serialize(I8(data=i % 100), 'std_msgs/msg/Int8'))
    rec.stop()
    rec.close()
    assert [p.name for p in tmp_path.iterdir()] == [bag.name]
    files = sorted(bag.glob('*.mcap'))
    assert len(files) == 3            # rosbag2's rule: split when t - file start > 0.1 s: [0, 0.1], [0.11, 0.21], ...

    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert [f['message_count'] for f in meta['files']] == [11, 11, 8]
    assert meta['relative_file_paths'] == [f.name for f in files]
    assert len(_read_all(bag)) == 30
    rec = R.Recorder(tmp_path / 'size', max_bag_size_mb=0.002, chunk_size_kb=1)
    tid = rec.add_topic('/x', 'std_msgs/msg/Float64MultiArray')
    bag = rec.start()
    A = TS.types['std_msgs/msg/Float64MultiArray']
    L = TS.types['std_msgs/msg/MultiArrayLayout']
    rng = np.random.default_rng(1)
    for i in range(40):                                      # 40 x ~850 bytes that zstd cannot shrink
        rec.push(tid, i, serialize(A(layout=L(dim=[], data_offset=0), data=rng.normal(size=100)),
                                   'std_msgs/msg/Float64MultiArray'))
    rec.stop()
    rec.close()
    assert len(list(bag.glob('*.mcap'))) >= 5 and len(_read_all(bag)) == 40


def test_bag_name_is_utc_timestamp():
    import datetime as dt
    name = R.bag_name(dt.datetime(2026, 12, 13, 14, 7, 20, 123456, tzinfo=dt.timezone.utc))
    assert name == 'nao_20261213T140720_123Z'


class _FullDisk:
    """Stand-in for a full filesystem where mounting a small tmpfs is not permitted: while ``full``,
    ``pwrite`` of the MCAP writer stores at most 100 bytes and then raises ENOSPC (as a real full disk)."""

    def __init__(self, monkeypatch) -> None:
        import os
        self.full = False
        self._pwrite = os.pwrite

        def pwrite(fd, data, offset):
            if not self.full:
                return self._pwrite(fd, data, offset)
            if len(data) > 100 and not getattr(self, '_partial', False):
                self._partial = True
                return self._pwrite(fd, bytes(data[:100]), offset)
            self._partial = False
            raise OSError(errno.ENOSPC, 'No space left on device')
        monkeypatch.setattr(R.McapFile.__init__.__globals__['os'], 'pwrite', pwrite)


@pytest.fixture
def small_disk(tmp_path, monkeypatch):
    """(directory, fill(), free()) of a 1 MiB filesystem: a real tmpfs if it can be mounted, else _FullDisk."""
    from nao_logger import testing as T
    root = tmp_path / 'fs'
    if T.mount_small_filesystem(root, 1024):
        state = {}

        def fill():
            state['ballast'] = T.fill_filesystem(root)

        def free():
            state.pop('ballast').unlink()
        yield root, fill, free
        T.unmount(root)
        return
    fake = _FullDisk(monkeypatch)
    yield root, lambda: setattr(fake, 'full', True), lambda: setattr(fake, 'full', False)


def _strings(n: int, offset: int = 0) -> list[bytes]:
    S = TS.types['std_msgs/msg/String']
    return [serialize(S(data=f'{offset + i:06d}' + 'x' * 900), 'std_msgs/msg/String') for i in range(n)]


def _numbers(bag: Path) -> list[int]:
    return [int(TS.deserialize_cdr(raw, 'std_msgs/msg/String').data[:6]) for _, _, _, raw, _ in _read_all(bag)]


def _wait(cond, timeout_s=5.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while not cond() and time.monotonic() < deadline:
        time.sleep(0.01)
    return cond()


def test_full_disk_mid_recording_one_line_per_episode_and_recording_resumes(small_disk):
    root, fill, free = small_disk
    errors, infos = [], []
    rec = R.Recorder(root, flush_period_s=0.05, compress=False, chunk_size_kb=4,
                     on_error=errors.append, on_info=infos.append)
    rec.ERROR_BACKOFF_S = 0.1
    tid = rec.add_topic('/s', 'std_msgs/msg/String')
    bag = rec.start()
    for i, data in enumerate(_strings(40)):
        rec.push(tid, i, data)
    assert rec.flush() and _wait(lambda: rec.stats.written == 40)
    time.sleep(0.1)                                        # the last chunk flushed
    fill()
    for i, data in enumerate(_strings(300, 40)):           # ~280 KB while the disk is full
        rec.push(tid, 40 + i, data)
        if i % 50 == 0:
            time.sleep(0.05)
    assert rec.flush() and _wait(lambda: rec.failing)
    time.sleep(0.3)                                        # several retries while still full
    assert rec._worker.is_alive()
    assert len(errors) == 1 and 'No space left' in errors[0]   # one line for the whole episode
    assert rec.stats.lost_on_error > 0 and rec.stats.error_episodes == 1
    assert _numbers(bag)[:40] == list(range(40))           # what was on disk before stays readable
    free()
    for i, data in enumerate(_strings(30, 1000)):
        rec.push(tid, 1000 + i, data)
        time.sleep(0.005)
    assert _wait(lambda: not rec.failing), errors
    stats = rec.stop()
    rec.close()
    assert len(errors) == 1 and any('writing again' in m for m in infos), infos
    got = _numbers(bag)
    assert got[:40] == list(range(40)) and got[-30:] == list(range(1000, 1030))   # recording resumed
    assert stats.written == len(got) and stats.written + stats.lost_on_error == 370
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['message_count'] == len(got)


def test_queue_is_bounded_in_bytes_and_drops_are_counted(tmp_path):
    rec = R.Recorder(tmp_path, max_queue_mb=0.1)
    tid = rec.add_topic('/s', 'std_msgs/msg/String')
    rec.start()
    data = _strings(1)[0]                                  # 912 bytes
    with rec._lock:                                        # the writer is stuck (slow disk)
        for i in range(2000):
            rec.push(tid, i, data)
        assert rec.queue_bytes <= 100_000 and rec.queue_messages == 100_000 // len(data)
        assert rec.stats.dropped == 2000 - rec.queue_messages
    assert rec.flush() and rec.queue_bytes == 0
    stats = rec.stop()
    rec.close()
    assert stats.written == 2000 - stats.dropped


def test_writer_thread_survives_unexpected_errors(tmp_path, monkeypatch):
    errors = []
    rec = R.Recorder(tmp_path, flush_period_s=0.05, on_error=errors.append)
    rec.ERROR_BACKOFF_S = 0.05
    tid = rec.add_topic('/s', 'std_msgs/msg/String')
    bag = rec.start()
    real = R._File.write
    monkeypatch.setattr(R._File, 'write', lambda self, *a: (_ for _ in ()).throw(ValueError('bad state')))
    rec.push(tid, 0, _strings(1)[0])
    assert _wait(lambda: rec.failing)
    assert rec._worker.is_alive() and 'ValueError' in errors[0]
    monkeypatch.setattr(R._File, 'write', real)
    time.sleep(0.1)
    for i, data in enumerate(_strings(5, 1)):
        rec.push(tid, 1 + i, data)
    assert _wait(lambda: not rec.failing)
    rec.stop()
    rec.close()
    assert _numbers(bag) == [1, 2, 3, 4, 5]
