"""Walking strategies of the ``lipm_model`` node, one interface (:mod:`.walking_model`):

- ``lipm``: the closed-loop 3D-LIPM of thesis 8.2 (:class:`nao_walk.lipm.PendulumModel`);
- ``lipm_alternative``: the same with the thesis 8.4 x update
  (:mod:`nao_walk.lipm.alternative`), options from ``config/walk.yaml`` ``lipm_model``;
- ``preview``: cart-table ZMP preview control (:mod:`.preview_strategy`);
- ``open_loop``: the 3D-LIPM without measurement feedback (:mod:`.open_loop`).
"""
from nao_walk.strategies.factory import STRATEGIES, StrategyError, install_strategy, make_walking_model
from nao_walk.strategies.walking_model import WalkingModel

__all__ = ['STRATEGIES', 'StrategyError', 'WalkingModel', 'install_strategy',
           'make_walking_model']
