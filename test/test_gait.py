"""Tests of the gait state machine with an ideal LIPM plant in the loop."""
from __future__ import annotations

import math

import numpy as np
import pytest

from nao_walk.gait.engine import GaitError, GaitParams, GaitState
from nao_walk.lipm.pendulum_model import PendulumModelParams
from nao_walk.controller.walker import Walker
from nao_walk.lipm.phase import ComState, Side, Status, Step, flow, to_next_frame

DT = 0.01


class IdealPlant:
    """World-frame point mass: LIPM about the engine's origin in single support; follows the
    CoM target kinematically in double support (quasi-static weight shift)."""

    def __init__(self, engine: Walker) -> None:
        self.e = engine
        self.foot = [0.0, 0.05, 0.0]     # support sole world pose (x, y, yaw), left foot
        self.com = [0.0, 0.0, 0.0, 0.0]

    def to_world(self, x, y):
        c, s = math.cos(self.foot[2]), math.sin(self.foot[2])
        return self.foot[0] + c * x - s * y, self.foot[1] + s * x + c * y

    def measured(self) -> ComState:
        c, s = math.cos(self.foot[2]), math.sin(self.foot[2])
        dx, dy = self.com[0] - self.foot[0], self.com[1] - self.foot[1]
        return ComState(c * dx + s * dy, -s * dx + c * dy, c * self.com[2] + s * self.com[3],
                        -s * self.com[2] + c * self.com[3])

    def apply(self, tg) -> None:
        if tg.switched:
            sx, sy = self.to_world(tg.last_step.x, tg.last_step.y)
            self.foot = [sx, sy, self.foot[2] + tg.last_step.theta]
        k = self.e.lp.k
        if tg.state in (GaitState.WALKING, GaitState.STOPPING) and not tg.double_support:
            ox, oy = self.to_world(*tg.origin)
            x, vx = flow(self.com[0] - ox, self.com[2], k, DT)
            y, vy = flow(self.com[1] - oy, self.com[3], k, DT)
            self.com = [ox + x, oy + y, vx, vy]
        else:
            wx, wy = self.to_world(tg.com[0], tg.com[1])
            self.com = [wx, wy, (wx - self.com[0]) / DT, (wy - self.com[1]) / DT]


def run(engine, plant, t0, seconds, events=None, measure=True):
    out = []
    for n in range(int(round(seconds / DT))):
        t = t0 + n * DT
        if events and n in events:
            events[n](engine, plant)
        meas = plant.measured() if measure else None
        tg = engine.update(t, meas, engine.support)
        plant.apply(tg)
        out.append((tg, list(plant.com)))
    return out


def test_start_walk_stop_cycle_on_ideal_lipm():
    e = Walker()
    plant = IdealPlant(e)
    assert e.set_command(0.2).accepted
    log = run(e, plant, 0.0, 10.0)
    states = [tg.state for tg, _ in log]
    assert states[0] == GaitState.STAND and GaitState.STARTING in states
    assert states[-1] == GaitState.WALKING
    sw = [n for n, (tg, _) in enumerate(log) if tg.switched]
    assert len(sw) >= 25
    # mean world speed over the last 5 s within 5 % of the command (the ideal plant ignores
    # the PI's torso pitch: 2 s windows vary between 0.197 and 0.213 m/s)
    x = np.array([c[0] for _, c in log])
    assert (x[-1] - x[-500]) / 4.99 == pytest.approx(0.2, rel=0.05)
    durations = np.diff(sw[5:]) * DT
    # the lateral amplitude grows with speed (lipm_model.lateral_y0_gain_s): phase of eq. 8.7
    mp = PendulumModelParams()
    if mp.phase_duration_s > 0:     # the phase is a parameter (shortened with speed)
        phase_s = max(mp.phase_duration_s - mp.phase_shorten_s_per_mps * 0.2, mp.phase_duration_min_s)
    else:
        y0 = min(e.lp.lateral_y0_m + mp.lateral_y0_gain_s * 0.2, mp.lateral_y0_max_m)
        phase_s = 2 * math.acosh(e.lp.foot_separation_m / (2 * y0)) / e.lp.k
    assert np.all(np.abs(durations - phase_s) < 0.04)
    # the CoM never swings over a support foot: |y - foot| stays > |y0| limit
    assert not any(tg.status & (Status.OVERSWING | Status.NO_SWITCH_SOLUTION) for tg, _ in log)
    # swing foot: apex at the step height, on the floor and at the target at each switch
    z = np.array([tg.swing.z for tg, _ in log])
    # (the apex grows with the sole's travel: at 0.2 m/s about 2 * 0.2 m/s * 0.2 s = 8 cm)
    sp = e.sp
    assert sp.step_height_m + 0.05 * sp.step_height_per_travel_m_per_m - 2e-3 <= z.max() \
        <= sp.step_height_m + 0.12 * sp.step_height_per_travel_m_per_m + 2e-3 and z.min() >= 0
    for n in sw[3:]:
        prev = log[n - 1][0]
        assert prev.swing.z < 2e-3
        assert prev.swing.x == pytest.approx(prev.step.x, abs=2e-3)
    # the CoM target is continuous in the world frame (no jumps at switches) [m per 10 ms]
    e.request_stop()
    tail = run(e, plant, 10.0, 3.0)
    assert tail[-1][0].state == GaitState.STAND
    com = tail[-1][1]
    assert abs(com[2]) < 0.01 and abs(com[3]) < 0.01          # at rest
    tg = tail[-1][0]
    assert tg.double_support and tg.com[1] == pytest.approx(tg.swing.y / 2, abs=0.005)
    assert abs(tg.swing.x) < 0.01                             # feet side by side


def test_command_validation_and_clamping():
    e = Walker(gait=GaitParams(auto_start=False))
    r = e.set_command(float('nan'), 0.0, 0.0)
    assert not r.accepted and 'non-finite' in r.reason
    r = e.set_command(1e9, -1e9, float('-inf'))
    assert not r.accepted
    r = e.set_command(1e9, -1e9, 50.0)
    assert r.accepted and r.clamped
    gp = GaitParams()
    # every axis beyond its limit: the per-axis maxima scaled onto the walkable envelope
    assert (r.command.vx, r.command.vy, r.command.wz) == pytest.approx(
        (gp.max_forward_speed_mps / 3, -gp.max_side_speed_mps / 3, gp.max_yaw_rate_radps / 3))
    r = e.set_command(1e9, 0.0, 0.0)
    assert r.clamped and r.command.vx == gp.max_forward_speed_mps   # one axis: its limit
    assert e.state == GaitState.STAND   # auto_start off
    # ramps: vx rises by at most accel * dt per cycle
    e.request_start()
    plant = IdealPlant(e)
    log = run(e, plant, 0.0, 0.5)
    vx = [tg.command.vx for tg, _ in log]
    assert max(np.diff(vx)) <= e.gp.accel_x_mps2 * DT + 1e-12
    with pytest.raises(GaitError):
        GaitParams(sensor_timeout_s=0.0)
    with pytest.raises(GaitError):
        GaitParams(max_forward_speed_mps=float('nan'))


def test_sensor_timeout_stops_and_stands():
    e = Walker()
    plant = IdealPlant(e)
    e.set_command(0.1)
    run(e, plant, 0.0, 3.0)
    assert e.state == GaitState.WALKING
    log = run(e, plant, 3.0, 3.0, measure=False)
    assert 'sensor timeout' in log[20][0].reason
    assert log[20][0].state == GaitState.STOPPING
    assert log[-1][0].state == GaitState.STAND
    e.set_command(0.1)                     # no restart while the sensors stay silent
    log = run(e, plant, 6.0, 1.0, measure=False)
    assert log[-1][0].state == GaitState.STAND
    log = run(e, plant, 7.0, 1.0)
    assert log[-1][0].state in (GaitState.STARTING, GaitState.WALKING)


def test_fall_lowers_stiffness_until_reset():
    e = Walker()
    plant = IdealPlant(e)
    e.set_command(0.1)
    run(e, plant, 0.0, 2.0)
    tg = e.update(2.0, plant.measured(), e.support, fallen=True)
    assert tg.state == GaitState.FALLEN and tg.stiffness == e.gp.fallen_stiffness
    assert 'fall' in tg.reason
    tg = e.update(2.01, plant.measured(), e.support)
    assert tg.state == GaitState.FALLEN
    e.reset()
    tg = e.update(2.02, None)
    assert tg.state == GaitState.STAND and tg.stiffness == 1.0


def test_fallen_robot_is_commanded_the_stand_pose():
    """The posture of the falling moment (CoM lean, swing foot) stood up at full stiffness by
    /sim/reset before /walk/reset tipped the robot over again (a graph test failed on CI):
    the fallen engine commands the nominal stand pose."""
    e = Walker()
    plant = IdealPlant(e)
    e.set_command(0.3)
    run(e, plant, 0.0, 2.55)
    walking = e.update(2.55, plant.measured(), e.support)
    fallen = e.update(2.56, plant.measured(), e.support, fallen=True)
    e.reset()
    stand = e.update(2.57, None)
    assert stand.state == GaitState.STAND and fallen.state == GaitState.FALLEN
    swing = lambda tg: (tg.swing.x, tg.swing.y, tg.swing.z, tg.swing.yaw)  # noqa: E731
    assert math.dist(swing(walking), swing(stand)) > 0.01     # mid-step: far from nominal
    assert fallen.support == stand.support
    assert swing(fallen) == pytest.approx(swing(stand), abs=1e-12)
    assert fallen.com == pytest.approx(stand.com, abs=1e-12)
    assert fallen.torso_pitch == pytest.approx(stand.torso_pitch, abs=1e-12)


def test_measurement_in_other_sole_frame_is_transformed():
    e = Walker()
    plant = IdealPlant(e)
    e.set_command(0.2)
    log = run(e, plant, 0.0, 3.0)
    cur = plant.measured()
    # the estimator reports the CoM relative to the other (swing) sole at its current pose
    sw = e.engine.i.swing_last
    c, s = math.cos(sw.yaw), math.sin(sw.yaw)
    dx, dy = cur.x - sw.x, cur.y - sw.y
    other = ComState(c * dx + s * dy, -s * dx + c * dy, c * cur.vx + s * cur.vy,
                     -s * cur.vx + c * cur.vy)
    got = e.model._measurement(other, e.support.other, e.engine.gait_command())
    assert (got.x, got.y, got.vx, got.vy) == pytest.approx((cur.x, cur.y, cur.vx, cur.vy))
    assert to_next_frame(Step(0.1, 0.0, 0.0), ComState(0.1, 0, 0, 0)).x == pytest.approx(0.0)
    # double support: CoM given relative to the right sole while the engine references the left
    s2 = Walker()
    got = s2.model._measurement(ComState(0.0, 0.05, 0.0, 0.0), Side.RIGHT,
                                s2.engine.gait_command())
    assert (got.x, got.y) == pytest.approx((0.0, -0.05))
    assert to_next_frame(Step(0.1, 0.0, 0.0), ComState(0.1, 0, 0, 0)).x == pytest.approx(0.0)


def test_side_step_and_turn_move_the_robot():
    e = Walker()
    plant = IdealPlant(e)
    e.set_command(0.0, 0.05, 0.3)
    run(e, plant, 0.0, 8.0)
    assert plant.com[1] > 0.15          # moved left
    assert plant.foot[2] > 0.8          # turned left [rad]
    assert e.state == GaitState.WALKING
    assert not (e.phase.status & Status.NO_SWITCH_SOLUTION)


def test_lateral_push_in_gait_lengthens_phase():
    e = Walker()
    plant = IdealPlant(e)
    e.set_command(0.0)
    e.request_start()
    base = run(e, plant, 0.0, 4.0)
    sw0 = [n for n, (tg, _) in enumerate(base) if tg.switched]
    nominal = np.median(np.diff(sw0[3:])) * DT

    def push(engine, p):   # towards the support foot, at the lateral reversal
        side = float(engine.support)
        p.com[3] += side * 0.15
    # wait for the next phase start and push near t = 0 of the phase
    log = []
    t = 4.0
    while not log or not log[-1][0].switched:
        log += run(e, plant, t, DT)
        t += DT
    log += run(e, plant, t, 0.14)
    t += 0.14
    push(e, plant)
    after = run(e, plant, t, 3.0)
    sw = [n for n, (tg, _) in enumerate(after) if tg.switched]
    first = (sw[0] + 15) * DT      # the pushed phase (started 0.15 s before the push)
    assert first > 1.3 * nominal
    assert e.state == GaitState.WALKING
    assert np.median(np.diff(sw[-5:])) * DT == pytest.approx(nominal, abs=0.03)


def test_walk_yaml_loads_into_every_parameter_set():
    from nao_walk.estimation.com_filter import ComFilterParams
    from nao_walk.controller.walk_config import WalkConfig, WalkConfigError
    from nao_walk.description.resources import load_config
    from nao_walk.estimation.support_foot import SupportParams
    from nao_walk.estimation.tilt_filter import TiltFilterParams
    cfg = load_config('walk')
    wc = WalkConfig.from_dict(cfg)
    assert wc.lipm.dead_time_s == 0.04 and wc.lipm.com_height_m == 0.26
    assert -0.05072 < wc.lipm.origin_x_min_m < 0 < wc.lipm.origin_x_max_m < 0.09942
    for section, kind in (('com_filter', ComFilterParams), ('tilt_filter', TiltFilterParams),
                          ('support', SupportParams)):
        assert set(cfg[section]) == set(kind.__dataclass_fields__), section
        assert kind() == kind(**cfg[section]), section            # defaults are the YAML values
    assert wc.com_filter.model == 'lipm'
    assert wc == WalkConfig()
    with pytest.raises(WalkConfigError):
        WalkConfig.from_dict({'gait': {'max_speed': 1.0}})
    with pytest.raises(WalkConfigError):
        WalkConfig.from_dict({'gaits': {}})


@pytest.mark.parametrize('sigma, q_offset', [(0.003, 0.0), (0.005, 0.0), (0.0005, 1e-7)])
def test_noisy_closed_loop_with_com_filter(sigma, q_offset):
    """CoM measurement noise through the CoM Kalman filter: walks 20 s at 0.2 m/s. The
    thesis' 2 states under 3 / 5 mm noise (measured 0.189 / 0.171 m/s); the shipped filter with
    the origin-offset state under the 0.5 mm the projection has in MuJoCo (0.199 m/s; under
    3 mm its 'mirror_mean' lateral offset walks 0.155, the consistent 'mirror' 0.182)."""
    from nao_walk.estimation.com_filter import ComFilter, ComFilterParams
    rng = np.random.default_rng(11)
    e = Walker()
    plant = IdealPlant(e)
    f = ComFilter(ComFilterParams(r_pos_m2=sigma ** 2, q_offset_m2=q_offset))
    e.set_command(0.2)
    flags = Status.OK
    xs = []
    for n in range(2100):
        m = plant.measured()
        z = (m.x + rng.normal(0, sigma), m.y + rng.normal(0, sigma))
        walking = e.state in (GaitState.WALKING, GaitState.STOPPING) and e.phase is not None
        st = f.step(z, DT, e.phase.origin if walking else None)
        tg = e.update(n * DT, st, e.support)
        if tg.switched:
            f.reframe(tg.last_step)
        plant.apply(tg)
        if n > 100:
            flags |= tg.status
        xs.append(plant.com[0])
    assert e.state == GaitState.WALKING
    assert not flags & Status.NO_SWITCH_SOLUTION
    speed = (xs[-1] - xs[-1500]) / 14.99
    assert speed == pytest.approx(0.2, abs=0.03)


def test_alternative_x_update_walks_under_noise():
    """Thesis 8.4 update with the 12-sample fit and speed blending: 3 mm noise, 15 s in place."""
    from nao_walk.estimation.com_filter import ComFilter, ComFilterParams
    sigma = 0.003
    rng = np.random.default_rng(3)
    e = Walker(model=PendulumModelParams(alternative_x=True))
    plant = IdealPlant(e)
    f = ComFilter(ComFilterParams(r_pos_m2=sigma ** 2))
    e.request_start()
    xs = []
    for n in range(1600):
        m = plant.measured()
        z = (m.x + rng.normal(0, sigma), m.y + rng.normal(0, sigma))
        walking = e.state in (GaitState.WALKING, GaitState.STOPPING) and e.phase is not None
        st = f.step(z, DT, e.phase.origin if walking else None)
        tg = e.update(n * DT, st, e.support)
        if tg.switched:
            f.reframe(tg.last_step)
        plant.apply(tg)
        xs.append(plant.com[0])
        if walking:
            assert tg.origin[0] == 0.0          # 8.4: origin fixed
    assert e.state == GaitState.WALKING
    assert abs(xs[-1] - xs[-1000]) / 9.99 < 0.05


def test_garbage_inputs_never_raise_and_targets_stay_finite():
    rng = np.random.default_rng(5)
    vals = [0.0, 1e-12, 1e3, -1e300, float('nan'), float('inf'), -float('inf'), 0.05]
    e = Walker()
    plant = IdealPlant(e)
    e.set_command(0.2)
    run(e, plant, 0.0, 2.0)
    for n in range(400):
        pick = lambda: float(rng.choice(vals)) if rng.random() < 0.3 else float(rng.normal(0, 0.05))
        if rng.random() < 0.05:
            e.set_command(pick(), pick(), pick())
        com = ComState(pick(), pick(), pick(), pick()) if rng.random() < 0.5 else plant.measured()
        tg = e.update(2.0 + n * DT, com, Side.RIGHT if rng.random() < 0.5 else None)
        vals_out = (*tg.com, *tg.com_velocity, tg.swing.x, tg.swing.y, tg.swing.z, tg.torso_pitch)
        assert all(math.isfinite(v) for v in vals_out)
    tg = e.update(float('nan'), None)
    assert all(math.isfinite(v) for v in tg.com)


def test_held_robot_does_not_switch_support():
    """Thesis 5.3.2: a robot held still has zero CoM velocity, the model time stays at 0 and
    no support switch is triggered."""
    e = Walker()
    plant = IdealPlant(e)
    e.request_start()
    run(e, plant, 0.0, 2.0)
    while e.phase.t < 0:                        # wait for the lateral reversal
        run(e, plant, 2.0, DT)
    held = plant.measured()
    held = ComState(held.x, held.y, 0.0, 0.0)
    switches = 0
    for n in range(200):
        tg = e.update(3.0 + n * DT, held, e.support)
        switches += tg.switched
        assert abs(tg.phase_time) < 1e-9
    assert switches == 0 and tg.state == GaitState.WALKING
    assert tg.swing.z < 0.005                   # the swing foot comes down and waits


def _load_walker(**model_kw):
    from dataclasses import replace
    return Walker(model=replace(PendulumModelParams(), switch_on_load=True, **model_kw))


def _run_loaded(walker, plant, seconds, load_of):
    """``load_of(targets_of_the_last_cycle)`` -> FootLoad for the next cycle."""
    from nao_walk.lipm.pendulum_model import FootLoad
    out, tg = [], None
    for n in range(int(round(seconds / DT))):
        load = FootLoad(0.0, 0.0) if tg is None else load_of(tg)
        tg = walker.update(n * DT, plant.measured(), walker.support, load=load)
        plant.apply(tg)
        out.append(tg)
    return out


def test_waiting_for_load_pushes_the_swing_sole_below_the_floor():
    from nao_walk.lipm.pendulum_model import FootLoad
    w = _load_walker(max_overtime_s=0.2)
    plant = IdealPlant(w)
    w.set_command(0.0, 0.0, 0.0)
    w.request_start()
    out = _run_loaded(w, plant, 3.0, lambda tg: FootLoad(0.0, 0.0))
    waiting = [tg for tg in out if tg.state == GaitState.WALKING and tg.swing.z < 0]
    assert waiting, 'the swing sole never went below the floor while waiting for load'
    assert min(tg.swing.z for tg in waiting) == pytest.approx(-w.sp.overtime_depth_m)


def test_early_touchdown_holds_the_swing_sole_where_it_landed():
    from nao_walk.lipm.pendulum_model import FootLoad
    w = _load_walker(min_phase_fraction=0.95)
    plant = IdealPlant(w)
    w.set_command(0.15, 0.0, 0.0)
    # contact (small share: no switch) once the swing foot passed 60 % of its phase
    out = _run_loaded(w, plant, 4.0,
                      lambda tg: FootLoad(0.2, 20.0) if tg.progress > 0.6 else FootLoad(0.0, 0.0))
    held = 0
    for a, b in zip(out, out[1:]):
        if (a.state == b.state == GaitState.WALKING and not b.switched and a.progress > 0.6
                and b.support == a.support):
            assert (b.swing.x, b.swing.y, b.swing.yaw) == (a.swing.x, a.swing.y, a.swing.yaw)
            held += 1
    assert held > 10


def test_command_ramp_starts_with_the_first_step():
    # a command given while standing is not ramped during the weight shift (the CoM is at
    # rest there): the first phase starts from 0 and the speed then rises at accel_x_mps2
    e = Walker()
    plant = IdealPlant(e)
    assert e.set_command(0.2).accepted
    log = run(e, plant, 0.0, 3.0)
    before = [tg for tg, _ in log if tg.state in (GaitState.STAND, GaitState.STARTING)]
    assert before and all(tg.command.vx == 0.0 for tg in before)
    walking = [tg for tg, _ in log if tg.state == GaitState.WALKING]
    first = walking[0]
    assert first.command.vx <= e.engine.gp.accel_x_mps2 * DT + 1e-12
    ramp = [tg.command.vx for tg in walking]
    assert np.all(np.diff(ramp) <= e.engine.gp.accel_x_mps2 * DT + 1e-12)
    assert ramp[-1] == pytest.approx(0.2)
