"""NAOqi DCM / ALMemory facts (NAO V3.3..V5) and the pure builders of the calls the bridge makes.

Facts (Aldebaran NAOqi documentation 'DCM', 'DCM - Alias', 'DCM - Preferences / Device list',
'ALMemory'; project brief PEERS_WALKING 'Real-robot interfaces'):

* the robot's NAOqi listens on ``tcp://<robot>:9559``; services ``DCM`` and ``ALMemory``;
* DCM cycle 10 ms (``DCM/TargetCycleTime``); DCM time is an integer in milliseconds
  (``DCM.getTime(offset_ms)``, ALMemory key ``DCM/Time``);
* actuators: ``Device/SubDeviceList/<Joint>/Position/Actuator/Value`` [rad] and
  ``Device/SubDeviceList/<Joint>/Hardness/Actuator/Value`` (stiffness 0..1); RHipYawPitch has no
  actuator of its own (one motor, commanded as LHipYawPitch);
* sensors: ``Device/SubDeviceList/<Joint>/Position/Sensor/Value``,
  ``.../<Joint>/Hardness/Actuator/Value`` (the stiffness in force), ``.../<Joint>/Temperature/
  Sensor/Value`` [deg C], ``Device/SubDeviceList/InertialSensor/{GyroscopeX,GyroscopeY,
  GyroscopeZ,AccelerometerX,AccelerometerY,AccelerometerZ,AngleX,AngleY}/Sensor/Value``
  (rad/s, m/s^2, rad), ``Device/SubDeviceList/{LFoot,RFoot}/FSR/{FrontLeft,FrontRight,RearLeft,
  RearRight}/Sensor/Value`` [kg], ``Device/SubDeviceList/Battery/{Charge,Current}/Sensor/Value``;
  ``ALMemory.getListData(keys)`` returns their values in the order of ``keys``;
* ``DCM.createAlias([name, [device keys]])`` defines an ordered actuator list;
  ``DCM.setAlias([name, mode, 'time-separate', importance, [t_ms ...], [[v(actuator i, t_j)
  ...] ...]])`` and ``[name, mode, 'time-mixed', [[[v, t_ms], ...] per actuator]]`` send timed
  commands, mode = 'ClearAll' | 'Merge' | 'ClearAfter' | 'ClearBefore'; the DCM interpolates
  linearly between timed commands and buffers up to 512 per actuator;
* a Python client gets no callback synchronised with the DCM cycle (``onPreProcess`` /
  ``onPostProcess`` exist only for C++ modules inside NAOqi): it polls ALMemory and sends timed
  commands ahead of the time they should act.

Axis signs of the IMU relative to REP-145 are taken as identity (not verified on a robot here).
"""
from __future__ import annotations

from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from nao_walk.description.robot_model import JOINT_NAMES
from nao_sim_bridge.dcm_engine import Channel, Mode

Array = NDArray[np.float64]

DEFAULT_PORT = 9559
CYCLE_S = 0.010
DEVICE = 'Device/SubDeviceList'
TIME_KEY = 'DCM/Time'
MODES = ('ClearAll', 'Merge', 'ClearAfter', 'ClearBefore')
ACTUATED = tuple(n for n in JOINT_NAMES if n != 'RHipYawPitch')
"""The 25 actuated joints in JOINT_NAMES order (RHipYawPitch follows LHipYawPitch)."""
IMU_NAMES = ('GyroscopeX', 'GyroscopeY', 'GyroscopeZ', 'AccelerometerX', 'AccelerometerY',
             'AccelerometerZ', 'AngleX', 'AngleY')
FSR_CELLS = tuple(f'{foot}/FSR/{cell}' for foot in ('LFoot', 'RFoot')
                  for cell in ('FrontLeft', 'FrontRight', 'RearLeft', 'RearRight'))
POSITION_ALIAS = 'nao_walk_positions'
STIFFNESS_ALIAS = 'nao_walk_hardness'
GRAVITY_M_S2 = 9.80665


def actuator_key(joint: str, channel: Channel) -> str:
    """Device key of a joint's position or hardness actuator."""
    what = 'Position' if Channel(channel) is Channel.POSITION else 'Hardness'
    return f'{DEVICE}/{joint}/{what}/Actuator/Value'


def parse_actuator_key(key: str) -> tuple[str, Channel]:
    """(joint, channel) of an actuator key (ValueError if it is not one the robot has)."""
    parts = key.split('/') if isinstance(key, str) else []
    if (len(parts) != 6 or '/'.join(parts[:2]) != DEVICE or parts[4:] != ['Actuator', 'Value']
            or parts[3] not in ('Position', 'Hardness') or parts[2] not in ACTUATED):
        raise ValueError(f'unknown actuator key {key!r}')
    return parts[2], Channel.POSITION if parts[3] == 'Position' else Channel.STIFFNESS


def sensor_keys() -> list[str]:
    """ALMemory keys of one sample, in the order :func:`decode_sample` expects."""
    keys = [TIME_KEY]
    keys += [f'{DEVICE}/{j}/Position/Sensor/Value' for j in ACTUATED]
    keys += [f'{DEVICE}/{j}/Hardness/Actuator/Value' for j in ACTUATED]
    keys += [f'{DEVICE}/{j}/Temperature/Sensor/Value' for j in ACTUATED]
    keys += [f'{DEVICE}/InertialSensor/{n}/Sensor/Value' for n in IMU_NAMES]
    keys += [f'{DEVICE}/{c}/Sensor/Value' for c in FSR_CELLS]
    keys += [f'{DEVICE}/Battery/Charge/Sensor/Value', f'{DEVICE}/Battery/Current/Sensor/Value']
    return keys


SENSOR_KEYS = tuple(sensor_keys())
_R_HYP = JOINT_NAMES.index('RHipYawPitch')
_L_HYP = JOINT_NAMES.index('LHipYawPitch')
_ACT_IDX = np.array([JOINT_NAMES.index(n) for n in ACTUATED])


class NaoqiProtocolError(ValueError):
    """A reply or a request breaks the NAOqi conventions above."""


def to_26(values_25: Sequence[float]) -> Array:
    """25 actuated-joint values -> 26 (RHipYawPitch = LHipYawPitch)."""
    v = np.asarray(values_25, dtype=float).reshape(-1)
    out = np.empty(len(JOINT_NAMES))
    out[_ACT_IDX] = v
    out[_R_HYP] = out[_L_HYP]
    return out


def decode_sample(values: Sequence[object]) -> dict[str, object]:
    """getListData(SENSOR_KEYS) reply -> dict of numpy arrays in this package's conventions
    (joints 26 in JOINT_NAMES order, FSR [N], time [s]); NaoqiProtocolError if malformed."""
    if not isinstance(values, (list, tuple)) or len(values) != len(SENSOR_KEYS):
        raise NaoqiProtocolError(f'getListData returned {len(values) if isinstance(values, (list, tuple)) else type(values).__name__} '
                                 f'values for {len(SENSOR_KEYS)} keys')
    try:
        v = np.array([float(x) for x in values])
    except (TypeError, ValueError) as exc:
        raise NaoqiProtocolError(f'getListData returned a non-number ({exc})') from None
    n = len(ACTUATED)
    i = 1
    q, k, temp = (v[i:i + n], v[i + n:i + 2 * n], v[i + 2 * n:i + 3 * n])
    i += 3 * n
    imu = v[i:i + 8]
    i += 8
    fsr = v[i:i + 8] * GRAVITY_M_S2
    i += 8
    return {'time_s': v[0] * 1e-3, 'joint_position': to_26(q), 'joint_stiffness': to_26(k),
            'joint_temperature': to_26(temp), 'gyro': imu[0:3], 'accel': imu[3:6],
            'angles': imu[6:8], 'fsr': fsr, 'battery_charge': float(v[i]),
            'battery_current_a': float(v[i + 1])}


def mode_name(mode: Mode) -> str:
    """DCM's spelling of a combination mode."""
    return Mode(mode).value


def time_separate(alias: str, mode: Mode, times_ms: Sequence[int],
                  values: Sequence[Sequence[float]]) -> list:
    """setAlias argument, time-separate: ``values[i][j]`` = actuator i at ``times_ms[j]``."""
    return [alias, mode_name(mode), 'time-separate', 0, [int(t) for t in times_ms],
            [[float(x) for x in row] for row in values]]


def time_mixed(alias: str, mode: Mode, points: Sequence[Sequence[tuple[float, int]]]) -> list:
    """setAlias argument, time-mixed: ``points[i]`` = [(value, t_ms), ...] of actuator i."""
    return [alias, mode_name(mode), 'time-mixed',
            [[[float(v), int(t)] for v, t in row] for row in points]]
