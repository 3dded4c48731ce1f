"""The preview walking model on its own (no sim): fixed step timing, commanded footsteps, a CoM
that follows the ZMP reference, dead-time prediction, frames across switches, stopping."""
import math

import numpy as np
import pytest

from nao_walk.lipm import ComState, GaitCommand, GaitMode, Side, Step, StepCommand
from nao_walk.lipm.phase import LipmParams
from nao_walk.strategies.preview_strategy import PreviewModelParams, PreviewWalkingModel


def _walk(vx: float, seconds: float, stop_at: float | None = None):
    """Perfect tracking: the measurement is the model's own CoM; returns outputs and the CoM
    in a world frame (composing the completed steps)."""
    m = PreviewWalkingModel()
    cmd = GaitCommand(mode=GaitMode.WALK, command=StepCommand(vx), support=Side.LEFT,
                      other_sole=Step(0.0, -0.1, 0.0))
    com = ComState(0.0, -0.035, 0.0, 0.0)
    foot = np.zeros(2)
    outs, world = [], []
    for i in range(int(seconds / 0.01)):
        t = i * 0.01
        if stop_at is not None and t >= stop_at:
            cmd = GaitCommand(mode=GaitMode.STOP, command=StepCommand(0.0), support=Side.LEFT,
                              other_sole=Step(0.0, 0.1 * float(m.side), 0.0), final_allowed=True)
        o = m.update(t, com, m.side, cmd)
        outs.append(o)
        if o.stood:
            break
        if o.switched:
            foot = foot + [o.last_step.x, o.last_step.y]
        com = o.model_now
        world.append(foot + [com.x, com.y])
    return m, outs, np.array(world)


def test_fixed_phase_duration_and_commanded_steps():
    m, outs, _ = _walk(0.1, 3.0)
    t = np.array([o.t for o in outs if o.switched])
    assert np.diff(t) == pytest.approx(np.full(t.size - 1, 0.30), abs=1e-9)
    assert t[0] == pytest.approx(0.15, abs=0.011)      # the first phase begins at t = 0
    steps = [o.last_step for o in outs if o.switched]
    assert all(s.x == pytest.approx(0.1 * 0.30) for s in steps)
    assert all(abs(abs(s.y) - 0.1) < 1e-12 for s in steps)
    assert all(o.t_e - o.t_b == pytest.approx(0.30) for o in outs)


def test_com_walks_at_the_commanded_speed_and_swings_between_the_feet():
    m, outs, world = _walk(0.1, 4.0)
    t = np.arange(world.shape[0]) * 0.01
    late = t > 2.0
    v = np.polyfit(t[late], world[late, 0], 1)[0]
    assert v == pytest.approx(0.1, abs=0.01)
    # lateral CoM swing stays between the feet (world y of the feet: 0 and -0.1)
    y = world[late, 1]
    assert np.mean(y) == pytest.approx(-0.05, abs=0.005)      # about the midline
    assert 0.005 < np.ptp(y) < 0.05                            # swings, inside the feet
    # CoM is continuous in the world frame across the switches (no frame jump)
    assert np.max(np.abs(np.diff(world[:, 0]))) < 0.01
    assert np.max(np.abs(np.diff(world[:, 1]))) < 0.01


def test_prediction_is_the_servo_dead_time_ahead():
    m, outs, _ = _walk(0.1, 2.0)
    o = outs[-1]
    dead = LipmParams().dead_time_s
    assert o.prediction.x - o.model_now.x == pytest.approx(o.model_now.vx * dead, abs=0.003)
    assert not o.closed_loop is False


def test_stop_ends_with_the_com_between_the_feet_and_stood():
    m, outs, _ = _walk(0.1, 6.0, stop_at=2.0)
    assert outs[-1].stood and not outs[-1].active
    final = [o for o in outs if o.final_phase]
    assert final, 'no final phase'
    c = outs[-1].measured
    mid_y = 0.5 * final[-1].step.y
    assert c.y == pytest.approx(mid_y, abs=0.015)
    assert abs(c.vx) < 0.05 and abs(c.vy) < 0.05
    assert not m.running and m.phase is None


def test_position_innovation_is_fed_back_with_the_gain():
    opts = PreviewModelParams(measurement_gain=0.2, bias_time_s=1.0)
    m, base = PreviewWalkingModel(options=opts), PreviewWalkingModel(options=opts)
    cmd = GaitCommand(mode=GaitMode.WALK, command=StepCommand(0.0), support=Side.LEFT,
                      other_sole=Step(0.0, -0.1, 0.0))
    start = ComState(0.0, -0.035, 0.0, 0.0)
    o, b = m.update(0.0, start, Side.LEFT, cmd), base.update(0.0, start, Side.LEFT, cmd)
    # one cycle later: the measurement is 20 mm ahead of the servo (a push), velocity agrees
    o = m.update(0.01, ComState(o.model_now.x + 0.02, o.model_now.y, o.model_now.vx,
                                o.model_now.vy), Side.LEFT, cmd)
    b = base.update(0.01, ComState(b.model_now.x, b.model_now.y, b.model_now.vx,
                                   b.model_now.vy), Side.LEFT, cmd)
    # fed back: g (d - b) with b = (dt / bias_time_s) d after the first cycle
    shift = 0.2 * (1.0 - 0.01) * 0.02
    assert o.model_now.x - b.model_now.x == pytest.approx(shift, abs=1e-4)
    assert o.model_now.vx == pytest.approx(b.model_now.vx, abs=1e-9)   # velocity gain 0
    assert o.closed_loop


def test_idle_and_bad_measurement_do_not_crash():
    m = PreviewWalkingModel()
    o = m.update(0.0, ComState(math.nan, 0.0, 0.0, 0.0), Side.LEFT, GaitCommand())
    assert not o.active and not o.closed_loop and m.phase is None
