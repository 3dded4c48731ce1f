"""The tuner's objective with hand-computed numbers."""
import math

import pytest

from nao_walk.tuning.cases import Case, Push
from nao_walk.tuning.objective import YAW_LEVER_M, Objective


def _m(survived, v, err, power, push=math.nan):
    return {'survived_s': survived, 'v_true_mps': v, 'tracking_error_mps': err,
            'power_w': power, 'push_survived': push}


def test_terms_and_score():
    cases = [Case(vx_mps=0.2, duration_s=11.0, push=Push()), Case(vx_mps=0.2, duration_s=11.0)]
    # case 1: survived 10 s of 10, 0.18 m/s, push survived; case 2: fell after 5 s at 0.1 m/s
    metrics = [_m(10.0, 0.18, 0.02, 30.0, push=1.0), _m(5.0, 0.1, 0.1, 50.0)]
    t = Objective().terms(cases, metrics)
    assert t['fall'] == pytest.approx(0.25)              # (0 + 0.5) / 2
    assert t['push'] == 0.0
    assert t['speed'] == pytest.approx((0.1 + 0.5) / 2)   # shortfall fractions
    assert t['track'] == pytest.approx(0.06 / 0.1)
    assert t['power'] == pytest.approx(0.4)
    assert t['score'] == pytest.approx(10 * 0.25 + 3 * 0.3 + 0.6 + 0.2 * 0.4)


def test_a_fall_before_the_window_counts_as_standing_still_and_a_lost_push():
    case = Case(vx_mps=0.3, duration_s=11.0, push=Push())
    t = Objective().terms([case], [_m(1.0, math.nan, math.nan, 20.0, push=math.nan)])
    assert t['speed'] == 1.0 and t['track'] == pytest.approx(3.0) and t['push'] == 1.0
    assert Objective(w_fall=0, w_push=0, w_speed=0, w_track=0, w_power=1).score(
        [case], [_m(10.0, 0.3, 0.0, 20.0)]) == pytest.approx(0.2)


def test_one_metrics_dict_per_case():
    with pytest.raises(ValueError):
        Objective().terms([Case()], [])


def test_a_yaw_rate_error_counts_at_the_lever():
    turn = Case(vx_mps=0.0, wz_radps=0.4, duration_s=11.0)
    m = _m(10.0, 0.0, 0.03, 0.0)
    m['yaw_rate_radps'] = 0.24                          # 0.16 rad/s short of the command
    t = Objective().terms([turn], [m])
    assert t['track'] == pytest.approx(math.hypot(0.03, YAW_LEVER_M * 0.16) / 0.1)
    m['yaw_rate_radps'] = math.nan                      # no window: the yaw is left out
    assert Objective().terms([turn], [m])['track'] == pytest.approx(0.3)
