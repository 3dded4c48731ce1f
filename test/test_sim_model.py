"""The compiled simulation model: everything geometric from the URDF, servos from motor data."""
import mujoco
import numpy as np
import pytest

from nao_sim_bridge.sim_config import SimConfig
from nao_sim_bridge.sim_model import MIMIC_JOINT, ServoBank, build
from nao_walk.description.names import FSR_NAMES
from nao_walk.description.robot_model import JOINT_NAMES


@pytest.fixture(scope='module')
def sim():
    return build(SimConfig.load())


def test_mass_and_frames_from_urdf(sim, robot_model):
    assert sim.mass == pytest.approx(robot_model.total_mass, rel=1e-9)
    m = sim.model
    for i, cell in enumerate(FSR_NAMES):
        origin = robot_model.joints[f'{cell}_joint'].origin
        assert np.allclose(sim.fsr_xy[i], origin[:2, 3])
        assert np.allclose(m.body_pos[m.body(cell).id], origin[:3, 3])
    for frame in ('gyrometer', 'accelerometer'):
        origin = robot_model.joints[f'{frame}_joint'].origin
        assert np.allclose(m.body_pos[m.body(frame).id], origin[:3, 3])
        assert m.site_bodyid[m.site(f'{frame}_site').id] == m.body(frame).id


def test_free_floating_with_floor(sim):
    m = sim.model
    assert m.jnt_type[m.joint('floating_base').id] == mujoco.mjtJoint.mjJNT_FREE
    assert m.geom_type[sim.floor_geom] == mujoco.mjtGeom.mjGEOM_PLANE
    assert m.geom_friction[sim.floor_geom][0] == pytest.approx(1.0)
    assert 0.001 <= m.opt.timestep <= 0.002


def test_servos_from_motor_data(sim):
    c = sim.config
    m = sim.model
    assert m.nu == 25
    names = [m.actuator(k).name for k in range(m.nu)]
    assert MIMIC_JOINT not in names and set(names) == set(JOINT_NAMES) - {MIMIC_JOINT}
    k = names.index('LKneePitch')
    assert sim.tau_max[k] == pytest.approx(7.786)                 # RE-Max 24 stall x 130.85
    assert sim.kp[k] == pytest.approx(7.786 / c.position_saturation_error_rad)
    assert sim.kv[k] == pytest.approx(7.786 / 6.40243)            # stall / no-load speed
    k = names.index('LHipRoll')
    assert sim.tau_max[k] == pytest.approx(11.98)
    # Joint index maps: RHipYawPitch is driven by the LHipYawPitch actuator.
    assert names[sim.joint_act[JOINT_NAMES.index(MIMIC_JOINT)]] == 'LHipYawPitch'
    assert [JOINT_NAMES[j] for j in sim.act_joint] == names


def test_urdf_effort_does_not_clamp_the_servos(sim):
    m = sim.model
    assert not m.jnt_actfrclimited[[m.joint(n).id for n in JOINT_NAMES]].any()


def test_hip_yaw_pitch_mimic_is_an_equality(sim):
    m = sim.model
    pairs = [{int(m.eq_obj1id[i]), int(m.eq_obj2id[i])} for i in range(m.neq)
             if m.eq_type[i] == mujoco.mjtEq.mjEQ_JOINT]
    assert {m.joint('LHipYawPitch').id, m.joint('RHipYawPitch').id} in pairs


def test_servo_bank_scales_gain_and_limit():
    sim = build(SimConfig.load())
    bank = ServoBank(sim)
    s = np.linspace(0.0, 1.0, sim.model.nu)
    bank.apply(s)
    m = sim.model
    assert np.allclose(m.actuator_gainprm[:, 0], s * sim.kp)
    assert np.allclose(m.actuator_biasprm[:, 1], -s * sim.kp)
    assert np.allclose(m.actuator_forcerange[:, 1], s * sim.tau_max)
    # Back EMF as damping on the motor's dof; the mimic dof keeps only the passive damping.
    assert np.allclose(m.dof_damping[sim.act_dof], sim.passive_damping + s * sim.kv)
    r_dof = sim.dof_adr[list(JOINT_NAMES).index('RHipYawPitch')]
    assert m.dof_damping[r_dof] == pytest.approx(sim.passive_damping)
    bank.apply(np.full(m.nu, 2.0))                                 # clipped to 1
    assert np.allclose(m.actuator_forcerange[:, 1], sim.tau_max)
