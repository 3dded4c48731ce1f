"""``fake_naoqi``: a local qi session with ``DCM`` and ``ALMemory`` services over the MuJoCo NAO.

The methods the bridge uses, with the robot's argument layouts (:mod:`nao_sim_bridge.naoqi.protocol`):
``DCM.getTime(offset_ms)``, ``DCM.createAlias([name, [keys]])``, ``DCM.setAlias([...])``
(time-separate and time-mixed, the four modes), ``ALMemory.getListData(keys)``,
``ALMemory.getData(key)``. Timed commands go into the SimRobot's own DCM engine (our numpy DCM:
the same interpolation and modes), so the fake robot moves exactly as the DCM would make it.
A background thread runs one 10 ms cycle per ``cycle_s / realtime_factor`` wall seconds; DCM
time = simulation time [ms] + ``time_offset_ms``.

Malformed requests (unknown key or alias, wrong argument type, wrong list lengths, unknown mode
or command type) raise an error with a clear text, which qi hands to the caller as a
RuntimeError, like NAOqi does; nothing is applied then.
"""
from __future__ import annotations

import argparse
import signal
import sys
import threading
import time
from typing import Any

import numpy as np

from nao_walk.description.robot_model import JOINT_NAMES
from nao_sim_bridge.dcm_engine import Channel
from nao_sim_bridge.fake_robot import FakeHardware, GroundTruthPublisher, ros_params_file
from nao_sim_bridge.naoqi import protocol as nq

TIME_OFFSET_MS = 100_000      # DCM time is not sim time 0: the bridge must use the robot's clock


class FakeNaoqiError(RuntimeError):
    """A request the robot would refuse (the text says why)."""


def _index_sensor_keys() -> dict[str, tuple[str, Any]]:
    out: dict[str, tuple[str, Any]] = {nq.TIME_KEY: ('time', None)}
    for j in nq.ACTUATED:
        i = JOINT_NAMES.index(j)
        out[f'{nq.DEVICE}/{j}/Position/Sensor/Value'] = ('q', i)
        out[f'{nq.DEVICE}/{j}/Hardness/Actuator/Value'] = ('k', i)
        out[f'{nq.DEVICE}/{j}/Temperature/Sensor/Value'] = ('temp', i)
        out[f'{nq.DEVICE}/{j}/Position/Actuator/Value'] = ('q_cmd', i)
    for i, name in enumerate(nq.IMU_NAMES):
        out[f'{nq.DEVICE}/InertialSensor/{name}/Sensor/Value'] = ('imu', i)
    for i, cell in enumerate(nq.FSR_CELLS):
        out[f'{nq.DEVICE}/{cell}/Sensor/Value'] = ('fsr', i)
    out[f'{nq.DEVICE}/Battery/Charge/Sensor/Value'] = ('battery', 0)
    out[f'{nq.DEVICE}/Battery/Current/Sensor/Value'] = ('battery', 2)
    return out


MEMORY_KEYS = _index_sensor_keys()


class FakeRobotState:
    """The hardware, its lock and the DCM clock shared by both services and the cycle thread."""

    def __init__(self, hw: FakeHardware, time_offset_ms: int = TIME_OFFSET_MS) -> None:
        self.hw = hw
        self.lock = threading.Lock()
        self.offset_ms = int(time_offset_ms)
        self.requests = 0
        self.rejected = 0

    def dcm_ms(self) -> int:
        return int(round(self.hw.robot.time_s * 1e3)) + self.offset_ms

    def to_sim_s(self, t_ms: Any) -> float:
        if isinstance(t_ms, bool) or not isinstance(t_ms, (int, float)):
            raise FakeNaoqiError(f'DCM time must be an integer [ms], got {t_ms!r}')
        return (float(t_ms) - self.offset_ms) * 1e-3


class FakeDcm:
    """The ``DCM`` service (methods the bridge uses)."""

    def __init__(self, state: FakeRobotState) -> None:
        self.s = state
        self.aliases: dict[str, tuple[Channel, tuple[str, ...]]] = {}

    def _fail(self, text: str):
        self.s.rejected += 1
        raise FakeNaoqiError(f'DCM: {text}')

    def getTime(self, offset_ms: int = 0) -> int:   # noqa: N802 - NAOqi's method name
        if isinstance(offset_ms, bool) or not isinstance(offset_ms, int):
            self._fail(f'getTime expects an integer offset [ms], got {offset_ms!r}')
        with self.s.lock:
            return self.s.dcm_ms() + int(offset_ms)

    def createAlias(self, arg: Any) -> Any:   # noqa: N802
        if not (isinstance(arg, (list, tuple)) and len(arg) == 2 and isinstance(arg[0], str)
                and isinstance(arg[1], (list, tuple)) and arg[1]):
            self._fail('createAlias expects [alias name, [actuator keys]]')
        try:
            parsed = [nq.parse_actuator_key(k) for k in arg[1]]
        except ValueError as exc:
            self._fail(f'createAlias {arg[0]!r}: {exc}')
        channels = {c for _, c in parsed}
        if len(channels) != 1:
            self._fail(f'createAlias {arg[0]!r}: mixes Position and Hardness actuators')
        joints = tuple(j for j, _ in parsed)
        with self.s.lock:
            res = self.s.hw.robot.engine.create_alias('fake:' + arg[0], joints)
        if not res.accepted:
            self._fail(f'createAlias {arg[0]!r}: {res.reason}')
        self.aliases[arg[0]] = (channels.pop(), joints)
        return [arg[0], list(arg[1])]

    def setAlias(self, arg: Any) -> None:   # noqa: N802
        self.s.requests += 1
        if not isinstance(arg, (list, tuple)) or len(arg) < 4:
            self._fail('setAlias expects [alias, mode, type, ...]')
        name, mode, kind = arg[0], arg[1], arg[2]
        if name not in self.aliases:
            self._fail(f'setAlias: unknown alias {name!r}')
        if mode not in nq.MODES:
            self._fail(f'setAlias: unknown mode {mode!r} (expected {", ".join(nq.MODES)})')
        channel, joints = self.aliases[name]
        s = self.s
        if kind == 'time-separate':
            if len(arg) != 6 or not isinstance(arg[4], (list, tuple)) \
                    or not isinstance(arg[5], (list, tuple)):
                self._fail('setAlias time-separate expects [alias, mode, "time-separate", '
                           'importance, [times], [[values] per actuator]]')
            times, values = arg[4], arg[5]
            if len(values) != len(joints):
                self._fail(f'setAlias {name!r}: {len(values)} value lists for {len(joints)} '
                           f'actuators')
            if any(not isinstance(row, (list, tuple)) or len(row) != len(times)
                   for row in values):
                self._fail(f'setAlias {name!r}: every actuator needs {len(times)} values')
            t_s = [s.to_sim_s(t) for t in times]
            with s.lock:
                res = s.hw.robot.engine.set_alias('fake:' + name, t_s, values, mode, channel)
                s.hw.robot.keepalive()
        elif kind == 'time-mixed':
            rows = arg[3]
            if len(arg) != 4 or not isinstance(rows, (list, tuple)) or len(rows) != len(joints):
                self._fail(f'setAlias time-mixed expects one [[value, time], ...] list per '
                           f'actuator ({len(joints)})')
            pts = []
            for row in rows:
                if not isinstance(row, (list, tuple)) or not all(
                        isinstance(p, (list, tuple)) and len(p) == 2 for p in row):
                    self._fail(f'setAlias {name!r}: time-mixed points are [value, time]')
                pts.append([(s.to_sim_s(p[1]), p[0]) for p in row])
            with s.lock:
                res = s.hw.robot.engine.set_alias_mixed('fake:' + name, pts, mode, channel)
                s.hw.robot.keepalive()
        else:
            self._fail(f'setAlias: unknown command type {kind!r} (time-separate, time-mixed)')
        if not res.accepted:
            self._fail(f'setAlias {name!r}: {res.reason}')


class FakeMemory:
    """The ``ALMemory`` service (getListData, getData) over the fake hardware."""

    def __init__(self, state: FakeRobotState) -> None:
        self.s = state

    def getListData(self, keys: Any) -> list[float]:   # noqa: N802
        if not isinstance(keys, (list, tuple)) or not all(isinstance(k, str) for k in keys):
            self.s.rejected += 1
            raise FakeNaoqiError('ALMemory: getListData expects a list of key strings')
        unknown = [k for k in keys if k not in MEMORY_KEYS]
        if unknown:
            self.s.rejected += 1
            raise FakeNaoqiError(f'ALMemory: unknown keys {unknown[:3]}')
        with self.s.lock:
            r = self.s.hw.read()
            q_cmd, _ = self.s.hw.robot.engine.current()
            t_ms = self.s.dcm_ms()
        src = {'q': r.joint_position, 'k': r.joint_stiffness, 'temp': r.joint_temperature,
               'q_cmd': q_cmd, 'imu': np.concatenate([r.gyro, r.accel, r.angles]),
               'fsr': r.fsr / nq.GRAVITY_M_S2, 'battery': r.battery}
        out = []
        for k in keys:
            kind, i = MEMORY_KEYS[k]
            out.append(float(t_ms) if kind == 'time' else float(src[kind][i]))
        return out

    def getData(self, key: Any) -> float:   # noqa: N802
        return self.getListData([key])[0]


class FakeNaoqi:
    """Session + services + cycle thread (:meth:`start`, :meth:`stop`)."""

    def __init__(self, url: str = 'tcp://127.0.0.1:0', *, cycle_s: float = nq.CYCLE_S,
                 realtime_factor: float = 1.0, hardware: FakeHardware | None = None) -> None:
        import qi
        self.hw = hardware if hardware is not None else FakeHardware(cycle_s)
        self.state = FakeRobotState(self.hw)
        self.dcm = FakeDcm(self.state)
        self.memory = FakeMemory(self.state)
        self.cycle_s = float(cycle_s)
        self.period_s = self.cycle_s / max(1e-3, float(realtime_factor))
        self.session = qi.Session()
        self.session.listenStandalone(url)
        self.session.registerService('DCM', self.dcm)
        self.session.registerService('ALMemory', self.memory)
        self.ground_truth: GroundTruthPublisher | None = None
        self.cycles = 0
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    @property
    def url(self) -> str:
        return [e for e in self.session.endpoints() if e.startswith('tcp://')][0]

    def run(self, max_cycles: int | None = None) -> None:
        """The cycle loop (in the calling thread)."""
        next_t = time.monotonic()
        while not self._stop.is_set() and (max_cycles is None or self.cycles < max_cycles):
            with self.state.lock:
                self.hw.step()
                if self.ground_truth is not None:
                    self.ground_truth.publish()
            self.cycles += 1
            next_t += self.period_s
            remaining = next_t - time.monotonic()
            if remaining > 0:
                self._stop.wait(remaining)
            elif -remaining > self.period_s:
                next_t = time.monotonic()

    def start(self) -> None:
        self._thread = threading.Thread(target=self.run, daemon=True)
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
        self.session.close()


def main(argv: list[str] | None = None) -> int:
    """Console script ``fake_naoqi``."""
    ap = argparse.ArgumentParser(prog='fake_naoqi', description=__doc__.split('\n')[0])
    ap.add_argument('--url', default='tcp://127.0.0.1:9559')
    ap.add_argument('--cycle-s', type=float, default=nq.CYCLE_S)
    ap.add_argument('--realtime-factor', type=float, default=1.0,
                    help='DCM time per wall time (< 1 on a loaded machine)')
    ap.add_argument('--ground-truth', action='store_true',
                    help='publish /sim/ground_truth/* and serve /sim/push, /sim/reset (ROS 2)')
    args, rest = ap.parse_known_args(argv)
    ros = ros_params_file(rest)       # as a scenario node: the same options as ROS parameters
    args.url = ros.get('url', args.url)
    args.realtime_factor = float(ros.get('realtime_factor', args.realtime_factor))
    args.ground_truth = bool(ros.get('ground_truth', args.ground_truth))
    fake = FakeNaoqi(args.url, cycle_s=args.cycle_s, realtime_factor=args.realtime_factor)
    if args.ground_truth:
        fake.ground_truth = GroundTruthPublisher(fake.hw.robot, 'fake_naoqi',
                                                 hold=bool(ros.get('start_on_request', False)),
                                                 stamp_offset_ns=fake.state.offset_ms * 1_000_000)
        fake.ground_truth.wait_for_start()
    signal.signal(signal.SIGTERM, lambda *_: fake._stop.set())
    signal.signal(signal.SIGINT, lambda *_: fake._stop.set())
    print(f'fake_naoqi: DCM and ALMemory at {fake.url}', flush=True)
    try:
        fake.run()
    finally:
        s = fake.state
        print(f'fake_naoqi: {fake.cycles} cycles, {s.requests} setAlias, {s.rejected} rejected',
              flush=True)
        if fake.ground_truth is not None:
            fake.ground_truth.close()
        fake.session.close()
    return 0


if __name__ == '__main__':
    sys.exit(main())
