"""Message stamps as integer nanoseconds of the node clock (sim time under use_sim_time).

The lockstep matches answers to cycles by stamp, so stamps are compared as integers, never as
floats. Seconds are ``ns * 1e-9`` everywhere (nodes and the in-process loop alike), so the
same stamp gives the same float in every process (``sec + nanosec * 1e-9`` rounds differently).
"""
from __future__ import annotations

from builtin_interfaces.msg import Time

NS_PER_S = 1_000_000_000


def stamp_to_ns(stamp: Time) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time."""
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def ns_to_stamp(ns: int) -> Time:
    """builtin_interfaces/Time of integer nanoseconds (>= 0)."""
    sec, nanosec = divmod(int(ns), NS_PER_S)
    return Time(sec=sec, nanosec=nanosec)


def stamp_to_s(stamp: Time) -> float:
    """Seconds of a stamp as integer ns x 1e-9 (for arithmetic; compare with stamp_to_ns)."""
    return stamp_to_ns(stamp) * 1e-9
