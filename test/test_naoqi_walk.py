"""The walking graph walks through ``naoqi_bridge`` and ``fake_naoqi`` (the MuJoCo NAO behind NAOqi's
protocol, 10 ms DCM, 1/50 of real time): 0.2 m/s for 10 s without a fall, judged by the simulator's ground truth."""
from __future__ import annotations

import pytest

from bridge_graph import FakeRobotGraph

WALK_S = 10.0
SPEED_MPS = 0.2


@pytest.fixture
def naoqi_graph(tmp_path):
    g = FakeRobotGraph(tmp_path, 'naoqi')
    try:
        g.bring_up_fake(300.0)
        yield g
    finally:
        g.close()


def test_walks_0p2_mps_for_10_s_through_fake_naoqi(naoqi_graph):
    g = naoqi_graph
    assert g.spin_sim(1.0, 600.0), g.tails()
    t0 = g.now_ns()
    res = g.call('/walk/start', 120.0)
    assert res is not None and res.success, g.tails()
    assert g.spin_until(lambda: 'walking' in g.states_since(t0), 900.0), g.tails()
    x0 = g.torso_x[-1][1]
    g.cmd_vel(SPEED_MPS)
    assert g.spin_sim(WALK_S, 2400.0), g.tails()
    x1 = g.torso_x[-1][1]
    assert not g.fallen_since(t0), g.fall_report(t0) + '\n' + g.tails()
    assert min(z for t, z in g.torso_z if t >= t0) > 0.25
    # the speed ramps up from 0; over 10 s at least half the commanded distance
    assert x1 - x0 > 0.5 * SPEED_MPS * WALK_S, (x0, x1, g.tails())
    log = g.log('naoqi_bridge')
    assert 'exiting' not in log, log[-3000:]
