"""nao_walk.description.robot_model: URDF parsing, API of RobotModel/Joint/Link, UrdfError on bad files."""
import math

import numpy as np
import pytest

from nao_walk.description.robot_model import JOINT_NAMES, RobotModel, UrdfError

SQRT_HALF = math.sqrt(0.5)


def test_joint_names_and_counts(robot_model):
    assert len(JOINT_NAMES) == 26 and len(set(JOINT_NAMES)) == 26
    assert robot_model.joint_names == JOINT_NAMES
    assert robot_model.root == 'base_link'
    movable = [j for j in robot_model.joints.values() if j.type != 'fixed']
    assert len(movable) == 26
    assert len([j for j in movable if j.mimic is None]) == 25
    assert robot_model.joints['RHipYawPitch'].mimic == ('LHipYawPitch', 1.0, 0.0)
    assert len(robot_model.links) == len(robot_model.joints) + 1


def test_values_in_joint_name_order(robot_model):
    assert robot_model.lower.shape == robot_model.upper.shape == (26,)
    i = JOINT_NAMES.index('LHipPitch')
    assert robot_model.lower[i] == -1.53589 and robot_model.upper[i] == 0.48398
    assert robot_model.velocity_limit[i] == 6.40239 and robot_model.effort_limit[i] == 3.023
    k = JOINT_NAMES.index('RElbowRoll')
    assert (robot_model.lower[k], robot_model.upper[k]) == (0.0349066, 1.54462)
    h = JOINT_NAMES.index('LHand')
    assert (robot_model.lower[h], robot_model.upper[h]) == (0.0, 1.0)
    assert np.all(robot_model.lower < robot_model.upper)


def test_joint_geometry(robot_model):
    lhyp = robot_model.joints['LHipYawPitch']
    np.testing.assert_allclose(lhyp.axis, [0, SQRT_HALF, -SQRT_HALF], atol=1e-15)
    np.testing.assert_allclose(robot_model.joints['RHipYawPitch'].axis,
                               [0, SQRT_HALF, SQRT_HALF], atol=1e-15)
    np.testing.assert_allclose(lhyp.origin[:3, 3], [0, 0.05, -0.085])
    assert lhyp.parent == 'base_link' and lhyp.child == 'LPelvis'
    sole = robot_model.joints['l_sole_joint']
    assert sole.type == 'fixed' and sole.parent == 'l_ankle'
    np.testing.assert_allclose(sole.origin[:3, 3], [0, 0, -0.04519])
    np.testing.assert_allclose(robot_model.joints['r_gripper_joint'].origin[:3, 3],
                               [0.05775, 0, -0.01231])
    cam = robot_model.joints['CameraBottom_joint'].origin
    np.testing.assert_allclose(cam[:3, :3] @ [1, 0, 0], [math.cos(0.6981), 0, -math.sin(0.6981)],
                               atol=1e-12)


def test_links_and_mass(robot_model):
    assert abs(robot_model.total_mass - 5.00591) < 1e-9
    torso = robot_model.links['base_link']
    assert torso.mass == 1.03948
    np.testing.assert_allclose(torso.com, [-0.00415, 0.0, 0.04258])
    assert robot_model.links['LHip'].inertia[2, 2] == 5.52887e-05      # corrected V3.3 izz
    for name in ('l_sole', 'r_sole', 'imu', 'LFsrFL', 'CameraTop', 'l_gripper'):
        assert robot_model.links[name].mass == 0.0
    wrist = robot_model.links['l_wrist'].mass + robot_model.links['l_gripper_opening'].mass
    assert abs(wrist - 0.16653) < 1e-12


def test_chain_and_subtree(robot_model):
    names = [j.name for j in robot_model.chain('base_link', 'l_sole')]
    assert names == ['LHipYawPitch', 'LHipRoll', 'LHipPitch', 'LKneePitch', 'LAnklePitch',
                     'LAnkleRoll', 'l_sole_joint']
    assert [j.name for j in robot_model.chain('LThigh', 'l_ankle')] == [
        'LKneePitch', 'LAnklePitch', 'LAnkleRoll']
    assert robot_model.chain('LTibia', 'LTibia') == []
    with pytest.raises(ValueError):
        robot_model.chain('l_ankle', 'LThigh')
    with pytest.raises(ValueError):
        robot_model.chain('base_link', 'nope')
    assert set(robot_model.subtree('l_ankle')) == {'l_ankle', 'l_sole', 'LFsrFL', 'LFsrFR',
                                                   'LFsrRL', 'LFsrRR'}
    assert robot_model.parent_joint('base_link') is None


def test_load_path_and_text(robot_model, repo_root):
    again = RobotModel.load(repo_root / 'urdf' / 'nao_v33.urdf')
    assert again.urdf_text == robot_model.urdf_text
    with pytest.raises(UrdfError):
        RobotModel.load(repo_root / 'urdf' / 'does_not_exist.urdf')


MINIMAL = '''<robot name="t">
  <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="b"/>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="0 0 1" rpy="0 0 0"/><axis xyz="0 0 2"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>'''


def test_minimal_urdf_with_custom_joint_names():
    model = RobotModel(MINIMAL, joint_names=('j',))
    np.testing.assert_allclose(model.joints['j'].axis, [0, 0, 1])
    assert model.root == 'a' and model.total_mass == 1.0
    with pytest.raises(UrdfError, match='lacks movable joints'):
        RobotModel(MINIMAL)                       # default: all 26 NAO joints required


@pytest.mark.parametrize('text, match', [
    ('<robot', 'not well-formed'),
    ('<model name="x"/>', 'expected <robot>'),
    (MINIMAL.replace('<child link="b"/>', '<child link="c"/>'), 'unknown link'),
    (MINIMAL.replace('<limit lower="-1" upper="1" velocity="1" effort="1"/>', ''), 'limit'),
    (MINIMAL.replace('xyz="0 0 1"', 'xyz="0 zero 1"'), 'not numbers'),
    (MINIMAL.replace('xyz="0 0 1"', 'xyz="0 1"'), '3 finite numbers'),
    (MINIMAL.replace('xyz="0 0 1"', 'xyz="0 nan 1"'), '3 finite numbers'),
    (MINIMAL.replace('<axis xyz="0 0 2"/>', '<axis xyz="0 0 0"/>'), 'zero axis'),
    (MINIMAL.replace('type="revolute"', 'type="floating"'), 'unsupported type'),
    (MINIMAL.replace('<mass value="1"/>', '<mass value="-1"/>'), 'negative mass'),
    (MINIMAL.replace('<mass value="1"/>', ''), 'mass'),
    (MINIMAL.replace('lower="-1" upper="1"', 'lower="1" upper="-1"'), 'lower'),
    (MINIMAL.replace('<link name="b"/>', '<link name="b"/><link name="c"/>'), 'one root'),
    (MINIMAL.replace('<link name="b"/>', '<link name="a"/>'), 'duplicate link'),
    (MINIMAL.replace('</joint>', '<mimic joint="ghost"/></joint>'), 'unknown joint'),
])
def test_malformed_urdf_raises(text, match):
    with pytest.raises(UrdfError, match=match):
        RobotModel(text, joint_names=('j',))
    assert issubclass(UrdfError, ValueError)


def test_inertial_origin_rotation_is_applied():
    text = MINIMAL.replace('<mass value="1"/>', '<origin xyz="0.1 0 0" rpy="0 0 1.5707963267948966"/>'
                           '<mass value="1"/>').replace('ixx="1"', 'ixx="2"')
    link = RobotModel(text, joint_names=('j',)).links['a']
    np.testing.assert_allclose(link.com, [0.1, 0, 0])
    np.testing.assert_allclose(np.diag(link.inertia), [1, 2, 1], atol=1e-12)


def test_kinematic_loop_rejected():
    loop = MINIMAL.replace('<link name="b"/>', '<link name="b"/><link name="c"/><link name="d"/>'
                           ).replace(
        '</robot>', '<joint name="k" type="fixed"><parent link="c"/><child link="d"/></joint>'
        '<joint name="l" type="fixed"><parent link="d"/><child link="c"/></joint></robot>')
    with pytest.raises(UrdfError, match='loop'):
        RobotModel(loop, joint_names=('j',))
