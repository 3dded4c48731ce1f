"""nao_bag repair (reindex): metadata rebuilt from the files present, truncated files salvaged chunk by chunk."""
from __future__ import annotations

import pytest
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader

from nao_logger.bag_cli import main
from nao_logger.repair import RepairError, repair
from nao_logger.synthetic import TS, write_bag


def _count(bag):
    with AnyReader([bag]) as r:
        return sum(1 for _ in r.messages())


def test_rebuild_lost_metadata_and_set_corrupt_aside(tmp_path, capsys):
    F = TS.types['std_msgs/msg/Float64']
    bag = write_bag(tmp_path, [('/x', 'std_msgs/msg/Float64', i, F(data=float(i))) for i in range(30)])
    second = write_bag(tmp_path / 'other', [('/y', 'std_msgs/msg/Float64', 100 + i, F(data=1.0)) for i in range(5)])
    (next(second.glob('*.mcap'))).rename(bag / f'{bag.name}_1.mcap')
    (bag / f'{bag.name}_2.mcap').write_bytes(b'\x89MCAP0\r\n garbage')
    (bag / 'metadata.yaml').unlink()
    assert main(['repair', str(bag)]) == 0
    assert '2 files, 35 messages' in capsys.readouterr().out
    assert _count(bag) == 35
    assert (bag / f'{bag.name}_2.mcap.corrupt').exists()
    with AnyReader([bag]) as r:
        assert {c.topic: c.msgcount for c in r.connections} == {'/x': 30, '/y': 5}
        assert r.duration == 104 - 0 + 1


def test_nothing_readable(tmp_path):
    with pytest.raises(RepairError, match='not a directory'):
        repair(tmp_path / 'missing')
    (tmp_path / 'b').mkdir()
    with pytest.raises(RepairError, match='no readable MCAP'):
        repair(tmp_path / 'b')


def test_truncated_file_keeps_every_complete_chunk_and_type_hashes(tmp_path, capsys):
    """A file cut inside its last chunk (the writer killed during a write): every earlier chunk comes back."""
    F = TS.types['std_msgs/msg/Float64']
    bag = write_bag(tmp_path, [('/x', 'std_msgs/msg/Float64', 10**9 + i * 10**7, F(data=float(i)))
                               for i in range(300)], chunk_size_kb=1)      # ~1 KiB chunks: 300 msgs in many
    path = next(bag.glob('*.mcap'))
    size = path.stat().st_size
    data = path.read_bytes()
    with open(path, 'rb') as stream:
        chunks = make_reader(stream).get_summary().chunk_indexes
    assert len(chunks) > 10
    path.write_bytes(data[:chunks[-1].chunk_start_offset + 30])      # cut 30 bytes into the last chunk
    (bag / 'metadata.yaml').unlink()
    assert main(['repair', str(bag)]) == 0
    out = capsys.readouterr().out
    assert 'salvaged' in out
    n = _count(bag)
    assert 250 < n < 300 and path.stat().st_size < size
    with AnyReader([bag]) as r:
        got = [r.deserialize(raw, c.msgtype).data for c, _t, raw in r.messages()]
        assert got == [float(i) for i in range(n)]                      # a gap-free prefix, in order
        (conn,) = r.connections
        assert conn.digest == TS.hash_rihs01('std_msgs/msg/Float64')    # the type hash is kept, not blanked
    assert (bag / (path.name + '.truncated')).exists()
    meta = (bag / 'metadata.yaml').read_text()
    assert f'message_count: {n}' in meta and TS.hash_rihs01('std_msgs/msg/Float64') in meta
