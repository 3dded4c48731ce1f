"""``state_estimator``: sensors → torso tilt, filtered CoM state, support foot, odometry.

Subscribes joint_states, imu, fsr (one set per DCM cycle, matched by stamp) and
walk/gait_command (:class:`GaitCommandRecord` of ``walking_engine``: the model's support side,
the double-support flag, CoM target and pendulum origin of the previous cycle). The CoM filter's
model prior is the pendulum origin in single support and the CoM target in double support (the
rule of :class:`nao_walk.controller.closed_loop.WalkController`). When all three sensor messages
of a cycle are in, it runs :class:`nao_walk.estimation.state_estimation.StateEstimator` with the
previous cycle's feedback. On sim time (lockstep) a complete cycle whose previous feedback has
not been received yet is held until it is (:class:`nao_walk.nodes.feedback_hold.FeedbackHold`:
no timer, at most until the next cycle), so a run does not depend on how DDS orders deliveries
on a loaded machine; on wall time it runs at once with the newest feedback. A cycle that ran
without the previous cycle's feedback is counted in ``stale_feedback`` (logged). It publishes,
stamped with the sensor stamp:

- /walk/com_state (nav_msgs/Odometry): header.frame_id = support sole ('l_sole'/'r_sole',
  its ground frame); pose.position = filtered CoM projection (x, y) and CoM height z [m];
  pose.orientation = torso orientation relative to that ground frame; twist.linear = CoM
  velocity (vx, vy) [m/s]; child_frame_id 'com'.
- /walk/support_foot (std_msgs/Int8): support foot from the FSRs with hysteresis and the gait
  hint (+1 left, −1 right; with both feet in contact the hysteresis winner; 2 = no contact).
  /walk/com_state is expressed in this foot's ground frame.
- /walk/torso (sensor_msgs/Imu): torso orientation relative to the ground (filtered roll/pitch,
  yaw from FK), angular_velocity = gyro, linear_acceleration = accelerometer.
- /odom (nav_msgs/Odometry, frame 'odom', child 'base_footprint'): footstep odometry, the sole
  chain handed to a sole when the FSRs say it carries the load (:mod:`nao_walk.estimation.load_odometry`).
"""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Quaternion
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Int8

from nao_walk.interfaces.parameters import refuse_live_changes
from nao_walk.interfaces import topics as wt
from nao_walk.description import transforms as tf
from nao_walk.interfaces.records import GaitCommandRecord, RecordCodec, RecordError
from nao_walk.nodes.record_convert import EstimatorHint, estimator_hint, sole_frame
from nao_walk.lipm.phase import Side
from nao_walk.description.transforms import quaternion_wxyz_of_yaw
from nao_walk.estimation.load_odometry import LoadOdometry
from nao_walk.description.robot_model import JOINT_NAMES
from nao_walk.interfaces.stamps import stamp_to_ns, stamp_to_s
from nao_walk.nodes.feedback_hold import FeedbackHold
from nao_walk.nodes.input_health import InputHealth, chain_links
from nao_walk.nodes.ros_io import CONTROL_QOS, heard, spin_node, walk_config_parameters
from nao_walk.estimation.state_estimation import StateEstimator
from nao_walk.description.names import FSR_NAMES
from nao_walk.estimation.support_foot import Contact

def _quat(rpy) -> Quaternion:
    w, x, y, z = tf.quaternion_wxyz(tf.rpy_matrix(rpy))
    return Quaternion(w=float(w), x=float(x), y=float(y), z=float(z))


class StateEstimatorNode(Node):
    def __init__(self, local_chain: bool = False, **node_kwargs) -> None:
        super().__init__('state_estimator', **node_kwargs)
        refuse_live_changes(self)      # parameters are read at start
        cfg = walk_config_parameters(self, ('tilt_filter', 'com_filter', 'support', 'lipm',
                                            'odometry'))
        self.estimator = StateEstimator(tilt_params=cfg.tilt, com_params=cfg.com_filter,
                                        support_params=cfg.support)
        self.odometry = LoadOdometry(cfg.lipm.foot_separation_m, cfg.odometry)
        self.hint: EstimatorHint | None = None     # from the previous cycle's gait command
        # sim time means lockstep: hold for the feedback; on wall time never wait for it
        self._hold = FeedbackHold(hold=bool(self.get_parameter('use_sim_time').value))
        self._joint_index: dict[str, int] | None = None
        self._pending: dict[int, dict[str, object]] = {}
        self._gait = RecordCodec(GaitCommandRecord)
        rel = wt.relative
        self.pub_com = self.create_publisher(Odometry, rel(wt.COM_STATE), CONTROL_QOS)
        self.pub_support = self.create_publisher(Int8, rel(wt.SUPPORT_FOOT), CONTROL_QOS)
        self.pub_torso = self.create_publisher(Imu, rel(wt.TORSO), CONTROL_QOS)
        self.pub_odom = self.create_publisher(Odometry, rel(wt.ODOM), CONTROL_QOS)
        # feedback first: feedback and sensors ready in the same wait run in this order
        if not local_chain:      # else the walking_controller process hands it over
            self.create_subscription(JointState, rel(wt.GAIT_COMMAND), self.on_feedback,
                                     CONTROL_QOS)
        self.create_subscription(JointState, rel(wt.JOINT_STATES), self._on_joints, CONTROL_QOS)
        self.create_subscription(Imu, rel(wt.IMU), self._on_imu, CONTROL_QOS)
        self.create_subscription(JointState, rel(wt.FSR), self._on_fsr, CONTROL_QOS)
        self.health = InputHealth(self, extra=lambda: {'stale_feedback': str(self.stale_feedback)},
                                  chain=() if local_chain else chain_links(self.pub_com))

    # ------------------------------------------------------------------ inputs
    def _collect(self, stamp, key: str, value) -> None:
        ns = stamp_to_ns(stamp)
        entry = self._pending.setdefault(ns, {})
        entry[key] = value
        if len(entry) == 3:
            if self._last_cycle_ns is not None and ns < self._last_cycle_ns:
                # the clock went back (sim_bridge restarted): filters timed on the old clock restart
                self.get_logger().warning(f'time went back from {self._last_cycle_ns * 1e-9:.3f} s '
                                          f'to {ns * 1e-9:.3f} s: estimator filters restarted')
                self.estimator.reset()
                self._pending = {ns: entry}
            self._last_cycle_ns = ns
            del self._pending[ns]
            for old in [k for k in self._pending if k < ns]:
                del self._pending[old]     # incomplete older cycles: never completed
            self._hold.offer(ns, lambda fresh: self._process(stamp, entry, fresh))
        elif len(self._pending) > 20:
            self._pending.pop(min(self._pending))

    def _on_joints(self, msg: JointState) -> None:
        if self._joint_index is None or len(self._joint_index) != len(msg.name):
            self._joint_index = {n: i for i, n in enumerate(msg.name)}
        try:
            q = np.array([msg.position[self._joint_index[n]] for n in JOINT_NAMES])
        except (KeyError, IndexError):
            self._reject('joint_states', 'joint_states without all NAO joints')
            return
        if not np.isfinite(q).all():
            self._reject('joint_states', 'joint_states: non-finite joint position')
            return
        self._collect(msg.header.stamp, 'q', q)

    def _on_imu(self, msg: Imu) -> None:
        g, a = msg.angular_velocity, msg.linear_acceleration
        self._collect(msg.header.stamp, 'imu', (np.array([g.x, g.y, g.z]),
                                                np.array([a.x, a.y, a.z])))

    def _on_fsr(self, msg: JointState) -> None:
        index = {n: i for i, n in enumerate(msg.name)}
        try:
            f = np.array([msg.effort[index[n]] for n in FSR_NAMES])
        except (KeyError, IndexError):
            self._reject('fsr', 'fsr message without the 8 FSR cells')
            return
        self._collect(msg.header.stamp, 'fsr', f)

    def on_feedback(self, msg: JointState) -> None:
        try:
            rec, ns, _ = self._gait.from_msg(msg)
            self.hint = estimator_hint(rec)
        except RecordError as exc:
            self._reject('walk_gait_command', f'walk/gait_command: {exc}')
            return
        self._hold.feedback(ns)

    @property
    def stale_feedback(self) -> int:
        """Cycles that ran without the previous cycle's feedback."""
        return self._hold.counts.stale

    @property
    def rejected(self) -> int:
        """Inputs rejected so far (all kinds)."""
        return self.health.rejected.total

    def _reject(self, kind: str, why: str) -> None:
        self.health.reject(kind, f'input: {why}')

    # ------------------------------------------------------------------ output
    def _process(self, stamp, entry, fresh: bool) -> None:
        gyro, accel = entry['imu']
        t = stamp_to_s(stamp)
        if not fresh:
            self.get_logger().warning(f'cycle {t:.3f} s runs without the feedback of the previous '
                                      'cycle', throttle_duration_sec=2.0)
        hint = self.hint
        if hint is not None and hint.gait_reset and self._reset_ns != self._hold.feedback_ns:
            # /walk/reset (after a fall and /sim/reset): the filters restart from the sensors;
            # their state from before would make the standing robot read a tilt and a velocity
            self._reset_ns = self._hold.feedback_ns
            self.estimator.reset()
            self.get_logger().info(f'gait reset at {t:.3f} s: estimator filters restarted')
        est = self.estimator.update(t, entry['q'], gyro, accel, entry['fsr'],
                                    hint.support if hint is not None else Side.LEFT,
                                    hint.prior_origin if hint is not None else None)
        com = Odometry()
        com.header.stamp = stamp
        com.header.frame_id = sole_frame(est.support)
        com.child_frame_id = 'com'
        com.pose.pose.position.x, com.pose.pose.position.y = est.com.x, est.com.y
        com.pose.pose.position.z = est.com_height_m
        com.pose.pose.orientation = _quat(est.torso_rpy)
        com.twist.twist.linear.x, com.twist.twist.linear.y = est.com.vx, est.com.vy
        self.pub_com.publish(com)
        # the other outputs are built only for a matched subscriber (without a logger or a
        # viewer nobody listens, and building a message nobody gets is wasted work each cycle);
        # the odometry runs every cycle either way
        if heard(self.pub_support):
            code = wt.SUPPORT_NONE if est.contact == Contact.NONE.value else int(est.support)
            self.pub_support.publish(Int8(data=code))
        if heard(self.pub_torso):
            imu = Imu()
            imu.header.stamp = stamp
            imu.header.frame_id = 'base_link'
            imu.orientation = com.pose.pose.orientation
            imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z = map(float, gyro)
            ax, ay, az = map(float, accel)
            imu.linear_acceleration.x, imu.linear_acceleration.y, imu.linear_acceleration.z = ax, ay, az
            self.pub_torso.publish(imu)
        x, y, yaw = self.odometry.update(t, est.support, est.other_sole, entry['fsr'],
                                         (est.com.x, est.com.y), est.torso_rpy, gyro)
        if heard(self.pub_odom):
            odom = Odometry()
            odom.header.stamp = stamp
            odom.header.frame_id = 'odom'
            odom.child_frame_id = 'base_footprint'
            odom.pose.pose.position.x, odom.pose.pose.position.y = x, y
            qw, qx, qy, qz = quaternion_wxyz_of_yaw(yaw)
            odom.pose.pose.orientation = Quaternion(w=qw, x=qx, y=qy, z=qz)
            odom.twist.twist.linear.x, odom.twist.twist.linear.y = est.com.vx, est.com.vy
            self.pub_odom.publish(odom)

    _reset_ns: int | None = None
    _last_cycle_ns: int | None = None


def main(args=None) -> int:
    return spin_node(StateEstimatorNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
