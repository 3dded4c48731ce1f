"""A controller node's input health on /diagnostics: rejected and clamped inputs per kind.

Each controller node owns one :class:`InputHealth`. ``reject`` counts a message that broke an input
contract (nothing of it was used) and ``clamp`` one that was limited; either logs at most one
warning per second (:mod:`nao_walk.interfaces.rejections`), so a flood of bad messages costs
neither disk nor cycle time. Every ``period_s`` (steady clock: also while a lockstep simulation
holds its clock before cycle 0) the node publishes a diagnostic_msgs/DiagnosticArray on
``diagnostics`` (relative: /diagnostics in the root namespace) with one status named after the
node (its fully qualified name): level OK, or WARN once anything was rejected; values
``rejected``, ``rejected_<kind>``, ``clamped_<kind>``, ``chain_matched`` and what the node adds.

``chain_matched`` is "true" once every writer of the node's links in the walking chain has
discovered the nodes that read the link (``topics.CHAIN_READERS``) and matched every subscriber it
discovered on the topic (:func:`nao_walk.interfaces.discovery.links_matched`, the rule the bridge
applies to its sensor writers too). A message published before its writer matched a reader never
reaches that reader, so the first cycle of a lockstep run could otherwise be lost between two
nodes. ``nao_scenario`` releases cycle 0 only once every controller node says "true".
"""
from __future__ import annotations

import time
from typing import Any, Callable, Sequence

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from nao_walk.interfaces import topics as wt
from nao_walk.interfaces.discovery import links_matched
from nao_walk.interfaces.rejections import RejectionLog
from nao_walk.nodes.ros_io import CONTROL_QOS

DIAGNOSTICS = 'diagnostics'      # relative like every topic of the graph: /diagnostics, /nao1/diagnostics


def chain_links(*publishers) -> list[tuple[Any, tuple[str, ...]]]:
    """(publisher, the chain's reader nodes of its topic) for :class:`InputHealth`'s ``chain``;
    a topic outside ``CHAIN_READERS`` (e.g. /joint_commands to whichever bridge) names none."""
    out = []
    for pub in publishers:
        name = pub.topic_name
        readers = next((r for topic, r in wt.CHAIN_READERS.items()
                        if name == topic or name.endswith(topic)), ())
        out.append((pub, readers))
    return out


class InputHealth:
    """Rejection and clamp counters of ``node`` with throttled log lines and a /diagnostics status;
    ``chain``: the node's publishers that feed the next node of the walking chain, with the
    reader nodes each must have matched (:func:`chain_links`)."""

    def __init__(self, node: Node, period_s: float = 1.0,
                 extra: Callable[[], dict[str, str]] | None = None,
                 chain: Sequence = ()) -> None:
        self._node = node
        self.rejected = RejectionLog(prefix='rejected')
        self.clamped = RejectionLog(prefix='clamped')
        self._extra = extra
        self._chain = tuple(chain)
        self._matched = not self._chain
        self._pub = node.create_publisher(DiagnosticArray, DIAGNOSTICS, CONTROL_QOS)
        # steady clock: the health (and chain_matched) also flows while the sim clock is held
        self._timer = node.create_timer(period_s, self.publish,
                                        clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._fast = node.create_timer(0.1, self._until_matched,
                                       clock=Clock(clock_type=ClockType.STEADY_TIME))

    @property
    def chain_matched(self) -> bool:
        """Whether the chain writers have matched every discovered subscriber (checked on each
        status; stays true once reached: later subscribers are not part of the start)."""
        if not self._matched:
            self._matched = links_matched(self._node, self._chain)
        return self._matched

    def _until_matched(self) -> None:
        """Start-up: a status every 0.1 s until the chain is matched, so the runner waits briefly."""
        self.publish()
        if self._matched:
            self._fast.cancel()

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
                  **self.clamped.values(), 'chain_matched': str(self.chain_matched).lower(),
                  **(self._extra() if self._extra else {})}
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
