import imageio.v3 as iio
import numpy as np
import pytest

from sonobot.sim.phantoms import get_phantom
from sonobot.ultrasound import UltrasoundConfig, load_template, target_pose, template, template_pose

from .conftest import FULL, simulator


def test_template_is_the_simulated_target_view():
    t = template("phantom1")
    np.testing.assert_array_equal(t, simulator("phantom1").image(template_pose("phantom1"), FULL, 8.0))
    spec = get_phantom("phantom1")
    pose = template_pose(spec)
    np.testing.assert_allclose(pose[:3, :3], np.eye(3))  # vertical, lateral along phantom x
    np.testing.assert_allclose(pose[:3, 3], spec.target_surface_point - (0, 0, 8.0 / spec.stiffness_n_per_m))
    np.testing.assert_allclose(target_pose(spec)[:3, 3], spec.target_surface_point)


def test_load_template_png_and_npy(tmp_path):
    t = template("phantom2")
    png = tmp_path / "t.png"
    iio.imwrite(png, np.stack([t] * 3, axis=-1))  # RGB is converted to gray
    np.testing.assert_array_equal(load_template(png), t)
    npy = tmp_path / "half.npy"
    np.save(npy, t[::2, ::2].astype(np.float32) / 255.0)  # float in [0, 1], half size
    loaded = load_template(npy)
    assert loaded.shape == (128, 128) and loaded.dtype == np.uint8
    assert abs(float(loaded.mean()) - float(t.mean())) < 3
    small = load_template(png, UltrasoundConfig(image_shape=(64, 32)))
    assert small.shape == (64, 32)


def test_load_template_errors_name_the_file(tmp_path):
    missing = tmp_path / "missing.png"
    with pytest.raises(ValueError, match="missing.png"):
        load_template(missing)
    garbage = tmp_path / "garbage.png"
    garbage.write_bytes(b"not a png")
    with pytest.raises(ValueError, match="garbage.png"):
        load_template(garbage)
    flat = tmp_path / "flat.npy"
    np.save(flat, np.zeros(100))
    with pytest.raises(ValueError, match="flat.npy.*2-D"):
        load_template(flat)
    bad = tmp_path / "nan.npy"
    np.save(bad, np.full((32, 32), np.nan))
    with pytest.raises(ValueError, match="nan.npy.*finite"):
        load_template(bad)
