"""LoLA socket framing: exact 896-byte reads, short reads, closed peers, no socket, garbage."""
from __future__ import annotations

import socket
import threading

import msgpack
import pytest

from nao_sim_bridge.lola.link import (ActuatorReader, LinkClosed, LinkError, LinkTimeout,
                                      LolaClient)
from nao_sim_bridge.lola.protocol import ProtocolError


def _server(path, script):
    srv = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    srv.bind(str(path))
    srv.listen(1)

    def run():
        conn, _ = srv.accept()
        try:
            script(conn)
        finally:
            conn.close()
            srv.close()
    th = threading.Thread(target=run, daemon=True)
    th.start()
    return th


def test_reads_exactly_896_bytes_from_pieces(tmp_path):
    path = tmp_path / 's'
    packet = bytes(range(256)) * 3 + bytes(128)

    def script(conn):
        for i in range(0, 896, 100):        # the robot's map arrives in pieces
            conn.sendall(packet[i:i + 100])
        conn.sendall(b'\x01' * 896)
        conn.recv(10)
    th = _server(path, script)
    c = LolaClient(str(path), timeout_s=2.0)
    c.connect()
    assert c.read_sensors() == packet
    assert c.read_sensors() == b'\x01' * 896
    c.send(b'x')
    th.join(2.0)
    c.close()


def test_short_read_then_close_is_link_closed(tmp_path):
    path = tmp_path / 's'
    th = _server(path, lambda conn: conn.sendall(b'\x80' * 300))
    c = LolaClient(str(path), timeout_s=2.0)
    c.connect()
    with pytest.raises(LinkClosed, match='after 300 of 896 bytes'):
        c.read_sensors()
    assert not c.connected
    th.join(2.0)


def test_silent_peer_is_a_timeout(tmp_path):
    path = tmp_path / 's'
    ev = threading.Event()
    th = _server(path, lambda conn: ev.wait(2.0))
    c = LolaClient(str(path), timeout_s=0.2)
    c.connect()
    with pytest.raises(LinkTimeout, match='got 0 of 896 bytes within 0.2 s'):
        c.read_sensors()
    ev.set()
    th.join(2.0)
    c.close()


def test_no_socket_is_a_clear_error(tmp_path):
    with pytest.raises(LinkError, match='no LoLA socket at'):
        LolaClient(str(tmp_path / 'missing')).connect()


def test_actuator_reader_objects_and_garbage():
    a, b = socket.socketpair()
    try:
        r = ActuatorReader()
        msg = msgpack.packb({'Position': [0.0] * 25})
        a.sendall(msg[:10])
        assert r.read(b, 0.05) is None             # half a map: nothing yet
        a.sendall(msg[10:] + msgpack.packb({'Sonar': [True, False]}))
        assert r.read(b, 1.0) == {'Position': [0.0] * 25}
        assert r.read(b, 1.0) == {'Sonar': [True, False]}
        a.sendall(b'\xc1\xc1\xc1')
        with pytest.raises(ProtocolError, match='not msgpack'):
            r.read(b, 1.0)
        a.close()
        with pytest.raises(LinkClosed):
            ActuatorReader().read(b, 1.0)
    finally:
        b.close()
