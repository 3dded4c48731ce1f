"""Input contracts of the simulation bridge: what a command must satisfy to reach the robot (no rclpy).

The bridge checks every message on /joint_commands, /joint_stiffness and /sim/push with these rules
before it touches the simulation; a message that breaks one is rejected whole (nothing of it is
applied, the robot holds what it had), counted per kind, and logged at most once per
``LOG_PERIOD_S`` (the line says how many rejections it stands for), so a flood of bad messages
neither fills the disk nor slows the cycle. Rejection kinds (the ``rejected_<kind>`` counters on
/diagnostics):

* ``too_many_points``: a trajectory with more points than the DCM buffers (512); checked on the
  message's point count before any point is converted;
* ``negative_time_from_start``: a point with ``time_from_start`` < 0 [s];
* ``negative_stamp`` / ``stale_stamp``: ``header.stamp`` < 0, or older than ``max_command_age_s``
  before the simulation time (0 = "now" is always valid);
* ``stiffness_range``: a finite stiffness outside [0, 1] (rejected, not clamped: a typo such as -5
  must not make the robot limp); NaN keeps that joint;
* ``push_force`` / ``push_torque``: |force| > ``max_push_force_n`` [N] or |torque| >
  ``max_push_torque_nm`` [N m] (MuJoCo goes unstable long before a 1e9 N push ends);
* ``malformed``: anything the message translation or the DCM engine refuses.

:class:`InstabilityWatch` counts MuJoCo's own instability warnings (NaN/inf/huge accelerations,
positions, velocities; MuJoCo then resets the state itself), which the bridge reports on
/diagnostics.
"""
from __future__ import annotations

import math
import struct
from dataclasses import dataclass
from typing import Sequence

from nao_sim_bridge.dcm_engine import MAX_POINTS
from nao_walk.interfaces.rejections import LOG_PERIOD_S, RejectionLog  # noqa: F401  (the bridge's log)

_NS = 1_000_000_000


class InputRejected(ValueError):
    """A command breaks an input contract; ``kind`` names the rule (see the module docstring)."""

    def __init__(self, text: str, kind: str = 'malformed', stamp_ns: int | None = None) -> None:
        super().__init__(text)
        self.kind = kind
        self.stamp_ns = stamp_ns      # header stamp of the rejected message where it was read [ns]


@dataclass(frozen=True)
class InputLimits:
    """Limits of the bridge's inputs (ROS parameters of the same names, config/sim.yaml)."""

    max_push_force_n: float = 1000.0
    max_push_torque_nm: float = 100.0
    max_command_age_s: float = 0.5
    max_points: int = MAX_POINTS


def check_point_count(n_points: int, limits: InputLimits) -> None:
    """Before conversion: at most ``limits.max_points`` points per trajectory."""
    if n_points > limits.max_points:
        raise InputRejected(f'{n_points} points exceed the DCM buffer limit {limits.max_points}',
                            'too_many_points')


def check_times_from_start(times_s: Sequence[float]) -> None:
    """Every ``time_from_start`` [s] >= 0 (finite and range checks are the engine's)."""
    for k, t in enumerate(times_s):
        if t < 0.0:
            raise InputRejected(f'point {k} has time_from_start {t:g} s < 0', 'negative_time_from_start')


def check_stamp(stamp_ns: int, now_ns: int, limits: InputLimits) -> None:
    """``stamp_ns`` [ns] is 0 ("now") or not older than ``max_command_age_s`` before ``now_ns``."""
    if stamp_ns == 0:
        return
    if stamp_ns < 0:
        raise InputRejected(f'header.stamp {stamp_ns / _NS:.9g} s is negative', 'negative_stamp')
    age_s = (now_ns - stamp_ns) / _NS
    if age_s > limits.max_command_age_s:
        raise InputRejected(f'header.stamp {stamp_ns / _NS:.9g} s is {age_s:.3f} s before the simulation '
                            f'time {now_ns / _NS:.3f} s (max_command_age_s {limits.max_command_age_s:g})',
                            'stale_stamp')


def check_stiffness(names: Sequence[str], values: Sequence[Sequence[float]]) -> None:
    """Every finite stiffness in [0, 1]; NaN (= keep the joint) passes."""
    for k, point in enumerate(values):
        for name, v in zip(names, point):
            if not math.isnan(v) and not 0.0 <= v <= 1.0:
                raise InputRejected(f'stiffness {v:g} for {name} (point {k}) outside [0, 1]; rejected, not '
                                    'clamped, the current stiffness holds', 'stiffness_range')


def check_push(force: Sequence[float], torque: Sequence[float], limits: InputLimits) -> None:
    """|force| <= max_push_force_n [N] and |torque| <= max_push_torque_nm [N m]."""
    f, t = math.hypot(*force), math.hypot(*torque)
    if f > limits.max_push_force_n:
        raise InputRejected(f'push force {f:.6g} N exceeds max_push_force_n {limits.max_push_force_n:g} N',
                            'push_force')
    if t > limits.max_push_torque_nm:
        raise InputRejected(f'push torque {t:.6g} N m exceeds max_push_torque_nm '
                            f'{limits.max_push_torque_nm:g} N m', 'push_torque')


def trajectory_prefix(cdr: bytes) -> tuple[int, int]:
    """(header stamp [ns], number of points) read from the serialized (CDR) bytes of a
    trajectory_msgs/JointTrajectory without deserializing it (a 100 000-point message takes seconds
    to convert into Python objects). InputRejected ('malformed') for bytes that end too early.

    Layout after the 4-byte encapsulation header (byte 1: 1 = little endian), alignment relative to
    its end: int32 stamp.sec, uint32 stamp.nanosec, string frame_id (uint32 length incl. NUL, bytes),
    sequence<string> joint_names (uint32 count, then strings at 4-byte alignment), uint32 point count.
    """
    if len(cdr) < 4:
        raise InputRejected(f'serialized trajectory of {len(cdr)} bytes', 'malformed')
    endian = '<' if cdr[1] & 1 else '>'
    body = memoryview(cdr)[4:]
    u32 = struct.Struct(endian + 'I')
    pos = 0

    def read_u32() -> int:
        nonlocal pos
        pos = (pos + 3) & ~3
        if pos + 4 > len(body):
            raise InputRejected('serialized trajectory ends early', 'malformed')
        value = u32.unpack_from(body, pos)[0]
        pos += 4
        return value

    def skip_string() -> None:
        nonlocal pos
        n = read_u32()
        pos += n
        if pos > len(body):
            raise InputRejected('serialized trajectory ends inside a string', 'malformed')

    sec = struct.unpack(endian + 'i', struct.pack(endian + 'I', read_u32()))[0]
    nanosec = read_u32()
    skip_string()
    for _ in range(read_u32()):
        skip_string()
    return sec * _NS + nanosec, read_u32()


# CDR bytes of a JointTrajectoryPoint at least: four empty sequences (4 bytes each) + Duration (8)
MIN_POINT_CDR_BYTES = 24


def check_serialized_trajectory(cdr: bytes, limits: InputLimits) -> None:
    """The point limit on the serialized bytes, before rclpy turns every point into a Python object;
    messages too short to hold more than ``max_points`` points pass without being read."""
    if len(cdr) < MIN_POINT_CDR_BYTES * (limits.max_points + 1):
        return
    stamp_ns, n_points = trajectory_prefix(cdr)
    try:
        check_point_count(n_points, limits)
    except InputRejected as exc:
        raise InputRejected(str(exc), exc.kind, stamp_ns) from None


class InstabilityWatch:
    """New MuJoCo instability warnings since the last call (bad qacc, qpos or qvel)."""

    def __init__(self) -> None:
        import mujoco
        self._kinds = (mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQPOS,
                       mujoco.mjtWarning.mjWARN_BADQVEL)
        self._seen = [0] * len(self._kinds)
        self.count = 0

    def check(self, data) -> int:
        """Count new warnings in ``data.warning`` (MuJoCo's counters restart at 0 when the data is reset)."""
        new = 0
        for i, kind in enumerate(self._kinds):
            n = int(data.warning[kind].number)
            new += n - self._seen[i] if n >= self._seen[i] else n
            self._seen[i] = n
        self.count += new
        return new
