"""QoS profiles of the walking graph, as plain values (the nodes build rclpy profiles from them).

Control topics are reliable and shallow: the newest message is the one that matters, and a
lockstep answer must not be dropped. Depth 10 covers a burst of ten cycles in one wait.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class QosValues:
    depth: int
    reliable: bool
    transient_local: bool = False


CONTROL = QosValues(depth=10, reliable=True)
# Requests scheduled in sim time (cmd_vel_stamped): sent ahead, every one must arrive, and a
# subscriber that matches late still gets those already sent.
SCHEDULE = QosValues(depth=1000, reliable=True, transient_local=True)
