"""The node graph computes the in-process loop's commands from the same sensors, bit for bit.

The whole graph runs in lockstep (sim_bridge + the four controller nodes as four processes or as
one composed walking_controller process, walking requested before the first cycle); a recorder keeps every /joint_states, /imu, /fsr and
/joint_commands message. The recorded sensor cycles are then fed, in stamp order, to
:class:`nao_walk.controller.closed_loop.WalkController` in this process, and each of its joint
commands must equal the graph's command of that stamp exactly. This holds only if every node
ran every cycle with the feedback of the previous cycle (one-way flow, nothing waits): the
check of the data flow, of determinism and of the exact record layouts at once.
"""
from __future__ import annotations

import numpy as np
import pytest
from sensor_msgs.msg import Imu, JointState

from nao_walk.controller.closed_loop import WalkController
from nao_walk.description.robot_model import JOINT_NAMES
from nao_walk.description.names import FSR_NAMES
from nao_walk.interfaces.records import RecordCodec, TargetsRecord
from nao_walk.nodes.record_convert import gait_state
from walking_graph import QOS, WalkingGraph, ns

pytestmark = pytest.mark.graph

WALK_S = 4.0


@pytest.fixture(params=[False, True], ids=['four_processes', 'walking_controller'])
def recorded(tmp_path, request):
    g = WalkingGraph(tmp_path)
    sensors: dict[int, dict] = {}
    targets = RecordCodec(TargetsRecord)
    states: dict[int, str] = {}

    def keep(key, value):
        return lambda m: sensors.setdefault(ns(m.header.stamp), {}).__setitem__(key, value(m))

    n = g.node
    n.create_subscription(JointState, '/joint_states', keep('q', lambda m: np.array(
        [m.position[list(m.name).index(j)] for j in JOINT_NAMES])), QOS)
    n.create_subscription(Imu, '/imu', keep('imu', lambda m: (
        np.array([m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z]),
        np.array([m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z]))),
        QOS)
    n.create_subscription(JointState, '/fsr', keep('fsr', lambda m: np.array(
        [m.effort[list(m.name).index(c)] for c in FSR_NAMES])), QOS)

    def on_targets(m):
        rec, stamp, _ = targets.from_msg(m)
        states[stamp] = gait_state(rec).value

    n.create_subscription(JointState, '/walk/targets', on_targets, QOS)
    try:
        # a loaded machine slows the lockstep down but never makes the bridge step unanswered
        g.bring_up(90.0, 'lockstep_timeout_s:=5.0', before_bridge=lambda: g.call('/walk/start'),
                   composed=request.param, hold=True)
        assert g.spin_sim(WALK_S, timeout_s=600.0), g.tails()
        yield g, sensors, states
    finally:
        g.close()


def test_graph_commands_equal_the_in_process_commands(recorded):
    g, sensors, states = recorded
    commands = dict(g.commands)
    complete = sorted(s for s in sensors if len(sensors[s]) == 3)
    # the recorder may miss the first messages of the graph while it discovers their
    # publishers: the chain's first cycle is one of the sensor cycles up to the first command
    # or CoM state seen; from there on the chain answered every cycle (lockstep)
    seen = min(min(commands), min(g.com_state))
    candidates = [s for s in complete if s <= seen]
    assert candidates and len(complete) >= 0.95 * WALK_S / 0.01, (len(complete), seen)
    assert all(b - a == 10_000_000 for a, b in zip(complete, complete[1:])), 'a cycle is missing'

    def replay(stamps):
        ctl = WalkController()
        ctl.walker.request_start()
        mismatch = []
        for s in stamps:
            c = sensors[s]
            gyro, accel = c['imu']
            out = ctl.step(s * 1e-9, c['q'], gyro, accel, c['fsr'])
            if s in commands and not np.array_equal(np.asarray(commands[s]), out.q):
                mismatch.append((s * 1e-9, float(np.max(np.abs(np.asarray(commands[s]) - out.q)))))
        return mismatch

    first = next((c for c in candidates
                  if not replay([s for s in complete if c <= s <= seen + 100_000_000])),
                 candidates[0])
    stamps = [s for s in complete if s >= first]
    # the recorder stops when the sim time reaches WALK_S: the answer of the last cycle can still
    # be on its way then (the bridge counts it), so cycles after the last recorded one are not
    # judged
    last = max(commands)
    assert all(s in commands for s in stamps if seen <= s <= last), 'a cycle was not answered'
    assert 'walking' in [states.get(s) for s in stamps], sorted(set(states.values()))
    mismatch = replay(stamps)
    assert not mismatch, (f'{len(mismatch)} of {len(stamps)} cycles differ, first '
                          f'(t [s], max |dq| [rad]): {mismatch[:5]}\n{g.tails(5)}')
    for log in map(g.log, g.logs):                     # nothing ran on stale feedback
        assert 'runs with the gait command' not in log and 'without the feedback' not in log
