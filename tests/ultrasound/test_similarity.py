import numpy as np
import pytest

from sonobot.sim.phantoms import PAPER_PHANTOMS
from sonobot.ultrasound import (
    TemplateMatcher,
    mutual_information,
    normalized_mutual_information,
    quantize,
    template,
    pressed_pose,
    template_pose,
)

from .conftest import FULL, simulator

OFFSETS_MM = np.arange(0.0, 20.01, 2.5)


@pytest.mark.parametrize("name", PAPER_PHANTOMS)
@pytest.mark.parametrize("direction", [1, -1])
def test_mi_falls_monotonically_with_lateral_offset(name, direction):
    sim = simulator(name)
    matcher = TemplateMatcher(sim.image(template_pose(name), FULL, 8.0))
    mi = [matcher.similarity(sim.image(pressed_pose(name, dx=direction * mm * 1e-3), FULL, 8.0)) for mm in OFFSETS_MM]
    assert mi[0] == pytest.approx(matcher.self_similarity)  # highest at the template pose
    assert np.all(np.diff(mi) < 0), dict(zip(OFFSETS_MM, np.round(mi, 4)))
    assert mi[-1] < 0.7 * mi[0]


def test_on_target_beats_off_target_at_other_forces():
    """The ordering holds when the force (and so the tissue compression) differs from the template's."""
    sim = simulator("phantom1")
    matcher = TemplateMatcher(sim.image(template_pose("phantom1"), FULL, 8.0))
    for force in (4.0, 12.0):
        on = matcher.similarity(sim.image(pressed_pose("phantom1", force), FULL, force))
        off = matcher.similarity(sim.image(pressed_pose("phantom1", force, dx=0.005), FULL, force))
        assert on > off


@pytest.mark.parametrize("name", PAPER_PHANTOMS)
def test_the_lateral_shift_reads_where_the_probe_sits_along_the_array(name):
    """On the target's plane the column profiles' best shift is minus the probe's offset along
    the array, within a pixel and a half (0.31 mm each), and the match is good."""
    sim = simulator(name)
    matcher = TemplateMatcher(sim.image(template_pose(name), FULL, 8.0))
    px_mm = 1e3 * sim.config.pixel_spacing_m[1]
    for mm in (-8.0, -4.0, -2.0, 2.0, 4.0, 8.0):
        shift, match = matcher.lateral_shift(sim.image(pressed_pose(name, dx=mm * 1e-3), FULL, 8.0))
        assert abs(-shift * px_mm - mm) < 1.5 * px_mm and match > 0.6, (mm, shift, match)
    assert matcher.lateral_shift(matcher.template) == (0, pytest.approx(1.0))


@pytest.mark.parametrize("yaw_deg", [0, 60, 240])
def test_on_the_domes_slope_the_edge_of_contact_does_not_move_the_reading(yaw_deg):
    """Pressed harder than the template (15 against 12 N), the footprint on the slope grows; only
    the columns coupled in both images count, so the reading stays within a pixel and a half of
    the offset (matched over every column it was off by 2.5 mm at 60° and 240°)."""
    import math

    from sonobot.sim.phantoms import get_phantom
    from sonobot.sim.world import face_points
    from sonobot.ultrasound import probe_pose_on_surface

    spec, sim, yaw = get_phantom("phantom3"), simulator("phantom3"), math.radians(yaw_deg)
    px_mm = 1e3 * sim.config.pixel_spacing_m[1]

    def view(dx_mm: float, force: float) -> np.ndarray:
        c = spec.target_center[:2] + dx_mm * 1e-3 * np.array([math.cos(yaw), math.sin(yaw)])  # along the array
        pose = probe_pose_on_surface(spec, float(c[0]), float(c[1]), yaw=yaw, indent_m=force / spec.stiffness_n_per_m)
        return sim.image(pose, spec.face_contact(face_points(pose[:3, 3], pose[:3, :3], 16)), force)

    matcher = TemplateMatcher(view(0.0, 12.0))
    for dx_mm in (-3.0, 0.0, 3.0):
        shift, match = matcher.lateral_shift(view(dx_mm, 15.0))
        assert abs(-shift * px_mm - dx_mm) < 1.5 * px_mm and match > 0.5, (dx_mm, shift, match)


def test_the_lateral_shift_of_synthetic_profiles_and_bad_input():
    t = np.full((16, 64), 120.0)
    t[4:12, 20:30] = 40.0  # a dark lesion under a bright near field
    m = TemplateMatcher(t)
    for k in (-12, -1, 5, 12):
        assert m.lateral_shift(np.roll(t, k, axis=1)) == (k, pytest.approx(1.0))
    assert m.lateral_shift(np.roll(t, 12, axis=1), max_shift_px=6) == (6, 0.0)  # the best within the range: no peak
    assert m.lateral_shift(np.full_like(t, 90.0)) == (0, 0.0)  # a flat profile matches nothing
    assert m.lateral_shift(np.zeros_like(t)) == (0, 0.0)  # nothing coupled
    uncoupled = np.roll(t, 5, axis=1)
    uncoupled[:, 48:] = 0.0  # the edge of contact on a slope: black at every depth
    assert m.lateral_shift(uncoupled) == (5, pytest.approx(1.0))  # the uncoupled columns do not count
    shadow = np.roll(t, 5, axis=1)
    shadow[4:, 50:54] = 0.0  # a shadow behind bone: the near field stays bright, so it counts
    assert m.lateral_shift(shadow)[0] == 5 and m.lateral_shift(shadow)[1] < 0.99
    with pytest.raises(ValueError, match="template's shape"):
        m.lateral_shift(np.zeros((16, 32)))
    for bad in (-1, 63, 2.5):
        with pytest.raises(ValueError, match="max_shift_px"):
            m.lateral_shift(t, max_shift_px=bad)


def test_black_image_scores_zero():
    matcher = TemplateMatcher(template("phantom1"))
    black = np.zeros((128, 128), np.uint8)
    assert matcher.similarity(black) == 0.0
    assert matcher.normalized(black) == 0.0
    assert matcher.relative(black) == 0.0


def test_matcher_scales():
    t = template("phantom3")
    m = TemplateMatcher(t)
    assert m.relative(t) == pytest.approx(1.0)
    assert 0.0 < m.normalized(t) <= 1.0
    other = template("phantom3", seed=1)  # same view, other speckle
    assert 0.5 < m.relative(other) < 1.0


def test_matcher_validation():
    t = template("phantom1")
    with pytest.raises(ValueError, match="bins"):
        TemplateMatcher(t, bins=1)
    with pytest.raises(ValueError, match="sigma_px"):
        TemplateMatcher(t, sigma_px=(-1.0, 2.0))
    with pytest.raises(ValueError, match="stride_px"):
        TemplateMatcher(t, stride_px=(0, 4))
    with pytest.raises(ValueError, match="template"):
        TemplateMatcher(np.zeros(10))
    with pytest.raises(ValueError, match="shape"):
        TemplateMatcher(t).similarity(t[:64])


def test_mutual_information_histogram():
    rng = np.random.default_rng(0)
    a = rng.integers(0, 256, (64, 64)).astype(np.uint8)
    b = rng.integers(0, 256, (64, 64)).astype(np.uint8)
    aq = quantize(a, 16)
    p = np.bincount(aq.ravel(), minlength=16) / aq.size
    entropy = -np.sum(p[p > 0] * np.log(p[p > 0]))
    assert mutual_information(a, aq, bins=16) == pytest.approx(entropy)
    assert normalized_mutual_information(a, aq, bins=16) == pytest.approx(1.0)
    assert mutual_information(b, aq, bins=16) < 0.1 * entropy  # independent: only estimator bias
    assert mutual_information(np.zeros_like(a), aq, bins=16) == 0.0
    assert mutual_information(255 - a, aq, bins=16) == pytest.approx(entropy)  # any bijection of bins
    with pytest.raises(ValueError, match="shape"):
        mutual_information(a[:10], aq, bins=16)
    with pytest.raises(ValueError, match="bins"):
        quantize(a, 0)
