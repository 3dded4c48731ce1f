"""Load the package URDF into a ``mujoco.MjSpec`` (generic: no floor, actuators or sensors).

The URDF gets a ``<mujoco><compiler fusestatic="false" discardvisual="false"/></mujoco>``
block so that every URDF link (including massless fixed frames such as ``l_sole``, the FSR
cells, ``imu``, ``CameraTop``) stays a MuJoCo body with the link's name, and visual
primitives stay as non-colliding geoms (MuJoCo gives them contype = conaffinity = 0, group 1;
collision geoms are group 0).  MuJoCo's URDF importer turns ``<mimic>`` into a joint equality
constraint (RHipYawPitch = LHipYawPitch).  MuJoCo stores each body inertia diagonalised
(``body_inertia`` principal moments [kg m²] in the frame ``body_iquat``); see
:func:`body_inertia_matrix`.

The root link ``base_link`` is welded to the world unless ``floating_base=True``, which adds a
free joint named :data:`FREE_JOINT` to it (qpos = position [m] + quaternion w, x, y, z).
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

FREE_JOINT = 'floating_base'
ROOT_BODY = 'base_link'


def _urdf_text(urdf: str | Path | None) -> str:
    if urdf is None:
        from nao_walk.description.resources import urdf_path
        return urdf_path().read_text(encoding='utf-8')
    if isinstance(urdf, Path):
        return urdf.read_text(encoding='utf-8')
    if urdf.lstrip().startswith('<'):
        return urdf
    return Path(urdf).read_text(encoding='utf-8')


def mujoco_urdf_text(urdf: str | Path | None = None) -> str:
    """URDF text with the MuJoCo compiler block (fusestatic off, visuals kept) injected."""
    text = _urdf_text(urdf)
    try:
        robot = ET.fromstring(text)
    except ET.ParseError as exc:
        from nao_walk.description.robot_model import UrdfError
        raise UrdfError(f'URDF is not well-formed XML: {exc}') from exc
    block = robot.find('mujoco')
    if block is None:
        block = ET.Element('mujoco')
        robot.insert(0, block)
    compiler = block.find('compiler')
    if compiler is None:
        compiler = ET.SubElement(block, 'compiler')
    compiler.set('fusestatic', 'false')
    compiler.set('discardvisual', 'false')
    return ET.tostring(robot, encoding='unicode')


def spec_from_urdf(urdf_text_or_path: str | Path | None = None, *,
                   floating_base: bool = False):
    """``mujoco.MjSpec`` of the URDF (text, path, or None = package URDF).

    All links are kept as bodies (fixed frames included); ``floating_base`` adds a free joint
    :data:`FREE_JOINT` on ``base_link``.  Callers add floor, actuators, sensors, then
    ``spec.compile()``.
    """
    import mujoco

    spec = mujoco.MjSpec.from_string(mujoco_urdf_text(urdf_text_or_path))
    if floating_base:
        root = spec.body(ROOT_BODY)
        if root is None:
            raise ValueError(f'URDF has no body {ROOT_BODY!r} for the free joint')
        root.add_freejoint(name=FREE_JOINT)
    return spec


def body_inertia_matrix(model, body: int | str) -> NDArray[np.float64]:
    """Full 3×3 inertia [kg m²] of a compiled model's body about its CoM, in body axes
    (reconstructed from MuJoCo's diagonal ``body_inertia`` and ``body_iquat``)."""
    import mujoco

    bid = body if isinstance(body, int) else model.body(body).id
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, model.body_iquat[bid])
    rot = rot.reshape(3, 3)
    return rot @ np.diag(model.body_inertia[bid]) @ rot.T
