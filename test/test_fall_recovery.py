"""Fall recovery through the graph: push the robot over, /sim/reset + /walk/reset, walk again --
ten times in a row, each on the first try.

Before the estimator restarted its filters on /walk/reset, the standing robot read the tilt and
CoM velocity of the fall and fell again in 6 of 10 recoveries. /walk/start while fallen is
refused with a reason. Every other recovery waits 0.5 sim s between /sim/reset and /walk/reset:
before the fallen engine commanded the stand pose, the posture of the falling moment, stood up
at full stiffness by the reset, tipped the robot over again in such a gap.
"""
from __future__ import annotations

import pytest

from walking_graph import WalkingGraph

pytestmark = pytest.mark.graph

RECOVERIES = 10
WALK_AFTER_S = 2.0


@pytest.fixture
def graph(tmp_path):
    g = WalkingGraph(tmp_path)
    try:
        g.bring_up(90.0, 'lockstep_timeout_s:=1.5', composed=True)
        yield g
    finally:
        g.close()


def _push_over(g: WalkingGraph) -> int:
    """Push sideways until the engine reports 'fallen'; returns the sim time [ns] of the push."""
    for force in (120.0, 200.0, 300.0):
        t_push = g.now_ns()
        g.push(0.0, force, 0.0, duration_s=0.3)
        g.spin_until(lambda: 'fallen' in g.states_since(t_push)
                     or g.now_ns() > t_push + int(3e9), 60.0)
        if 'fallen' in g.states_since(t_push):
            return t_push
    raise AssertionError(f'no fall after a {force} N push\n{g.tails()}')


def test_ten_falls_each_recovered_to_walking_on_the_first_try(graph):
    g = graph
    for k in range(RECOVERIES):
        t0 = g.now_ns()
        res = g.call('/walk/start')
        assert res is not None and res.success, f'recovery {k}: {res}\n{g.tails()}'
        assert g.spin_until(lambda: 'walking' in g.states_since(t0), 60.0), g.tails()
        assert g.spin_sim(0.5), g.tails()
        _push_over(g)
        assert g.spin_sim(1.0), g.tails()
        refused = g.call('/walk/start')
        assert refused is not None and not refused.success and 'fallen' in refused.message
        # every other recovery leaves 0.5 sim s between /sim/reset and /walk/reset
        assert g.recover(gap_s=0.5 * (k % 2)), f'recovery {k}\n{g.tails()}'
        t_walk = g.now_ns()
        res = g.call('/walk/start')
        assert res is not None and res.success, f'recovery {k}: {res}'
        assert g.spin_until(lambda: 'walking' in g.states_since(t_walk), 60.0), g.tails()
        assert g.spin_sim(WALK_AFTER_S), g.tails()
        assert not g.fallen_since(t_walk), f'recovery {k} fell again: {g.fall_report(t_walk)}'
        assert g.states_since(t_walk)[-1] == 'walking', f'recovery {k}: {g.states_since(t_walk)[-5:]}'
    assert 'estimator filters restarted' in g.log('walking_controller')
