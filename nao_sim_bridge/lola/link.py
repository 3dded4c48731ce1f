"""The LoLA unix stream socket, client side (the bridge) and the framing both sides share.

Sensor packets have a fixed size (896 bytes) and are read as exactly that many bytes. Actuator
packets have no fixed size on the wire (a client may omit keys), so the robot side reads them
with a streaming msgpack unpacker (:class:`ActuatorReader`).

Errors are :class:`LinkError` subclasses with a text that says what happened: the peer closed
(:class:`LinkClosed`, also for a packet cut short), nothing arrived in time
(:class:`LinkTimeout`), or the bytes are not a packet (:class:`ProtocolError` from
:mod:`nao_sim_bridge.lola.protocol`).
"""
from __future__ import annotations

import os
import socket
import time
from typing import Any

import msgpack

from nao_sim_bridge.lola.protocol import SENSOR_PACKET_BYTES, ProtocolError


class LinkError(ConnectionError):
    """The LoLA connection failed (the text says how)."""


class LinkClosed(LinkError):
    """The peer closed the socket (possibly in the middle of a packet)."""


class LinkTimeout(LinkError):
    """Nothing (or not a whole packet) arrived within the timeout."""


def recv_exact(sock: socket.socket, n: int, timeout_s: float) -> bytes:
    """Read exactly ``n`` bytes within ``timeout_s`` [s] (wall) or raise LinkClosed/LinkTimeout."""
    buf = bytearray()
    deadline = time.monotonic() + timeout_s
    while len(buf) < n:
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            raise LinkTimeout(f'got {len(buf)} of {n} bytes within {timeout_s:g} s')
        sock.settimeout(remaining)
        try:
            chunk = sock.recv(n - len(buf))
        except socket.timeout:
            raise LinkTimeout(f'got {len(buf)} of {n} bytes within {timeout_s:g} s') from None
        except OSError as exc:
            raise LinkClosed(f'socket error after {len(buf)} of {n} bytes: {exc}') from None
        if not chunk:
            raise LinkClosed(f'peer closed the socket after {len(buf)} of {n} bytes'
                             if buf else 'peer closed the socket')
        buf += chunk
    return bytes(buf)


class LolaClient:
    """Client end of the LoLA socket: :meth:`read_sensors` (896 bytes), :meth:`send`."""

    def __init__(self, path: str, timeout_s: float = 1.0) -> None:
        self.path = path
        self.timeout_s = float(timeout_s)
        self._sock: socket.socket | None = None

    @property
    def connected(self) -> bool:
        return self._sock is not None

    def connect(self) -> None:
        """Connect (LinkError with the reason if there is no LoLA at ``path``)."""
        self.close()
        if not os.path.exists(self.path):
            raise LinkError(f'no LoLA socket at {self.path} (is LoLA / fake_lola running?)')
        sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        try:
            sock.settimeout(self.timeout_s)
            sock.connect(self.path)
        except OSError as exc:
            sock.close()
            raise LinkError(f'cannot connect to {self.path}: {exc}') from None
        self._sock = sock

    def read_sensors(self) -> bytes:
        """One whole sensor packet (exactly 896 bytes)."""
        if self._sock is None:
            raise LinkClosed('not connected')
        try:
            return recv_exact(self._sock, SENSOR_PACKET_BYTES, self.timeout_s)
        except LinkClosed:
            self.close()
            raise

    def send(self, packet: bytes) -> None:
        if self._sock is None:
            raise LinkClosed('not connected')
        try:
            self._sock.settimeout(self.timeout_s)
            self._sock.sendall(packet)
        except OSError as exc:
            self.close()
            raise LinkClosed(f'send failed: {exc}') from None

    def close(self) -> None:
        if self._sock is not None:
            try:
                self._sock.close()
            finally:
                self._sock = None


class ActuatorReader:
    """Robot side: msgpack objects out of a byte stream (one actuator map per object).

    ``read(sock, timeout_s)`` returns the next object, or None when nothing whole arrived in
    time; LinkClosed when the peer closed; ProtocolError when the bytes are not msgpack (a
    stream cannot be resynchronised after that: the caller drops the connection)."""

    def __init__(self) -> None:
        self._unpacker = msgpack.Unpacker(raw=False, max_buffer_size=1 << 20)

    def _next(self) -> Any:
        try:
            return next(self._unpacker)
        except StopIteration:
            return None
        except Exception as exc:  # noqa: BLE001 - msgpack's errors for garbage
            raise ProtocolError(f'actuator stream is not msgpack ({type(exc).__name__}: '
                                f'{exc})') from None

    def read(self, sock: socket.socket, timeout_s: float) -> Any:
        obj = self._next()
        if obj is not None:
            return obj
        deadline = time.monotonic() + timeout_s
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return None
            sock.settimeout(remaining)
            try:
                chunk = sock.recv(65536)
            except socket.timeout:
                return None
            except OSError as exc:
                raise LinkClosed(f'socket error: {exc}') from None
            if not chunk:
                raise LinkClosed('client closed the socket')
            self._unpacker.feed(chunk)
            obj = self._next()
            if obj is not None:
                return obj
