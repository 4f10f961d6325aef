import imageio.v3 as iio
import numpy as np
import pytest

from sonobot.sim.phantoms import get_phantom
from sonobot.ultrasound import (TEMPLATE_FORCE_N, TemplateBank, TemplateMatcher, UltrasoundConfig, bank_yaws, load_template, pressed_view,
                                target_pose, template, template_pose, yaw_bank)

from .conftest import FULL, simulator


def test_template_is_the_simulated_target_view():
    t = template("phantom1")
    np.testing.assert_array_equal(t, simulator("phantom1").image(template_pose("phantom1"), FULL, TEMPLATE_FORCE_N))
    spec = get_phantom("phantom1")
    pose = template_pose(spec)
    np.testing.assert_allclose(pose[:3, :3], np.eye(3))  # vertical, lateral along phantom x
    np.testing.assert_allclose(pose[:3, 3], spec.target_surface_point - (0, 0, TEMPLATE_FORCE_N / spec.stiffness_n_per_m))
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


def test_bank_yaws_span_the_range_at_most_a_step_apart():
    yaws = bank_yaws(20.0)
    assert yaws[0] == -20.0 and yaws[-1] == 20.0 and np.all(np.diff(yaws) <= 5.0 + 1e-9) and len(yaws) == 9
    assert bank_yaws(0.0).tolist() == [0.0] and len(bank_yaws(7.0)) == 4
    with pytest.raises(ValueError, match="yaw_range_deg"):
        bank_yaws(-1.0)


def test_a_bank_matches_the_template_an_image_is_most_like():
    sim = simulator("phantom1")
    bank = yaw_bank(sim, get_phantom("phantom1"), 10.0)
    assert bank.yaws_deg == [-10.0, -5.0, 0.0, 5.0, 10.0]
    view = pressed_view(sim, 5.0)
    best = bank.match(view)
    assert best.yaw_deg == 5.0 and best.similarity == pytest.approx(1.0) and best.shift == 0
    assert bank.match(np.zeros_like(view)).similarity == 0.0
    with pytest.raises(ValueError, match="one yaw per template"):
        TemplateBank([TemplateMatcher(view)], [0.0, 5.0])
    with pytest.raises(ValueError, match="one image shape"):
        TemplateBank([TemplateMatcher(view), TemplateMatcher(view[:64])], [0.0, 5.0])
    with pytest.raises(ValueError, match="binning and smoothing"):
        TemplateBank([TemplateMatcher(view), TemplateMatcher(view, bins=16)], [0.0, 5.0])
    other = pressed_view(sim, -5.0)
    seen = bank.match(other)
    assert seen.yaw_deg == -5.0 and seen.mi == bank.matchers[1].similarity(other)  # shared weights, the same MI
