"""fake_lola: framing, pacing and the robot's refusals, seen from a raw socket client."""
from __future__ import annotations

import threading

import msgpack
import numpy as np
import pytest

from nao_sim_bridge.lola import protocol as p
from nao_sim_bridge.lola.fake import FakeLolaServer
from nao_sim_bridge.lola.link import LinkClosed, LolaClient


@pytest.fixture
def server(tmp_path):
    srv = FakeLolaServer(str(tmp_path / 'robocup'), pace='lockstep', answer_timeout_s=0.5,
                         log=lambda *_: None)
    th = threading.Thread(target=srv.serve, kwargs={'accept_timeout_s': 20.0}, daemon=True)
    th.start()
    yield srv
    srv.stop()
    th.join(10.0)
    srv.close()


def test_cycles_move_the_sim_and_refusals_keep_set_points(server):
    c = LolaClient(server.path, timeout_s=5.0)
    c.connect()
    s0 = p.decode_sensors(c.read_sensors())
    assert 20.0 < s0.fsr.sum() < 60.0                  # the standing robot's weight [N]
    q = s0.joint_position.copy()
    i = p.LOLA_JOINTS.index('HeadYaw')
    q_target = q.copy()
    q_target[0] = 0.3                                 # HeadYaw is index 0 in both orders
    for _ in range(60):
        c.send(p.encode_actuators(q_target, np.ones(26)))
        s = p.decode_sensors(c.read_sensors())
    assert s.joint_position[0] == pytest.approx(0.3, abs=0.02)
    assert i == 0
    # malformed maps: rejected and counted, the head stays where it was
    for bad in ({'Position': [0.0] * 24}, {'Postion': [0.0] * 25}, {'Stiffness': 'full'}):
        c.send(msgpack.packb(bad))
        s = p.decode_sensors(c.read_sensors())
    assert server.stats.rejected == 3
    assert any('expected 25 values, got 24' in e for e in server.stats.errors)
    assert s.joint_position[0] == pytest.approx(0.3, abs=0.02)
    # garbage: the fake drops the connection (a stream cannot be resynchronised)
    c.send(b'\xc1' * 40)
    with pytest.raises(LinkClosed):
        for _ in range(3):
            c.read_sensors()
    assert any('dropping the client' in e for e in server.stats.errors)
    # and accepts the next client
    c.connect()
    assert len(c.read_sensors()) == 896
    c.close()
