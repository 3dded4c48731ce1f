"""The whole walking controller in one process, in lockstep with the simulated NAO.

The same core objects that the nodes wrap (state estimator, walking engine with its LIPM,
whole-body IK) are chained per DCM cycle exactly as the node graph chains them over topics:

    sensors(k) → StateEstimator → PendulumModel (LIPM) → WalkingEngine (gait, swing foot,
               PI tilt) → WholeBodyIk → joint command stamped t_k → SimRobot.step()

(:class:`nao_walk.controller.walker.Walker` chains model and engine; the engine's gait command reaches
the model one cycle later, as over /walk/gait_command.)

Used for fast, deterministic tests and parameter sweeps (bench/), and as the reference the node
graph is compared with. No rclpy here.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from nao_walk.description.robot_model import JOINT_NAMES
from nao_walk.estimation.fall_detector import FallDetector
from nao_walk.estimation.load_odometry import LoadOdometry
from nao_walk.estimation.support_foot import foot_load
from nao_walk.gait.ankle_balance import AnkleBalance, AnkleOffsets
from nao_walk.lipm.pendulum_model import FootLoad
from nao_walk.gait.engine import GaitState, WalkTargets
from nao_walk.estimation.state_estimation import Estimate, StateEstimator, filter_prior_origin
from nao_walk.controller.walk_config import WalkConfig
from nao_walk.controller.ik_targets import SIDE_NAME, swing_matrix, torso_rpy
from nao_walk.kinematics.walk_kinematics import WalkKinematics
from nao_walk.controller.walker import Walker
from nao_walk.description.names import DCM_CYCLE_S
from nao_walk.description.transforms import yaw_of_quaternion_wxyz

Array = NDArray[np.float64]
@dataclass
class ControllerOutput:
    q: Array
    stiffness: float
    estimate: Estimate
    targets: WalkTargets
    com_error_m: float


class WalkController:
    """Estimator + walking engine + whole-body IK for one robot (see module docstring)."""

    def __init__(self, config: WalkConfig | None = None, posture: Array | None = None) -> None:
        self.config = config if config is not None else WalkConfig.load()
        c = self.config
        self.estimator = StateEstimator(tilt_params=c.tilt, com_params=c.com_filter,
                                        support_params=c.support)
        self.walker = Walker(c.lipm, c.gait, c.swing, c.speed, c.model)
        self.kinematics = WalkKinematics(self.estimator.kin, iterations=c.ik_iterations,
                                         tolerance_m=c.ik_tolerance_m, posture=posture,
                                         hip_pitch_rate_fraction=c.ik.hip_pitch_rate_fraction)
        self.fall = FallDetector()
        self.balance = AnkleBalance(c.balance)
        # footstep odometry as the state_estimator node keeps it: the sole chain passes to a
        # sole when the FSRs say it carries the load
        self.odometry = LoadOdometry(c.lipm.foot_separation_m, c.odometry, self.walker.support)
        self.odom: tuple[float, float, float] = self.odometry.chain.robot_pose()
        self.last: ControllerOutput | None = None

    def _filter_origin(self) -> tuple[float, float] | None:
        """CoM-filter prior origin from the previous cycle's targets (None before the first)."""
        if self.last is None:
            return None
        tg = self.last.targets
        return filter_prior_origin(tg.double_support, tg.com[:2], tg.origin)

    def step(self, t: float, q_meas: Array, gyro: Array, accel: Array | None, fsr: Array,
             fallen: bool = False) -> ControllerOutput:
        """One cycle at sensor time ``t`` [s]; falls are detected from the accelerometer
        (``fallen`` forces one, e.g. for tests)."""
        dt = DCM_CYCLE_S if self.last is None else t - self.last.targets.t
        if accel is not None:
            fallen = self.fall.update(accel, dt) or fallen
        support = self.walker.support
        origin = self._filter_origin()
        est = self.estimator.update(t, q_meas, gyro, accel, fsr, support, origin)
        self.odom = self.odometry.update(t, est.support, est.other_sole, fsr,
                                         (est.com.x, est.com.y), est.torso_rpy, gyro)
        share, force = foot_load(fsr, support.other)
        targets = self.walker.update(t, est.com, est.support, fallen=fallen,
                                     load=FootLoad(share, force))
        q = self.kinematics.solve(SIDE_NAME[targets.support], targets.com, swing_matrix(targets),
                                  torso_rpy(targets), targets.torso_pitch, targets.arm_swing)
        g = np.asarray(gyro, dtype=float).ravel()
        offsets = self.balance.update(float(g[0]), float(g[1]), dt) if g.size >= 2 \
            else AnkleOffsets()
        if self.balance.enabled and targets.state == GaitState.WALKING:
            q = apply_support_offsets(q, SIDE_NAME[targets.support], offsets)
        out = ControllerOutput(q, targets.stiffness, est, targets,
                               self.kinematics.last.com_error_m)
        self.last = out
        return out


_JOINT = {n: i for i, n in enumerate(JOINT_NAMES)}


def apply_support_offsets(q: Array, support: str, offsets: AnkleOffsets) -> Array:
    """``q`` (a copy) with the balance offsets [rad] added to the support leg's AnklePitch,
    AnkleRoll and HipPitch (``support`` 'left' | 'right')."""
    pre = 'L' if support == 'left' else 'R'
    out = np.array(q, dtype=float)
    out[_JOINT[pre + 'AnklePitch']] += offsets.ankle_pitch
    out[_JOINT[pre + 'AnkleRoll']] += offsets.ankle_roll
    out[_JOINT[pre + 'HipPitch']] += offsets.hip_pitch
    return out


@dataclass
class RunLog:
    """Per-cycle records of a closed-loop run (numpy arrays after :meth:`finish`)."""

    t: list = field(default_factory=list)
    torso: list = field(default_factory=list)      # world x, y, z, yaw
    com_world: list = field(default_factory=list)
    com_est: list = field(default_factory=list)    # filtered x, y, vx, vy (support frame)
    com_target: list = field(default_factory=list)
    origin: list = field(default_factory=list)
    support: list = field(default_factory=list)
    state: list = field(default_factory=list)
    t_e: list = field(default_factory=list)
    phase_time: list = field(default_factory=list)
    step_x: list = field(default_factory=list)
    torso_pitch: list = field(default_factory=list)
    odom: list = field(default_factory=list)       # footstep odometry x, y, yaw (odom frame)
    fallen: bool = False
    fall_time_s: float | None = None


def run(sim, controller: WalkController, duration_s: float, schedule=None,
        log: RunLog | None = None) -> RunLog:
    """Run ``duration_s`` of simulated time. ``schedule(t, sim, controller)`` is called each
    cycle before the controller (commands, pushes)."""
    log = log if log is not None else RunLog()
    n = int(round(duration_s / sim.config.dcm_cycle_s))
    for _ in range(n):
        s = sim.sensors
        t = s.stamp_s
        if schedule is not None:
            schedule(t, sim, controller)
        out = controller.step(t, s.joint_position, s.gyro, s.accel, s.fsr)
        sim.step(out.q, out.stiffness)
        gt = sim.ground_truth()
        tg = out.targets
        log.t.append(t)
        log.torso.append((gt.torso_position[0], gt.torso_position[1], gt.torso_position[2],
                          yaw_of_quaternion_wxyz(gt.torso_quat_wxyz)))
        log.com_world.append(tuple(gt.com))
        c = out.estimate.com
        log.com_est.append((c.x, c.y, c.vx, c.vy))
        log.com_target.append(tg.com[:2])
        log.origin.append(tg.origin)
        log.support.append(int(tg.support))
        log.state.append(tg.state.value)
        log.t_e.append(tg.t_e)
        log.phase_time.append(tg.phase_time)
        log.step_x.append(tg.step.x)
        log.torso_pitch.append(tg.torso_pitch)
        log.odom.append(controller.odom)
        if sim.fallen and not log.fallen:
            log.fallen, log.fall_time_s = True, t
    return log



__all__ = ['WalkController', 'RunLog', 'run', 'GaitState']
