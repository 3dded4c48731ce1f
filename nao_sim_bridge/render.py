"""Offscreen rendering of the simulated NAO to PNG frames or an mp4 (``MUJOCO_GL=egl`` headless).

Command line: ``python -m nao_sim_bridge.render standing.png [--seconds 1.0]`` renders the
standing robot after ``seconds`` of simulation; ``--record DIR_OR_MP4`` records the whole run;
``python -m nao_sim_bridge.render --bag BAG run.mp4 [--png-at T]`` renders a recorded run (below).

:class:`FrameRenderer` renders RGB images from a free camera that follows ``base_link`` and can draw
pushes as arrows; :class:`RunRecorder` writes every n-th cycle of a run to ``<dir>/frame_00000.png`` ...
or, for an ``.mp4`` path, an H.264 video through the ffmpeg that the ``imageio-ffmpeg`` package bundles.
PNGs are written with matplotlib (Agg, no display needed).

Video of a recorded run (:func:`render_bag`, used by ``nao_scenario --video``): the bag's
``/sim/ground_truth/torso`` (base_link pose) and ``/joint_states`` set the model's ``qpos`` (zero-order
hold at each video frame, ``mj_kinematics`` only: no physics is re-run), ``/sim/push`` (WrenchStamped,
``frame_id = body@duration_s[@axes]``) draws a red arrow pointing at the pushed body while the push acts,
``ARROW_M_PER_N`` long per newton. Frame k shows bag time ``t_0 + k / fps`` (t_0 = first ground-truth stamp).
"""
from __future__ import annotations

import os
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

os.environ.setdefault('MUJOCO_GL', 'egl')   # read when mujoco is imported: headless unless told otherwise

import mujoco  # noqa: E402
import numpy as np
from numpy.typing import NDArray


class RenderError(RuntimeError):
    """Rendering is unavailable (no GL context) or an output cannot be written."""


def write_png(path: str | Path, rgb: NDArray[np.uint8]) -> Path:
    """Write an (H, W, 3) uint8 image as PNG."""
    import matplotlib
    matplotlib.use('Agg', force=False)
    import matplotlib.image as mpimg
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mpimg.imsave(path, rgb)
    return path


class FrameRenderer:
    """RGB frames of a model from a camera following ``track_body`` (default base_link)."""

    def __init__(self, model: mujoco.MjModel, width: int = 640, height: int = 480, *,
                 track_body: str = 'base_link', distance_m: float = 1.1,
                 azimuth_deg: float = 150.0, elevation_deg: float = -12.0) -> None:
        os.environ.setdefault('MUJOCO_GL', 'egl')
        width = min(width, int(model.vis.global_.offwidth))
        height = min(height, int(model.vis.global_.offheight))
        try:
            self.renderer = mujoco.Renderer(model, height=height, width=width)
        except Exception as exc:  # noqa: BLE001 - GL back-end missing
            raise RenderError(f'cannot create an offscreen GL context ({exc}); '
                              'set MUJOCO_GL=egl or osmesa') from exc
        self.model = model
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.distance = distance_m
        self.camera.azimuth = azimuth_deg
        self.camera.elevation = elevation_deg
        self._body = model.body(track_body).id
        self.option = mujoco.MjvOption()
        self.option.geomgroup[0] = 0       # collision geoms duplicate the URDF visuals (group 1);
                                           # the floor is group 2

    def render(self, data: mujoco.MjData, arrows: list[tuple[NDArray, NDArray]] = ()) -> NDArray[np.uint8]:
        """Current frame (H, W, 3) uint8; the camera looks at the tracked body (at 0.22 m height).

        ``arrows``: (tail, head) world points [m] drawn as red arrows (pushes)."""
        pos = data.xpos[self._body]
        self.camera.lookat[:] = (pos[0], pos[1], 0.22)
        self.renderer.update_scene(data, camera=self.camera, scene_option=self.option)
        scene = self.renderer.scene
        for tail, head in arrows:
            if scene.ngeom >= scene.maxgeom:
                break
            geom = scene.geoms[scene.ngeom]
            mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_ARROW, np.zeros(3), np.zeros(3), np.eye(3).ravel(),
                                np.array([0.9, 0.1, 0.1, 1.0], dtype=np.float32))
            mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_ARROW, 0.02, np.asarray(tail, float),
                                 np.asarray(head, float))
            scene.ngeom += 1
        return self.renderer.render().copy()

    def close(self) -> None:
        self.renderer.close()


class RunRecorder:
    """Records a run: PNG frames into a directory, or an mp4 when ``path`` ends in .mp4 and
    ffmpeg exists (``self.mode`` tells which: 'png' or 'mp4')."""

    def __init__(self, model: mujoco.MjModel, path: str | Path, *, fps: float = 25.0,
                 width: int = 640, height: int = 480) -> None:
        self.path = Path(path)
        self.fps = fps
        self.frames = 0
        self.frame_renderer = FrameRenderer(model, width, height)
        self._proc: subprocess.Popen | None = None
        ffmpeg = _ffmpeg()
        if self.path.suffix == '.mp4' and ffmpeg:
            self.mode = 'mp4'
            self.path.parent.mkdir(parents=True, exist_ok=True)
            h, w = self.frame_renderer.renderer.height, self.frame_renderer.renderer.width
            self._proc = subprocess.Popen(
                [ffmpeg, '-loglevel', 'error', '-y', '-f', 'rawvideo', '-pix_fmt', 'rgb24',
                 '-s', f'{w}x{h}', '-r', str(fps), '-i', '-', '-pix_fmt', 'yuv420p',
                 '-vcodec', 'libx264', str(self.path)], stdin=subprocess.PIPE)
        else:
            self.mode = 'png'
            if self.path.suffix == '.mp4':
                self.path = self.path.with_suffix('')
            self.path.mkdir(parents=True, exist_ok=True)

    def add(self, data: mujoco.MjData, arrows: list[tuple[NDArray, NDArray]] = ()) -> NDArray[np.uint8]:
        """Render and store one frame; returns it."""
        rgb = self.frame_renderer.render(data, arrows)
        if self._proc is not None and self._proc.stdin is not None:
            self._proc.stdin.write(rgb.tobytes())
        else:
            write_png(self.path / f'frame_{self.frames:05d}.png', rgb)
        self.frames += 1
        return rgb

    def close(self) -> Path:
        """Finish the file(s); returns the mp4 path or the frame directory."""
        if self._proc is not None:
            assert self._proc.stdin is not None
            self._proc.stdin.close()
            if self._proc.wait() != 0:
                raise RenderError(f'ffmpeg failed writing {self.path}')
            self._proc = None
        self.frame_renderer.close()
        return self.path


def _ffmpeg() -> str | None:
    """ffmpeg executable: the one bundled by imageio-ffmpeg (pip-only), else one on PATH."""
    try:
        import imageio_ffmpeg
        return imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError):
        return shutil.which('ffmpeg')


ARROW_M_PER_N = 0.03      # push arrow length per force [m/N]
ARROW_MAX_M = 0.5
ARROW_GAP_M = 0.06        # the arrow head stops this far from the pushed body's origin (outside the torso)


@dataclass
class BagRun:
    """What :func:`render_bag` needs of a bag: time-sorted samples (t [ns] first)."""

    torso: list[tuple[int, NDArray, NDArray]]          # (t, position (3,), quaternion wxyz)
    joints: list[tuple[int, dict[str, float]]]          # (t, name -> angle [rad])
    pushes: list[tuple[int, int, NDArray, str]]         # (start, end [ns], force (3,) [N] world, body)


def yaw_wxyz(q: NDArray) -> float:
    """Yaw [rad] of a quaternion (w, x, y, z)."""
    w, x, y, z = q
    return float(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def read_bag_run(bag: str | Path) -> BagRun:
    """Torso poses, joint angles and pushes of a recorded run (rosbags reader)."""
    from rosbags.highlevel import AnyReader

    from nao_walk.interfaces.push import PushFormatError, heading_to_world, parse_push_frame
    run = BagRun([], [], [])
    topics = {'/sim/ground_truth/torso', '/joint_states', '/sim/push'}
    with AnyReader([Path(bag)]) as reader:
        conns = [c for c in reader.connections if c.topic in topics]
        for conn, t, raw in reader.messages(connections=conns):
            m = reader.deserialize(raw, conn.msgtype)
            if conn.topic == '/joint_states':
                run.joints.append((t, dict(zip(m.name, (float(x) for x in m.position)))))
            elif conn.topic == '/sim/ground_truth/torso':
                p, q = m.pose.pose.position, m.pose.pose.orientation
                run.torso.append((t, np.array([p.x, p.y, p.z]), np.array([q.w, q.x, q.y, q.z])))
            else:
                f = m.wrench.force
                try:
                    frame = parse_push_frame(m.header.frame_id)
                except PushFormatError:
                    continue
                force = np.array([f.x, f.y, f.z])
                if frame.axes == 'heading' and run.torso:
                    q = run.torso[-1][2]
                    force = np.array(heading_to_world(tuple(force), yaw_wxyz(q)))
                end = t + int((frame.duration_s or 0.1) * 1e9)
                if np.linalg.norm(force) > 0:
                    run.pushes.append((t, end, force, frame.body or 'base_link'))
    if not run.torso:
        raise RenderError(f'{bag} has no /sim/ground_truth/torso: nothing to render')
    return run


def _arrows(run: BagRun, t: int, model: mujoco.MjModel, data: mujoco.MjData) -> list[tuple[NDArray, NDArray]]:
    out = []
    for start, end, force, body in run.pushes:
        if start <= t <= end:
            try:
                head = data.xpos[model.body(body).id].copy()
            except KeyError:
                head = data.xpos[model.body('base_link').id].copy()
            length = min(ARROW_MAX_M, ARROW_M_PER_N * float(np.linalg.norm(force)))
            direction = force / np.linalg.norm(force)
            head = head - direction * ARROW_GAP_M
            out.append((head - direction * length, head))
    return out


def render_bag(bag: str | Path, out: str | Path, *, fps: float = 25.0, width: int = 640, height: int = 480,
               png_at_s: list[float] = (), t0_s: float | None = None) -> tuple[Path, list[Path]]:
    """Render the recorded run into ``out`` (.mp4 or a frame directory); also PNGs at ``png_at_s``
    [s after ``t0_s``, the scenario start in bag time; default the first torso sample] next to it.
    Returns (video path, PNG paths)."""
    from nao_sim_bridge.sim_config import SimConfig
    from nao_sim_bridge.sim_model import build
    run = read_bag_run(bag)
    sim = build(SimConfig.load(noise_enabled=False))
    model, data = sim.model, mujoco.MjData(sim.model)
    qpos_of = dict(zip(sim.joint_names, (int(a) for a in sim.qpos_adr)))
    recorder = RunRecorder(model, out, fps=fps, width=width, height=height)
    t0, t_end = run.torso[0][0], run.torso[-1][0]
    origin = int(t0_s * 1e9) if t0_s is not None else t0
    step = int(1e9 / fps)
    wanted = sorted(int(origin + s * 1e9) for s in png_at_s)
    pngs: list[Path] = []
    it, ij = 0, 0
    free = sim.free_qpos_adr
    t = t0
    while t <= t_end:
        while it + 1 < len(run.torso) and run.torso[it + 1][0] <= t:
            it += 1
        while ij < len(run.joints) and run.joints[ij][0] <= t:
            for name, q in run.joints[ij][1].items():
                if name in qpos_of and np.isfinite(q):
                    data.qpos[qpos_of[name]] = q
            ij += 1
        data.qpos[free:free + 3] = run.torso[it][1]
        data.qpos[free + 3:free + 7] = run.torso[it][2]
        mujoco.mj_kinematics(model, data)
        rgb = recorder.add(data, _arrows(run, t, model, data))
        while wanted and wanted[0] <= t:
            wanted.pop(0)
            pngs.append(write_png(Path(out).with_name(f'{Path(out).stem}_t{(t - origin) / 1e9:06.2f}s.png'), rgb))
        t += step
    return recorder.close(), pngs


def main(argv: list[str] | None = None) -> None:
    """Render the standing robot to a PNG (and optionally record the run)."""
    import argparse
    parser = argparse.ArgumentParser(description='Render the simulated NAO standing, or a recorded run (--bag).')
    parser.add_argument('png', help='output PNG path (with --bag: the .mp4)')
    parser.add_argument('--bag', default='', help='render this recorded run into the output .mp4')
    parser.add_argument('--png-at', type=float, action='append', default=[],
                        help='with --bag: also save the frame at this time [s after --t0] as PNG')
    parser.add_argument('--t0', type=float, default=None,
                        help='with --bag: scenario start in bag time [s] (default: the first torso sample)')
    parser.add_argument('--seconds', type=float, default=1.0, help='sim time before the shot')
    parser.add_argument('--record', default='', help='also record every 4th cycle here')
    parser.add_argument('--width', type=int, default=640)
    parser.add_argument('--height', type=int, default=480)
    args = parser.parse_args(argv)
    if args.bag:
        video, pngs = render_bag(args.bag, args.png, width=args.width, height=args.height, png_at_s=args.png_at,
                                 t0_s=args.t0)
        print('wrote', video, *pngs)
        return
    from nao_sim_bridge.sim_robot import SimRobot
    robot = SimRobot()
    recorder = RunRecorder(robot.model, args.record) if args.record else None
    for k in range(int(round(args.seconds / robot.config.dcm_cycle_s))):
        robot.step()
        if recorder is not None and k % 4 == 0:
            recorder.add(robot.data)
    if recorder is not None:
        print('recorded', recorder.close())
    frames = FrameRenderer(robot.model, args.width, args.height)
    print('wrote', write_png(args.png, frames.render(robot.data)))
    frames.close()


if __name__ == '__main__':
    main()
