"""``nao_bag replay``: republish a bag's messages as raw CDR at the recorded rate (or a factor).

* Timing: message k is published at wall time ``w0 + (t_k - t_0) / rate`` (``t`` = bag time); the wait uses
  ``time.sleep`` on the monotonic clock (a tool, not a control path).
* ``/clock`` (rosgraph_msgs/Clock) is generated at ``clock_hz`` of bag time (default 100 Hz, like
  ``ros2 bag play --clock 100``): ticks at t_0, t_0 + 1/clock_hz, ... each published before the messages at or
  after its time, so consumers with ``use_sim_time`` follow the bag; a recorded ``/clock`` topic is not
  replayed then (``clock_hz=0`` disables the generated clock and replays the recorded one).
* ``loop``: start again at the end (bag time restarts, consumers see /clock jump back).
* ``topics``: globs (``nao_logger.selection``).
* ``wait_for_subscribers_s``: before the first message wait (up to that long) until every data topic has a
  subscriber, so nothing is published into the void.
QoS: RELIABLE, KEEP_LAST(100), and TRANSIENT_LOCAL for topics whose recorded publishers all offered it.
"""
from __future__ import annotations

import time
from typing import Callable, Iterable, Iterator, Sequence

from nao_logger.bag_read import open_bag, select_topics

CLOCK = '/clock'


class ReplayError(ValueError):
    """Bad replay options."""


def wall_offsets(t_ns: Sequence[int], rate: float) -> list[float]:
    """Wall-time offsets [s] of messages with bag times ``t_ns`` replayed at ``rate`` (1 = recorded speed)."""
    if not rate > 0:
        raise ReplayError(f'rate must be > 0, got {rate}')
    if not t_ns:
        return []
    t0 = t_ns[0]
    return [(t - t0) / 1e9 / rate for t in t_ns]


def paced(items: Iterable[tuple[str, int, bytes]], rate: float, *, clock_hz: float,
          sleep: Callable[[float], None] = time.sleep, now: Callable[[], float] = time.monotonic,
          ) -> Iterator[tuple[str, int, bytes | None]]:
    """Yield (topic, t_ns, data) at their wall times; interleaves (CLOCK, t_ns, None) ticks.

    Ticks are at t_0 + k / clock_hz (bag time) only, never per message: every tick <= t is yielded before
    a message at t."""
    if not rate > 0:
        raise ReplayError(f'rate must be > 0, got {rate}')
    w0 = now()
    t0 = None
    tick_ns = int(1e9 / clock_hz) if clock_hz > 0 else 0
    next_tick = None
    for topic, t_ns, data in items:
        if t0 is None:
            t0, next_tick = t_ns, t_ns
        if tick_ns:
            while next_tick <= t_ns:
                _wait(w0 + (next_tick - t0) / 1e9 / rate, sleep, now)
                yield CLOCK, next_tick, None
                next_tick += tick_ns
        _wait(w0 + (t_ns - t0) / 1e9 / rate, sleep, now)
        yield topic, t_ns, data


def _wait(target: float, sleep: Callable[[float], None], now: Callable[[], float]) -> None:
    delay = target - now()
    if delay > 0:
        sleep(delay)


def bag_items(path, topics: Sequence[str] | None, skip_clock: bool):
    """(topic -> (msgtype, offered qos list), iterator factory of (topic, t_ns, raw bytes))."""
    with open_bag(path) as reader:
        chosen = select_topics(reader, topics)
        if skip_clock:
            chosen = [t for t in chosen if t != CLOCK]
        info = {c.topic: (c.msgtype, list(getattr(c.ext, 'offered_qos_profiles', []) or []))
                for c in reader.connections if c.topic in chosen}

    def items():
        with open_bag(path) as reader:
            conns = [c for c in reader.connections if c.topic in info]
            for conn, t_ns, raw in reader.messages(connections=conns):
                yield conn.topic, t_ns, bytes(raw)
    return info, items


def replay(path, *, rate: float = 1.0, topics: Sequence[str] | None = None, loop: bool = False,
           clock_hz: float = 100.0, node=None, max_loops: int | None = None,
           wait_for_subscribers_s: float = 0.0) -> int:
    """Republish (needs rclpy; ``node`` = an existing rclpy node or None to create one). Returns count."""
    import rclpy
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock

    from rclpy.impl.implementation_singleton import rclpy_implementation

    from nao_logger.logger_node import message_class
    RCLError = rclpy_implementation.RCLError

    from rosbags.interfaces import QosDurability
    info, items = bag_items(path, topics, skip_clock=clock_hz > 0)
    own = node is None
    if own:
        node = rclpy.create_node('nao_bag_replay')
    pubs = {}
    for topic, (msgtype, offered) in info.items():
        # rosbags' QoS policies are Enums (no int()): compare members
        latched = bool(offered) and all(q.durability == QosDurability.TRANSIENT_LOCAL for q in offered)
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)
        pubs[topic] = node.create_publisher(message_class(msgtype), topic, qos)
    clock_pub = node.create_publisher(Clock, CLOCK, QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)) \
        if clock_hz > 0 else None
    deadline = time.monotonic() + wait_for_subscribers_s
    while time.monotonic() < deadline and not all(p.get_subscription_count() > 0 for p in pubs.values()):
        time.sleep(0.02)
    count = 0
    loops = 0
    try:
        while True:
            for topic, t_ns, data in paced(items(), rate, clock_hz=clock_hz):
                if not node.context.ok():      # SIGINT/SIGTERM shut the context down: stop quietly
                    return count
                try:
                    if data is None:
                        msg = Clock()
                        msg.clock.sec, msg.clock.nanosec = divmod(t_ns, 1_000_000_000)
                        clock_pub.publish(msg)
                    else:
                        pubs[topic].publish(data)
                        count += 1
                except RCLError:
                    if node.context.ok():
                        raise
                    return count               # the signal came between the check and publish
            loops += 1
            if not loop or (max_loops is not None and loops >= max_loops) or not node.context.ok():
                break
    finally:
        from rclpy.duration import Duration
        if node.context.ok():
            for pub in pubs.values():  # reliable delivery of the last messages before the node goes away
                pub.wait_for_all_acked(Duration(seconds=2.0))
        if own:
            node.destroy_node()
    return count
