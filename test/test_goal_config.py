"""config/goal.yaml as typed parameters (nao_walk.planning.goal_config)."""
import pytest

from nao_walk.description.params import ParamsError
from nao_walk.description.resources import load_config
from nao_walk.planning.goal_config import SECTIONS, goal_config_from_dict, load_goal_config
from nao_walk.planning.segments import SegmentError


def test_shipped_file_is_the_defaults():
    cfg = load_goal_config()
    raw = load_config('goal')
    assert set(raw) == set(SECTIONS)
    assert cfg.limits.forward_mps == raw['limits']['forward_mps']
    assert cfg.planner.turning_radius_m == raw['planner']['turning_radius_m']
    assert cfg.follower.lookahead_m == raw['follower']['lookahead_m']
    assert cfg.sampling.spacing_m == raw['sampling']['spacing_m']
    assert cfg.walker.max_goal_distance_m == raw['goal_walker']['max_goal_distance_m']
    # the plan speeds stay within the walking engine's limits
    gait = load_config('walk')['gait']
    assert cfg.limits.forward_mps <= gait['max_forward_speed_mps']
    assert cfg.limits.backward_mps <= gait['max_backward_speed_mps']
    assert cfg.limits.side_mps <= gait['max_side_speed_mps']
    assert cfg.limits.yaw_rate_radps <= gait['max_yaw_rate_radps']


def test_overrides_and_errors():
    cfg = load_goal_config({'limits': {'forward_mps': 0.1}, 'goal_walker': {'stop_on_arrival': False}})
    assert cfg.limits.forward_mps == 0.1 and cfg.walker.stop_on_arrival is False
    with pytest.raises(ParamsError):
        goal_config_from_dict({'planner': {'no_such_key': 1.0}})
    with pytest.raises(ParamsError):
        goal_config_from_dict({'nonsense': {}})
    with pytest.raises(ParamsError):
        goal_config_from_dict({'goal_walker': {'stop_on_arrival': 'no'}})
    with pytest.raises(SegmentError):
        goal_config_from_dict({'limits': {'side_mps': -1.0}})
