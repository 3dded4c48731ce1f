"""Goal-walking parameters: the sections of ``config/goal.yaml`` as typed objects.

Sections and classes: ``limits`` → :class:`SpeedLimits`, ``planner`` → :class:`PlannerParams`,
``sampling`` → :class:`SamplingParams`, ``follower`` → :class:`FollowerParams`, ``goal_walker``
→ :class:`WalkerParams`. The keys are the ROS parameter names ``<section>.<key>`` of the
``goal_walker`` node.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from nao_walk.description.params import ParamsError, build_params, config_defaults
from nao_walk.description.resources import load_config
from nao_walk.planning.legged_plan import PlannerParams
from nao_walk.planning.path_follower import FollowerParams
from nao_walk.planning.sampled_path import SamplingParams
from nao_walk.planning.segments import SegmentError, SpeedLimits


@dataclass(frozen=True)
@config_defaults('goal', 'goal_walker')
class WalkerParams:
    """Node-level settings of ``goal_walker`` (config/goal.yaml, section ``goal_walker``)."""

    max_goal_distance_m: float
    quaternion_tolerance: float
    odom_timeout_s: float
    progress_period_s: float
    stop_on_arrival: bool
    foreign_cmd_vel_aborts: bool

    def __post_init__(self) -> None:
        if not (self.max_goal_distance_m > 0 and self.quaternion_tolerance > 0
                and self.odom_timeout_s > 0 and self.progress_period_s > 0):
            raise SegmentError('goal_walker distances, tolerances and periods must be > 0')


SECTIONS: dict[str, type] = {'limits': SpeedLimits, 'planner': PlannerParams,
                             'sampling': SamplingParams, 'follower': FollowerParams,
                             'goal_walker': WalkerParams}


@dataclass(frozen=True)
class GoalConfig:
    limits: SpeedLimits
    planner: PlannerParams
    sampling: SamplingParams
    follower: FollowerParams
    walker: WalkerParams


def goal_config_from_dict(cfg: Mapping[str, Any]) -> GoalConfig:
    """Build from a mapping shaped like config/goal.yaml (missing keys: shipped defaults;
    unknown sections or keys raise :class:`ParamsError`)."""
    unknown = sorted(set(cfg) - set(SECTIONS))
    if unknown:
        raise ParamsError(f'unknown goal config sections {unknown}')
    built = {name: build_params(cls, cfg.get(name), f'goal.{name}')
             for name, cls in SECTIONS.items()}
    return GoalConfig(built['limits'], built['planner'], built['sampling'], built['follower'],
                      built['goal_walker'])


def load_goal_config(overrides: Mapping[str, Mapping[str, Any]] | None = None) -> GoalConfig:
    """config/goal.yaml with ``overrides`` (same shape, per section) merged in."""
    cfg = load_config('goal')
    for section, values in (overrides or {}).items():
        cfg[section] = {**(cfg.get(section) or {}), **values}
    return goal_config_from_dict(cfg)
