"""naoqi_bridge as a real process against fake_naoqi (in the test process): topics stamped with
the DCM clock, hardness ramps through the DCM, SIGINT ramp-down and exit 0; a NAOqi without the
DCM service -> clear error and exit 1."""
from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState

from nao_walk.description.robot_model import JOINT_NAMES
from nao_sim_bridge.naoqi.fake import TIME_OFFSET_MS, FakeNaoqi

BIN = Path(sys.executable).parent


def _start(tmp: Path, domain: int, url: str, *params: str) -> tuple[subprocess.Popen, Path]:
    env = {k: v for k, v in os.environ.items() if k != '_ROS_WHEELS_BOOTSTRAP_COMPLETE'}
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_LOG_DIR=str(tmp / 'ros_log'), PYTHONUNBUFFERED='1')
    cmd = [str(BIN / 'naoqi_bridge'), '--ros-args', '-p', f'url:={url}']
    for prm in params:
        cmd += ['-p', prm]
    log = tmp / 'naoqi_bridge.log'
    with open(log, 'ab') as f:
        return subprocess.Popen(cmd, env=env, stdout=f, stderr=subprocess.STDOUT), log


def test_topics_ramps_and_sigint(tmp_path):
    domain = random.randint(120, 220)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    fake = FakeNaoqi('tcp://127.0.0.1:0', realtime_factor=0.5)
    fake.start()
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node('naoqi_bridge_test', context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    joints: list[JointState] = []
    node.create_subscription(JointState, '/joint_states', joints.append, 50)
    proc, log = _start(tmp_path, domain, fake.url, 'ramp_down_s:=0.3')
    hardness = []
    try:
        end = time.monotonic() + 90.0
        while time.monotonic() < end and len(joints) < 20:
            ex.spin_once(timeout_sec=0.05)
        assert len(joints) >= 20, log.read_text()[-2000:]
        js = joints[-1]
        assert list(js.name) == list(JOINT_NAMES)
        t_ms = js.header.stamp.sec * 1e3 + js.header.stamp.nanosec * 1e-6
        assert t_ms >= TIME_OFFSET_MS                     # the robot's DCM clock
        stamps = [j.header.stamp.sec + 1e-9 * j.header.stamp.nanosec for j in joints]
        assert all(b > a for a, b in zip(stamps, stamps[1:]))
        proc.send_signal(signal.SIGINT)
        end = time.monotonic() + 60.0
        while time.monotonic() < end and proc.poll() is None:
            with fake.state.lock:
                hardness.append(fake.hw.robot.setpoint[1][JOINT_NAMES.index('LKneePitch')])
            time.sleep(0.005)
        assert proc.wait(timeout=30) == 0, log.read_text()[-2000:]
        time.sleep(0.5)
        with fake.state.lock:
            hardness.append(fake.hw.robot.setpoint[1][JOINT_NAMES.index('LKneePitch')])
    finally:
        if proc.poll() is None:
            proc.kill()
        ex.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)
        fake.stop()
    h = np.array(hardness)
    assert h[0] == pytest.approx(1.0) and h[-1] == pytest.approx(0.0, abs=1e-9)
    # interpolated by the DCM: no jump bigger than one 10 ms sample of a 0.3 s ramp (x2 margin
    # for the sampling of this loop)
    assert np.abs(np.diff(h)).max() < 0.2
    assert 'safety: ramp_down (SIGINT received)' in log.read_text()


def test_missing_dcm_service_exits_1(tmp_path):
    import qi
    s = qi.Session()
    s.listenStandalone('tcp://127.0.0.1:0')
    try:
        proc, log = _start(tmp_path, random.randint(120, 220), s.endpoints()[0], 'reconnect:=false')
        assert proc.wait(timeout=120) == 1
    finally:
        s.close()
    assert "Cannot find service 'DCM'" in log.read_text()
