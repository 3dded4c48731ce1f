"""Every walking strategy of the lipm_model node through the real node graph (5 processes,
lockstep sim time): walk in place 10 s, then forward at 0.15 m/s for 10 s, without a fall --
or, for a strategy that cannot, its documented failure mode.

The walking engine runs with each strategy's walk.yaml overrides (preview: config/preview.yaml
walk_overrides, the speed PI off)."""
from __future__ import annotations

import pytest

from nao_walk.tools.compare import strategy_overrides
from walking_graph import WalkingGraph

pytestmark = pytest.mark.graph      # starts the node graph as processes (slow)

WALK_S = 10.0
TIMEOUT_S = 600.0          # wall seconds per 10 s of sim time (a loaded 2-core machine)
# thesis 8.4 as shipped (12-sample fit): falls within the first 10 s in place (in process:
# 5.95 s, seed 0) -- the README lists it as a known failure
FALLS_IN_PLACE = {'lipm_alternative'}


class StrategyGraph(WalkingGraph):
    """The walking graph with extra parameters for some nodes."""

    def __init__(self, tmp, extra: dict[str, tuple[str, ...]]) -> None:
        super().__init__(tmp)
        self.extra = extra

    def start(self, name: str, *params: str):
        return super().start(name, *params, *self.extra.get(name, ()))


def _extra(strategy: str) -> dict[str, tuple[str, ...]]:
    engine = tuple(f'{s}.{k}:={str(v).lower() if isinstance(v, bool) else v}'
                   for s, k, v in strategy_overrides(strategy))
    return {'lipm_model': (f'strategy:={strategy}',), 'walking_engine': engine}


@pytest.mark.parametrize('strategy', ['lipm', 'lipm_alternative', 'preview', 'open_loop'])
def test_strategy_walks_in_place_and_forward_through_the_graph(strategy, tmp_path):
    g = StrategyGraph(tmp_path, _extra(strategy))
    try:
        g.bring_up(240.0, 'lockstep_timeout_s:=3.0')
        assert f'walking strategy: {strategy}' in g.log('lipm_model'), g.tails()
        t0 = g.now_ns()
        res = g.call('/walk/start', 30.0)
        assert res is not None and res.success, g.tails()
        assert g.spin_sim(WALK_S, TIMEOUT_S), g.tails()
        if strategy in FALLS_IN_PLACE:
            assert g.fallen_since(t0), 'expected the documented fall in place'
            assert g.spin_until(lambda: 'fallen' in g.states_since(t0), 60.0), g.tails()
            return
        assert 'walking' in g.states_since(t0), g.tails()
        assert not g.fallen_since(t0), g.fall_report(t0)
        t1 = g.now_ns()
        x1 = g.torso_x[-1][1]
        g.cmd_vel(0.15)
        assert g.spin_sim(WALK_S, TIMEOUT_S), g.tails()
        assert not g.fallen_since(t1), g.fall_report(t1)
        assert g.states_since(t1)[-1] == 'walking'
        assert g.torso_x[-1][1] - x1 > 0.6, f'walked {g.torso_x[-1][1] - x1:.2f} m in 10 s'
    finally:
        g.close()
