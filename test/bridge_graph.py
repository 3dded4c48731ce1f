"""Test fixture module: the walking graph with a real-robot bridge and its fake instead of sim_bridge.

``FakeRobotGraph(tmp, 'lola')`` runs ``fake_lola`` (lockstep pacing, ground truth on) and
``lola_bridge`` (cycle stamps, /clock, long answer wait); ``'naoqi'`` runs ``fake_naoqi`` and
``naoqi_bridge``. Everything else is :class:`walking_graph.WalkingGraph` (recorder node,
controllers, services, views).
"""
from __future__ import annotations

import socket
import subprocess
from pathlib import Path

from walking_graph import BIN, CONTROLLERS, GraphError, WalkingGraph


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(('127.0.0.1', 0))
        return int(s.getsockname()[1])


class FakeRobotGraph(WalkingGraph):
    """The walking graph through ``bridge`` ('lola' or 'naoqi') and its fake."""

    def __init__(self, tmp: Path, bridge: str) -> None:
        super().__init__(tmp)
        self.bridge = bridge
        self.socket_path = str(Path(tmp) / 'robocup')
        self.url = f'tcp://127.0.0.1:{free_port()}'

    def start_fake(self, *args: str) -> subprocess.Popen:
        name = f'fake_{self.bridge}'
        if self.bridge == 'lola':
            cmd = [str(BIN / name), '--socket', self.socket_path, '--pace', 'lockstep',
                   '--answer-timeout-s', '2.0', '--ground-truth', *args]
        else:
            # DCM time runs at 1/50 of wall time: the graph's answer latency in DCM time stays
            # small on a loaded 2-core machine (load 20..27 while this was written)
            cmd = [str(BIN / name), '--url', self.url, '--ground-truth', '--realtime-factor',
                   '0.02', *args]
        log_path = self.tmp / f'{name}.log'
        with open(log_path, 'ab') as log:
            proc = subprocess.Popen(cmd, env=self.env, stdout=log, stderr=subprocess.STDOUT)
        self.procs[name] = proc
        self.logs[name] = log_path
        return proc

    def bridge_params(self) -> list[str]:
        common = ['stamp_source:=cycle', 'publish_clock:=true', 'answer_wait_s:=2.0']
        if self.bridge == 'lola':
            return [f'socket_path:={self.socket_path}', 'read_timeout_s:=10.0', *common]
        # a stalled test machine is not a silent controller: the watchdog waits 0.5 s DCM time
        return [f'url:={self.url}', 'publish_clock:=true', 'command_lead_s:=0.01',
                'silence_s:=0.5']

    def bring_up_fake(self, discovery_timeout_s: float = 60.0, *bridge_params: str) -> None:
        """Controllers first, then the fake, then the bridge; wait for the first /walk/lipm."""
        for name in CONTROLLERS:
            self.start(name, 'use_sim_time:=true')
        n = self.node
        ready = self.spin_until(lambda: (
            n.count_publishers('/joint_commands') > 0 and n.count_publishers('/walk/lipm') > 0
            and n.count_subscribers('/joint_states') > 0 and n.count_subscribers('/imu') > 0
            and n.count_subscribers('/fsr') > 0
            and all(c.service_is_ready() for name, c in self.srv.items()
                    if name.startswith('/walk/'))), discovery_timeout_s)
        if not ready:
            raise GraphError('controller nodes not discovered\n' + self.tails())
        self.start_fake()
        self.start(f'{self.bridge}_bridge', *self.bridge_params(), *bridge_params)
        if not self.spin_until(lambda: self.lipm and self.gait and self.clock and self.torso_x,
                               discovery_timeout_s):
            raise GraphError('no /walk/lipm from the running graph\n' + self.tails())
