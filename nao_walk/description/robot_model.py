"""URDF parser for the NAO description (``urdf/nao_v33.urdf``): joints, links, masses.

Pure ``xml.etree`` + numpy. Units as in URDF: lengths [m], angles [rad], masses [kg],
inertia [kg m²] about the link CoM in link axes, velocity limits [rad/s], effort limits [N m].

``Joint.origin`` is the 4×4 transform parent-link → joint frame at q = 0
(``T_parent_child(q) = origin · R(axis, q)`` for revolute joints).
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from nao_walk.description import transforms as tf

JOINT_NAMES: tuple[str, ...] = (
    'HeadYaw', 'HeadPitch', 'LShoulderPitch', 'LShoulderRoll', 'LElbowYaw', 'LElbowRoll',
    'LWristYaw', 'LHand', 'LHipYawPitch', 'LHipRoll', 'LHipPitch', 'LKneePitch', 'LAnklePitch',
    'LAnkleRoll', 'RHipYawPitch', 'RHipRoll', 'RHipPitch', 'RKneePitch', 'RAnklePitch',
    'RAnkleRoll', 'RShoulderPitch', 'RShoulderRoll', 'RElbowYaw', 'RElbowRoll', 'RWristYaw',
    'RHand')
"""The 26 joint names in NAOqi order (RHipYawPitch mimics LHipYawPitch: 25 DoF)."""

MOVING_TYPES = ('revolute', 'continuous', 'prismatic')
KNOWN_TYPES = MOVING_TYPES + ('fixed',)


class UrdfError(ValueError):
    """The URDF text is malformed or does not describe the expected robot."""


@dataclass(frozen=True)
class Joint:
    """One URDF joint. ``origin``: 4×4 parent → joint frame; ``axis``: unit (3,) in the joint
    frame; limits [rad] (or [m]), ``velocity`` [rad/s], ``effort`` [N m]; ``mimic`` =
    (master joint, multiplier, offset) or None. Fixed joints have axis (0,0,0), limits 0."""
    name: str
    type: str
    parent: str
    child: str
    origin: NDArray[np.float64]
    axis: NDArray[np.float64]
    lower: float
    upper: float
    velocity: float
    effort: float
    mimic: tuple[str, float, float] | None


@dataclass(frozen=True)
class Link:
    """One URDF link: ``mass`` [kg], ``com`` (3,) [m] in link frame, ``inertia`` 3×3 [kg m²]
    about the CoM in link axes (zeros for massless frames)."""
    name: str
    mass: float
    com: NDArray[np.float64]
    inertia: NDArray[np.float64]


def _floats(text: str | None, count: int, what: str, default: str | None = None) -> list[float]:
    if text is None:
        if default is None:
            raise UrdfError(f'{what}: missing')
        text = default
    try:
        values = [float(v) for v in text.split()]
    except ValueError as exc:
        raise UrdfError(f'{what}: not numbers: {text!r}') from exc
    if len(values) != count or not all(math.isfinite(v) for v in values):
        raise UrdfError(f'{what}: need {count} finite numbers, got {text!r}')
    return values


def _attr_float(elem: ET.Element | None, key: str, what: str, default: float | None = None
                ) -> float:
    if elem is None or elem.get(key) is None:
        if default is None:
            raise UrdfError(f'{what}: attribute {key!r} missing')
        return default
    return _floats(elem.get(key), 1, f'{what} {key}')[0]


def _origin(elem: ET.Element | None, what: str) -> NDArray[np.float64]:
    if elem is None:
        return np.eye(4)
    xyz = _floats(elem.get('xyz'), 3, f'{what} origin xyz', '0 0 0')
    rpy = _floats(elem.get('rpy'), 3, f'{what} origin rpy', '0 0 0')
    return tf.from_rpy_xyz(rpy, xyz)


def _parse_link(elem: ET.Element) -> Link:
    name = elem.get('name')
    if not name:
        raise UrdfError('link without name')
    inertial = elem.find('inertial')
    if inertial is None:
        return Link(name, 0.0, np.zeros(3), np.zeros((3, 3)))
    what = f'link {name!r} inertial'
    origin = _origin(inertial.find('origin'), what)
    mass = _attr_float(inertial.find('mass'), 'value', what + ' mass')
    if mass < 0.0:
        raise UrdfError(f'{what}: negative mass {mass}')
    ie = inertial.find('inertia')
    if ie is None:
        raise UrdfError(f'{what}: <inertia> missing')
    v = {k: _attr_float(ie, k, what) for k in ('ixx', 'ixy', 'ixz', 'iyy', 'iyz', 'izz')}
    inertia = np.array([[v['ixx'], v['ixy'], v['ixz']],
                        [v['ixy'], v['iyy'], v['iyz']],
                        [v['ixz'], v['iyz'], v['izz']]])
    rot = origin[:3, :3]
    # Express the tensor in link axes (URDF allows a rotated inertial frame).
    return Link(name, mass, origin[:3, 3].copy(), rot @ inertia @ rot.T)


def _parse_joint(elem: ET.Element) -> Joint:
    name = elem.get('name')
    if not name:
        raise UrdfError('joint without name')
    jtype = elem.get('type')
    if jtype not in KNOWN_TYPES:
        raise UrdfError(f'joint {name!r}: unsupported type {jtype!r}')
    parent, child = elem.find('parent'), elem.find('child')
    if parent is None or not parent.get('link') or child is None or not child.get('link'):
        raise UrdfError(f'joint {name!r}: parent/child link missing')
    origin = _origin(elem.find('origin'), f'joint {name!r}')
    lower = upper = velocity = effort = 0.0
    axis = np.zeros(3)
    if jtype in MOVING_TYPES:
        axis_elem = elem.find('axis')
        axis = np.array(_floats(None if axis_elem is None else axis_elem.get('xyz'), 3,
                                f'joint {name!r} axis', '1 0 0'))
        norm = float(np.linalg.norm(axis))
        if norm < 1e-9:
            raise UrdfError(f'joint {name!r}: zero axis')
        axis = axis / norm
        limit = elem.find('limit')
        if jtype == 'continuous':
            lower, upper = -math.inf, math.inf
            velocity = _attr_float(limit, 'velocity', f'joint {name!r} limit', math.inf)
            effort = _attr_float(limit, 'effort', f'joint {name!r} limit', math.inf)
        else:
            if limit is None:
                raise UrdfError(f'joint {name!r}: <limit> required for {jtype}')
            lower = _attr_float(limit, 'lower', f'joint {name!r} limit', 0.0)
            upper = _attr_float(limit, 'upper', f'joint {name!r} limit', 0.0)
            velocity = _attr_float(limit, 'velocity', f'joint {name!r} limit')
            effort = _attr_float(limit, 'effort', f'joint {name!r} limit')
            if lower > upper:
                raise UrdfError(f'joint {name!r}: lower {lower} > upper {upper}')
    mimic = None
    mimic_elem = elem.find('mimic')
    if mimic_elem is not None:
        master = mimic_elem.get('joint')
        if not master:
            raise UrdfError(f'joint {name!r}: mimic without joint')
        mimic = (master, _attr_float(mimic_elem, 'multiplier', f'joint {name!r} mimic', 1.0),
                 _attr_float(mimic_elem, 'offset', f'joint {name!r} mimic', 0.0))
    return Joint(name, jtype, parent.get('link'), child.get('link'), origin, axis,
                 lower, upper, velocity, effort, mimic)


class RobotModel:
    """Parsed URDF tree: ``joints``/``links`` by name, root link, limits in JOINT_NAMES order."""

    def __init__(self, urdf_text: str, joint_names: tuple[str, ...] = JOINT_NAMES) -> None:
        try:
            root_elem = ET.fromstring(urdf_text)
        except ET.ParseError as exc:
            raise UrdfError(f'URDF is not well-formed XML: {exc}') from exc
        if root_elem.tag != 'robot':
            raise UrdfError(f'root element is <{root_elem.tag}>, expected <robot>')
        self.urdf_text = urdf_text
        self.name = root_elem.get('name', '')
        self.links: dict[str, Link] = {}
        for elem in root_elem.findall('link'):
            link = _parse_link(elem)
            if link.name in self.links:
                raise UrdfError(f'duplicate link {link.name!r}')
            self.links[link.name] = link
        self.joints: dict[str, Joint] = {}
        self._parent_joint: dict[str, Joint] = {}
        for elem in root_elem.findall('joint'):
            joint = _parse_joint(elem)
            if joint.name in self.joints:
                raise UrdfError(f'duplicate joint {joint.name!r}')
            for link in (joint.parent, joint.child):
                if link not in self.links:
                    raise UrdfError(f'joint {joint.name!r} refers to unknown link {link!r}')
            if joint.child in self._parent_joint:
                raise UrdfError(f'link {joint.child!r} has two parent joints')
            self.joints[joint.name] = joint
            self._parent_joint[joint.child] = joint
        roots = [n for n in self.links if n not in self._parent_joint]
        if len(roots) != 1:
            raise UrdfError(f'URDF must have exactly one root link, found {roots}')
        self.root: str = roots[0]
        self._check_tree()
        for joint in self.joints.values():
            if joint.mimic is not None and joint.mimic[0] not in self.joints:
                raise UrdfError(f'joint {joint.name!r} mimics unknown joint {joint.mimic[0]!r}')
        missing = [n for n in joint_names if n not in self.joints
                   or self.joints[n].type not in MOVING_TYPES]
        if missing:
            raise UrdfError(f'URDF lacks movable joints {missing}')
        self.joint_names: tuple[str, ...] = tuple(joint_names)
        sel = [self.joints[n] for n in self.joint_names]
        self.lower = np.array([j.lower for j in sel])
        self.upper = np.array([j.upper for j in sel])
        self.velocity_limit = np.array([j.velocity for j in sel])
        self.effort_limit = np.array([j.effort for j in sel])
        self.total_mass: float = float(sum(link.mass for link in self.links.values()))

    def _check_tree(self) -> None:
        for name in self.links:
            seen, cur = set(), name
            while cur in self._parent_joint:
                if cur in seen:
                    raise UrdfError(f'kinematic loop through link {cur!r}')
                seen.add(cur)
                cur = self._parent_joint[cur].parent

    @classmethod
    def load(cls, path: str | Path | None = None) -> 'RobotModel':
        """Parse the URDF at ``path`` (default: the package's ``urdf/nao_v33.urdf``)."""
        if path is None:
            from nao_walk.description.resources import urdf_path
            path = urdf_path()
        try:
            text = Path(path).read_text(encoding='utf-8')
        except OSError as exc:
            raise UrdfError(f'cannot read URDF {path}: {exc}') from exc
        return cls(text)

    def parent_joint(self, link: str) -> Joint | None:
        """Joint whose child is ``link`` (None for the root)."""
        if link not in self.links:
            raise ValueError(f'unknown link {link!r}')
        return self._parent_joint.get(link)

    def _path_to_root(self, link: str) -> list[Joint]:
        if link not in self.links:
            raise ValueError(f'unknown link {link!r}')
        path = []
        while link in self._parent_joint:
            joint = self._parent_joint[link]
            path.append(joint)
            link = joint.parent
        return path                                  # tip first

    def chain(self, from_link: str, to_link: str) -> list[Joint]:
        """Joints from ``from_link`` down to ``to_link`` (root side first).

        ``from_link`` must be an ancestor of (or equal to) ``to_link``; ValueError otherwise.
        """
        path = self._path_to_root(to_link)
        if from_link not in self.links:
            raise ValueError(f'unknown link {from_link!r}')
        out = []
        for joint in path:
            if joint.child == from_link:
                break
            out.append(joint)
        else:
            if from_link != self.root:
                raise ValueError(f'{from_link!r} is not an ancestor of {to_link!r}')
        if to_link == from_link:
            return []
        return out[::-1]

    def subtree(self, link: str) -> list[str]:
        """Names of ``link`` and all links below it."""
        if link not in self.links:
            raise ValueError(f'unknown link {link!r}')
        out, stack = [], [link]
        while stack:
            cur = stack.pop()
            out.append(cur)
            stack.extend(j.child for j in self.joints.values() if j.parent == cur)
        return out
