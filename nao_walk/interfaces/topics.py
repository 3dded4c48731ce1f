"""Topic and service names of the walking graph, their message types and the support codes.

Names are given as they appear in the root namespace (bags, analyses, the README). The nodes
subscribe and publish :func:`relative` names ('walk/lipm'), so a whole graph runs in a namespace
with ``--ros-args -r __ns:=/nao1`` (topics /nao1/walk/lipm, services /nao1/walk/start); /clock
stays global. All stamps are sim time of the DCM cycle that produced the data.

The per-cycle records of /walk/lipm, /walk/gait_command and /walk/targets are defined once in
:mod:`nao_walk.interfaces.records` (sensor_msgs/JointState name/value pairs).
"""
from __future__ import annotations

from nao_walk.description.names import SOLE_FRAME

# sensors and actuators (sim_bridge / a real DCM bridge)
JOINT_STATES = '/joint_states'
IMU = '/imu'
FSR = '/fsr'
JOINT_COMMANDS = '/joint_commands'
JOINT_STIFFNESS = '/joint_stiffness'
# simulation only
GT_TORSO = '/sim/ground_truth/torso'
GT_COM = '/sim/ground_truth/com'
GT_COM_VELOCITY = '/sim/ground_truth/com_velocity'
GT_FALLEN = '/sim/ground_truth/fallen'
PUSH = '/sim/push'
# walking controller
COM_STATE = '/walk/com_state'
SUPPORT_FOOT = '/walk/support_foot'
TORSO = '/walk/torso'
ODOM = '/odom'
LIPM = '/walk/lipm'
GAIT_COMMAND = '/walk/gait_command'
TARGETS = '/walk/targets'
TORSO_TILT = '/walk/torso_tilt'
GAIT_STATE = '/walk/gait_state'
IK_COM_ERROR = '/walk/ik_com_error'
IK_REACHABLE = '/walk/ik_reachable'
CMD_VEL = '/cmd_vel'
# The walking chain's inner links and the controller nodes that read each: before a lockstep run
# starts, every writer of a link must have matched these readers (nodes/input_health.py)
CHAIN_READERS: dict[str, tuple[str, ...]] = {
    COM_STATE: ('lipm_model',),
    LIPM: ('walking_engine',),
    GAIT_COMMAND: ('lipm_model', 'state_estimator'),
    TARGETS: ('kinematics',),
}
CMD_VEL_STAMPED = '/cmd_vel_stamped'
# goal walking (goal_walker)
GOAL_POSE = '/goal_pose'
PLAN = '/plan'
GOAL_PROGRESS = '/goal_walker/progress'
GOAL_CANCEL = '/goal_walker/cancel'     # service (std_srvs/Trigger)
# services (std_srvs/Trigger) of walking_engine
WALK_START = '/walk/start'
WALK_STOP = '/walk/stop'
WALK_RESET = '/walk/reset'
# service (std_srvs/Trigger) of sim_bridge with start_on_request: release cycle 0
SIM_START = '/sim/start'

TOPIC_TYPES: dict[str, str] = {
    JOINT_STATES: 'sensor_msgs/msg/JointState',
    IMU: 'sensor_msgs/msg/Imu',
    FSR: 'sensor_msgs/msg/JointState',
    JOINT_COMMANDS: 'trajectory_msgs/msg/JointTrajectory',
    JOINT_STIFFNESS: 'trajectory_msgs/msg/JointTrajectory',
    GT_TORSO: 'nav_msgs/msg/Odometry',
    GT_COM: 'geometry_msgs/msg/PointStamped',
    GT_COM_VELOCITY: 'geometry_msgs/msg/Vector3Stamped',
    GT_FALLEN: 'std_msgs/msg/Bool',
    PUSH: 'geometry_msgs/msg/WrenchStamped',
    COM_STATE: 'nav_msgs/msg/Odometry',
    SUPPORT_FOOT: 'std_msgs/msg/Int8',
    TORSO: 'sensor_msgs/msg/Imu',
    ODOM: 'nav_msgs/msg/Odometry',
    LIPM: 'sensor_msgs/msg/JointState',
    GAIT_COMMAND: 'sensor_msgs/msg/JointState',
    TARGETS: 'sensor_msgs/msg/JointState',
    TORSO_TILT: 'std_msgs/msg/Float64',
    GAIT_STATE: 'std_msgs/msg/String',
    IK_COM_ERROR: 'std_msgs/msg/Float64',
    IK_REACHABLE: 'std_msgs/msg/Bool',
    CMD_VEL: 'geometry_msgs/msg/Twist',
    CMD_VEL_STAMPED: 'geometry_msgs/msg/TwistStamped',
    GOAL_POSE: 'geometry_msgs/msg/PoseStamped',
    PLAN: 'nav_msgs/msg/Path',
    GOAL_PROGRESS: 'diagnostic_msgs/msg/DiagnosticStatus',
}

# /walk/support_foot and the records' support fields
SUPPORT_LEFT = 1
SUPPORT_RIGHT = -1
SUPPORT_BOTH = 0
SUPPORT_NONE = 2
# header.frame_id of support-frame data, by support code
SOLE_FRAMES: dict[int, str] = {SUPPORT_LEFT: SOLE_FRAME['left'], SUPPORT_RIGHT: SOLE_FRAME['right']}


def relative(name: str) -> str:
    """The name a node uses: resolved in the node's namespace ('/walk/lipm' -> 'walk/lipm')."""
    return name.lstrip('/')
