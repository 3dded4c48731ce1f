"""Bag time of a message: its header stamp read straight from the CDR bytes, else the receive time.

Messages whose first field is ``std_msgs/Header`` or ``builtin_interfaces/Time`` (JointState, Imu, Odometry,
*Stamped, JointTrajectory, DiagnosticArray, rosgraph_msgs/Clock, ...) carry ``int32 sec, uint32 nanosec`` right
after the 4-byte CDR encapsulation header, so the stamp costs one ``struct.unpack_from``:

    t [ns] = sec * 1e9 + nanosec      (byte order from encapsulation byte 1: 0x01 little, 0x00 big endian)

Why: receive time on the logger's clock lags when the logger is briefly starved of CPU (measured in a
full-graph run on a loaded 2-core machine: up to 0.35 s sim time, batches with equal stamps), while the
header stamps are the sim time of the cycle. A zero stamp (publisher left it unset), a stamp of another time
base (wall-clock stamps, > ``SIM_TIME_LIMIT_NS``, in a sim-time bag such as /rosout, or sim stamps in a
wall-clock bag), a stamp more than ``max_offset`` away from the receive time or a too short buffer falls back
to the receive time, so no message is ever rejected. Stamps ahead of the clock are kept: a request stamped
for later (a scheduled /sim/push) sits in the bag at the time it acts.

No time yet: on sim time the node clock reads 0 until the first /clock arrives. A message received then
is not stamped 0 (that put 531 messages 6.8 s before the rest and made ``starting_time`` 0): the stamper
returns None and the logger holds the message until the clock runs, then stamps it by the same rule
(header stamp if it is within ``max_offset`` of the clock, else the clock).
"""
from __future__ import annotations

import struct
from typing import Callable

from rosbags.typesys.store import Typestore

SIM_TIME_LIMIT_NS = 10**17      # ~3 years: sim clocks stay below, wall clocks (since 1970) are far above
_LE = struct.Struct('<iI')
_BE = struct.Struct('>iI')
STAMP_FIRST = ('std_msgs/msg/Header', 'builtin_interfaces/msg/Time')


def has_leading_stamp(typestore: Typestore, msgtype: str) -> bool:
    """True if the first field of ``msgtype`` is a Header or a Time."""
    try:
        fields = typestore.fielddefs[msgtype][1]
    except KeyError:
        return False
    if not fields:
        return False
    _name, (_kind, sub) = fields[0]
    return isinstance(sub, str) and sub in STAMP_FIRST


def stamp_ns(data: bytes) -> int:
    """Header/Time stamp [ns] at CDR offset 4; 0 if absent, unset or negative."""
    if len(data) < 12:
        return 0
    sec, nsec = (_LE if data[1] == 1 else _BE).unpack_from(data, 4)
    if sec < 0 or nsec >= 1_000_000_000:
        return 0
    return sec * 1_000_000_000 + nsec


def make_stamper(use_header: bool, receive_ns: Callable[[], int],
                 max_offset_ns: int = 10_000_000_000) -> Callable[[bytes], int | None]:
    """Function CDR bytes -> bag time [ns] for one topic; None while the clock reads 0 (hold the message).

    The header stamp is used only if ``|stamp - receive| <= max_offset_ns``: a message stamped in another time
    base (e.g. /rosout in wall time while the logger runs on sim time) gets the receive time instead, so one
    bag never mixes time bases.
    """
    if not use_header:
        return lambda data: receive_ns() or None

    def stamp(data: bytes) -> int | None:
        now = receive_ns()
        if not now:
            return None
        t = stamp_ns(data)
        same_base = (t < SIM_TIME_LIMIT_NS) == (now < SIM_TIME_LIMIT_NS)
        return t if t and same_base and abs(t - now) <= max_offset_ns else now
    return stamp
