"""The tuner's parameter space: named walking parameters with bounds, in unit coordinates.

Each :class:`Parameter` is one key of ``config/walk.yaml`` (``section.key``) with bounds
[low, high] in its own unit. The optimizer works on u ∈ [0, 1]ⁿ:

    value = low + u · (high − low)

:meth:`ParameterSpace.overrides` turns u into ``{section: {key: value}}`` (a partial walk.yaml,
checked by :meth:`WalkConfig.load`), :meth:`ParameterSpace.start` gives u of the shipped values
(clipped into the bounds), so a run starts from the shipped configuration.

A space file (YAML) lists ``section.key: [low, high]``; :data:`DEFAULT_SPACE` is the shipped one:
the pendulum's lateral amplitude and origin range, step height and reach, speed PI gains and the
torso offset (the parameters the hand sweeps of bench/walk_sweep.py tuned).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import yaml

from nao_walk.controller.walk_config import SECTIONS, WalkConfig

DEFAULT_SPACE: dict[str, tuple[float, float]] = {
    'lipm.lateral_y0_m': (0.025, 0.045),
    'lipm_model.lateral_y0_gain_s': (0.0, 0.08),
    'lipm.origin_x_min_m': (-0.03, 0.0),
    'lipm.origin_x_max_m': (0.02, 0.07),
    'swing.step_height_m': (0.015, 0.045),
    'swing.reach_fraction': (0.7, 1.0),
    'speed.kp_rad_per_mps': (0.0, 0.4),
    'speed.ki_rad_per_m': (0.0, 1.5),
    'gait.torso_pitch_offset_rad': (-0.05, 0.1),
}


class SpaceError(ValueError):
    """Unknown parameter, bad bounds or a malformed space file."""


@dataclass(frozen=True)
class Parameter:
    section: str
    key: str
    low: float
    high: float

    @property
    def name(self) -> str:
        return f'{self.section}.{self.key}'


class ParameterSpace:
    """Ordered parameters (see module docstring); ``len(space)`` dimensions."""

    def __init__(self, bounds: Mapping[str, Sequence[float]] | None = None) -> None:
        bounds = DEFAULT_SPACE if bounds is None else bounds
        params = []
        for name, pair in bounds.items():
            section, _, key = str(name).partition('.')
            try:
                low, high = (float(v) for v in pair)
            except (TypeError, ValueError):
                raise SpaceError(f'{name}: bounds must be [low, high]') from None
            if section not in SECTIONS or not key:
                raise SpaceError(f'{name}: not a section.key of config/walk.yaml')
            if not (np.isfinite(low) and np.isfinite(high) and low < high):
                raise SpaceError(f'{name}: need finite low < high, got [{low}, {high}]')
            params.append(Parameter(section, key, low, high))
        if not params:
            raise SpaceError('the space needs at least one parameter')
        self.params: tuple[Parameter, ...] = tuple(params)
        self.shipped = WalkConfig.load()
        # every key must exist (WalkConfig.load rejects unknowns)
        self._shipped = np.array([self.value_of(self.shipped, p) for p in self.params])
        low = np.array([p.low for p in self.params])
        high = np.array([p.high for p in self.params])
        self._shipped_inside = (self._shipped >= low) & (self._shipped <= high)
        self._start = np.clip((self._shipped - low) / (high - low), 0.0, 1.0)
        WalkConfig.load(self.overrides(self.start()))

    @classmethod
    def from_file(cls, path: str | Path) -> 'ParameterSpace':
        data = yaml.safe_load(Path(path).read_text(encoding='utf-8'))
        if not isinstance(data, dict):
            raise SpaceError(f'{path}: expected a mapping section.key: [low, high]')
        return cls(data)

    def __len__(self) -> int:
        return len(self.params)

    @property
    def names(self) -> list[str]:
        return [p.name for p in self.params]

    @staticmethod
    def value_of(config: WalkConfig, p: Parameter) -> float:
        attr = {'lipm_model': 'model', 'tilt_filter': 'tilt', 'kinematics': 'ik'}.get(p.section,
                                                                                     p.section)
        try:
            return float(getattr(getattr(config, attr), p.key))
        except AttributeError:
            raise SpaceError(f'{p.name}: no such parameter in config/walk.yaml') from None

    def values(self, u: Sequence[float]) -> np.ndarray:
        """Parameter values of unit coordinates ``u`` (clipped to [0, 1])."""
        u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
        if u.shape != (len(self),):
            raise SpaceError(f'expected {len(self)} coordinates, got {u.shape}')
        low = np.array([p.low for p in self.params])
        high = np.array([p.high for p in self.params])
        out = low + u * (high - low)
        # the start coordinates give back the shipped values exactly (not rounded twice)
        exact = (u == self._start) & self._shipped_inside
        out[exact] = self._shipped[exact]
        return out

    def start(self) -> np.ndarray:
        """Unit coordinates of the shipped values (clipped into the bounds)."""
        return self._start.copy()

    def overrides(self, u: Sequence[float]) -> dict[str, dict[str, float]]:
        """``{section: {key: value}}`` for ``u`` (a partial config/walk.yaml)."""
        out: dict[str, dict[str, float]] = {}
        for p, v in zip(self.params, self.values(u)):
            out.setdefault(p.section, {})[p.key] = float(v)
        return out


__all__ = ['DEFAULT_SPACE', 'Parameter', 'ParameterSpace', 'SpaceError']
