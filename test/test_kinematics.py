"""nao_walk.kinematics.body vs MuJoCo's own kinematics of the same URDF (mj_kinematics, mj_comPos).

>= 1000 random in-limit configurations: every link/frame pose (position < 1e-9 m, rotation
< 1e-9 rad via transforms.rotation_angle_between), link CoMs (xipos), whole-body and subtree
CoM (subtree_com, eq. 6.13) and arbitrary link subsets.
"""
import math

import numpy as np
import pytest

from nao_walk.description import transforms as tf
from nao_walk.description.resources import load_config
from nao_walk.description.robot_model import JOINT_NAMES

mujoco = pytest.importorskip('mujoco')

N_CONFIGS = 1000
POS_TOL = 1e-9
ROT_TOL = 1e-9


def set_qpos(mj_model, data, q, offset=0):
    for i, name in enumerate(JOINT_NAMES):
        data.qpos[mj_model.joint(name).qposadr[0]] = q[i]


def random_configs(kin, count, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(kin.lower, kin.upper, size=(count, len(JOINT_NAMES)))


def test_fk_and_com_match_mujoco(kin, mj_model):
    data = mujoco.MjData(mj_model)
    bodies = np.array([mj_model.body(name).id for name in kin.link_names])
    base = mj_model.body('base_link').id
    subtree_roots = ['base_link', 'LPelvis', 'LThigh', 'l_ankle', 'RPelvis', 'RTibia',
                     'LShoulder', 'RForeArm', 'Neck']
    subtree_masks = {name: kin.link_mask(kin.subtree_links(name)) for name in subtree_roots}
    subset = ['Head', 'LThigh', 'r_wrist', 'RAnklePitch', 'base_link']
    subset_ids = [mj_model.body(n).id for n in subset]
    masses = mj_model.body_mass[subset_ids]
    worst = dict(pos=0.0, rot=0.0, com=0.0, sub=0.0, subset=0.0, link_com=0.0)
    for q in random_configs(kin, N_CONFIGS, seed=7):
        set_qpos(mj_model, data, q)
        mujoco.mj_kinematics(mj_model, data)
        mujoco.mj_comPos(mj_model, data)
        rot0 = data.xmat[base].reshape(3, 3)
        p0 = data.xpos[base]
        world = kin.forward_array(q)
        pos_mj = (data.xpos[bodies] - p0) @ rot0
        worst['pos'] = max(worst['pos'], np.abs(pos_mj - world[:, :3, 3]).max())
        rots = data.xmat[bodies].reshape(-1, 3, 3)
        worst['rot'] = max(worst['rot'], max(
            tf.rotation_angle_between(rot0.T @ r_mj, w[:3, :3]) for r_mj, w in zip(rots, world)))
        link_com = kin.link_coms(q, frames=world)
        massive = kin.masses > 0
        xipos = (data.xipos[bodies] - p0) @ rot0
        worst['link_com'] = max(worst['link_com'], np.abs(xipos - link_com)[massive].max())
        mass, com = kin.com(q, frames=world)
        worst['com'] = max(worst['com'], np.linalg.norm((data.subtree_com[base] - p0) @ rot0 - com))
        for name, mask in subtree_masks.items():
            m_sub, c_sub = kin.com(q, mask, frames=world)
            bid = mj_model.body(name).id
            assert abs(m_sub - mj_model.body_subtreemass[bid]) < 1e-12
            err = np.linalg.norm((data.subtree_com[bid] - p0) @ rot0 - c_sub)
            worst['sub'] = max(worst['sub'], err)
        m_set, c_set = kin.com(q, subset, frames=world)
        ref = (masses @ ((data.xipos[subset_ids] - p0) @ rot0)) / masses.sum()
        worst['subset'] = max(worst['subset'], np.linalg.norm(ref - c_set))
        assert abs(m_set - masses.sum()) < 1e-12
    print('worst errors vs MuJoCo:', worst)
    assert worst['pos'] < POS_TOL, worst
    assert worst['rot'] < ROT_TOL, worst
    for key in ('com', 'sub', 'subset', 'link_com'):
        assert worst[key] < POS_TOL, worst


def test_floating_base_agrees_relative_to_torso(kin):
    from nao_walk.description.mujoco_spec import FREE_JOINT, spec_from_urdf
    model = spec_from_urdf(floating_base=True).compile()
    data = mujoco.MjData(model)
    rng = np.random.default_rng(11)
    adr = model.joint(FREE_JOINT).qposadr[0]
    base = model.body('base_link').id
    sole = model.body('r_sole').id
    for q in random_configs(kin, 50, seed=12):
        set_qpos(model, data, q)
        data.qpos[adr:adr + 3] = rng.uniform(-1, 1, 3)
        quat = rng.normal(size=4)
        data.qpos[adr + 3:adr + 7] = quat / np.linalg.norm(quat)
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        rot0 = data.xmat[base].reshape(3, 3)
        rel = rot0.T @ (data.xpos[sole] - data.xpos[base])
        np.testing.assert_allclose(rel, kin.frame(q, 'r_sole')[:3, 3], atol=POS_TOL)
        com_rel = rot0.T @ (data.subtree_com[base] - data.xpos[base])
        np.testing.assert_allclose(com_rel, kin.com(q)[1], atol=POS_TOL)


def test_zero_pose_values(kin):
    zero = np.zeros(26)
    frames = kin.forward(zero)
    np.testing.assert_allclose(frames['l_sole'][:3, 3], [0, 0.05, -0.33309], atol=1e-12)
    np.testing.assert_allclose(frames['r_sole'][:3, 3], [0, -0.05, -0.33309], atol=1e-12)
    np.testing.assert_allclose(frames['l_gripper'][:3, 3],
                               [0.105 + 0.05595 + 0.05775, 0.098 + 0.015, 0.1 - 0.01231],
                               atol=1e-12)
    np.testing.assert_allclose(frames['Head'][:3, 3], [0, 0, 0.1265], atol=1e-12)
    # Zero posture: every frame shares the torso orientation except the pitched bottom camera.
    for name, t in frames.items():
        angle = tf.rotation_angle_between(t[:3, :3], np.eye(3))
        assert abs(angle - (0.6981 if name == 'CameraBottom' else 0.0)) < 1e-12, name
    mass, com = kin.com(zero)
    assert abs(mass - 5.00591) < 1e-9
    # facts mass_totals.zero_pose_whole_body_com_in_torso_frame_from_urdf V3.3 (with izz fix)
    np.testing.assert_allclose(com, [0.0202, 0.0, -0.04314], atol=5e-5)


def test_known_rotations(kin):
    q = kin.vector({'LKneePitch': math.pi / 2})
    frames = kin.forward(q)
    # Knee bent 90 deg: ankle goes backward (-x) by the tibia length.
    np.testing.assert_allclose(frames['l_ankle'][:3, 3], [-0.1029, 0.05, -0.185], atol=1e-12)
    q = kin.vector({'LHipYawPitch': 0.3})
    axis = np.array([0, 1, -1]) / math.sqrt(2)
    np.testing.assert_allclose(kin.frame(q, 'LPelvis')[:3, :3],
                               tf.rot_axis(axis, 0.3)[:3, :3], atol=1e-15)


def test_mimic_and_hand(kin):
    q = kin.vector({'LHipYawPitch': -0.4, 'RHipYawPitch': 0.1})
    m = kin.with_mimic(q)
    assert m[JOINT_NAMES.index('RHipYawPitch')] == -0.4
    assert q[JOINT_NAMES.index('RHipYawPitch')] == 0.1                    # input not modified
    # forward() uses q as given: the right hip follows its own entry.
    np.testing.assert_allclose(kin.frame(q, 'RPelvis'),
                               kin.frame(kin.vector({'RHipYawPitch': 0.1}), 'RPelvis'))
    rng = np.random.default_rng(5)
    base = rng.uniform(kin.lower, kin.upper)
    moved = base.copy()
    moved[JOINT_NAMES.index('LHand')] = 1.0 - base[JOINT_NAMES.index('LHand')]
    f0, f1 = kin.forward(base), kin.forward(moved)
    for name in f0:
        if name != 'l_gripper_opening':
            np.testing.assert_array_equal(f0[name], f1[name])
    np.testing.assert_allclose(kin.com(base)[1], kin.com(moved)[1], atol=1e-15)


def test_api_consistency(kin):
    q = random_configs(kin, 1, seed=3)[0]
    frames = kin.forward(q)
    assert set(frames) == set(kin.model.links)
    np.testing.assert_array_equal(kin.frame(q, 'r_gripper'), frames['r_gripper'])
    sub = kin.frames(q, ['l_sole', 'imu'])
    assert set(sub) == {'l_sole', 'imu'}
    np.testing.assert_array_equal(sub['imu'], frames['imu'])
    assert kin.com(q, frames=kin.forward_array(q))[1].tolist() == kin.com(q)[1].tolist()
    np.testing.assert_array_equal(kin.vector({'HeadYaw': 0.5}, default=0.1)[:2], [0.5, 0.1])
    assert kin.check_q(list(q)).shape == (26,)


@pytest.mark.parametrize('bad', [np.zeros(25), np.zeros(27), np.zeros((2, 26)),
                                 np.full(26, np.nan), np.r_[np.zeros(25), np.inf]])
def test_bad_vectors_raise(kin, bad):
    for call in (kin.forward, kin.forward_array, kin.com, kin.with_mimic,
                 lambda q: kin.frame(q, 'l_sole')):
        with pytest.raises(ValueError):
            call(bad)


def test_bad_names_raise(kin):
    q = np.zeros(26)
    with pytest.raises(ValueError, match='unknown joint'):
        kin.vector({'LKnee': 0.1})
    with pytest.raises(ValueError, match='non-finite'):
        kin.vector({'LKneePitch': float('nan')})
    with pytest.raises(ValueError):
        kin.vector({}, default=float('inf'))
    with pytest.raises(ValueError, match='unknown'):
        kin.frame(q, 'left_sole')
    with pytest.raises(ValueError, match='unknown'):
        kin.com(q, ['LThigh', 'thigh'])
    with pytest.raises(ValueError, match='no mass'):
        kin.com(q, ['l_sole', 'imu'])


def test_standing_posture_from_config(kin):
    cfg = load_config('robot')['standing_posture']
    q = kin.vector(cfg['joints_rad'])
    assert np.all(q >= kin.lower) and np.all(q <= kin.upper)
    frames = kin.forward(q)
    _, com = kin.com(q)
    for sole in ('l_sole', 'r_sole'):
        assert tf.rotation_angle_between(frames[sole][:3, :3], np.eye(3)) < 1e-4   # feet flat
        rel = com - frames[sole][:3, 3]
        assert abs(rel[2] - cfg['com_height_above_sole_m']) < 0.002
        assert -0.05 < rel[0] < 0.099                                   # over the sole outline
    assert abs(com[1]) < 1e-9


def test_yourdfpy_forward_kinematics_agrees(kin, repo_root):
    yourdfpy = pytest.importorskip('yourdfpy')
    urdf = yourdfpy.URDF.load(str(repo_root / 'urdf' / 'nao_v33.urdf'), build_scene_graph=True,
                              load_meshes=False, build_collision_scene_graph=False,
                              load_collision_meshes=False)
    for q in random_configs(kin, 5, seed=9):
        cfg = {n: q[i] for i, n in enumerate(JOINT_NAMES) if n != 'RHipYawPitch'}
        urdf.update_cfg(cfg)
        qm = kin.with_mimic(q)                    # yourdfpy applies the mimic coupling
        frames = kin.forward(qm)
        for name in ('l_sole', 'r_sole', 'l_gripper', 'r_gripper', 'CameraBottom', 'RFsrRR'):
            ref = urdf.get_transform(name, 'base_link')
            np.testing.assert_allclose(frames[name], ref, atol=1e-12)


GENERIC = """<robot name="g">
  <link name="a"/>
  <link name="b"><inertial><origin xyz="0.1 0 0"/><mass value="2"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="c"><inertial><mass value="1"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="d"/>
  <joint name="spin" type="continuous"><parent link="a"/><child link="b"/>
    <origin xyz="0 0 1" rpy="0 0 0.5"/><axis xyz="0 0 1"/></joint>
  <joint name="slide" type="prismatic"><parent link="b"/><child link="c"/>
    <origin xyz="1 0 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="follow" type="prismatic"><parent link="c"/><child link="d"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1" effort="1"/>
    <mimic joint="slide" multiplier="2" offset="0.1"/></joint>
</robot>"""


def test_generic_joint_types_and_urdf_mimic():
    from nao_walk.kinematics.body import Kinematics
    from nao_walk.description.robot_model import RobotModel
    k = Kinematics(RobotModel(GENERIC, joint_names=('spin', 'slide')))
    q = np.array([0.3, 0.25])
    frames = k.forward(q)
    rot = tf.rot_z(0.8)
    np.testing.assert_allclose(frames['b'], tf.translation([0, 0, 1]) @ rot, atol=1e-15)
    c = tf.translation([0, 0, 1]) @ rot @ tf.translation([1.25, 0, 0])
    np.testing.assert_allclose(frames['c'], c, atol=1e-15)
    # 'follow' is not in the joint vector: it is driven by its URDF mimic (2 * slide + 0.1).
    np.testing.assert_allclose(frames['d'], c @ tf.translation([0, 0.6, 0]), atol=1e-15)
    mass, com = k.com(q)
    expected = (2 * tf.apply(frames['b'], [0.1, 0, 0]) + frames['c'][:3, 3]) / 3
    assert mass == 3.0
    np.testing.assert_allclose(com, expected, atol=1e-15)
