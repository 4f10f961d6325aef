"""The episode video: phases, the labelled frame's panels, the MP4 (size, frames, width) and its GIF fallback."""

import gymnasium as gym
import imageio.v2 as imageio
import numpy as np
import pytest

import sonobot.env  # noqa: F401
from sonobot.baselines.scripted import PrivilegedController
from sonobot.env.render import SceneViewConfig, scene_view
from sonobot.env.task import SuccessConfig
from sonobot.viz.video import (FRAME_SIZE, MEASURED_COLOUR, PHASES, EpisodeRecorder, EpisodeTrace, FrameDrawer, VideoConfig,
                               VideoWriter, desired_normal_force, phase_of)

SMALL = dict(image_size=64, max_episode_seconds=1.5)


def test_phases_follow_the_measured_info_and_read_privileged_truth_where_the_env_keeps_it():
    base = {"safety_violation": None, "is_success": False, "contact_ok": False, "normal_force": 0.0}
    assert phase_of(dict(base, in_contact=False)) == "approach"
    assert phase_of(dict(base, in_contact=True)) == "contact"
    assert phase_of(dict(base, privileged={"in_contact": True})) == "contact"  # the layout with info["privileged"]
    assert phase_of(dict(base, normal_force=4.0)) == "contact"  # no contact flag at all: the measured force
    assert phase_of(dict(base, contact_ok=True, in_contact=True)) == "imaging"
    assert phase_of(dict(base, contact_ok=True, is_success=True)) == "success"
    assert phase_of(dict(base, is_success=True, safety_violation="force_limit")) == "safety stop"
    assert desired_normal_force({"last_action": np.array([1.0, 0.0, -12.0])}, "force") == 12.0
    assert desired_normal_force({"privileged": {"last_action": np.array([0.0, 0.0, -3.0])}}, "force") == 3.0
    assert np.isnan(desired_normal_force({"last_action": np.array([0.0, 0.0, -0.01])}, "position"))


def _trace(n: int, force: float, phase: str) -> EpisodeTrace:
    t = EpisodeTrace(seed=3, phantom="phantom1")
    for k in range(n):
        t.add({"time_s": k / 10, "normal_force": force, "last_action": np.array([0.0, 0.0, -force]), "contact_ok": phase == "imaging",
               "is_success": False, "safety_violation": None, "in_contact": True, "us_similarity": 0.5}, "force")
    return t


def test_a_frame_holds_the_camera_and_us_images_pixel_for_pixel_and_the_force_at_its_value():
    rng = np.random.default_rng(0)
    camera = rng.integers(0, 255, (128, 128, 3), dtype=np.uint8)
    us = rng.integers(0, 255, (128, 128), dtype=np.uint8)
    scene = rng.integers(0, 255, (360, 480, 3), dtype=np.uint8)
    drawer = FrameDrawer(seconds=20.0, band=(3.0, 18.0), limit=20.0, heading="test", camera_shape=camera.shape, us_shape=us.shape,
                         us_depth_mm=60.0, us_width_mm=40.0, scene=SceneViewConfig())
    trace = _trace(50, 12.0, "imaging")
    frame = drawer.draw(trace, camera, scene, us, None)
    assert frame.shape == (FRAME_SIZE[1], FRAME_SIZE[0], 3) and frame.shape[1] >= 960
    x, y = drawer.cam_xy
    assert drawer.cam_scale == 2 and np.array_equal(frame[y:y + 256:2, x:x + 256:2], camera)  # each pixel a 2x2 block
    x, y = drawer.us_xy
    assert np.array_equal(frame[y:y + 256:2, x:x + 256:2, 0], us)  # the US image at its own resolution, not resampled
    x, y = drawer.scene_xy
    assert np.array_equal(frame[y:y + 360, x:x + 480], scene)
    chip = frame[20:30, FRAME_SIZE[0] - 140:FRAME_SIZE[0] - 120].reshape(-1, 3)
    assert (np.abs(chip.astype(int) - PHASES["imaging"]).sum(axis=1) < 30).mean() > 0.5  # the phase overlay
    # the measured trace sits at 12 N on the force axis: its pixels lie on the row of 12 N
    rows = np.where((np.abs(frame.astype(int) - MEASURED_COLOUR).sum(axis=2) < 20).any(axis=1))[0]
    row_12 = float(drawer.axes.px(0.0, 12.0)[1])
    plot_rows = rows[(rows > drawer.axes.box[1]) & (rows < drawer.axes.box[3])]
    assert plot_rows.size and np.all(np.abs(plot_rows - row_12) <= 3)
    other = drawer.draw(_trace(50, 5.0, "contact"), camera, scene, us, None)
    assert not np.array_equal(other[drawer.axes.box[1]:drawer.axes.box[3]], frame[drawer.axes.box[1]:drawer.axes.box[3]])


def test_the_scene_view_is_for_display_and_leaves_what_the_policy_sees_unchanged():
    """PyBullet keeps lighting set in one camera call for later ones: the third-person view must
    not change the policy camera's next images (it once made the shipped policy fail)."""
    seen = {}
    for record in (False, True):
        env = gym.make("sonobot/UltrasoundScan-v0", **SMALL)
        obs, info = env.reset(seed=4)
        ctrl = PrivilegedController(env.unwrapped, rng=np.random.default_rng(0))
        images = [obs]
        for _ in range(4):
            if record:
                view = scene_view(env.unwrapped.world, SceneViewConfig(width=320, height=240))
                assert view.shape == (240, 320, 3) and view.std() > 10  # a real image, not a blank
            obs, _, _, _, info = env.step(ctrl.act(info))
            images.append(obs)
        seen[record] = images
        env.close()
    assert all(np.array_equal(a, b) for a, b in zip(seen[False], seen[True]))
    with pytest.raises(ValueError, match="width in \\[320"):
        SceneViewConfig(width=200)


def test_the_recorder_writes_an_mp4_of_every_step_within_the_size_budget(tmp_path):
    env = EpisodeRecorder(gym.make("sonobot/UltrasoundScan-v0", **SMALL), tmp_path, videos=1, heading="privileged scripted scan")
    obs, info = env.reset(seed=0)
    ctrl = PrivilegedController(env.unwrapped, rng=np.random.default_rng(0))
    done, steps = False, 0
    while not done:
        obs, _, terminated, truncated, info = env.step(ctrl.act(info))
        done, steps = terminated or truncated, steps + 1
    last_camera = env.unwrapped.world.render()
    env.reset(seed=1)  # a second episode: traced, no video (videos=1)
    env.close()
    path = tmp_path / "episode_0.mp4"
    assert env.traces[0].video == "episode_0.mp4" and env.traces[1].video is None and not (tmp_path / "episode_1.mp4").exists()
    assert len(env.traces[0].time_s) == steps + 1 and env.traces[0].phase[0] == "approach"
    assert 10_000 < path.stat().st_size <= 5_000_000
    frames = [f for f in imageio.get_reader(path)]  # not list(): the reader's len() is inf
    assert len(frames) == steps + 1 and frames[0].shape == (720, 1280, 3)
    drawer = FrameDrawer(seconds=1.5, band=(SuccessConfig.min_force, SuccessConfig.max_force), limit=20.0, heading="", camera_shape=(64, 64),
                         us_shape=(128, 128), us_depth_mm=60.0, us_width_mm=40.0, scene=SceneViewConfig())
    x, y = drawer.cam_xy  # the camera panel of the last frame is the policy's last image, after H.264
    shown = frames[-1][y:y + 256:4, x:x + 256:4].astype(float)
    assert drawer.cam_scale == 4 and np.corrcoef(shown.ravel(), last_camera.astype(float).ravel())[0, 1] > 0.95


def test_the_gif_fallback_writes_half_size_frames(tmp_path):
    writer = VideoWriter(tmp_path / "clip", VideoConfig(), force_gif=True)
    for k in range(6):
        writer.append(np.full((720, 1280, 3), 40 * k, dtype=np.uint8))
    path = writer.close()
    frames = [f for f in imageio.get_reader(path)]  # not list(): the reader's len() is inf
    assert path.suffix == ".gif" and len(frames) == 3 and frames[0].shape[:2] == (360, 640)
    with pytest.raises(ValueError, match="crf"):
        VideoConfig(crf=60)
