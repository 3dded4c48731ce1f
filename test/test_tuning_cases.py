"""The tuner's case runner: one (overrides, case) → metrics, deterministic, parallel = serial."""
import math

import pytest

from nao_walk.controller.walk_config import WalkConfigError
from nao_walk.controller.walk_config import WalkConfig
from nao_walk.tuning.cases import (METRICS, Case, CaseError, Push, lift_speed_limits, run_case,
                                 run_cases)

SHORT = Case(seed=0, vx_mps=0.2, duration_s=3.0, walk_from_s=1.0,
             push=Push('left', 0.5, after_s=2.0, phase=0.5))


@pytest.fixture(scope='module')
def short_metrics():
    return run_case({}, SHORT)


def test_short_walk_with_a_small_push_survives(short_metrics):
    m = short_metrics
    assert set(m) == set(METRICS)
    assert m['fallen'] == 0.0 and m['survived_s'] == pytest.approx(2.0)
    assert m['cycles'] == 300
    assert m['push_applied'] == 1.0 and m['push_survived'] == 1.0
    # ramp 0.5 s + 1 s settling: the window is the last 0.5 s, the robot moves forward
    assert 0.0 < m['v_true_mps'] < 0.4
    assert m['tracking_error_mps'] == pytest.approx(
        math.hypot(m['v_true_mps'] - 0.2, m['v_lat_mps']))
    assert 1.0 < m['power_w'] < 100.0                # joint power of a walking NAO [W]
    assert m['cpu_s'] > 0.0


def test_same_case_same_metrics_and_parallel_equals_serial(short_metrics):
    calm = Case(seed=1, vx_mps=0.0, duration_s=2.5)
    serial = [short_metrics, run_case({}, calm)]
    parallel = run_cases([({}, SHORT), ({}, calm)], processes=2)
    same = lambda m: repr({k: v for k, v in m.items() if k != 'cpu_s'})  # noqa: E731  nan == nan
    assert [same(m) for m in serial] == [same(m) for m in parallel]
    assert math.isnan(serial[1]['push_survived'])     # no push in that case
    assert abs(serial[1]['v_true_mps']) < 0.05         # standing: no forward speed


def test_a_hard_push_is_a_fall():
    # 6 N s from the left (4x what the walk survives) while walking at 0.1 m/s: falls 1.39 s
    # after the command (seed 0), thrown sideways
    m = run_case({}, Case(seed=0, vx_mps=0.1, duration_s=4.0,
                          push=Push('left', 6.0, after_s=2.0, phase=0.3)))
    assert m['fallen'] == 1.0 and m['push_applied'] == 1.0 and m['push_survived'] == 0.0
    assert 1.0 < m['survived_s'] < 2.0
    assert m['cycles'] < 300                           # the run stops at the fall


def test_overrides_go_through_the_strict_loader():
    with pytest.raises(WalkConfigError):
        run_case({'swing': {'step_hieght_m': 0.03}}, SHORT)


@pytest.mark.parametrize('case', [Case(duration_s=1.0, walk_from_s=1.0),
                                  Case(push=Push('up')), Case(push=Push(phase=1.5))])
def test_bad_cases_raise(case):
    with pytest.raises(CaseError):
        run_case({}, case)


def test_speed_limits_are_lifted_to_the_case_command_only_where_below_it():
    from nao_walk.gait.command_envelope import EnvelopeLimits, limit_command
    shipped = WalkConfig.load({'gait': {'max_forward_speed_mps': 0.2, 'max_backward_speed_mps': 0.05,
                                        'max_side_speed_mps': 0.15, 'max_yaw_rate_radps': 0.6}})
    fast = lift_speed_limits(shipped, Case(vx_mps=0.4, vy_mps=-0.2, wz_radps=0.9))
    # three axes: each limit 3 x its component, so the summed envelope passes the command
    assert fast.gait.max_forward_speed_mps == pytest.approx(1.2)
    assert fast.gait.max_side_speed_mps == pytest.approx(0.6)
    assert fast.gait.max_yaw_rate_radps == pytest.approx(2.7)
    assert fast.gait.max_backward_speed_mps == 0.05
    g = fast.gait
    lim = EnvelopeLimits(g.max_forward_speed_mps, g.max_backward_speed_mps, g.max_side_speed_mps,
                         g.max_yaw_rate_radps)
    assert limit_command(0.4, -0.2, 0.9, lim)[0] == pytest.approx((0.4, -0.2, 0.9))
    back = lift_speed_limits(shipped, Case(vx_mps=-0.15))
    assert back.gait.max_backward_speed_mps == 0.15 and back.gait.max_forward_speed_mps == 0.2
    assert lift_speed_limits(shipped, Case(vx_mps=0.1)) is shipped
