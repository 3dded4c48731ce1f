"""Topic names and array layouts of the walking graph, shared by the walking nodes and the analyses.

The walking nodes publish (and ``nao_bag analyze`` reads) these topics; all stamps are sim time.

============================  ==============================  =============================================
topic                         type                            content
============================  ==============================  =============================================
/sim/ground_truth/torso       nav_msgs/msg/Odometry           torso pose in 'world' [m], twist [m/s] (sim)
/sim/ground_truth/com         geometry_msgs/msg/PointStamped  whole-body CoM in 'world' [m] (sim)
/sim/ground_truth/com_velocity geometry_msgs/msg/Vector3Stamped CoM velocity in 'world' [m/s] (sim)
/sim/ground_truth/fallen      std_msgs/msg/Bool               True once the robot lies on the ground
/sim/push                     geometry_msgs/msg/WrenchStamped push force in world axes [N] (0 = no push)
/walk/com_state               nav_msgs/msg/Odometry           pose.position = filtered CoM in the support-foot
                                                              ground frame [m]; twist.linear = CoM velocity [m/s]
/walk/lipm                    std_msgs/msg/Float64MultiArray  pendulum state, layout ``LIPM_FIELDS`` below
/walk/support_foot            std_msgs/msg/Int8               ``SUPPORT_LEFT`` / ``SUPPORT_RIGHT`` / ``_BOTH`` / ``_NONE``
/walk/torso_tilt              std_msgs/msg/Float64            additional forward torso tilt [rad] (speed control)
/cmd_vel                      geometry_msgs/msg/Twist         commanded walking velocity [m/s], [rad/s]
============================  ==============================  =============================================

``/walk/lipm`` data layout (published by ``lipm_model`` once per control cycle, 29 float64 values,
index = ``LIPM_INDEX[name]``; positions in the support-foot ground frame of ``support``):

 0 ``t``             [s]   time within the current pendulum phase (0 = lateral velocity reversal)
 1 ``t_b``           [s]   begin of the phase (negative)
 2 ``t_e``           [s]   predicted end of the phase (positive; 0 when no phase runs)
 3 ``origin_x``      [m]   pendulum origin (= ZMP) in the support-foot ground frame
 4 ``origin_y``      [m]
 5 ``s_x``           [m]   planned step: next support sole in this frame (sagittal)
 6 ``s_y``           [m]   (lateral)
 7 ``s_theta``       [rad] (rotation)
 8 ``predicted_vx``  [m/s] CoM velocity of the pendulum model now (thesis Fig. 8.10)
 9 ``predicted_vy``  [m/s]
10 ``com_target_x``  [m]   CoM target: model CoM dead time ahead (eq. 8.22)
11 ``com_target_y``  [m]
12 ``support``       [1]   +1 left, -1 right (same code as ``/walk/support_foot``)
13 ``target_vx``     [m/s] model CoM velocity dead time ahead
14 ``target_vy``     [m/s]
15 ``measured_x``    [m]   filtered CoM state the update used (model state in open loop)
16 ``measured_y``    [m]
17 ``measured_vx``   [m/s]
18 ``measured_vy``   [m/s]
19 ``elapsed``       [s]   node time since the phase began
20 ``flags``         [1]   bits: 1 phase active, 2 support switched this cycle, 4 final phase,
                           8 stood (final phase ended), 16 closed loop (a measurement was used)
21 ``last_s_x``      [m]   completed step when bit 2 is set (else 0)
22 ``last_s_y``      [m]
23 ``last_s_theta``  [rad]
24 ``status``        [1]   ``nao_walk.lipm.phase.Status`` flags of the plan (origin limited, overswing, ...)
25 ``model_x``       [m]   CoM position of the pendulum model now
26 ``model_y``       [m]
27 ``stamp_sec``     [s]   stamp of the sensor cycle answered (integer seconds)
28 ``stamp_nanosec`` [ns]  (integer nanoseconds)

A publisher sets ``layout.dim = [MultiArrayDimension(label='lipm', size=29, stride=29)]``; readers use the indices
below and must not depend on ``layout``. Fields 0-12 keep their indices from the first layout.

``/walk/gait_command`` (std_msgs/Float64MultiArray, walking_engine -> lipm_model, ``GAIT_COMMAND_FIELDS``):
``mode`` (0 idle, 1 walk, 2 stop), ``vx`` ``vy`` [m/s] ``wz`` [rad/s] (ramped command), ``support``
(+1/-1), ``other_x`` ``other_y`` [m] ``other_yaw`` [rad] (pose of the non-support sole), ``final_allowed``,
``stamp_sec`` ``stamp_nanosec`` (the sensor cycle this command answers; ``lipm_model`` holds the next
cycle's CoM state until it is in, see ``nao_walk.nodes.cycle_gate``).
"""
from __future__ import annotations

GT_TORSO = '/sim/ground_truth/torso'
GT_COM = '/sim/ground_truth/com'
GT_COM_VELOCITY = '/sim/ground_truth/com_velocity'
GT_FALLEN = '/sim/ground_truth/fallen'
PUSH = '/sim/push'
COM_STATE = '/walk/com_state'
LIPM = '/walk/lipm'
GAIT_COMMAND = '/walk/gait_command'
SUPPORT_FOOT = '/walk/support_foot'
TORSO_TILT = '/walk/torso_tilt'
CMD_VEL = '/cmd_vel'
CMD_VEL_STAMPED = '/cmd_vel_stamped'
SIM_START = '/sim/start'

TOPIC_TYPES: dict[str, str] = {
    GT_TORSO: 'nav_msgs/msg/Odometry',
    GT_COM: 'geometry_msgs/msg/PointStamped',
    GT_COM_VELOCITY: 'geometry_msgs/msg/Vector3Stamped',
    GT_FALLEN: 'std_msgs/msg/Bool',
    PUSH: 'geometry_msgs/msg/WrenchStamped',
    COM_STATE: 'nav_msgs/msg/Odometry',
    LIPM: 'std_msgs/msg/Float64MultiArray',
    GAIT_COMMAND: 'std_msgs/msg/Float64MultiArray',
    SUPPORT_FOOT: 'std_msgs/msg/Int8',
    TORSO_TILT: 'std_msgs/msg/Float64',
    CMD_VEL: 'geometry_msgs/msg/Twist',
    CMD_VEL_STAMPED: 'geometry_msgs/msg/TwistStamped',
}

LIPM_FIELDS: tuple[str, ...] = (
    't', 't_b', 't_e', 'origin_x', 'origin_y', 's_x', 's_y', 's_theta',
    'predicted_vx', 'predicted_vy', 'com_target_x', 'com_target_y', 'support',
    'target_vx', 'target_vy', 'measured_x', 'measured_y', 'measured_vx', 'measured_vy',
    'elapsed', 'flags', 'last_s_x', 'last_s_y', 'last_s_theta', 'status', 'model_x', 'model_y',
    'stamp_sec', 'stamp_nanosec',
)
LIPM_INDEX: dict[str, int] = {name: i for i, name in enumerate(LIPM_FIELDS)}
LIPM_SIZE = len(LIPM_FIELDS)
LIPM_UNITS: dict[str, str] = {
    't': 's', 't_b': 's', 't_e': 's', 'origin_x': 'm', 'origin_y': 'm', 's_x': 'm', 's_y': 'm',
    's_theta': 'rad', 'predicted_vx': 'm/s', 'predicted_vy': 'm/s', 'com_target_x': 'm',
    'com_target_y': 'm', 'support': '1', 'target_vx': 'm/s', 'target_vy': 'm/s',
    'measured_x': 'm', 'measured_y': 'm', 'measured_vx': 'm/s', 'measured_vy': 'm/s',
    'elapsed': 's', 'flags': '1', 'last_s_x': 'm', 'last_s_y': 'm', 'last_s_theta': 'rad',
    'status': '1', 'model_x': 'm', 'model_y': 'm', 'stamp_sec': 's', 'stamp_nanosec': 'ns',
}
GAIT_COMMAND_FIELDS: tuple[str, ...] = (
    'mode', 'vx', 'vy', 'wz', 'support', 'other_x', 'other_y', 'other_yaw', 'final_allowed',
    'stamp_sec', 'stamp_nanosec',
)
GAIT_COMMAND_SIZE = len(GAIT_COMMAND_FIELDS)

SUPPORT_LEFT = 1
SUPPORT_RIGHT = -1
SUPPORT_BOTH = 0
SUPPORT_NONE = 2
