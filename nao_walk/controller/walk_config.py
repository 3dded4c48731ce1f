"""All walking parameters in one object; the defaults are ``config/walk.yaml``.

Sections: ``lipm``, ``lipm_model``, ``gait``, ``swing``, ``speed``, ``tilt_filter``,
``com_filter``, ``support``, ``fall``, ``balance``, ``odometry``, ``kinematics``. Each parameter class takes its defaults
from its section (:func:`nao_walk.description.params.config_defaults`), so the YAML file is the
only place a default lives; overrides go through one loader that rejects unknown sections and
keys (a typo must not silently keep a default).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import yaml

from nao_walk.estimation.com_filter import ComFilterParams
from nao_walk.gait.ankle_balance import AnkleBalanceParams
from nao_walk.gait.engine import GaitParams
from nao_walk.lipm.phase import LipmParams
from nao_walk.lipm.pendulum_model import PendulumModelParams
from nao_walk.description.params import ParamsError, build_params, config_defaults
from nao_walk.description.resources import config_path
from nao_walk.estimation.fall_detector import FallParams
from nao_walk.estimation.load_odometry import OdometryParams
from nao_walk.gait.speed_controller import SpeedParams
from nao_walk.estimation.support_foot import SupportParams
from nao_walk.gait.swing_foot import SwingParams
from nao_walk.estimation.tilt_filter import TiltFilterParams


class WalkConfigError(ValueError):
    """Unknown section or key, or a value of the wrong type."""


@dataclass(frozen=True)
@config_defaults('walk', 'kinematics')
class IkParams:
    """CoM fixed-point iteration of the whole-body IK (thesis 8.2)."""

    ik_iterations: int
    ik_tolerance_m: float
    hip_pitch_rate_fraction: float    # HipPitch commands within this x its no-load speed (0 = off)


SECTIONS = {'lipm': LipmParams, 'lipm_model': PendulumModelParams, 'gait': GaitParams,
            'swing': SwingParams, 'speed': SpeedParams, 'tilt_filter': TiltFilterParams,
            'com_filter': ComFilterParams, 'support': SupportParams, 'fall': FallParams,
            'balance': AnkleBalanceParams, 'odometry': OdometryParams,
            'kinematics': IkParams}


def _build(section: str, cfg: dict | None):
    try:
        return build_params(SECTIONS[section], cfg, section)
    except (ParamsError, TypeError) as exc:
        raise WalkConfigError(str(exc)) from exc


@dataclass(frozen=True)
class WalkConfig:
    """Every walking parameter; the defaults are ``config/walk.yaml`` (see :mod:`params`)."""

    lipm: LipmParams = field(default_factory=LipmParams)
    model: PendulumModelParams = field(default_factory=PendulumModelParams)
    gait: GaitParams = field(default_factory=GaitParams)
    swing: SwingParams = field(default_factory=SwingParams)
    speed: SpeedParams = field(default_factory=SpeedParams)
    tilt: TiltFilterParams = field(default_factory=TiltFilterParams)
    com_filter: ComFilterParams = field(default_factory=ComFilterParams)
    support: SupportParams = field(default_factory=SupportParams)
    fall: FallParams = field(default_factory=FallParams)
    balance: AnkleBalanceParams = field(default_factory=AnkleBalanceParams)
    odometry: OdometryParams = field(default_factory=OdometryParams)
    ik: IkParams = field(default_factory=IkParams)

    @property
    def ik_iterations(self) -> int:
        return self.ik.ik_iterations

    @property
    def ik_tolerance_m(self) -> float:
        return self.ik.ik_tolerance_m

    @classmethod
    def from_dict(cls, cfg: dict) -> 'WalkConfig':
        """Sections of ``cfg`` override the shipped values key by key; unknown names raise."""
        unknown = set(cfg) - set(SECTIONS)
        if unknown:
            raise WalkConfigError(f'unknown sections: {sorted(unknown)}')
        return cls(lipm=_build('lipm', cfg.get('lipm')),
                   model=_build('lipm_model', cfg.get('lipm_model')), gait=_build('gait', cfg.get('gait')),
                   swing=_build('swing', cfg.get('swing')), speed=_build('speed', cfg.get('speed')),
                   tilt=_build('tilt_filter', cfg.get('tilt_filter')),
                   com_filter=_build('com_filter', cfg.get('com_filter')),
                   support=_build('support', cfg.get('support')),
                   fall=_build('fall', cfg.get('fall')),
                   balance=_build('balance', cfg.get('balance')),
                   odometry=_build('odometry', cfg.get('odometry')),
                   ik=_build('kinematics', cfg.get('kinematics')))

    @classmethod
    def load(cls, overrides: dict | None = None) -> 'WalkConfig':
        """The shipped configuration with ``overrides`` (``{section: {key: value}}``) applied."""
        for section, values in (overrides or {}).items():
            if not isinstance(values, dict):
                raise WalkConfigError(f'override of section {section!r} must be a mapping')
        return cls.from_dict(dict(overrides or {}))


def read_overrides(name_or_path: str | Path) -> dict[str, dict]:
    """A partial ``config/walk.yaml`` (``{section: {key: value}}``, e.g. ``config/tuned/*.yaml``
    from the tuner) as overrides for :meth:`WalkConfig.load`: a file path, or a name under
    ``config/`` (``'tuned/walk'``). Unknown sections or keys raise :class:`WalkConfigError`."""
    path = Path(name_or_path)
    if not path.is_file():
        path = config_path(str(name_or_path))
    data = yaml.safe_load(path.read_text(encoding='utf-8')) or {}
    if not isinstance(data, dict) or not all(isinstance(v, dict) for v in data.values()):
        raise WalkConfigError(f'{path}: expected sections of key: value mappings')
    WalkConfig.load(data)
    return data
