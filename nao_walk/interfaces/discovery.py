"""Discovery range of the graph's processes: localhost only unless the environment says otherwise.

ROS 2 Jazzy discovers every participant on the subnet by default, so two NAO graphs on one lab
network (same ROS_DOMAIN_ID) would see, and command, each other. Every entry point of this project
that creates a ROS context calls :func:`default_to_localhost` first (rcl reads the variable when
``rclpy.init`` creates the context, so it must run before). An explicit setting always wins:
``ROS_AUTOMATIC_DISCOVERY_RANGE`` (SUBNET, LOCALHOST, OFF, SYSTEM_DEFAULT) or the deprecated
``ROS_LOCALHOST_ONLY``. Across machines (e.g. an off-board controller and the robot's bridge):
``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET`` on both, or keep LOCALHOST and list the other host in
``ROS_STATIC_PEERS`` (semicolon-separated addresses) on both.

:func:`links_matched` is the start-up rule of a lockstep run: discovery is not matching, and what
one participant has discovered another may not have yet, so a writer counts as connected only when
the named reader nodes are discovered on its topic and every discovered reader is matched.
"""
from __future__ import annotations

import os
from typing import Any, MutableMapping, Sequence

RANGE_VARIABLE = 'ROS_AUTOMATIC_DISCOVERY_RANGE'
LEGACY_VARIABLE = 'ROS_LOCALHOST_ONLY'
DEFAULT_RANGE = 'LOCALHOST'


def default_to_localhost(environ: MutableMapping[str, str] = os.environ) -> str:
    """Set ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` in ``environ`` unless it or
    ``ROS_LOCALHOST_ONLY`` is set (to a non-empty value); returns the range now in force
    ('' = decided by ROS_LOCALHOST_ONLY)."""
    explicit = environ.get(RANGE_VARIABLE, '').strip()
    if explicit:
        return explicit
    if environ.get(LEGACY_VARIABLE, '').strip():
        return ''
    environ[RANGE_VARIABLE] = DEFAULT_RANGE
    return DEFAULT_RANGE


def links_matched(node: Any, links: Sequence[tuple[Any, Sequence[str]]], at_least: int = 1) -> bool:
    """For every (publisher, reader node names) of ``node`` (an rclpy Node): those nodes'
    subscriptions are discovered on the publisher's topic, and the publisher has matched every
    subscriber discovered there and at least ``at_least``."""
    for pub, readers in links:
        infos = node.get_subscriptions_info_by_topic(pub.topic_name)
        if not set(readers) <= {info.node_name for info in infos}:
            return False
        if pub.get_subscription_count() < max(at_least, len(infos)):
            return False
    return True
