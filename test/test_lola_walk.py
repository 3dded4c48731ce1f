"""The walking graph walks through ``lola_bridge`` and ``fake_lola`` (the MuJoCo NAO behind LoLA's
protocol, 12 ms cycle): 0.2 m/s commanded for 10 s without a fall and at least 0.08 m/s over the
last 5 s, judged by the simulator's ground truth."""
from __future__ import annotations

import math

import pytest

from bridge_graph import FakeRobotGraph

pytestmark = pytest.mark.graph      # starts the node graph as processes (slow)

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
    # the speed ramps up from 0 over ~2 s: judged on the last 5 s as the distance the torso
    # covered in the plane (a slow heading drift is not lost speed; it is reported beside it).
    # Bound 0.4 of the command: this test proves the bridge path walks; the walk's speed is
    # measured by bench/bridges.py (0.167-0.171 m/s here, idle or loaded). Twice a run through
    # this graph settled at 0.092 m/s along x without a fall (once in CI), cause not found
    # (README, V6 row); the message below prints what is needed to find it.
    t_end = g.torso_planar[-1][0]
    late = [p for p in g.torso_planar if p[0] >= t_end - int(5e9)]
    (ta, xa, ya, yaw_a), (tb, xb, yb, yaw_b) = late[0], late[-1]
    v = math.hypot(xb - xa, yb - ya) / ((tb - ta) * 1e-9)
    seen = (f'v {v:.3f} m/s over the last {(tb - ta) * 1e-9:.1f} s; torso (x, y, yaw) '
            f'({xa:.3f}, {ya:.3f}, {yaw_a:.3f}) -> ({xb:.3f}, {yb:.3f}, {yaw_b:.3f}); '
            f'walk began at x {x0:.3f}\n{g.log("fake_lola")[-400:]}\n{g.log("lola_bridge")[-600:]}\n'
            f'{g.log("state_estimator")[-600:]}\n{g.log("walking_engine")[-600:]}')
    assert v > 0.4 * SPEED_MPS, seen
    assert x1 > x0
    log = g.log('lola_bridge')
    assert 'LoLA link lost' not in log, log[-3000:]
