"""Small rclpy helpers shared by the walking nodes (QoS, stamps, parameters, spinning)."""
from __future__ import annotations

from typing import Any, Callable

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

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


def spin_node(factory: Callable[[], Node], args=None) -> int:
    """Init rclpy (localhost discovery unless the environment says otherwise), spin the node until
    SIGINT/shutdown, clean up; returns an exit code."""
    default_to_localhost()
    rclpy.init(args=args)
    node = None
    try:
        node = factory()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except rclpy_implementation.RCLError:
        # SIGINT/SIGTERM can shut the context down while the executor builds its wait set
        if rclpy.ok():
            raise
    except RuntimeError as exc:
        # SIGINT inside a C++ call (take_message converting a message) surfaces as pybind11's
        # "Unable to convert function return value" RuntimeError instead of KeyboardInterrupt
        if rclpy.ok() and not _interrupted(exc):
            raise
    finally:
        if node is not None:
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0
