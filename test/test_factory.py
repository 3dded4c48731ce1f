import pytest

from nao_walk.controller.closed_loop import WalkController
from nao_walk.lipm.pendulum_model import PendulumModel
from nao_walk.strategies import STRATEGIES, StrategyError, WalkingModel, install_strategy, make_walking_model
from nao_walk.strategies.open_loop import OpenLoopModel
from nao_walk.strategies.preview_strategy import PreviewWalkingModel


def test_every_strategy_builds_a_walking_model():
    kinds = {name: make_walking_model(name) for name in STRATEGIES}
    assert all(isinstance(m, WalkingModel) for m in kinds.values())
    assert isinstance(kinds['lipm'], PendulumModel) and not kinds['lipm'].opt.alternative_x
    assert kinds['lipm_alternative'].opt.alternative_x
    assert isinstance(kinds['open_loop'], OpenLoopModel)
    assert isinstance(kinds['preview'], PreviewWalkingModel)
    assert kinds['preview'].gains.params.com_height_m == kinds['lipm'].lp.com_height_m


def test_unknown_strategy_raises():
    with pytest.raises(StrategyError, match='unknown strategy'):
        make_walking_model('cart')


def test_install_strategy_swaps_the_in_process_model():
    ctl = WalkController()
    model = install_strategy(ctl, 'preview')
    assert ctl.walker.model is model
    assert ctl.walker.phase is None and ctl.walker.support == model.side
