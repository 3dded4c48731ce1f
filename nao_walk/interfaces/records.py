"""Typed records of the walking topics: one frozen dataclass per topic whose fields ARE the layout.

A record travels as ``sensor_msgs/JointState`` name/value pairs: ``name[i]`` = field name,
``position[i]`` = its value (float64), ``header.stamp`` = the sensor cycle the record answers,
``header.frame_id`` = the frame of its positions; ``velocity`` and ``effort`` stay empty.
Why this carrier: PlotJuggler's JointState parser names every series ``<topic>/<name>/position``
(``/walk/lipm/t_e/position``), Foxglove shows ``name`` beside ``position`` and the record has a
real header; the values are exact float64 (the graph must compute bit-identical commands to the
in-process loop) and two flat arrays (de)serialise cheaply. Float64MultiArray was dropped because
both viewers show ``data[17]`` and ignore layout labels; diagnostic_msgs/KeyValue would carry
strings (formatting and parsing every cycle).

Adding a signal is one line in the dataclass (``name: float = channel('unit', 'what')``);
readers look fields up by name, so records with more fields than a reader knows still decode.
Booleans travel as 0/1, integers (codes, bit sets) as exact float64 values.
"""
from __future__ import annotations

import array
import math
from dataclasses import MISSING, dataclass, field, fields
from functools import lru_cache
from typing import Any, ClassVar, Generic, Sequence, TypeVar

from sensor_msgs.msg import JointState

from nao_walk.interfaces import topics
from nao_walk.interfaces.stamps import ns_to_stamp, stamp_to_ns

R = TypeVar('R', bound='Record')


class RecordError(ValueError):
    """A message that does not carry a valid record."""


def channel(unit: str, doc: str) -> Any:
    """A record field with its unit (``'1'`` for codes and flags) and a one-line meaning."""
    return field(metadata={'unit': unit, 'doc': doc})


@dataclass(frozen=True)
class Record:
    """Base of the records: field names, units, kinds and the value list in field order."""

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return _layout(cls)[0]

    @classmethod
    def units(cls) -> dict[str, str]:
        return dict(zip(cls.names(), _layout(cls)[1]))

    @classmethod
    def docs(cls) -> dict[str, str]:
        return {f.name: f.metadata.get('doc', '') for f in fields(cls)}

    def values(self) -> list[float]:
        return [float(getattr(self, name)) for name in self.names()]

    @classmethod
    def from_values(cls: type[R], values: Sequence[float]) -> R:
        """The record of ``values`` in field order; rejects non-finite values and
        non-integral integer fields."""
        names, _, kinds = _layout(cls)
        if len(values) != len(names):
            raise RecordError(f'{cls.__name__}: {len(values)} values (expected {len(names)})')
        out = {}
        for name, kind, v in zip(names, kinds, values):
            v = float(v)
            if not math.isfinite(v):
                raise RecordError(f'{cls.__name__}.{name} is not finite ({v})')
            if kind is bool:
                out[name] = v != 0.0
            elif kind is int:
                if v != int(v):
                    raise RecordError(f'{cls.__name__}.{name} = {v} is not an integer')
                out[name] = int(v)
            else:
                out[name] = v
        return cls(**out)


@lru_cache(maxsize=None)
def _layout(cls: type) -> tuple[tuple[str, ...], tuple[str, ...], tuple[type, ...]]:
    kinds = {'float': float, 'int': int, 'bool': bool}
    fs = [f for f in fields(cls)]
    for f in fs:
        if f.default is not MISSING or f.type not in kinds:
            raise TypeError(f'{cls.__name__}.{f.name}: record fields are float/int/bool '
                            'channels without defaults')
    return (tuple(f.name for f in fs), tuple(f.metadata.get('unit', '') for f in fs),
            tuple(kinds[f.type] for f in fs))


class RecordCodec(Generic[R]):
    """Record ↔ sensor_msgs/JointState for one record class.

    ``to_msg`` fills one message object per codec (no per-cycle allocation of the name list);
    the message is valid until the next call, which is what ``publish`` needs.
    """

    def __init__(self, cls: type[R]) -> None:
        self.cls = cls
        self.names = cls.names()
        self._name_list = list(self.names)
        self._msg = JointState()
        self._msg.name = list(self.names)

    def to_msg(self, record: R, stamp_ns: int, frame_id: str = '') -> JointState:
        msg = self._msg
        msg.header.stamp = ns_to_stamp(stamp_ns)
        msg.header.frame_id = frame_id
        msg.position = array.array('d', record.values())
        return msg

    def from_msg(self, msg: JointState) -> tuple[R, int, str]:
        """(record, stamp [ns], frame_id). Fields are looked up by name: a publisher with more
        fields than this reader decodes; a missing field is an error."""
        names, values = msg.name, msg.position
        if len(values) != len(names):
            raise RecordError(f'{len(names)} names but {len(values)} values')
        if list(names) == self._name_list:
            ordered: Sequence[float] = values
        else:
            index = {n: i for i, n in enumerate(names)}
            missing = [n for n in self.names if n not in index]
            if missing:
                raise RecordError(f'{self.cls.__name__}: missing fields {missing}')
            ordered = [values[index[n]] for n in self.names]
        return self.cls.from_values(ordered), stamp_to_ns(msg.header.stamp), msg.header.frame_id


# --------------------------------------------------------------------------- the records
@dataclass(frozen=True)
class LipmRecord(Record):
    """/walk/lipm: the pendulum model after one cycle (``lipm_model``). Positions in the
    support-foot ground frame of ``support`` (= ``header.frame_id``)."""

    LABEL: ClassVar[str] = 'lipm'
    t: float = channel('s', 'time within the pendulum phase (0 = lateral velocity reversal)')
    t_b: float = channel('s', 'begin of the phase (negative)')
    t_e: float = channel('s', 'predicted end of the phase (0 when no phase runs)')
    origin_x: float = channel('m', 'pendulum origin (ZMP) x')
    origin_y: float = channel('m', 'pendulum origin (ZMP) y')
    s_x: float = channel('m', 'planned step: next support sole x')
    s_y: float = channel('m', 'planned step y')
    s_theta: float = channel('rad', 'planned step rotation')
    predicted_vx: float = channel('m/s', 'model CoM velocity now x (thesis Fig. 8.10)')
    predicted_vy: float = channel('m/s', 'model CoM velocity now y')
    com_target_x: float = channel('m', 'CoM target: model CoM dead time ahead x (eq. 8.22)')
    com_target_y: float = channel('m', 'CoM target y')
    target_vx: float = channel('m/s', 'model CoM velocity dead time ahead x')
    target_vy: float = channel('m/s', 'model CoM velocity dead time ahead y')
    model_x: float = channel('m', 'model CoM now x')
    model_y: float = channel('m', 'model CoM now y')
    measured_x: float = channel('m', 'CoM state the update used x (model state in open loop)')
    measured_y: float = channel('m', 'CoM state the update used y')
    measured_vx: float = channel('m/s', 'CoM state the update used vx')
    measured_vy: float = channel('m/s', 'CoM state the update used vy')
    elapsed: float = channel('s', 'node time since the phase began')
    support: int = channel('1', 'support side: +1 left, -1 right')
    active: bool = channel('1', 'a pendulum phase runs')
    switched: bool = channel('1', 'support switched in this cycle')
    final_phase: bool = channel('1', 'last phase before standing')
    stood: bool = channel('1', 'final phase ended, model idle')
    closed_loop: bool = channel('1', 'a CoM measurement was used')
    status: int = channel('1', 'plan status bits (nao_walk.lipm.Status)')
    last_s_x: float = channel('m', 'completed step x (when switched, else 0)')
    last_s_y: float = channel('m', 'completed step y')
    last_s_theta: float = channel('rad', 'completed step rotation')


@dataclass(frozen=True)
class GaitCommandRecord(Record):
    """/walk/gait_command: what ``walking_engine`` leaves for the next cycle's upstream nodes
    (feedback: values of cycle k-1 that cycle k reads, never waits for). ``lipm_model`` reads
    the command; ``state_estimator`` reads the support side and the CoM-filter prior facts.
    Positions in the support-foot ground frame of ``support`` (= ``header.frame_id``)."""

    LABEL: ClassVar[str] = 'gait_command'
    mode: int = channel('1', 'pendulum model mode: 0 idle, 1 walk, 2 stop')
    vx: float = channel('m/s', 'ramped velocity command x')
    vy: float = channel('m/s', 'ramped velocity command y')
    wz: float = channel('rad/s', 'ramped yaw-rate command')
    support: int = channel('1', "engine's support side: +1 left, -1 right")
    other_x: float = channel('m', 'pose of the non-support sole x')
    other_y: float = channel('m', 'pose of the non-support sole y')
    other_yaw: float = channel('rad', 'pose of the non-support sole yaw')
    final_allowed: bool = channel('1', 'command ramped to zero: the model may plan the last phase')
    model_support: int = channel('1', "pendulum model's support side of this cycle (+1/-1)")
    double_support: bool = channel('1', 'targets of this cycle are in double support')
    com_target_x: float = channel('m', 'CoM target of this cycle x (frame of model_support)')
    com_target_y: float = channel('m', 'CoM target of this cycle y')
    origin_x: float = channel('m', 'pendulum origin of this cycle x')
    origin_y: float = channel('m', 'pendulum origin of this cycle y')
    gait_reset: bool = channel('1', 'the gait was reset (/walk/reset) in this cycle: the '
                               'estimator restarts its filters from the sensors')


@dataclass(frozen=True)
class TargetsRecord(Record):
    """/walk/targets: the walking engine's targets for the whole-body IK (``kinematics``).
    Poses in the ground frame of the support sole ``header.frame_id``."""

    LABEL: ClassVar[str] = 'targets'
    support: int = channel('1', 'support side: +1 left, -1 right')
    state: int = channel('1', 'gait state: index in GAIT_STATES')
    com_x: float = channel('m', 'CoM target x')
    com_y: float = channel('m', 'CoM target y')
    com_z: float = channel('m', 'CoM target height')
    com_vx: float = channel('m/s', 'CoM target velocity x')
    com_vy: float = channel('m/s', 'CoM target velocity y')
    swing_x: float = channel('m', 'swing sole x')
    swing_y: float = channel('m', 'swing sole y')
    swing_z: float = channel('m', 'swing sole height')
    swing_yaw: float = channel('rad', 'swing sole yaw')
    torso_roll: float = channel('rad', 'torso roll for the IK')
    torso_pitch: float = channel('rad', 'extra torso pitch through both HipPitch after the IK '
                                 '(speed control, thesis 8.2)')
    arm_swing_left: float = channel('rad', 'LShoulderPitch offset (positive = backwards)')
    arm_swing_right: float = channel('rad', 'RShoulderPitch offset')
    stiffness: float = channel('1', 'requested joint stiffness 0..1')
    double_support: bool = channel('1', 'both feet down (CoM target = static ZMP)')


# gait state codes of TargetsRecord.state (values of nao_walk.gait.GaitState)
GAIT_STATES: tuple[str, ...] = ('stand', 'starting', 'walking', 'stopping', 'fallen')
RECORD_TOPICS: dict[str, type[Record]] = {topics.LIPM: LipmRecord,
                                          topics.GAIT_COMMAND: GaitCommandRecord,
                                          topics.TARGETS: TargetsRecord}
