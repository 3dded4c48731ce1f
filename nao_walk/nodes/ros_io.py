"""Small rclpy helpers shared by the walking nodes (QoS, stamps, parameters, spinning)."""
from __future__ import annotations

import math
from typing import Any, Callable

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# Control topics: reliable, shallow (the newest message is the one that matters; lockstep
# answers must not be dropped).
CONTROL_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                         reliability=ReliabilityPolicy.RELIABLE)
# Scheduled requests (cmd_vel_stamped): sent ahead of their stamp, every one must arrive, and a
# subscriber that matches late still gets those already sent.
SCHEDULE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)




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
    parameter values (so ``--ros-args -p swing.step_height_m:=0.03`` works)."""
    from nao_walk.description.resources import load_config
    from nao_walk.controller.walk_config import WalkConfig
    cfg = load_config('walk')
    for section in sections:
        values = cfg.get(section) or {}
        cfg[section] = {**values, **declare_section(node, section, values)}
    return WalkConfig.from_dict(cfg)


def finite(*values: float) -> bool:
    return all(isinstance(v, (int, float)) and math.isfinite(v) for v in values)


def spin_node(factory: Callable[[], Node], args=None) -> int:
    """Init rclpy, spin the node until SIGINT/shutdown, clean up; returns an exit code."""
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
    finally:
        if node is not None:
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0
