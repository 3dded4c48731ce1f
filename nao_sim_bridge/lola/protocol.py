"""LoLA (NAO V6, NAOqi 2.8) wire protocol: every fact about it, and the pure encode/decode functions.

Facts and their sources (public; numbers and names only, no code taken over):

* transport: a unix stream socket, ``/tmp/robocup`` on the robot (ros-sports ``nao_lola``
  ``connection.cpp``; HULKs ``hulk`` LoLA backend ``ROBOCUP_SOCKET_PATH``);
* pacing: the robot sends one sensor map every 12 ms (83 Hz) and expects at most one actuator map
  back per sensor map (SPL LoLA documentation as summarised by ``nao_lola`` and the Webots LoLA
  controller of the SPL community);
* a sensor map is read as exactly 896 bytes (``MSGPACK_READ_LENGTH = 896`` in ``nao_lola``,
  ``LOLA_BUFFER_SIZE = 896`` in HULKs); an actuator map with every key is 786 bytes (Webots LoLA
  controller ``ACTUATOR_PKT_SIZE``). Both sizes follow from: msgpack "old spec" (strings as raw,
  no bin type), floats as 32-bit (``umsgpack ... force_float_precision='single'``), Status as
  small integers, RobotConfig four strings of 20/5/20/5 characters;
* sensor keys and lengths: Accelerometer 3 (x, y, z) [m/s^2], Angles 2 (x, y) [rad], Battery 4
  (charge 0..1, status bits, current [A], temperature), Current 25 [A], FSR 8 [kg], Gyroscope 3
  (x, y, z) [rad/s], Position 25 [rad], RobotConfig 4 strings (body id, body version, head id,
  head version), Sonar 2 [m], Status 25 (integers), Stiffness 25 (0..1), Temperature 25 [deg C],
  Touch 14 (``nao_lola`` ``lola_enums.hpp``, ``msgpack_parser.cpp``);
* actuator keys and lengths: Position 25, Stiffness 25, Chest 3, LEar 10, REar 10, LEye 24,
  REye 24, LFoot 3, RFoot 3, Skull 12 (floats 0..1 for the LEDs), Sonar 2 (booleans)
  (``nao_lola`` ``msgpack_packer.cpp``);
* joint order of every 25-array (``LOLA_JOINTS``), FSR order (``LOLA_FSR``): ``lola_enums.hpp``.
  RHipYawPitch is not in LoLA: one motor drives both hip-yaw-pitch joints and LoLA reports and
  commands it as LHipYawPitch;
* Battery status bit 0x80 = charging (``nao_lola`` after B-Human's NaoProvider).

Axis signs: LoLA reports the IMU in the robot's own axes. Their signs relative to REP-145 (x
forward, y left, z up; proper acceleration +9.81 on z standing) are not verified on a robot here;
``IMU_SIGNS`` holds the mapping this package assumes (identity) in one place, applied by the
bridge and inverted by the fake, so correcting it after a check on a real robot is one edit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import msgpack
import numpy as np
from numpy.typing import NDArray

from nao_walk.description.robot_model import JOINT_NAMES

Array = NDArray[np.float64]

SOCKET_PATH = '/tmp/robocup'
CYCLE_S = 0.012                  # LoLA cycle [s] (83 Hz)
SENSOR_PACKET_BYTES = 896        # one sensor map, read as exactly this many bytes
ACTUATOR_PACKET_BYTES = 786      # one actuator map with every key
GRAVITY_M_S2 = 9.80665           # FSR kg -> N

LOLA_JOINTS: tuple[str, ...] = (
    'HeadYaw', 'HeadPitch', 'LShoulderPitch', 'LShoulderRoll', 'LElbowYaw', 'LElbowRoll',
    'LWristYaw', 'LHipYawPitch', 'LHipRoll', 'LHipPitch', 'LKneePitch', 'LAnklePitch',
    'LAnkleRoll', 'RHipRoll', 'RHipPitch', 'RKneePitch', 'RAnklePitch', 'RAnkleRoll',
    'RShoulderPitch', 'RShoulderRoll', 'RElbowYaw', 'RElbowRoll', 'RWristYaw', 'LHand', 'RHand')
"""The 25 LoLA joints in wire order (no RHipYawPitch)."""

LOLA_FSR: tuple[str, ...] = ('LFsrFL', 'LFsrFR', 'LFsrRL', 'LFsrRR',
                             'RFsrFL', 'RFsrFR', 'RFsrRL', 'RFsrRR')
"""FSR cells in wire order: left foot front-left, front-right, rear-left, rear-right, then right
(the names are this package's /fsr names)."""

SENSOR_LENGTHS: dict[str, int] = {
    'Accelerometer': 3, 'Angles': 2, 'Battery': 4, 'Current': 25, 'FSR': 8, 'Gyroscope': 3,
    'Position': 25, 'RobotConfig': 4, 'Sonar': 2, 'Status': 25, 'Stiffness': 25,
    'Temperature': 25, 'Touch': 14}
ACTUATOR_LENGTHS: dict[str, int] = {
    'Position': 25, 'Stiffness': 25, 'Chest': 3, 'LEar': 10, 'REar': 10, 'LEye': 24, 'REye': 24,
    'LFoot': 3, 'RFoot': 3, 'Skull': 12, 'Sonar': 2}
ROBOT_CONFIG_FAKE = ('P0000000000000000000', '6.0.0', 'P0000000000000000000', '6.0.0')
CHARGING_BIT = 0x80
IMU_SIGNS: dict[str, tuple[float, float, float]] = {
    'Accelerometer': (1.0, 1.0, 1.0), 'Gyroscope': (1.0, 1.0, 1.0)}

# our 26-joint order <-> LoLA's 25
LOLA_FROM_OURS = np.array([JOINT_NAMES.index(n) for n in LOLA_JOINTS])
"""``ours[LOLA_FROM_OURS]`` is the LoLA 25-array of a 26-vector in JOINT_NAMES order."""
_R_HYP = JOINT_NAMES.index('RHipYawPitch')
_L_HYP = JOINT_NAMES.index('LHipYawPitch')


class ProtocolError(ValueError):
    """A LoLA packet breaks the protocol (the text says how)."""


def to_lola(values_26: Array) -> Array:
    """26-vector (JOINT_NAMES order) -> 25-array in LoLA order (RHipYawPitch dropped)."""
    v = np.asarray(values_26, dtype=float).reshape(-1)
    if v.size != len(JOINT_NAMES):
        raise ProtocolError(f'expected {len(JOINT_NAMES)} joint values, got {v.size}')
    return v[LOLA_FROM_OURS]


def from_lola(values_25: Array) -> Array:
    """25-array in LoLA order -> 26-vector in JOINT_NAMES order (RHipYawPitch = LHipYawPitch)."""
    v = np.asarray(values_25, dtype=float).reshape(-1)
    if v.size != len(LOLA_JOINTS):
        raise ProtocolError(f'expected {len(LOLA_JOINTS)} LoLA joint values, got {v.size}')
    out = np.empty(len(JOINT_NAMES))
    out[LOLA_FROM_OURS] = v
    out[_R_HYP] = out[_L_HYP]
    return out


@dataclass(frozen=True)
class LolaSensors:
    """One decoded sensor map in this package's conventions (26 joints in JOINT_NAMES order,
    FSR in N, IMU in REP-145 axes)."""

    joint_position: Array      # (26,) [rad] (hands: opening 0..1)
    joint_stiffness: Array     # (26,) measured stiffness 0..1
    joint_current: Array       # (26,) [A]
    joint_temperature: Array   # (26,) [deg C]
    joint_status: Array        # (26,) LoLA status integers
    accel: Array               # (3,) [m/s^2]
    gyro: Array                # (3,) [rad/s]
    angles: Array              # (2,) torso angle x (roll), y (pitch) [rad]
    fsr: Array                 # (8,) [N] in LOLA_FSR order
    battery: Array             # (4,) charge 0..1, status bits, current [A], temperature
    sonar: Array               # (2,) [m]
    touch: Array               # (14,)
    robot_config: tuple[str, ...]

    @property
    def charging(self) -> bool:
        return bool(int(self.battery[1]) & CHARGING_BIT)


def _number_list(data: Mapping[Any, Any], key: str, n: int) -> list[float]:
    v = data[key]
    if not isinstance(v, (list, tuple)):
        raise ProtocolError(f'sensor key {key!r}: expected an array of {n}, got '
                            f'{type(v).__name__}')
    if len(v) != n:
        raise ProtocolError(f'sensor key {key!r}: expected {n} values, got {len(v)}')
    if not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
        raise ProtocolError(f'sensor key {key!r}: values must be numbers')
    return [float(x) for x in v]


def _as_str_keys(data: Any, what: str) -> dict[str, Any]:
    if not isinstance(data, dict):
        raise ProtocolError(f'{what}: expected a msgpack map, got {type(data).__name__}')
    out = {}
    for k, v in data.items():
        key = k.decode('utf-8', 'replace') if isinstance(k, bytes) else k
        if not isinstance(key, str):
            raise ProtocolError(f'{what}: key {k!r} is not a string')
        out[key] = v
    return out


def decode_sensors(packet: bytes) -> LolaSensors:
    """Decode one 896-byte sensor packet (ProtocolError on garbage, missing/unknown keys, wrong
    lengths or types)."""
    if len(packet) != SENSOR_PACKET_BYTES:
        raise ProtocolError(f'sensor packet has {len(packet)} bytes, LoLA sends '
                            f'{SENSOR_PACKET_BYTES}')
    try:
        # the first object of the fixed-size packet (LoLA pads nothing, but a map that ends early
        # is judged by its content, not by what follows it)
        unpacker = msgpack.Unpacker(raw=False)
        unpacker.feed(packet)
        raw = next(unpacker)
    except StopIteration:
        raise ProtocolError('sensor packet holds no complete msgpack object') from None
    except Exception as exc:  # noqa: BLE001 - msgpack raises several types for garbage
        raise ProtocolError(f'sensor packet is not msgpack ({type(exc).__name__}: {exc})') \
            from None
    data = _as_str_keys(raw, 'sensor packet')
    keys = set(data)
    if keys != set(SENSOR_LENGTHS):
        missing, extra = sorted(set(SENSOR_LENGTHS) - keys), sorted(keys - set(SENSOR_LENGTHS))
        raise ProtocolError(f'sensor packet keys: missing {missing}, unknown {extra}')
    f = {k: _number_list(data, k, n) for k, n in SENSOR_LENGTHS.items() if k != 'RobotConfig'}
    cfg = data['RobotConfig']
    if (not isinstance(cfg, (list, tuple)) or len(cfg) != 4
            or not all(isinstance(s, (str, bytes)) for s in cfg)):
        raise ProtocolError('sensor key RobotConfig: expected 4 strings')
    acc = np.array(f['Accelerometer']) * IMU_SIGNS['Accelerometer']
    gyr = np.array(f['Gyroscope']) * IMU_SIGNS['Gyroscope']
    return LolaSensors(
        joint_position=from_lola(f['Position']), joint_stiffness=from_lola(f['Stiffness']),
        joint_current=from_lola(f['Current']), joint_temperature=from_lola(f['Temperature']),
        joint_status=from_lola(f['Status']), accel=acc, gyro=gyr, angles=np.array(f['Angles']),
        fsr=np.array(f['FSR']) * GRAVITY_M_S2, battery=np.array(f['Battery']),
        sonar=np.array(f['Sonar']), touch=np.array(f['Touch']),
        robot_config=tuple(s.decode() if isinstance(s, bytes) else s for s in cfg))


def encode_sensors(s: LolaSensors) -> bytes:
    """The robot side (fake): one sensor packet of exactly 896 bytes (ProtocolError otherwise)."""
    def f32(values) -> list[float]:
        return [float(np.float32(x)) for x in values]
    acc = np.asarray(s.accel, dtype=float) * IMU_SIGNS['Accelerometer']
    gyr = np.asarray(s.gyro, dtype=float) * IMU_SIGNS['Gyroscope']
    status = [int(min(127, max(0, round(x)))) for x in to_lola(s.joint_status)]
    data = {
        'Stiffness': f32(to_lola(s.joint_stiffness)), 'Position': f32(to_lola(s.joint_position)),
        'Temperature': f32(to_lola(s.joint_temperature)),
        'Current': f32(to_lola(s.joint_current)), 'Battery': f32(s.battery),
        'Accelerometer': f32(acc), 'Gyroscope': f32(gyr), 'Angles': f32(s.angles),
        'Sonar': f32(s.sonar), 'FSR': f32(np.asarray(s.fsr) / GRAVITY_M_S2), 'Status': status,
        'Touch': f32(s.touch), 'RobotConfig': list(s.robot_config)}
    packet = msgpack.packb(data, use_single_float=True, use_bin_type=False)
    if len(packet) != SENSOR_PACKET_BYTES:
        raise ProtocolError(f'encoded sensor packet has {len(packet)} bytes, not '
                            f'{SENSOR_PACKET_BYTES} (RobotConfig strings must be 20/5/20/5 chars)')
    return packet


@dataclass(frozen=True)
class LolaActuators:
    """One decoded actuator map: 26-vectors in JOINT_NAMES order (None = key not sent)."""

    position: Array | None
    stiffness: Array | None
    leds: dict[str, list[float]]
    sonar: tuple[bool, bool] | None


def encode_actuators(position_26: Array, stiffness_26: Array,
                     leds: Mapping[str, list[float]] | None = None,
                     sonar: tuple[bool, bool] = (True, True)) -> bytes:
    """One actuator packet with every key (LED arrays default to off). Non-finite values raise
    ProtocolError: the robot must never get NaN set-points."""
    pos, stiff = to_lola(position_26), to_lola(stiffness_26)
    if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(stiff))):
        raise ProtocolError('actuator values must be finite')
    data: dict[str, Any] = {'Position': pos.tolist(), 'Stiffness': stiff.tolist()}
    for key, n in ACTUATOR_LENGTHS.items():
        if key in data:
            continue
        if key == 'Sonar':
            data[key] = [bool(sonar[0]), bool(sonar[1])]
            continue
        value = list((leds or {}).get(key, [0.0] * n))
        if len(value) != n:
            raise ProtocolError(f'actuator key {key!r}: expected {n} values, got {len(value)}')
        data[key] = [float(x) for x in value]
    return msgpack.packb(data, use_single_float=True, use_bin_type=False)


def decode_actuators(packet: bytes) -> LolaActuators:
    """The robot side (fake): check and decode an actuator packet like LoLA would (ProtocolError
    for garbage, unknown keys, wrong lengths, wrong types, non-finite values). Keys may be
    omitted (the robot keeps that actuator's last value)."""
    try:
        raw = msgpack.unpackb(packet, raw=False)
    except Exception as exc:  # noqa: BLE001
        raise ProtocolError(f'actuator packet is not msgpack ({type(exc).__name__}: {exc})') \
            from None
    return actuators_from_map(raw)


def actuators_from_map(raw: Any) -> LolaActuators:
    """Check and decode an already unpacked actuator map (see :func:`decode_actuators`)."""
    data = _as_str_keys(raw, 'actuator packet')
    unknown = sorted(set(data) - set(ACTUATOR_LENGTHS))
    if unknown:
        raise ProtocolError(f'actuator packet: unknown keys {unknown}')
    arrays: dict[str, list[float]] = {}
    for key, value in data.items():
        n = ACTUATOR_LENGTHS[key]
        if not isinstance(value, (list, tuple)):
            raise ProtocolError(f'actuator key {key!r}: expected an array, got '
                                f'{type(value).__name__}')
        if len(value) != n:
            raise ProtocolError(f'actuator key {key!r}: expected {n} values, got {len(value)}')
        if key == 'Sonar':
            if not all(isinstance(x, bool) for x in value):
                raise ProtocolError("actuator key 'Sonar': values must be booleans")
            continue
        if not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in value):
            raise ProtocolError(f'actuator key {key!r}: values must be numbers')
        if not all(math.isfinite(x) for x in value):
            raise ProtocolError(f'actuator key {key!r}: values must be finite')
        arrays[key] = [float(x) for x in value]
    pos = from_lola(arrays.pop('Position')) if 'Position' in arrays else None
    stiff = from_lola(arrays.pop('Stiffness')) if 'Stiffness' in arrays else None
    if stiff is not None and (np.any(stiff < 0.0) or np.any(stiff > 1.0)):
        raise ProtocolError("actuator key 'Stiffness': values must be within 0..1")
    sonar = tuple(bool(x) for x in data['Sonar']) if 'Sonar' in data else None
    return LolaActuators(pos, stiff, arrays, sonar)  # type: ignore[arg-type]
