"""Ground truth of the simulated NAO from MuJoCo data (for evaluation, never for the controller).

* torso (``base_link``) pose in the world: position [m], orientation quaternion (w, x, y, z);
  twist: linear velocity of the origin [m/s] and angular velocity [rad/s], both in world axes
  (``*_local`` = in base_link axes);
* whole-body CoM [m] (``subtree_com`` of base_link) and its velocity [m/s] (``mj_subtreeVel``);
* contact forces with the floor: for every active contact the normal force f_n [N] (elliptic
  cones: the first constraint row) at the contact point p [m];
  CoP of a foot = sum(f_n p) / sum(f_n) over that foot's contacts; ZMP = the same over every
  floor contact (on flat ground the ZMP is the CoP of all ground reaction forces); NaN when
  unloaded;
* true FSR cell forces: each foot contact split bilinearly onto the foot's 4 cells
  (:func:`nao_sim_bridge.sensors.distribute_to_cells`), so the cells sum to the foot force;
* fallen: base_link origin below ``fallen_torso_height_m`` or torso z axis tilted more than
  ``fallen_tilt_deg`` from vertical (latched by the caller until reset).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from nao_sim_bridge.sensors import cell_rectangle, distribute_to_cells
from nao_sim_bridge.sim_model import SimModel

Array = NDArray[np.float64]


@dataclass(frozen=True)
class ContactState:
    """Floor contact summary at one instant (world frame)."""

    foot_force_n: Array       # (2,) total normal force on left, right foot [N]
    cop_left: Array           # (3,) [m], NaN if the foot is unloaded
    cop_right: Array
    zmp: Array                # (3,) CoP of all floor contacts [m], NaN if airborne
    total_force_n: float      # sum of all floor normal forces [N]
    fsr_true_n: Array         # (8,) noiseless cell forces LFsrFL..RFsrRR [N]


@dataclass(frozen=True)
class GroundTruth:
    """Simulator truth at ``stamp_s`` (see module docstring for definitions)."""

    stamp_s: float
    torso_position: Array             # (3,) [m] world
    torso_quat_wxyz: Array            # (4,)
    torso_linear_velocity: Array      # (3,) [m/s] world axes
    torso_angular_velocity: Array     # (3,) [rad/s] world axes
    torso_linear_velocity_local: Array   # (3,) [m/s] base_link axes
    torso_angular_velocity_local: Array  # (3,) [rad/s] base_link axes
    com: Array                        # (3,) [m] world
    com_velocity: Array               # (3,) [m/s] world
    contacts: ContactState
    joint_position: Array             # (26,) true joint angles [rad]
    joint_velocity: Array             # (26,) true joint velocities [rad/s]
    tilt_rad: float                   # angle between torso z and world z
    fallen: bool                      # latched since the last reset

    @property
    def zmp(self) -> Array:
        return self.contacts.zmp

    @property
    def cop_left(self) -> Array:
        return self.contacts.cop_left

    @property
    def cop_right(self) -> Array:
        return self.contacts.cop_right


class ContactReader:
    """Extracts floor contact forces per foot from ``MjData`` (vectorised, no mj_contactForce).

    The FSR split is :func:`~nao_sim_bridge.sensors.distribute_to_cells` done for all contacts
    of both feet at once (``reference_fsr`` is the plain per-foot version, for tests)."""

    def __init__(self, sim: SimModel) -> None:
        self.sim = sim
        m = sim.model
        self._side = np.full(m.ngeom, -1, dtype=np.int64)
        for side, geoms in enumerate(sim.foot_geoms):
            for g in geoms:
                self._side[g] = side
        self._rects = (cell_rectangle(sim.fsr_xy[:4]), cell_rectangle(sim.fsr_xy[4:]))
        r = np.array(self._rects)                  # (2, 4): x_rear, x_front, y_right, y_left
        # per foot (left, right): cell rectangle origin and size in the foot frame [m], as
        # floats for the per-contact loop of read()
        self._x0, self._dx = r[:, 0].tolist(), (r[:, 1] - r[:, 0]).tolist()
        self._y0, self._dy = r[:, 2].tolist(), (r[:, 3] - r[:, 2]).tolist()
        self._feet = [int(b) for b in sim.foot_body]
        self._floor = sim.floor_geom
        nan3 = np.full(3, np.nan)
        self._empty = ContactState(np.zeros(2), nan3, nan3, nan3, 0.0, np.zeros(8))

    def read(self, data: mujoco.MjData) -> ContactState:
        """Contact state of the current ``data`` (needs forward dynamics: after mj_step/mj_forward).

        A plain loop over the few (typically 2-8) contacts: per-contact numpy calls would cost
        more than the arithmetic."""
        n = data.ncon
        if n == 0:
            return self._empty
        con = data.contact
        floor = self._floor
        geom = con.geom.tolist()
        adr = con.efc_address.tolist()
        pos = con.pos.tolist()
        efc = data.efc_force
        side_of = self._side
        total = 0.0
        zmp = [0.0, 0.0, 0.0]
        foot = [0.0, 0.0]
        cop = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
        loaded: list[tuple[int, float, list[float]]] = []
        for i in range(n):
            g0, g1 = geom[i]
            if adr[i] < 0 or (g0 != floor and g1 != floor):
                continue
            fn = float(efc[adr[i]])
            if not fn > 0.0:
                continue
            p = pos[i]
            total += fn
            zmp[0] += fn * p[0]
            zmp[1] += fn * p[1]
            zmp[2] += fn * p[2]
            s = int(side_of[g1 if g0 == floor else g0])
            if s >= 0:
                foot[s] += fn
                c = cop[s]
                c[0] += fn * p[0]
                c[1] += fn * p[1]
                c[2] += fn * p[2]
                loaded.append((s, fn, p))
        if total <= 1e-9:
            return self._empty
        cops = np.full((2, 3), np.nan)
        for s in (0, 1):
            if foot[s] > 1e-9:
                cops[s] = [v / foot[s] for v in cop[s]]
        fsr = [0.0] * 8
        if loaded:
            xpos, xmat = data.xpos, data.xmat
            frames = [(xpos[b].tolist(), xmat[b].tolist()) for b in self._feet]
            x0, dx, y0, dy = self._x0, self._dx, self._y0, self._dy
            for s, fn, p in loaded:
                o, r = frames[s]                  # r: row-major 3x3 world_R_foot
                rx, ry, rz = p[0] - o[0], p[1] - o[1], p[2] - o[2]
                lx = rx * r[0] + ry * r[3] + rz * r[6]        # local = R^T (p - o)
                ly = rx * r[1] + ry * r[4] + rz * r[7]
                u = min(1.0, max(0.0, (lx - x0[s]) / dx[s]))
                v = min(1.0, max(0.0, (ly - y0[s]) / dy[s]))
                fu = fn * u
                fr = fn - fu
                base = 4 * s
                fsr[base] += fu * v
                fsr[base + 1] += fu - fu * v
                fsr[base + 2] += fr * v
                fsr[base + 3] += fr - fr * v
        return ContactState(np.array(foot), cops[0], cops[1],
                            np.array([v / total for v in zmp]), total, np.array(fsr))

    def reference_fsr(self, data: mujoco.MjData) -> Array:
        """The same cell forces computed foot by foot with distribute_to_cells (slow, for tests)."""
        out = np.zeros(8)
        for i in range(data.ncon):
            c = data.contact[i]
            if self._floor not in (c.geom[0], c.geom[1]) or c.efc_address < 0:
                continue
            other = c.geom[1] if c.geom[0] == self._floor else c.geom[0]
            s = int(self._side[other])
            if s < 0:
                continue
            body = self.sim.foot_body[s]
            local = (c.pos - data.xpos[body]) @ data.xmat[body].reshape(3, 3)
            fn = max(0.0, float(data.efc_force[c.efc_address]))
            out[4 * s:4 * s + 4] += distribute_to_cells(local[None, :2], np.array([fn]),
                                                         self._rects[s])
        return out


def torso_tilt(rot: Array) -> float:
    """Angle [rad] between the body z axis (third column of ``rot``) and the world z axis."""
    return math.acos(max(-1.0, min(1.0, float(rot[2, 2]))))


def is_fallen(height_m: float, tilt_rad: float, min_height_m: float, max_tilt_deg: float) -> bool:
    """Fallen criterion: torso origin too low or torso tilted too far."""
    return height_m < min_height_m or tilt_rad > math.radians(max_tilt_deg)


def read_ground_truth(sim: SimModel, data: mujoco.MjData, contacts: ContactState, stamp_s: float,
                      fallen_latched: bool) -> GroundTruth:
    """Assemble :class:`GroundTruth` (calls ``mj_subtreeVel`` for the CoM velocity)."""
    m = sim.model
    base = sim.base_body
    mujoco.mj_subtreeVel(m, data)
    rot = data.xmat[base].reshape(3, 3)
    fq, fd = sim.free_qpos_adr, sim.free_dof_adr
    v_world = data.qvel[fd:fd + 3].copy()        # free joint: world-frame linear velocity
    w_local = data.qvel[fd + 3:fd + 6].copy()    # free joint: body-frame angular velocity
    tilt = torso_tilt(rot)
    return GroundTruth(
        stamp_s=stamp_s,
        torso_position=data.qpos[fq:fq + 3].copy(),
        torso_quat_wxyz=data.qpos[fq + 3:fq + 7].copy(),
        torso_linear_velocity=v_world,
        torso_angular_velocity=rot @ w_local,
        torso_linear_velocity_local=rot.T @ v_world,
        torso_angular_velocity_local=w_local,
        com=data.subtree_com[base].copy(),
        com_velocity=data.subtree_linvel[base].copy(),
        contacts=contacts,
        joint_position=data.qpos[sim.qpos_adr],
        joint_velocity=data.qvel[sim.dof_adr],
        tilt_rad=tilt,
        fallen=fallen_latched,
    )
