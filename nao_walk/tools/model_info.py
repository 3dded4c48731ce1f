"""``nao_model_info``: load the NAO URDF, print its facts, compile it in MuJoCo, render a PNG.

Prints joint count, DoF, total mass [kg], zero-pose and standing-pose CoM [m] (base_link and
above the sole), sole depth below the torso [m], leg length [m], MuJoCo's nbody/njnt/total
mass. Renders the zero pose to ``runs/model_info.png`` when offscreen rendering works
(``MUJOCO_GL=egl``); a missing renderer is reported, never fatal.
"""
from __future__ import annotations

import argparse
import os
import struct
import sys
import zlib
from pathlib import Path

import numpy as np

from nao_walk.kinematics.body import Kinematics
from nao_walk.description.names import standing_posture
from nao_walk.description.resources import urdf_path
from nao_walk.description.robot_model import MOVING_TYPES, RobotModel


def write_png(path: Path, rgb: np.ndarray) -> None:
    """Write an (H, W, 3) uint8 image as PNG (zlib only)."""
    height, width, _ = rgb.shape
    raw = b''.join(b'\x00' + rgb[row].tobytes() for row in range(height))

    def chunk(tag: bytes, data: bytes) -> bytes:
        return (struct.pack('>I', len(data)) + tag + data
                + struct.pack('>I', zlib.crc32(tag + data) & 0xFFFFFFFF))

    png = (b'\x89PNG\r\n\x1a\n'
           + chunk(b'IHDR', struct.pack('>IIBBBBB', width, height, 8, 2, 0, 0, 0))
           + chunk(b'IDAT', zlib.compress(raw, 6)) + chunk(b'IEND', b''))
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(png)


def summary(kin: Kinematics) -> list[str]:
    """Human-readable model facts computed from the URDF."""
    model = kin.model
    moving = [j for j in model.joints.values() if j.type in MOVING_TYPES]
    dof = sum(1 for j in moving if j.mimic is None)
    zero = np.zeros(len(kin.joint_names))
    frames0 = kin.forward(zero)
    mass, com0 = kin.com(zero)
    sole0 = frames0['l_sole'][:3, 3]
    hip0 = frames0['LPelvis'][:3, 3]
    lines = [
        f'URDF                : {urdf_path()} (robot {model.name})',
        f'links / joints      : {len(model.links)} links, {len(model.joints)} joints '
        f'({len(moving)} movable, {len(model.joints) - len(moving)} fixed frames)',
        f'DoF                 : {dof} (RHipYawPitch mimics LHipYawPitch)',
        f'total mass          : {mass:.5f} kg',
        f'zero-pose CoM       : {np.array2string(com0, precision=5)} m in base_link',
        f'sole below torso    : {-sole0[2]:.5f} m (zero pose)',
        f'leg length hip-sole : {np.linalg.norm(hip0 - sole0):.5f} m',
    ]
    try:
        q = standing_posture()
        frames = kin.forward(q)
        _, com = kin.com(q)
        rel = com - frames['l_sole'][:3, 3]
        lines.append(f'standing-pose CoM   : {np.array2string(com, precision=5)} m in base_link, '
                     f'{rel[2]:.4f} m above the sole, {rel[0] * 1000:.1f} mm ahead of the ankle')
    except (KeyError, ValueError) as exc:
        lines.append(f'standing pose       : unavailable ({exc})')
    return lines


def mujoco_summary(out_png: Path | None) -> list[str]:
    """Compile the URDF in MuJoCo; render the zero pose to ``out_png`` if possible."""
    try:
        import mujoco
    except Exception as exc:  # noqa: BLE001 - e.g. a broken MUJOCO_GL backend fails on import
        return [f'MuJoCo              : not importable ({type(exc).__name__}: {exc}; '
                f'MUJOCO_GL={os.environ.get("MUJOCO_GL", "")!r}, try MUJOCO_GL=egl)']
    from nao_walk.description.mujoco_spec import spec_from_urdf
    spec = spec_from_urdf()
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    lines = [f'MuJoCo {mujoco.__version__:<12} : nbody {model.nbody}, njnt {model.njnt}, '
             f'nq {model.nq}, neq {model.neq}, total mass {model.body_mass.sum():.5f} kg']
    if out_png is None:
        return lines
    try:
        sole_z = data.xpos[model.body('l_sole').id][2]
        spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.5, 0.5, 0.01],
                                pos=[0, 0, sole_z - 0.001], rgba=[0.35, 0.45, 0.35, 1])
        spec.worldbody.add_light(pos=[0.5, -0.5, 1.5], dir=[-0.3, 0.3, -1.0],
                                 diffuse=[0.8, 0.8, 0.8])
        model = spec.compile()
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        renderer = mujoco.Renderer(model, 240, 320)
        cam = mujoco.MjvCamera()
        cam.lookat[:] = [0.0, 0.0, -0.1]
        cam.distance, cam.azimuth, cam.elevation = 1.0, 150.0, -15.0
        renderer.update_scene(data, camera=cam)
        write_png(out_png, renderer.render())
        renderer.close()
        lines.append(f'render              : {out_png}')
    except Exception as exc:  # noqa: BLE001 - any GL failure must not fail the demo
        lines.append(f'render              : unavailable ({type(exc).__name__}: {exc}); '
                     'set MUJOCO_GL=egl for headless rendering')
    return lines


def main(args: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='nao_model_info', description=__doc__.splitlines()[0])
    parser.add_argument('--png', default='runs/model_info.png', help='render output path')
    parser.add_argument('--no-render', action='store_true', help='skip the PNG')
    ns = parser.parse_args(args)
    kin = Kinematics(RobotModel.load())
    for line in summary(kin):
        print(line)
    for line in mujoco_summary(None if ns.no_render else Path(ns.png)):
        print(line)
    return 0


if __name__ == '__main__':
    sys.exit(main())
