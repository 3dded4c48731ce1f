"""A burst of malformed messages of every kind into the walking graph: the robot keeps walking.

While the robot walks at 0.1 m/s, the test sends about 2000 messages as fast as it can: broken
/joint_commands (unknown joints, length mismatch, negative time_from_start, stale and negative
stamps, 600 points), /joint_stiffness -5 and 7 on every joint, absurd /sim/push, non-finite and
1e300 /cmd_vel, and garbage on the controller topics (walk/gait_command, walk/com_state,
walk/lipm, walk/targets). Every node rejects (or clamps) them, counts them per kind on
/diagnostics, logs at most about one line per second, and the walk goes on: no fall, still
walking, still moving forward, and no lockstep cycle goes unanswered (the input queues are deep
enough that the flood does not push the chain's own messages out).
"""
from __future__ import annotations

import math
import time

import pytest
from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Twist, WrenchStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from nao_walk.description.names import JOINT_NAMES
from walking_graph import QOS, WalkingGraph

pytestmark = pytest.mark.graph

ROUNDS = 120        # x 17 kinds: ~2000 messages


def _trajectory(names, positions, stamp_sec: int = 0, t_from_start_s: int = 0,
                points: int = 1) -> JointTrajectory:
    msg = JointTrajectory()
    msg.header.stamp = Time(sec=stamp_sec)
    msg.joint_names = list(names)
    msg.points = [JointTrajectoryPoint(positions=list(positions),
                                       time_from_start=Duration(sec=t_from_start_s + k))
                  for k in range(points)]
    return msg


def _twist(vx: float, vy: float, wz: float) -> Twist:
    msg = Twist()
    msg.linear.x, msg.linear.y, msg.angular.z = vx, vy, wz
    return msg


def _wrench(fx: float, tz: float) -> WrenchStamped:
    msg = WrenchStamped()
    msg.header.frame_id = 'base_link@0.1'
    msg.wrench.force.x, msg.wrench.torque.z = fx, tz
    return msg


def _garbage_state() -> JointState:
    return JointState(name=['mode', 'nonsense'], position=[math.nan, 1e300])


def _odometry(frame: str) -> Odometry:
    msg = Odometry()
    msg.header.frame_id = frame
    msg.pose.pose.position.x = math.nan
    return msg


def _values(g: WalkingGraph, name: str) -> dict[str, int]:
    return {k: int(v) for k, v in g.health.get(name, {}).items() if v.lstrip('-').isdigit()}


def test_a_burst_of_malformed_messages_of_every_kind_leaves_the_walk_going(tmp_path):
    g = WalkingGraph(tmp_path)
    try:
        g.bring_up(90.0, 'lockstep_timeout_s:=1.5')
        n = g.node
        pubs = {topic: n.create_publisher(kind, topic, QOS) for topic, kind in (
            ('/joint_commands', JointTrajectory), ('/joint_stiffness', JointTrajectory),
            ('/walk/gait_command', JointState), ('/walk/lipm', JointState),
            ('/walk/targets', JointState), ('/walk/com_state', Odometry))}
        pubs['/cmd_vel'], pubs['/sim/push'] = g.pub_cmd_vel, g.pub_push
        assert g.spin_until(lambda: all(p.get_subscription_count() > 0 for p in pubs.values()),
                            60.0), {t: p.get_subscription_count() for t, p in pubs.items()}
        res = g.call('/walk/start')
        assert res is not None and res.success
        g.cmd_vel(0.1)
        assert g.spin_until(lambda: 'walking' in g.states_since(0), 60.0), g.tails()
        assert g.spin_sim(3.0), g.tails()
        assert g.spin_until(lambda: all(name in g.health for name in (
            'sim_bridge', '/walking_engine', '/state_estimator', '/lipm_model', '/kinematics')),
            30.0), sorted(g.health)
        before = {name: _values(g, name) for name in g.health}
        head = ('HeadYaw', 'HeadPitch')       # if anything got through, only the head would move
        stale_sec = max(int(g.sim_s()) - 3, 1)
        kinds = [
            ('/joint_commands', _trajectory(['NoSuchJoint'], [0.0])),
            ('/joint_commands', _trajectory(head, [0.0])),                      # length mismatch
            ('/joint_commands', _trajectory(head, [0.0, 0.0], t_from_start_s=-1000)),
            ('/joint_commands', _trajectory(head, [0.0, 0.0], stamp_sec=stale_sec)),
            ('/joint_commands', _trajectory(head, [0.0, 0.0], stamp_sec=-100)),
            ('/joint_stiffness', _trajectory(JOINT_NAMES, [-5.0] * len(JOINT_NAMES))),
            ('/joint_stiffness', _trajectory(JOINT_NAMES, [7.0] * len(JOINT_NAMES))),
            ('/sim/push', _wrench(1e9, 0.0)),
            ('/sim/push', _wrench(0.0, 1e6)),
            ('/cmd_vel', _twist(math.nan, 0.0, 0.0)),
            ('/cmd_vel', _twist(0.0, math.inf, -math.inf)),
            ('/cmd_vel', _twist(1e300, 1e300, 1e300)),
            ('/walk/gait_command', _garbage_state()),
            ('/walk/lipm', _garbage_state()),
            ('/walk/targets', _garbage_state()),
            ('/walk/com_state', _odometry('map')),
            ('/walk/com_state', _odometry('')),
        ]
        huge = _trajectory(head, [0.0, 0.0], points=600)
        t_burst = g.now_ns()
        x_burst = g.torso_x[-1][1]
        wall0 = time.monotonic()
        sent = 0
        for r in range(ROUNDS):
            for topic, msg in kinds:
                pubs[topic].publish(msg)
                sent += 1
            if r % 12 == 0:
                pubs['/joint_commands'].publish(huge)
                sent += 1
            g.ex.spin_once(timeout_sec=0.0)
        g.cmd_vel(0.1)                          # the user's command again after the 1e300 ones
        burst_s = time.monotonic() - wall0
        assert g.spin_sim(5.0), g.tails()
        wall_s = time.monotonic() - wall0
        # the walk went on
        assert not g.fallen_since(t_burst), g.fall_report(t_burst)
        assert set(g.states_since(t_burst)) == {'walking'}, sorted(set(g.states_since(t_burst)))
        advanced = g.torso_x[-1][1] - x_burst
        assert advanced > 0.2, f'torso advanced {advanced:.3f} m in 5 s'
        # every kind was rejected (or clamped) and counted on /diagnostics; DDS drops part of a
        # flood beyond the input queues' depth, so the counts can be below what was sent
        assert g.spin_sim(1.5), g.tails()
        after = {name: _values(g, name) for name in g.health}

        def grew(name: str, key: str) -> int:
            return after[name].get(key, 0) - before.get(name, {}).get(key, 0)
        expected = {
            'sim_bridge': ('rejected_malformed', 'rejected_negative_time_from_start',
                           'rejected_stale_stamp', 'rejected_negative_stamp',
                           'rejected_stiffness_range', 'rejected_push_force',
                           'rejected_push_torque', 'rejected_too_many_points'),
            '/walking_engine': ('rejected_cmd_vel_nonfinite', 'clamped_cmd_vel', 'rejected_walk_lipm'),
            '/state_estimator': ('rejected_walk_gait_command',),
            '/lipm_model': ('rejected_walk_gait_command', 'rejected_walk_com_state'),
            '/kinematics': ('rejected_walk_targets',),
        }
        counts = {name: {key: grew(name, key) for key in keys} for name, keys in expected.items()}
        missing = {name: [k for k, v in c.items() if v <= 0] for name, c in counts.items()}
        assert not any(missing.values()), (missing, counts)
        # lockstep: the flood shares /joint_commands with the controller's answers
        misses = grew('sim_bridge', 'misses')
        # log lines: about one per second per node, not one per message
        lines = {name: sum(('rejected' in ln or 'clamped' in ln) for ln in g.log(name).splitlines())
                 for name in ('sim_bridge', 'walking_engine', 'state_estimator', 'lipm_model',
                              'kinematics')}
        print(f'burst: {sent} messages in {burst_s:.2f} s; rejections counted {counts}; '
              f'lockstep misses {misses}; log lines {lines} over {wall_s:.1f} s wall')
        assert all(v <= 3 * (wall_s + 2) for v in lines.values()), lines
        # the controller's answers share /joint_commands (and the chain its /walk/* topics) with
        # the flood: the 100-deep input queues keep them (at depth 10 a CI run missed 2 cycles)
        assert misses == 0, f'{misses} lockstep cycles stepped without an answer'
    finally:
        g.close()
