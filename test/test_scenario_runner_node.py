"""The nao_scenario runner node in the test process, fed by hand-made messages: the timeline sent
ahead with sim-time stamps, the 10 Hz record of the command, events noted as their time passes
(cmd_vel, push, kill, start, stop), recording, done."""
from __future__ import annotations

import math
from dataclasses import replace
import random

import pytest
import rclpy
from geometry_msgs.msg import PointStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, String

from nao_walk.interfaces.records import LipmRecord, RecordCodec
from nao_walk.scenario.runner_node import CMD_PERIOD_S, make_runner_node
from nao_walk.scenario.types import CmdVel, Event, Push, Scenario

T0_NS = 100 * 1_000_000_000      # sim time of the first armed ground-truth cycle
YAW = math.pi / 2                 # the robot faces world +y


class KillRecorder:
    """Stands in for the Graph: records kill requests."""

    def __init__(self) -> None:
        self.kills: list[tuple[str, float]] = []

    def kill(self, name: str, t_s: float) -> bool:
        self.kills.append((name, t_s))
        return True


def scenario() -> Scenario:
    push = Push(10.0, 0.1, 'lateral_left', (0.0, 1.0, 0.0))
    events = (Event(0.25, 'cmd_vel', cmd_vel=CmdVel(0.2, 0.0, 0.1), index=0),
              Event(0.3, 'push', push=push, index=1),
              Event(0.5, 'kill', node='kinematics', index=2),
              Event(0.6, 'start', index=3),
              Event(0.8, 'stop', index=4))
    return Scenario(name='unit', duration_s=1.0, events=events, goal_pose=(1.0, 0.0, 0.0))


def torso(stamp_ns: int, x: float) -> Odometry:
    msg = Odometry()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    msg.pose.pose.position.x, msg.pose.pose.position.z = x, 0.3
    msg.pose.pose.orientation.w = math.cos(YAW / 2)
    msg.pose.pose.orientation.z = math.sin(YAW / 2)
    return msg


def point(stamp_ns: int, x: float, y: float) -> PointStamped:
    msg = PointStamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    msg.point.x, msg.point.y = x, y
    return msg


@pytest.fixture()
def runner():
    rclpy.init(domain_id=random.randint(1, 100))
    graph = KillRecorder()
    node = make_runner_node(scenario(), graph)
    yield node, graph
    node.destroy_node()
    rclpy.try_shutdown()


def capture(node) -> list:
    """Messages the node sends on its scheduled-request and push publishers."""
    sent: list = []
    node.pub_sched.publish = sent.append
    node.pub_push.publish = sent.append
    return sent


def play(node, cycles: int) -> None:
    """Ground-truth cycles every 10 ms of sim time from T0_NS; the torso moves 1 mm per cycle."""
    for i in range(cycles):
        node._on_torso(torso(T0_NS + i * 10_000_000, 0.001 * i))


def test_nothing_is_recorded_before_the_node_is_armed(runner):
    node, _ = runner
    node._on_torso(torso(T0_NS - 10_000_000, 0.0))
    node._point(node.rec.com, point(T0_NS, 0.1, 0.2))
    node._on_gait_state(String(data='standing'))
    assert node.gt_count == 1 and node.t0_ns is None
    assert node.rec.torso == [] and node.rec.com == [] and node.rec.cmd == []
    assert node.gait_states == []


def test_timeline_cadence_and_recording(runner, capsys):
    node, graph = runner
    sent = capture(node)
    node.schedule(T0_NS)
    # the whole timeline is sent at once, each request stamped with its sim time
    stamps = [m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec for m in sent]
    assert stamps == [T0_NS + int(t * 1e9) for t in (0.25, 0.3, 0.6, 0.8)]
    assert [m.header.frame_id for m in sent] == ['velocity', 'base_link@0.1@heading', 'start',
                                                 'stop']
    assert (sent[0].twist.linear.x, sent[0].twist.angular.z) == (0.2, 0.1)
    assert (sent[1].wrench.force.x, sent[1].wrench.force.y) == (0.0, 10.0)   # heading axes
    play(node, 101)                                   # t = 0.00 .. 1.00 s
    assert node.t0_ns == T0_NS and node.done and node.gt_count == 101
    assert len(node.rec.torso) == 101
    t, x, y, z, yaw = node.rec.torso[50]
    assert t == pytest.approx(0.5) and x == pytest.approx(0.05) and z == 0.3
    assert yaw == pytest.approx(YAW)
    # /cmd_vel every 0.1 sim s, plus at the command change (0.25) and the stop (0.8)
    times = [round(c[0], 6) for c in node.rec.cmd]
    periodic = [round(k * CMD_PERIOD_S, 6) for k in range(11)]
    assert times == sorted(periodic + [0.25, 0.8])
    assert all(c[1:] == (0.0, 0.0, 0.0) for c in node.rec.cmd if c[0] < 0.25 - 1e-9)
    assert all(c[1:] == (0.2, 0.0, 0.1) for c in node.rec.cmd if 0.25 - 1e-9 < c[0] < 0.8 - 1e-9)
    assert node.rec.cmd[-1][1:] == (0.0, 0.0, 0.0)
    # every event once, in order, at the first cycle at or after its time
    assert [e['kind'] for e in node.executed] == ['cmd_vel', 'push', 'kill', 'start', 'stop']
    assert [e['t_s'] for e in node.executed] == pytest.approx([0.25, 0.3, 0.5, 0.6, 0.8])
    cmd_entry, push_entry, kill_entry, start_entry, stop_entry = node.executed
    assert cmd_entry['cmd_vel'] == [0.2, 0.0, 0.1] and stop_entry['cmd_vel'] == [0.0, 0.0, 0.0]
    assert kill_entry['node'] == 'kinematics' and kill_entry['killed'] is True
    assert graph.kills == [('kinematics', pytest.approx(0.5))]
    assert start_entry['kind'] == 'start' and stop_entry['kind'] == 'stop'
    # the push record is in world axes: left of a robot facing +y is world -x
    assert push_entry['force_world_N'] == pytest.approx([-10.0, 0.0, 0.0], abs=1e-12)
    (rec,) = node.rec.pushes
    assert (rec.time_s, rec.duration_s, rec.force_N, rec.direction) == \
        (pytest.approx(0.3), 0.1, 10.0, 'lateral_left')
    out = capsys.readouterr().out
    assert '[t =   0.00 s]' in out and 'push at t = 0.30 s: 10 N lateral_left' in out
    assert 'kill at t = 0.50 s: kinematics SIGKILLed' in out
    # after the end nothing more is recorded
    node._on_torso(torso(T0_NS + 2_000_000_000, 2.0))
    node._point(node.rec.com, point(T0_NS + 2_000_000_000, 0.0, 0.0))
    assert len(node.rec.torso) == 101 and node.rec.com == []


def test_topic_callbacks_record_with_scenario_time(runner):
    node, _ = runner
    capture(node)
    node.schedule(T0_NS)
    play(node, 11)                                    # t = 0.10 s
    node._point(node.rec.com, point(T0_NS + 50_000_000, 0.01, -0.02))
    node._point(node.rec.zmp, point(T0_NS - 50_000_000, 0.0, 0.0))    # before t = 0: dropped
    assert node.rec.com == [(pytest.approx(0.05), 0.01, -0.02)] and node.rec.zmp == []
    rec = replace(LipmRecord.from_values([0.0] * len(LipmRecord.names())), origin_x=0.01,
                  origin_y=-0.02, com_target_x=0.03, com_target_y=-0.04, support=1)
    codec = RecordCodec(LipmRecord)
    node._on_lipm(codec.to_msg(rec, T0_NS, 'l_sole'))
    full = codec.to_msg(rec, T0_NS, 'l_sole')
    short = JointState(header=full.header, name=full.name[1:], position=full.position[1:])
    node._on_lipm(short)                                               # a field missing: ignored
    assert node.rec.lipm == [(pytest.approx(0.1), 0.01, -0.02, 0.03, -0.04, 1.0)]
    for state in ('standing', 'standing', 'walking', 'walking', 'standing'):
        node._on_gait_state(String(data=state))
    assert node.gait_states == [[0.1, 'standing'], [0.1, 'walking'], [0.1, 'standing']]
    node._on_fallen(Bool(data=False))
    node._on_fallen(Bool(data=True))
    node._on_fallen(Bool(data=False))
    assert node.fallen is True                                         # latched
    assert node.rec.fallen == [(pytest.approx(0.1), False), (pytest.approx(0.1), True),
                               (pytest.approx(0.1), False)]
