"""Goal-walking parameters from ``config/goal.yaml`` (sections ``planner``, ``follower``,
``goal_walker``) as typed objects; keys match the YAML and the ROS parameter names
``<section>.<key>`` of the ``goal_walker`` node."""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

from nao_walk.description.resources import load_config
from nao_walk.planning.legged_plan import PlannerParams
from nao_walk.planning.path_follower import FollowerParams
from nao_walk.planning.segments import SegmentError, SpeedLimits

LIMIT_KEYS = {'forward_speed_mps': 'forward_mps', 'backward_speed_mps': 'backward_mps',
              'side_speed_mps': 'side_mps', 'yaw_rate_radps': 'yaw_rate_radps'}
PLANNER_FLAGS = ('use_dubins', 'use_turn_in_place', 'use_shift')


@dataclass(frozen=True)
class WalkerParams:
    """Node-level settings (see config/goal.yaml, section ``goal_walker``)."""

    max_goal_distance_m: float = 10.0
    quaternion_tolerance: float = 0.01
    odom_timeout_s: float = 0.5
    progress_period_s: float = 0.1
    stop_on_arrival: bool = True
    foreign_cmd_vel_aborts: bool = True


@dataclass(frozen=True)
class GoalConfig:
    planner: PlannerParams
    follower: FollowerParams
    walker: WalkerParams
    sample_spacing_m: float = 0.02
    sample_spacing_rad: float = 0.05
    heading_weight_m_per_rad: float = 0.15


def _number(section: str, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SegmentError(f'{section}.{key} must be a finite number, got {value!r}')
    return float(value)


def goal_config_from_dict(cfg: dict) -> GoalConfig:
    """Build the parameters from a dict shaped like config/goal.yaml (missing keys: defaults;
    unknown keys raise)."""
    planner = dict(cfg.get('planner') or {})
    follower = dict(cfg.get('follower') or {})
    walker = dict(cfg.get('goal_walker') or {})
    limits = SpeedLimits(**{LIMIT_KEYS[k]: _number('planner', k, planner.pop(k))
                            for k in list(planner) if k in LIMIT_KEYS})
    sampling = {k: _number('planner', k, planner.pop(k)) for k in
                ('sample_spacing_m', 'sample_spacing_rad', 'heading_weight_m_per_rad')
                if k in planner}
    flags = {k: bool(planner.pop(k)) for k in PLANNER_FLAGS if k in planner}
    known = {'turning_radius_m', 'switch_s'}
    unknown = set(planner) - known
    if unknown:
        raise SegmentError(f'unknown planner keys {sorted(unknown)}')
    pp = PlannerParams(limits=limits, **flags,
                       **{k: _number('planner', k, v) for k, v in planner.items()})
    follower_keys = {f.name for f in fields(FollowerParams)} - {'limits'}
    unknown = set(follower) - follower_keys
    if unknown:
        raise SegmentError(f'unknown follower keys {sorted(unknown)}')
    fp = FollowerParams(limits=limits,
                        **{k: _number('follower', k, v) for k, v in follower.items()})
    walker_keys = {f.name: f for f in fields(WalkerParams)}
    unknown = set(walker) - set(walker_keys)
    if unknown:
        raise SegmentError(f'unknown goal_walker keys {sorted(unknown)}')
    wp = WalkerParams(**{k: (bool(v) if isinstance(getattr(WalkerParams, k), bool)
                             else _number('goal_walker', k, v)) for k, v in walker.items()})
    if not (wp.max_goal_distance_m > 0 and wp.quaternion_tolerance > 0
            and wp.odom_timeout_s > 0 and wp.progress_period_s > 0):
        raise SegmentError('goal_walker distances, tolerances and periods must be > 0')
    return GoalConfig(pp, fp, wp, **sampling)


def load_goal_config(overrides: dict | None = None) -> GoalConfig:
    """config/goal.yaml with ``overrides`` (same shape, per section) merged in."""
    cfg = load_config('goal')
    for section, values in (overrides or {}).items():
        cfg[section] = {**(cfg.get(section) or {}), **values}
    return goal_config_from_dict(cfg)
