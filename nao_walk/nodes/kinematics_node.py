"""``kinematics``: /walk/targets → /joint_commands with the CoM-iterated IK.

For each walk/targets message (:class:`nao_walk.interfaces.records.TargetsRecord`) it runs
:class:`nao_walk.kinematics.walk_kinematics.WalkKinematics` (support leg first for the shared HipYawPitch,
FK/CoM iteration until the CoM error < ``ik_tolerance_m``, at most ``ik_iterations``) and
publishes:

- /joint_commands (trajectory_msgs/JointTrajectory): the 26 NAO joints, one point at
  time_from_start = 0 (= "now", then the DCM dead time), ``header.stamp`` = the stamp of the
  targets (= of the sensor cycle they answer, so the lockstep bridge can match it),
  ``header.frame_id`` '' (= DCM ClearAfter);
- /joint_stiffness (JointTrajectory, positions = stiffness 0..1) when the requested stiffness
  changes;
- /walk/ik_com_error (std_msgs/Float64): achieved CoM error of the IK [m] (CoM of the solved
  angles in the support-sole frame where FK puts it, minus the target; not the iteration's
  residual, which is ≈ 0 even when the legs cannot reach);
- /walk/ik_reachable (std_msgs/Bool): both legs met their sole targets (False = the nearest
  posture within a bounded search was commanded); one per /walk/targets, after ik_com_error.

An unreachable episode (consecutive unreachable cycles) is logged once as a warning when it
starts and once (info) when it ends, with its worst CoM error.

Malformed targets or an IK failure never crash the node: the previous command is repeated with
the new stamp (the bridge keeps holding the posture) and the reason is logged. A rejected message
whose stamp is not newer than the last answer (a flood stamped 0) gets no answer: no cycle waits
for it, and answering would flood the bridge's command queue in turn.
"""
from __future__ import annotations

import array

from builtin_interfaces.msg import Duration
from rclpy.node import Node
from std_msgs.msg import Bool, Float64
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from nao_walk.interfaces.parameters import refuse_live_changes
from nao_walk.description.robot_model import JOINT_NAMES
from nao_walk.interfaces.stamps import stamp_to_ns, stamp_to_s
from nao_walk.nodes.input_health import InputHealth, chain_links
from nao_walk.nodes.ros_io import CONTROL_QOS, spin_node, walk_config_parameters
from nao_walk.interfaces import topics as wt
from nao_walk.interfaces.records import RecordCodec, RecordError, TargetsRecord
from nao_walk.nodes.record_convert import ik_inputs
from nao_walk.kinematics.walk_kinematics import UnreachableEpisodes, WalkKinematics
from nao_walk.kinematics.whole_body_ik import WholeBodyIkError


class KinematicsNode(Node):
    def __init__(self, local_chain: bool = False, **node_kwargs) -> None:
        super().__init__('kinematics', **node_kwargs)
        refuse_live_changes(self)      # parameters are read at start
        cfg = walk_config_parameters(self, ('kinematics',))
        self.core = WalkKinematics(iterations=cfg.ik_iterations, tolerance_m=cfg.ik_tolerance_m,
                                   hip_pitch_rate_fraction=cfg.ik.hip_pitch_rate_fraction)
        self.q_last = self.core.posture.copy()
        self.stiffness: float | None = None
        self.errors = 0
        self._answered_ns: int | None = None     # stamp of the last /joint_commands sent [ns]
        self._targets = RecordCodec(TargetsRecord)
        self._cmd_msg, self._stiff_msg = self._trajectory(), self._trajectory()
        rel = wt.relative
        self.pub_cmd = self.create_publisher(JointTrajectory, rel(wt.JOINT_COMMANDS), CONTROL_QOS)
        self.pub_stiff = self.create_publisher(JointTrajectory, rel(wt.JOINT_STIFFNESS),
                                               CONTROL_QOS)
        self.pub_err = self.create_publisher(Float64, rel(wt.IK_COM_ERROR), CONTROL_QOS)
        self.pub_reachable = self.create_publisher(Bool, rel(wt.IK_REACHABLE), CONTROL_QOS)
        self.episodes = UnreachableEpisodes()
        # the bridge's command reader is the chain's last link (in composed mode too)
        self.health = InputHealth(self, extra=lambda: {'errors': str(self.errors)},
                                  chain=chain_links(self.pub_cmd))
        if not local_chain:      # else the walking_controller process hands it over
            self.create_subscription(JointState, rel(wt.TARGETS), self.on_targets, CONTROL_QOS)

    def on_targets(self, msg: JointState) -> None:
        stiffness = None
        try:
            tg = ik_inputs(self._targets.from_msg(msg)[0])
            self.q_last = self.core.solve(tg.support, tg.com, tg.swing_sole, tg.torso_rpy,
                                          tg.hip_pitch_lean, tg.arm_swing)
            stiffness = tg.stiffness
        except (RecordError, WholeBodyIkError, ValueError) as exc:
            self.errors += 1
            self.health.reject('walk_targets', f'walk/targets, holding the last command: {exc}')
            if self._answered_ns is not None and stamp_to_ns(msg.header.stamp) <= self._answered_ns:
                return      # not a new cycle (e.g. a flood stamped 0): nobody waits for an answer
        # a stiffness change goes out before the command: the lockstep bridge steps on the
        # command and applies what arrived before it in the same cycle
        if stiffness is not None and stiffness != self.stiffness:
            self.stiffness = stiffness
            self._send(self._stiff_msg, self.pub_stiff, msg.header.stamp,
                       [stiffness] * len(JOINT_NAMES))
        self._send(self._cmd_msg, self.pub_cmd, msg.header.stamp, self.q_last)
        self._answered_ns = stamp_to_ns(msg.header.stamp)
        if stiffness is not None:
            result = self.core.last
            self.pub_err.publish(Float64(data=float(result.com_error_m)))
            self.pub_reachable.publish(Bool(data=bool(result.reachable)))
            line = self.episodes.update(result.reachable, result.com_error_m,
                                        stamp_to_s(msg.header.stamp))
            if line is not None and result.reachable:    # rclpy: one severity per call site
                self.get_logger().info(line)
            elif line is not None:
                self.get_logger().warning(line)

    @staticmethod
    def _trajectory() -> JointTrajectory:
        out = JointTrajectory()
        out.joint_names = list(JOINT_NAMES)
        point = JointTrajectoryPoint()
        point.time_from_start = Duration(sec=0, nanosec=0)
        out.points = [point]
        return out

    @staticmethod
    def _send(out: JointTrajectory, publisher, stamp, values) -> None:
        out.header.stamp = stamp
        out.points[0].positions = array.array('d', values)
        publisher.publish(out)


def main(args=None) -> int:
    return spin_node(KinematicsNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
