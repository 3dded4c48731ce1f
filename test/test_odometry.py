"""Tests of the footstep odometry."""
from __future__ import annotations

import math

import pytest

from nao_walk.lipm.phase import Side, Step
from nao_walk.estimation.odometry import FootstepOdometry, OdometryError, compose


def test_straight_walk_hand_values():
    o = FootstepOdometry(0.1)
    assert o.robot_pose() == pytest.approx((0.0, 0.0, 0.0))
    for n in range(10):
        side = o.support
        o.on_switch(Step(0.05, -float(side) * 0.1, 0.0))
    assert o.steps == 10 and o.support == Side.LEFT
    assert o.support_pose == pytest.approx((0.5, 0.05, 0.0))
    assert o.robot_pose(0.01, -0.05) == pytest.approx((0.51, 0.0, 0.0))


def test_turning_and_quaternion():
    p = compose((1.0, 0.0, math.pi / 2), Step(0.1, 0.0, math.pi))
    assert p == pytest.approx((1.0, 0.1, -math.pi / 2))        # yaw wrapped
    o = FootstepOdometry()
    for _ in range(8):   # 8 opening/closing steps, each turning 0.1 rad on the opening ones
        o.on_switch(Step(0.0, -float(o.support) * 0.1, 0.1 if o.support == Side.RIGHT else 0.0))
    assert o.support_pose[2] == pytest.approx(0.4)


def test_bad_inputs():
    o = FootstepOdometry()
    o.on_switch(Step(float('nan'), 0.0, 0.0))
    assert o.steps == 0 and o.support_pose == (0.0, 0.05, 0.0)
    assert o.robot_pose(float('inf')) == pytest.approx((0.0, 0.0, 0.0))
    with pytest.raises(OdometryError):
        FootstepOdometry(0.0)


def test_planar_step_from_forward_kinematics():
    from nao_walk.estimation.odometry import planar_step
    from nao_walk.description.transforms import from_rpy_xyz
    old = from_rpy_xyz([0.02, -0.1, 0.0], [0.01, 0.05, -0.33])    # torso pitched: sole tilted in torso
    step_true = from_rpy_xyz([0, 0, 0.2], [0.06, -0.1, 0.0])        # new sole in old sole frame
    new = old @ step_true
    s = planar_step(old, new)
    assert (s.x, s.y, s.theta) == pytest.approx((0.06, -0.1, 0.2))
    bad = planar_step(old, [[float('nan')] * 4] * 4)
    assert math.isnan(bad.x)
    o = FootstepOdometry()
    o.on_switch(bad)
    assert o.steps == 0
