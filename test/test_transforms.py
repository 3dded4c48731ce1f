"""nao_walk.description.transforms: composition, inverse (eq. 6.9), rpy/quaternion round trips, apply."""
import math

import numpy as np
import pytest

from nao_walk.description import transforms as tf


def random_transform(rng: np.random.Generator) -> np.ndarray:
    rpy = rng.uniform([-math.pi, -1.5, -math.pi], [math.pi, 1.5, math.pi])
    return tf.from_rpy_xyz(rpy, rng.uniform(-1, 1, 3))


def test_elementary_rotations_match_axis_angle():
    for angle in (-2.0, -0.3, 0.0, 0.7, 3.0):
        np.testing.assert_allclose(tf.rot_x(angle), tf.rot_axis([1, 0, 0], angle), atol=1e-15)
        np.testing.assert_allclose(tf.rot_y(angle), tf.rot_axis([0, 2, 0], angle), atol=1e-15)
        np.testing.assert_allclose(tf.rot_z(angle), tf.rot_axis([0, 0, 5], angle), atol=1e-15)
    # +90 deg about z maps x to y (right-handed, REP-103).
    np.testing.assert_allclose(tf.apply(tf.rot_z(math.pi / 2), [1, 0, 0]), [0, 1, 0], atol=1e-15)
    # +90 deg pitch maps x to -z (NAO: positive ShoulderPitch lowers the arm).
    np.testing.assert_allclose(tf.apply(tf.rot_y(math.pi / 2), [1, 0, 0]), [0, 0, -1], atol=1e-15)


def test_zero_axis_rejected():
    with pytest.raises(ValueError):
        tf.axis_angle_matrix([0, 0, 0], 1.0)


def test_inverse_and_compose():
    rng = np.random.default_rng(1)
    for _ in range(50):
        a, b, c = (random_transform(rng) for _ in range(3))
        np.testing.assert_allclose(tf.compose(a, tf.inverse(a)), np.eye(4), atol=1e-12)
        np.testing.assert_allclose(tf.inverse(a), np.linalg.inv(a), atol=1e-12)
        np.testing.assert_allclose(tf.compose(a, b, c), a @ b @ c, atol=1e-12)
        np.testing.assert_allclose(tf.inverse(a @ b), tf.inverse(b) @ tf.inverse(a), atol=1e-12)
    np.testing.assert_array_equal(tf.compose(), np.eye(4))


def test_translation_and_apply_points_and_frames():
    t = tf.compose(tf.translation([1.0, 2.0, 3.0]), tf.rot_z(math.pi / 2))
    np.testing.assert_allclose(tf.apply(t, [1.0, 0.0, 0.0]), [1.0, 3.0, 3.0], atol=1e-15)
    pts = np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [2.0, 0.0, -1.0]])
    np.testing.assert_allclose(tf.apply(t, pts), [[1, 2, 3], [0, 2, 3], [1, 4, 2]], atol=1e-15)
    # A frame expressed in t's child frame, mapped to the parent: T_a_c = T_a_b T_b_c.
    child = tf.from_rpy_xyz([0.1, 0.2, 0.3], [0.5, 0.0, 0.0])
    mapped = tf.compose(t, child)
    np.testing.assert_allclose(mapped[:3, 3], tf.apply(t, child[:3, 3]), atol=1e-15)
    np.testing.assert_allclose(mapped[:3, :3], t[:3, :3] @ child[:3, :3], atol=1e-15)
    rot = tf.from_rotation_translation(tf.rot_x(0.4)[:3, :3], [0, 0, 1])
    np.testing.assert_allclose(rot, tf.translation([0, 0, 1]) @ tf.rot_x(0.4), atol=1e-15)


def test_rpy_round_trip():
    rng = np.random.default_rng(2)
    for _ in range(200):
        rpy = rng.uniform([-math.pi, -1.55, -math.pi], [math.pi, 1.55, math.pi])
        back = tf.rotation_to_rpy(tf.rpy_matrix(rpy))
        np.testing.assert_allclose(back, rpy, atol=1e-10)
    # URDF convention R = Rz(yaw) Ry(pitch) Rx(roll).
    np.testing.assert_allclose(tf.rpy_matrix([0.3, -0.2, 1.1]),
                               (tf.rot_z(1.1) @ tf.rot_y(-0.2) @ tf.rot_x(0.3))[:3, :3],
                               atol=1e-15)


def test_quaternion_round_trip_all_branches():
    rng = np.random.default_rng(3)
    mats = [tf.rot_axis(rng.normal(size=3), rng.uniform(-math.pi, math.pi))[:3, :3]
            for _ in range(300)]
    # Near-pi rotations exercise the non-trace branches of the conversion.
    mats += [tf.rot_axis(ax, math.pi - 1e-6)[:3, :3] for ax in np.eye(3)]
    for mat in mats:
        q = tf.quaternion_wxyz(mat)
        assert abs(np.linalg.norm(q) - 1.0) < 1e-12
        assert q[0] >= 0.0
        np.testing.assert_allclose(tf.quaternion_to_matrix(q), mat, atol=1e-12)
    np.testing.assert_allclose(tf.quaternion_wxyz(tf.rot_z(math.pi / 2)[:3, :3]),
                               [math.sqrt(0.5), 0, 0, math.sqrt(0.5)], atol=1e-15)


def test_rotation_angle_between():
    assert tf.rotation_angle_between(np.eye(3), np.eye(3)) == 0.0
    for angle in (1e-12, 1e-6, 0.5, 3.0):
        a = tf.rot_axis([0.2, -0.4, 1.0], 0.3)[:3, :3]
        b = a @ tf.rot_axis([1.0, 2.0, 0.5], angle)[:3, :3]
        assert abs(tf.rotation_angle_between(a, b) - angle) < 1e-12 * max(1.0, angle) + 1e-15


def test_yaw_of_quaternion_and_back():
    for yaw in (0.0, 0.3, -2.0, 3.0):
        q = tf.quaternion_wxyz_of_yaw(yaw)
        assert q == pytest.approx((math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)))
        assert tf.yaw_of_quaternion_wxyz(q) == pytest.approx(yaw)
        assert tf.yaw_of_quaternion_wxyz(tf.quaternion_wxyz(tf.rot_z(yaw)[:3, :3])) == \
            pytest.approx(yaw)
