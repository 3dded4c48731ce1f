"""``walking_controller``: the four controller nodes composed in one process.

``state_estimator``, ``lipm_model``, ``walking_engine`` and ``kinematics`` stay separate nodes
(own names, parameters, topics and services, the same classes as their own executables), but
share one process and one executor, and the chain of one cycle is handed over in process:

    sensors (DDS) → state_estimator → lipm_model → walking_engine → kinematics → joint_commands

Every chain message is still published to matched subscribers (the logger, bag viewers and
other processes see the same topics; nothing is converted for a topic nobody listens to), but the next node of the chain gets it by a direct call right after the publish
instead of a DDS delivery and an executor wake-up: one cycle costs two process hops (bridge →
controller → bridge) instead of five, and the order of the feedback (the engine's
walk/gait_command before its walk/targets) holds by construction. Per cycle, in order: the
estimator's walk/com_state runs the model, the model's walk/lipm runs the engine, the engine's
walk/gait_command updates model and estimator for the next cycle, its walk/targets run the
kinematics.

With ``use_sim_time`` the four nodes follow one ``/clock`` subscription (:func:`share_clock`).

Run it instead of the four node executables (``--ros-args`` apply to all four nodes, e.g.
``-r __ns:=/nao1 -p use_sim_time:=true``).
"""
from __future__ import annotations

from typing import Any, Callable

from nao_walk.nodes.kinematics_node import KinematicsNode
from nao_walk.nodes.lipm_model_node import LipmModelNode
from nao_walk.nodes.ros_io import SkipUnheard, spin_nodes
from nao_walk.nodes.state_estimator_node import StateEstimatorNode
from nao_walk.nodes.walking_engine_node import WalkingEngineNode


class HandOver:
    """A publisher that, after publishing, calls the in-process subscribers of its topic."""

    def __init__(self, publisher: Any, *handlers: Callable[[Any], None]) -> None:
        self._publisher = SkipUnheard(publisher)      # the hand-over does not need DDS
        self._handlers = handlers

    def publish(self, msg: Any) -> None:
        self._publisher.publish(msg)
        for handler in self._handlers:
            handler(msg)

    def __getattr__(self, name: str) -> Any:       # topic_name, get_subscription_count, ...
        return getattr(self._publisher, name)


def share_clock(nodes) -> bool:
    """Drive the clocks of ``nodes`` from the first node's ``/clock`` subscription.

    With ``use_sim_time`` every rclpy node subscribes to ``/clock`` itself, so one process of
    four nodes takes, converts and dispatches the same message four times per cycle. rclpy has
    no public handle on a node's time source, hence the private ``_time_source``; without it
    (another rclpy) or when the nodes disagree on ``use_sim_time`` nothing is changed.
    Returns whether the clocks are shared."""
    sources = [getattr(node, '_time_source', None) for node in nodes]
    sim_time = {bool(node.get_parameter('use_sim_time').value) for node in nodes}
    if len(nodes) < 2 or any(s is None for s in sources) or sim_time != {True}:
        return False
    first = sources[0]
    for node, source in zip(nodes[1:], sources[1:]):
        source.detach_node()                 # drops that node's /clock subscription
        first.attach_clock(node.get_clock())
    return True


class WalkingController:
    """The composed nodes (see the module docstring)."""

    def __init__(self) -> None:
        self.estimator = StateEstimatorNode(local_chain=True)
        self.model = LipmModelNode(local_chain=True)
        self.engine = WalkingEngineNode(local_chain=True)
        self.kinematics = KinematicsNode(local_chain=True)
        self.estimator.pub_com = HandOver(self.estimator.pub_com, self.model.on_com_state)
        self.model.pub_lipm = HandOver(self.model.pub_lipm, self.engine.on_lipm)
        self.engine.pub_command = HandOver(self.engine.pub_command, self.model.on_command,
                                           self.estimator.on_feedback)
        self.engine.pub_targets = HandOver(self.engine.pub_targets, self.kinematics.on_targets)
        share_clock(self.nodes)

    @property
    def nodes(self) -> tuple:
        return (self.estimator, self.model, self.engine, self.kinematics)

    def destroy(self) -> None:
        for node in self.nodes:
            node.destroy_node()


def main(args=None) -> int:
    # the nodes keep the hand-over chain alive (HandOver publishers), spin_nodes destroys them
    return spin_nodes(lambda: WalkingController().nodes, args)


if __name__ == '__main__':
    raise SystemExit(main())
