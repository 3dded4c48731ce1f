"""nao_bag merge: a segmented bag becomes one MCAP file with identical messages, hashes and QoS."""
from __future__ import annotations

import time

from mcap.reader import make_reader
from rosbags.highlevel import AnyReader

from nao_logger.bag_cli import main
from nao_logger.recorder import Recorder
from nao_logger.synthetic import TS, serialize


def test_merge_segments(tmp_path, capsys):
    rec = Recorder(tmp_path / 'bags', max_bag_duration_s=5e-6)     # bag time 0..29 us: several files
    a = rec.add_topic('/a', 'std_msgs/msg/Float64')
    b = rec.add_topic('/b', 'std_msgs/msg/Int8')
    bag = rec.start()
    for i in range(30):
        rec.push(a, i * 1000, serialize(TS.types['std_msgs/msg/Float64'](data=float(i)), 'std_msgs/msg/Float64'))
        rec.push(b, i * 1000 + 1, serialize(TS.types['std_msgs/msg/Int8'](data=i), 'std_msgs/msg/Int8'))
    rec.stop()
    rec.close()
    assert len(list(bag.glob('*.mcap'))) >= 3
    out = tmp_path / 'single'
    assert main(['merge', str(bag), '-o', str(out)]) == 0
    assert '60 messages' in capsys.readouterr().out
    (mcap,) = out.glob('*.mcap')
    with open(mcap, 'rb') as stream:
        msgs = [(c.topic, m.log_time) for _, c, m in make_reader(stream).iter_messages()]
    assert len(msgs) == 60 and msgs[:2] == [('/a', 0), ('/b', 1)]

    def content(path):
        with AnyReader([path]) as r:
            return [(c.topic, c.digest, t, bytes(raw)) for c, t, raw in r.messages()]
    assert content(out) == content(bag)
    assert main(['merge', str(bag), '-o', str(out)]) == 2          # never overwrites
    assert 'exists already' in capsys.readouterr().err
