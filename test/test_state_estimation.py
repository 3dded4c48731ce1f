"""State estimator (FK + ComEstimator) against the simulator's ground truth."""
import numpy as np
import pytest

from nao_sim_bridge.sim_config import SimConfig
from nao_sim_bridge.sim_robot import SimRobot
from nao_walk.description import transforms as tf
from nao_walk.lipm.phase import Side
from nao_walk.estimation.state_estimation import StateEstimator


def _true_com_in_sole(sim, sole):
    d, m = sim.data, sim.model
    sid = m.body(sole).id
    rot, pos = d.xmat[sid].reshape(3, 3), d.xpos[sid]
    yaw = np.arctan2(rot[1, 0], rot[0, 0])
    return tf.rot_z(yaw)[:3, :3].T @ (d.subtree_com[0] - pos)


@pytest.mark.parametrize('side,sole', [(Side.LEFT, 'l_sole'), (Side.RIGHT, 'r_sole')])
def test_standing_estimate_matches_ground_truth(side, sole):
    sim = SimRobot(SimConfig.load(noise_enabled=False))
    est = StateEstimator()
    for _ in range(100):
        s = sim.step()
        e = est.update(s.stamp_s, s.joint_position, s.gyro, s.accel, s.fsr, side, None)
    truth = _true_com_in_sole(sim, sole)
    assert e.support == side
    assert abs(e.com.x - truth[0]) < 3e-3 and abs(e.com.y - truth[1]) < 3e-3
    assert abs(e.com_height_m - truth[2]) < 3e-3
    assert abs(e.com.vx) < 0.01 and abs(e.com.vy) < 0.01
    assert abs(e.torso_rpy[0]) < 0.01 and abs(e.torso_rpy[1]) < 0.02
    assert e.contact == 'both'
    other = e.other_sole
    assert other.y == pytest.approx(-float(side) * 0.10, abs=1e-3) and abs(other.theta) < 1e-3


def test_support_switch_reframes_the_filter_by_the_measured_step():
    sim = SimRobot(SimConfig.load(noise_enabled=False))
    est = StateEstimator()
    for _ in range(50):
        s = sim.step()
        e_left = est.update(s.stamp_s, s.joint_position, s.gyro, s.accel, s.fsr, Side.LEFT, None)
    s = sim.step()
    e_right = est.update(s.stamp_s, s.joint_position, s.gyro, s.accel, s.fsr, Side.RIGHT, None)
    assert e_right.switched and e_right.support == Side.RIGHT
    # same CoM, seen from the right sole 0.10 m to the right of the left one
    assert e_right.com.y == pytest.approx(e_left.com.y + 0.10, abs=2e-3)


def test_bad_joint_vector_raises():
    with pytest.raises(ValueError):
        StateEstimator().update(0.0, np.full(26, np.nan), np.zeros(3), None, np.zeros(8),
                                Side.LEFT, None)


def test_filter_prior_origin_is_the_com_target_in_double_support():
    from nao_walk.estimation.state_estimation import filter_prior_origin
    assert filter_prior_origin(True, (0.01, -0.05), (0.02, 0.0)) == (0.01, -0.05)
    assert filter_prior_origin(False, (0.01, -0.05), (0.02, 0.0)) == (0.02, 0.0)
