"""Run-time parameter changes: refused with a reason, never answered "successful" and ignored.

Every node of the project reads its parameters once, when it starts (they become the
configuration of its core objects). Without a callback, ``ros2 param set`` would answer
"successful" for a change that never takes effect, and a live ``use_sim_time`` change would
switch a lockstep node's clock mid-walk. :func:`refuse_live_changes` registers a callback that
lets declarations through (a parameter not yet declared) and refuses every change of a declared
parameter, naming it and saying how to apply it.
"""
from __future__ import annotations

from typing import Any, Iterable

from rcl_interfaces.msg import SetParametersResult

HOW_TO_APPLY = 'restart the node with --ros-args -p <name>:=<value> (or a config file)'


def refuse_live_changes(node: Any) -> None:
    """Refuse ``set_parameters`` on the already declared parameters of ``node`` (an rclpy
    Node); register before or after declaring, declarations pass either way."""

    def check(parameters: Iterable[Any]) -> SetParametersResult:
        changed = [p.name for p in parameters if node.has_parameter(p.name)]
        if not changed:
            return SetParametersResult(successful=True)
        reason = f'{", ".join(changed)}: read when the node starts; {HOW_TO_APPLY}'
        node.get_logger().warning(f'parameter change refused: {reason}')
        return SetParametersResult(successful=False, reason=reason)

    node.add_on_set_parameters_callback(check)
