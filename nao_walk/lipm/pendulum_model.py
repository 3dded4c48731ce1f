"""The NAO's 3D-LIPM as a running model: one pendulum phase after the other (thesis 8.2).

:class:`PendulumModel` owns the pendulum state the ``lipm_model`` node runs: support side,
current phase (:class:`nao_walk.lipm.phase.PendulumPhase`), the support switch at ``t_e`` and the
final (stopping) phase. Every cycle :meth:`PendulumModel.update` takes

- the estimator's filtered CoM state (support-foot ground frame of ``com_side``) and
- the walking engine's :class:`GaitCommand` (mode, ramped velocity command, pose of the other
  sole),

re-plans the phase from the measurement (eq. 8.16-8.21 for y, eq. 5.15 for x, or the 8.4
alternative), switches support when the model time reaches ``t_e`` and returns a
:class:`PendulumOutput`: the CoM target ``dead_time_s`` ahead (eq. 8.22, across a switch with
the next phase's parameters), the model velocity now, times, planned step and origin.

Modes: ``IDLE`` (no phase: standing, starting, fallen), ``WALK`` (a phase is begun on the
command's ``support`` side if none runs), ``STOP`` (keep walking; once the command has ramped to
zero and the planned step is short, plan a last phase whose successor reverses on the midline;
in that last phase the step is the other sole's current pose, i.e. that foot stays down, and
at its lateral reversal ``t = 0`` the output says ``stood`` and the model goes idle).

Cadence (option ``cadence_ratio_max``, beyond the thesis): the thesis plans ``s_x = v_x T`` and
``theta = 2 w_z T`` with the nominal phase ``T``, but the lateral pendulum of the real robot, not
the clock, sets when support switches, so the phases run longer or shorter than ``T`` and the
mean speed misses the command by their ratio. The model scales ``v_x`` and ``w_z`` of the
command by ``r = mean(last two phase durations) / T``, bounded to ``[1 / r_max, r_max]``, before
it plans the step (side steps already follow the lateral pendulum's timing,
:func:`nao_walk.lipm.phase.side_step_extra`). ``r_max = 1`` is the thesis.

Without a measurement (``com`` None or implausible) the model runs open loop: its own state
at ``t + dt`` is the measurement, and the output is flagged ``measured = False``.

Load switch (option ``switch_on_load``, beyond the thesis): with a :class:`FootLoad` of the
swing foot (weighted FSR share, force) the switch follows the measured load transfer instead
of the clock: once the new foot carries ``load_share_min`` of the weight (and
``load_force_min_n``) after ``min_phase_fraction`` of the planned phase, support switches at
once; at ``t_e`` without that load the phase runs on (``overtime_s`` grows, the engine pushes
the swing sole down) for at most ``max_overtime_s``. The completed step is then the swing
sole's commanded pose, and the next phase starts from the measured CoM in the new foot's frame
(the adaptive update absorbs the difference). Without a load (None: the node graph does not
carry it yet) the clock switch stays.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from enum import IntEnum

from nao_walk.lipm import phase as lipm
from nao_walk.lipm.phase import ComState, LipmParams, PendulumPhase, Side, Status, Step, StepCommand
from nao_walk.description.params import config_defaults
from nao_walk.description.names import DCM_CYCLE_S


class PendulumModelError(ValueError):
    """Invalid model configuration."""


class GaitMode(IntEnum):
    IDLE = 0
    WALK = 1
    STOP = 2


@dataclass(frozen=True)
@config_defaults('walk', 'lipm_model')
class PendulumModelParams:
    """Model options (``config/walk.yaml`` section ``lipm_model``)."""

    # |x_0,y| = lipm.lateral_y0_m + gain * |v_x| [m] (faster cadence when walking faster),
    # at most lateral_y0_max_m
    lateral_y0_gain_s: float
    lateral_y0_max_m: float
    # the phase duration as a parameter: > 0 sets |x_0,y| from the wanted phase (eq. 8.7 for
    # symmetric steps) instead of the lateral_y0 rule; it shortens with speed down to the bound
    phase_duration_s: float
    phase_shorten_s_per_mps: float  # phase_duration_s - this * |v_x| [s per m/s]
    phase_duration_min_s: float  # no rule makes the nominal phase shorter than this [s]
    final_step_max_m: float  # stop only once the planned |s_x| is below this
    final_timeout_phases: float  # final phase longer than this x nominal: stand anyway
    alternative_x: bool  # thesis 8.4 x update instead of eq. 5.15
    alternative_window: int  # samples of its least-squares fit (2 = thesis two-point)
    alternative_speed_gain: float  # 0 = thesis step (speed only via torso tilt)
    open_loop_after_s: float  # lipm_model node: CoM state silent this long -> open loop
    cadence_ratio_max: float  # step and turn follow the measured phase durations, ratio bound; 1 = off
    # support switch on measured load transfer (instead of at the model time t_e)
    switch_on_load: bool
    load_share_min: float      # weighted FSR share the new support foot must carry
    load_force_min_n: float    # and this much force [N]
    min_phase_fraction: float  # no load switch before this fraction of the planned phase
    max_overtime_s: float      # past t_e without load transfer this long: switch anyway

    def __post_init__(self) -> None:
        for name in ('lateral_y0_gain_s', 'lateral_y0_max_m', 'phase_duration_s',
                     'phase_shorten_s_per_mps', 'phase_duration_min_s', 'final_step_max_m',
                     'final_timeout_phases', 'alternative_speed_gain', 'open_loop_after_s',
                     'load_share_min', 'load_force_min_n', 'min_phase_fraction',
                     'max_overtime_s'):
            val = getattr(self, name)
            if not math.isfinite(val) or val < 0:
                raise PendulumModelError(f'{name} must be finite and >= 0')
        if self.alternative_window < 2:
            raise PendulumModelError('alternative_window must be >= 2')
        if not (math.isfinite(self.cadence_ratio_max) and self.cadence_ratio_max >= 1.0):
            raise PendulumModelError('cadence_ratio_max must be finite and >= 1')


@dataclass(frozen=True)
class FootLoad:
    """Measured load of the swing foot (the next support): ``share`` = its weighted part of
    both feet's FSR force (0..1), ``force_n`` [N] its total force."""

    share: float
    force_n: float


@dataclass(frozen=True)
class GaitCommand:
    """What the walking engine asks of the model (topic /walk/gait_command).

    ``command``: ramped velocity command [m/s, m/s, rad/s]; ``support``: the engine's support
    side (the model's side while idle, the first phase's side when a walk begins); ``other_sole``: pose (x, y, yaw) of the non-support
    sole in the support-foot ground frame [m, m, rad] (transforms a CoM state given in that
    sole's frame); ``final_allowed``: the engine's command has ramped to zero; ``stamp_ns``:
    the sensor cycle the engine answered with this command [ns].
    """

    mode: GaitMode = GaitMode.IDLE
    command: StepCommand = StepCommand()
    support: Side = Side.LEFT
    other_sole: Step = Step(0.0, -0.1, 0.0)
    final_allowed: bool = False
    stamp_ns: int = 0


@dataclass(frozen=True)
class PendulumOutput:
    """Model state after one cycle; positions in the ground frame of ``side`` [m, m/s, s].

    Everything but ``phase`` travels on /walk/lipm (:class:`nao_walk.interfaces.records.LipmRecord`).
    ``active``: a phase runs (False while idle); ``phase_time``, ``t_b``, ``t_e``: model times;
    ``step``: planned next footstep; ``origin``: pendulum origin (x, y); ``prediction``: model
    CoM ``dead_time_s`` ahead (the CoM target); ``model_now``: model CoM now (its velocity is
    the one of thesis Fig. 8.10); ``measured``: the CoM state the update used (in the frame of
    the phase before a switch of this cycle; the model's own state in open loop, then
    ``closed_loop`` is False); ``elapsed_s``: node time since the phase began;
    ``switched``/``last_step``: a support switch happened, ``last_step`` being the completed
    step; ``final_phase``: this is the last phase (swing foot stays down); ``stood``: the final
    phase ended and the model went idle; ``phase``: the full phase (in process only).
    """

    t: float
    side: Side
    active: bool
    phase_time: float
    t_b: float
    t_e: float
    step: Step
    origin: tuple[float, float]
    status: Status
    prediction: ComState
    model_now: ComState
    measured: ComState
    elapsed_s: float
    closed_loop: bool = True
    switched: bool = False
    last_step: Step | None = None
    final_phase: bool = False
    stood: bool = False
    overtime_s: float = 0.0
    swing_contact: bool = False
    phase: PendulumPhase | None = None

    @property
    def remaining_s(self) -> float:
        """Model time until the support switch, >= 0 [s]."""
        return max(self.t_e - self.phase_time, 0.0)


def inverse_step(step: Step) -> Step:
    """Pose of the current sole seen from the sole at ``step`` (planar inverse)."""
    c, s = math.cos(step.theta), math.sin(step.theta)
    return Step(-(c * step.x + s * step.y), -(-s * step.x + c * step.y), -step.theta)


class PendulumModel:
    """Phase sequence of the 3D-LIPM (see the module docstring)."""

    def __init__(self, params: LipmParams | None = None,
                 options: PendulumModelParams | None = None) -> None:
        self.lp = params or LipmParams()
        self.opt = options or PendulumModelParams()
        self._plan_params: tuple[float, LipmParams] | None = None
        self._alt = lipm.AlternativeXEstimator(self.opt.alternative_window)
        self.reset()

    def reset(self, side: Side = Side.LEFT) -> None:
        self.side = side
        self.phase: PendulumPhase | None = None
        self.elapsed = 0.0
        self.final_next = False
        self.final_phase = False
        self.overtime = 0.0
        self._t_prev: float | None = None
        self.phase_durations: tuple[float, ...] = ()   # the last two completed phases [s]

    # --- per cycle ------------------------------------------------------------------------
    def update(self, t: float, com: ComState | None, com_side: Side | None,
               command: GaitCommand, load: FootLoad | None = None) -> PendulumOutput:
        """One cycle at node time ``t`` [s] (see the module docstring)."""
        dt = 0.0 if self._t_prev is None or not math.isfinite(t) \
            else min(max(t - self._t_prev, 0.0), 0.1)
        self._t_prev = t if math.isfinite(t) else self._t_prev
        if command.mode == GaitMode.IDLE:
            self.reset(command.support)
            self._t_prev = t if math.isfinite(t) else None
            return self._idle(t, self._measurement(com, com_side, command))
        if self.phase is None:
            if command.mode != GaitMode.WALK:
                return self._idle(t, self._measurement(com, com_side, command))
            self.side = command.support
            meas = self._measurement(com, com_side, command)
            start = meas if meas is not None else ComState(
                0.0, lipm.origin_y(self.lp, self.side) - float(self.side) * self.lp.lateral_y0_m,
                0.0, 0.0)
            self._begin_phase(start, command.command, None)
            dt = 0.0
        else:
            meas = self._measurement(com, com_side, command)
        return self._walk(t, dt, meas, command, load)

    def _idle(self, t: float, meas: ComState | None) -> PendulumOutput:
        rest = ComState(0.0, 0.0, 0.0, 0.0)
        return PendulumOutput(t=t, side=self.side, active=False, phase_time=0.0, t_b=0.0,
                              t_e=0.0, step=Step(0.0, 0.0, 0.0), origin=(0.0, 0.0),
                              status=Status.OK, prediction=rest, model_now=rest,
                              measured=meas if meas is not None else rest, elapsed_s=0.0,
                              closed_loop=meas is not None)

    def phase_duration(self, vx: float) -> float:
        """Nominal phase duration [s] for a forward command ``vx`` [m/s]:
        ``max(phase_duration_s - phase_shorten_s_per_mps |vx|, phase_duration_min_s)``
        (NaN when ``phase_duration_s`` is 0: the lateral_y0 rule sets the phase)."""
        o = self.opt
        if o.phase_duration_s <= 0:
            return math.nan
        return max(o.phase_duration_s - o.phase_shorten_s_per_mps * abs(vx),
                   o.phase_duration_min_s)

    def lateral_y0_for_phase(self, phase_s: float) -> float:
        """|x_0,y| [m] whose symmetric phase (eq. 8.7 with y0 = -y0_bar, a = -D) lasts
        ``phase_s`` [s]: ``|y0| = D / (2 cosh(k T / 2))``."""
        return self.lp.foot_separation_m / (2.0 * math.cosh(self.lp.k * 0.5 * phase_s))

    def planning_params(self, cmd: StepCommand) -> LipmParams:
        """Pendulum parameters for a command: the lateral amplitude from the phase duration
        (or, with ``phase_duration_s`` 0, growing with speed), never giving a nominal phase
        shorter than ``phase_duration_min_s``."""
        phase = self.phase_duration(cmd.vx)
        if math.isfinite(phase):
            y0 = self.lateral_y0_for_phase(phase)
        else:
            y0 = min(self.lp.lateral_y0_m + self.opt.lateral_y0_gain_s * abs(cmd.vx),
                     max(self.opt.lateral_y0_max_m, self.lp.lateral_y0_m))
        if self.opt.phase_duration_min_s > 0:
            y0 = min(y0, self.lateral_y0_for_phase(self.opt.phase_duration_min_s))
        y0 = max(y0, 1.001 * self.lp.min_lateral_y0_m)
        if y0 == self.lp.lateral_y0_m:
            return self.lp
        key = round(y0, 5)
        if self._plan_params is None or self._plan_params[0] != key:
            self._plan_params = (key, replace(self.lp, lateral_y0_m=key))
        return self._plan_params[1]

    def _measurement(self, com: ComState | None, com_side: Side | None,
                     command: GaitCommand) -> ComState | None:
        """CoM in the model's support frame. A state given in the other sole's ground frame
        (estimator one cycle behind a switch) is transformed with that sole's pose ``P``:
        ``p = P_xy + R(P_yaw) p_other``."""
        if com is None or not isinstance(com, ComState) or not com.is_plausible():
            return None
        if com_side is None or com_side == self.side:
            return com
        return lipm.to_next_frame(inverse_step(command.other_sole), com)

    def cadence_ratio(self, params: LipmParams) -> float:
        """``r`` of the module docstring: mean of the last two phase durations over the nominal
        phase of ``params``, bounded by ``cadence_ratio_max`` (1 before two phases ended)."""
        r_max = self.opt.cadence_ratio_max
        if r_max <= 1.0 or len(self.phase_durations) < 2:
            return 1.0
        r = sum(self.phase_durations) / (len(self.phase_durations) * params.nominal_phase_s)
        return min(max(r, 1.0 / r_max), r_max) if math.isfinite(r) else 1.0

    def _replan(self, com: ComState, cmd: StepCommand, step_override: Step | None,
                previous: PendulumPhase | None) -> PendulumPhase:
        params = self.planning_params(cmd)
        r = self.cadence_ratio(params)
        if r != 1.0:
            cmd = StepCommand(cmd.vx * r, cmd.vy, cmd.wz * r)
        return lipm.update_from_measurement(
            params, self.side, com, cmd, previous,
            final=self.final_next or self.final_phase, step_override=step_override,
            x_fit=self._x_fit(com), alt_speed_gain=self.opt.alternative_speed_gain)

    def _begin_phase(self, com: ComState, cmd: StepCommand, step_override: Step | None) -> None:
        self.elapsed = 0.0
        self.phase = self._replan(com, cmd, step_override, None)

    def _x_fit(self, com: ComState) -> tuple[float, float] | None:
        """(x0, x0') for the 8.4 alternative, None when it is off or not yet fitted."""
        if not self.opt.alternative_x or self._t_prev is None:
            return None
        k = self.lp.k
        _, t_model, _ = lipm.fit_y(com.y - lipm.origin_y(self.lp, self.side), com.vy, k,
                                   self.side, self.lp.min_lateral_y0_m)
        fit = self._alt.fit(self._t_prev, t_model, k)
        return fit if all(math.isfinite(v) for v in fit) else None

    def _switch_now(self, ph: PendulumPhase, dt: float, load: FootLoad | None) -> tuple[bool, bool]:
        """(switch, by_load): at the model time t_e, or -- with ``switch_on_load`` -- once the
        new foot carries the weight after the minimum phase, waiting past t_e at most
        ``max_overtime_s``."""
        due = ph.t_e - ph.t <= 0.5 * max(dt, DCM_CYCLE_S) or bool(ph.status & Status.SWITCH_NOW)
        o = self.opt
        if not o.switch_on_load or load is None:
            return due, False
        loaded = (math.isfinite(load.share) and load.share >= o.load_share_min
                  and load.force_n >= o.load_force_min_n)
        planned = self.elapsed + max(ph.t_e - ph.t, 0.0)
        if loaded and self.elapsed >= o.min_phase_fraction * planned:
            return True, True
        self.overtime = self.overtime + dt if due else 0.0
        return due and self.overtime >= o.max_overtime_s, False

    def _walk(self, t: float, dt: float, meas: ComState | None,
              command: GaitCommand, load: FootLoad | None = None) -> PendulumOutput:
        ph = self.phase
        k = self.lp.k
        self.elapsed += dt
        used = meas if meas is not None else lipm.com_at(ph, ph.t + dt, k)  # open loop
        if (command.mode == GaitMode.STOP and command.final_allowed and not self.final_phase
                and abs(ph.step.x) < self.opt.final_step_max_m):
            self.final_next = True
        if self.opt.alternative_x and self._t_prev is not None:
            self._alt.add(self._t_prev, used.x)
        override = command.other_sole if self.final_phase else None
        ph = self._replan(used, command.command, override, ph)
        self.phase = ph
        if self.final_phase and self.elapsed > self.opt.final_timeout_phases * self.lp.nominal_phase_s:
            ph = replace(ph, t=0.0)  # CoM held off the midline: stand anyway
        if self.final_phase and ph.t >= 0.0:
            out = PendulumOutput(t=t, side=self.side, active=False, phase_time=ph.t, t_b=ph.t_b,
                                 t_e=ph.t_e, step=ph.step, origin=ph.origin, status=ph.status,
                                 prediction=used, model_now=used, measured=used,
                                 elapsed_s=self.elapsed, closed_loop=meas is not None,
                                 final_phase=True, stood=True)
            self.reset(self.side)
            self._t_prev = t
            return out
        switched, last = False, None
        switch, by_load = (False, False) if self.final_phase else self._switch_now(ph, dt, load)
        if switch:
            # a load switch happens where the swing sole is (commanded), not where it was planned
            switched, last = True, command.other_sole if by_load else ph.step
            self.phase_durations = (self.phase_durations + (self.elapsed,))[-2:]
            self.overtime = 0.0
            self.side = self.side.other
            self.final_phase, self.final_next = self.final_next, False
            new = lipm.to_next_frame(last, used)
            self._alt.seed(t, new.x, new.vx, k, max(dt, DCM_CYCLE_S))
            # in the final phase the step is where the old support sole stays
            self._begin_phase(new, command.command,
                              inverse_step(last) if self.final_phase else None)
            ph = self.phase
        pred, _ = lipm.predict(ph, self.lp.dead_time_s, k)
        return PendulumOutput(t=t, side=self.side, active=True, phase_time=ph.t, t_b=ph.t_b,
                              t_e=ph.t_e, step=ph.step, origin=ph.origin, status=ph.status,
                              prediction=pred, model_now=lipm.com_at(ph, ph.t, k), measured=used,
                              elapsed_s=self.elapsed, closed_loop=meas is not None,
                              switched=switched, last_step=last,
                              final_phase=self.final_phase, overtime_s=self.overtime,
                              swing_contact=load is not None and load.force_n >= self.opt.load_force_min_n,
                              phase=ph)
