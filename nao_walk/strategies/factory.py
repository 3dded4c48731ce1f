"""One place that turns a strategy name into a walking model (see :mod:`nao_walk.strategies`)."""
from __future__ import annotations

from dataclasses import replace

from nao_walk.lipm.pendulum_model import PendulumModel, PendulumModelParams
from nao_walk.lipm.phase import LipmParams
from nao_walk.preview import PreviewParams
from nao_walk.strategies.open_loop import OpenLoopModel
from nao_walk.strategies.preview_strategy import PreviewModelParams, PreviewWalkingModel
from nao_walk.strategies.walking_model import WalkingModel

STRATEGIES = ('lipm', 'lipm_alternative', 'preview', 'open_loop')


class StrategyError(ValueError):
    """Unknown strategy name."""


def make_walking_model(name: str, lipm_params: LipmParams | None = None,
                       model_params: PendulumModelParams | None = None,
                       preview_model: PreviewModelParams | None = None,
                       preview: PreviewParams | None = None) -> WalkingModel:
    """The walking model of strategy ``name`` (one of :data:`STRATEGIES`). ``lipm`` and
    ``lipm_alternative`` force ``model_params.alternative_x`` off/on; the preview's table
    height defaults to the pendulum height ``lipm_params.com_height_m``."""
    lp = lipm_params or LipmParams()
    opt = model_params or PendulumModelParams()
    if name == 'lipm':
        return PendulumModel(lp, replace(opt, alternative_x=False))
    if name == 'lipm_alternative':
        return PendulumModel(lp, replace(opt, alternative_x=True))
    if name == 'open_loop':
        return OpenLoopModel(lp, opt)
    if name == 'preview':
        pp = preview or replace(PreviewParams(), com_height_m=lp.com_height_m)
        return PreviewWalkingModel(lp, preview_model, pp)
    raise StrategyError(f'unknown strategy {name!r}: one of {", ".join(STRATEGIES)}')


def install_strategy(controller, name: str, preview_model: PreviewModelParams | None = None,
                     preview: PreviewParams | None = None) -> WalkingModel:
    """Swap the walking model of an in-process :class:`nao_walk.controller.closed_loop.
    WalkController` (its ``walker.model``) for strategy ``name``, with the controller's
    ``lipm``/``lipm_model`` configuration; returns the new model."""
    c = controller.config
    model = make_walking_model(name, controller.walker.lp, c.model, preview_model, preview)
    model.reset(controller.walker.engine.i.side)
    controller.walker.model = model
    return model
