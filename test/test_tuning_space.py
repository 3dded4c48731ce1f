"""The tuner's parameter space: unit coordinates ↔ walk.yaml overrides."""
import numpy as np
import pytest

from nao_walk.controller.walk_config import WalkConfig
from nao_walk.tuning.space import DEFAULT_SPACE, ParameterSpace, SpaceError


def test_start_is_the_shipped_configuration():
    space = ParameterSpace()
    assert len(space) == len(DEFAULT_SPACE)
    shipped = WalkConfig.load()
    over = space.overrides(space.start())
    assert over['swing']['step_height_m'] == pytest.approx(shipped.swing.step_height_m)
    assert over['lipm']['lateral_y0_m'] == pytest.approx(shipped.lipm.lateral_y0_m)
    assert over['lipm_model']['lateral_y0_gain_s'] == pytest.approx(
        shipped.model.lateral_y0_gain_s)


def test_unit_coordinates_map_linearly_and_clip():
    space = ParameterSpace({'swing.step_height_m': (0.02, 0.04), 'speed.ki_rad_per_m': (0, 1)})
    assert space.values([0.5, 0.25]) == pytest.approx([0.03, 0.25])
    assert space.values([-1.0, 2.0]) == pytest.approx([0.02, 1.0])
    cfg = WalkConfig.load(space.overrides([1.0, 0.0]))
    assert cfg.swing.step_height_m == pytest.approx(0.04) and cfg.speed.ki_rad_per_m == 0.0


@pytest.mark.parametrize('bounds', [{'swing.step_hieght_m': (0.0, 1.0)},
                                    {'nosection.key': (0.0, 1.0)},
                                    {'swing.step_height_m': (0.05, 0.01)},
                                    {'swing.step_height_m': (0.0, np.inf)}, {}])
def test_bad_space_raises(bounds):
    with pytest.raises(SpaceError):
        ParameterSpace(bounds)


def test_space_file(tmp_path):
    path = tmp_path / 'space.yaml'
    path.write_text('swing.step_height_m: [0.02, 0.04]\nspeed.kp_rad_per_mps: [0.0, 0.3]\n')
    assert ParameterSpace.from_file(path).names == ['swing.step_height_m',
                                                    'speed.kp_rad_per_mps']


def test_start_gives_the_shipped_values_exactly():
    space = ParameterSpace()
    shipped = WalkConfig.load()
    assert space.overrides(space.start())['lipm']['origin_x_min_m'] == shipped.lipm.origin_x_min_m
    # out of the bounds: the start is clipped and so is the value
    tight = ParameterSpace({'swing.step_height_m': (0.04, 0.05)})
    assert tight.values(tight.start())[0] == 0.04
