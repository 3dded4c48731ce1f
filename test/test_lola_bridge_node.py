"""lola_bridge as a real process against a scripted LoLA peer in the test: topics, ramps that never
jump, SIGINT ramp-down and exit 0; garbage, a packet cut short, a peer closing mid-cycle ->
error line and reconnect, or exit 1 without reconnect."""
from __future__ import annotations

import os
import random
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState

from nao_walk.description.robot_model import JOINT_NAMES
from nao_sim_bridge.lola import protocol as p
from nao_sim_bridge.lola.link import ActuatorReader

BIN = Path(sys.executable).parent


def _sensor_packet(stiffness: float) -> bytes:
    n = len(JOINT_NAMES)
    q = np.zeros(n)
    q[JOINT_NAMES.index('LKneePitch')] = 0.5
    q[JOINT_NAMES.index('RKneePitch')] = 0.5
    return p.encode_sensors(p.LolaSensors(
        joint_position=q, joint_stiffness=np.full(n, stiffness), joint_current=np.zeros(n),
        joint_temperature=np.full(n, 44.0), joint_status=np.zeros(n),
        accel=np.array([0.0, 0.0, 9.81]), gyro=np.zeros(3), angles=np.zeros(2),
        fsr=np.full(8, 6.0), battery=np.array([0.8, 0.0, -1.2, 30.0]), sonar=np.zeros(2),
        touch=np.zeros(14), robot_config=p.ROBOT_CONFIG_FAKE))


class ScriptedLola:
    """A LoLA peer: each connection runs the next script(conn, self) of ``scripts``."""

    def __init__(self, path: Path, scripts) -> None:
        self.path = str(path)
        self.scripts = list(scripts)
        self.stiffness: list[list[float]] = []
        self.positions: list[list[float]] = []
        self.connections = 0
        self.stop = threading.Event()
        self.srv = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.srv.bind(self.path)
        self.srv.listen(1)
        self.srv.settimeout(0.2)
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        while not self.stop.is_set() and self.scripts:
            try:
                conn, _ = self.srv.accept()
            except socket.timeout:
                continue
            self.connections += 1
            script = self.scripts.pop(0)
            try:
                script(conn, self)
            except OSError:
                pass
            finally:
                conn.close()

    def serve_cycles(self, conn, cycles: int, stiffness: float = 0.0) -> None:
        reader = ActuatorReader()
        for _ in range(cycles):
            if self.stop.is_set():
                return
            conn.sendall(_sensor_packet(stiffness))
            obj = reader.read(conn, 2.0)
            if obj is not None:
                a = p.actuators_from_map(obj)
                self.stiffness.append(a.stiffness.tolist())
                self.positions.append(a.position.tolist())
            time.sleep(0.004)

    def close(self) -> None:
        self.stop.set()
        self.thread.join(5.0)
        self.srv.close()


class Recorder:
    def __init__(self, domain: int) -> None:
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        self.node = rclpy.create_node('lola_bridge_test', context=self.ctx)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)
        self.joints: list[JointState] = []
        self.diag: list[DiagnosticArray] = []
        self.node.create_subscription(JointState, '/joint_states', self.joints.append, 50)
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self.diag.append, 50)

    def spin_until(self, cond, timeout_s: float) -> bool:
        end = time.monotonic() + timeout_s
        while time.monotonic() < end and not cond():
            self.ex.spin_once(timeout_sec=0.02)
        return bool(cond())

    def close(self) -> None:
        self.ex.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.ctx)


def _start_bridge(tmp: Path, domain: int, *params: str) -> tuple[subprocess.Popen, Path]:
    env = {k: v for k, v in os.environ.items() if k != '_ROS_WHEELS_BOOTSTRAP_COMPLETE'}
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_LOG_DIR=str(tmp / 'ros_log'), PYTHONUNBUFFERED='1')
    log = tmp / 'lola_bridge.log'
    cmd = [str(BIN / 'lola_bridge'), '--ros-args', '-p', f'socket_path:={tmp / "robocup"}']
    for prm in params:
        cmd += ['-p', prm]
    with open(log, 'ab') as f:
        proc = subprocess.Popen(cmd, env=env, stdout=f, stderr=subprocess.STDOUT)
    return proc, log


@pytest.fixture
def domain():
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    return random.randint(120, 220)


def test_topics_ramp_up_and_sigint_ramp_down(tmp_path, domain):
    lola = ScriptedLola(tmp_path / 'robocup', [lambda c, s: s.serve_cycles(c, 100000)])
    rec = Recorder(domain)
    proc, log = _start_bridge(tmp_path, domain, 'ramp_up_s:=0.3', 'ramp_down_s:=0.3')
    try:
        assert rec.spin_until(lambda: len(rec.joints) > 5 and rec.diag, 90.0), log.read_text()
        js = rec.joints[-1]
        assert list(js.name) == list(JOINT_NAMES) and len(js.effort) == 0
        assert js.position[JOINT_NAMES.index('LKneePitch')] == pytest.approx(0.5, abs=1e-6)
        values = {kv.key: kv.value for kv in rec.diag[-1].status[0].values}
        assert values['battery_charge'] == '0.800' and values['hottest_joint_temperature_c'] == '44.0'
        assert rec.spin_until(lambda: len(lola.stiffness) > 60, 60.0)
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=60) == 0, log.read_text()[-2000:]
    finally:
        if proc.poll() is None:
            proc.kill()
        rec.close()
        lola.close()
    k = np.array(lola.stiffness)
    assert k[0].max() <= 0.012 / 0.3 + 1e-6                 # from the measured 0
    assert np.abs(np.diff(k, axis=0)).max() <= 0.012 / 0.3 + 1e-5   # never jumps
    assert k.max() == pytest.approx(1.0, abs=1e-6) and k[-1].max() == 0.0
    q = np.array(lola.positions)
    assert np.allclose(q[:, JOINT_NAMES.index('LKneePitch')], 0.5, atol=1e-6)  # held posture
    text = log.read_text()
    assert 'safety: ramp_down (SIGINT received)' in text and 'ramped down to 0' in text


def test_malformed_peers_reconnect_then_exit_without_reconnect(tmp_path, domain):
    def garbage(conn, s):
        conn.sendall(b'\xc1' * 896)
        conn.settimeout(10.0)
        conn.recv(1)                          # until the bridge hangs up

    def cut_short(conn, s):
        conn.sendall(_sensor_packet(0.0)[:300])

    def closes_mid_cycle(conn, s):
        s.serve_cycles(conn, 5)
    lola = ScriptedLola(tmp_path / 'robocup', [garbage, cut_short, closes_mid_cycle])
    proc, log = _start_bridge(tmp_path, domain, 'reconnect_period_s:=0.2',
                              'reconnect_timeout_s:=3.0')
    try:
        code = proc.wait(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
        lola.close()
    text = log.read_text()
    assert code == 1, text[-2000:]
    assert lola.connections == 3
    assert 'LoLA link lost: sensor packet is not msgpack' in text
    assert 'peer closed the socket after 300 of 896 bytes' in text
    assert 'LoLA unavailable' in text and 'exiting' in text
    # without reconnect: the first fault ends the bridge
    lola = ScriptedLola(tmp_path / 'robocup2', [cut_short])
    proc, log2 = _start_bridge(tmp_path, domain, f'socket_path:={tmp_path / "robocup2"}',
                               'reconnect:=false')
    try:
        assert proc.wait(timeout=120) == 1
    finally:
        if proc.poll() is None:
            proc.kill()
        lola.close()
