"""A controller node's input health on /diagnostics: rejected and clamped inputs per kind.

Each controller node owns one :class:`InputHealth`. ``reject`` counts a message that broke an input
contract (nothing of it was used) and ``clamp`` one that was limited; either logs at most one
warning per second (:mod:`nao_walk.interfaces.rejections`), so a flood of bad messages costs
neither disk nor cycle time. Every ``period_s`` of node time the node publishes a
diagnostic_msgs/DiagnosticArray on ``/diagnostics`` with one status named after the node (its
fully qualified name, so namespaced graphs stay apart): level OK, or WARN once anything was
rejected; values ``rejected``, ``rejected_<kind>``, ``clamped_<kind>`` and what the node adds.
"""
from __future__ import annotations

import time
from typing import Callable

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node

from nao_walk.interfaces.rejections import RejectionLog
from nao_walk.nodes.ros_io import CONTROL_QOS

DIAGNOSTICS = '/diagnostics'     # absolute by convention: one aggregated health topic


class InputHealth:
    """Rejection and clamp counters of ``node`` with throttled log lines and a /diagnostics status."""

    def __init__(self, node: Node, period_s: float = 1.0,
                 extra: Callable[[], dict[str, str]] | None = None) -> None:
        self._node = node
        self.rejected = RejectionLog(prefix='rejected')
        self.clamped = RejectionLog(prefix='clamped')
        self._extra = extra
        self._pub = node.create_publisher(DiagnosticArray, DIAGNOSTICS, CONTROL_QOS)
        node.create_timer(period_s, self.publish)     # node clock: follows /clock on sim time

    def reject(self, kind: str, text: str) -> None:
        """Count a rejected input of ``kind``; log ``text`` unless a line went out < 1 s ago."""
        line = self.rejected.record(kind, text, time.monotonic())
        if line is not None:
            self._node.get_logger().warning(f'rejected {line}')

    def clamp(self, kind: str, text: str) -> None:
        """Count an input of ``kind`` that was limited; log ``text`` at most once per second."""
        line = self.clamped.record(kind, text, time.monotonic())
        if line is not None:
            self._node.get_logger().warning(line)

    def status(self) -> DiagnosticStatus:
        values = {'rejected': str(self.rejected.total), **self.rejected.values(),
                  **self.clamped.values(), **(self._extra() if self._extra else {})}
        n = self.rejected.total
        level = DiagnosticStatus.WARN if n else DiagnosticStatus.OK
        name = self._node.get_fully_qualified_name()
        return DiagnosticStatus(level=level, name=name, hardware_id=name,
                                message=f'{n} inputs rejected' if n else 'inputs ok',
                                values=[KeyValue(key=k, value=v) for k, v in values.items()])

    def publish(self) -> None:
        msg = DiagnosticArray()
        msg.header.stamp = self._node.get_clock().now().to_msg()
        msg.status = [self.status()]
        self._pub.publish(msg)
