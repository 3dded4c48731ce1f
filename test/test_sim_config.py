"""SimConfig: config/sim.yaml defaults, derived step counts, validation."""
import math

import pytest

from nao_sim_bridge.sim_config import SimConfig, SimConfigError, from_mapping


def test_defaults_from_yaml():
    c = SimConfig.load()
    assert c.dcm_cycle_s == 0.01
    assert c.dead_time_s == 0.04
    assert c.substeps == round(0.01 / c.physics_timestep_s)
    assert c.dead_time_substeps == round(0.04 / c.physics_timestep_s)
    assert c.encoder_step_rad == pytest.approx(2 * math.pi / 4096)
    assert c.clock_mode == 'lockstep'


def test_motor_lookup_strips_side():
    c = SimConfig.load()
    assert c.motor('LKneePitch').stall_torque_nm == pytest.approx(7.786)
    assert c.motor('RHipRoll').stall_torque_nm == pytest.approx(11.98)
    assert c.motor('HeadYaw').noload_speed_rad_s == pytest.approx(8.29284)
    with pytest.raises(SimConfigError):
        c.motor('LToe')


def test_replace_and_roundtrip():
    c = SimConfig.load()
    d = c.replace(dead_time_s=0.02, noise_enabled=False)
    assert d.dead_time_s == 0.02 and not d.noise_enabled
    assert from_mapping(d.as_dict()) == d


@pytest.mark.parametrize('bad', [
    {'physics_timestep_s': 0.003},          # 10 ms is not a multiple of 3 ms
    {'dead_time_s': -0.01},
    {'gyro_axes': 1},
    {'clock_mode': 'fast'},
    {'standing_stiffness': 1.5},
    {'no_such_parameter': 1},
])
def test_invalid(bad):
    with pytest.raises(SimConfigError):
        SimConfig.load(**bad)


def test_v6_cycle_option():
    c = SimConfig.load(dcm_cycle_s=0.012)
    assert c.substeps == 6 and c.dead_time_substeps == 20 and c.sensor_delay_cycles == 0
    with pytest.raises(SimConfigError, match='not a multiple'):
        SimConfig.load(dcm_cycle_s=0.013)


def test_sim_yaml_is_the_only_source_of_defaults():
    import dataclasses
    from nao_sim_bridge.sim_config import NODE_KEYS, SimConfig, SimConfigError, from_mapping
    from nao_walk.description.resources import load_config
    assert all(f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
               for f in dataclasses.fields(SimConfig))
    shipped = {k: v for k, v in load_config('sim').items() if k not in NODE_KEYS}
    assert set(shipped) == {f.name for f in dataclasses.fields(SimConfig)}
    partial = dict(shipped)
    del partial['noise_seed']
    with pytest.raises(SimConfigError, match='missing'):
        from_mapping(partial)
    with pytest.raises(SimConfigError):
        from_mapping({**shipped, 'noise_enabled': 'yes'})
