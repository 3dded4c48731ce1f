"""Gait state machine and per-cycle walking targets (thesis 8.2).

``stand -> starting -> walking -> stopping -> stand`` (plus ``fallen``). The pendulum itself
runs in :class:`nao_walk.lipm.pendulum_model.PendulumModel` (the ``lipm_model`` node); the engine
and the model talk once per cycle::

    engine.gait_command() -> GaitCommand        (mode, ramped command, other sole's pose)
    model.update(...)     -> PendulumOutput     (phase, CoM target, switch events)
    engine.update(t, out) -> WalkTargets        (for the kinematics)

:meth:`WalkingEngine.update` turns the model output into :class:`WalkTargets`: CoM target (the
model's prediction ``dead_time_s`` ahead, eq. 8.22) and swing-sole pose relative to the
support sole (support-foot ground frame: origin on the floor below the support ankle, x forward
along the foot, y left, z up), torso tilt (PI speed control), arm hint.

- starting: the CoM shifts (cosine blend, ``start_shift_s``) from the midline to the lateral
  reversal point ``|y0|`` of the first support foot, then the first phase starts at t = 0.
- stopping: the command ramps to 0; then the model plans one phase whose successor reverses on
  the midline (``final``); in that last phase the swing foot stays down and the CoM comes to
  rest between the feet at t = 0 (model output ``stood``) -> stand.
- commands (REP-103 [m/s, m/s, rad/s]): non-finite -> ignored with a reason; clamped to the
  limits; ramped with the acceleration limits. A non-zero command starts walking
  (``auto_start``). Forward speed is additionally regulated by the PI torso pitch.
- faults: no closed-loop model output for ``sensor_timeout_s`` (estimator silent: the model
  runs open loop) -> stop, and no start from stand until measurements arrive again; no model
  output at all while walking -> stand at once with both feet down (``update(t, None)``);
  ``fallen`` -> state ``fallen``: the nominal stand pose at ``stiffness = fallen_stiffness`` until
  :meth:`reset`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from enum import Enum

from nao_walk.gait.command_envelope import EnvelopeLimits, limit_command
from nao_walk.lipm import phase as lipm
from nao_walk.lipm.phase import ComState, LipmParams, Side, Status, Step, StepCommand
from nao_walk.lipm.pendulum_model import GaitCommand, GaitMode, PendulumOutput, inverse_step
from nao_walk.gait.speed_controller import PhaseVelocityMean, SpeedController, SpeedParams
from nao_walk.gait.swing_foot import FootPose, SwingParams, blend, swing_pose, swing_progress
from nao_walk.description.params import config_defaults
from nao_walk.description.names import DCM_CYCLE_S


class GaitError(ValueError):
    """Invalid gait configuration."""


class GaitState(str, Enum):
    STAND = 'stand'
    STARTING = 'starting'
    WALKING = 'walking'
    STOPPING = 'stopping'
    FALLEN = 'fallen'


@dataclass(frozen=True)
@config_defaults('walk', 'gait')
class GaitParams:
    """Limits and timing (``config/walk.yaml`` section ``gait``)."""

    max_forward_speed_mps: float
    max_backward_speed_mps: float
    max_side_speed_mps: float
    max_yaw_rate_radps: float
    accel_x_mps2: float
    accel_y_mps2: float
    accel_yaw_radps2: float
    start_shift_s: float
    stand_settle_s: float
    sensor_timeout_s: float
    stop_speed_eps_mps: float
    max_swing_speed_mps: float
    arm_swing_rad_per_m: float
    torso_pitch_offset_rad: float
    # CoM target ahead of the model CoM by this much per m/s of forward command [s]: the real
    # CoM leads the pendulum as the speed lean of peers' walks (~2 cm at full speed)
    com_lean_s: float
    fallen_stiffness: float
    auto_start: bool
    speed_control: bool
    # PI input: 'com' = mean filtered CoM velocity over the phase (thesis). In MuJoCo it reads
    # ~0.05 m/s high at 0.2 m/s (the support foot rolls on its heel after touchdown, so the
    # flat-foot tilt is off by ~0.015 rad) and the PI adds almost no lean. 'stride' = planned
    # step / phase duration sees the real shortfall, but the lean it then adds made every
    # tested gain set fall within 14 s: kept as an option, not the default.
    speed_measure: str

    def __post_init__(self) -> None:
        for name in self.__dataclass_fields__:
            val = getattr(self, name)
            if isinstance(val, (bool, str)):
                continue
            if not math.isfinite(val) or (val < 0 and name != 'torso_pitch_offset_rad'):
                raise GaitError(f'{name} must be finite and >= 0')
        if self.start_shift_s <= 0 or self.sensor_timeout_s <= 0:
            raise GaitError('start_shift_s and sensor_timeout_s must be > 0')
        if self.speed_measure not in ('stride', 'com'):
            raise GaitError("speed_measure must be 'stride' or 'com'")



@dataclass(frozen=True)
class CommandResult:
    accepted: bool
    clamped: bool
    reason: str
    command: StepCommand


@dataclass(frozen=True)
class WalkTargets:
    """Per-cycle targets. Positions in the support-foot ground frame of ``support`` [m, rad].

    ``com``: CoM target (x, y, z) for t + dead time; ``swing``: pose of the other sole;
    ``torso_pitch``/``torso_roll``: extra torso tilt to add via HipPitch/HipRoll [rad];
    ``arm_swing``: (left, right) ShoulderPitch offsets [rad], positive = arm backwards;
    ``stiffness``: requested joint stiffness 0..1; ``phase_time``, ``t_b``, ``t_e`` model times
    [s]; ``step``: planned next footstep; ``origin``: pendulum origin (x, y);
    ``model_velocity``: model CoM velocity now (for thesis Fig. 8.10); ``switched``: a support
    switch happened in this cycle, ``last_step`` being the step just completed.
    """

    t: float
    state: GaitState
    support: Side
    double_support: bool
    com: tuple[float, float, float]
    com_velocity: tuple[float, float]
    swing: FootPose
    torso_pitch: float
    torso_roll: float
    arm_swing: tuple[float, float]
    stiffness: float
    phase_time: float
    t_b: float
    t_e: float
    progress: float
    step: Step
    origin: tuple[float, float]
    model_velocity: tuple[float, float]
    command: StepCommand
    status: Status
    switched: bool
    last_step: Step | None
    reason: str = ''


def _inverse(pose: FootPose) -> Step:
    """Pose of the current sole seen from the sole at ``pose`` (planar inverse)."""
    return inverse_step(Step(pose.x, pose.y, pose.yaw))


def _ramp(cur: float, target: float, rate: float, dt: float) -> float:
    d = rate * dt
    return min(max(target, cur - d), cur + d)


@dataclass
class _Internal:
    side: Side = Side.LEFT
    swing_start: FootPose = field(default_factory=lambda: FootPose(0.0, -0.1, 0.0, 0.0))
    swing_last: FootPose = field(default_factory=lambda: FootPose(0.0, -0.1, 0.0, 0.0))
    t_state: float = 0.0
    com_hold: tuple[float, float] = (0.0, -0.05)
    t_start: float = 0.0
    walk_requested: bool = False     # starting: weight shift done, waiting for the first phase


class WalkingEngine:
    """Gait state machine, swing foot and PI speed control around a pendulum model."""

    def __init__(self, lipm_params: LipmParams | None = None, gait: GaitParams | None = None,
                 swing: SwingParams | None = None, speed: SpeedParams | None = None) -> None:
        self.lp = lipm_params or LipmParams()
        self.gp = gait or GaitParams()
        self.sp = swing or SwingParams()
        self.speed = SpeedController(speed)
        self.state = GaitState.STAND
        self.cmd_target = StepCommand()
        self.cmd = StepCommand()
        self._start_requested = False
        self._stop_requested = False
        self._t_prev: float | None = None
        self._t_sensor: float | None = None
        self._mean_vx = PhaseVelocityMean()
        self._reason = ''
        self.i = _Internal()
        self._stand_pose()

    # --- commands -------------------------------------------------------------------------
    def set_command(self, vx: float, vy: float = 0.0, wz: float = 0.0) -> CommandResult:
        """Set the commanded velocity; NaN/inf -> ignored, outside the walkable envelope
        (:mod:`nao_walk.gait.command_envelope`) -> scaled onto it."""
        vals = (vx, vy, wz)
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in vals):
            return CommandResult(False, False, 'non-finite command ignored', self.cmd_target)
        g = self.gp
        limits = EnvelopeLimits(g.max_forward_speed_mps, g.max_backward_speed_mps,
                                g.max_side_speed_mps, g.max_yaw_rate_radps)
        (cx, cy, cw), clamped = limit_command(float(vx), float(vy), float(wz), limits)
        c = StepCommand(cx, cy, cw)
        self.cmd_target = c
        if self.gp.auto_start and self.state == GaitState.STAND and any(vals):
            self._start_requested = True
        return CommandResult(True, clamped, 'limited to the walkable envelope' if clamped else '', c)

    def request_start(self) -> None:
        if self.state == GaitState.STAND:
            self._start_requested = True

    def request_stop(self, reason: str = 'stop requested') -> None:
        self._stop_requested = True
        self._start_requested = False
        self._reason = reason

    def reset(self) -> None:
        """Leave ``fallen`` (or anything) for ``stand`` with nominal feet."""
        self.state = GaitState.STAND
        self.cmd = self.cmd_target = StepCommand()
        self._start_requested = self._stop_requested = False
        self.speed.reset()
        self.i = _Internal()
        self._stand_pose()
        self._reason = 'reset'

    def gait_command(self) -> GaitCommand:
        """What the pendulum model should do next cycle (topic /walk/gait_command)."""
        i = self.i
        walking = self.state in (GaitState.WALKING, GaitState.STOPPING) or (
            self.state == GaitState.STARTING and i.walk_requested)
        mode = GaitMode.IDLE
        if walking:
            mode = GaitMode.STOP if self._stop_requested else GaitMode.WALK
        small = abs(self.cmd.vx) + abs(self.cmd.vy) < self.gp.stop_speed_eps_mps
        return GaitCommand(mode=mode, command=self.cmd, support=i.side,
                           other_sole=Step(i.swing_last.x, i.swing_last.y, i.swing_last.yaw),
                           final_allowed=self._stop_requested and small)

    # --- per cycle ------------------------------------------------------------------------
    def update(self, t: float, pendulum: PendulumOutput | None = None,
               fallen: bool = False) -> WalkTargets:
        """One control cycle at time ``t`` [s] (node clock) with the pendulum model's output
        of this cycle (None: no model output arrived)."""
        dt = 0.0 if self._t_prev is None or not math.isfinite(t) else min(max(t - self._t_prev, 0.0), 0.1)
        self._t_prev = t if math.isfinite(t) else self._t_prev
        if pendulum is not None and pendulum.closed_loop:
            self._t_sensor = t
        elif (self.state in (GaitState.STARTING, GaitState.WALKING, GaitState.STOPPING)
              and (self._t_sensor is None or t - self._t_sensor > self.gp.sensor_timeout_s)):
            if not self._stop_requested:
                self.request_stop('sensor timeout: stopping open loop')
        if fallen and self.state != GaitState.FALLEN:
            self.state, self._reason = GaitState.FALLEN, 'fall detected: walking stopped'
            # the fallen robot is commanded the nominal stand pose (at the low fall stiffness):
            # a /sim/reset or a human stands it up at full stiffness before /walk/reset, and the
            # posture of the falling moment (CoM lean, swing foot) would tip it over again
            self.speed.reset()
            self.i = _Internal()
            self._stand_pose()
        if self.state == GaitState.FALLEN:
            self.i.walk_requested = False
            return self._targets(t, None, False, None, stiffness=self.gp.fallen_stiffness)
        # the ramp starts with the first step: while standing and shifting the weight the CoM
        # does not move, and a command ramped meanwhile asks the first phase for a speed the
        # pendulum cannot reach from rest (0.3 m/s: first step 0.05 m, origin at its limit,
        # the speed PI saturated in two phases, fall at 2 s)
        holding = self.state in (GaitState.STAND, GaitState.STARTING)
        target = StepCommand() if self._stop_requested or holding else self.cmd_target
        g = self.gp
        self.cmd = StepCommand(_ramp(self.cmd.vx, target.vx, g.accel_x_mps2, dt),
                               _ramp(self.cmd.vy, target.vy, g.accel_y_mps2, dt),
                               _ramp(self.cmd.wz, target.wz, g.accel_yaw_radps2, dt))
        if self.state == GaitState.STAND:
            return self._stand(t, dt)
        if self.state == GaitState.STARTING:
            return self._starting(t, dt, pendulum)
        return self._walking(t, dt, pendulum)

    # --- states ---------------------------------------------------------------------------
    def _stand_pose(self) -> None:
        i = self.i
        d = self.lp.foot_separation_m
        i.swing_start = i.swing_last = FootPose(0.0, -float(i.side) * d, 0.0, 0.0)
        i.com_hold = (0.0, -float(i.side) * d / 2)

    def _swap_reference(self) -> None:
        """Make the other (swing) sole the reference frame in double support."""
        i = self.i
        old = i.swing_last
        inv = _inverse(old)
        i.swing_start = i.swing_last = FootPose(inv.x, inv.y, 0.0, inv.theta)
        c = lipm.to_next_frame(Step(old.x, old.y, old.yaw),
                               ComState(i.com_hold[0], i.com_hold[1], 0.0, 0.0))
        i.com_hold = (c.x, c.y)
        i.side = i.side.other

    def _midpoint(self) -> tuple[float, float]:
        sw = self.i.swing_last
        return 0.5 * sw.x, 0.5 * sw.y

    def _stand(self, t: float, dt: float) -> WalkTargets:
        i = self.i
        i.t_state += dt
        mid = self._midpoint()
        b = blend(i.t_state / max(self.gp.stand_settle_s, 1e-6))
        com = (i.com_hold[0] + b * (mid[0] - i.com_hold[0]), i.com_hold[1] + b * (mid[1] - i.com_hold[1]))
        fresh = self._t_sensor is not None and t - self._t_sensor <= self.gp.sensor_timeout_s
        if self._start_requested and not self._stop_requested and b >= 1.0 and fresh:
            self._start_requested = False
            first = Side.RIGHT if self.cmd_target.vy > 0 else Side.LEFT
            if first != i.side:
                self._swap_reference()
            self.state, i.t_state, self._reason = GaitState.STARTING, 0.0, 'starting'
        self._stop_requested = False
        return self._targets(t, None, True, com)

    def _starting(self, t: float, dt: float, p: PendulumOutput | None) -> WalkTargets:
        i = self.i
        if i.t_state == 0.0:
            i.t_start = t
        i.t_state = max(t - i.t_start, 1e-9)
        y_start = lipm.origin_y(self.lp, i.side) - float(i.side) * self.lp.lateral_y0_m
        mid = self._midpoint()
        b = blend(i.t_state / self.gp.start_shift_s)
        com = (mid[0] * (1.0 - b), mid[1] + b * (y_start - mid[1]))
        if self._stop_requested:
            self.state, i.t_state, i.com_hold = GaitState.STAND, 0.0, com
            self._stop_requested = i.walk_requested = False
            return self._targets(t, None, True, com)
        if b < 1.0:
            return self._targets(t, None, True, com)
        if p is not None and p.active and p.side == i.side:
            self.state, self._reason, i.walk_requested = GaitState.WALKING, 'walking', False
            self._mean_vx.reset()
            return self._walking(t, 0.0, p)
        i.walk_requested = True   # the model begins the first phase on the next cycle
        return self._targets(t, None, True, com)

    def _walking(self, t: float, dt: float, p: PendulumOutput | None) -> WalkTargets:
        i = self.i
        if p is not None and p.stood:
            self.state, i.t_state, self._stop_requested = GaitState.STAND, 0.0, False
            i.com_hold = (p.measured.x, p.measured.y)
            self.speed.reset()
            self._reason = 'stopped'
            return self._targets(t, None, True, i.com_hold)
        if p is None or not p.active:
            # no pendulum model: stand where we are, swing foot put down in place
            self.state, i.t_state, self._stop_requested = GaitState.STAND, 0.0, False
            i.swing_start = i.swing_last = FootPose(i.swing_last.x, i.swing_last.y, 0.0,
                                                    i.swing_last.yaw)
            self.speed.reset()
            self._reason = 'no pendulum model output: standing'
            return self._targets(t, None, True, i.com_hold)
        if self._stop_requested:
            self.state = GaitState.STOPPING
        self._mean_vx.add(p.measured.vx, dt)
        last = None
        if p.switched or p.side != i.side:
            last = p.last_step if p.last_step is not None else _inverse(i.swing_last)
            if self.gp.speed_control and self._mean_vx.duration > 0:
                v_phase = (last.x / self._mean_vx.duration if self.gp.speed_measure == 'stride'
                           else self._mean_vx.mean)
                self.speed.update_phase(v_phase, self.cmd.vx, self._mean_vx.duration)
            back = inverse_step(last)
            i.swing_start = i.swing_last = FootPose(back.x, back.y, 0.0, back.theta)
            i.side = p.side
            self._mean_vx.reset()
        return self._targets(t, p, False, None, switched=last is not None, last=last, dt=dt)

    # --- outputs --------------------------------------------------------------------------
    def _targets(self, t: float, p: PendulumOutput | None, double: bool,
                 com_xy: tuple[float, float] | None, stiffness: float = 1.0,
                 switched: bool = False, last: Step | None = None, dt: float = 0.0) -> WalkTargets:
        i = self.i
        z = self.lp.com_height_m
        pitch = self.gp.torso_pitch_offset_rad + (self.speed.output if self.gp.speed_control else 0.0)
        if p is None:
            xy = com_xy if com_xy is not None else i.com_hold
            vel, model_v, progress = (0.0, 0.0), (0.0, 0.0), 0.0
            step, origin, times, status = Step(i.swing_last.x, i.swing_last.y, i.swing_last.yaw), \
                (0.0, 0.0), (0.0, 0.0, 0.0), Status.OK
            swing = FootPose(i.swing_last.x, i.swing_last.y, 0.0, i.swing_last.yaw)
        else:
            pred = p.prediction
            xy, vel = (pred.x + self.gp.com_lean_s * self.cmd.vx, pred.y), (pred.vx, pred.vy)
            model_v = (p.model_now.vx, p.model_now.vy)
            ahead = self.lp.dead_time_s + self.sp.lead_s
            progress = swing_progress(p.elapsed_s, p.remaining_s, ahead, self.sp.timing)
            target = FootPose(p.step.x, p.step.y, 0.0, p.step.theta)
            raw = swing_pose(i.swing_start, target, progress, self.sp, lift=not p.final_phase)
            if p.final_phase:
                raw = i.swing_last
            elif p.swing_contact and progress >= self.sp.contact_hold_progress:
                # touched down early: the sole stays where it landed (no sliding, no kick)
                raw = FootPose(i.swing_last.x, i.swing_last.y, raw.z, i.swing_last.yaw)
            if p.overtime_s > 0 and not p.final_phase:
                raw = replace(raw, z=-min(self.sp.overtime_descent_mps * p.overtime_s,
                                          self.sp.overtime_depth_m))
            vmax, h = self.gp.max_swing_speed_mps, max(dt, DCM_CYCLE_S)
            swing = FootPose(_ramp(i.swing_last.x, raw.x, vmax, h),
                             _ramp(i.swing_last.y, raw.y, vmax, h), raw.z, raw.yaw)
            i.swing_last = swing
            step, origin, status = p.step, p.origin, p.status
            times = (p.phase_time, p.t_b, p.t_e)
            i.com_hold = xy
        sup_x = 0.0
        left_x, right_x = (sup_x, swing.x) if i.side == Side.LEFT else (swing.x, sup_x)
        arm = self.gp.arm_swing_rad_per_m * (right_x - left_x)
        return WalkTargets(
            t=t, state=self.state, support=i.side, double_support=double, com=(xy[0], xy[1], z),
            com_velocity=vel, swing=swing, torso_pitch=pitch, torso_roll=0.0,
            arm_swing=(-arm, arm), stiffness=stiffness, phase_time=times[0], t_b=times[1],
            t_e=times[2], progress=progress, step=step, origin=origin, model_velocity=model_v,
            command=self.cmd, status=status, switched=switched, last_step=last,
            reason=self._reason)
