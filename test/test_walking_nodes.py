"""The walking graph as real processes (sim_bridge in lockstep, state_estimator, lipm_model,
walking_engine, kinematics): walking in place, bad /cmd_vel, a fall, a node killed mid-walk, sensor silence.

One graph (class ``TestSharedGraph``) serves the walk-in-place, /cmd_vel and fall tests in that
order; the two kill tests each start their own graph (a killed node cannot be brought back
cleanly). Limits come from config/walk.yaml.
"""
from __future__ import annotations

import math
import re
import time

import pytest

from nao_walk.description.resources import load_config
from walking_graph import WalkingGraph

pytestmark = pytest.mark.graph      # starts the node graph as processes (slow)

WALK = load_config('walk')
GAIT, LIPM = WALK['gait'], WALK['lipm']

WALK_WINDOW_S = 6.0
TORSO_MIN_Z_M = 0.25     # standing/walking torso is at ~0.31 m; fallen threshold of the sim 0.2 m


def _sign_changes(seq: list[int]) -> int:
    s = [v for v in seq if v in (1, -1)]
    return sum(1 for a, b in zip(s, s[1:]) if a != b)


def _start_walking(g: WalkingGraph, settle_s: float = 1.0) -> int:
    """/walk/start, wait for 'walking' and ``settle_s`` more sim seconds; returns the sim time
    [ns] of the start request."""
    t0 = g.now_ns()
    res = g.call('/walk/start')
    assert res is not None and res.success, g.tails()
    assert g.spin_until(lambda: 'walking' in g.states_since(t0), 60.0), \
        f'states {sorted(set(g.states_since(t0)))}\n{g.tails()}'
    assert g.spin_sim(settle_s), g.tails()
    return t0


def _clamp_line(vx: str) -> str:
    return (r'/cmd_vel \(' + re.escape(vx) + r', 0\.0, 0\.0\) clamped to \(([-0-9.]+), '
            r'([-0-9.]+), ([-0-9.]+)\)')


@pytest.fixture(scope='class')
def graph(tmp_path_factory):
    g = WalkingGraph(tmp_path_factory.mktemp('walking_graph'))
    try:
        # a long lockstep timeout: a loaded machine slows the graph down but never makes the
        # bridge step without its answer (the kill tests keep the default)
        g.bring_up(90.0, 'lockstep_timeout_s:=1.5')
        yield g
    finally:
        g.close()


@pytest.fixture
def fresh_graph(tmp_path):
    g = WalkingGraph(tmp_path)
    try:
        g.bring_up()
        yield g
    finally:
        g.close()


class TestSharedGraph:
    """One graph for these tests, in this order (stopped before the kill tests start theirs)."""

    def test_walk_in_place_lockstep(self, graph):
        g = graph
        assert g.states_since(0)[-1] == 'stand', g.tails()
        t0 = g.now_ns()
        res = g.call('/walk/start')
        assert res is not None and res.success
        assert g.spin_sim(WALK_WINDOW_S), g.tails()
        states = g.states_since(t0)
        assert 'walking' in states, f'states seen: {sorted(set(states))}\n{g.tails()}'
        assert states[-1] == 'walking'
        supports = g.supports_since(t0)
        assert _sign_changes(supports) >= 6, f'{_sign_changes(supports)} support switches'
        assert not g.fallen_since(0), g.fall_report(0)
        z = [v for t, v in g.torso_z if t >= t0]
        assert min(z) > TORSO_MIN_Z_M, f'torso dropped to {min(z):.3f} m'
        # lockstep: every command answers a sensor cycle, and (nearly) every cycle is answered
        # (the recorder may miss the first cycles while it discovers the bridge: compare from its
        # first sensor message on)
        sensor = set(g.joint_states)
        cmd = [t for t, _ in g.commands if t >= g.joint_states[0]]
        assert cmd and all(t in sensor for t in cmd), [t for t in cmd if t not in sensor][:5]
        window = [t for t in g.joint_states if t0 <= t <= g.commands[-1][0]]
        answered = set(cmd)
        n_answered = sum(t in answered for t in window)
        assert n_answered >= 0.95 * len(window), (n_answered, len(window))


    def test_cmd_vel_non_finite_ignored_and_huge_clamped(self, graph):
        g = graph
        if g.states_since(0)[-1] != 'walking':
            _start_walking(g)
        # non-finite commands: ignored with a warning (one line per second at most), the walk
        # goes on in place
        t1 = g.now_ns()
        n_lipm = len(g.lipm)
        g.cmd_vel(math.nan, 0.0, 0.0)
        g.cmd_vel(0.1, math.inf, 0.0)
        g.cmd_vel(0.0, 0.0, -math.inf)
        assert g.spin_sim(1.0), g.tails()
        log = g.log('walking_engine')
        assert 1 <= log.count('rejected /cmd_vel: non-finite') <= 3, log[-2000:]
        assert set(g.states_since(t1)) == {'walking'}, g.fall_report(t1)
        assert len(g.lipm) - n_lipm >= 90          # ~100 cycles in 1 sim s: the engine kept running
        assert not g.fallen_since(t1), g.fall_report(t1)

        # huge backward command, streamed at 10 Hz like a teleop: clamped to
        # gait.max_backward_speed_mps, the robot steps backwards and does not fall
        t2 = g.now_ns()
        for _ in range(20):
            g.cmd_vel(-50.0, 0.0, 0.0)
            assert g.spin_sim(0.1), g.tails()
        g.cmd_vel(0.0, 0.0, 0.0)
        wall_last_clamp = time.monotonic()
        m = re.search(_clamp_line('-50.0'), g.log('walking_engine'))
        assert m, g.log('walking_engine')[-2000:]
        assert [float(v) for v in m.groups()] == pytest.approx(
            [-GAIT['max_backward_speed_mps'], 0.0, 0.0])
        assert set(g.states_since(t2)) == {'walking'}, g.fall_report(t2)
        assert not g.fallen_since(t2), g.fall_report(t2)
        z = [v for t, v in g.torso_z if t >= t2]
        assert min(z) > TORSO_MIN_Z_M, f'torso dropped to {min(z):.3f} m'
        step_x = [r.s_x for t, r in g.lipm if t >= t2]
        assert min(step_x) >= LIPM['step_x_min_m'] - 1e-9
        assert min(step_x) < -0.005                 # it does step backwards
        assert g.spin_sim(1.0), g.tails()

        # huge forward command: clamped to gait.max_forward_speed_mps; taken back at once (a
        # sustained 0.40 m/s walk is not stable yet). The clamp warning is throttled to one per
        # second (wall clock), so the previous one must be older than that.
        assert g.spin_until(lambda: time.monotonic() - wall_last_clamp > 2.2, 10.0)
        t3 = g.now_ns()
        g.cmd_vel(50.0, 0.0, 0.0)
        assert g.spin_until(lambda: re.search(_clamp_line('50.0'), g.log('walking_engine')),
                            10.0), g.log('walking_engine')[-2000:]
        g.cmd_vel(0.0, 0.0, 0.0)
        m = re.search(_clamp_line('50.0'), g.log('walking_engine'))
        assert [float(v) for v in m.groups()] == pytest.approx(
            [GAIT['max_forward_speed_mps'], 0.0, 0.0])
        assert g.spin_sim(1.5), g.tails()
        assert set(g.states_since(t3)) == {'walking'}, g.fall_report(t3)
        assert not g.fallen_since(t3), g.fall_report(t3)


    def test_fall_stops_walking_and_lowers_stiffness_reset_recovers(self, graph):
        g = graph
        if g.states_since(0)[-1] == 'fallen' or g.fallen_since(0):
            assert g.recover(), g.tails()           # an earlier test left the robot on the floor
        if g.states_since(0)[-1] != 'walking':
            _start_walking(g)
        t_push = g.now_ns()
        fell = False
        for force in (60.0, 120.0, 200.0):
            g.push(0.0, force, 0.0, duration_s=0.3)
            fell = g.spin_until(lambda: 'fallen' in g.states_since(t_push)
                                or g.now_ns() > t_push + int(3e9), 30.0) \
                and 'fallen' in g.states_since(t_push)
            if fell:
                break
            t_push = g.now_ns()
        assert fell, (f'engine saw no fall after pushes up to {force} N (sim ground truth fallen: '
                      f'{g.fallen_since(0)})\n{g.tails()}')
        assert g.spin_sim(0.5)
        assert g.fallen_since(t_push), 'sim ground truth never reported the fall'
        assert g.states_since(t_push)[-1] == 'fallen'
        low = [v for t, v in g.stiffness if t >= t_push]
        assert low and max(low[-1]) < 0.5, f'stiffness after the fall: {low[-1:] or "none"}'
        assert 'fall detected' in g.log('walking_engine')
        # /sim/reset, 0.5 s later (a human at the command line) /walk/reset: standing again at
        # full stiffness, and it walks again (the posture of the falling moment, held at the
        # stiffness of the reset, tipped the robot over again in such a gap)
        t_reset = g.now_ns()
        assert g.recover(gap_s=0.5), g.tails()
        assert g.spin_sim(0.5)
        assert not any(f for t, f in g.fallen if t > g.now_ns() - int(0.3e9))
        high = [v for t, v in g.stiffness if t >= t_reset]
        assert high and min(high[-1]) > 0.9, f'stiffness after the reset: {high[-1:] or "none"}'
        _start_walking(g)
        assert g.states_since(g.now_ns() - int(0.2e9))[-1] == 'walking', \
            (f'{g.fall_report(t_reset)}\nengine log:\n{g.log("walking_engine")[-3000:]}\n'
             f'{g.tails()}')


def test_estimator_killed_engine_stops_and_bridge_runs_on(fresh_graph):
    g = fresh_graph
    _start_walking(g)
    t_kill = g.now_ns()
    g.kill('state_estimator')
    # the bridge misses a few lockstep answers (lockstep_timeout_s each), then runs free
    assert g.spin_sim(1.0, timeout_s=30.0), f'/clock stopped\n{g.tails()}'
    assert g.alive('sim_bridge') and g.alive('walking_engine') and g.alive('kinematics')
    assert g.alive('lipm_model')
    log = g.log('lipm_model')
    m = re.search(r'no walk/com_state for ([0-9.]+) s: pendulum model runs open loop', log)
    assert m, log[-2000:]
    assert float(m.group(1)) <= 0.5
    assert 'sensor timeout: stopping open loop' in g.log('walking_engine'), \
        g.log('walking_engine')[-2000:]
    # the model runs open loop, the engine stops (/walk/gait_state) and keeps the kinematics fed
    # (the robot is brought down to stand: commands newer than the kill, all finite)
    assert set(g.states_since(t_kill)) & {'stopping', 'stand'}, g.states_since(t_kill)[-5:]
    assert g.commands[-1][0] > t_kill
    assert all(math.isfinite(v) for v in g.commands[-1][1])
    res = g.call('/walk/stop')
    assert res is not None and res.success
    state = res.message.rsplit(' ', 1)[-1]
    assert state in ('stopping', 'stand'), res.message
    log = g.log('sim_bridge')
    assert 'lockstep: no answer for stamp' in log and 'running free' in log, log[-2000:]
    clock_before = g.now_ns()
    assert g.spin_sim(0.5, timeout_s=20.0)
    assert g.now_ns() > clock_before >= t_kill


def test_lipm_model_killed_engine_stands_and_bridge_runs_on(fresh_graph):
    g = fresh_graph
    _start_walking(g)
    t_kill = g.now_ns()
    g.kill('lipm_model')
    assert g.spin_sim(1.0, timeout_s=30.0), f'/clock stopped\n{g.tails()}'
    assert g.alive('sim_bridge') and g.alive('walking_engine') and g.alive('kinematics')
    log = g.log('walking_engine')
    m = re.search(r'no walk/lipm for ([0-9.]+) s: standing', log)
    assert m, log[-2000:]
    assert float(m.group(1)) <= 0.5
    # the engine stands with both feet down and keeps the kinematics fed with finite commands
    assert g.states_since(t_kill + int(0.5e9))[-1] == 'stand', g.states_since(t_kill)[-5:]
    assert g.commands[-1][0] > t_kill
    assert all(math.isfinite(v) for v in g.commands[-1][1])


def test_kinematics_killed_bridge_holds_and_others_respond(fresh_graph):
    g = fresh_graph
    _start_walking(g)
    g.kill('kinematics')
    t_kill = g.now_ns()
    last_cmd = g.commands[-1][1]
    assert g.spin_sim(1.0, timeout_s=30.0), f'/clock stopped\n{g.tails()}'
    assert g.alive('sim_bridge') and g.alive('walking_engine') and g.alive('state_estimator')
    # the rest of the graph still runs on the bridge's cycles
    assert any(t > t_kill + int(0.5e9) for t in g.com_state), 'estimator silent'
    n_gait = len(g.gait)
    res = g.call('/walk/stop')
    assert res is not None and res.success, g.tails()
    assert g.spin_sim(0.5)
    assert len(g.gait) > n_gait
    assert g.states_since(g.now_ns() - int(0.2e9))[-1] in ('stopping', 'stand', 'fallen')
    # the bridge holds the last posture: joints stay near the last command
    err = max(abs(a - b) for a, b in zip(g.last_positions, last_cmd))
    assert err < 0.05, f'max joint deviation from the last command {err:.3f} rad'


def test_graph_walks_forward_at_0p2_mps(fresh_graph):
    """The node graph (not the in-process loop) follows /cmd_vel 0.2 m/s for 10 sim s."""
    g = fresh_graph
    assert g.spin_until(lambda: g.torso_x, 10.0), 'no ground truth yet\n' + g.tails()
    t0 = g.now_ns()
    x0 = g.torso_x[-1][1]
    for _ in range(100):                      # a teleop streaming at 10 Hz
        g.cmd_vel(0.2, 0.0, 0.0)
        assert g.spin_sim(0.1), g.tails()
    assert not g.fallen_since(t0), g.fall_report(t0)
    assert 'walking' in g.states_since(t0)
    distance = g.torso_x[-1][1] - x0
    assert 1.4 <= distance <= 2.4, f'{distance:.2f} m in 10 s at 0.2 m/s'   # ramp-up included
