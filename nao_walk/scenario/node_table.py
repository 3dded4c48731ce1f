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
    role: str                  # 'bridge' | 'fake' | 'robot_bridge' | 'walking' | 'goal' | 'logger'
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

# ``--bridge lola|naoqi``: the sim_bridge entry is replaced by a protocol fake (the MuJoCo NAO behind
# the robot's interface, with ground truth) and the real-robot bridge that talks to it.
ROBOT_BRIDGES: dict[str, tuple[NodeEntry, ...]] = {
    'lola': (NodeEntry('fake_lola', 'nao_sim_bridge.lola.fake', 'fake', use_sim_time=False),
             NodeEntry('lola_bridge', 'nao_sim_bridge.lola.bridge_node', 'robot_bridge',
                       use_sim_time=False)),
    'naoqi': (NodeEntry('fake_naoqi', 'nao_sim_bridge.naoqi.fake', 'fake', use_sim_time=False),
              NodeEntry('naoqi_bridge', 'nao_sim_bridge.naoqi.bridge_node', 'robot_bridge',
                        use_sim_time=False)),
}
BRIDGES = ('sim', *ROBOT_BRIDGES)
