"""Build the simulated NAO: URDF (via ``nao_walk.description.mujoco_spec``) + floor, servos, IMU sensors.

Nothing geometric is written here: bodies, masses, inertias, collision shapes, joint limits, the
FSR / IMU frames and the HipYawPitch mimic all come from ``urdf/`` through
:func:`nao_walk.description.mujoco_spec.spec_from_urdf`. This module adds what a URDF cannot say:

* a free joint on ``base_link`` and a floor plane (friction ``floor_friction``);
* collision filtering: robot geoms collide with the floor, feet also with each other, no other
  self-collision (contype/conaffinity bits 1 = floor, 2 = robot, 4 = feet);
* one position servo per motor, i.e. 25 (RHipYawPitch has none: the URDF mimic becomes a joint
  equality RHipYawPitch = LHipYawPitch, so the LHipYawPitch motor drives both legs), modelled as
  a voltage-controlled DC motor: tau = s (clip(kp (q_ref - q), +-stall) - kv qdot) with
  kp = stall / saturation_error [N m/rad] and kv = stall / no-load speed [N m s/rad] (back EMF,
  ``SimConfig.motors``). The clipped P term is a MuJoCo position actuator (kp, force range
  +-stall); the back-EMF term is joint damping on the motor's dof, so the unloaded joint cannot
  exceed the no-load speed. Stiffness s scales both at run time (:class:`ServoBank`);
* joint armature / damping / friction loss (``SimConfig``);
* a gyro and an accelerometer sensor on sites at the URDF ``gyrometer`` / ``accelerometer``
  frames, a light and a floor texture for rendering.
"""
from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from nao_walk.description.mujoco_spec import FREE_JOINT, spec_from_urdf
from nao_walk.description.names import FSR_NAMES
from nao_walk.description.robot_model import JOINT_NAMES
from nao_sim_bridge.sim_config import SimConfig

Array = NDArray[np.float64]

MIMIC_JOINT = 'RHipYawPitch'
MASTER_JOINT = 'LHipYawPitch'
FOOT_BODIES = ('l_ankle', 'r_ankle')
FLOOR_GEOM = 'floor'
_LEG_PARTS = ('Hip', 'Knee', 'Ankle')
BIT_FLOOR, BIT_ROBOT, BIT_FOOT = 1, 2, 4


class SimModelError(RuntimeError):
    """The URDF lacks something the simulation needs (a frame, a joint, foot geometry)."""


@dataclass(frozen=True)
class SimModel:
    """A compiled model and the index maps the simulation uses (all numpy int arrays)."""

    model: mujoco.MjModel
    config: SimConfig
    joint_names: tuple[str, ...]     # the 26 NAOqi names
    qpos_adr: NDArray[np.int_]       # (26,) qpos index per joint
    dof_adr: NDArray[np.int_]        # (26,) qvel index per joint
    act_joint: NDArray[np.int_]      # (25,) joint index (into the 26) driven by actuator k
    joint_act: NDArray[np.int_]      # (26,) actuator driving joint j (mimic -> master's)
    kp: Array                        # (25,) [N m/rad] at stiffness 1
    kv: Array                        # (25,) back-EMF damping [N m s/rad] at stiffness 1
    tau_max: Array                   # (25,) [N m] at stiffness 1
    act_dof: NDArray[np.int_]        # (25,) qvel index of the joint actuator k drives
    passive_damping: float           # joint damping at every dof [N m s/rad], stiffness-independent
    base_body: int
    foot_body: tuple[int, int]       # l_ankle, r_ankle
    foot_geoms: tuple[frozenset[int], frozenset[int]]
    floor_geom: int
    fsr_xy: Array                    # (8, 2) cell positions in the ankle frame [m]
    gyro_adr: int                    # sensordata index (3 values)
    accel_adr: int
    free_qpos_adr: int
    free_dof_adr: int

    @property
    def mass(self) -> float:
        """Total robot mass [kg]."""
        return float(self.model.body_subtreemass[self.base_body])


def _subtree_bodies(model: mujoco.MjModel, root: int) -> set[int]:
    out = {root}
    for b in range(root + 1, model.nbody):
        if int(model.body_parentid[b]) in out:
            out.add(b)
    return out


def build_spec(config: SimConfig, urdf: str | None = None) -> mujoco.MjSpec:
    """The MjSpec of the simulated NAO (not compiled)."""
    spec = spec_from_urdf(urdf, floating_base=True)
    spec.modelname = 'nao_sim'
    spec.option.timestep = config.physics_timestep_s
    try:
        spec.option.integrator = getattr(mujoco.mjtIntegrator, f'mjINT_{config.integrator.upper()}')
    except AttributeError as exc:
        raise SimModelError(f'unknown integrator {config.integrator!r}') from exc
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    names = set(j.name for j in spec.joints)
    missing = [n for n in JOINT_NAMES if n not in names]
    if missing:
        raise SimModelError(f'URDF lacks joints {missing}')

    # Floor and rendering dressing.
    tex = spec.add_texture(name='grid', type=mujoco.mjtTexture.mjTEXTURE_2D,
                           builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, width=256, height=256,
                           rgb1=[0.32, 0.42, 0.32], rgb2=[0.26, 0.36, 0.26])
    mat = spec.add_material(name='grid')
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = tex.name
    mat.texrepeat = [8, 8]
    spec.worldbody.add_geom(name=FLOOR_GEOM, type=mujoco.mjtGeom.mjGEOM_PLANE,
                            size=[10.0, 10.0, 0.05], material='grid', group=2,
                            friction=list(config.floor_friction),
                            solref=list(config.contact_solref),
                            contype=BIT_FLOOR, conaffinity=BIT_FLOOR | BIT_ROBOT | BIT_FOOT)
    spec.worldbody.add_light(name='sun', pos=[0.5, -0.5, 2.5], dir=[-0.2, 0.2, -1.0],
                             type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
                             diffuse=[0.8, 0.8, 0.8], castshadow=False)
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]

    # Joint passive terms.
    for name in JOINT_NAMES:
        joint = spec.joint(name)
        leg = any(part in name for part in _LEG_PARTS)
        joint.armature = config.joint_armature_leg_kg_m2 if leg else config.joint_armature_arm_kg_m2
        joint.damping = [config.joint_damping_nms_rad, 0.0, 0.0]
        joint.frictionloss = config.joint_frictionloss_nm
        # MuJoCo's URDF importer turns <limit effort> into a joint actuator-force clamp; the URDF
        # efforts are of unknown origin (facts: 'not stall, not nominal'), the servo limits come
        # from the motor data instead.
        joint.actfrclimited = mujoco.mjtLimited.mjLIMITED_FALSE

    # HipYawPitch: MuJoCo's URDF importer turned the mimic into a joint equality; stiffen it.
    eqs = [e for e in spec.equalities if e.type == mujoco.mjtEq.mjEQ_JOINT]
    if not any({e.name1, e.name2} == {MIMIC_JOINT, MASTER_JOINT} for e in eqs):
        spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=MIMIC_JOINT, name2=MASTER_JOINT,
                          data=[0, 1, 0, 0, 0] + [0] * 6)
    for e in spec.equalities:
        if {e.name1, e.name2} == {MIMIC_JOINT, MASTER_JOINT}:
            e.solref = list(config.hip_yaw_pitch_solref)

    # Servos (stiffness 1 values; ServoBank rescales gains and limits at run time).
    for name in JOINT_NAMES:
        if name == MIMIC_JOINT:
            continue
        motor = config.motor(name)
        kp = motor.stall_torque_nm / config.position_saturation_error_rad
        act = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(kp=kp, kv=0.0)
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-motor.stall_torque_nm, motor.stall_torque_nm]
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE

    # IMU sites and sensors at the URDF frames.
    for frame, kind in (('gyrometer', mujoco.mjtSensor.mjSENS_GYRO),
                        ('accelerometer', mujoco.mjtSensor.mjSENS_ACCELEROMETER)):
        body = spec.body(frame)
        if body is None:
            raise SimModelError(f'URDF has no {frame!r} frame')
        body.add_site(name=f'{frame}_site', size=[0.004, 0, 0])
        spec.add_sensor(name=frame, type=kind, objtype=mujoco.mjtObj.mjOBJ_SITE,
                        objname=f'{frame}_site')
    for cell in FSR_NAMES:
        body = spec.body(cell)
        if body is None:
            raise SimModelError(f'URDF has no FSR frame {cell!r}')
        body.add_site(name=f'{cell}_site', size=[0.006, 0, 0], rgba=[0.9, 0.2, 0.2, 1.0],
                      group=3)
    return spec


def build(config: SimConfig, urdf: str | None = None) -> SimModel:
    """Compile the simulated NAO and collect its index maps."""
    spec = build_spec(config, urdf)
    model = spec.compile()
    base = model.body('base_link').id
    feet = tuple(model.body(n).id for n in FOOT_BODIES)
    robot = _subtree_bodies(model, base)
    foot_sets = tuple(frozenset(g for g in range(model.ngeom)
                                if int(model.geom_bodyid[g]) in _subtree_bodies(model, f)
                                and model.geom_contype[g] != 0) for f in feet)
    if not all(foot_sets):
        raise SimModelError('the URDF feet have no collision geometry')
    for g in range(model.ngeom):
        if int(model.geom_bodyid[g]) in robot and model.geom_contype[g] != 0:
            is_foot = g in foot_sets[0] or g in foot_sets[1]
            model.geom_contype[g] = BIT_ROBOT | (BIT_FOOT if is_foot else 0)
            model.geom_conaffinity[g] = BIT_FLOOR | (BIT_FOOT if is_foot else 0)
            model.geom_friction[g] = config.floor_friction
            model.geom_solref[g] = config.contact_solref
    qpos_adr = np.array([model.jnt_qposadr[model.joint(n).id] for n in JOINT_NAMES])
    dof_adr = np.array([model.jnt_dofadr[model.joint(n).id] for n in JOINT_NAMES])
    act_joint = np.array([JOINT_NAMES.index(model.actuator(k).name) for k in range(model.nu)])
    joint_act = np.array([model.actuator(MASTER_JOINT if n == MIMIC_JOINT else n).id
                          for n in JOINT_NAMES])
    kv = np.array([config.motor(model.actuator(k).name).stall_torque_nm
                   / config.motor(model.actuator(k).name).noload_speed_rad_s
                   for k in range(model.nu)])
    fsr_xy = np.array([model.body_pos[model.body(c).id][:2] for c in FSR_NAMES])
    for i, cell in enumerate(FSR_NAMES):
        parent = int(model.body_parentid[model.body(cell).id])
        if parent != feet[0 if i < 4 else 1]:
            raise SimModelError(f'FSR frame {cell!r} is not attached to {FOOT_BODIES[i // 4]}')
    free = model.joint(FREE_JOINT).id
    return SimModel(
        model=model, config=config, joint_names=JOINT_NAMES, qpos_adr=qpos_adr, dof_adr=dof_adr,
        act_joint=act_joint, joint_act=joint_act,
        kp=model.actuator_gainprm[:, 0].copy(), kv=kv,
        tau_max=model.actuator_forcerange[:, 1].copy(),
        act_dof=dof_adr[act_joint], passive_damping=config.joint_damping_nms_rad,
        base_body=base, foot_body=feet,
        foot_geoms=foot_sets, floor_geom=model.geom(FLOOR_GEOM).id, fsr_xy=fsr_xy,
        gyro_adr=int(model.sensor_adr[model.sensor('gyrometer').id]),
        accel_adr=int(model.sensor_adr[model.sensor('accelerometer').id]),
        free_qpos_adr=int(model.jnt_qposadr[free]), free_dof_adr=int(model.jnt_dofadr[free]))


class ServoBank:
    """Applies per-actuator stiffness s in 0..1 to the compiled model (in place).

    gain = s kp, bias = (0, -s kp, 0), force range = +-s stall (the clipped P term), and the
    motor dof's damping = passive + s kv (back EMF); i.e. tau = s (clip(kp e, +-stall) - kv qdot).
    s = 0 is limp (passive joint damping/friction only). Writes only when the stiffness changes.
    """

    def __init__(self, sim: SimModel) -> None:
        self.sim = sim
        self._s = np.full(sim.model.nu, np.nan)

    @property
    def stiffness(self) -> Array:
        """Stiffness per actuator (25,) currently applied."""
        return self._s

    def apply(self, stiffness_act: Array) -> None:
        """Set stiffness per actuator (25,), clipped to 0..1."""
        s = np.clip(stiffness_act, 0.0, 1.0)
        if np.array_equal(s, self._s):
            return
        self._s = s
        m, sim = self.sim.model, self.sim
        m.actuator_gainprm[:, 0] = s * sim.kp
        m.actuator_biasprm[:, 1] = -s * sim.kp
        m.actuator_biasprm[:, 2] = 0.0
        m.actuator_forcerange[:, 0] = -s * sim.tau_max
        m.actuator_forcerange[:, 1] = s * sim.tau_max
        m.dof_damping[sim.act_dof] = sim.passive_damping + s * sim.kv

    def motor_torque(self, data) -> Array:
        """Motor output torque per actuator (25,) [N m]: clipped P term minus back EMF."""
        return data.actuator_force - self._s * self.sim.kv * data.qvel[self.sim.act_dof]
