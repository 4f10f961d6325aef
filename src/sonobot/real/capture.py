"""Camera and US frames: OpenCV capture (device index, URL, video file), a folder of frames,
or the simulator (with the stand-in).

Every source gives uint8 frames at a fixed size: the camera RGB (H, W, 3), the US scanner
gray (rows, cols) — rows = depth from the probe face, columns = lateral, as the
simulator's B-mode image, so real frames go to the same similarity code
(:class:`sonobot.ultrasound.TemplateMatcher`). :meth:`FrameSource.read` returns None when
no new frame is available (a missing frame); the loop decides what that means.

Source specifications (:func:`open_source`): ``"none"``; ``"sim"`` (the stand-in's world);
an integer (``"0"``: a camera device); a URL (``rtsp://...``, ``http://...``); a folder of
images (read in name order); a video file. OpenCV is an optional dependency
(``pip install sonobot[real]``); ``"sim"`` and ``"none"`` do not need it.
"""

from __future__ import annotations

import abc
import threading
import time
from pathlib import Path

import numpy as np

from sonobot.real import require

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")
KINDS = ("camera", "us")


def to_frame(image: np.ndarray, kind: str, size: tuple[int, int], *, bgr: bool) -> np.ndarray:
    """An image as the source kind's frame: camera RGB (H, W, 3) or US gray (H, W), uint8,
    resized to `size` = (H, W) (area interpolation); `bgr`: the input's channels are OpenCV's BGR."""
    cv2 = require("cv2", "frame capture")
    img = np.asarray(image)
    if img.dtype != np.uint8:
        raise ValueError(f"frames must be 8-bit images, got dtype {img.dtype}")
    if img.ndim == 3 and img.shape[2] == 4:
        img = img[:, :, :3]
    if kind == "camera":
        if img.ndim == 2:
            img = np.repeat(img[:, :, None], 3, axis=2)
        elif bgr:
            img = img[:, :, ::-1]
    elif img.ndim == 3:
        img = cv2.cvtColor(np.ascontiguousarray(img), cv2.COLOR_BGR2GRAY if bgr else cv2.COLOR_RGB2GRAY)
    h, w = size
    if img.shape[:2] != (h, w):
        img = cv2.resize(np.ascontiguousarray(img), (w, h), interpolation=cv2.INTER_AREA)
    return np.ascontiguousarray(img)


class FrameSource(abc.ABC):
    """A stream of frames of one kind ("camera" or "us") at `size` = (H, W) pixels."""

    def __init__(self, kind: str, size: tuple[int, int], description: str) -> None:
        if kind not in KINDS:
            raise ValueError(f"frame source kind must be one of {KINDS}, got {kind!r}")
        h, w = size
        if not (isinstance(h, int) and isinstance(w, int) and 8 <= h <= 4096 and 8 <= w <= 4096):
            raise ValueError(f"frame size must be two integers in [8, 4096] pixels, got {size!r}")
        self.kind, self.size, self.description = kind, (h, w), description

    @abc.abstractmethod
    def read(self) -> np.ndarray | None:
        """The next frame (uint8, the kind's shape at :attr:`size`), or None if none is available."""

    def close(self) -> None:
        """Release the device (idempotent)."""


class FolderSource(FrameSource):
    """The images of a folder in name order (PNG, JPEG, BMP, TIFF); None after the last
    (or forever with ``loop=True``)."""

    def __init__(self, folder: str | Path, kind: str, size: tuple[int, int], loop: bool = False) -> None:
        folder = Path(folder)
        super().__init__(kind, size, f"folder {folder}")
        files = sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
        if not files:
            raise ValueError(f"{kind} source {str(folder)!r} holds no image files ({', '.join(IMAGE_SUFFIXES)})")
        self.description = f"folder {folder} ({len(files)} frames)"
        self.files, self.loop, self._next = files, loop, 0
        self._cv2 = require("cv2", "frame capture")

    def read(self) -> np.ndarray | None:
        if self._next >= len(self.files):
            if not self.loop:
                return None
            self._next = 0
        path = self.files[self._next]
        self._next += 1
        img = self._cv2.imread(str(path), self._cv2.IMREAD_UNCHANGED)
        if img is None:
            raise ValueError(f"{self.kind} frame {str(path)!r} could not be read as an image")
        return to_frame(img, self.kind, self.size, bgr=True)


class OpenCVSource(FrameSource):
    """``cv2.VideoCapture`` (device index, URL or video file), read by a background thread
    that keeps the newest frame, so the control loop never blocks on the device: :meth:`read`
    returns each captured frame once, or None if no new one came within `timeout` s."""

    def __init__(self, spec: int | str, kind: str, size: tuple[int, int], timeout: float = 0.0) -> None:
        cv2 = require("cv2", "frame capture")
        super().__init__(kind, size, f"OpenCV capture {spec!r}")
        self._cap = cv2.VideoCapture(spec)
        if not self._cap.isOpened():
            self._cap.release()
            raise ValueError(f"{kind} source {spec!r} could not be opened by OpenCV (no such device, URL or video file)")
        self.timeout = float(timeout)
        self._lock = threading.Condition()
        self._frame: np.ndarray | None = None
        self._fresh = False
        self._running = True
        self._thread = threading.Thread(target=self._grab, name=f"sonobot-{kind}-capture", daemon=True)
        self._thread.start()

    def _grab(self) -> None:
        while self._running:
            ok, img = self._cap.read()
            if not ok:
                time.sleep(0.005)
                continue
            frame = to_frame(img, self.kind, self.size, bgr=True)
            with self._lock:
                self._frame, self._fresh = frame, True
                self._lock.notify_all()

    def read(self) -> np.ndarray | None:
        with self._lock:
            if not self._fresh and self.timeout > 0:
                self._lock.wait(self.timeout)
            if not self._fresh:
                return None
            self._fresh = False
            return self._frame

    def close(self) -> None:
        if self._running:
            self._running = False
            self._thread.join(timeout=1.0)
            self._cap.release()


class SimCameraSource(FrameSource):
    """The simulated scene camera of a world (its configured size; renders in the caller's thread, ~7 ms at 128 px)."""

    def __init__(self, world) -> None:
        cam = world.config.camera
        super().__init__("camera", (cam.height, cam.width), "the simulator's scene camera")
        self.world = world

    def read(self) -> np.ndarray:
        return np.ascontiguousarray(self.world.render())


class SimUltrasoundSource(FrameSource):
    """The simulated B-mode image at the world's probe pose, contact and force (the env's US image)."""

    def __init__(self, world, config=None, seed: int = 0) -> None:
        from sonobot.ultrasound import UltrasoundConfig, UltrasoundSimulator

        self.config = config if config is not None else UltrasoundConfig()
        super().__init__("us", tuple(self.config.image_shape), "the simulator's B-mode image")
        self.world = world
        self.sim = UltrasoundSimulator(world.phantom, self.config, seed=seed)
        self._image = np.zeros(self.config.image_shape, dtype=np.uint8)

    def read(self) -> np.ndarray:
        from sonobot.utils.blas import single_blas_thread

        contact, T_probe = self.world.probe_view(self.config.contact_rays)
        normal = max(0.0, -float(self.world.read_wrench()[0][2]))
        if self.sim.coupled(contact, normal):
            with single_blas_thread():  # small products: more BLAS threads only wait on busy cores (as the env)
                self.sim.image(T_probe, contact, normal, out=self._image)
        else:
            self._image[...] = 0
        return self._image.copy()


def open_source(spec: str | None, kind: str, size: tuple[int, int], world=None) -> FrameSource | None:
    """The source a specification names (see the module docstring); None for "none".

    Raises:
        ValueError: naming the specification if it cannot be opened (no device, empty folder,
            "sim" without a simulated world).
    """
    if kind not in KINDS:
        raise ValueError(f"frame source kind must be one of {KINDS}, got {kind!r}")
    if spec is None or spec == "none":
        return None
    if spec == "sim":
        if world is None:
            raise ValueError(f"{kind} source 'sim' needs the simulated robot (--stand-in)")
        return SimCameraSource(world) if kind == "camera" else SimUltrasoundSource(world)
    if spec.isdigit():
        return OpenCVSource(int(spec), kind, size, timeout=0.2)
    if "://" in spec:
        return OpenCVSource(spec, kind, size, timeout=0.2)
    path = Path(spec)
    if path.is_dir():
        return FolderSource(path, kind, size)
    if path.is_file():
        return OpenCVSource(str(path), kind, size, timeout=0.2)
    raise ValueError(f"{kind} source {spec!r} is neither 'none', 'sim', a device index, a URL, a folder nor a video file")
