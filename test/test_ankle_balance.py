"""Support-leg gyro feedback: sign, filter, lead, clipping, bad input."""
from __future__ import annotations

import math
from dataclasses import replace

import pytest

from nao_walk.gait.ankle_balance import (AnkleBalance, AnkleBalanceError, AnkleBalanceParams,
                                         AnkleOffsets)

P = replace(AnkleBalanceParams(), ankle_pitch_gain_s=0.05, ankle_roll_gain_s=0.03,
            hip_pitch_gain_s=0.01, filter_time_s=0.02, lead_s=0.0, max_offset_rad=0.1)


def _settle(bal, wx, wy, n=50):
    out = AnkleOffsets()
    for _ in range(n):
        out = bal.update(wx, wy, 0.01)
    return out


def test_forward_pitch_rate_gives_negative_ankle_pitch_and_roll_rate_negative_roll():
    out = _settle(AnkleBalance(P), 0.5, 1.0)
    assert out.ankle_pitch == pytest.approx(-0.05 * 1.0, rel=1e-3)
    assert out.ankle_roll == pytest.approx(-0.03 * 0.5, rel=1e-3)
    assert out.hip_pitch == pytest.approx(-0.01 * 1.0, rel=1e-3)
    back = _settle(AnkleBalance(P), -0.5, -1.0)
    assert back.ankle_pitch > 0 and back.ankle_roll > 0


def test_low_pass_reaches_63_percent_after_one_time_constant():
    bal = AnkleBalance(P)
    out = [bal.update(0.0, 1.0, 0.01) for _ in range(2)][-1]
    # two steps of a = 0.5: 1 - 0.5^2 = 0.75 of the final value
    assert out.ankle_pitch == pytest.approx(-0.05 * 0.75, rel=1e-6)


def test_lead_predicts_a_rising_rate_ahead():
    lead = AnkleBalance(replace(P, lead_s=0.04))
    plain = AnkleBalance(P)
    for k in range(5):
        a, b = lead.update(0.0, 0.2 * k, 0.01), plain.update(0.0, 0.2 * k, 0.01)
    assert a.ankle_pitch < b.ankle_pitch < 0


def test_offsets_are_clipped_and_bad_input_keeps_the_filtered_rate():
    bal = AnkleBalance(P)
    assert _settle(bal, 0.0, 100.0).ankle_pitch == pytest.approx(-0.1)
    kept = bal.update(math.nan, math.inf, 0.01)
    assert kept.ankle_pitch == pytest.approx(-0.1)
    assert bal.update(0.0, 0.0, 0.0).ankle_pitch == pytest.approx(-0.1)  # dt 0: no filter step


def test_zero_gains_are_disabled_and_negative_gains_rejected():
    assert not AnkleBalance(replace(P, ankle_pitch_gain_s=0.0, ankle_roll_gain_s=0.0,
                                    hip_pitch_gain_s=0.0)).enabled
    assert AnkleBalance(P).enabled
    with pytest.raises(AnkleBalanceError):
        replace(P, ankle_pitch_gain_s=-0.05)
