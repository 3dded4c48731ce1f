"""Support foot and per-foot CoP from the 8 FSR cells (thesis 8.1, 8.2).

Input order (= the ``/fsr`` JointState names, forces [N])::

    LFsrFL LFsrFR LFsrRL LFsrRR RFsrFL RFsrFR RFsrRL RFsrRR

Per foot ``F = sum F_i``; contact if ``F > min_contact_force_n``; ``BOTH`` / ``NONE`` when both /
neither foot touch. Support (the foot whose ground frame the estimator uses) with hysteresis on
the left weight fraction ``w = F_L / (F_L + F_R)``: the support changes to the other foot only
when that foot carries more than ``switch_fraction`` of the weight -- or only
``gait_switch_fraction`` if the gait phase expects that foot (the walking engine's support side).
With no contact the previous support is kept. Non-finite or negative cells count as 0 N.

CoP of a foot (in its sole frame, [m]): ``sum F_i p_i / sum F_i`` over its 4 cells, with the cell
positions ``p_i`` passed in (8 x 2 array, same order; e.g. from the URDF FSR frames).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np
from numpy.typing import ArrayLike

from nao_walk.lipm.phase import Side
from nao_walk.description.params import config_defaults



class SupportFootError(ValueError):
    """Invalid parameters or FSR position array."""


class Contact(str, Enum):
    LEFT = 'left'
    RIGHT = 'right'
    BOTH = 'both'
    NONE = 'none'


@dataclass(frozen=True)
@config_defaults('walk', 'support')
class SupportParams:
    min_contact_force_n: float
    switch_fraction: float
    gait_switch_fraction: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.min_contact_force_n) and self.min_contact_force_n >= 0):
            raise SupportFootError('min_contact_force_n must be finite and >= 0')
        for f in (self.switch_fraction, self.gait_switch_fraction):
            if not (math.isfinite(f) and 0.5 <= f < 1.0):
                raise SupportFootError('switch fractions must be in [0.5, 1)')


@dataclass(frozen=True)
class SupportEstimate:
    support: Side
    contact: Contact
    left_force_n: float
    right_force_n: float
    left_fraction: float
    cop_left: tuple[float, float] | None
    cop_right: tuple[float, float] | None
    switched: bool
    bad_cells: int


def _clean(forces: ArrayLike) -> tuple[list[float], int]:
    """The 8 cell forces as floats, non-finite and negative ones set to 0, and the count of
    non-finite ones (8 for a malformed array). Plain floats: 8 values cost less that way."""
    f = np.asarray(forces, dtype=float).ravel()
    if f.size != 8:
        return [0.0] * 8, 8
    vals = f.tolist()
    bad = sum(1 for v in vals if not math.isfinite(v))
    return [v if v > 0.0 and math.isfinite(v) else 0.0 for v in vals], bad


def foot_cop(forces4: ArrayLike, positions4: ArrayLike, min_force: float) -> tuple[float, float] | None:
    """Force-weighted mean of 4 cell positions [m], None below ``min_force`` [N]."""
    return _cop(np.asarray(forces4, float).ravel().tolist(),
                np.asarray(positions4, float).reshape(4, 2).tolist(), min_force)


def _cop(f: list[float], p: list[list[float]], min_force: float) -> tuple[float, float] | None:
    total = sum(f)
    if total <= max(min_force, 1e-9):
        return None
    return (sum(fi * pi[0] for fi, pi in zip(f, p)) / total,
            sum(fi * pi[1] for fi, pi in zip(f, p)) / total)


class SupportFootDetector:
    def __init__(self, params: SupportParams | None = None, positions: ArrayLike | None = None,
                 initial: Side = Side.LEFT) -> None:
        self.params = params or SupportParams()
        self.positions = None
        if positions is not None:
            pos = np.asarray(positions, float)
            if pos.shape != (8, 2) or not np.all(np.isfinite(pos)):
                raise SupportFootError('FSR positions must be a finite 8 x 2 array')
            self.positions = pos
            self._cells = pos.tolist()
        self.support = initial

    def update(self, forces: ArrayLike, gait_side: Side | None = None) -> SupportEstimate:
        f, bad = _clean(forces)
        fl, fr = sum(f[:4]), sum(f[4:])
        m = self.params.min_contact_force_n
        cl, cr = fl > m, fr > m
        contact = Contact.BOTH if cl and cr else Contact.LEFT if cl else Contact.RIGHT if cr else Contact.NONE
        w = fl / (fl + fr) if fl + fr > 0 else 0.5
        other = self.support.other
        need = self.params.gait_switch_fraction if gait_side == other else self.params.switch_fraction
        other_share = w if other == Side.LEFT else 1.0 - w
        switched = False
        if contact != Contact.NONE and other_share > need:
            self.support, switched = other, True
        cop_l = cop_r = None
        if self.positions is not None:
            cop_l = _cop(f[:4], self._cells[:4], m)
            cop_r = _cop(f[4:], self._cells[4:], m)
        return SupportEstimate(self.support, contact, fl, fr, w, cop_l, cop_r, switched, bad)


# weights of the cells LFsrFL LFsrFR LFsrRL LFsrRR RFsrFL RFsrFR RFsrRL RFsrRR: outer edge cells
# count more than inner ones, so the share crosses 1/2 only once the CoP has moved well onto a foot
OUTER_WEIGHT = 0.8
INNER_WEIGHT = 0.3
CELL_WEIGHTS = (OUTER_WEIGHT, INNER_WEIGHT, OUTER_WEIGHT, INNER_WEIGHT,
                INNER_WEIGHT, OUTER_WEIGHT, INNER_WEIGHT, OUTER_WEIGHT)


def foot_forces(forces: ArrayLike) -> tuple[float, float]:
    """Total force [N] under the left and the right sole (8 cells, LFsr* then RFsr*);
    non-finite or negative cells count 0, a malformed array gives (0, 0)."""
    f, _ = _clean(forces)
    return sum(f[:4]), sum(f[4:])


def foot_load(forces: ArrayLike, side: Side) -> tuple[float, float]:
    """(weighted share, force [N]) of the foot ``side``: ``sum_side w_i F_i / sum w_i F_i``
    over all 8 cells (0.5 with no load at all); non-finite/negative cells count 0."""
    f, _ = _clean(forces)
    wf = [w * v for w, v in zip(CELL_WEIGHTS, f)]
    total = sum(wf)
    part = wf[:4] if side == Side.LEFT else wf[4:]
    force = sum(f[:4] if side == Side.LEFT else f[4:])
    return (sum(part) / total if total > 1e-9 else 0.5), force
