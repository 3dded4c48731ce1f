"""urdf/nao_v33.urdf: loads in MuJoCo (MjSpec) and in yourdfpy with the same joints, links,
masses and limits; physically valid inertias; total mass; foot geometry; generator output."""
import importlib.util
import math

import numpy as np
import pytest

from nao_walk.description.resources import load_config
from nao_walk.description.robot_model import JOINT_NAMES, RobotModel

mujoco = pytest.importorskip('mujoco')

FIXED_FRAMES = ('l_sole', 'r_sole', 'l_gripper', 'r_gripper', 'accelerometer', 'gyrometer', 'imu',
                'LFsrFL', 'LFsrFR', 'LFsrRL', 'LFsrRR', 'RFsrFL', 'RFsrFR', 'RFsrRL', 'RFsrRR',
                'CameraTop', 'CameraBottom')


def load_generator(repo_root):
    spec = importlib.util.spec_from_file_location('generate_urdf',
                                                  repo_root / 'urdf' / 'generate_urdf.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def principal_moments_valid(inertia: np.ndarray) -> bool:
    moments = np.linalg.eigvalsh(inertia)
    return bool(moments[0] > 0 and moments[0] + moments[1] >= moments[2])


def test_total_mass_and_inertias_valid(robot_model):
    assert abs(robot_model.total_mass - 5.00) <= 0.02
    massive = [link for link in robot_model.links.values() if link.mass > 0]
    assert len(massive) == 27                # 25 bodies + torso + 2 hand-opening bodies
    for link in massive:
        np.testing.assert_array_equal(link.inertia, link.inertia.T)
        assert principal_moments_valid(link.inertia), link.name
    for name in FIXED_FRAMES:
        assert robot_model.links[name].mass == 0.0


def test_mujoco_compiles_same_model(robot_model, mj_model):
    from nao_walk.description.mujoco_spec import body_inertia_matrix
    assert mj_model.nbody == len(robot_model.links) + 1          # + world
    assert mj_model.njnt == 26 and mj_model.nq == 26
    assert abs(mj_model.body_mass.sum() - robot_model.total_mass) < 1e-12
    for name, link in robot_model.links.items():
        bid = mj_model.body(name).id                           # every link, frames included
        assert mj_model.body_mass[bid] == pytest.approx(link.mass, abs=1e-15)
        if link.mass > 0:
            np.testing.assert_allclose(mj_model.body_ipos[bid], link.com, atol=1e-15)
            np.testing.assert_allclose(body_inertia_matrix(mj_model, bid), link.inertia,
                                       atol=1e-15, rtol=1e-9)
    for i, name in enumerate(JOINT_NAMES):
        jnt = mj_model.joint(name)
        joint = robot_model.joints[name]
        np.testing.assert_allclose(jnt.range, [robot_model.lower[i], robot_model.upper[i]])
        np.testing.assert_allclose(mj_model.jnt_axis[jnt.id], joint.axis, atol=1e-15)
    # <mimic> became a joint equality RHipYawPitch = LHipYawPitch.
    assert mj_model.neq == 1 and mj_model.eq_type[0] == mujoco.mjtEq.mjEQ_JOINT
    assert {mj_model.eq_obj1id[0], mj_model.eq_obj2id[0]} == {
        mj_model.joint('RHipYawPitch').id, mj_model.joint('LHipYawPitch').id}


def test_floating_base_adds_free_joint():
    from nao_walk.description.mujoco_spec import FREE_JOINT, mujoco_urdf_text, spec_from_urdf
    model = spec_from_urdf(floating_base=True).compile()
    assert model.nq == 33 and model.nv == 32
    assert model.jnt_type[model.joint(FREE_JOINT).id] == mujoco.mjtJoint.mjJNT_FREE
    text = mujoco_urdf_text()
    assert 'fusestatic="false"' in text and 'discardvisual="false"' in text


def test_yourdfpy_agrees(robot_model, repo_root):
    yourdfpy = pytest.importorskip('yourdfpy')
    urdf = yourdfpy.URDF.load(str(repo_root / 'urdf' / 'nao_v33.urdf'), build_scene_graph=False,
                              load_meshes=False, build_collision_scene_graph=False,
                              load_collision_meshes=False)
    assert urdf.validate()
    assert len(urdf.robot.links) == len(robot_model.links)
    assert len(urdf.robot.joints) == len(robot_model.joints)
    assert len(urdf.actuated_joint_names) == 25                # mimic joint excluded
    total = 0.0
    for link in urdf.robot.links:
        ours = robot_model.links[link.name]
        mass = link.inertial.mass if link.inertial is not None else 0.0
        total += mass
        assert mass == ours.mass
        if link.inertial is not None:
            np.testing.assert_allclose(link.inertial.inertia, ours.inertia, atol=0)
            np.testing.assert_allclose(link.inertial.origin[:3, 3], ours.com, atol=0)
    assert total == pytest.approx(robot_model.total_mass, abs=1e-12)
    for joint in urdf.robot.joints:
        ours = robot_model.joints[joint.name]
        assert (joint.type, joint.parent, joint.child) == (ours.type, ours.parent, ours.child)
        np.testing.assert_allclose(joint.origin, ours.origin, atol=1e-15)
        if joint.type == 'revolute':
            lim = joint.limit
            assert (lim.lower, lim.upper, lim.velocity, lim.effort) == (
                ours.lower, ours.upper, ours.velocity, ours.effort)
            np.testing.assert_allclose(joint.axis, ours.axis, atol=1e-15)
    assert urdf.joint_map['RHipYawPitch'].mimic.joint == 'LHipYawPitch'


def collision_geoms(mj_model, body):
    bid = mj_model.body(body).id
    return [g for g in range(mj_model.ngeom)
            if mj_model.geom_bodyid[g] == bid and mj_model.geom_contype[g] != 0]


def test_foot_boxes_match_sole_outline(mj_model):
    sole = load_config('robot')['sole']
    foot_height = -RobotModel.load().joints['l_sole_joint'].origin[2, 3]
    assert foot_height == 0.04519
    for body, side in (('l_ankle', 'left'), ('r_ankle', 'right')):
        (g,) = collision_geoms(mj_model, body)
        assert mj_model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
        pos, half = mj_model.geom_pos[g], mj_model.geom_size[g]
        assert abs(pos[2] - half[2] + foot_height) < 1e-12          # bottom face = sole plane
        np.testing.assert_allclose([pos[0] - half[0], pos[0] + half[0]],
                                   sole[f'{side}_x_range_m'], atol=1e-12)
        np.testing.assert_allclose([pos[1] - half[1], pos[1] + half[1]],
                                   sole[f'{side}_y_range_m'], atol=1e-12)


@pytest.mark.parametrize('posture', ['zero', 'standing'])
def test_no_self_collision_in_nominal_postures(mj_model, kin, posture):
    data = mujoco.MjData(mj_model)
    if posture == 'standing':
        q = kin.vector(load_config('robot')['standing_posture']['joints_rad'])
        for i, name in enumerate(JOINT_NAMES):
            data.qpos[mj_model.joint(name).qposadr[0]] = q[i]
    mujoco.mj_forward(mj_model, data)
    assert data.ncon == 0
    n_collision = sum(1 for g in range(mj_model.ngeom) if mj_model.geom_contype[g] != 0)
    assert n_collision >= 12                  # torso, head, arms, thighs, tibias, feet


def test_generator_rejects_invalid_inertia(repo_root):
    gen = load_generator(repo_root)
    bad_hip = np.array([[2.4849e-05, -5.97198e-07, 5.28803e-06],
                        [-5.97198e-07, 6.16256e-05, -1.85886e-07],
                        [5.28803e-06, -1.85886e-07, 0.000255291]])   # URDF_V33 hip izz
    with pytest.raises(gen.GenerationError, match='triangle'):
        gen.check_inertia('LHip', bad_hip)
    with pytest.raises(gen.GenerationError, match='positive definite'):
        gen.check_inertia('x', -np.eye(3))
    gen.check_inertia('ok', np.diag([1.0, 1.0, 2.0]))


def test_hand_split_preserves_wrist_body(robot_model, facts_path):
    import yaml
    facts = yaml.safe_load(facts_path.read_text())
    ref = facts['links']['V3.3']['links']['l_wrist']
    rest, hand = robot_model.links['l_wrist'], robot_model.links['l_gripper_opening']
    hand_origin = robot_model.joints['LHand'].origin[:3, 3]
    mass = rest.mass + hand.mass
    com = (rest.mass * rest.com + hand.mass * hand_origin) / mass
    assert mass == pytest.approx(ref['mass'], abs=1e-15)
    np.testing.assert_allclose(com, ref['com_in_link_frame'], atol=1e-15)

    def shift(m, r):
        return m * (np.dot(r, r) * np.eye(3) - np.outer(r, r))
    inertia = (rest.inertia + shift(rest.mass, rest.com - com) + hand.inertia
               + shift(hand.mass, hand_origin - com))
    i = ref['inertia_about_com']
    np.testing.assert_allclose(inertia, [[i['ixx'], i['ixy'], i['ixz']],
                                         [i['ixy'], i['iyy'], i['iyz']],
                                         [i['ixz'], i['iyz'], i['izz']]], atol=1e-15)
    # Hand-opening body is isotropic: its mass distribution ignores the opening angle.
    np.testing.assert_allclose(hand.inertia, hand.inertia[0, 0] * np.eye(3))
    np.testing.assert_array_equal(hand.com, np.zeros(3))


def test_generated_urdf_is_up_to_date(repo_root, facts_path, tmp_path):
    gen = load_generator(repo_root)
    out = tmp_path / 'nao.urdf'
    assert gen.main([str(facts_path), '-o', str(out)]) == 0
    assert out.read_text() == (repo_root / 'urdf' / 'nao_v33.urdf').read_text()


def test_urdf_matches_facts(robot_model, facts_path):
    import yaml
    facts = yaml.safe_load(facts_path.read_text())
    joints = facts['joints']['V3.3']['joints']
    for name in JOINT_NAMES:
        ours, ref = robot_model.joints[name], joints[name]
        assert (ours.lower, ours.upper) == (ref['lower'], ref['upper'])
        assert ours.velocity == ref['urdf_velocity_rad_s'] and ours.effort == ref['urdf_effort_Nm']
        axis = np.array(ref['axis_in_parent'], float)
        np.testing.assert_allclose(ours.axis, axis / np.linalg.norm(axis), atol=1e-15)
        if name != 'RHand':                    # RHand z typo corrected to -HandOffsetZ
            np.testing.assert_allclose(ours.origin[:3, 3], ref['origin_xyz_in_parent'])
    links = facts['links']['V3.3']['links']
    for name, ref in links.items():
        ours = robot_model.links['base_link' if name == 'torso' else name]
        if name.endswith('_wrist'):
            continue                            # split with the hand body (tested above)
        assert ours.mass == ref['mass']
        np.testing.assert_allclose(ours.com, ref['com_in_link_frame'])
        assert ours.inertia[2, 2] == ref['inertia_about_com']['izz']
    assert abs(robot_model.total_mass - facts['mass_totals']['V3.3']['urdf_sum']) < 1e-9
    fsr = facts['sensors']['fsr']['positions_xy_in_ankle_frame']
    for cell, (x, y) in fsr.items():
        np.testing.assert_allclose(robot_model.joints[cell + '_joint'].origin[:3, 3],
                                   [x, y, -0.04519])
    assert math.isclose(robot_model.joints['CameraBottom_joint'].origin[0, 3], 0.0488)


def test_model_info_demo_prints_real_summary(capsys, tmp_path):
    # nao_walk.tools.model_info (the `make demo` entry point); lives here until it gets its own file.
    from nao_walk.tools import model_info
    png = tmp_path / 'info.png'
    assert model_info.main(['--png', str(png)]) == 0
    out = capsys.readouterr().out
    assert 'total mass          : 5.00591 kg' in out
    assert 'DoF                 : 25' in out
    assert '0.2600 m above the sole' in out
    assert 'nbody 45, njnt 26' in out
    # Rendering is optional (no GL -> reported, not fatal); when it worked the PNG is valid.
    if 'render              : unavailable' not in out:
        assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
