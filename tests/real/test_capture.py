"""Frame sources: folders, OpenCV capture of a video file, specifications, frames to the similarity code."""

import numpy as np
import pytest

from sonobot.real.capture import FolderSource, OpenCVSource, open_source, to_frame
from sonobot.ultrasound import TemplateMatcher


def test_folder_frames_are_resized_and_converted(tmp_path):
    import cv2

    img = np.zeros((60, 80, 3), np.uint8)
    img[:, :, 0] = 200  # blue in OpenCV's BGR
    cv2.imwrite(str(tmp_path / "a.png"), img)
    cv2.imwrite(str(tmp_path / "b.png"), img)
    cam = FolderSource(tmp_path, "camera", (32, 32))
    frame = cam.read()
    assert frame.shape == (32, 32, 3) and frame.dtype == np.uint8
    assert frame[..., 2].min() == 200 and frame[..., 0].max() == 0  # RGB: blue last
    us = FolderSource(tmp_path, "us", (128, 128))
    assert us.read().shape == (128, 128)
    us.read()
    assert us.read() is None  # the folder is exhausted: a missing frame


def test_us_frames_feed_the_similarity_code():
    ramp = np.repeat(np.arange(0, 256, 2, dtype=np.uint8)[:, None], 128, 1)
    rgb = np.repeat(ramp[:, :, None], 3, axis=2)  # a scanner's video output is RGB
    frame = to_frame(rgb, "us", (128, 128), bgr=True)
    assert TemplateMatcher(ramp).relative(frame) == pytest.approx(1.0, abs=0.02)


def test_video_file_through_opencv(tmp_path):
    import cv2

    path = str(tmp_path / "v.avi")
    w = cv2.VideoWriter(path, cv2.VideoWriter_fourcc(*"MJPG"), 20, (64, 48))
    for i in range(5):
        w.write(np.full((48, 64, 3), 40 * i, np.uint8))
    w.release()
    src = open_source(path, "camera", (32, 32))
    try:
        assert isinstance(src, OpenCVSource)
        frame = src.read()
        assert frame is not None and frame.shape == (32, 32, 3)
    finally:
        src.close()


def test_bad_specifications_are_named(tmp_path):
    assert open_source("none", "camera", (32, 32)) is None
    with pytest.raises(ValueError, match="'sim' needs the simulated robot"):
        open_source("sim", "us", (32, 32))
    with pytest.raises(ValueError, match="holds no image files"):
        open_source(str(tmp_path), "camera", (32, 32))
    with pytest.raises(ValueError, match="neither"):
        open_source(str(tmp_path / "nope"), "camera", (32, 32))
    with pytest.raises(ValueError, match="could not be opened by OpenCV"):
        open_source("97", "camera", (32, 32))
    with pytest.raises(ValueError, match="kind"):
        FolderSource(tmp_path, "lidar", (32, 32))
