"""Forward kinematics and centre of mass of the NAO, built from the parsed URDF (thesis ch. 6).

Every link and fixed frame ``i`` gets the pose ``T_base_i`` [4×4, m] relative to ``base_link``
(the torso).  With the parent link ``p`` of ``i`` and its joint (origin ``O_i``, unit axis
``a_i``, angle ``q_i`` [rad])

    T_base_i = T_base_p · O_i · Rot(a_i, q_i)              (eq. 6.1–6.8, revolute)
    T_base_i = T_base_p · O_i · Trans(a_i · q_i)           (prismatic; fixed: q_i = 0)

with Rodrigues' formula Rot(a, q) = I + sin q K + (1 − cos q) K², K = [a]×.  ``O_i · K`` and
``O_i · K²`` are precomputed, so the local transforms of all joints are one vectorised
expression; the tree is then composed level by level (one batched matmul per depth).

Centre of mass (eq. 6.13) of a set S of links with masses m_i and CoM c_i (link frame):

    m_S = Σ m_i,   c_S = (1 / m_S) Σ m_i (R_base_i c_i + p_base_i)      [kg], [m in base_link]
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Mapping

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nao_walk.description.robot_model import JOINT_NAMES, MOVING_TYPES, RobotModel

Array = NDArray[np.float64]


def _skew(a: Array) -> Array:
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


class Kinematics:
    """FK of every link/frame and CoM of any link subset for a 26-vector q (JOINT_NAMES order).

    ``q`` is used as given: the RHipYawPitch entry drives the right hip even if it differs from
    LHipYawPitch (use :meth:`with_mimic` to apply the coupling).  Angles [rad], lengths [m],
    masses [kg].
    """

    def __init__(self, model: RobotModel | None = None) -> None:
        self.model = model if model is not None else RobotModel.load()
        m = self.model
        self.joint_names: tuple[str, ...] = m.joint_names
        self._qpos = {name: i for i, name in enumerate(self.joint_names)}
        # Links in breadth-first order from the root; index 0 = root.
        order, depth = [m.root], {m.root: 0}
        children: dict[str, list] = {}
        for joint in m.joints.values():
            children.setdefault(joint.parent, []).append(joint)
        k = 0
        while k < len(order):
            for joint in children.get(order[k], []):
                depth[joint.child] = depth[order[k]] + 1
                order.append(joint.child)
            k += 1
        self.link_names: tuple[str, ...] = tuple(order)
        self.index: dict[str, int] = {n: i for i, n in enumerate(order)}
        n = len(order)
        self._n = n
        origin_r = np.tile(np.eye(3), (n, 1, 1))
        origin_rk = np.zeros((n, 3, 3))
        origin_rk2 = np.zeros((n, 3, 3))
        self._origin_p = np.zeros((n, 3))
        self._prism_axis = np.zeros((n, 3))       # O_R · a for prismatic joints
        self._is_prismatic = np.zeros(n, dtype=bool)
        self._is_rot = np.zeros(n, dtype=bool)
        # q source per link: index into q (own entry or mimic master, with mult/offset)
        self._qsel = np.full(n, len(self.joint_names), dtype=np.intp)   # = not driven
        self._mult = np.ones(n)
        self._offset = np.zeros(n)
        parent = np.zeros(n, dtype=np.intp)
        for name in order[1:]:
            i = self.index[name]
            joint = m.parent_joint(name)
            parent[i] = self.index[joint.parent]
            rot = joint.origin[:3, :3]
            origin_r[i] = rot
            self._origin_p[i] = joint.origin[:3, 3]
            if joint.type not in MOVING_TYPES:
                continue
            if joint.name in self._qpos:
                self._qsel[i] = self._qpos[joint.name]
            elif joint.mimic is not None and joint.mimic[0] in self._qpos:
                self._qsel[i] = self._qpos[joint.mimic[0]]
                self._mult[i], self._offset[i] = joint.mimic[1], joint.mimic[2]
            if joint.type == 'prismatic':
                self._is_prismatic[i] = True
                self._prism_axis[i] = rot @ joint.axis
            else:
                self._is_rot[i] = True
                kmat = _skew(joint.axis)
                origin_rk[i] = rot @ kmat
                origin_rk2[i] = rot @ kmat @ kmat
        self._origin_r, self._origin_rk, self._origin_rk2 = origin_r, origin_rk, origin_rk2
        self._parent = parent
        levels: dict[int, list[int]] = {}
        for name in order[1:]:
            levels.setdefault(depth[name], []).append(self.index[name])
        # Breadth-first order makes every depth level a contiguous index range (a slice).
        self._levels = []
        for _, idx in sorted(levels.items()):
            assert idx == list(range(idx[0], idx[-1] + 1))
            par = parent[np.array(idx, dtype=np.intp)]
            if np.all(par == 0):
                continue                     # children of the root: world = local (root = I)
            self._levels.append((slice(idx[0], idx[-1] + 1), par))
        self._any_prismatic = bool(self._is_prismatic.any())
        # Constant part: fixed joints (and undriven movable ones at 0) are complete here;
        # rows of driven joints get their rotation/translation per call.
        self._template = np.zeros((n, 4, 4))
        self._template[:, 3, 3] = 1.0
        self._template[:, :3, 3] = self._origin_p
        self._template[:, :3, :3] = origin_r
        driven = np.flatnonzero(self._qsel < len(self.joint_names))
        rot = driven[self._is_rot[driven]]
        self._rot_rows = rot
        self._rot_q = self._qsel[rot]
        self._rot_mult, self._rot_offset = self._mult[rot], self._offset[rot]
        # q · 1 + 0 is q exactly: skip the mimic arithmetic when no joint needs it
        self._rot_mimic = bool(np.any(self._rot_mult != 1.0) or np.any(self._rot_offset != 0.0))
        self._rot_r, self._rot_rk, self._rot_rk2 = origin_r[rot], origin_rk[rot], origin_rk2[rot]
        pri = driven[self._is_prismatic[driven]]
        self._pri_rows, self._pri_q = pri, self._qsel[pri]
        self._pri_mult, self._pri_offset = self._mult[pri], self._offset[pri]
        self._pri_p, self._pri_axis = self._origin_p[pri], self._prism_axis[pri]
        self._mass = np.array([m.links[name].mass for name in order])
        self._com_local = np.array([m.links[name].com for name in order])
        self.total_mass: float = float(self._mass.sum())
        self._mimic_pairs = [(self._qpos[j.name], self._qpos[j.mimic[0]], j.mimic[1], j.mimic[2])
                             for j in (m.joints[nm] for nm in self.joint_names)
                             if j.mimic is not None and j.mimic[0] in self._qpos]

    # ------------------------------------------------------------------ input handling
    def check_q(self, q: ArrayLike) -> Array:
        """``q`` as a float array of shape (26,); ValueError on wrong length or NaN/inf."""
        arr = np.asarray(q, dtype=float)
        if arr.shape != (len(self.joint_names),):
            raise ValueError(f'joint vector must have shape ({len(self.joint_names)},), '
                             f'got {arr.shape}')
        if not np.isfinite(arr).all():
            bad = [self.joint_names[i] for i in np.flatnonzero(~np.isfinite(arr))]
            raise ValueError(f'joint vector has non-finite entries for {bad}')
        return arr

    def vector(self, mapping: Mapping[str, float], default: float = 0.0) -> Array:
        """26-vector [rad] from ``{joint name: angle}``; missing joints get ``default``.

        ValueError on unknown names or non-finite values."""
        if not math.isfinite(default):
            raise ValueError(f'default must be finite, got {default}')
        out = np.full(len(self.joint_names), float(default))
        for name, value in mapping.items():
            if name not in self._qpos:
                raise ValueError(f'unknown joint name {name!r}')
            value = float(value)
            if not math.isfinite(value):
                raise ValueError(f'joint {name!r}: non-finite value {value}')
            out[self._qpos[name]] = value
        return out

    def with_mimic(self, q: ArrayLike) -> Array:
        """Copy of ``q`` with every mimic joint set from its master (RHipYawPitch =
        LHipYawPitch · multiplier + offset)."""
        out = self.check_q(q).copy()
        for slave, master, mult, offset in self._mimic_pairs:
            out[slave] = mult * out[master] + offset
        return out

    # ------------------------------------------------------------------ kinematics
    def forward_array(self, q: ArrayLike) -> Array:
        """Poses of all links, shape (n_links, 4, 4), row i = ``T_base_link[i]`` with
        i = ``self.index[name]`` (order ``self.link_names``)."""
        qv = self.check_q(q)
        val = qv[self._rot_q]
        if self._rot_mimic:
            val = val * self._rot_mult + self._rot_offset
        s = np.sin(val)[:, None, None]
        c1 = (1.0 - np.cos(val))[:, None, None]
        local = self._template.copy()
        local[self._rot_rows, :3, :3] = self._rot_r + s * self._rot_rk + c1 * self._rot_rk2
        if self._any_prismatic:
            val_p = qv[self._pri_q] * self._pri_mult + self._pri_offset
            local[self._pri_rows, :3, 3] = self._pri_p + val_p[:, None] * self._pri_axis
        world = local                        # row 0 (root) is the identity already
        for idx, par in self._levels:
            world[idx] = world[par] @ local[idx]
        return world

    def forward(self, q: ArrayLike) -> dict[str, Array]:
        """``{link or frame name: T_base_link_frame (4×4)}`` for every link and fixed frame."""
        world = self.forward_array(q)
        return dict(zip(self.link_names, world))

    def frame(self, q: ArrayLike, name: str) -> Array:
        """Pose 4×4 of one link/frame ``name`` in base_link."""
        if name not in self.index:
            raise ValueError(f'unknown link/frame {name!r}')
        return self.forward_array(q)[self.index[name]].copy()

    def frames(self, q: ArrayLike, names: Iterable[str]) -> dict[str, Array]:
        """Poses of the listed frames only (one FK pass)."""
        idx = self._indices(names)
        world = self.forward_array(q)
        return {self.link_names[i]: world[i] for i in idx}

    def _indices(self, names: Iterable[str]) -> list[int]:
        if isinstance(names, str):
            names = [names]
        out = []
        for name in names:
            if name not in self.index:
                raise ValueError(f'unknown link {name!r}')
            out.append(self.index[name])
        return out

    def link_mask(self, links: Iterable[str]) -> NDArray[np.bool_]:
        """Boolean mask over ``link_names`` for a subset (for repeated :meth:`com` calls)."""
        mask = np.zeros(self._n, dtype=bool)
        mask[self._indices(links)] = True
        return mask

    def com(self, q: ArrayLike, links: Iterable[str] | NDArray[np.bool_] | None = None, *,
            frames: Array | None = None) -> tuple[float, Array]:
        """(mass [kg], CoM [m] in base_link) of all links or of the subset ``links``
        (names or a mask from :meth:`link_mask`), eq. 6.13.

        ``frames``: optional result of :meth:`forward_array` for the same q (skips the FK).
        ValueError if the subset has no mass."""
        world = self.forward_array(q) if frames is None else frames
        if links is None:          # the whole body: the mass is a constant
            return self.total_mass, (self._mass @ self.link_coms(q, frames=world)) / self.total_mass
        if isinstance(links, np.ndarray) and links.dtype == bool:
            mask = links
        else:
            mask = self.link_mask(links)
        mass = self._mass * mask
        total = float(mass.sum())
        if total <= 0.0:
            raise ValueError('selected links have no mass')
        return total, (mass @ self.link_coms(q, frames=world)) / total

    @property
    def masses(self) -> Array:
        """Link masses [kg] in ``link_names`` order (0 for massless frames)."""
        return self._mass.copy()

    def link_coms(self, q: ArrayLike, *, frames: Array | None = None) -> Array:
        """CoM position of every link [m] in base_link, shape (n_links, 3), ``link_names`` order
        (massless frames: their origin)."""
        world = self.forward_array(q) if frames is None else frames
        return np.einsum('nij,nj->ni', world[:, :3, :3], self._com_local) + world[:, :3, 3]

    def subtree_links(self, link: str) -> list[str]:
        """``link`` and every link below it (a sub-chain for :meth:`com`)."""
        return self.model.subtree(link)

    @property
    def lower(self) -> Array:
        """Lower joint limits [rad] in JOINT_NAMES order."""
        return self.model.lower

    @property
    def upper(self) -> Array:
        """Upper joint limits [rad] in JOINT_NAMES order."""
        return self.model.upper


__all__ = ['Kinematics', 'JOINT_NAMES']
