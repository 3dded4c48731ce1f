"""``fake_lola``: a LoLA server on a unix socket with the MuJoCo NAO behind it (tests, no robot).

It speaks what :mod:`nao_sim_bridge.lola.protocol` documents: per 12 ms cycle one 896-byte sensor
map, then it reads the client's actuator map(s) and applies the last one (Position, Stiffness; LEDs
and sonar are accepted and ignored), then the simulation advances one cycle.

Pacing (``pace``):

* ``realtime``: a cycle every ``cycle_s`` of wall time (the robot's behaviour: a client that
  does not answer in time simply misses the cycle, the robot keeps the last set-points);
* ``lockstep``: the next cycle starts as soon as the client answered (at most
  ``answer_timeout_s`` wall seconds later): as fast as the client, for tests.

Malformed actuator maps (unknown key, wrong array length, wrong type, non-finite or out-of-range
stiffness) are rejected with an error line and counted, the previous set-points stay; bytes that
are not msgpack end the connection (a stream cannot be resynchronised), and the server waits for
the next client. One client at a time, like LoLA.
"""
from __future__ import annotations

import argparse
import os
import socket
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from nao_sim_bridge.fake_robot import FakeHardware, GroundTruthPublisher, ros_params_file
from nao_sim_bridge.lola.link import ActuatorReader, LinkClosed
from nao_sim_bridge.lola.protocol import (CYCLE_S, ROBOT_CONFIG_FAKE, SOCKET_PATH, LolaSensors,
                                          ProtocolError, actuators_from_map, encode_sensors)


@dataclass
class FakeLolaStats:
    cycles: int = 0
    answered: int = 0
    missed: int = 0
    rejected: int = 0
    connections: int = 0
    errors: list[str] = field(default_factory=list)
    latencies_s: list[float] = field(default_factory=list)   # sensor map sent -> answer read


def sensors_of(hw: FakeHardware) -> LolaSensors:
    """The fake robot's present reading as a LoLA sensor map."""
    r = hw.read()
    n = len(r.joint_position)
    return LolaSensors(
        joint_position=r.joint_position, joint_stiffness=r.joint_stiffness,
        joint_current=r.joint_current, joint_temperature=r.joint_temperature,
        joint_status=np.zeros(n), accel=r.accel, gyro=r.gyro, angles=r.angles, fsr=r.fsr,
        battery=r.battery, sonar=np.array([2.55, 2.55]), touch=np.zeros(14),
        robot_config=ROBOT_CONFIG_FAKE)


class FakeLolaServer:
    """The server; :meth:`serve` runs until ``max_cycles`` or :meth:`stop`."""

    def __init__(self, path: str = SOCKET_PATH, *, pace: str = 'realtime',
                 cycle_s: float = CYCLE_S, answer_timeout_s: float = 0.5,
                 hardware: FakeHardware | None = None, log=print) -> None:
        if pace not in ('realtime', 'lockstep'):
            raise ValueError(f"pace must be 'realtime' or 'lockstep', got {pace!r}")
        self.path = path
        self.pace = pace
        self.cycle_s = float(cycle_s)
        self.answer_timeout_s = float(answer_timeout_s)
        self.hw = hardware if hardware is not None else FakeHardware(self.cycle_s)
        self.stats = FakeLolaStats()
        self.log = log
        self.ground_truth: GroundTruthPublisher | None = None
        self._stop = False
        if os.path.exists(path):
            os.unlink(path)
        self._listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self._listener.bind(path)
        self._listener.listen(1)

    def stop(self) -> None:
        self._stop = True

    def close(self) -> None:
        self._listener.close()
        if os.path.exists(self.path):
            os.unlink(self.path)
        if self.ground_truth is not None:
            self.ground_truth.close()
            self.ground_truth = None

    def _error(self, text: str) -> None:
        self.stats.errors.append(text)
        self.log(f'fake_lola: {text}')

    def serve(self, max_cycles: int | None = None, accept_timeout_s: float | None = None) -> None:
        """Accept clients one after the other and run cycles for them."""
        while not self._stop and (max_cycles is None or self.stats.cycles < max_cycles):
            self._listener.settimeout(0.2)
            t_accept = time.monotonic()
            try:
                conn, _ = self._listener.accept()
            except socket.timeout:
                if accept_timeout_s is not None and time.monotonic() - t_accept > accept_timeout_s:
                    return
                self._spin_ros()
                continue
            if self.ground_truth is not None:
                self.ground_truth.wait_for_start()
            self.stats.connections += 1
            self.log(f'fake_lola: client connected ({self.pace}, {self.cycle_s * 1e3:g} ms)')
            try:
                self._serve_client(conn, max_cycles)
            except LinkClosed as exc:
                self.log(f'fake_lola: {exc}')
            except ProtocolError as exc:
                self._error(f'dropping the client: {exc}')
            finally:
                conn.close()

    def _spin_ros(self) -> None:
        if self.ground_truth is not None:
            self.ground_truth.publish()

    def _serve_client(self, conn: socket.socket, max_cycles: int | None) -> None:
        reader = ActuatorReader()
        next_t = time.monotonic()
        while not self._stop and (max_cycles is None or self.stats.cycles < max_cycles):
            conn.settimeout(1.0)
            try:
                conn.sendall(encode_sensors(sensors_of(self.hw)))
            except OSError as exc:
                raise LinkClosed(f'client gone ({exc})') from None
            t_sent = time.monotonic()
            self._spin_ros()
            next_t += self.cycle_s
            answer = None
            if self.pace == 'lockstep':
                obj = reader.read(conn, self.answer_timeout_s)
                answer = self._check(obj)
            else:                 # the first valid answer before the cycle ends counts
                while answer is None:
                    remaining = next_t - time.monotonic()
                    if remaining <= 0:
                        break
                    obj = reader.read(conn, remaining)
                    if obj is None:
                        break
                    answer = self._check(obj)
            if answer is None:
                self.stats.missed += 1
            else:
                self.stats.answered += 1
                self.stats.latencies_s.append(time.monotonic() - t_sent)
                self.hw.robot.set_targets(answer.position, answer.stiffness)
            self.hw.step()
            self.stats.cycles += 1
            if self.pace == 'realtime':
                remaining = next_t - time.monotonic()
                if remaining > 0:
                    time.sleep(remaining)     # the robot's clock: next sensor map on the grid
                elif -remaining > self.cycle_s:   # fell behind a whole cycle: restart the grid
                    next_t = time.monotonic()

    def _check(self, obj):
        if obj is None:
            return None
        try:
            return actuators_from_map(obj)
        except ProtocolError as exc:
            self.stats.rejected += 1
            self._error(f'actuator packet rejected, set-points kept: {exc}')
            return None


def main(argv: list[str] | None = None) -> int:
    """Console script ``fake_lola``."""
    ap = argparse.ArgumentParser(prog='fake_lola', description=__doc__.split('\n')[0])
    ap.add_argument('--socket', default=SOCKET_PATH, help='unix socket path (default %(default)s)')
    ap.add_argument('--pace', choices=('realtime', 'lockstep'), default='realtime')
    ap.add_argument('--cycle-s', type=float, default=CYCLE_S)
    ap.add_argument('--answer-timeout-s', type=float, default=0.5,
                    help='lockstep: longest wait for an answer [s]')
    ap.add_argument('--cycles', type=int, default=None, help='stop after this many cycles')
    ap.add_argument('--ground-truth', action='store_true',
                    help='publish /sim/ground_truth/* and serve /sim/push, /sim/reset (ROS 2)')
    ap.add_argument('--stats-json', default=None, help='write cycle counts and latencies here')
    args, rest = ap.parse_known_args(argv)
    ros = ros_params_file(rest)       # as a scenario node: the same options as ROS parameters
    args.socket = ros.get('socket_path', args.socket)
    args.pace = ros.get('pace', args.pace)
    args.answer_timeout_s = float(ros.get('answer_timeout_s', args.answer_timeout_s))
    args.ground_truth = bool(ros.get('ground_truth', args.ground_truth))
    server = FakeLolaServer(args.socket, pace=args.pace, cycle_s=args.cycle_s,
                            answer_timeout_s=args.answer_timeout_s)
    if args.ground_truth:
        server.ground_truth = GroundTruthPublisher(server.hw.robot, 'fake_lola',
                                                   hold=bool(ros.get('start_on_request', False)))
    import signal
    signal.signal(signal.SIGTERM, lambda *_: server.stop())
    signal.signal(signal.SIGINT, lambda *_: server.stop())
    print(f'fake_lola: listening on {args.socket}', flush=True)
    try:
        server.serve(args.cycles)
    finally:
        s = server.stats
        print(f'fake_lola: {s.cycles} cycles, {s.answered} answered, {s.missed} missed, '
              f'{s.rejected} rejected, {s.connections} connections', flush=True)
        if args.stats_json:
            import json
            with open(args.stats_json, 'w') as f:
                json.dump({'cycles': s.cycles, 'answered': s.answered, 'missed': s.missed,
                           'rejected': s.rejected, 'latencies_s': s.latencies_s}, f)
        server.close()
    return 0


if __name__ == '__main__':
    sys.exit(main())
