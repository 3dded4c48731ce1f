"""Property-based fuzzing of the /cmd_vel limiter (WalkingEngine.set_command, what walking_engine calls for
every /cmd_vel after its finite check): no exception, non-finite input ignored, output finite and within the
gait's speed limits, and never of the opposite sign of the request."""
from __future__ import annotations

import math

from hypothesis import given, settings, strategies as st

from nao_walk.gait import WalkingEngine

FUZZ = settings(max_examples=500, deadline=None, derandomize=True)
speeds = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.floats(-2.0, 2.0), st.just(1e300),
                   st.just(-1e300), st.just(-0.0), st.integers(-10**30, 10**30), st.booleans())


@FUZZ
@given(vx=speeds, vy=speeds, wz=speeds)
def test_cmd_vel_limiter_output_is_finite_and_within_limits(vx, vy, wz):
    engine = WalkingEngine()
    before = engine.cmd_target
    res = engine.set_command(vx, vy, wz)
    g = engine.gp
    if not all(math.isfinite(float(v)) for v in (vx, vy, wz)):
        assert not res.accepted and engine.cmd_target == before
        return
    c = res.command
    assert res.accepted and engine.cmd_target == c
    assert all(math.isfinite(v) for v in (c.vx, c.vy, c.wz))
    assert -g.max_backward_speed_mps <= c.vx <= g.max_forward_speed_mps
    assert abs(c.vy) <= g.max_side_speed_mps and abs(c.wz) <= g.max_yaw_rate_radps
    for asked, got in ((vx, c.vx), (vy, c.vy), (wz, c.wz)):
        assert float(asked) * got >= 0.0                  # limited, never reversed
