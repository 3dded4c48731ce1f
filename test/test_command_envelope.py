"""The walkable command envelope: single axes reach their limits, combined commands are scaled
onto the convex hull of the limits, and the most extreme command a user can send walks without a
fall."""
import math

import pytest

from nao_sim_bridge.sim_robot import SimRobot
from nao_walk.controller.closed_loop import RunLog, WalkController, run
from nao_walk.gait.command_envelope import EnvelopeLimits, envelope_radius, limit_command

LIM = EnvelopeLimits(forward_mps=0.2, backward_mps=0.15, side_mps=0.15, yaw_radps=0.6)


@pytest.mark.parametrize('cmd', [(0.2, 0.0, 0.0), (-0.15, 0.0, 0.0), (0.0, -0.15, 0.0),
                                 (0.0, 0.0, 0.6), (0.1, 0.05, 0.1), (0.1, 0.0, 0.3)])
def test_commands_inside_pass_unchanged(cmd):
    out, changed = limit_command(*cmd, LIM)
    assert out == cmd and not changed


def test_a_single_axis_beyond_its_limit_is_clamped_to_it():
    assert limit_command(1e300, 0.0, 0.0, LIM) == ((0.2, 0.0, 0.0), True)
    assert limit_command(-1.0, 0.0, 0.0, LIM) == ((-0.15, 0.0, 0.0), True)


def test_combined_maxima_are_scaled_onto_the_envelope_keeping_the_direction():
    out, changed = limit_command(1e300, 1e300, 1e300, LIM)
    assert changed and envelope_radius(*out, LIM) == pytest.approx(1.0)
    assert out == pytest.approx((0.2 / 3, 0.15 / 3, 0.6 / 3))
    out, _ = limit_command(0.2, 0.0, 0.6, LIM)          # vx max + wz max
    assert out == pytest.approx((0.1, 0.0, 0.3))
    out, _ = limit_command(0.2, 0.0, 0.1, LIM)          # inside the old ellipsoid: fell at 16 s
    assert envelope_radius(*out, LIM) == pytest.approx(1.0) and out[0] < 0.175


def test_zero_limit_stops_that_axis():
    lim = EnvelopeLimits(0.2, 0.0, 0.15, 0.6)
    out, changed = limit_command(-0.1, 0.0, 0.0, lim)
    assert out == (0.0, 0.0, 0.0) and changed


@pytest.mark.parametrize('cmd', [(1e300, 1e300, 1e300), (-1e300, -1e300, -1e300),
                                 (1e300, 0.0, 1e300), (0.3, 0.0, 0.3)])
def test_the_most_extreme_commands_walk_10_s_without_a_fall(cmd):
    sim, ctl = SimRobot(), WalkController()

    def schedule(t, sim_, ctl_):
        if abs(t - 1.0) < 1e-6:
            res = ctl_.walker.set_command(*cmd)
            assert res.accepted and res.clamped
        if sim_.fallen:
            raise StopIteration

    log = RunLog()
    try:
        run(sim, ctl, 11.0, schedule, log)
    except StopIteration:
        pass
    assert not sim.fallen, f'{cmd} fell at {sim.time_s:.2f} s'
    x0, y0 = log.torso[0][0], log.torso[0][1]
    x1, y1 = log.torso[-1][0], log.torso[-1][1]
    assert math.hypot(x1 - x0, y1 - y0) > 0.1                 # it did walk


@pytest.mark.parametrize('cmd', [(0.2, 0.0, 0.4), (-0.15, 0.1, 0.0), (0.0, 0.0, 0.8), (0.1, -0.05, -0.3)])
def test_passing_limits_are_the_smallest_that_pass_the_command(cmd):
    from nao_walk.gait.command_envelope import envelope_radius, passing_limits
    lim = passing_limits(*cmd)
    assert limit_command(*cmd, lim) == (cmd, False)
    assert envelope_radius(*cmd, lim) == pytest.approx(1.0)   # any smaller limit would scale it
