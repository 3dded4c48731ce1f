"""The tuner's objective: one number per candidate from its cases' metrics (lower is better).

Over the N cases of a candidate (metrics of :mod:`nao_walk.tuning.cases`), with v* the commanded
forward speed of a case and T its walking time (duration − walk_from):

    J = w_fall  · mean(1 − survived_s / T)                    falls, early ones cost more
      + w_push  · mean over push cases (1 − push_survived)     pushes not survived
                  (a push that never started counts as not survived)
      + w_speed · mean(max(0, v* − v_true) / max(v*, 0.05))    speed not reached (fraction)
      + w_track · mean(hypot(tracking_error_mps, L · yaw error)) / 0.1
                                                               tracking error per 0.1 m/s
      + w_power · mean(power_w) / 100                          energy per 100 W

The yaw-rate error |yaw_rate_radps − wz*| [rad/s] counts as a speed error at the lever
L = :data:`YAW_LEVER_M` (0.25 m: missing 0.4 rad/s weighs like missing 0.1 m/s); it is left out
where a case has no yaw rate. A case that fell contributes its window speed if it had one; a case without a window speed (fell
before the window) counts as v_true = 0 and tracking error = |v*|. Default weights
(:class:`Objective`): falls 10, pushes 5, speed 3, tracking 1, power 0.2 — a fall outweighs
every gain in speed or energy; among candidates that survive everything, speed reached and
tracking decide, energy breaks ties.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Mapping, Sequence

from nao_walk.tuning.cases import Case

YAW_LEVER_M = 0.25
"""Lever [m] turning a yaw-rate error [rad/s] into the tracking term's speed error [m/s]."""


@dataclass(frozen=True)
class Objective:
    w_fall: float = 10.0
    w_push: float = 5.0
    w_speed: float = 3.0
    w_track: float = 1.0
    w_power: float = 0.2

    def terms(self, cases: Sequence[Case], metrics: Sequence[Mapping[str, float]]
              ) -> dict[str, float]:
        """The five terms (unweighted means, see module docstring) and ``score`` (weighted sum)."""
        if not cases or len(cases) != len(metrics):
            raise ValueError('need one metrics dict per case')
        fall, speed, track, power, push = [], [], [], [], []
        for case, m in zip(cases, metrics):
            walk_s = case.duration_s - case.walk_from_s
            fall.append(1.0 - min(1.0, m['survived_s'] / walk_s))
            v = m['v_true_mps']
            err = m['tracking_error_mps']
            yaw = m.get('yaw_rate_radps', math.nan)
            if math.isnan(v):
                v, err = 0.0, math.hypot(case.vx_mps, case.vy_mps)
                yaw = 0.0
            if math.isfinite(yaw):
                err = math.hypot(err, YAW_LEVER_M * (yaw - case.wz_radps))
            speed.append(max(0.0, case.vx_mps - v) / max(case.vx_mps, 0.05))
            track.append(err)
            power.append(m['power_w'])
            if case.push is not None:
                ok = m['push_survived']
                push.append(1.0 if math.isnan(ok) else 1.0 - ok)
        mean = lambda xs: sum(xs) / len(xs) if xs else 0.0  # noqa: E731
        terms = {'fall': mean(fall), 'push': mean(push), 'speed': mean(speed),
                 'track': mean(track) / 0.1, 'power': mean(power) / 100.0}
        terms['score'] = (self.w_fall * terms['fall'] + self.w_push * terms['push']
                          + self.w_speed * terms['speed'] + self.w_track * terms['track']
                          + self.w_power * terms['power'])
        return terms

    def score(self, cases: Sequence[Case], metrics: Sequence[Mapping[str, float]]) -> float:
        return self.terms(cases, metrics)['score']

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


__all__ = ['Objective', 'YAW_LEVER_M']
