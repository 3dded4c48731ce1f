"""Small rclpy helpers shared by the walking nodes (QoS, stamps, parameters, spinning)."""
from __future__ import annotations

import signal
from typing import Any, Callable, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from nao_walk.interfaces import qos
from nao_walk.interfaces.discovery import default_to_localhost


def qos_profile(values: qos.QosValues) -> QoSProfile:
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=values.depth,
                      reliability=ReliabilityPolicy.RELIABLE if values.reliable
                      else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if values.transient_local
                      else DurabilityPolicy.VOLATILE)


CONTROL_QOS = qos_profile(qos.CONTROL)
SCHEDULE_QOS = qos_profile(qos.SCHEDULE)


def declare_section(node: Node, section: str, defaults: dict[str, Any]) -> dict[str, Any]:
    """Declare ``<section>.<key>`` parameters with ``defaults``; return the current values."""
    out = {}
    for key, value in defaults.items():
        if isinstance(value, (dict, list)) or value is None:
            continue
        name = f'{section}.{key}'
        out[key] = node.declare_parameter(name, value).value
    return out


def walk_config_parameters(node: Node, sections: tuple[str, ...]):
    """Declare every key of the given ``config/walk.yaml`` sections as a ROS parameter
    ``<section>.<key>`` (default = the YAML value) and build the :class:`WalkConfig` from the
    parameter values (so ``--ros-args -p swing.step_height_m:=0.03`` works). The parameter
    ``config_overlay`` (a path or a name under config/, e.g. ``tuned/walk``) applies a partial
    walk.yaml first (:func:`~nao_walk.controller.walk_config.read_overrides`)."""
    from nao_walk.description.resources import load_config
    from nao_walk.controller.walk_config import WalkConfig, read_overrides
    cfg = load_config('walk')
    # an overlay (a partial walk.yaml such as the tuner's config/tuned/*.yaml) replaces the
    # shipped values before they become the parameters' defaults
    if not node.has_parameter('config_overlay'):
        node.declare_parameter('config_overlay', '')
    overlay = str(node.get_parameter('config_overlay').value or '')
    for section, values in (read_overrides(overlay) if overlay else {}).items():
        cfg[section] = {**(cfg.get(section) or {}), **values}
    for section in sections:
        values = cfg.get(section) or {}
        cfg[section] = {**values, **declare_section(node, section, values)}
    return WalkConfig.from_dict(cfg)


def _interrupted(exc: BaseException) -> bool:
    """The error is a KeyboardInterrupt that pybind11 turned into a RuntimeError."""
    return ('Unable to convert function return value' in str(exc) or 'KeyboardInterrupt' in str(exc)
            or isinstance(exc.__cause__ or exc.__context__, KeyboardInterrupt))


def heard(publisher: Any) -> bool:
    """A subscription is matched to ``publisher`` (a Publisher or a wrapper of one): a message
    for nobody need not be built."""
    return publisher.get_subscription_count() > 0


class SkipUnheard:
    """A volatile publisher that converts and sends a message only while a subscription is
    matched. DDS drops a volatile message no reader is matched to, so what subscribers receive
    is unchanged; the conversion to C is what is saved (15 µs for a Float64, 100 µs for an
    Odometry with its covariances, against 2.5 µs for the matched count)."""

    def __init__(self, publisher: Publisher) -> None:
        self._publisher = publisher

    def publish(self, msg: Any) -> None:
        if heard(self._publisher):
            self._publisher.publish(msg)

    def __getattr__(self, name: str) -> Any:       # topic_name, get_subscription_count, ...
        return getattr(self._publisher, name)


def skip_unheard(node: Node) -> None:
    """Wrap every volatile publisher attribute of ``node`` in :class:`SkipUnheard` (transient
    local ones keep their history for late subscribers and stay as they are)."""
    for name, value in list(vars(node).items()):
        if (isinstance(value, Publisher)
                and value.qos_profile.durability != DurabilityPolicy.TRANSIENT_LOCAL):
            setattr(node, name, SkipUnheard(value))


SPIN_POLL_S = 0.1     # longest wait of one spin_once: how soon a stop request is seen [s]


def events_executor(context=None):
    """rclpy's events executor (C++ event queue: no wait set rebuilt per callback, which in the
    default executor costs more than the controller's math per message).

    Only its ``spin_once`` is used: with the Jazzy rclpy 7.1 wheels its ``spin()`` never ran a
    callback here (the process busy-waited and ignored SIGINT), while ``spin_once`` runs
    subscriptions, services and node-clock (sim time) timers like the default executor."""
    from rclpy.experimental import EventsExecutor
    return EventsExecutor(context=context)


def spin_nodes(factory: Callable[[], Sequence[Node]], args=None, events: bool = True) -> int:
    """Init rclpy (localhost discovery unless the environment says otherwise), spin the nodes
    ``factory`` builds in one events executor until SIGINT/SIGTERM or shutdown, clean up;
    returns an exit code. Their publishers skip unheard messages
    (:func:`skip_unheard`).

    A signal only sets a flag that the loop checks between waits: the context stays valid until
    the running callback has finished, so a callback never publishes into a shut-down context."""
    stop = {'requested': False}

    def request_stop(signum, frame) -> None:
        stop['requested'] = True

    default_to_localhost()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    previous = {sig: signal.signal(sig, request_stop) for sig in (signal.SIGINT, signal.SIGTERM)}
    # events=False: the default executor, for nodes that call services (with these wheels the
    # events executor's spin_once failed with "SystemError: null argument to internal routine"
    # in goal_walker, which calls /walk/start and /walk/stop)
    executor = events_executor() if events else SingleThreadedExecutor()
    nodes: Sequence[Node] = ()
    try:
        nodes = factory()
        for node in nodes:
            skip_unheard(node)
            executor.add_node(node)
        while rclpy.ok() and not stop['requested']:
            executor.spin_once(timeout_sec=SPIN_POLL_S)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError as exc:
        # an interrupt inside a C++ call (take_message converting a message) can surface as
        # pybind11's "Unable to convert function return value" RuntimeError
        if rclpy.ok() and not _interrupted(exc):
            raise
    finally:
        for node in nodes:
            executor.remove_node(node)
        executor.shutdown()
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return 0


def spin_node(factory: Callable[[], Node], args=None, events: bool = True) -> int:
    """:func:`spin_nodes` for one node."""
    return spin_nodes(lambda: (factory(),), args, events)
