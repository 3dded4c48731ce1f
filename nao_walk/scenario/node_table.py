"""The processes of the walking graph that a scenario run starts (pure data).

Each entry runs ``python -m <module>``; the entry name is the ROS node name the runner waits for.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class NodeEntry:
    """One process of the graph: ``module.main()`` run with the venv's interpreter."""

    name: str                  # entry name = expected ROS node name
    module: str
    role: str                  # 'bridge' | 'walking' | 'goal' | 'logger'
    use_sim_time: bool = True


DEFAULT_NODES: tuple[NodeEntry, ...] = (
    NodeEntry('sim_bridge', 'nao_sim_bridge.bridge_node', 'bridge', use_sim_time=False),
    NodeEntry('state_estimator', 'nao_walk.nodes.state_estimator_node', 'walking'),
    NodeEntry('lipm_model', 'nao_walk.nodes.lipm_model_node', 'walking'),
    NodeEntry('walking_engine', 'nao_walk.nodes.walking_engine_node', 'walking'),
    NodeEntry('kinematics', 'nao_walk.nodes.kinematics_node', 'walking'),
    NodeEntry('goal_walker', 'nao_walk.nodes.goal_walker_node', 'goal'),
    NodeEntry('nao_logger', 'nao_logger.logger_node', 'logger'),
)
NODE_NAMES = tuple(n.name for n in DEFAULT_NODES)
# started only when a scenario needs it (goal events): the default selection leaves it out
ON_DEMAND = ('goal_walker',)
DEFAULT_SELECTION = tuple(n for n in NODE_NAMES if n not in ON_DEMAND)
