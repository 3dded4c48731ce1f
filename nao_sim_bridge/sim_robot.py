"""The simulated NAO behind its DCM: the core stepping loop (numpy + MuJoCo, no rclpy).

One :meth:`SimRobot.step` is one DCM cycle k -> k+1 (``dcm_cycle_s``, default 10 ms):

1. the DCM engine's output at t_k (position targets and stiffness per joint; commands given
   since the last step are already merged in) leaves the "DCM" into a FIFO;
2. the FIFO releases it ``dead_time_s`` later (default 40 ms): from that physics step on it is the
   servo set-point (:class:`~nao_sim_bridge.sim_model.ServoBank` for the stiffness);
3. physics runs ``dcm_cycle_s / physics_timestep_s`` substeps (``mj_step`` with nstep, split only
   where the FIFO releases a value or a push ends), then ``mj_forward`` makes all derived
   quantities consistent with the state at t_{k+1};
4. sensors at t_{k+1} are sampled through the error model (:mod:`nao_sim_bridge.sensors`),
   optionally delayed by ``sensor_delay_s``; ground truth is computed on request.

So a command stamped t_k whose first point is at t_k (applied at once) moves the motor from
t_k + dead_time_s on. Time never runs backwards (:meth:`reset` keeps the clock) so /clock stays
monotonic. RHipYawPitch has no motor: its position and stiffness commands are accepted but
ignored (as on the NAO, LHipYawPitch has priority); its sensor value is the real right joint.

Safety: when no command arrived for ``command_timeout_s`` [sim s] and the engine still has
points pending, they are dropped and the current set-points held (the posture freezes).
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Sequence

import mujoco
import numpy as np
from numpy.typing import NDArray

from nao_walk.description.names import standing_posture
from nao_walk.description.robot_model import JOINT_NAMES
from nao_sim_bridge.dcm_engine import Channel, CommandResult, DcmEngine, Mode
from nao_sim_bridge.dead_time import DeadTimeQueue
from nao_sim_bridge.ground_truth import ContactReader, GroundTruth, is_fallen, read_ground_truth
from nao_sim_bridge.ground_truth import torso_tilt
from nao_sim_bridge.sensors import SensorNoise
from nao_sim_bridge.sim_config import SimConfig
from nao_sim_bridge.sim_model import ServoBank, SimModel, build
from nao_walk.description.names import FSR_NAMES

Array = NDArray[np.float64]
N_JOINTS = len(JOINT_NAMES)
STAMP_RESOLUTION_S = 1e-9   # ROS stamps are integer nanoseconds


@dataclass(frozen=True)
class SensorFrame:
    """What the robot's sensors report for cycle ``stamp_s`` (NAO-grade, see sensors.py)."""

    stamp_s: float
    cycle: int
    joint_position: Array   # (26,) encoder angles [rad] (hands: opening 0..1)
    joint_velocity: Array   # (26,) difference of successive encoder readings / cycle [rad/s]
    joint_effort: Array     # (26,) motor torque [N m] incl. back EMF (HipYawPitch: shared motor)
    gyro: Array             # (3,) [rad/s] in the gyrometer frame (2-axis mode: z = 0)
    accel: Array            # (3,) proper acceleration [m/s^2] in the accelerometer frame
    fsr: Array              # (8,) cell forces [N] LFsrFL..RFsrRR




class SimRobot:
    """MuJoCo NAO + DCM engine + dead time + sensor models (see module docstring).

    Args:
        config: simulation parameters (default ``SimConfig.load()``).
        urdf: URDF text or path (default: the package URDF).
        posture: standing posture, 26 values [rad] (default ``config/robot.yaml``).
    """

    def __init__(self, config: SimConfig | None = None, *, urdf: str | None = None,
                 posture: Sequence[float] | None = None) -> None:
        self.config = config if config is not None else SimConfig.load()
        c = self.config
        self.sim: SimModel = build(c, urdf)
        self.model = self.sim.model
        self.data = mujoco.MjData(self.model)
        self.joint_names = JOINT_NAMES
        self.fsr_names = FSR_NAMES
        lo = self.model.jnt_range[[self.model.joint(n).id for n in JOINT_NAMES], 0]
        hi = self.model.jnt_range[[self.model.joint(n).id for n in JOINT_NAMES], 1]
        self.posture = np.clip(standing_posture() if posture is None
                               else np.asarray(posture, dtype=float), lo, hi)
        self.engine = DcmEngine(JOINT_NAMES, lo, hi, self.posture, c.standing_stiffness,
                                cycle_s=c.dcm_cycle_s)
        self.servos = ServoBank(self.sim)
        self.noise = SensorNoise(c, N_JOINTS)
        self.contacts = ContactReader(self.sim)
        initial = np.concatenate([self.posture, np.full(N_JOINTS, c.standing_stiffness)])
        self._queue = DeadTimeQueue(c.dead_time_substeps, initial)
        self._nsub = c.substeps
        self._dt = c.physics_timestep_s
        self._dt_ns = int(round(c.physics_timestep_s * 1e9))
        self._steps = 0                 # physics steps since construction
        self.cycle = 0                  # DCM cycles since construction
        self._push_end: int | None = None
        self._push_body: int | None = None
        self._sensor_fifo: deque[SensorFrame] = deque()
        self._last_q_meas: Array | None = None
        self._last_command_s = 0.0
        self._held = True
        self.fallen = False
        self.sensors: SensorFrame
        self.reset()

    # ----------------------------------------------------------------------------- time
    @property
    def time_s(self) -> float:
        """Simulation time [s] of the latest sensor frame (t_k)."""
        return self._steps * self._dt

    @property
    def time_ns(self) -> int:
        """Simulation time of the latest sensor frame in integer nanoseconds (exact stamps)."""
        return self._steps * self._dt_ns

    # ---------------------------------------------------------------------------- reset
    def reset(self, posture: Sequence[float] | None = None, *, stiffness: float | None = None,
              seed: int | None = None) -> SensorFrame:
        """Put the robot in ``posture`` (default: standing) with flat feet on the floor at the
        world origin, zero velocity, set-points = posture, no pushes; the clock keeps running."""
        c = self.config
        q = self.posture if posture is None else np.asarray(posture, dtype=float)
        s = c.standing_stiffness if stiffness is None else float(stiffness)
        q = q.copy()
        q[JOINT_NAMES.index('RHipYawPitch')] = q[JOINT_NAMES.index('LHipYawPitch')]
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        fq = self.sim.free_qpos_adr
        d.qpos[fq:fq + 7] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
        d.qpos[self.sim.qpos_adr] = q
        mujoco.mj_kinematics(m, d)
        sole_z = min(d.xpos[m.body(n).id][2] for n in ('l_sole', 'r_sole'))
        d.qpos[fq + 2] = -sole_z
        d.time = self.time_s
        d.ctrl[:] = q[self.sim.act_joint]
        self.servos.apply(np.full(m.nu, s))
        self.engine.reset(q, s, t=self.time_s)
        self._queue.reset(np.concatenate([q, np.full(N_JOINTS, s)]))
        self.noise.reset(seed)
        self.clear_push()
        self.fallen = False
        self._sensor_fifo.clear()
        self._last_q_meas = None
        self._last_command_s = self.time_s
        self._held = True
        mujoco.mj_forward(m, d)
        self.sensors = self._sample()
        return self.sensors

    # ------------------------------------------------------------------------- commands
    def command_trajectory(self, names: Sequence[str], times_from_start: Sequence[float],
                           values: Sequence[Sequence[float]], t_stamp: float | None = None,
                           mode: Mode | str = Mode.CLEAR_AFTER,
                           channel: Channel | str = Channel.POSITION) -> CommandResult:
        """JointTrajectory-style command into the DCM engine (``values[k][j]`` for ``names[j]``
        at ``t_stamp + times_from_start[k]`` [s], default stamp = now, default ClearAfter)."""
        t0 = self.time_s if t_stamp is None else t_stamp
        if abs(t0 - self.time_s) <= STAMP_RESOLUTION_S:
            # a stamp is integer nanoseconds: the stamp of this cycle converted back to seconds
            # can land a rounding error after the engine time, which would delay an answer
            # "at now" by a whole cycle (27 % of the lockstep answers did)
            t0 = self.time_s
        res = self.engine.command_trajectory(names, times_from_start, values, t0, mode, channel)
        if res.accepted:
            self._touch()
        return res

    def set_targets(self, positions: Sequence[float] | None = None,
                    stiffness: Sequence[float] | float | None = None) -> CommandResult:
        """Direct set-points for this cycle: 26 positions [rad] and/or stiffness (scalar or 26;
        NaN = keep). Same effect as a DCM ClearAll with one point at now (pending points are
        dropped, the values act from now on, then the dead time), but vectorised: it re-anchors
        the engine with ``DcmEngine.reset`` (~30 us instead of a 26-joint command). Values
        outside the joint limits / 0..1 are clamped; +-inf or a wrong length rejects it."""
        if (isinstance(positions, np.ndarray) and positions.shape == (N_JOINTS,)
                and isinstance(stiffness, (float, int)) and not isinstance(stiffness, bool)):
            # the per-cycle path of a controller: one checked vector, no NaN to merge
            values = np.empty(2 * N_JOINTS)
            values[:N_JOINTS] = positions
            values[N_JOINTS:] = stiffness
            if np.isfinite(values).all():
                res = self.engine.hold(values)
                self._touch()
                return res
        q_cur, s_cur = self.engine.current()
        try:
            q = q_cur if positions is None else np.array(positions, dtype=float).reshape(N_JOINTS)
            k = s_cur if stiffness is None else np.array(
                np.broadcast_to(np.asarray(stiffness, dtype=float), (N_JOINTS,)))
        except (TypeError, ValueError) as exc:
            return CommandResult(False, f'set_targets: need {N_JOINTS} values ({exc})')
        if np.isinf(q).any() or np.isinf(k).any():
            return CommandResult(False, 'set_targets: infinite value')
        nan_q, nan_k = np.isnan(q), np.isnan(k)
        if nan_q.any():
            q[nan_q] = q_cur[nan_q]
        if nan_k.any():
            k[nan_k] = s_cur[nan_k]
        res = self.engine.reset(q, k)
        if res.accepted:
            self._touch()
        return res

    def keepalive(self) -> None:
        """Note that the controller is alive (an empty answer): resets the command timeout."""
        self._touch()

    def _touch(self) -> None:
        self._last_command_s = self.time_s
        self._held = False

    def _safety_hold(self) -> None:
        if self._held or self.config.command_timeout_s <= 0:
            return
        if self.time_s - self._last_command_s > self.config.command_timeout_s:
            q, s = self.engine.current()
            self.engine.reset(q, s)     # drop pending points, hold where we are
            self._held = True

    # ---------------------------------------------------------------------------- pushes
    def push(self, force: Sequence[float], body: str | None = None,
             duration_s: float | None = None, torque: Sequence[float] | None = None) -> None:
        """Apply ``force`` [N] (and ``torque`` [N m]) in world axes at ``body``'s CoM (default
        base_link) until :meth:`clear_push` or for ``duration_s`` (rounded to physics steps)."""
        name = body or self.config.default_push_body
        bid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name)
        if bid < 0:
            raise KeyError(f'no body {name!r} to push')
        self.clear_push()
        self.data.xfrc_applied[bid, :3] = force
        self.data.xfrc_applied[bid, 3:] = (0.0, 0.0, 0.0) if torque is None else torque
        self._push_body = bid
        self._push_end = None if duration_s is None else \
            self._steps + max(1, int(round(duration_s / self._dt)))

    def clear_push(self) -> None:
        """Remove every applied external force."""
        self.data.xfrc_applied[:] = 0.0
        self._push_body = None
        self._push_end = None

    # ------------------------------------------------------------------------------ step
    def step(self, positions: Sequence[float] | None = None,
             stiffness: Sequence[float] | float | None = None) -> SensorFrame:
        """Advance one DCM cycle; optional direct set-points as in :meth:`set_targets`.
        Returns the sensor frame of the new cycle (also in :attr:`sensors`)."""
        if positions is not None or stiffness is not None:
            self.set_targets(positions, stiffness)
        self._safety_hold()
        q_out, s_out = self.engine.current()
        self._queue.push(self._steps, np.concatenate([q_out, s_out]))
        m, d = self.model, self.data
        end = self._steps + self._nsub
        while self._steps < end:
            if self._queue.release(self._steps):
                self._apply_setpoint(self._queue.current)
            stop = end
            nxt = self._queue.next_release()
            if nxt is not None and nxt < stop:
                stop = nxt
            if self._push_end is not None:
                if self._push_end <= self._steps:
                    self.clear_push()
                elif self._push_end < stop:
                    stop = self._push_end
            mujoco.mj_step(m, d, stop - self._steps)
            self._steps = stop
        if self._push_end is not None and self._push_end <= self._steps:
            self.clear_push()
        mujoco.mj_forward(m, d)
        self.cycle += 1
        self.engine.step(self.time_s)
        self.sensors = self._sample()
        return self.sensors

    def _apply_setpoint(self, target: Array) -> None:
        act = self.sim.act_joint
        self.data.ctrl[:] = target[act]
        self.servos.apply(target[N_JOINTS:][act])

    # --------------------------------------------------------------------------- sensing
    def _sample(self) -> SensorFrame:
        d, sim = self.data, self.sim
        q_meas = self.noise.joints(d.qpos[sim.qpos_adr])
        if self._last_q_meas is None:
            dq = np.zeros(N_JOINTS)
        else:
            dq = (q_meas - self._last_q_meas) / self.config.dcm_cycle_s
        self._last_q_meas = q_meas
        contacts = self.contacts.read(d)
        self._contacts = contacts
        base = sim.base_body
        if not self.fallen and is_fallen(float(d.xpos[base][2]), torso_tilt(d.xmat[base].reshape(3, 3)),
                                         self.config.fallen_torso_height_m, self.config.fallen_tilt_deg):
            self.fallen = True
        ga, aa = sim.gyro_adr, sim.accel_adr
        frame = SensorFrame(
            stamp_s=self.time_s, cycle=self.cycle, joint_position=q_meas, joint_velocity=dq,
            joint_effort=self.servos.motor_torque(d)[sim.joint_act],
            gyro=self.noise.gyro(d.sensordata[ga:ga + 3]),
            accel=self.noise.accel(d.sensordata[aa:aa + 3]),
            fsr=self.noise.fsr(contacts.fsr_true_n))
        delay = self.config.sensor_delay_cycles
        if delay == 0:
            return frame
        self._sensor_fifo.append(frame)
        old = self._sensor_fifo[0]
        if len(self._sensor_fifo) > delay:
            self._sensor_fifo.popleft()
        return SensorFrame(self.time_s, self.cycle, old.joint_position, old.joint_velocity,
                           old.joint_effort, old.gyro, old.accel, old.fsr)

    def ground_truth(self) -> GroundTruth:
        """Truth at the current time (torso, CoM, CoP/ZMP, fallen)."""
        return read_ground_truth(self.sim, self.data, self._contacts, self.time_s, self.fallen)

    @property
    def setpoint(self) -> tuple[Array, Array]:
        """(positions, stiffness) currently acting on the servos (after the dead time), 26 each."""
        cur = self._queue.current
        return cur[:N_JOINTS].copy(), cur[N_JOINTS:].copy()
