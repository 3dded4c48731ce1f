"""The walking graph walks through ``lola_bridge`` and ``fake_lola`` (the MuJoCo NAO behind LoLA's
protocol, 12 ms cycle): 0.2 m/s for 10 s without a fall, judged by the simulator's ground truth."""
from __future__ import annotations

import pytest

from bridge_graph import FakeRobotGraph

WALK_S = 10.0
SPEED_MPS = 0.2


@pytest.fixture
def lola_graph(tmp_path):
    g = FakeRobotGraph(tmp_path, 'lola')
    try:
        g.bring_up_fake(90.0)
        yield g
    finally:
        g.close()


def test_walks_0p2_mps_for_10_s_through_fake_lola(lola_graph):
    g = lola_graph
    assert g.spin_sim(1.0), g.tails()
    t0 = g.now_ns()
    res = g.call('/walk/start', 30.0)
    assert res is not None and res.success, g.tails()
    assert g.spin_until(lambda: 'walking' in g.states_since(t0), 60.0), g.tails()
    x0 = g.torso_x[-1][1]
    g.cmd_vel(SPEED_MPS)
    assert g.spin_sim(WALK_S, 600.0), g.tails()
    x1 = g.torso_x[-1][1]
    assert not g.fallen_since(t0), g.fall_report(t0) + '\n' + g.tails()
    assert min(z for t, z in g.torso_z if t >= t0) > 0.25
    # the speed ramps up from 0; over 10 s at least half the commanded distance
    assert x1 - x0 > 0.5 * SPEED_MPS * WALK_S, (x0, x1, g.tails())
    log = g.log('lola_bridge')
    assert 'LoLA link lost' not in log, log[-3000:]
