"""The episode video a person watches: one labelled frame per agent step, written as MP4.

Each 1280 x 720 frame holds the policy's camera image (as the policy sees it, each pixel
shown as a square block), a third-person view of arm, probe and phantom
(:func:`sonobot.env.render.scene_view`, display only), the US image at its own resolution
with a depth scale, and the normal-force trace over the episode with axes (measured and
desired force, the hard limit, the safe band), under an overlay with time, force and phase.

:class:`EpisodeRecorder` wraps any env stack of :class:`~sonobot.env.scan_env.UltrasoundScanEnv`
and records what it needs from the measured info keys (``normal_force``, ``time_s``,
``contact_ok``, ``is_success``, ``safety_violation``, ``us_similarity``); where it needs
simulator truth for display (whether the probe touches, for the phase) it reads
``info["privileged"]`` when the env has one, else the top level. MP4 needs imageio-ffmpeg (its
wheel carries ffmpeg); without it a half-size GIF of every other frame is written instead.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import gymnasium as gym
import numpy as np
from PIL import Image, ImageDraw

from sonobot.env.render import SceneViewConfig, scene_view
from sonobot.viz.canvas import BACKGROUND, MUTED, PANEL, TEXT, Axes, font, paste, title

PHASES: dict[str, tuple[int, int, int]] = {
    "approach": (110, 150, 230),
    "contact": (235, 170, 60),
    "imaging": (90, 205, 130),
    "success": (40, 225, 90),
    "safety stop": (235, 60, 60),
}
"""Episode phases (as :func:`phase_of` names them) and their colours (RGB)."""

MEASURED_COLOUR = (90, 180, 255)
DESIRED_COLOUR = (255, 150, 60)
LIMIT_COLOUR = (235, 60, 60)
BAND_COLOUR = (38, 70, 48)

FRAME_SIZE = (1280, 720)
"""(width, height) of a video frame in pixels (a multiple of 16, as H.264 wants)."""
PANEL_PIXELS = 256
"""Side (pixels) the camera and US images are shown at, at most: a whole-number multiple of
their own pixels (128 px images at 2 x 2 per pixel)."""
CONTACT_FORCE_N = 0.5
"""Normal force (N) above which the probe counts as touching, where the env gives no
ground-truth contact flag."""


@dataclass(frozen=True)
class VideoConfig:
    """How episode videos are recorded."""

    fps: float = 10.0
    """Frames per second of the video; the default plays one agent step (10 Hz) per frame, in real time."""
    crf: int = 26
    """H.264 constant rate factor (0-51; lower: larger, sharper). 26 keeps a 20 s episode near 1 MB."""
    scene: SceneViewConfig = field(default_factory=SceneViewConfig)
    """The third-person view (display only)."""

    def __post_init__(self) -> None:
        if not 1 <= self.fps <= 60:
            raise ValueError(f"VideoConfig.fps must be in [1, 60], got {self.fps!r}")
        if not (isinstance(self.crf, int) and 0 <= self.crf <= 51):
            raise ValueError(f"VideoConfig.crf must be a whole number in [0, 51], got {self.crf!r}")


def info_value(info: dict, key: str, default=None):
    """``info[key]`` where the env keeps simulator truth under ``info["privileged"]`` or at the top level."""
    privileged = info.get("privileged")
    if isinstance(privileged, dict) and key in privileged:
        return privileged[key]
    return info.get(key, default)


def phase_of(info: dict) -> str:
    """The phase of a step, from its info: "safety stop" (the safety layer ended the episode),
    "success" (a stable image was obtained), "imaging" (coupled US image and force in the safe
    band, building up to a stable image), "contact" (touching otherwise) or "approach"."""
    if info.get("safety_violation"):
        return "safety stop"
    if info.get("is_success"):
        return "success"
    if info.get("contact_ok"):
        return "imaging"
    touching = info_value(info, "in_contact")
    if touching is None:
        touching = float(info.get("normal_force", 0.0)) > CONTACT_FORCE_N
    return "contact" if touching else "approach"


def desired_normal_force(info: dict, action_mode: str) -> float:
    """The normal force (N) the last command asked for: minus the z of the desired contact
    force in F2D (world or surface frame alike: z is the press); NaN in D2F, where the action is
    a displacement."""
    action = info_value(info, "last_action")
    if action_mode != "force" or action is None:
        return float("nan")
    return max(0.0, -float(np.asarray(action, float).reshape(-1)[2]))


@dataclass
class EpisodeTrace:
    """What one episode did, step by step (the reset is step 0)."""

    seed: int | None
    """Reset seed."""
    phantom: str = ""
    """Phantom of the episode."""
    time_s: list[float] = field(default_factory=list)
    """Simulated time (s) of each step."""
    normal_force: list[float] = field(default_factory=list)
    """Measured normal force (N)."""
    desired_force: list[float] = field(default_factory=list)
    """Desired normal force (N) of the command that led to the step; NaN at the reset and in D2F."""
    phase: list[str] = field(default_factory=list)
    """Phase of each step (:func:`phase_of`)."""
    us_similarity: list[float] = field(default_factory=list)
    """US similarity to the template (0-1)."""
    video: str | None = None
    """File name of the episode's video, if one was recorded."""

    def add(self, info: dict, action_mode: str, reset: bool = False) -> None:
        """Append the step whose info is `info`."""
        self.time_s.append(float(info["time_s"]))
        self.normal_force.append(float(info["normal_force"]))
        self.desired_force.append(float("nan") if reset else desired_normal_force(info, action_mode))
        self.phase.append(phase_of(info))
        self.us_similarity.append(float(info.get("us_similarity", 0.0)))


class FrameDrawer:
    """Draws the frames of one episode: the static parts once, the changing ones per step."""

    def __init__(self, *, seconds: float, band: tuple[float, float], limit: float, heading: str,
                 camera_shape: tuple[int, ...], us_shape: tuple[int, int], us_depth_mm: float, us_width_mm: float,
                 scene: SceneViewConfig) -> None:
        """`seconds`: the episode's time limit (the force axis spans it); `band`: the safe force
        band (N); `limit`: the hard force limit (N); `heading`: the line naming the policy and
        the episode; the shapes and sizes of the camera and US images and the scene view."""
        w, h = FRAME_SIZE
        self.base = Image.new("RGB", FRAME_SIZE, BACKGROUND)
        draw = ImageDraw.Draw(self.base)
        while draw.textlength(heading, font=font(14)) > w - 32 and len(heading) > 1:  # a long checkpoint path
            heading = heading[:-2] + "…"
        draw.text((16, 40), heading, font=font(14), fill=MUTED)
        self.scene_xy = (16, 96)
        self.cam_scale = max(1, PANEL_PIXELS // max(camera_shape[:2]))
        self.us_scale = max(1, PANEL_PIXELS // max(us_shape))
        self.cam_xy = (16 + scene.width + 24, 96)
        self.us_xy = (self.cam_xy[0] + camera_shape[1] * self.cam_scale + 70, 96)
        scene_box = (*self.scene_xy, self.scene_xy[0] + scene.width, self.scene_xy[1] + scene.height)
        cam_box = (*self.cam_xy, self.cam_xy[0] + camera_shape[1] * self.cam_scale, self.cam_xy[1] + camera_shape[0] * self.cam_scale)
        us_box = (*self.us_xy, self.us_xy[0] + us_shape[1] * self.us_scale, self.us_xy[1] + us_shape[0] * self.us_scale)
        if us_box[2] > w - 8 or scene_box[3] > 500:
            raise ValueError(f"the panels do not fit a {w} x {h} frame: scene view {scene.width} x {scene.height}, "
                             f"camera {camera_shape[:2]}, US {us_shape}")
        title(draw, scene_box, f"third-person view ({scene.width}x{scene.height}, display only)")
        title(draw, cam_box, f"policy camera {camera_shape[1]}x{camera_shape[0]} px (x{self.cam_scale})")
        title(draw, us_box, f"US image {us_shape[1]}x{us_shape[0]} px (x{self.us_scale}), depth in mm")
        self._depth_scale(draw, us_box, us_depth_mm, us_width_mm)
        self.status_xy = (cam_box[0], max(cam_box[3], us_box[3]) + 34)
        self.seconds = float(seconds)
        self.axes = Axes((84, 546, w - 24, 676), (0.0, self.seconds), (0.0, 25.0))
        self.axes.frame(draw, "time (s)", "N")
        self.axes.band(draw, *band, fill=BAND_COLOUR)
        self.axes.hline(draw, limit, LIMIT_COLOUR)
        a = self.axes.box
        draw.text((a[0], a[1] - 6), "normal force", font=font(15), fill=TEXT, anchor="ld")
        legend = [("measured", MEASURED_COLOUR), ("desired", DESIRED_COLOUR), (f"limit {limit:g} N", LIMIT_COLOUR),
                  (f"safe band {band[0]:g}-{band[1]:g} N", (70, 140, 90))]
        x = a[0] + 140
        for name, colour in legend:
            draw.line([(x, a[1] - 12), (x + 22, a[1] - 12)], fill=colour, width=4)
            draw.text((x + 28, a[1] - 12), name, font=font(13), fill=MUTED, anchor="lm")
            x += 46 + int(draw.textlength(name, font=font(13)))
        x = a[2] - 5 * 96
        for name, colour in PHASES.items():  # the phase strip's key
            draw.rectangle((x, a[1] - 17, x + 10, a[1] - 7), fill=colour)
            draw.text((x + 14, a[1] - 12), name, font=font(12), fill=MUTED, anchor="lm")
            x += 96

    def _depth_scale(self, draw: ImageDraw.ImageDraw, box, depth_mm: float, width_mm: float) -> None:
        """Depth ticks (mm, "mm" above them) left of the US image, its width below it."""
        x0, y0, x1, y1 = box
        step = 10.0 if depth_mm > 30 else 5.0
        for d in np.arange(0.0, depth_mm + 1e-6, step):
            v = y0 + d / depth_mm * (y1 - y0)
            draw.line([(x0 - 8, v), (x0 - 1, v)], fill=MUTED, width=1)
            draw.text((x0 - 11, v), f"{d:g}", font=font(12), fill=MUTED, anchor="rm")
        draw.text((x0 - 11, y0 - 4), "mm", font=font(12), fill=MUTED, anchor="rb")
        draw.line([(x0, y1 + 10), (x1, y1 + 10)], fill=MUTED, width=1)
        draw.text(((x0 + x1) / 2, y1 + 14), f"{width_mm:g} mm across the array", font=font(12), fill=MUTED, anchor="mt")

    def draw(self, trace: EpisodeTrace, camera: np.ndarray, scene: np.ndarray, us: np.ndarray, safety: str | None) -> np.ndarray:
        """The frame of the last step of `trace`, as uint8 RGB (720, 1280, 3)."""
        img = self.base.copy()
        draw = ImageDraw.Draw(img)
        paste(img, scene, self.scene_xy)
        paste(img, camera, self.cam_xy, self.cam_scale)
        paste(img, us, self.us_xy, self.us_scale)
        t, f, fd, phase = trace.time_s[-1], trace.normal_force[-1], trace.desired_force[-1], trace.phase[-1]
        desired = f"  (desired {fd:4.1f} N)" if np.isfinite(fd) else ""
        draw.text((16, 10), f"t = {t:5.1f} s     normal force {f:5.1f} N{desired}", font=font(24), fill=TEXT)
        colour = PHASES[phase]
        chip = (FRAME_SIZE[0] - 250, 8, FRAME_SIZE[0] - 16, 42)
        draw.rounded_rectangle(chip, radius=8, fill=colour)
        draw.text(((chip[0] + chip[2]) / 2, (chip[1] + chip[3]) / 2), phase.upper(), font=font(22), fill=(15, 15, 15), anchor="mm")
        x, y = self.status_xy
        for line in (f"US similarity to the template {trace.us_similarity[-1]:.2f}", f"safety: {safety or 'ok'}",
                     f"phantom: {trace.phantom}"):
            draw.text((x, y), line, font=font(15), fill=TEXT)
            y += 22
        a = self.axes
        times = np.asarray(trace.time_s)
        edges = a.px(np.append(times, times[-1] + 1e-9), 0.0)[0]
        for k, name in enumerate(trace.phase):  # the phase strip along the top of the plot
            draw.rectangle((float(edges[k]), a.box[1] + 1, max(float(edges[k + 1]), float(edges[k]) + 1), a.box[1] + 7), fill=PHASES[name])
        a.line(draw, times, trace.desired_force, DESIRED_COLOUR, width=2)
        a.line(draw, times, trace.normal_force, MEASURED_COLOUR, width=3)
        u = float(a.px(t, 0.0)[0])
        draw.line([(u, a.box[1]), (u, a.box[3])], fill=MUTED, width=1)
        return np.asarray(img)


def mp4_available() -> bool:
    """Whether MP4 can be written here (imageio-ffmpeg and its ffmpeg binary are installed)."""
    try:
        import imageio_ffmpeg

        return Path(imageio_ffmpeg.get_ffmpeg_exe()).exists()
    except (ImportError, RuntimeError):
        return False


class VideoWriter:
    """Streams frames to ``stem.mp4`` (H.264, yuv420p), or, where MP4 cannot be written, to
    ``stem.gif`` (half size, every other frame); :attr:`path` is the file written."""

    def __init__(self, stem: str | Path, config: VideoConfig = VideoConfig(), force_gif: bool = False) -> None:
        import imageio.v2 as imageio

        stem = Path(stem)
        self.gif = force_gif or not mp4_available()
        self.path = stem.with_suffix(".gif" if self.gif else ".mp4")
        self.frames = 0
        if self.gif:
            self._writer = imageio.get_writer(self.path, mode="I", duration=2000.0 / config.fps, loop=0)
        else:
            self._writer = imageio.get_writer(self.path, fps=config.fps, codec="libx264", macro_block_size=16,
                                              pixelformat="yuv420p", ffmpeg_log_level="error",
                                              ffmpeg_params=["-crf", str(config.crf), "-preset", "veryfast"])

    def append(self, frame: np.ndarray) -> None:
        """Add one uint8 RGB frame."""
        if self.gif:
            if self.frames % 2 == 0:
                self._writer.append_data(np.asarray(frame)[::2, ::2])
        else:
            self._writer.append_data(np.asarray(frame))
        self.frames += 1

    def close(self) -> Path:
        """Finish the file; returns its path."""
        self._writer.close()
        return self.path


class EpisodeRecorder(gym.Wrapper):
    """Records every episode's trace (:attr:`traces`) and a video of the first `videos` episodes
    into `out` (``episode_<k>.mp4``, k counting the episodes from 0), written as they run.
    `heading` names what acts (e.g. how the policy was made); the video shows it."""

    def __init__(self, env: gym.Env, out: str | Path, videos: int, heading: str, config: VideoConfig = VideoConfig()) -> None:
        super().__init__(env)
        if not (isinstance(videos, int) and videos >= 0):
            raise ValueError(f"videos must be a whole number >= 0, got {videos!r}")
        self.out, self.videos, self.heading, self.config = Path(out), videos, heading, config
        self.traces: list[EpisodeTrace] = []
        self._writer: VideoWriter | None = None
        self._drawer: FrameDrawer | None = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        self._finish()
        obs, info = self.env.reset(seed=seed, options=options)
        scan = self.env.unwrapped
        trace = EpisodeTrace(seed=seed, phantom=scan.world.phantom.name)
        trace.add(info, scan.cfg.action_mode, reset=True)
        self.traces.append(trace)
        k = len(self.traces) - 1
        if k < self.videos:
            self.out.mkdir(parents=True, exist_ok=True)
            self._writer = VideoWriter(self.out / f"episode_{k}", self.config)
            trace.video = self._writer.path.name
            self._drawer = self._new_drawer(scan, f"{self.heading}  |  episode {k}, seed {seed}, {trace.phantom}")
            self._frame(info)
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        trace = self.traces[-1]
        trace.add(info, self.env.unwrapped.cfg.action_mode)
        if self._writer is not None:
            self._frame(info)
            if terminated or truncated:
                self._finish()
        return obs, reward, terminated, truncated, info

    def close(self):
        self._finish()
        return super().close()

    def _new_drawer(self, scan, heading: str) -> FrameDrawer:
        us = scan.us_config
        cam = scan.world.config.camera
        return FrameDrawer(seconds=scan.cfg.max_episode_seconds, band=(scan.cfg.success.min_force, scan.cfg.success.max_force),
                           limit=scan.controller_config.safety.force_limit, heading=heading, camera_shape=(cam.height, cam.width),
                           us_shape=tuple(us.image_shape), us_depth_mm=1e3 * us.depth_m, us_width_mm=round(1e3 * us.width_m, 1),
                           scene=self.config.scene)

    def _frame(self, info: dict) -> None:
        world = self.env.unwrapped.world
        camera = world.render()  # the policy camera's image of this state, as the policy saw it
        frame = self._drawer.draw(self.traces[-1], camera, scene_view(world, self.config.scene), self.env.unwrapped.us_image,
                                  info.get("safety_violation"))
        self._writer.append(frame)

    def _finish(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = self._drawer = None
