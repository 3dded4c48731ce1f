"""The nao_logger node as a real process: discovery, recording, services, sim time, /tf, replay, SIGTERM, SIGKILL."""
from __future__ import annotations

import random
import signal
import time
from pathlib import Path

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
import numpy as np
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from nao_logger import testing as T
from nao_logger.repair import repair

QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)


@pytest.fixture
def ros(tmp_path):
    domain = random.randint(1, 100)
    env = T.ros_env(tmp_path / 'log', domain)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node('logger_test', context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    procs = []

    def launch(*params: str, name='logger'):
        cmd = T.console_script('nao_logger') + ['--ros-args'] + [x for p in params for x in ('-p', p)]
        proc = T.start(cmd, env, tmp_path / f'{name}.log')
        procs.append(proc)
        return proc
    yield node, ex, launch, tmp_path
    for proc in procs:
        T.stop(proc, signal.SIGKILL if proc.poll() is None else signal.SIGTERM)
    ex.shutdown()
    node.destroy_node()
    rclpy.shutdown(context=ctx)


def _call(node, ex, name: str, timeout_s: float = 10.0) -> Trigger.Response:
    client = node.create_client(Trigger, name)
    assert client.wait_for_service(timeout_sec=timeout_s), f'service {name} not available'
    future = client.call_async(Trigger.Request())
    ex.spin_until_future_complete(future, timeout_sec=timeout_s)
    node.destroy_client(client)
    assert future.done(), f'no answer from {name}'
    return future.result()


def _wait_subscribed(ex, pubs, timeout_s=15.0):
    assert T.wait_until(lambda: all(p.get_subscription_count() > 0 for p in pubs), timeout_s,
                        step=lambda: ex.spin_once(timeout_sec=0.02)), 'logger did not subscribe'


def _bags(root: Path) -> list[Path]:
    return sorted(p for p in root.iterdir() if p.is_dir())


def _messages(bag: Path):
    with AnyReader([bag]) as reader:
        return [(c.topic, t, reader.deserialize(raw, c.msgtype), c.digest) for c, t, raw in reader.messages()]


def _file_counts(bag: Path, topic: str) -> list[int]:
    """Messages of ``topic`` per MCAP file (mcap's own reader, file by file)."""
    out = []
    for path in sorted(bag.glob('*.mcap'), key=lambda p: int(p.stem.rsplit('_', 1)[1])):
        with open(path, 'rb') as stream:
            out.append(sum(1 for _s, ch, _m in make_reader(stream).iter_messages() if ch.topic == topic))
    return out


@pytest.mark.parametrize('mode', ['poll', 'executor'])
def test_records_services_sim_time_and_sigterm(ros, mode):
    node, ex, launch, tmp = ros
    out = tmp / 'bags'
    proc = launch(f'receive_mode:={mode}', f'output_dir:={out}', 'flush_period_s:=0.2', 'discovery_period_s:=0.1',
                  'use_sim_time:=true', "exclude:=['/rosout','/parameter_events','/clock']")
    clock = node.create_publisher(Clock, '/clock', QOS)
    js = node.create_publisher(JointState, '/joint_states', QOS)
    imu = node.create_publisher(Imu, '/imu', QOS)
    _wait_subscribed(ex, [clock, js, imu])
    for _ in range(3):                  # before the first /clock: held, then stamped on the sim clock (not 0)
        imu.publish(Imu())
    time.sleep(0.3)
    t_sim = Clock()
    t_sim.clock.sec = 1000
    clock.publish(t_sim)
    time.sleep(0.3)

    def burst(n, offset):
        for i in range(n):
            m = JointState(name=['LKneePitch', 'RKneePitch'], position=[float(offset + i), -1.0])
            m.header.stamp.sec, m.header.stamp.nanosec = 1005 + (offset + i) // 100, ((offset + i) % 100) * 10**7
            js.publish(m)
            imu.publish(Imu())
            time.sleep(0.005)
    for _ in range(30):                 # warm-up: DDS matching completes on both sides (goes to file 0)
        js.publish(JointState(name=['LKneePitch', 'RKneePitch'], position=[-1.0, -1.0]))
        time.sleep(0.01)
    time.sleep(0.3)
    assert _call(node, ex, '/nao_logger/split').success
    burst(50, 0)
    time.sleep(0.5)
    r = _call(node, ex, '/nao_logger/split')
    assert r.success, r.message
    burst(20, 50)
    time.sleep(0.5)
    r = _call(node, ex, '/nao_logger/stop')
    assert r.success and '0 dropped' in r.message
    assert not _call(node, ex, '/nao_logger/stop').success        # already stopped: clear refusal
    r = _call(node, ex, '/nao_logger/start')
    assert r.success and Path(r.message).parent == out
    burst(5, 70)
    time.sleep(0.3)
    hash_js = str(node.get_publishers_info_by_topic('/joint_states')[0].topic_type_hash)
    assert T.stop(proc, signal.SIGTERM) == 0                        # SIGTERM closes the bag cleanly
    bags = _bags(out)
    assert len(bags) == 2                                           # split = next file of the same bag
    assert sorted(p.name for p in bags[0].glob('*.mcap')) == [f'{bags[0].name}_{k}.mcap' for k in range(3)]
    assert _file_counts(bags[0], '/imu') == [3, 50, 20] and _file_counts(bags[1], '/imu') == [5]
    msgs = [_messages(b) for b in bags]
    positions = [m[2].position[0] for bag in msgs for m in bag if m[0] == '/joint_states' and m[2].position[0] >= 0]
    assert positions == [float(i) for i in range(75)]             # nothing lost, order kept, split exact
    # bag time: header stamp where set (JointState), else the sim clock (Imu() has stamp 0); never 0
    assert [m[1] for bag in msgs for m in bag if m[0] == '/joint_states' and m[2].position[0] >= 0] == \
        [1005 * 10**9 + i * 10**7 for i in range(75)]
    assert all(1000e9 <= m[1] < 1001e9 for bag in msgs for m in bag if m[0] == '/imu')
    assert all(m[1] >= 1000e9 for bag in msgs for m in bag)
    assert {m[3] for bag in msgs for m in bag if m[0] == '/joint_states'} == {hash_js}
    assert not any(m[0] == '/clock' for bag in msgs for m in bag)      # excluded by glob
    with AnyReader([bags[0]]) as reader:                                # publishers' QoS kept for replay tools
        (conn,) = [c for c in reader.connections if c.topic == '/joint_states']
        assert conn.ext.offered_qos_profiles[0].reliability.name == 'RELIABLE'
        assert conn.ext.offered_qos_profiles[0].durability.name == 'VOLATILE'
    # the robot for 3D viewers: /robot_description + /tf_static once, /tf every 20 ms of bag time
    tf = [m for m in msgs[0] if m[0] == '/tf']
    assert [m[0] for m in msgs[0]].count('/robot_description') == 1 and '<robot' in \
        next(m[2].data for m in msgs[0] if m[0] == '/robot_description')
    stamps = [m[1] for m in tf if m[1] >= 1005e9]
    assert np.allclose(np.diff(stamps), 0.02e9)
    knee = [t for t in tf[-1][2].transforms if t.child_frame_id == 'LTibia']
    assert len(knee) == 1 and knee[0].header.frame_id == 'LThigh'
    # a decoder we did not write (mcap-ros2-support) reads every message of the real logger's files
    for path in bags[0].glob('*.mcap'):
        with open(path, 'rb') as stream:
            n = sum(1 for _ in make_reader(stream, decoder_factories=[DecoderFactory()]).iter_decoded_messages())
        assert n == yaml.safe_load((bags[0] / 'metadata.yaml').read_text())['rosbag2_bagfile_information'][
            'files'][int(path.stem.rsplit('_', 1)[1])]['message_count']
    # replay of this real bag (offered QoS profiles present) republishes it with /clock at 100 Hz
    got, clocks = [], []
    node.create_subscription(JointState, '/joint_states', lambda m: got.append(m.position[0]), QOS)
    node.create_subscription(Clock, '/clock', lambda m: clocks.append(m.clock.sec + m.clock.nanosec * 1e-9), QOS)
    rp = T.start(T.console_script('nao_bag') + ['replay', str(bags[0]), '--topics', '/joint_states',
                                               '--wait-for-subscribers', '20'], T.ros_env(tmp / 'log2', _domain(node)),
                 tmp / 'replay.log')
    T.wait_until(lambda: rp.poll() is not None, 40.0, step=lambda: ex.spin_once(timeout_sec=0.02))
    for _ in range(30):
        ex.spin_once(timeout_sec=0.01)
    assert T.stop(rp) == 0, (tmp / 'replay.log').read_text()
    assert [g for g in got if g >= 0] == [float(i) for i in range(70)]
    # /clock ticks every 10 ms of bag time from the first message, none per message (a per-message tick
    # would sit at a JointState stamp, off this grid); a loaded machine may drop some (KEEP_LAST)
    ticks = (np.array(clocks) - clocks[0]) / 0.01
    assert np.allclose(ticks, np.round(ticks), atol=1e-4) and len(clocks) <= round(ticks[-1]) + 1
    assert len(clocks) > 0.5 * (round(ticks[-1]) + 1)


def _domain(node) -> int:
    return node.context.get_domain_id()


def test_sigkill_loses_at_most_the_last_second(ros):
    node, ex, launch, tmp = ros
    out = tmp / 'bags'
    # default flush period (1 s); a requested topic nobody publishes is reported
    proc = launch(f'output_dir:={out}', 'discovery_period_s:=0.1', 'topic_timeout_s:=1.0',
                  "topics:=['/count','/nobody']")
    pub = node.create_publisher(Float64, '/count', QOS)
    _wait_subscribed(ex, [pub])
    # warm-up (negative values): DDS matching complete before counting. 0.3 s was not always
    # enough on a 2-core CI machine (counts 0-2 missing once): 1 s
    for _ in range(100):
        pub.publish(Float64(data=-1.0))
        time.sleep(0.01)
    sent = []
    t0 = time.monotonic()
    i = 0
    while time.monotonic() - t0 < 3.5:
        pub.publish(Float64(data=float(i)))
        sent.append(time.monotonic())
        i += 1
        time.sleep(0.01)
    t_kill = time.monotonic()
    proc.send_signal(signal.SIGKILL)
    proc.wait(10)
    (bag,) = _bags(out)
    assert '/nobody not seen 1 s after the start' in (tmp / 'logger.log').read_text()
    got = [m[2].data for m in _messages(bag) if m[2].data >= 0]   # readable without any repair
    assert got == [float(k) for k in range(len(got))]  # a gap-free prefix
    lost_s = t_kill - sent[len(got)] if len(got) < len(sent) else 0.0
    print(f"SIGKILL: sent {len(sent)}, readable {len(got)}, lost {lost_s:.3f} s")
    assert len(got) > 0.5 * len(sent) and lost_s <= 1.0, (len(got), len(sent), lost_s)
    report = repair(bag)
    assert [m[2].data for m in _messages(bag) if m[2].data >= 0] == got
    assert report.messages == len(_messages(bag))


def test_unwritable_output_dir_keeps_node_up(ros):
    node, ex, launch, tmp = ros
    (tmp / 'not_a_dir').write_text('x')
    proc = launch(f'output_dir:={tmp / "not_a_dir" / "bags"}')
    r = _call(node, ex, '/nao_logger/start')
    assert not r.success and 'cannot create output_dir' in r.message
    assert proc.poll() is None
    assert T.stop(proc, signal.SIGINT) == 0
    assert 'cannot start recording' in (tmp / 'logger.log').read_text()


def test_full_disk_is_reported_and_recording_resumes(ros):
    """A 2 MiB tmpfs fills mid-recording: the node stays up, reports on /diagnostics, logs the episode once,
    keeps its queue bounded and records again once space is freed."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from std_msgs.msg import String
    node, ex, launch, tmp = ros
    fs = tmp / 'fs'
    if not T.mount_small_filesystem(fs, 2048):
        pytest.skip('mounting a tmpfs needs root (the recorder test covers the full disk with a quota)')
    proc = None
    try:
        proc = launch(f'output_dir:={fs}', 'flush_period_s:=0.1', 'discovery_period_s:=0.1',
                      'diagnostics_period_s:=0.1', 'max_queue_mb:=1.0', 'robot_tf:=false',
                      "topics:=['/text']")
        pub = node.create_publisher(String, '/text', QOS)
        health: list = []
        node.create_subscription(DiagnosticArray, '/diagnostics',
                                 lambda m: health.extend(s for s in m.status if s.name == 'nao_logger'), QOS)
        _wait_subscribed(ex, [pub])

        def send(first: int, n: int) -> None:
            for i in range(first, first + n):
                pub.publish(String(data=f'{i:06d}' + 'x' * 2000))
                ex.spin_once(timeout_sec=0.005)
        # warm up until the logger has written a message, so the first counted batch is complete
        # (a writer can match before the logger's reader has matched it; seen in CI: 12 lost)
        def written() -> int:
            return int({kv.key: kv.value for kv in health[-1].values}['written']) if health else 0
        assert T.wait_until(lambda: written() > 0, 20.0,
                            step=lambda: (pub.publish(String(data='warm-up')), ex.spin_once(timeout_sec=0.05))), \
            'the logger recorded nothing'
        send(0, 100)
        time.sleep(0.5)
        ballast = T.fill_filesystem(fs)
        send(100, 300)
        assert T.wait_until(lambda: any(s.level == DiagnosticStatus.ERROR for s in health), 10.0,
                            step=lambda: ex.spin_once(timeout_sec=0.05)), 'no write error on /diagnostics'
        assert proc.poll() is None
        ballast.unlink()
        errors_seen = len(health)
        send(1000, 100)
        assert T.wait_until(lambda: len(health) > errors_seen and health[-1].level != DiagnosticStatus.ERROR,
                            10.0, step=lambda: send(5000, 5)), 'recording did not resume'
        send(2000, 50)
        time.sleep(0.5)
        values = {kv.key: kv.value for kv in health[-1].values}
        assert int(values['lost_on_error']) > 0 and values['error_episodes'] == '1'
        assert max(float({kv.key: kv.value for kv in s.values}['queue_mb']) for s in health) <= 1.0
        assert T.stop(proc, signal.SIGINT) == 0
        log = (tmp / 'logger.log').read_text()
        assert log.count('No space left') == 1, log                     # one line for the episode
        assert 'writing again after' in log and 'severity' not in log and 'Traceback' not in log
        bag = _bags(fs)[0]
        got = [int(m[2].data[:6]) for m in _messages(bag) if m[2].data[:6].isdigit()]
        assert got[:100] == list(range(100))
        assert got[-50:] == list(range(2000, 2050))
    finally:
        if proc is not None and proc.poll() is None:
            T.stop(proc, signal.SIGKILL)
        T.unmount(fs)
