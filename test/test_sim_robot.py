"""SimRobot: standing, collapse, FSR/IMU against truth, dead time, determinism, pushes, safety."""
import math

import numpy as np
import pytest

from nao_sim_bridge.sim_config import SimConfig
from nao_sim_bridge.sim_robot import SimRobot
from nao_walk.description.names import standing_posture
from nao_walk.description.robot_model import JOINT_NAMES
from nao_walk.description.transforms import quaternion_to_matrix

HEAD = JOINT_NAMES.index('HeadYaw')


def ideal(**kw):
    return SimRobot(SimConfig.load(noise_enabled=False, **kw))


def test_stands_10_s_with_stiffness_1():
    robot = SimRobot()                                   # noise on, default config
    heights = []
    for k in range(1000):
        robot.step()
        if k % 50 == 0:
            heights.append(robot.ground_truth().com[2])
    gt = robot.ground_truth()
    assert not gt.fallen
    assert gt.com[2] == pytest.approx(0.26, abs=0.005)
    assert min(heights) > 0.25
    assert np.linalg.norm(gt.com[:2]) < 0.02             # did not wander off
    assert robot.time_s == pytest.approx(10.0)


def test_collapses_with_stiffness_0():
    robot = ideal()
    robot.step(stiffness=0.0)
    for _ in range(200):
        robot.step()
    gt = robot.ground_truth()
    assert gt.fallen
    assert gt.com[2] < 0.15


def test_fsr_sum_equals_weight_noise_off():
    robot = ideal()
    weight = robot.sim.mass * 9.81
    for k in range(150):
        frame = robot.step()
        if k >= 20:
            assert frame.fsr.sum() == pytest.approx(weight, rel=0.05)
    assert frame.fsr.sum() == pytest.approx(weight, rel=0.01)
    assert frame.fsr[:4].sum() == pytest.approx(frame.fsr[4:].sum(), rel=0.05)
    assert np.all(frame.fsr > 1.0)                       # every cell loaded when standing flat


def test_accelerometer_matches_gravity_and_free_fall():
    robot = ideal(gyro_axes=3)
    for _ in range(50):
        frame = robot.step()
    gt = robot.ground_truth()
    rot = quaternion_to_matrix(gt.torso_quat_wxyz)
    assert np.allclose(frame.accel, rot.T @ np.array([0.0, 0.0, 9.81]), atol=0.02)
    # Lifted 1 m: in free fall the proper acceleration is ~0 (REP-145 sign convention).
    robot.data.qpos[robot.sim.free_qpos_adr + 2] += 1.0
    robot.step()
    frame = robot.step()
    assert np.linalg.norm(frame.accel) < 0.3
    assert robot.ground_truth().contacts.total_force_n == 0.0
    assert np.all(frame.fsr == 0.0)


def test_gyro_matches_ground_truth_noise_off():
    robot = ideal(gyro_axes=3)
    for _ in range(20):
        robot.step()
    robot.push([0.0, 25.0, 0.0], duration_s=0.1)       # sideways: roll motion
    peak = 0.0
    for _ in range(40):
        frame = robot.step()
        gt = robot.ground_truth()
        assert np.allclose(frame.gyro, gt.torso_angular_velocity_local, atol=1e-9)
        peak = max(peak, abs(frame.gyro[0]))
    assert peak > 0.1                                    # the push really rotated the torso
    robot2 = ideal()                                     # 2-axis default: z reads 0
    assert robot2.step().gyro[2] == 0.0


def head_response(dead_time_s):
    robot = ideal(dead_time_s=dead_time_s)
    for _ in range(30):
        robot.step()
    t0 = robot.time_s
    q0 = robot.ground_truth().joint_position[HEAD]
    res = robot.command_trajectory(['HeadYaw'], [0.0], [[0.5]])      # step, effective now
    assert res.accepted
    trace = []
    for _ in range(12):
        robot.step()
        trace.append((robot.time_s - t0, robot.ground_truth().joint_position[HEAD] - q0))
    return trace


@pytest.mark.parametrize('dead_time_s', [0.04, 0.02])
def test_dead_time_is_real(dead_time_s):
    for dt, dq in head_response(dead_time_s):
        if dt <= dead_time_s + 1e-9:
            assert abs(dq) < 1e-6, (dt, dq)              # motor has not reacted yet
        elif dt >= dead_time_s + 0.02 - 1e-9:
            assert dq > 0.01, (dt, dq)                   # and then it moves


def run_schedule(seed):
    robot = SimRobot(SimConfig.load(noise_enabled=True, noise_seed=seed))
    out = []
    for k in range(150):
        if k % 10 == 0:
            robot.command_trajectory(['HeadYaw', 'LShoulderPitch', 'LHipRoll'], [0.05, 0.1],
                                     [[0.1 * math.sin(k), 1.4, 0.02], [0.2 * math.sin(k), 1.3, 0.0]])
        frame = robot.step()
        out.append(np.concatenate([frame.joint_position, frame.gyro, frame.accel, frame.fsr]))
    return np.array(out)


def test_lockstep_determinism():
    a, b = run_schedule(3), run_schedule(3)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, run_schedule(4))        # the seed matters (noise is on)


def test_encoders_quantised_and_torque_limited():
    robot = SimRobot()
    step = robot.config.encoder_step_rad
    knee = JOINT_NAMES.index('LKneePitch')
    k_act = robot.sim.joint_act[knee]
    robot.command_trajectory(['LKneePitch'], [0.0], [[2.0]])        # big jump: saturates
    for _ in range(10):
        frame = robot.step()
        assert np.allclose(frame.joint_position / step, np.rint(frame.joint_position / step))
        assert np.all(np.abs(robot.data.actuator_force) <= robot.sim.tau_max + 1e-9)
    # Saturated drive torque = stall; the reported motor torque subtracts the back EMF.
    assert robot.data.actuator_force[k_act] == pytest.approx(7.786)
    qdot = robot.data.qvel[robot.sim.dof_adr[knee]]
    assert frame.joint_effort[knee] == pytest.approx(7.786 - 7.786 / 6.40243 * qdot, abs=1e-9)


def test_unloaded_joint_speed_limited_by_no_load_speed():
    robot = ideal()
    robot.command_trajectory(['HeadYaw'], [0.0], [[1.8]])           # far step, light load
    peak = 0.0
    for _ in range(60):
        robot.step()
        peak = max(peak, abs(robot.ground_truth().joint_velocity[HEAD]))
    assert 0.8 * 8.29284 < peak < 1.02 * 8.29284                     # RE-Max 17 x 150.27
    assert robot.ground_truth().joint_position[HEAD] == pytest.approx(1.8, abs=0.02)


def test_push_duration_fall_and_reset():
    robot = ideal()
    for _ in range(20):
        robot.step()
    robot.push([30.0, 0.0, 0.0], duration_s=0.05)
    x0 = robot.ground_truth().com[0]
    for _ in range(5):
        robot.step()
    assert not np.any(robot.data.xfrc_applied)           # 50 ms elapsed: push removed
    assert robot.ground_truth().com_velocity[0] > 0.02
    assert robot.ground_truth().com[0] > x0
    robot.push([150.0, 0.0, 0.0], body='base_link')      # until cleared: falls over
    for _ in range(100):
        robot.step()
    assert robot.ground_truth().fallen
    robot.clear_push()
    t_before = robot.time_s
    robot.reset()
    gt = robot.ground_truth()
    assert not gt.fallen and gt.com[2] == pytest.approx(0.26, abs=0.003)
    assert robot.time_s == t_before                      # the clock never runs backwards
    assert np.allclose(robot.engine.current()[0], standing_posture(), atol=1e-12)
    with pytest.raises(KeyError):
        robot.push([1.0, 0.0, 0.0], body='no_such_body')


def test_safety_hold_after_command_timeout():
    robot = ideal(command_timeout_s=0.5)
    robot.command_trajectory(['HeadYaw'], [2.0], [[1.0]])           # slow 2 s ramp
    for _ in range(200):
        robot.step()
    q_cmd = robot.engine.current()[0][HEAD]
    assert q_cmd == pytest.approx(0.5 / 2.0 * 1.0, abs=0.02)        # frozen after ~0.5 s
    assert robot.ground_truth().joint_position[HEAD] == pytest.approx(q_cmd, abs=0.02)


def test_rejected_command_keeps_standing():
    robot = ideal()
    res = robot.command_trajectory(['NoSuchJoint'], [0.1], [[1.0]])
    assert not res.accepted and 'NoSuchJoint' in res.reason
    res = robot.set_targets(np.full(26, np.inf))
    assert not res.accepted
    for _ in range(50):
        robot.step()
    assert not robot.ground_truth().fallen


def test_sensor_delay_shifts_readings():
    plain, delayed = ideal(), ideal(sensor_delay_s=0.02)
    a, b = [], []
    for k in range(20):
        if k == 5:
            for r in (plain, delayed):
                r.command_trajectory(['HeadYaw'], [0.0], [[0.4]])
        a.append(plain.step().joint_position)
        fb = delayed.step()
        b.append(fb.joint_position)
        assert fb.stamp_s == pytest.approx(delayed.time_s)
    for k in range(2, 20):
        assert np.array_equal(b[k], a[k - 2])


def test_hip_yaw_pitch_one_motor_drives_both():
    robot = ideal()
    li, ri = JOINT_NAMES.index('LHipYawPitch'), JOINT_NAMES.index('RHipYawPitch')
    robot.command_trajectory(['LHipYawPitch', 'RHipYawPitch'], [0.3], [[-0.2, 0.4]])  # R ignored
    for _ in range(60):
        robot.step()
    gt = robot.ground_truth()
    assert gt.joint_position[li] == pytest.approx(-0.2, abs=0.01)
    assert gt.joint_position[ri] == pytest.approx(gt.joint_position[li], abs=0.003)
    assert robot.sensors.joint_effort[li] == robot.sensors.joint_effort[ri]


def test_set_targets_equals_clear_all_command():
    a, b = ideal(), ideal()
    q = standing_posture()
    q[HEAD] = 0.3
    q[JOINT_NAMES.index('LElbowRoll')] = np.nan                      # keep
    for k in range(30):
        if k == 3:
            a.set_targets(q, 0.8)
            names = [n for i, n in enumerate(JOINT_NAMES) if not np.isnan(q[i])]
            vals = [float(q[JOINT_NAMES.index(n)]) for n in names]
            b.command_trajectory(names, [0.0], [vals], mode='ClearAll')
            b.command_trajectory(JOINT_NAMES, [0.0], [[0.8] * 26], mode='ClearAll',
                                 channel='stiffness')
        fa, fb = a.step(), b.step()
        assert np.array_equal(fa.joint_position, fb.joint_position)
    assert a.setpoint[1][HEAD] == pytest.approx(0.8)
    res = a.set_targets(np.zeros(5))
    assert not res.accepted


def test_one_ms_physics_also_stands():
    robot = ideal(physics_timestep_s=0.001)
    assert robot.config.substeps == 10 and robot.config.dead_time_substeps == 40
    weight = robot.sim.mass * 9.81
    for _ in range(200):
        frame = robot.step()
    gt = robot.ground_truth()
    assert not gt.fallen and gt.com[2] == pytest.approx(0.26, abs=0.005)
    assert frame.fsr.sum() == pytest.approx(weight, rel=0.01)


def test_command_stamped_with_the_cycle_stamp_acts_now():
    # the lockstep answer carries the cycle's stamp in integer ns; converted back to seconds it
    # may land a rounding error after the engine time and must still act in this cycle
    robot = SimRobot()
    head = JOINT_NAMES.index('HeadYaw')
    late = 0
    for i in range(300):
        q = robot.engine.current()[0].copy()
        q[head] = 0.001 * (i % 7)
        stamp_ns = int(round(robot.time_s * 1e9))
        robot.command_trajectory(JOINT_NAMES, [0.0], [q], stamp_ns * 1e-9)
        late += abs(robot.engine.current()[0][head] - q[head]) > 1e-12
        robot.step()
    assert late == 0
