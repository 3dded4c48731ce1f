"""nao_foxglove as a real process: a WebSocket client (local loopback) subscribes and receives the transforms."""
from __future__ import annotations

import json
import random
import signal
import struct
import time

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from websockets.sync.client import connect

from nao_logger import testing as T
from nao_logger.foxglove_live import frame_transforms


def test_frame_transforms_message():
    import numpy as np
    m = np.eye(4)
    m[:3, 3] = (0.1, 0.2, 0.3)
    msg = frame_transforms(1_500_000_000, [('odom', 'base_link', m)])
    data = msg.encode()                                     # protobuf: strings and doubles verbatim
    assert b'odom' in data and b'base_link' in data
    assert struct.pack('<d', 0.3) in data and struct.pack('<d', 1.0) in data


def _receive(ws, timeout_s):
    try:
        return ws.recv(timeout=timeout_s)
    except TimeoutError:
        return None


def test_websocket_client_subscribes_and_receives_transforms(tmp_path):
    domain = random.randint(1, 100)
    log = tmp_path / 'foxglove.log'
    proc = T.start(T.console_script('nao_foxglove') + ['--ros-args', '-p', 'port:=0'],     # a free port
                   T.ros_env(tmp_path / 'log', domain), log)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node('foxglove_test', context=ctx)
    pub = node.create_publisher(JointState, '/joint_states', QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    try:
        assert T.wait_until(lambda: 'WebSocket server on ws://127.0.0.1:' in log.read_text(), 30.0,
                            step=lambda: time.sleep(0.1)), log.read_text()
        port = int(log.read_text().split('ws://127.0.0.1:')[1].split()[0])
        ws = None
        deadline = time.monotonic() + 30
        while ws is None and time.monotonic() < deadline:
            try:
                ws = connect(f'ws://127.0.0.1:{port}', subprotocols=['foxglove.sdk.v1', 'foxglove.websocket.v1'],
                             open_timeout=2)
            except OSError:
                time.sleep(0.3)
        assert ws is not None, (tmp_path / 'foxglove.log').read_text()
        channels = {}
        while len(channels) < 9:
            msg = _receive(ws, 5)
            assert msg is not None, f'advertised only {sorted(channels)}'
            if isinstance(msg, str):
                op = json.loads(msg)
                if op.get('op') == 'advertise':
                    channels.update({c['topic']: c for c in op['channels']})
        assert {'/tf', '/tf_static', '/robot_description', '/walk/lipm', '/cmd_vel'} <= set(channels)
        ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
            {'id': 1, 'channelId': channels['/tf']['id']},
            {'id': 2, 'channelId': channels['/robot_description']['id']}]}))
        assert T.wait_until(lambda: pub.get_subscription_count() > 0, 20.0)
        got: dict[int, list] = {1: [], 2: []}
        deadline = time.monotonic() + 20
        k = 0
        while time.monotonic() < deadline and (len(got[1]) < 3 or not got[2]):
            js = JointState(name=['LKneePitch'], position=[0.5])
            js.header.stamp.sec, js.header.stamp.nanosec = 10, k * 50_000_000      # 20 Hz of stamps
            pub.publish(js)
            k += 1
            msg = _receive(ws, 0.05)
            if isinstance(msg, bytes) and msg[0] == 0x01:
                sub_id, log_time = struct.unpack_from('<IQ', msg, 1)
                got.setdefault(sub_id, []).append((log_time, msg[13:]))
        ws.close()
    finally:
        T.stop(proc, signal.SIGINT)
        node.destroy_node()
        rclpy.shutdown(context=ctx)
    assert channels['/tf']['schemaName'] == 'foxglove.FrameTransforms'
    assert len(got[1]) >= 3, (tmp_path / 'foxglove.log').read_text()
    log_time, payload = got[1][-1]
    assert log_time >= 10_000_000_000                       # stamped with the joint_states stamp (sim time)
    for frame in (b'LTibia', b'LThigh', b'base_link', b'odom'):
        assert frame in payload                             # protobuf: frame ids as plain strings
    assert got[2] and b'<robot' in got[2][0][1]             # the URDF (repeated for late subscribers)
