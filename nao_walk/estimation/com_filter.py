"""CoM Kalman filter per axis (thesis 8.2 'Messung des Schwerpunktes', eq. 8.10-8.15).

State ``mu = [x, x']`` [m, m/s] of the CoM ground projection in the support-foot ground frame
(origin below the support ankle, x forward, y left); measurement: the projected CoM position
(eq. 8.9). One cycle with time step ``dt`` [s]::

    prior   mu'  = [x_e, x'_e]          x_e = r + x(t_i)   (model prediction, eq. 8.10)
            P'   = A P A^T + Q           (8.12)
    gain    K    = P' C^T (C P' C^T + R)^-1,  C = [1 0]     (8.13)
    update  mu   = mu' + K (x_m - x_e)   (8.11, 8.14)
            P    = P' - K C P'           (8.15)

The thesis takes the prior mean from the pendulum model, which is re-fitted to the filtered
state every cycle, so the model prediction equals the exact LIPM flow of the previous filtered
state about the current origin ``r`` (``x'' = k^2 (x - r)``): that is ``model='lipm'``
(default). ``model='cv'`` uses constant velocity. The covariance is propagated with the LIPM
transition (``covariance='lipm'``, default) or with the thesis' ``A = [[1, dt], [0, 1]]``
(``covariance='cv'``). ``Q = diag(q_pos, q_vel) * dt / 0.01`` (values per 10 ms cycle).
A caller may instead pass an external model prior (``prior=(x_e, x'_e)``) as in eq. 8.10.

Beyond the thesis, optional third state ``b`` [m] (``q_offset_m2 > 0``): the offset of the
pendulum's effective origin from the planned one, ``x'' = k^2 (x - r - b)``, a random walk
with variance ``q_offset_m2`` per 10 ms. Why: the real robot's ZMP is not where the plan puts
the origin (swing-leg and torso angular momentum, feet that roll), so the pure LIPM prior
pulls a constant acceleration error into the velocity. Measured in the in-process loop walking
-0.1 m/s backward: the projected CoM moved -0.010 m per 0.25 s phase (truth -0.010) while the
2-state filter's velocity read -0.11 m/s; the planner and the speed PI then saw the command as
met. With ``b`` estimated, a constant origin error leaves no steady velocity bias. ``b`` is
kept across support switches: x as is, y as ``lateral_offset`` says
(:meth:`ComFilter._carry_lateral_offset`).

Thesis gap found here: the thesis predicts the mean with the (unstable, rate k) pendulum but the
covariance with the constant-velocity ``A``; P then under-states the growth of the estimation
error, the gain is too small, and the error mode ``e^{k t}`` is not stabilised for small Q. In
the ideal-LIPM closed loop (test_gait) the ``cv`` covariance diverged with Q small enough to
filter 3-5 mm noise, the consistent ``lipm`` covariance did not.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nao_walk.lipm.phase import ComState, Side, Step, to_next_frame
from nao_walk.estimation.odometry import planar_step
from nao_walk.estimation.support_foot import SupportFootDetector, SupportParams
from nao_walk.estimation.tilt_filter import TiltFilter, TiltFilterParams, ground_rotation, project_com
from nao_walk.description.params import config_defaults


Q_REFERENCE_DT_S = 0.01   # the q_* values of config/walk.yaml are variances per 10 ms


class ComFilterError(ValueError):
    """Invalid filter configuration."""


@dataclass(frozen=True)
@config_defaults('walk', 'com_filter')
class ComFilterParams:
    """Noise and model settings (``config/walk.yaml`` section ``com_filter``)."""

    q_pos_m2: float  # process noise on position per 10 ms [m^2]
    q_vel_m2ps2: float  # process noise on velocity per 10 ms [m^2/s^2]
    r_pos_m2: float  # measurement noise (5 mm std) [m^2]
    init_pos_var_m2: float
    init_vel_var_m2ps2: float
    com_height_m: float
    gravity_mps2: float
    model: str  # 'lipm' | 'cv'
    covariance: str  # 'lipm' (consistent) | 'cv' (thesis A)
    q_offset_m2: float  # origin-offset state b: random walk per 10 ms [m^2]; 0 = off
    init_offset_var_m2: float  # initial variance of b [m^2] (used when q_offset_m2 > 0)
    lateral_offset: str  # b_y at a support switch: 'mirror_mean' | 'mirror' | 'reset'

    def __post_init__(self) -> None:
        nums = (self.q_pos_m2, self.q_vel_m2ps2, self.r_pos_m2, self.init_pos_var_m2,
                self.init_vel_var_m2ps2, self.com_height_m, self.gravity_mps2,
                self.q_offset_m2, self.init_offset_var_m2)
        if not all(math.isfinite(v) for v in nums) or min(nums) < 0 or self.r_pos_m2 <= 0:
            raise ComFilterError('noise values must be finite, >= 0 (R > 0)')
        if self.com_height_m <= 0 or self.gravity_mps2 <= 0:
            raise ComFilterError('com_height_m and gravity_mps2 must be > 0')
        if self.model not in ('lipm', 'cv') or self.covariance not in ('lipm', 'cv'):
            raise ComFilterError("model / covariance must be 'lipm' or 'cv'")
        if self.lateral_offset not in ('mirror_mean', 'mirror', 'reset'):
            raise ComFilterError("lateral_offset must be 'mirror_mean', 'mirror' or 'reset'")

    @property
    def k(self) -> float:
        return math.sqrt(self.gravity_mps2 / self.com_height_m)

    @property
    def estimates_offset(self) -> bool:
        """True when the origin-offset state ``b`` is on (``q_offset_m2 > 0``)."""
        return self.q_offset_m2 > 0.0



def lipm_transition(k: float, dt: float) -> NDArray[np.float64]:
    """Transition of ``[x - r, x']`` over ``dt``: ``[[cosh, sinh/k], [k sinh, cosh]]``."""
    c, s = math.cosh(k * dt), math.sinh(k * dt)
    return np.array([[c, s / k], [k * s, c]])


class ComKalman1D:
    """Position/velocity Kalman filter of one axis (eq. 8.10-8.15), with the optional
    origin-offset state ``b`` (module docstring): ``mu = [x, x']`` or ``[x, x', b]``."""

    def __init__(self, params: ComFilterParams, x: float = 0.0, v: float = 0.0) -> None:
        self.params = params
        if params.estimates_offset:
            self.mu = np.array([x, v, 0.0], dtype=float)
            self.P = np.diag([params.init_pos_var_m2, params.init_vel_var_m2ps2,
                              params.init_offset_var_m2])
        else:
            self.mu = np.array([x, v], dtype=float)
            self.P = np.diag([params.init_pos_var_m2, params.init_vel_var_m2ps2])
        q = [params.q_pos_m2, params.q_vel_m2ps2, params.q_offset_m2][:self.mu.size]
        self._q = np.diag(q)                 # process noise per Q_REFERENCE_DT_S
        self.last_innovation = 0.0

    def reset(self, x: float, v: float = 0.0) -> None:
        """Restart at ``(x, v)`` with the initial covariance."""
        self.__init__(self.params, x, v)

    def shift(self, offset: float) -> None:
        """Re-origin: position minus ``offset`` (new frame), covariance unchanged."""
        self.mu[0] -= offset

    def predict(self, dt: float, origin: float = 0.0,
                prior: tuple[float, float] | None = None) -> None:
        """Prior mean (LIPM flow about ``origin + b``, CV, or an external model prior) and P'.

        With the offset state, the LIPM transition of ``[x, x', b]`` is
        ``[[c, s/k, 1-c], [k s, c, -k s], [0, 0, 1]]`` (``c = cosh k dt``, ``s = sinh k dt``);
        ``b`` is held under the CV and external priors (no pendulum there)."""
        if not (math.isfinite(dt) and dt > 0):
            return
        p = self.params
        k = p.k
        lip = lipm_transition(k, dt).tolist()
        c, s_k, k_s = lip[0][0], lip[0][1], lip[1][0]       # cosh, sinh / k, k sinh (k dt)
        n = self.mu.size
        b = float(self.mu[2]) if n == 3 else 0.0
        x, v = float(self.mu[0]), float(self.mu[1])
        external = prior is not None and all(math.isfinite(u) for u in prior)
        pendulum = not external and p.model == 'lipm' and math.isfinite(origin)
        if external:
            self.mu[:2] = prior
        elif pendulum:
            rel = x - origin - b
            self.mu[:2] = (c * rel + s_k * v + origin + b, k_s * rel + c * v)
        else:
            self.mu[:2] = (x + dt * v, v)
        if p.covariance == 'lipm':
            a2 = lip
        else:
            a2 = [[1.0, dt], [0.0, 1.0]]
        if n == 3:
            e0, e1 = (1.0 - c, -k_s) if pendulum else (0.0, 0.0)
            a = np.array([[a2[0][0], a2[0][1], e0], [a2[1][0], a2[1][1], e1], [0.0, 0.0, 1.0]])
        else:
            a = np.array(a2)
        self.P = a @ self.P @ a.T + self._q * (dt / Q_REFERENCE_DT_S)

    def update(self, measured: float) -> bool:
        """Measurement update with a projected CoM position [m]; False if not finite.

        ``C = [1, 0(, 0)]``, so ``P C^T`` is the first column of ``P`` and ``K C P`` the outer
        product of the gain with the first row."""
        if not math.isfinite(measured):
            return False
        s = float(self.P[0, 0]) + self.params.r_pos_m2
        gain = self.P[:, 0] / s
        self.last_innovation = measured - float(self.mu[0])
        self.mu = self.mu + gain * self.last_innovation
        self.P = self.P - np.outer(gain, self.P[0])
        self.P = 0.5 * (self.P + self.P.T)
        return True

    @property
    def x(self) -> float:
        return float(self.mu[0])

    @property
    def v(self) -> float:
        return float(self.mu[1])

    @property
    def offset(self) -> float:
        """Estimated origin offset ``b`` [m] (0 when the state is off)."""
        return float(self.mu[2]) if self.mu.size == 3 else 0.0


class ComFilter:
    """Both ground axes; positions in the support-foot ground frame of the current support."""

    def __init__(self, params: ComFilterParams | None = None) -> None:
        self.params = params or ComFilterParams()
        self.fx = ComKalman1D(self.params)
        self.fy = ComKalman1D(self.params)
        self.initialised = False

    def reset(self, state: ComState) -> None:
        self.fx.reset(state.x, state.vx)
        self.fy.reset(state.y, state.vy)
        self.initialised = state.is_finite()

    def step(self, measured_xy: tuple[float, float], dt: float,
             origin_xy: tuple[float, float] | None = (0.0, 0.0)) -> ComState:
        """One cycle; the first finite measurement initialises the filter at rest.

        Non-finite measurements skip the update (prediction only); ``dt <= 0`` or NaN skips
        the prediction. ``origin_xy`` is the current pendulum origin (LIPM prediction);
        ``None`` (double support: no pendulum) predicts with constant velocity.
        """
        mx, my = (float(v) for v in measured_xy)
        if not self.initialised:
            if math.isfinite(mx) and math.isfinite(my):
                self.reset(ComState(mx, my, 0.0, 0.0))
            return self.state
        if origin_xy is None:
            for f in (self.fx, self.fy):
                f.predict(dt, prior=(f.x + dt * f.v, f.v))
        else:
            self.fx.predict(dt, origin_xy[0])
            self.fy.predict(dt, origin_xy[1])
        self.fx.update(mx)
        self.fy.update(my)
        return self.state

    def reframe(self, step: Step) -> None:
        """Support switch: express the state in the new support frame (``step`` = pose of the
        new support sole in the old frame). Means are rotated exactly; the per-axis
        covariances are kept (they are equal per axis for equal Q/R, so rotation-invariant)."""
        new = to_next_frame(step, self.state)
        self.fx.mu[:2] = (new.x, new.vx)
        self.fy.mu[:2] = (new.y, new.vy)
        if self.fy.mu.size == 3:
            self._carry_lateral_offset()

    def _carry_lateral_offset(self) -> None:
        """The lateral offset at a support switch (``ComFilterParams.lateral_offset``).

        The inward/outward error of the origin points to the same side of the body on either
        foot, so in the new support frame ``b_y`` changes sign. 'mirror' flips the mean and its
        covariances with y and y' (the consistent transform); 'mirror_mean' flips the mean only;
        'reset' starts each phase at ``b_y = 0``. Why the default is 'mirror_mean' (in-process
        loop, shipped walk): with 'mirror' ``b_y`` learns that the real lateral ZMP lies about
        2.5 cm inward of the planned origin (1e-7 per 10 ms: within 5 s; 1e-10: 1.2 cm after
        57 s and still growing), but the lateral planner (eq. 8.7 timing) does not use ``b``,
        and the walk fell on every case at 1e-7 (0.2 m/s at 12-18 s, sideways at 5-7 s).
        'mirror_mean' keeps ``b_y`` within about +-4 mm over 60 s: an approximation that
        measured best (30 s, seeds 0-2: in place <= 0.006 m/s, 0.25 m/s on 3 of 3 seeds, where
        2-state lateral filtering drifted 0.015 m/s and fell at 0.25 on 3 of 3)."""
        f = self.fy
        mode = self.params.lateral_offset
        if mode == 'reset':
            f.mu[2] = 0.0
            return
        flip = np.diag([1.0, 1.0, -1.0])
        f.mu = flip @ f.mu
        if mode == 'mirror':
            f.P = flip @ f.P @ flip

    @property
    def state(self) -> ComState:
        return ComState(self.fx.x, self.fy.x, self.fx.v, self.fy.v)


# --- estimation pipeline (thesis 8.2 'Messung des Schwerpunktes') ---------------------------

@dataclass(frozen=True)
class ComEstimate:
    """Output of :class:`ComEstimator` for one cycle (frames: support-foot ground frame)."""

    support: Side
    contact: str                      # support_foot.Contact value
    state: ComState                   # filtered CoM projection and velocity [m, m/s]
    measured_xy: tuple[float, float]  # projected, unfiltered CoM (eq. 8.9) [m]
    com_height_m: float               # CoM above the support sole [m]
    roll: float                       # filtered torso roll / pitch w.r.t. the ground [rad]
    pitch: float
    switched: bool                    # support foot changed in this cycle
    step: Step | None                 # measured new-sole pose in the old sole frame


class ComEstimator:
    """Support foot (FSR + gait phase), torso tilt Kalman, projection (eq. 8.9) and the CoM
    Kalman filter in one per-cycle call. Kinematics stay with the caller: pass the CoM and both
    sole transforms in torso (``base_link``) coordinates from forward kinematics.

    Per cycle: support <- FSRs; FK tilt = rpy of ``R_sole_torso = R_torso_sole^T`` (support sole
    assumed flat); tilt filter (gyro as input); ``R_ground_torso = Rz(yaw_fk) Ry(pitch) Rx(roll)``;
    ``p = R_ground_torso (c - s)`` (:func:`tilt_filter.project_com`); on a support change the
    filter is re-framed by the *measured* step (:func:`odometry.planar_step`); then
    :meth:`ComFilter.step` with the pendulum origin (``None`` in double support).
    """

    def __init__(self, filter_params: ComFilterParams | None = None,
                 tilt_params: TiltFilterParams | None = None,
                 support_params: SupportParams | None = None,
                 fsr_positions: ArrayLike | None = None) -> None:
        self.filter = ComFilter(filter_params)
        self.tilt = TiltFilter(tilt_params)
        self.support = SupportFootDetector(support_params, fsr_positions)
        self.frame_side: Side | None = None

    def update(self, dt: float, com_in_torso: ArrayLike, T_torso_lsole: ArrayLike,
               T_torso_rsole: ArrayLike, gyro: ArrayLike, fsr: ArrayLike,
               gait_side: Side | None = None, origin_xy: tuple[float, float] | None = None,
               accel: ArrayLike | None = None, frame: str = 'fsr') -> ComEstimate:
        """One cycle. ``com_in_torso`` (3,) [m], sole transforms 4x4 in torso coordinates,
        ``gyro`` (3,) [rad/s], ``fsr`` (8,) [N] in :data:`nao_walk.description.names.FSR_NAMES` order,
        ``gait_side`` = the walking engine's support side, ``origin_xy`` = the pendulum origin
        (None in double support). NaN/inf in any input skips that correction, never raises.

        ``frame`` chooses the support foot whose ground frame the estimate is expressed in:
        'fsr' (the FSR detector's hysteresis winner) or 'gait' (``gait_side``, so estimate,
        pendulum origin and walking engine always share one frame; the FSR support is still
        reported in ``contact``)."""
        sup = self.support.update(fsr, gait_side)
        side = gait_side if frame == 'gait' and gait_side is not None else sup.support
        prev = self.frame_side if self.frame_side is not None else side
        self.frame_side = side
        T_l = np.asarray(T_torso_lsole, float)
        T_r = np.asarray(T_torso_rsole, float)
        if T_l.shape != (4, 4) or T_r.shape != (4, 4):
            T_l = T_r = np.full((4, 4), np.nan)
        T_sup = T_l if side == Side.LEFT else T_r
        step = None
        if side != prev:
            step = planar_step(T_l if prev == Side.LEFT else T_r, T_sup)
            if all(math.isfinite(v) for v in (step.x, step.y, step.theta)) and self.filter.initialised:
                self.filter.reframe(step)
        fk = [float('nan'), float('nan')]
        yaw = 0.0
        if np.all(np.isfinite(T_sup)):
            r_st = T_sup[:3, :3].T                # torso orientation in the sole frame
            fk = [math.atan2(r_st[2, 1], r_st[2, 2]),
                  math.atan2(-r_st[2, 0], math.hypot(r_st[0, 0], r_st[1, 0]))]
            yaw = math.atan2(r_st[1, 0], r_st[0, 0])
        roll, pitch = self.tilt.step(gyro, fk, dt, accel)
        com = np.asarray(com_in_torso, float).ravel()
        if com.size == 3 and np.all(np.isfinite(T_sup)):
            p = project_com(com, ground_rotation(roll, pitch, yaw), T_sup[:3, 3])
        else:
            p = np.full(3, np.nan)
        state = self.filter.step((float(p[0]), float(p[1])), dt, origin_xy)
        return ComEstimate(side, sup.contact.value, state, (float(p[0]), float(p[1])),
                           float(p[2]), roll, pitch, side != prev, step)
