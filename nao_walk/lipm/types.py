"""Data types of the NAO 3D-LIPM (thesis 5.3.2, 8.2): parameters, support side, status flags,
CoM states, steps and the solutions the planner of :mod:`nao_walk.lipm.phase` produces.

Frame of every state and step: the **support-foot ground frame** -- origin on the floor below the
support ankle, x forward along the foot, y left, z up. Positions [m], velocities [m/s],
angles [rad], times [s].

- :class:`LipmParams` (config ``lipm``; :class:`LipmError` for an invalid configuration);
- :class:`Side` (support side, value = sign in the formulas), :class:`Status` (plan flags);
- :class:`ComState`, :class:`Step`, :class:`StepCommand`;
- :class:`SwitchTimes` (eq. 8.7/8.8), :class:`XPlan` (eq. 5.15 or 8.4), :class:`PendulumPhase`
  (current + planned next phase).

Plain dataclasses and enums on ``math`` only; no solver lives here.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum, IntFlag
from nao_walk.description.names import FRAME_SIDE, SOLE_FRAME
from nao_walk.description.params import config_defaults

MAX_POSITION_M = 5.0     # plausible |x|, |y| of the CoM relative to the support foot [m]
MAX_SPEED_MPS = 50.0     # plausible |vx|, |vy| of the CoM [m/s]


class LipmError(ValueError):
    """Invalid static LIPM configuration (raised only at construction)."""


class Side(IntEnum):
    """Support side; the value is the sign used in the formulas (left = +1)."""

    LEFT = 1
    RIGHT = -1

    @property
    def other(self) -> 'Side':
        """The opposite support side."""
        return Side(-int(self))

    @property
    def sole_frame(self) -> str:
        """The sole frame of this side ('l_sole' / 'r_sole')."""
        return SOLE_FRAME['left' if self is Side.LEFT else 'right']

    @classmethod
    def of_frame(cls, frame: str) -> 'Side':
        """The side of a sole frame name; LipmError for any other frame."""
        side = FRAME_SIDE.get(frame)
        if side is None:
            raise LipmError(f'{frame!r} is not a sole frame ({", ".join(FRAME_SIDE)})')
        return cls.LEFT if side == 'left' else cls.RIGHT


class Status(IntFlag):
    """Flags describing how a plan was obtained (0 = nominal)."""

    OK = 0
    ORIGIN_LIMITED = 1       # r_x clipped to the foot region, step recomputed (5.3.2)
    STEP_LIMITED = 2         # step clipped to the kinematic step limits
    OVERSWING = 4            # eq. 8.20 radicand below the |y0| limit (Fig. 8.2 b)
    NO_SWITCH_SOLUTION = 8   # eq. 8.7 without valid root even after widening: switch now
    STEP_WIDENED = 16        # lateral step widened so that eq. 8.7 has a root
    SWITCH_NOW = 32          # model time reached t_e
    BAD_INPUT = 64           # non-finite measurement ignored (model state kept)
    ORIGIN_FROZEN = 128      # too close to t_e to move the origin (eq. 5.15 singular)


@dataclass(frozen=True)
@config_defaults('walk', 'lipm')
class LipmParams:
    """Static pendulum parameters (``config/walk.yaml`` section ``lipm``) [m, m/s^2, rad, s]."""

    com_height_m: float
    gravity_mps2: float
    lateral_y0_m: float  # |x_0,y|: CoM-origin distance at the lateral reversal
    min_lateral_y0_m: float  # overswing limit for |y0| (Fig. 8.2)
    foot_separation_m: float  # nominal lateral distance of the two sole frames
    origin_x_min_m: float  # allowed pendulum origin (ZMP) region inside the foot
    origin_x_max_m: float
    origin_y_inward_m: float  # origin y offset towards the other foot
    origin_y_outward_max_m: float  # lateral ankle strategy: max outward origin shift
    step_x_min_m: float
    step_x_max_m: float
    step_y_extra_max_m: float  # lateral step beyond foot_separation (side step, push)
    step_theta_max_rad: float
    min_half_phase_s: float  # shortest t_e - 0 allowed when widening a lateral step
    origin_freeze_s: float  # keep r_x when t_e - t is below this (5.15 singular)
    dead_time_s: float

    def __post_init__(self) -> None:
        vals = [getattr(self, f) for f in self.__dataclass_fields__]
        if not all(math.isfinite(v) for v in vals):
            raise LipmError('LipmParams must be finite')
        if self.com_height_m <= 0 or self.gravity_mps2 <= 0:
            raise LipmError('com_height_m and gravity_mps2 must be > 0')
        if not 0 < self.min_lateral_y0_m < self.lateral_y0_m:
            raise LipmError('need 0 < min_lateral_y0_m < lateral_y0_m')
        if self.foot_separation_m <= 2 * self.lateral_y0_m:
            raise LipmError('foot_separation_m must exceed 2 * lateral_y0_m (eq. 8.7 domain)')
        if not self.origin_x_min_m <= 0 <= self.origin_x_max_m:
            raise LipmError('origin x range must contain 0')
        if not self.step_x_min_m <= 0 <= self.step_x_max_m:
            raise LipmError('step x range must contain 0')

    @property
    def k(self) -> float:
        """Pendulum constant k = sqrt(g / z_c) [1/s]."""
        return math.sqrt(self.gravity_mps2 / self.com_height_m)

    @property
    def nominal_half_phase_s(self) -> float:
        """Half phase t_e [s] of symmetric walking: cosh(k t_e) = D / (2 |y0|) (eq. 8.7 with
        y0 = -y0_bar, a = -D)."""
        return math.acosh(self.foot_separation_m / (2 * self.lateral_y0_m)) / self.k

    @property
    def nominal_phase_s(self) -> float:
        """Nominal single-support phase duration t_e - t_b [s]."""
        return 2 * self.nominal_half_phase_s



@dataclass(frozen=True)
class ComState:
    """CoM ground projection and velocity in a support-foot ground frame [m, m/s]."""

    x: float
    y: float
    vx: float
    vy: float

    def is_finite(self) -> bool:
        """All four components finite."""
        return all(math.isfinite(v) for v in (self.x, self.y, self.vx, self.vy))

    def is_plausible(self) -> bool:
        """Finite, positions within +-5 m and speeds within +-50 m/s of the support foot."""
        return (self.is_finite() and abs(self.x) <= MAX_POSITION_M and abs(self.y) <= MAX_POSITION_M
                and abs(self.vx) <= MAX_SPEED_MPS and abs(self.vy) <= MAX_SPEED_MPS)


@dataclass(frozen=True)
class Step:
    """Pose of the next support sole in the current support-foot frame [m, m, rad]."""

    x: float
    y: float
    theta: float


@dataclass(frozen=True)
class StepCommand:
    """Commanded walking velocity (REP-103 body frame) [m/s, m/s, rad/s]."""

    vx: float = 0.0
    vy: float = 0.0
    wz: float = 0.0


@dataclass(frozen=True)
class SwitchTimes:
    """Solution of eq. 8.7/8.8: ``t_e`` of this phase, ``t_b`` of the next one [s]."""

    t_e: float
    next_t_b: float
    acosh_arg: float
    status: Status


@dataclass(frozen=True)
class XPlan:
    """Solution of eq. 5.15 (or of the 8.4 alternative) for the x pendulum [m, m/s].

    ``origin`` = r_x, ``x0, xd0`` = x state rel. origin at the reversal time 0, ``step`` = s_x,
    ``next_x0, next_xd0`` = the next phase's x state rel. its origin at its time 0.
    """

    origin: float
    x0: float
    xd0: float
    step: float
    next_x0: float
    next_xd0: float
    status: Status


@dataclass(frozen=True)
class PendulumPhase:
    """One single-support pendulum phase plus the planned next phase (needed by eq. 8.22).

    ``origin`` and ``next_origin`` are each in their own support-foot frame; ``t`` is the model
    time of the latest update (not wall time: the adaptive update may move it, 5.3.2).
    """

    side: Side
    origin: tuple[float, float]
    x0: float
    xd0: float
    y0: float
    t: float
    t_b: float
    t_e: float
    step: Step
    next_origin: tuple[float, float]
    next_x0: float
    next_xd0: float
    next_y0: float
    next_t_b: float
    status: Status = Status.OK

    @property
    def remaining_s(self) -> float:
        """Model time until the support switch, >= 0 [s]."""
        return max(self.t_e - self.t, 0.0)
