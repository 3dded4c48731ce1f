"""Configuration of the simulated NAO (defaults: ``config/sim.yaml``).

One frozen dataclass, :class:`SimConfig`, holds every number the simulation uses; units are in
the field names. ``SimConfig.load()`` reads ``config/sim.yaml``; ``SimConfig.load(**overrides)`` or
:meth:`SimConfig.replace` changes single fields (tests, ROS parameters).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Mapping

from nao_walk.description.params import ParamsError, coerce
from nao_walk.description.resources import load_config


NODE_KEYS = ('start_on_request', 'startup_wait_s', 'start_peers', 'record_path', 'record_every_n',
             'max_push_force_n', 'max_push_torque_nm', 'max_command_age_s')
"""Keys of config/sim.yaml that only the ROS node uses (not SimConfig fields)."""


class SimConfigError(ValueError):
    """A simulation parameter is missing, unknown or out of range."""


@dataclass(frozen=True)
class Motor:
    """One motor type at the joint output: stall torque [N m], no-load speed [rad/s]."""

    stall_torque_nm: float
    noload_speed_rad_s: float


@dataclass(frozen=True)
class SimConfig:
    """All simulation parameters; ``config/sim.yaml`` holds their only defaults (meaning and
    sources there): build with :meth:`load` (or :func:`from_mapping` with every key)."""

    dcm_cycle_s: float
    physics_timestep_s: float
    dead_time_s: float
    sensor_delay_s: float
    integrator: str
    floor_friction: tuple[float, float, float]
    contact_solref: tuple[float, float]
    hip_yaw_pitch_solref: tuple[float, float]
    position_saturation_error_rad: float
    motors: Mapping[str, Motor]
    joint_armature_leg_kg_m2: float
    joint_armature_arm_kg_m2: float
    joint_damping_nms_rad: float
    joint_frictionloss_nm: float
    standing_stiffness: float
    noise_enabled: bool
    noise_seed: int
    encoder_bits: int
    encoder_noise_std_rad: float
    gyro_axes: int
    gyro_scale_error_rel: float
    gyro_bias_std_rad_s: float
    gyro_noise_std_rad_s: float
    gyro_range_rad_s: float
    accel_scale_error_rel: float
    accel_bias_std_m_s2: float
    accel_noise_std_m_s2: float
    accel_range_m_s2: float
    fsr_scale_error_rel: float
    fsr_noise_std_n: float
    fsr_range_n: tuple[float, float]
    fallen_torso_height_m: float
    fallen_tilt_deg: float
    command_timeout_s: float
    default_push_body: str
    clock_mode: str
    lockstep_timeout_s: float
    lockstep_free_after_misses: int
    realtime_factor: float
    viewer: bool
    publish_ground_truth: bool

    def __post_init__(self) -> None:
        if not self.dcm_cycle_s > 0 or not self.physics_timestep_s > 0:
            raise SimConfigError('dcm_cycle_s and physics_timestep_s must be > 0')
        ratio = self.dcm_cycle_s / self.physics_timestep_s
        if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
            raise SimConfigError(f'dcm_cycle_s {self.dcm_cycle_s} is not a multiple of '
                                 f'physics_timestep_s {self.physics_timestep_s}')
        if self.dead_time_s < 0 or self.sensor_delay_s < 0:
            raise SimConfigError('dead_time_s and sensor_delay_s must be >= 0')
        if self.gyro_axes not in (2, 3):
            raise SimConfigError(f'gyro_axes must be 2 or 3, got {self.gyro_axes}')
        if self.clock_mode not in ('lockstep', 'realtime'):
            raise SimConfigError(f"clock_mode must be 'lockstep' or 'realtime', got {self.clock_mode!r}")
        if not 0.0 <= self.standing_stiffness <= 1.0:
            raise SimConfigError('standing_stiffness must be in 0..1')
        if not 1 <= self.encoder_bits <= 32:
            raise SimConfigError('encoder_bits must be in 1..32')
        if self.position_saturation_error_rad <= 0:
            raise SimConfigError('position_saturation_error_rad must be > 0')

    # --- derived -------------------------------------------------------------------------------
    @property
    def substeps(self) -> int:
        """Physics steps per DCM cycle."""
        return int(round(self.dcm_cycle_s / self.physics_timestep_s))

    @property
    def dead_time_substeps(self) -> int:
        """Command dead time in physics steps (rounded to the nearest step)."""
        return int(round(self.dead_time_s / self.physics_timestep_s))

    @property
    def sensor_delay_cycles(self) -> int:
        """Sensor delay in DCM cycles (rounded to the nearest cycle)."""
        return int(round(self.sensor_delay_s / self.dcm_cycle_s))

    @property
    def encoder_step_rad(self) -> float:
        """Encoder quantisation step [rad] = 2 pi / 2^bits."""
        return 2.0 * math.pi / (1 << self.encoder_bits)

    def motor(self, joint_name: str) -> Motor:
        """Motor of a joint by name ('LKneePitch' -> 'KneePitch'); SimConfigError if unknown."""
        key = joint_name[1:] if joint_name[:1] in ('L', 'R') and joint_name[1:] in self.motors \
            else joint_name
        if key not in self.motors:
            raise SimConfigError(f'no motor data for joint {joint_name!r}')
        return self.motors[key]

    def replace(self, **changes: Any) -> 'SimConfig':
        """Copy with some fields changed (validated like the constructor)."""
        return from_mapping({**self.as_dict(), **changes})

    def as_dict(self) -> dict[str, Any]:
        """Plain dict (motors as nested dicts), the inverse of :func:`from_mapping`."""
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        out['motors'] = {k: dataclasses.asdict(v) if isinstance(v, Motor) else dict(v)
                         for k, v in self.motors.items()}
        return out

    @classmethod
    def load(cls, **overrides: Any) -> 'SimConfig':
        """``config/sim.yaml`` with ``overrides`` applied."""
        data = {k: v for k, v in load_config('sim').items() if k not in NODE_KEYS}
        return from_mapping({**data, **overrides})


def from_mapping(data: Mapping[str, Any]) -> SimConfig:
    """Build a :class:`SimConfig` from a dict with every field (e.g. ``config/sim.yaml``);
    SimConfigError on unknown or missing keys and on values of the wrong type."""
    names = {f.name: f for f in dataclasses.fields(SimConfig)}
    unknown = sorted(set(data) - set(names))
    missing = sorted(set(names) - set(data))
    if unknown or missing:
        raise SimConfigError(f'simulation parameters: unknown {unknown}, missing {missing}')
    kwargs: dict[str, Any] = {}
    for key, value in data.items():
        kind = str(names[key].type)
        if key == 'motors':
            kwargs[key] = {str(k): v if isinstance(v, Motor) else Motor(
                float(v['stall_torque_nm']), float(v['noload_speed_rad_s']))
                for k, v in dict(value).items()}
        elif kind.startswith('tuple'):
            kwargs[key] = tuple(float(x) for x in value)
        else:
            try:
                kwargs[key] = coerce(kind, value, f'sim.{key}')
            except ParamsError as exc:
                raise SimConfigError(str(exc)) from None
    return SimConfig(**kwargs)
