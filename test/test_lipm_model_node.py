"""lipm_model node in the test process: walk/com_state + walk/gait_command in, walk/lipm out
(one answer per CoM state, stamps, idle/walk, rejected inputs, open-loop watchdog, a missing
feedback command never holds a cycle)."""
from __future__ import annotations

import math
import random
import time
from dataclasses import replace

import pytest
import rclpy
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import Log
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from nao_walk.interfaces import topics as wt
from nao_walk.interfaces.records import GaitCommandRecord, LipmRecord, RecordCodec
from nao_walk.lipm.phase import Side, Step, StepCommand
from nao_walk.lipm.pendulum_model import GaitCommand, GaitMode
from nao_walk.nodes.lipm_model_node import LipmModelNode
from nao_walk.nodes.record_convert import pendulum_output

QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
LIPM = RecordCodec(LipmRecord)
GAIT = RecordCodec(GaitCommandRecord)


def command_msg(cmd: GaitCommand, stamp_ns: int) -> JointState:
    """``cmd`` as the engine publishes it (estimator fields: single support, zeros)."""
    c, o = cmd.command, cmd.other_sole
    rec = GaitCommandRecord(mode=int(cmd.mode), vx=c.vx, vy=c.vy, wz=c.wz, support=int(cmd.support),
                            other_x=o.x, other_y=o.y, other_yaw=o.theta,
                            final_allowed=cmd.final_allowed, model_support=int(cmd.support),
                            double_support=False, com_target_x=0.0, com_target_y=0.0,
                            origin_x=0.0, origin_y=0.0, gait_reset=False)
    return GAIT.to_msg(rec, stamp_ns, 'l_sole')


def unpack(answer):
    rec, ns, _frame = answer
    return pendulum_output(rec, ns), ns


class Harness:
    """The node under test and a test node on one executor (default context, random domain).
    The test node plays the walking engine: it answers every /walk/lipm with the current gait
    command stamped with that cycle (the node holds the next CoM state until then)."""

    def __init__(self) -> None:
        self.domain = random.randint(1, 100)
        rclpy.init(domain_id=self.domain)
        self.dut = LipmModelNode()
        self.node = rclpy.create_node('lipm_model_test')
        self.ex = SingleThreadedExecutor()
        self.ex.add_node(self.dut)
        self.ex.add_node(self.node)
        self.lipm: list[tuple[LipmRecord, int, str]] = []      # (record, stamp, frame)
        self.logs: list[Log] = []
        self.node.create_subscription(JointState, wt.LIPM,
                                      lambda m: self.lipm.append(LIPM.from_msg(m)), QOS)
        self.node.create_subscription(Log, '/rosout', self._on_log, QOS)
        self.pub_com = self.node.create_publisher(Odometry, wt.COM_STATE, QOS)
        self.pub_cmd = self.node.create_publisher(JointState, wt.GAIT_COMMAND, QOS)
        self.base_ns = 0
        self.n_com = 0
        self.cmd = GaitCommand()
        self.answered_ns = 0

    def start_stamps(self, lead_s: float) -> None:
        """CoM stamps advance 10 ms from the node clock (wall time: use_sim_time is off) plus
        ``lead_s``, so the open-loop watchdog, which compares them with the node clock, stays
        silent while the test feeds states faster than real time."""
        self.base_ns = self.dut.get_clock().now().nanoseconds + int(lead_s * 1e9)
        self.n_com = 0

    def _on_log(self, msg: Log) -> None:
        if msg.name == 'lipm_model':
            self.logs.append(msg)

    def spin_until(self, cond, timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if cond():
                return True
            self.ex.spin_once(timeout_sec=0.005)
        return cond()

    def spin_for(self, seconds: float) -> None:
        self.spin_until(lambda: False, seconds)

    def connected(self) -> bool:
        return (self.pub_com.get_subscription_count() > 0
                and self.pub_cmd.get_subscription_count() > 0
                and self.node.count_publishers(wt.LIPM) > 0
                and len(self.node.get_subscriptions_info_by_topic(wt.LIPM)) > 0)

    def next_stamp(self) -> int:
        ns = self.base_ns + self.n_com * 10_000_000
        self.n_com += 1
        return ns

    def com_msg(self, ns: int, x=0.0, y=-0.05, vx=0.0, vy=0.0, frame='l_sole') -> Odometry:
        msg = Odometry()
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 1_000_000_000)
        msg.header.frame_id = frame
        msg.child_frame_id = 'com'
        msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
        msg.pose.pose.position.z = 0.26
        msg.twist.twist.linear.x, msg.twist.twist.linear.y = vx, vy
        return msg

    def answers(self, ns: int) -> list[tuple[LipmRecord, int, str]]:
        return [a for a in self.lipm if a[1] == ns]

    def send_com(self, timeout_s=2.0, **kw) -> tuple[LipmRecord, int, str]:
        """Publish one CoM state and wait for its /walk/lipm answer."""
        ns = self.next_stamp()
        self.pub_com.publish(self.com_msg(ns, **kw))
        assert self.spin_until(lambda: self.answers(ns), timeout_s), f'no /walk/lipm for {ns}'
        self.answered_ns = ns
        self.send_command(self.cmd)
        return self.answers(ns)[0]

    def send_command(self, cmd: GaitCommand) -> None:
        """Publish ``cmd`` as the engine's answer to the last answered cycle."""
        self.cmd = cmd
        stamped = replace(cmd, stamp_ns=self.answered_ns)
        self.pub_cmd.publish(command_msg(cmd, self.answered_ns))
        assert self.spin_until(lambda: self.dut.command == stamped, 2.0), 'command not received'

    def close(self) -> None:
        self.ex.shutdown()
        self.dut.destroy_node()
        self.node.destroy_node()
        rclpy.try_shutdown()


@pytest.fixture
def harness(monkeypatch, tmp_path):
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    monkeypatch.setenv('ROS_LOG_DIR', str(tmp_path / 'ros_log'))
    h = Harness()
    try:
        assert h.spin_until(h.connected, 10.0), 'topics not connected'
        yield h
    finally:
        h.close()


def _closed(answer) -> bool:
    return answer[0].closed_loop


def _active(answer) -> bool:
    return answer[0].active


WALK = GaitCommand(GaitMode.WALK, StepCommand(0.0), Side.LEFT, Step(0.0, -0.1, 0.0))


def _stamp_ns(msg: Odometry) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def test_idle_then_walk_answers_each_com_state_with_its_stamp(harness):
    h = harness
    h.start_stamps(2.0)
    # idle (default command): inactive answers on the default support side
    for _ in range(5):
        d = h.send_com()
        out, stamp = unpack(d)
        assert stamp == h.base_ns + (h.n_com - 1) * 10_000_000
        assert not out.active and out.closed_loop and out.side == Side.LEFT
        assert (out.t_b, out.t_e, out.step.y) == (0.0, 0.0, 0.0)
        assert (out.measured.x, out.measured.y) == pytest.approx((0.0, -0.05), abs=1e-12)
        assert _closed(d) and not _active(d) and d[2] == 'l_sole'
    # idle follows the command's support side
    h.send_command(GaitCommand(GaitMode.IDLE, support=Side.RIGHT, other_sole=Step(0, 0.1, 0)))
    out, _ = unpack(h.send_com(y=0.05, frame='r_sole'))
    assert not out.active and out.side == Side.RIGHT
    h.send_command(GaitCommand(GaitMode.IDLE, support=Side.LEFT))
    out, _ = unpack(h.send_com())
    assert not out.active and out.side == Side.LEFT
    assert h.dut.model.phase is None
    # walk: an active phase on the command's support side (CoM moving towards the left sole)
    h.send_command(WALK)
    for _ in range(10):
        d = h.send_com(vy=0.1)
        out, _ = unpack(d)
        assert out.active and out.closed_loop and out.side == Side.LEFT
        assert out.t_b < 0.0 < out.t_e
        assert out.step.x == pytest.approx(0.0, abs=1e-9)
        assert out.step.y == pytest.approx(-0.1, abs=1e-9)
        assert _closed(d) and _active(d)
        # same state every cycle: the re-fitted phase time stays before the reversal
        assert out.phase_time == pytest.approx(-0.0550, abs=5e-4)
    assert h.dut.model.phase is not None and h.dut.rejected == 0
    # exactly one answer per CoM state, each carrying that state's stamp, nothing else
    h.spin_for(0.05)
    sent = [h.base_ns + n * 10_000_000 for n in range(h.n_com)]
    assert all(len(h.answers(ns)) == 1 for ns in sent)
    assert len(h.lipm) == len(sent)
    assert h.dut.stale_commands == 0


def test_rejects_bad_com_states_and_gait_commands(harness):
    h = harness
    h.start_stamps(2.0)
    h.send_command(WALK)
    out, _ = unpack(h.send_com(vy=0.1))
    assert out.active
    # wrong frame, NaN, absurd value, no frame: no answer, counted, a warning on /rosout
    bad = [h.com_msg(h.next_stamp(), frame='map'), h.com_msg(h.next_stamp(), y=math.nan),
           h.com_msg(h.next_stamp(), vx=1e6), h.com_msg(h.next_stamp(), frame='')]
    for msg in bad:
        h.pub_com.publish(msg)
    assert h.spin_until(lambda: h.dut.rejected == len(bad), 2.0)
    assert h.spin_until(lambda: any('rejected input' in m.msg and 'walk/com_state' in m.msg
                                    for m in h.logs), 2.0), 'no warning on /rosout'
    for msg in bad:
        assert h.answers(_stamp_ns(msg)) == []
    # the node survives and answers the next valid state from the running phase
    out, _ = unpack(h.send_com(vy=0.1))
    assert out.active and out.closed_loop and out.t_b < 0.0 < out.t_e
    # malformed gait commands: rejected, the WALK command is kept
    good = command_msg(WALK, h.answered_ns)
    names, values = list(good.name), list(good.position)
    mode = names.index('mode')
    for n, v in ((names[:3], values[:3]), (names, values + [0.0]),
                 (names, values[:mode] + [9.0] + values[mode + 1:]),
                 (names, [math.nan] * len(values))):
        h.pub_cmd.publish(JointState(header=good.header, name=n, position=v))
    assert h.spin_until(lambda: h.dut.rejected == len(bad) + 4, 2.0)
    assert replace(h.dut.command, stamp_ns=0) == WALK
    out, _ = unpack(h.send_com(vy=0.1))
    assert out.active and out.side == Side.LEFT
    # answers: exactly the accepted states
    bad_ns = {_stamp_ns(m) for m in bad}
    sent = [h.base_ns + n * 10_000_000 for n in range(h.n_com)]
    for ns in sent:
        assert len(h.answers(ns)) == (0 if ns in bad_ns else 1), ns
    assert len(h.lipm) == len(sent) - len(bad)


def test_runs_open_loop_when_com_state_stops(harness):
    h = harness
    h.start_stamps(0.2)
    # idle: no phase, the watchdog stays silent even without CoM states
    h.send_com()
    h.spin_for(0.3)
    assert len(h.lipm) == 1
    h.send_command(WALK)
    for _ in range(3):
        d = h.send_com(vy=0.1)
        assert _active(d) and _closed(d)
    last_com_ns = h.base_ns + (h.n_com - 1) * 10_000_000
    n_before = len(h.lipm)

    def open_loop():
        return [d for d in h.lipm[n_before:] if not _closed(d)]

    # no CoM state for > open_loop_after_s (node clock = wall time): open-loop outputs
    assert h.spin_until(lambda: len(open_loop()) >= 5, 3.0), 'no open-loop output'
    ol = open_loop()
    assert len(ol) == len(h.lipm) - n_before          # nothing closed-loop meanwhile
    stamps = []
    for d in ol:
        out, stamp = unpack(d)
        assert out.active and not out.closed_loop and _active(d)
        assert stamp > last_com_ns + h.dut.open_loop_after_s * 1e9
        assert out.t_b <= out.phase_time
        stamps.append(stamp)
    assert stamps == sorted(stamps) and len(set(stamps)) == len(stamps)
    assert h.spin_until(lambda: any('open loop' in m.msg for m in h.logs), 2.0)
    # a CoM state again: closed loop, answered with its stamp
    ns = h.dut.get_clock().now().nanoseconds + 5_000_000
    h.pub_com.publish(h.com_msg(ns, vy=0.1))
    assert h.spin_until(lambda: h.answers(ns), 2.0)
    d = h.answers(ns)[0]
    assert _active(d) and _closed(d)
    # back to idle (the engine's answer to that state): the phase ends, the watchdog falls silent
    h.answered_ns = ns
    h.send_command(GaitCommand(GaitMode.IDLE))
    ns = h.dut.get_clock().now().nanoseconds
    h.pub_com.publish(h.com_msg(ns))
    assert h.spin_until(lambda: h.answers(ns), 2.0)
    assert not unpack(h.answers(ns)[0])[0].active and h.dut.model.phase is None
    n_idle = len(h.lipm)
    h.spin_for(0.15)
    assert len(h.lipm) == n_idle


def test_a_missing_feedback_command_never_holds_the_next_cycle(harness):
    # the engine's command answering cycle k is not in when the CoM state of k+1 arrives: the
    # node answers at once with the command it has, and counts and logs the stale cycle
    h = harness
    h.start_stamps(2.0)
    h.send_command(WALK)
    assert unpack(h.send_com(vy=0.1))[0].active       # answered, command for it sent
    k = h.next_stamp()
    h.pub_com.publish(h.com_msg(k, vy=0.1))           # answered; no command for k sent
    assert h.spin_until(lambda: h.answers(k), 2.0)
    assert h.dut.stale_commands == 0
    k1 = h.next_stamp()
    h.pub_com.publish(h.com_msg(k1, vy=0.1))
    assert h.spin_until(lambda: h.answers(k1), 2.0)
    out, _ = unpack(h.answers(k1)[0])
    assert out.active and h.dut.stale_commands == 1   # planned with the WALK it had
    assert h.spin_until(lambda: any('runs with the gait command' in m.msg for m in h.logs), 2.0)
    h.answered_ns = k1
    h.send_command(GaitCommand(GaitMode.IDLE))         # the engine's answer to k1
    k2 = h.next_stamp()
    h.pub_com.publish(h.com_msg(k2, vy=0.1))
    assert h.spin_until(lambda: h.answers(k2), 2.0)
    assert not unpack(h.answers(k2)[0])[0].active and h.dut.stale_commands == 1
