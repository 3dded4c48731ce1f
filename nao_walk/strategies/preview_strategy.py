"""The ``preview`` strategy: cart-table ZMP preview control (thesis 5.3.1, Kajita 2003) as a
walking model of the ``lipm_model`` node.

Frame: the support-foot ground frame of :mod:`nao_walk.lipm.types` (x forward, y left) [m].

- Step timing is fixed: every single-support phase lasts ``phase_s``; the phase time runs
  ``t_b = -phase_s/2 .. t_e = +phase_s/2`` and the support switches at ``t_e``.
- Footsteps are the commanded ones (:func:`nao_walk.lipm.phase.commanded_step` per phase of
  ``phase_s``);
  the ZMP reference (Fig. 5.7, :mod:`nao_walk.preview.zmp_reference`) visits the previous,
  current and the next feet' ZMP points ``(zmp_x_m, -side * zmp_y_inward_m)`` for the preview
  horizon N T; a planned stop ends it between the last two feet.
- The preview servo (:class:`nao_walk.preview.PreviewController`, eq. 5.5) drives the
  cart-table state ``[c, c', c'']`` per axis. Closed loop: each cycle the servo's CoM position
  and velocity are pulled towards the estimator's by the fast part of the innovation,
  ``d = c_meas - c``, ``b <- b + (dt / bias_time_s)(d - b)``, ``c <- c + g (d - b)`` (g =
  ``measurement_gain`` for positions, ``measurement_velocity_gain`` for velocities; 0 = open
  loop): a constant offset between the estimated CoM and the
  servo's (model error of the kinematic CoM) is not fed back, a push is. The acceleration
  stays the servo's.
- Dead time (eq. 8.22 in spirit): the CoM target is the servo run ``dead_time_s`` ahead along
  the reference, in the current frame (across a switch as well).
- At a switch the state (positions, velocities, accelerations, summed error) is expressed in
  the new support frame: ``p' = R(-theta)(p - s)``, ``v' = R(-theta) v``.
- Stop: once the command has ramped to zero and the planned step is short, the next phase is
  the last one; in it the swing foot stays down (step = old support sole), the ZMP goes to the
  feet' midpoint after half a phase, and the output says ``stood`` ``final_settle_s`` later.
The output is the :class:`PendulumOutput` the 3D-LIPM gives (``origin`` = current ZMP
reference point), so engine, kinematics and logger work unchanged.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nao_walk.description.params import config_defaults
from nao_walk.lipm.pendulum_model import (FootLoad, GaitCommand, GaitMode, PendulumOutput, inverse_step)
from nao_walk.lipm.phase import (ComState, LipmParams, PendulumPhase, Side, Status, Step,
                                 StepCommand, commanded_step, to_next_frame)
from nao_walk.preview import PreviewController, PreviewParams, ZmpPlan, preview_gains
from nao_walk.preview.zmp_reference import sample_reference


@dataclass(frozen=True)
@config_defaults('preview', 'preview_model')
class PreviewModelParams:
    """Options of the preview walking model (``config/preview.yaml`` section
    ``preview_model``): phase duration [s], ZMP transition [s], ZMP point in the sole [m],
    measurement blend gain [-], stop conditions [m, s]."""

    phase_s: float
    transition_s: float
    zmp_x_m: float
    zmp_y_inward_m: float
    measurement_gain: float
    measurement_velocity_gain: float
    bias_time_s: float
    final_step_max_m: float
    final_settle_s: float


def _compose(a: Step, b: Step) -> Step:
    """Pose b (given in frame a) in a's parent frame."""
    c, s = math.cos(a.theta), math.sin(a.theta)
    return Step(a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, a.theta + b.theta)


def _rotate(theta: float, xy: np.ndarray) -> np.ndarray:
    """R(theta) applied to the x/y columns of an (..., 2) array."""
    c, s = math.cos(theta), math.sin(theta)
    return np.stack([c * xy[..., 0] - s * xy[..., 1], s * xy[..., 0] + c * xy[..., 1]], axis=-1)


class PreviewWalkingModel:
    """Fixed-timing footsteps + preview servo (module docstring)."""

    def __init__(self, lipm_params: LipmParams | None = None,
                 options: PreviewModelParams | None = None,
                 preview: PreviewParams | None = None) -> None:
        self.lp = lipm_params or LipmParams()
        self.opt = options or PreviewModelParams()
        self.gains = preview_gains(preview or PreviewParams())
        self.T = self.gains.params.sample_time_s
        self.ctl = PreviewController(self.gains, 2)
        self.reset()

    # --- state ---------------------------------------------------------------------------
    def reset(self, side: Side = Side.LEFT) -> None:
        self.side = side
        self.running = False
        self.tau = 0.0                      # phase time [s]
        self.elapsed = 0.0
        self.prev_foot = Step(0.0, -float(side) * self.lp.foot_separation_m, 0.0)
        self.final_next = False
        self.final_phase = False
        self._first = True                  # first phase begins at t = 0 (half a phase)
        self._cmd = StepCommand()
        self._final_step = self.prev_foot
        self.bias = np.zeros((2, 2))        # slow estimate-minus-servo offset [m; m/s]
        self._t_prev: float | None = None
        self.ctl.reset()

    @property
    def t_b(self) -> float:
        return -0.5 * self.opt.phase_s

    @property
    def t_e(self) -> float:
        return 0.5 * self.opt.phase_s

    @property
    def phase(self) -> PendulumPhase | None:
        """Snapshot of the running phase as a :class:`PendulumPhase` (None while idle)."""
        if not self.running:
            return None
        origin = tuple(self._zmp_point(Step(0.0, 0.0, 0.0), self.side))
        c = self.ctl.state
        step = self._step(self.side, self._cmd)
        return PendulumPhase(self.side, origin, c[0, 0] - origin[0], c[1, 0], c[0, 1] - origin[1],
                             self.tau, self.t_b, self.t_e, step, origin, 0.0, 0.0, 0.0, self.t_b)

    # --- plan ----------------------------------------------------------------------------
    def _zmp_point(self, foot: Step, side: Side) -> np.ndarray:
        p = _compose(foot, Step(self.opt.zmp_x_m, -float(side) * self.opt.zmp_y_inward_m, 0.0))
        return np.array([p.x, p.y])

    def _commanded(self, side: Side, cmd: StepCommand) -> Step:
        """:func:`commanded_step` for phases of ``phase_s`` (it assumes the pendulum's
        nominal phase): the command is scaled by ``phase_s / nominal_phase_s``."""
        r = self.opt.phase_s / self.lp.nominal_phase_s
        return commanded_step(self.lp, side, StepCommand(cmd.vx * r, cmd.vy * r, cmd.wz * r),
                              fixed_phase=True)

    def _step(self, side: Side, cmd) -> Step:
        if self.final_phase:
            return self._final_step
        return self._commanded(side, cmd)

    def _reference(self, n: int) -> np.ndarray:
        """p_ref at ``elapsed + k T``, k = 0 .. n-1, in the current frame (n, 2) [m]."""
        P, side = self.opt.phase_s, self.side
        cur = Step(0.0, 0.0, 0.0)
        points = [self._zmp_point(self.prev_foot, side.other), self._zmp_point(cur, side)]
        durations = [0.0, P]
        horizon = self.elapsed + n * self.T
        t_end, foot, s = P, cur, side
        if self.final_phase:
            mid = 0.5 * (self._zmp_point(cur, side) + self._zmp_point(self._final_step, side.other))
            durations[-1] = 0.5 * P
            points.append(mid)
            durations.append(math.inf)
            return sample_reference(ZmpPlan(np.array(points), np.array(durations),
                                            self.opt.transition_s),
                                    self.elapsed + self.T * np.arange(n))
        while t_end < horizon:
            foot = _compose(foot, self._commanded(s, self._cmd))
            s = s.other
            points.append(self._zmp_point(foot, s))
            if self.final_next and len(points) == 3:
                # last phase: the old support sole stays down, ZMP to the midpoint after P/2
                durations.append(0.5 * P)
                points.append(0.5 * (points[-1] + points[-2]))
                durations.append(math.inf)
                break
            durations.append(P)
            t_end += P
        durations[-1] = math.inf
        return sample_reference(ZmpPlan(np.array(points), np.array(durations),
                                        self.opt.transition_s),
                                self.elapsed + self.T * np.arange(n))

    # --- per cycle -----------------------------------------------------------------------
    def _measurement(self, com: ComState | None, com_side: Side | None,
                     command: GaitCommand) -> ComState | None:
        if com is None or not isinstance(com, ComState) or not com.is_plausible():
            return None
        if com_side is None or com_side == self.side:
            return com
        return to_next_frame(inverse_step(command.other_sole), com)

    def _idle(self, t: float, meas: ComState | None) -> PendulumOutput:
        rest = ComState(0.0, 0.0, 0.0, 0.0)
        return PendulumOutput(t=t, side=self.side, active=False, phase_time=0.0, t_b=0.0,
                              t_e=0.0, step=Step(0.0, 0.0, 0.0), origin=(0.0, 0.0),
                              status=Status.OK, prediction=rest, model_now=rest,
                              measured=meas if meas is not None else rest, elapsed_s=0.0,
                              closed_loop=meas is not None)

    def _begin(self, meas: ComState | None, command: GaitCommand) -> None:
        """First phase at its lateral reversal (t = 0), as the 3D-LIPM begins."""
        self.side = command.support
        self.running = True
        self.tau, self.elapsed = 0.0, 0.5 * self.opt.phase_s
        self.prev_foot = command.other_sole
        self.final_next = self.final_phase = False
        self._first = True
        self._cmd = command.command
        ref = self._reference(1)[0]
        c = np.array([meas.x, meas.y]) if meas is not None else ref
        v = np.array([meas.vx, meas.vy]) if meas is not None else np.zeros(2)
        acc = self.ctl.model.omega_sq * (c - ref)       # cart-table: p = c - c''/omega^2
        self.ctl.reset(np.vstack([c, v, acc]))

    def update(self, t: float, com: ComState | None, com_side: Side | None,
               command: GaitCommand, load: FootLoad | None = None) -> PendulumOutput:
        """One cycle at node time ``t`` [s] (module docstring). ``load`` is ignored: the
        preview's step timing is fixed."""
        dt = 0.0 if self._t_prev is None or not math.isfinite(t) \
            else min(max(t - self._t_prev, 0.0), 0.1)
        self._t_prev = t if math.isfinite(t) else self._t_prev
        if command.mode == GaitMode.IDLE:
            self.reset(command.support)
            self._t_prev = t if math.isfinite(t) else None
            return self._idle(t, self._measurement(com, com_side, command))
        meas = self._measurement(com, com_side, command)
        if not self.running:
            if command.mode != GaitMode.WALK:
                return self._idle(t, meas)
            self._begin(meas, command)
            dt = 0.0
        return self._walk(t, dt, meas, command)

    def _walk(self, t: float, dt: float, meas: ComState | None,
              command: GaitCommand) -> PendulumOutput:
        self._cmd = command.command
        n_cycles = int(round(dt / self.T))
        N = self.ctl.horizon
        switched, last = False, None
        for _ in range(n_cycles):
            self.ctl.step(self._reference(N + 1))
            self.tau += self.T
            self.elapsed += self.T
            if self.final_phase and self.elapsed >= self.opt.phase_s + self.opt.final_settle_s:
                return self._stood(t, meas)
            if not self.final_phase and self.tau >= self.t_e - 0.5 * self.T:
                switched, last = True, self._switch(command)
                if meas is not None:        # measured in the frame of the phase just ended
                    meas = to_next_frame(last, meas)
        gains = np.array([[self.opt.measurement_gain], [self.opt.measurement_velocity_gain]])
        if meas is not None and np.any(gains > 0.0):
            st = self.ctl.state
            innov = np.array([[meas.x, meas.y], [meas.vx, meas.vy]]) - st[:2]
            a = min(dt / self.opt.bias_time_s, 1.0) if self.opt.bias_time_s > 0 else 0.0
            self.bias += a * (innov - self.bias)
            st[:2] += gains * (innov - self.bias)
        if (command.mode == GaitMode.STOP and command.final_allowed and not self.final_phase
                and abs(self._step(self.side, self._cmd).x) < self.opt.final_step_max_m):
            self.final_next = True
        now = self.ctl.state.copy()
        n_dead = int(round(self.lp.dead_time_s / self.T))
        ref = self._reference(N + 1 + n_dead)
        ahead = self._predict(ref, n_dead)
        used = meas if meas is not None else ComState(now[0, 0], now[0, 1], now[1, 0], now[1, 1])
        elapsed = self.elapsed - 0.5 * self.opt.phase_s if self._first else self.elapsed
        return PendulumOutput(
            t=t, side=self.side, active=True, phase_time=self.tau, t_b=self.t_b, t_e=self.t_e,
            step=self._step(self.side, self._cmd), origin=(float(ref[0, 0]), float(ref[0, 1])),
            status=Status.OK,
            prediction=ComState(ahead[0, 0], ahead[0, 1], ahead[1, 0], ahead[1, 1]),
            model_now=ComState(now[0, 0], now[0, 1], now[1, 0], now[1, 1]), measured=used,
            elapsed_s=elapsed, closed_loop=meas is not None, switched=switched, last_step=last,
            final_phase=self.final_phase, phase=None)

    def _predict(self, ref: np.ndarray, n: int) -> np.ndarray:
        """Servo state ``n`` samples ahead along ``ref`` (N + 1 + n, 2), current frame (3, 2)."""
        saved = (self.ctl.state.copy(), self.ctl.error_sum.copy())
        N = self.ctl.horizon
        for j in range(n):
            self.ctl.step(ref[j:j + N + 1])
        out = self.ctl.state.copy()
        self.ctl.state, self.ctl.error_sum = saved
        return out

    def _switch(self, command: GaitCommand) -> Step:
        """Support switch: new frame, new phase; returns the completed step."""
        step = self._step(self.side, self._cmd)
        st = self.ctl.state.copy()
        st[0] = _rotate(-step.theta, st[0] - np.array([step.x, step.y]))
        st[1] = _rotate(-step.theta, st[1])
        st[2] = _rotate(-step.theta, st[2])
        err = _rotate(-step.theta, self.ctl.error_sum)
        self.ctl.reset(st, err)
        self.prev_foot = inverse_step(step)
        self.side = self.side.other
        self.tau -= self.opt.phase_s
        self.elapsed = self.tau - self.t_b
        self._first = False
        self.final_phase, self.final_next = self.final_next, False
        if self.final_phase:
            self._final_step = inverse_step(step)
        return step

    def _stood(self, t: float, meas: ComState | None) -> PendulumOutput:
        st = self.ctl.state
        used = meas if meas is not None else ComState(st[0, 0], st[0, 1], st[1, 0], st[1, 1])
        out = PendulumOutput(t=t, side=self.side, active=False, phase_time=self.tau,
                             t_b=self.t_b, t_e=self.t_e, step=self._final_step,
                             origin=(0.0, 0.0), status=Status.OK, prediction=used,
                             model_now=used, measured=used, elapsed_s=self.elapsed,
                             closed_loop=meas is not None, final_phase=True, stood=True)
        self.reset(self.side)
        self._t_prev = t
        return out
