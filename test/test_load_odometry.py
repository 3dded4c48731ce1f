"""Tests of the load-handover footstep odometry (nao_walk.estimation.load_odometry)."""
from __future__ import annotations

import math

import pytest

from nao_walk.estimation.load_odometry import LoadOdometry, OdometryParams, invert
from nao_walk.estimation.support_foot import foot_forces
from nao_walk.estimation.odometry import OdometryError, compose
from nao_walk.lipm.phase import Side, Step

# the right sole 5 cm ahead of the left one, both flat on the floor (odom starts with the left
# sole at (0, 0.05)): the left sole seen from the right one
LEFT_IN_RIGHT = Step(-0.05, 0.10, 0.0)
RIGHT_IN_LEFT = Step(0.05, -0.10, 0.0)


def fsr(left_n: float, right_n: float) -> list[float]:
    return [left_n / 4] * 4 + [right_n / 4] * 4


def test_invert_is_the_inverse_transform():
    step = Step(0.07, -0.11, 0.4)
    back = compose(compose((0.3, -0.2, 1.0), step), invert(step))
    assert back == pytest.approx((0.3, -0.2, 1.0), abs=1e-12)


def test_foot_forces_cleans_cells():
    assert foot_forces([1, 2, 3, 4, 5, 6, 7, 8]) == (10.0, 26.0)
    assert foot_forces([float('nan'), -3, 1, 1, float('inf'), 0, 0, 2]) == (2.0, 2.0)
    assert foot_forces([1.0, 2.0]) == (0.0, 0.0)


def test_chain_waits_for_the_load_and_the_pose_does_not_jump():
    odo = LoadOdometry(0.1, OdometryParams(0.6, 20.0, 0.15), Side.LEFT)
    com_in_right = (-0.02, 0.05)
    # the gait has switched to the right sole, the left one still carries 70 %: chain stays left
    before = odo.update(1.00, Side.RIGHT, LEFT_IN_RIGHT, fsr(35.0, 15.0), com_in_right,
                        (0.0, 0.0, 0.0))
    assert odo.anchor == Side.LEFT and odo.handovers == 0
    assert before == pytest.approx((0.03, 0.0, 0.0))
    # the right sole takes 80 %: the chain passes through the FK step; same robot pose
    after = odo.update(1.01, Side.RIGHT, LEFT_IN_RIGHT, fsr(10.0, 40.0), com_in_right,
                       (0.0, 0.0, 0.0))
    assert odo.anchor == Side.RIGHT and odo.handovers == 1
    assert odo.chain.support_pose == pytest.approx((0.05, -0.05, 0.0))
    assert after == pytest.approx(before)


def test_hysteresis_keeps_a_standing_robot_on_one_sole():
    odo = LoadOdometry(0.1, OdometryParams(0.6, 20.0, 0.15), Side.LEFT)
    for k, right_share in enumerate([0.45, 0.55, 0.58, 0.5, 0.42, 0.59] * 10):
        odo.update(0.01 * k, Side.LEFT, RIGHT_IN_LEFT, fsr(50 * (1 - right_share), 50 * right_share),
                   (0.02, -0.05), (0.0, 0.0, 0.0))
    assert odo.handovers == 0


def test_the_load_decides_also_against_the_gait():
    """A robot leaning onto the right foot while the gait stands on the left: the chain moves to
    the right sole (both planted, so the pose stays) and back when the weight returns."""
    odo = LoadOdometry(0.1, OdometryParams(0.6, 20.0, 0.15), Side.LEFT)
    p0 = odo.update(0.0, Side.LEFT, RIGHT_IN_LEFT, fsr(45, 5), (0.02, -0.05), (0.0, 0.0, 0.0))
    p1 = odo.update(0.01, Side.LEFT, RIGHT_IN_LEFT, fsr(5, 45), (0.02, -0.05), (0.0, 0.0, 0.0))
    assert odo.anchor == Side.RIGHT and p1 == pytest.approx(p0)
    for k in range(2, 60):     # long after the lag: the FSRs are loaded, so no gait fallback
        odo.update(0.01 * k, Side.LEFT, RIGHT_IN_LEFT, fsr(5, 45), (0.02, -0.05),
                   (0.0, 0.0, 0.0))
    assert odo.anchor == Side.RIGHT and odo.handovers == 1
    p2 = odo.update(0.6, Side.LEFT, RIGHT_IN_LEFT, fsr(45, 5), (0.02, -0.05), (0.0, 0.0, 0.0))
    assert odo.anchor == Side.LEFT and p2 == pytest.approx(p0)


def test_silent_fsrs_follow_the_gait_after_the_lag():
    odo = LoadOdometry(0.1, OdometryParams(0.6, 20.0, 0.15), Side.LEFT)
    silent = [float('nan')] * 8
    for k in range(15):                 # 0.00 .. 0.14 s after the gait's switch: wait
        odo.update(1.0 + 0.01 * k, Side.RIGHT, LEFT_IN_RIGHT, silent, (0.0, 0.05),
                   (0.0, 0.0, 0.0))
    assert odo.anchor == Side.LEFT
    odo.update(1.15, Side.RIGHT, LEFT_IN_RIGHT, silent, (0.0, 0.05), (0.0, 0.0, 0.0))
    assert odo.anchor == Side.RIGHT
    assert odo.chain.support_pose == pytest.approx((0.05, -0.05, 0.0))


def test_turning_steps_compose():
    """Four steps each turning the new sole by 0.1 rad in place: 0.4 rad in odom."""
    odo = LoadOdometry(0.1, OdometryParams(0.6, 20.0, 0.15), Side.LEFT)
    old, t = Side.LEFT, 0.0
    for _ in range(4):
        new = old.other
        new_in_old = Step(0.0, -float(old) * 0.1, 0.1)
        on_old = fsr(40, 10) if old == Side.LEFT else fsr(10, 40)
        on_new = fsr(10, 40) if old == Side.LEFT else fsr(40, 10)
        # the gait switches first (its frame is the new sole), then the load arrives
        odo.update(t, new, invert(new_in_old), on_old, (0.0, 0.0), (0.0, 0.0, 0.0))
        assert odo.anchor == old
        odo.update(t + 0.01, new, invert(new_in_old), on_new, (0.0, 0.0), (0.0, 0.0, 0.0))
        assert odo.anchor == new
        old, t = new, t + 0.3
    assert odo.handovers == 4
    assert odo.chain.support_pose[2] == pytest.approx(0.4)


def test_bad_parameters_raise():
    for args in ((0.4, 20.0, 0.15), (1.0, 20.0, 0.15), (0.6, -1.0, 0.15), (0.6, 20.0, math.nan)):
        with pytest.raises(OdometryError):
            OdometryParams(*args)


def _odometry_error(cmd: tuple[float, float, float], seconds: float = 10.0):
    """In-process walk (shipped config, noise seed 0): (position error / CoM path, yaw error)
    of the controller's odometry against the simulator's truth, both relative to the command
    time (as bench/walk_odometry.py)."""
    import numpy as np
    from nao_sim_bridge.sim_config import SimConfig
    from nao_sim_bridge.sim_robot import SimRobot
    from nao_walk.controller.closed_loop import WalkController, run

    sim, ctl = SimRobot(SimConfig.load(noise_seed=0)), WalkController()

    def schedule(t, sim_, ctl_):
        if abs(t - 1.0) < 1e-6:
            ctl_.walker.set_command(*cmd)
    log = run(sim, ctl, 1.0 + seconds, schedule)
    assert not log.fallen
    i0 = int(np.searchsorted(np.asarray(log.t), 1.0 - 1e-9))
    odom, com = np.asarray(log.odom), np.asarray(log.com_world)[:, :2]
    yaw_true = np.unwrap(np.asarray(log.torso)[:, 3])
    turn = yaw_true[i0] - odom[i0, 2]
    c, s = math.cos(turn), math.sin(turn)
    d = odom[-1, :2] - odom[i0, :2]
    walked = com - com[i0]
    path = float(np.sum(np.linalg.norm(np.diff(walked[i0:], axis=0), axis=1)))
    error = math.hypot(c * d[0] - s * d[1] - walked[-1, 0], s * d[0] + c * d[1] - walked[-1, 1])
    yaw_error = (np.unwrap(odom[:, 2])[-1] - odom[i0, 2]) - (yaw_true[-1] - yaw_true[i0])
    return error / path, float(yaw_error)


def test_odometry_of_a_curve_and_a_slow_walk():
    """10 s of vx 0.15 m/s + wz 0.3 rad/s and of 0.1 m/s (seed 0). Chained at the gait's switch
    the curve's yaw was off by 0.19 rad and the slow walk by 8.6 % of its path. With the shipped
    walk (the v3 tuner set, which turns at 1.03-1.05 of the command instead of ~0.85) the curve's
    yaw error is +0.145 rad (position 4.0 % of the path): the lightly loaded sole turns on the
    floor, which a V3.3 cannot see (no yaw gyro). The cadence-matched walk (longer steps when
    the phases run long) slips more at 0.1 m/s: yaw error +0.139 / +0.077 / -0.026 rad on seeds
    0-2 (bench/walk_odometry.py, 10 s), -0.019 / +0.025 / +0.005 without it."""
    rel, yaw = _odometry_error((0.15, 0.0, 0.3))
    assert abs(yaw) < 0.16 and rel < 0.08, (rel, yaw)
    rel, yaw = _odometry_error((0.1, 0.0, 0.0))
    # cadence-matched walk: 3.7 %, +0.139 rad (the walk before the v3 set: < 5 %)
    assert rel < 0.07 and abs(yaw) < 0.16, (rel, yaw)


def test_world_yaw_rate_of_a_tilted_torso():
    from nao_walk.estimation.load_odometry import world_yaw_rate
    assert world_yaw_rate([0.1, 0.2, 0.3], 0.0, 0.0) == pytest.approx(0.3)
    # pitched forward by 90 degrees: the body x axis points down, body roll is world yaw
    assert world_yaw_rate([0.5, 0.0, 0.0], 0.0, math.pi / 2) == pytest.approx(-0.5)
    assert math.isnan(world_yaw_rate([0.1, 0.2], 0.0, 0.0))
    assert math.isnan(world_yaw_rate([0.1, float('nan'), 0.0], 0.0, 0.0))


def _gyro_odometry() -> LoadOdometry:
    return LoadOdometry(0.1, OdometryParams(0.6, 20.0, 0.15, True, 35.0, 0.5), Side.LEFT)


def test_yaw_gyro_learns_its_bias_standing_and_tracks_a_light_sole_turning():
    odo = _gyro_odometry()
    t = 0.0
    for _ in range(500):                  # 5 s standing on both soles, gyro bias 0.01 rad/s
        odo.update(t, Side.LEFT, RIGHT_IN_LEFT, fsr(26, 26), (0.0, -0.05), (0.0, 0.0, 0.0),
                   [0, 0, 0.01])
        t += 0.01
    assert odo.gyro_bias == pytest.approx(0.01, abs=1e-4)
    assert odo.chain.support_pose[2] == pytest.approx(0.0)
    # the left sole carries 20 N (below 35 N firm) and the whole robot turns at 0.5 rad/s with
    # the torso fixed on the sole (FK yaw unchanged): the sole itself turns on the floor
    for _ in range(10):
        odo.update(t, Side.LEFT, RIGHT_IN_LEFT, fsr(20, 0), (0.0, -0.05), (0.0, 0.0, 0.0),
                   [0, 0, 0.5 + 0.01])
        t += 0.01
    assert odo.chain.support_pose[2] == pytest.approx(0.05, abs=2e-3)
    assert odo.slip_rad == pytest.approx(0.05, abs=2e-3)
    # firmly loaded, the same gyro reading is the torso turning on the sole: no slip added,
    # the robot yaw follows the FK torso yaw instead
    yaw0 = odo.chain.support_pose[2]
    for k in range(10):
        odo.update(t, Side.LEFT, RIGHT_IN_LEFT, fsr(50, 0), (0.0, -0.05),
                   (0.0, 0.0, 0.005 * (k + 1)), [0, 0, 0.51])
        t += 0.01
    assert odo.chain.support_pose[2] == pytest.approx(yaw0)


def test_without_a_yaw_gyro_the_rate_is_ignored():
    odo = LoadOdometry(0.1, OdometryParams(0.6, 20.0, 0.15, False, 35.0, 0.5), Side.LEFT)
    for k in range(20):
        odo.update(0.01 * k, Side.LEFT, RIGHT_IN_LEFT, fsr(20, 0), (0.0, -0.05), (0.0, 0.0, 0.0),
                   [0, 0, 1.0])
    assert odo.chain.support_pose[2] == 0.0 and odo.slip_rad == 0.0


def test_a_v6_yaw_gyro_keeps_the_in_place_turn():
    """10 s turning in place at 0.8 rad/s (the shipped limit) with a 3-axis gyro (seed 0): the
    lightly loaded soles turn on the floor, which FK cannot see; the slip tracking sees it
    through the gyro. Measured (bench/walk_odometry.py, seeds 0-2): yaw error +0.30 / +0.47 /
    +0.39 rad without, +0.18 / +0.23 / +0.23 with it; with the extrapolated IK start (same walk
    within its noise) +0.51 / +0.47 / +0.42 without, +0.26 / +0.21 / +0.21 with. At 0.4 rad/s the cadence-matched walk
    slips so little (+0.06 / +0.10 / +0.13 without) that the tracking no longer helps on seed 0
    (+0.056 -> +0.062)."""
    import numpy as np
    from nao_sim_bridge.sim_config import SimConfig
    from nao_sim_bridge.sim_robot import SimRobot
    from nao_walk.controller.closed_loop import WalkController, run
    from nao_walk.controller.walk_config import WalkConfig

    errors = []
    for yaw_gyro in (False, True):
        sim = SimRobot(SimConfig.load(noise_seed=0, gyro_axes=3))
        ctl = WalkController(WalkConfig.load({'odometry': {'yaw_gyro': yaw_gyro}}))

        def schedule(t, sim_, ctl_):
            if abs(t - 1.0) < 1e-6:
                ctl_.walker.set_command(0.0, 0.0, 0.8)
        log = run(sim, ctl, 11.0, schedule)
        assert not log.fallen
        i0 = int(np.searchsorted(np.asarray(log.t), 1.0 - 1e-9))
        odom_yaw = np.unwrap(np.asarray(log.odom)[:, 2])
        true_yaw = np.unwrap(np.asarray(log.torso)[:, 3])
        errors.append((odom_yaw[-1] - odom_yaw[i0]) - (true_yaw[-1] - true_yaw[i0]))
    print(f"in-place turn yaw error without / with the yaw gyro: {errors[0]:+.3f} / {errors[1]:+.3f} rad")
    assert abs(errors[1]) < 0.3 and abs(errors[1]) < 0.7 * abs(errors[0]), errors   # +0.51 / +0.26
