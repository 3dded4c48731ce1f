"""McapFile (nao_logger.mcap_file): the file on disk is a complete MCAP after every flush."""
from __future__ import annotations

import pytest
from mcap.reader import make_reader

from nao_logger.mcap_file import McapFile
from nao_logger.synthetic import TS


def test_file_is_complete_after_every_flush(tmp_path):
    """What a SIGKILL between two writes leaves: a complete file holding every flushed chunk."""
    f = McapFile(tmp_path / 'a.mcap')
    sid = f.add_schema('std_msgs/msg/Float64', 'ros2msg', b'float64 data')
    cid = f.add_channel('/x', 'cdr', sid, {'offered_qos_profiles': '[]', 'topic_type_hash': 'RIHS01_x'})
    for k in range(5):
        f.add_message(cid, 1000 + k, bytes(TS.serialize_cdr(F64(k), 'std_msgs/msg/Float64')))
        f.flush()
        snapshot = tmp_path / f'snap{k}.mcap'
        snapshot.write_bytes((tmp_path / 'a.mcap').read_bytes())    # the file as a crash would leave it
        with open(snapshot, 'rb') as stream:
            reader = make_reader(stream)
            assert reader.get_summary().statistics.message_count == k + 1
            assert [m.log_time for _s, _c, m in reader.iter_messages()] == [1000 + i for i in range(k + 1)]
    f.add_message(cid, 2000, bytes(TS.serialize_cdr(F64(9), 'std_msgs/msg/Float64')))   # open chunk: not on disk
    with open(tmp_path / 'a.mcap', 'rb') as stream:
        assert make_reader(stream).get_summary().statistics.message_count == 5
    f.close()


def F64(x):
    return TS.types['std_msgs/msg/Float64'](data=float(x))


def test_failed_chunk_write_restores_the_previous_tail(tmp_path, monkeypatch):
    """Disk full in the middle of a chunk write: the file is cut back to the chunks before (readable)."""
    import errno
    import os
    from mcap.reader import make_reader
    from nao_logger import mcap_file as M
    f = M.McapFile(tmp_path / 'x.mcap', chunk_size=1 << 20, compress=False)
    sid = f.add_schema('std_msgs/msg/String', 'ros2msg', b'string data')
    cid = f.add_channel('/s', 'cdr', sid, {})
    for i in range(5):
        f.add_message(cid, i, b'a' * 100)
    f.flush()
    good_size = os.path.getsize(tmp_path / 'x.mcap')
    real = os.pwrite
    calls = []

    def partial_then_full(fd, data, offset):
        calls.append(len(data))
        if len(calls) == 1:
            return real(fd, bytes(data[:50]), offset)          # part of the new chunk lands on the old tail
        if len(calls) == 2:
            raise OSError(errno.ENOSPC, 'No space left on device')
        return real(fd, data, offset)                          # restoring the old tail needs no new space
    for i in range(5, 10):
        f.add_message(cid, i, b'b' * 100)
    monkeypatch.setattr(M.os, 'pwrite', partial_then_full)
    with pytest.raises(OSError):
        f.flush()
    monkeypatch.setattr(M.os, 'pwrite', real)
    assert f.pending == 5 and f.message_count == 5
    f.abort()
    assert os.path.getsize(tmp_path / 'x.mcap') == good_size
    with open(tmp_path / 'x.mcap', 'rb') as stream:
        assert [m.log_time for _, _, m in make_reader(stream).iter_messages()] == [0, 1, 2, 3, 4]
