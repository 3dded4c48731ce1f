"""Stiffness supervisor: ramps never jump, hold and ramp down on silence, fall stop, re-arm."""
from __future__ import annotations

import numpy as np
import pytest

from nao_sim_bridge.safety import SafetyConfig, SafetyConfigError, StiffnessSupervisor

DT = 0.012
UP = np.zeros(2)


def _run(sup, t0, steps, measured, commanded, angles=UP, command_every=1):
    outs = []
    for k in range(steps):
        t = t0 + k * DT
        if command_every and k % command_every == 0:
            sup.command_seen(t)
        outs.append(sup.update(t, measured, commanded, angles))
    return outs


def test_start_ramps_from_measured_stiffness_without_jumps():
    sup = StiffnessSupervisor(SafetyConfig(ramp_up_s=1.0), 3)
    outs = _run(sup, 0.0, 120, np.zeros(3), np.ones(3), command_every=0)
    s = np.array([o.stiffness for o in outs])
    assert s[0].max() == 0.0                      # first output = the measurement
    assert np.abs(np.diff(s, axis=0)).max() <= DT / 1.0 + 1e-12
    assert outs[83].stiffness[0] == pytest.approx(83 * DT)
    assert outs[-1].state == 'active' and s[-1].min() == 1.0


def test_silence_holds_then_ramps_down_then_rearms():
    c = SafetyConfig(silence_s=0.1, hold_s=0.5, ramp_down_s=1.0)
    sup = StiffnessSupervisor(c, 2)
    outs = _run(sup, 0.0, 10, np.ones(2), np.ones(2))        # controller alive, stiff
    assert outs[-1].state == 'active'
    t_last = 9 * DT
    outs = _run(sup, 10 * DT, 200, np.ones(2), np.ones(2), command_every=0)
    states = [o.state for o in outs]
    first_hold = states.index('hold')
    assert (10 + first_hold) * DT - t_last > 0.1 >= (10 + first_hold - 1) * DT - t_last
    assert outs[first_hold].hold and sum(o.hold for o in outs) == 1
    first_down = states.index('ramp_down')
    assert (10 + first_down) * DT - t_last > 0.6
    s = np.array([o.stiffness[0] for o in outs])
    assert np.all(s[:first_down] == 1.0)
    assert np.abs(np.diff(s)).max() <= DT + 1e-12
    assert states[-1] == 'off' and s[-1] == 0.0
    # the controller comes back: ramp up again, re-anchored
    outs = _run(sup, 210 * DT, 100, np.zeros(2), np.ones(2))
    assert outs[0].rearm and outs[0].state == 'ramp_up'
    s2 = np.array([o.stiffness[0] for o in outs])
    assert np.abs(np.diff(s2)).max() <= DT + 1e-12 and s2[-1] > 0.9


def test_fall_ramps_down_fast_and_stays_off_while_lying():
    c = SafetyConfig(fall_ramp_down_s=0.2, fall_angle_rad=0.87)
    sup = StiffnessSupervisor(c, 1)
    _run(sup, 0.0, 5, np.ones(1), np.ones(1))
    outs = _run(sup, 5 * DT, 40, np.ones(1), np.ones(1), angles=np.array([0.0, 1.2]))
    assert outs[0].state == 'ramp_down' and 'fall' in outs[0].reason
    s = np.array([o.stiffness[0] for o in outs])
    assert np.abs(np.diff(s)).max() <= DT / 0.2 + 1e-12
    assert outs[-1].state == 'off' and s[-1] == 0.0


def test_stop_is_final():
    sup = StiffnessSupervisor(SafetyConfig(ramp_down_s=0.5), 1)
    _run(sup, 0.0, 5, np.ones(1), np.ones(1))
    sup.request_stop('SIGTERM received')
    outs = _run(sup, 5 * DT, 60, np.ones(1), np.ones(1))
    assert sup.finished and outs[-1].stiffness[0] == 0.0 and outs[-1].reason == 'SIGTERM received'
    s = np.array([o.stiffness[0] for o in outs])
    assert np.abs(np.diff(s)).max() <= DT / 0.5 + 1e-12


def test_bad_config_is_rejected():
    with pytest.raises(SafetyConfigError):
        SafetyConfig(ramp_up_s=0.0)
    with pytest.raises(SafetyConfigError):
        SafetyConfig(start_stiffness=1.5)


def test_a_late_cycle_takes_no_bigger_step():
    sup = StiffnessSupervisor(SafetyConfig(ramp_up_s=0.3), 1, cycle_s=DT)
    sup.update(0.0, np.zeros(1), np.ones(1), UP)
    out = sup.update(0.5, np.zeros(1), np.ones(1), UP)      # the link stalled for 0.5 s
    assert out.stiffness[0] == pytest.approx(DT / 0.3)


def test_after_a_fall_the_robot_stood_up_ramps_up_again_without_a_jump():
    """The robot's recovery path: fall -> off while lying although the controller keeps commanding;
    stood up by hand (torso upright) -> a new ramp-up from the measured stiffness to what the
    controller commands (the engine's lowered fallen stiffness), and after /walk/reset to full
    stiffness, never faster than the ramp."""
    c = SafetyConfig(fall_ramp_down_s=0.2, fall_angle_rad=0.87, ramp_up_s=1.0)
    sup = StiffnessSupervisor(c, 1)
    _run(sup, 0.0, 100, np.ones(1), np.ones(1))
    outs = _run(sup, 100 * DT, 40, np.ones(1), np.ones(1), angles=np.array([0.0, 1.2]))
    assert outs[-1].state == 'off'
    fallen_stiffness = np.full(1, 0.3)
    outs = _run(sup, 140 * DT, 50, np.zeros(1), fallen_stiffness, angles=np.array([0.0, 1.5]))
    assert all(o.state == 'off' and o.stiffness[0] == 0.0 for o in outs)
    outs = _run(sup, 190 * DT, 60, np.zeros(1), fallen_stiffness)            # stood up
    assert outs[0].rearm and outs[0].state == 'ramp_up'
    outs += _run(sup, 250 * DT, 100, np.zeros(1), np.ones(1))                # /walk/reset, walk
    s = np.array([o.stiffness[0] for o in outs])
    assert s[0] <= DT + 1e-12 and np.abs(np.diff(s)).max() <= DT / 1.0 + 1e-12
    assert s[59] == pytest.approx(0.3) and s[-1] == 1.0 and outs[-1].state == 'active'
