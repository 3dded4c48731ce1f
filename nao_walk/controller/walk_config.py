"""All walking parameters in one object, loaded from ``config/walk.yaml``.

Sections (each optional; missing keys keep the dataclass defaults): ``lipm``, ``lipm_model``,
``gait``,
``swing``, ``speed``, ``tilt_filter``, ``com_filter``, ``support``, ``kinematics``. An unknown
section or key raises :class:`WalkConfigError` (a typo must not silently keep a default).
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields

from nao_walk.estimation.com_filter import ComFilterParams
from nao_walk.gait.ankle_balance import AnkleBalanceParams
from nao_walk.gait.engine import GaitParams
from nao_walk.lipm.phase import LipmParams
from nao_walk.lipm.pendulum_model import PendulumModelParams
from nao_walk.description.resources import ResourceNotFoundError, load_config
from nao_walk.gait.speed_controller import SpeedParams
from nao_walk.estimation.support_foot import SupportParams
from nao_walk.gait.swing_foot import SwingParams
from nao_walk.estimation.tilt_filter import TiltFilterParams


class WalkConfigError(ValueError):
    """Unknown section or key, or a value of the wrong type."""


SECTIONS = {'lipm': LipmParams, 'lipm_model': PendulumModelParams, 'gait': GaitParams, 'swing': SwingParams, 'speed': SpeedParams,
            'tilt_filter': TiltFilterParams, 'com_filter': ComFilterParams,
            'support': SupportParams, 'balance': AnkleBalanceParams}
KINEMATICS_KEYS = {'ik_iterations': int, 'ik_tolerance_m': float}


def _build(section: str, cfg: dict | None):
    cls = SECTIONS[section]
    if not cfg:
        return cls()
    defaults = cls()
    known = {f.name for f in fields(cls)}
    unknown = set(cfg) - known
    if unknown:
        raise WalkConfigError(f'unknown keys in {section}: {sorted(unknown)}')
    kwargs = {}
    for key, value in cfg.items():
        kind = type(getattr(defaults, key))
        try:
            kwargs[key] = kind(value)
        except (TypeError, ValueError) as exc:
            raise WalkConfigError(f'{section}.{key}: {value!r} is not a {kind.__name__}') from exc
    return cls(**kwargs)


@dataclass(frozen=True)
class WalkConfig:
    lipm: LipmParams = field(default_factory=LipmParams)
    model: PendulumModelParams = field(default_factory=PendulumModelParams)
    gait: GaitParams = field(default_factory=GaitParams)
    swing: SwingParams = field(default_factory=SwingParams)
    speed: SpeedParams = field(default_factory=SpeedParams)
    tilt: TiltFilterParams = field(default_factory=TiltFilterParams)
    com_filter: ComFilterParams = field(default_factory=ComFilterParams)
    support: SupportParams = field(default_factory=SupportParams)
    balance: AnkleBalanceParams = field(default_factory=AnkleBalanceParams)
    ik_iterations: int = 3
    ik_tolerance_m: float = 1e-4

    @classmethod
    def from_dict(cls, cfg: dict) -> 'WalkConfig':
        unknown = set(cfg) - set(SECTIONS) - {'kinematics'}
        if unknown:
            raise WalkConfigError(f'unknown sections: {sorted(unknown)}')
        kin = dict(cfg.get('kinematics') or {})
        if set(kin) - set(KINEMATICS_KEYS):
            raise WalkConfigError(f'unknown keys in kinematics: {sorted(set(kin) - set(KINEMATICS_KEYS))}')
        return cls(lipm=_build('lipm', cfg.get('lipm')),
                   model=_build('lipm_model', cfg.get('lipm_model')), gait=_build('gait', cfg.get('gait')),
                   swing=_build('swing', cfg.get('swing')), speed=_build('speed', cfg.get('speed')),
                   tilt=_build('tilt_filter', cfg.get('tilt_filter')),
                   com_filter=_build('com_filter', cfg.get('com_filter')),
                   support=_build('support', cfg.get('support')),
                   balance=_build('balance', cfg.get('balance')),
                   ik_iterations=int(kin.get('ik_iterations', 3)),
                   ik_tolerance_m=float(kin.get('ik_tolerance_m', 1e-4)))

    @classmethod
    def load(cls, overrides: dict | None = None) -> 'WalkConfig':
        """``config/walk.yaml`` (defaults if absent), then ``overrides`` per section."""
        try:
            cfg = load_config('walk')
        except ResourceNotFoundError:
            cfg = {}
        for section, values in (overrides or {}).items():
            if isinstance(values, dict):
                cfg.setdefault(section, {}).update(values)
            else:
                cfg[section] = values
        return cls.from_dict(cfg)
