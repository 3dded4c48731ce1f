"""Pure pursuit, final approach and arrival of nao_walk.planning.path_follower, closed around
an ideal omnidirectional robot that executes the commanded body twist with rate limits."""
import math

import pytest

from nao_walk.planning.legged_plan import PlannerParams, best_plan
from nao_walk.planning.path_follower import (FollowerParams, FollowState, PathFollower,
                                             box_scale)
from nao_walk.planning.pose2d import Pose2D, wrap_angle
from nao_walk.planning.sampled_path import sample_plan
from nao_walk.planning.segments import SpeedLimits

LIM = SpeedLimits(forward_mps=0.15, backward_mps=0.04, side_mps=0.06, yaw_rate_radps=0.4)
FP = FollowerParams()
PP = PlannerParams()
ACCEL = (0.4, 0.3, 1.0)   # gait accel_x, accel_y, accel_yaw (config/walk.yaml)


def _drive(goal: Pose2D, start: Pose2D = Pose2D(), duration_s: float = 120.0,
           drift_mps: float = 0.0):
    plan = best_plan(start, goal, PP, LIM)
    f = PathFollower(sample_plan(plan), 0.0, FP, LIM)
    pose, v, t, dt = start, [0.0, 0.0, 0.0], 0.0, 0.01
    modes, cmds = set(), []
    while t < duration_s:
        c = f.update(pose, t)
        cmds.append(c)
        modes.add(c.mode)
        if c.state != FollowState.WALKING:
            break
        for k in range(3):
            v[k] += max(-ACCEL[k] * dt, min(ACCEL[k] * dt, c.twist[k] - v[k]))
        pose = pose.compose(Pose2D((v[0] + drift_mps) * dt, v[1] * dt, v[2] * dt))
        t += dt
    return plan, c, pose, t, modes, cmds


@pytest.mark.parametrize('goal', [Pose2D(1.5, 0.5, math.pi / 2), Pose2D(-1.2, -0.5, 2.0),
                                  Pose2D(0.0, 0.3, 0.0), Pose2D(1.0, 0.0, math.pi),
                                  Pose2D(2.0, -1.5, -1.0)])
def test_arrives_within_tolerance(goal):
    plan, c, pose, t, modes, _ = _drive(goal)
    assert c.state == FollowState.ARRIVED, (plan.name, pose)
    assert pose.distance(goal) <= FP.position_tolerance_m + 1e-9
    assert abs(wrap_angle(goal.yaw - pose.yaw)) <= FP.yaw_tolerance_rad + 1e-9
    assert t < 1.5 * plan.duration_s + 5.0
    assert 'approach' in modes


def test_slows_down_before_the_goal_and_never_exceeds_limits():
    goal = Pose2D(2.0, 0.0, 0.0)
    _, c, _, _, _, cmds = _drive(goal)
    assert c.state == FollowState.ARRIVED
    for cmd in cmds:
        assert -LIM.backward_mps - 1e-12 <= cmd.vx_mps <= LIM.forward_mps + 1e-12
        assert abs(cmd.vy_mps) <= LIM.side_mps + 1e-12
        assert abs(cmd.wz_radps) <= LIM.yaw_rate_radps + 1e-12
        # v <= sqrt(2 a d) once the goal is closer than v_f^2 / (2 a) = 0.1125 m
        if cmd.distance_m < 0.1 and cmd.state == FollowState.WALKING:
            assert math.hypot(cmd.vx_mps, cmd.vy_mps) <= max(
                math.sqrt(2 * FP.decel_mps2 * cmd.distance_m), FP.min_speed_mps) + 1e-9
    assert cmds[len(cmds) // 2].vx_mps == pytest.approx(LIM.forward_mps)


def test_pure_pursuit_turns_towards_a_lateral_offset():
    plan = best_plan(Pose2D(), Pose2D(2.0, 0.0, 0.0), PP, LIM)
    f = PathFollower(sample_plan(plan), 0.0, FP, LIM)
    c = f.update(Pose2D(0.5, -0.1, 0.0), 0.0)     # 0.1 m right of the line: steer left
    assert c.mode == 'forward' and c.wz_radps > 0 and c.vy_mps == 0.0
    # curvature of the circle through the look-ahead point: 2 sin(alpha) / distance
    bx, by = 0.26, 0.1      # nearest sample x = 0.5, look-ahead 0.25 m -> first sample >= 0.75
    alpha = math.atan2(by, bx)
    v = LIM.forward_mps * math.cos(alpha)
    assert c.wz_radps == pytest.approx(2 * v * math.sin(alpha) / math.hypot(bx, by), rel=1e-6)


def test_persistent_drift_is_compensated():
    # odometry-frame drift of -2 cm/s (walking in place drifts backwards): still arrives
    _, c, pose, _, _, _ = _drive(Pose2D(1.0, 0.5, 0.5), drift_mps=-0.02)
    assert c.state == FollowState.ARRIVED


def test_timeout_aborts_and_abort_stops():
    plan = best_plan(Pose2D(), Pose2D(1.0, 0.0, 0.0), PP, LIM)
    f = PathFollower(sample_plan(plan), 0.0, FP, LIM)
    assert f.update(Pose2D(), 0.0).state == FollowState.WALKING
    c = f.update(Pose2D(), f.timeout_s + 0.1)     # never moved
    assert c.state == FollowState.ABORTED and c.twist == (0.0, 0.0, 0.0)
    assert 'timeout' in f.reason
    g = PathFollower(sample_plan(plan), 0.0, FP, LIM)
    g.abort('cancelled')
    assert g.update(Pose2D(), 1.0).state == FollowState.ABORTED and g.reason == 'cancelled'


def test_box_scale_keeps_direction():
    vx, vy = box_scale(0.3, 0.06, LIM)
    assert (vx, vy) == pytest.approx((0.15, 0.03))
    vx, vy = box_scale(-0.08, 0.0, LIM)
    assert (vx, vy) == pytest.approx((-0.04, 0.0))
