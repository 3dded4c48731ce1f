"""The composed controller's shared clock (``nao_walk.nodes.walking_controller.share_clock``):
with ``use_sim_time`` the nodes of one process follow one ``/clock`` subscription instead of
one each, and every node's clock still reads the published sim time (real rclpy nodes in one
process, a fresh domain)."""
from __future__ import annotations

import random
import time

import rclpy
from builtin_interfaces.msg import Time as TimeMsg
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from nao_walk.interfaces.discovery import default_to_localhost
from nao_walk.nodes.walking_controller import share_clock


def _nodes(ctx, names, sim_time=True):
    return [rclpy.create_node(n, context=ctx, parameter_overrides=[
        Parameter('use_sim_time', value=sim_time)]) for n in names]


def _clock_readers(node) -> int:
    return sum(1 for info in node.get_subscriptions_info_by_topic('/clock')
               if info.node_name.startswith('clock_'))


def test_nodes_share_one_clock_subscription_and_all_follow_it():
    default_to_localhost()
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=random.randint(120, 220))
    nodes = _nodes(ctx, ('clock_a', 'clock_b', 'clock_c'))
    source = rclpy.create_node('sim_clock', context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    try:
        assert _clock_readers(source) == 3
        assert share_clock(nodes)
        for node in nodes + [source]:
            ex.add_node(node)
        assert _clock_readers(source) == 1
        pub = source.create_publisher(Clock, '/clock',
                                      QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE))
        deadline = time.monotonic() + 10.0
        while pub.get_subscription_count() < 1 and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
        want_ns = 12 * 1_000_000_000 + 340_000_000
        deadline = time.monotonic() + 10.0
        while (any(n.get_clock().now().nanoseconds != want_ns for n in nodes)
               and time.monotonic() < deadline):
            pub.publish(Clock(clock=TimeMsg(sec=12, nanosec=340_000_000)))
            ex.spin_once(timeout_sec=0.05)
        assert [n.get_clock().now().nanoseconds for n in nodes] == [want_ns] * 3
    finally:
        ex.shutdown()
        for node in nodes + [source]:
            node.destroy_node()
        rclpy.shutdown(context=ctx)


def test_wall_time_nodes_are_left_alone():
    default_to_localhost()
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=random.randint(120, 220))
    nodes = _nodes(ctx, ('clock_a', 'clock_b'), sim_time=False)
    mixed = nodes + _nodes(ctx, ('clock_c',))
    try:
        assert not share_clock(nodes)
        assert not share_clock(mixed)        # one node on sim time: nothing shared
        assert _clock_readers(nodes[0]) == 1
    finally:
        for node in mixed:
            node.destroy_node()
        rclpy.shutdown(context=ctx)
