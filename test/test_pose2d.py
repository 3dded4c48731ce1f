"""Planar pose algebra of nao_walk.planning.pose2d."""
import math

import pytest

from nao_walk.planning.pose2d import Pose2D, mod_two_pi, wrap_angle


def test_wrap_and_mod():
    assert wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert wrap_angle(-3 * math.pi / 2) == pytest.approx(math.pi / 2)
    assert mod_two_pi(-math.pi / 2) == pytest.approx(3 * math.pi / 2)
    assert mod_two_pi(2 * math.pi - 1e-13) == 0.0


def test_compose_and_relative_are_inverse():
    a = Pose2D(1.0, -2.0, 0.7)
    b = Pose2D(0.3, 0.4, -1.2)
    c = a.compose(b)
    back = a.relative(c)
    assert (back.x, back.y, back.yaw) == pytest.approx((b.x, b.y, b.yaw), abs=1e-12)


def test_compose_quarter_turn():
    c = Pose2D(1.0, 0.0, math.pi / 2).compose(Pose2D(1.0, 0.0, 0.0))
    assert (c.x, c.y, c.yaw) == pytest.approx((1.0, 1.0, math.pi / 2), abs=1e-12)


def test_finite():
    assert Pose2D(1.0, 2.0, 3.0).is_finite()
    assert not Pose2D(float('nan'), 0, 0).is_finite()
