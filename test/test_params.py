"""Tests of nao_walk.description.params: defaults only from config/*.yaml, one strict loader."""
from __future__ import annotations

import dataclasses

import pytest

from nao_walk.controller.walk_config import SECTIONS, WalkConfig, WalkConfigError
from nao_walk.description.params import ParamsError, build_params, coerce, config_defaults
from nao_walk.description.resources import load_config


@pytest.mark.parametrize('section', sorted(SECTIONS))
def test_every_walk_parameter_default_is_the_shipped_yaml_value(section):
    cls, shipped = SECTIONS[section], load_config('walk')[section]
    assert {f.name for f in dataclasses.fields(cls)} == set(shipped)
    obj = cls()
    for key, value in shipped.items():
        assert getattr(obj, key) == (tuple(value) if isinstance(value, list) else value), key


def test_walk_config_overrides_key_by_key_and_rejects_typos():
    cfg = WalkConfig.load({'gait': {'max_forward_speed_mps': 0.3}})
    assert cfg.gait.max_forward_speed_mps == 0.3
    assert cfg.gait.max_side_speed_mps == WalkConfig().gait.max_side_speed_mps
    with pytest.raises(WalkConfigError, match='max_speed'):
        WalkConfig.load({'gait': {'max_speed': 1.0}})
    with pytest.raises(WalkConfigError, match='gaits'):
        WalkConfig.load({'gaits': {}})
    with pytest.raises(WalkConfigError):
        WalkConfig.load({'gait': {'auto_start': 'yes'}})


def test_a_default_in_the_code_or_a_missing_key_is_refused_at_class_creation():
    with pytest.raises(ParamsError, match='not in the code'):
        @dataclasses.dataclass
        @config_defaults('walk', 'fall')
        class Coded:
            tilt_limit_rad: float = 1.0
            tau_s: float
            hold_s: float
    with pytest.raises(ParamsError, match='missing'):
        @dataclasses.dataclass
        @config_defaults('walk', 'fall')
        class Missing:
            tilt_limit_rad: float
            tau_s: float
            hold_s: float
            extra_s: float
    with pytest.raises(ParamsError, match='unknown'):
        @dataclasses.dataclass
        @config_defaults('walk', 'fall')
        class Unknown:
            tilt_limit_rad: float


def test_coerce_and_build_params():
    assert coerce('float', '0.5', 'x') == 0.5 and coerce('int', 3.0, 'x') == 3
    with pytest.raises(ParamsError):
        coerce('float', 'abc', 'x')
    with pytest.raises(ParamsError):
        coerce('int', True, 'x')
    fall = build_params(SECTIONS['fall'], {'tau_s': 0.5})
    assert fall.tau_s == 0.5 and fall.hold_s == SECTIONS['fall']().hold_s
