"""``nao_logger`` node: records the graph's topics (raw CDR) into crash-safe rosbag2/MCAP directories.

Parameters (defaults in ``config/logger.yaml``): output_dir, topics (globs), exclude (globs), autostart,
flush_period_s, max_bag_size_mb, max_bag_duration_s, chunk_size_kb, discovery_period_s, expected_topics,
topic_timeout_s, subscription_depth, max_queue_messages, max_queue_mb, max_held_messages, compress, bag_prefix,
stamp_source, max_stamp_offset_s, receive_mode, poll_period_s, robot_tf, robot_tf_period_s, diagnostics_period_s.

Health (``/diagnostics``, diagnostic_msgs/DiagnosticArray, every ``diagnostics_period_s`` on the steady clock,
stamped with the node clock): one status ``nao_logger`` — level OK while recording without losses, WARN when
messages were dropped (queue full) or lost on write errors earlier, ERROR while writes fail (disk full);
values recording, bag, written, dropped, lost_on_error, error_episodes, queue_messages, queue_mb, last_error.
A write-error episode (e.g. a full disk) gives one error line when it starts and one info line when writes
succeed again; in between, messages are counted as lost and the recorder retries every second.

Services (std_srvs/Trigger): ``~/start`` (new bag), ``~/stop`` (close it), ``~/split`` (next MCAP file of the bag).

Missing topics: every topic named without wildcards in ``topics`` (with ``topics: ['*']``: every topic of
``expected_topics``, the bridge's) that has no publisher ``topic_timeout_s`` after the start is reported
with one warning (and an info line once it appears), so a logger started next to a dead graph does not
record only /rosout in silence.

Robot model (``robot_tf``): from /joint_states, /odom and /sim/ground_truth/torso the logger computes /tf
(at most every ``robot_tf_period_s`` of bag time), /tf_static and /robot_description (see
:mod:`nao_logger.robot_tf`) and writes them into the bag as if they had been published (no ROS publisher:
rclpy here has no tf2_msgs).

Timestamps (``stamp_source``): ``header`` (default) = the bag (log) time of a message is its header stamp
(first field std_msgs/Header or builtin_interfaces/Time, read from the CDR bytes; see nao_logger.stamps);
messages without one (or with a zero stamp, or a stamp more than ``max_stamp_offset_s`` from the receive
time, i.e. another time base) get the receive time on the node clock. ``receive`` = always the receive time
(rosbag2 semantics). The node clock is sim time when ``use_sim_time`` is true, wall time otherwise; messages
that arrive while the sim clock still reads 0 (before the first /clock) are held (up to
``max_held_messages``) and stamped by the same rule once it runs, so no message gets bag time 0.
Header stamps always stay inside the messages.

Receiving (``receive_mode``): ``poll`` (default) = the raw subscriptions live on a second node that no
executor spins; a thread takes every waiting message of every subscription each ``poll_period_s`` (one
``take_message`` per message, no executor dispatch: about half the CPU of ``executor``). ``executor`` = one
rclpy callback per message (plus draining what else waits) and DDS message-lost events counted as drops.
Either way only bytes are enqueued; writing happens in the recorder's thread (not a control path).
Topic discovery runs on a steady-clock timer so it also works while sim time stands still.
QoS per topic: RELIABLE unless a publisher offers BEST_EFFORT; TRANSIENT_LOCAL if all publishers offer it;
KEEP_LAST(subscription_depth).
"""
from __future__ import annotations

import collections
import contextlib
import importlib
import threading
import time

import rclpy
from rcl_interfaces.msg import ParameterDescriptor, ParameterType
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from diagnostic_msgs.msg import DiagnosticArray
from std_srvs.srv import Trigger

from nao_walk.interfaces.parameters import refuse_live_changes
from nao_logger.health import recorder_status
from nao_logger.recorder import Recorder, RecorderError
from nao_logger.robot_tf import RobotRecorder
from nao_logger.selection import TopicSelection
from nao_logger.stamps import has_leading_stamp, make_stamper
from nao_logger.topic_watch import MissingTopics

_ARRAY = {'topics', 'exclude', 'expected_topics'}


def _defaults() -> dict:
    try:
        from nao_walk.description.resources import load_config
        return load_config('logger')
    except Exception:  # noqa: BLE001 - fall back to built-in defaults when config is not found
        return {'output_dir': 'bags', 'topics': ['*'], 'exclude': ['/parameter_events'], 'autostart': True,
                'flush_period_s': 1.0, 'max_bag_size_mb': 0.0, 'max_bag_duration_s': 0.0, 'chunk_size_kb': 1024.0,
                'discovery_period_s': 0.5, 'expected_topics': ['/clock', '/joint_states'], 'topic_timeout_s': 5.0,
                'subscription_depth': 1000, 'max_queue_messages': 1000000, 'max_queue_mb': 256.0,
                'max_held_messages': 100000, 'diagnostics_period_s': 1.0,
                'compress': True, 'bag_prefix': 'nao_', 'stamp_source': 'header',
                'max_stamp_offset_s': 3600.0, 'receive_mode': 'poll', 'poll_period_s': 0.005,
                'robot_tf': True, 'robot_tf_period_s': 0.02}


def message_class(msgtype: str):
    """Python class of ``pkg/msg/Type``; ImportError/AttributeError if not installed."""
    pkg, kind, name = msgtype.split('/')
    return getattr(importlib.import_module(f'{pkg}.{kind}'), name)


def _to_rosbags_qos(profile) -> Qos:
    def t(d):
        return QosTime(sec=int(d.nanoseconds // 1_000_000_000), nsec=int(d.nanoseconds % 1_000_000_000))
    return Qos(history=QosHistory(int(profile.history)), depth=int(profile.depth),
               reliability=QosReliability(int(profile.reliability)),
               durability=QosDurability(int(profile.durability)), deadline=t(profile.deadline),
               lifespan=t(profile.lifespan), liveliness=QosLiveliness(int(profile.liveliness)),
               liveliness_lease_duration=t(profile.liveliness_lease_duration),
               avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions))


class LoggerNode(Node):
    """Thin node: discovery + raw subscriptions + services around :class:`nao_logger.recorder.Recorder`."""

    def __init__(self, **kwargs) -> None:
        super().__init__('nao_logger', **kwargs)
        refuse_live_changes(self)      # parameters are read at start
        defaults = _defaults()
        for key, value in defaults.items():
            if key in _ARRAY:
                self.declare_parameter(key, list(value or []),
                                       ParameterDescriptor(type=ParameterType.PARAMETER_STRING_ARRAY))
            else:
                self.declare_parameter(key, value)
        p = {k: self.get_parameter(k).value for k in defaults}
        self.selection = TopicSelection.from_lists(p['topics'], p['exclude'])
        self.depth = max(1, int(p['subscription_depth']))
        if p['stamp_source'] not in ('header', 'receive'):
            self.get_logger().error(f"stamp_source must be 'header' or 'receive', got {p['stamp_source']!r}; "
                                    "using 'header'")
        self.use_header = p['stamp_source'] != 'receive'
        self.max_offset_ns = int(float(p['max_stamp_offset_s']) * 1e9)
        self._held: collections.deque = collections.deque(maxlen=max(1, int(p['max_held_messages'])))
        self._held_lock = threading.Lock()
        self.recorder = Recorder(
            p['output_dir'], flush_period_s=max(0.01, float(p['flush_period_s'])),
            max_bag_size_mb=float(p['max_bag_size_mb']), max_bag_duration_s=float(p['max_bag_duration_s']),
            chunk_size_kb=float(p['chunk_size_kb']), compress=bool(p['compress']),
            max_queue=int(p['max_queue_messages']), max_queue_mb=float(p['max_queue_mb']),
            prefix=str(p['bag_prefix']), on_error=self._log_recorder_error, on_info=self._log_recorder_info)
        self._subs: dict[str, object] = {}
        self.receive_mode = str(p['receive_mode'])
        self._poll_list: list = []
        self._rx = None
        if self.receive_mode == 'poll':
            # subscriptions live on a node no executor spins; a thread takes their messages every poll period
            self._rx = rclpy.create_node(f'{self.get_name()}_rx', context=self.context,
                                         use_global_arguments=False, start_parameter_services=False,
                                         enable_rosout=False)
            self._poll_period_s = max(0.0005, float(p['poll_period_s']))
            self._polling = True
            self._poller = threading.Thread(target=self._poll, name='nao_logger_rx', daemon=True)
            self._poller.start()
        elif self.receive_mode != 'executor':
            self.get_logger().error(f"receive_mode must be 'poll' or 'executor', got {self.receive_mode!r}; "
                                    "using 'executor'")
            self.receive_mode = 'executor'
        self._skipped: set[str] = set()
        self._clock = self.get_clock()
        self.watch = MissingTopics(p['topics'], p['expected_topics'], float(p['topic_timeout_s']))
        self._watch_t0 = time.monotonic()
        self.robot = None
        if p['robot_tf']:
            try:
                self.robot = RobotRecorder(self.recorder, float(p['robot_tf_period_s']))
            except Exception as err:  # noqa: BLE001 - URDF missing or unreadable: record without /tf
                self.get_logger().error(f'robot_tf disabled: {err}')
        self.create_service(Trigger, '~/start', self._srv_start)
        self.create_service(Trigger, '~/stop', self._srv_stop)
        self.create_service(Trigger, '~/split', self._srv_split)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._discovery = self.create_timer(float(p['discovery_period_s']), self._on_discovery, clock=steady)
        self._status = self.create_timer(10.0, self._log_status, clock=steady)
        self._pub_diag = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self._diag_timer = self.create_timer(max(0.05, float(p['diagnostics_period_s'])), self._publish_health,
                                             clock=steady)
        self.discover()
        if p['autostart']:
            self._start()

    # ------------------------------------------------------------ discovery
    def _qos_for(self, topic: str) -> tuple[QoSProfile, list[Qos]]:
        infos = self.get_publishers_info_by_topic(topic)
        profiles = [i.qos_profile for i in infos]
        best_effort = any(q.reliability == ReliabilityPolicy.BEST_EFFORT for q in profiles)
        latched = bool(profiles) and all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in profiles)
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=self.depth,
                         reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)
        offered = []
        for q in profiles:
            try:
                offered.append(_to_rosbags_qos(q))
            except (ValueError, TypeError):
                pass
        return qos, offered

    def discover(self) -> None:
        """Subscribe to every new topic that matches the selection."""
        generated = self.robot.topics if self.robot is not None else ()
        for topic, types in self.get_topic_names_and_types():
            if topic in self._subs or topic in self._skipped or not self.selection.matches(topic):
                continue
            if topic in generated:
                if self.get_publishers_info_by_topic(topic):
                    self.get_logger().warning(f'{topic} has a publisher in the graph: recording it instead '
                                              'of computing it')
                    self.robot.drop(topic)
                else:
                    continue
            msgtype = types[0]
            try:
                cls = message_class(msgtype)
                qos, offered = self._qos_for(topic)
                tid = self.recorder.add_topic(topic, msgtype, offered)
            except (RecorderError, ImportError, AttributeError, ValueError) as err:
                self._skipped.add(topic)
                self.get_logger().warning(f'not recording {topic} [{msgtype}]: {err}')
                continue
            push, clock = self.recorder.push, self._clock
            stamp = make_stamper(self.use_header and has_leading_stamp(self.recorder.typestore, msgtype),
                                 lambda: clock.now().nanoseconds, self.max_offset_ns)
            push = self._pusher(topic, tid, stamp)
            if self._rx is not None:
                sub = self._rx.create_subscription(cls, topic, lambda _d: None, qos, raw=True,
                                                   event_callbacks=SubscriptionEventCallbacks(
                                                       use_default_callbacks=False))
                self._subs[topic] = sub
                self._poll_list = self._poll_list + [(sub, push)]
                self.get_logger().info(f'recording {topic} [{msgtype}]')
                continue
            events = SubscriptionEventCallbacks(message_lost=self._on_lost, use_default_callbacks=False)
            holder: list = []
            self._subs[topic] = self.create_subscription(
                cls, topic, self._callback(push, holder), qos, raw=True, event_callbacks=events)
            holder.append(self._subs[topic])
            self.get_logger().info(f'recording {topic} [{msgtype}]')

    DRAIN_MAX = 50

    def _pusher(self, topic: str, tid: int, stamp):
        """Function raw bytes -> stamp, enqueue (or hold while the clock reads 0), feed the robot model."""
        push, held, robot = self.recorder.push, self._held, self.robot
        feed = robot.feeder(topic) if robot is not None else None

        def stamped(t: int, data: bytes) -> None:
            push(tid, t, data)
            if feed is not None:
                feed(t, data)

        def on_message(data: bytes) -> None:
            t = stamp(data)
            if t is None:
                with self._held_lock:
                    held.append((stamped, stamp, data))
                return
            if held:
                self._release_held()
            stamped(t, data)
        return on_message

    def _release_held(self) -> None:
        """Stamp and enqueue the messages held while the clock read 0 (in arrival order)."""
        with self._held_lock:
            while self._held:
                stamped, stamp, data = self._held[0]
                t = stamp(data)
                if t is None:
                    return
                self._held.popleft()
                stamped(t, data)

    def _poll(self) -> None:
        """receive_mode 'poll': take every waiting message of every subscription, sleep, repeat."""
        while self._polling:
            for sub, on_message in self._poll_list:
                try:
                    with sub.handle:
                        for _ in range(10_000):
                            taken = sub.handle.take_message(sub.msg_type, True)
                            if taken is None:
                                break
                            on_message(taken[0])
                except Exception:  # noqa: BLE001 - subscription destroyed / context shut down
                    if not self._polling:
                        return
            if self._held:
                self._release_held()
            time.sleep(self._poll_period_s)

    def _callback(self, on_message, holder: list):
        """Raw callback: enqueue, then take what else is already waiting on this subscription (<= DRAIN_MAX).

        Draining in the callback lets a logger that fell behind (CPU starved) catch up without one executor
        wait-set round per message; ``take_message`` is what rclpy's executor itself calls.
        """
        def callback(data: bytes) -> None:
            on_message(data)
            if not holder:
                return
            sub = holder[0]
            try:
                for _ in range(self.DRAIN_MAX):
                    with sub.handle:
                        taken = sub.handle.take_message(sub.msg_type, True)
                    if taken is None:
                        return
                    on_message(taken[0])
            except Exception:  # noqa: BLE001 - subscription destroyed or rclpy internals changed
                holder.clear()
        return callback

    def _on_discovery(self) -> None:
        """Steady timer: new topics, held messages (executor mode), warnings about missing topics."""
        self.discover()
        if self._held:
            self._release_held()
        missing, found = self.watch.check(time.monotonic() - self._watch_t0, self._subs)
        for topic in missing:
            self.get_logger().warning(
                f'{topic} not seen {self.watch.timeout_s:g} s after the start: no publisher (is the bridge '
                f'running, same ROS_DOMAIN_ID?); recording {len(self._subs)} topics: {", ".join(sorted(self._subs))}')
        for topic in found:
            self.get_logger().info(f'{topic} appeared, recording it')

    # One method per severity: rclpy binds a severity to each call site (a shared lambda line raises
    # "Logger severity cannot be changed between calls" on the second severity).
    def _log_recorder_error(self, text: str) -> None:
        self.get_logger().error(text)

    def _log_recorder_info(self, text: str) -> None:
        self.get_logger().info(text)

    def _log_status(self) -> None:
        """Every 10 s (steady clock) while recording: counters of the current bag."""
        r = self.recorder
        if r.recording:
            st = r.stats
            state = ', writes failing' if r.failing else ''
            self.get_logger().info(f'{st.bag.name}: {st.written} written, {st.dropped} dropped, '
                                   f'{st.lost_on_error} lost on write errors, queue {r.queue_messages}, '
                                   f'{len(self._subs)} topics{state}')

    def _publish_health(self) -> None:
        """/diagnostics: the recorder's state and counters (:mod:`nao_logger.health`)."""
        msg = DiagnosticArray(status=[recorder_status(self.recorder)])
        msg.header.stamp = self._clock.now().to_msg()
        self._pub_diag.publish(msg)

    def _on_lost(self, info) -> None:
        """DDS reported messages lost before they reached us (counted as dropped)."""
        self.recorder.stats.dropped += int(info.total_count_change)
        self.get_logger().warning(f'{info.total_count_change} messages lost in transport '
                                  f'(total {info.total_count})', throttle_duration_sec=5.0)

    # ------------------------------------------------------------- services
    def _start(self) -> tuple[bool, str]:
        try:
            return True, str(self.recorder.start())
        except RecorderError as err:
            self.get_logger().error(f'cannot start recording: {err}')
            return False, str(err)

    def _srv_start(self, _req, resp):
        resp.success, resp.message = self._start()
        return resp

    def _srv_stop(self, _req, resp):
        try:
            st = self.recorder.stop()
            resp.success, resp.message = True, f'{st.bag}: {st.written} messages, {st.dropped} dropped'
        except RecorderError as err:
            resp.success, resp.message = False, str(err)
        return resp

    def _srv_split(self, _req, resp):
        try:
            resp.success, resp.message = True, str(self.recorder.split())
        except RecorderError as err:
            self.get_logger().error(f'split failed: {err}')
            resp.success, resp.message = False, str(err)
        return resp

    def shutdown(self) -> None:
        """Close the bag cleanly (called on SIGINT/SIGTERM; the context may already be shut down)."""
        import sys
        if self._rx is not None:
            self._polling = False
            self._poller.join(timeout=2.0)
            self._poll_list = []
            with contextlib.suppress(Exception):
                self._rx.destroy_node()
        self.recorder.on_info = lambda m: print(f'[nao_logger] {m}', file=sys.stderr)
        self.recorder.on_error = lambda m: print(f'[nao_logger] ERROR {m}', file=sys.stderr)
        self.recorder.close()


def main(args=None) -> None:
    from rclpy.impl.implementation_singleton import rclpy_implementation
    from nao_walk.interfaces.discovery import default_to_localhost
    RCLError = rclpy_implementation.RCLError
    default_to_localhost()
    rclpy.init(args=args)
    node = LoggerNode()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RCLError:
        # SIGINT/SIGTERM can shut the context down while the executor builds its wait set
        if rclpy.ok():
            raise
    finally:
        node.shutdown()
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
