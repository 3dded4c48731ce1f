"""QoS profiles of the walking graph, as plain values (the nodes build rclpy profiles from them).

Control topics are reliable: a lockstep answer must not be dropped. In normal operation at most
one message per cycle and topic waits; depth 100 keeps the real message of a cycle when someone
floods the same topic with bad ones (a KEEP_LAST reader drops its oldest samples, whoever sent
them: at depth 10 a 0.2 s burst displaced chain messages and stalled the lockstep).
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class QosValues:
    depth: int
    reliable: bool
    transient_local: bool = False


CONTROL = QosValues(depth=100, reliable=True)
# Requests scheduled in sim time (cmd_vel_stamped): sent ahead, every one must arrive, and a
# subscriber that matches late still gets those already sent.
SCHEDULE = QosValues(depth=1000, reliable=True, transient_local=True)
