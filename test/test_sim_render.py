"""Headless rendering of the simulated robot (MUJOCO_GL=egl)."""
import os

import numpy as np
import pytest

from nao_sim_bridge.render import FrameRenderer, RenderError, RunRecorder, write_png
from nao_sim_bridge.sim_config import SimConfig
from nao_sim_bridge.sim_robot import SimRobot


@pytest.fixture(scope='module')
def robot():
    os.environ.setdefault('MUJOCO_GL', 'egl')
    return SimRobot(SimConfig.load(noise_enabled=False))


def _renderer(robot, **kw):
    try:
        return FrameRenderer(robot.model, **kw)
    except RenderError as exc:            # no GL back-end on this machine
        pytest.skip(str(exc))


def test_frame_shows_robot_on_floor(robot, tmp_path):
    r = _renderer(robot, width=160, height=120)
    rgb = r.render(robot.data)
    r.close()
    assert rgb.shape == (120, 160, 3) and rgb.dtype == np.uint8
    # The robot (light grey) stands in the middle of the image over the green floor.
    centre = rgb[30:100, 60:100].reshape(-1, 3).astype(int)
    bright = (centre.min(axis=1) > 150).mean()
    assert bright > 0.1
    path = write_png(tmp_path / 'stand.png', rgb)
    assert path.stat().st_size > 1000


def test_run_recorder_png_frames(robot, tmp_path):
    try:
        rec = RunRecorder(robot.model, tmp_path / 'frames', width=80, height=60)
    except RenderError as exc:
        pytest.skip(str(exc))
    for _ in range(3):
        robot.step()
        rec.add(robot.data)
    out = rec.close()
    assert rec.mode == 'png' and len(sorted(out.glob('frame_*.png'))) == 3


def test_render_bag_writes_mp4_and_draws_the_push(tmp_path):
    """A recorded run (synthetic walking bag: torso pose + a lateral push at 0.5 s) to mp4 + PNG frames."""
    import imageio_ffmpeg

    from nao_logger.synthetic import walking_bag
    from nao_sim_bridge.render import read_bag_run, render_bag
    bag = walking_bag(tmp_path / 'bags', duration_s=1.0, push_t_s=0.5, frontal_push_t_s=100.0)
    run = read_bag_run(bag)
    assert len(run.torso) == 100 and len(run.pushes) == 10 and run.pushes[0][3] == 'base_link'
    try:
        video, pngs = render_bag(bag, tmp_path / 'run.mp4', fps=10, width=160, height=120,
                                 png_at_s=[0.2, 0.52])
    except RenderError as exc:
        pytest.skip(str(exc))
    assert video == tmp_path / 'run.mp4' and video.stat().st_size > 1000
    frames = list(imageio_ffmpeg.read_frames(str(video)))
    assert len(frames) - 1 == 10                    # metadata + 10 frames (0.0 .. 0.9 s at 10 fps)
    import matplotlib.image as mpimg
    before, during = (np.asarray(mpimg.imread(p))[..., :3] for p in pngs)
    def red(img):
        return int(((img[..., 0] > 0.6) & (img[..., 1] < 0.3) & (img[..., 2] < 0.3)).sum())
    assert red(before) == 0 and red(during) > 10     # the push arrow appears while the push acts
