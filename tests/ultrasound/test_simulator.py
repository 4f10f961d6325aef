import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sonobot.sim.phantoms import PHANTOMS, get_phantom
from sonobot.ultrasound import (
    TissueAcoustics,
    UltrasoundConfig,
    UltrasoundSimulator,
    pose_matrix,
    probe_pose_on_surface,
    pressed_pose,
    template_pose,
)
from sonobot.ultrasound.simulator import FIRST_REGION_LABEL, LABEL_BACKGROUND

from .conftest import FULL, simulator


def test_image_shape_dtype_and_out(sim1):
    out = np.empty((128, 128), dtype=np.uint8)
    img = sim1.image(template_pose("phantom1"), FULL, 8.0, out=out)
    assert img is out and img.dtype == np.uint8
    assert 60 < img.mean() < 200  # tissue at a mid gray, not saturated
    with pytest.raises(ValueError, match="out"):
        sim1.image(template_pose("phantom1"), FULL, 8.0, out=np.empty((128, 128), dtype=np.float32))


@pytest.mark.parametrize("contact, force", [(np.zeros(16, bool), 8.0), (FULL, 0.0), (FULL, 0.2)])
def test_black_without_coupling(sim1, contact, force):
    pose = template_pose("phantom1")
    assert sim1.image(pose, contact, force).max() == 0
    assert not sim1.coupled(contact, force)


def test_black_when_hovering_or_far(sim1):
    spec = get_phantom("phantom1")
    c = spec.target_surface_point
    hover = pose_matrix(c + (0.0, 0.0, 0.01), np.eye(3))  # 10 mm of air under the face
    assert sim1.image(hover, FULL, 8.0).max() == 0
    far = pose_matrix(c + (1.0, 0.0, 0.0), np.eye(3))
    assert sim1.image(far, FULL, 8.0).max() == 0


def test_coupled_thresholds(sim1):
    cfg = sim1.config
    assert sim1.coupled(FULL, 1.0)
    assert not sim1.coupled(FULL, cfg.coupling_min_force_n * 0.5)
    half = np.arange(16) < 8
    assert sim1.coupled(half, 5.0)  # exactly min_coupled_fraction (0.5)
    assert not sim1.coupled(np.arange(16) < 7, 5.0)
    assert sim1.coupled(np.linspace(0.4, 0.8, 5), 5.0)  # float contact, any n >= 2


def test_partial_contact_darkens_uncoupled_columns(sim1):
    pose = template_pose("phantom1")
    contact = np.arange(16) >= 8  # the -x half of the face lifted
    full = sim1.image(pose, FULL, 8.0).astype(float)
    part = sim1.image(pose, contact, 8.0).astype(float)
    assert part[:, :48].mean() < 0.1 * full[:, :48].mean()  # uncoupled side dark
    assert part[:, 80:].mean() > 0.9 * full[:, 80:].mean()  # coupled side unchanged
    edge = part[:, 56:72].mean(axis=0)  # a soft edge, not a step
    assert np.all(np.diff(edge) >= -3) and edge[0] < edge[-1] - 20


def test_weak_force_weakens_coupling(sim1):
    pose = template_pose("phantom1")
    means = [sim1.image(pose, FULL, f).mean() for f in (0.5, 1.0, 2.0, 3.0, 10.0)]
    assert means == sorted(means) and means[0] < 0.6 * means[-1]
    assert abs(means[-1] - means[-2]) < 1.0  # saturated from coupling_full_force_n on


def test_speckle_reproducible_and_seeded():
    pose = template_pose("phantom2")
    a = simulator("phantom2", 0).image(pose, FULL, 8.0)
    b = UltrasoundSimulator("phantom2", seed=0).image(pose, FULL, 8.0)
    c = simulator("phantom2", 1).image(pose, FULL, 8.0)
    np.testing.assert_array_equal(a, b)
    assert np.abs(a.astype(int) - c).mean() > 10  # other speckle
    assert abs(float(a.mean()) - float(c.mean())) < 5  # same tissue statistics


def test_speckle_moves_with_the_phantom(sim1):
    """The same probe pose relative to the phantom gives the same image wherever the phantom is."""
    T_pp = pressed_pose("phantom1", dx=0.003)
    ref = sim1.image(T_pp, FULL, 8.0)
    rng = np.random.default_rng(0)
    for _ in range(3):
        T_wp = np.eye(4)  # phantom somewhere in the world
        T_wp[:3, :3] = Rotation.from_rotvec(rng.normal(size=3)).as_matrix()
        T_wp[:3, 3] = rng.normal(size=3)
        T_w_probe = T_wp @ T_pp
        np.testing.assert_array_equal(sim1.image(np.linalg.inv(T_wp) @ T_w_probe, FULL, 8.0), ref)
    # and it is tissue-fixed: a 1.25 mm lateral slide shifts the speckle by 4 columns
    slid = sim1.image(pressed_pose("phantom1", dx=0.003 + 0.00125), FULL, 8.0).astype(float)
    shifted = np.corrcoef(slid[:100, :-4].ravel(), ref[:100, 4:].ravel().astype(float))[0, 1]
    assert shifted > 0.8


def test_shadow_below_bone():
    """Spine, probe along the midline: in every column that meets bone, the mean intensity
    below the bone surface is under 20% of that above it; the surface itself is bright."""
    sim = simulator("spine")
    pose = pressed_pose("spine")
    img = sim.image(pose, FULL, 8.0).astype(float)
    bone = sim.labels(pose) >= FIRST_REGION_LABEL
    cols = np.nonzero(bone[:-8].any(axis=0))[0]
    assert cols.size > 20
    above, rim, below = [], [], []
    for j in cols:
        top = int(np.argmax(bone[:, j]))  # first bone row of this scanline
        above.append(img[2 : top - 2, j])
        rim.append(img[top : top + 2, j])
        below.append(img[top + 6 :, j])
    above, rim, below = (np.concatenate(v).mean() for v in (above, rim, below))
    assert below < 0.2 * above
    assert rim > 1.3 * above


def test_lesion_echogenicity():
    for name, darker in (("phantom1", True), ("phantom2", False)):
        sim = simulator(name)
        pose = pressed_pose(name)
        img = sim.image(pose, FULL, 8.0).astype(float)
        labels = sim.labels(pose)
        lesion = labels == FIRST_REGION_LABEL + get_phantom(name).target_region
        tissue = labels == LABEL_BACKGROUND
        assert lesion.sum() > 200
        ratio = img[lesion].mean() / img[tissue].mean()
        assert (ratio < 0.85) if darker else (ratio > 1.1)


def _reference_labels(spec, T, cfg):
    """Labels from PhantomSpec.surface_height and TissueRegion.contains, with the same
    per-scanline tissue compression as the simulator."""
    H, W = cfg.image_shape
    dz, dx = cfg.pixel_spacing_m
    u = (np.arange(W) + 0.5) * dx - cfg.width_m / 2
    d = (np.arange(H) + 0.5) * dz
    R, t = T[:3, :3], T[:3, 3]
    face = t + u[:, None] * R[:, 0]
    s, zf = spec.surface_height(face[:, 0], face[:, 1]), face[:, 2]
    stretch = np.where((s > zf) & (zf > 0), s / np.where(zf > 0, zf, 1.0), 1.0)
    P = t + u[None, :, None] * R[:, 0] - d[:, None, None] * R[:, 2]
    P[..., 2] *= np.minimum(stretch, 4.0)[None, :]
    inside = P[..., 2] <= spec.surface_height(P[..., 0], P[..., 1])
    ref = np.where(P[..., 2] < 0, 1, np.where(inside, LABEL_BACKGROUND, 0))
    for k, region in enumerate(spec.regions):
        ref = np.where(region.contains(P) & (ref >= LABEL_BACKGROUND), FIRST_REGION_LABEL + k, ref)
    return ref


@pytest.mark.parametrize("name", sorted(PHANTOMS))
def test_labels_agree_with_phantom_geometry(name):
    spec = PHANTOMS[name]
    sim = simulator(name)
    rng = np.random.default_rng(3)
    for _ in range(4):
        R = Rotation.from_rotvec(rng.normal(size=3) * 0.3).as_matrix()
        T = pose_matrix(spec.target_surface_point + rng.normal(size=3) * (0.015, 0.015, 0.004), R)
        mismatch = np.mean(sim.labels(T) != _reference_labels(spec, T, sim.config))
        assert mismatch < 0.005  # boundary pixels only (height map and cell quantization)


def test_pressing_compresses_tissue():
    """A harder press moves the lesion up, by less than the indentation (soft tissue)."""
    sim = simulator("phantom1")
    dz = sim.config.pixel_spacing_m[0]
    spec = get_phantom("phantom1")
    rows = []
    for indent in (0.0, 0.006):
        lesion = sim.labels(probe_pose_on_surface(spec, 0.02, 0.0, indent_m=indent)) == FIRST_REGION_LABEL
        rows.append(np.nonzero(lesion)[0].mean())
    shift = (rows[0] - rows[1]) * dz
    depth_fraction = 1.0 - spec.regions[0].center[2] / spec.size[2]  # lesion depth / height
    assert shift == pytest.approx(0.006 * depth_fraction, abs=0.0006)


@pytest.mark.parametrize(
    "pose, match",
    [
        (np.full((4, 4), np.nan), "finite"),
        (np.eye(3), "4x4"),
        (np.diag([1.0, 1.0, 2.0, 1.0]), "rigid"),
        (np.diag([1.0, 1.0, -1.0, 1.0]), "rigid"),
    ],
)
def test_bad_pose_raises(sim1, pose, match):
    with pytest.raises(ValueError, match=match):
        sim1.image(pose, FULL, 8.0)
    with pytest.raises(ValueError, match=match):
        sim1.labels(pose)


def test_inf_translation_raises(sim1):
    T = template_pose("phantom1")
    T[0, 3] = np.inf
    with pytest.raises(ValueError, match="T_phantom_probe must be finite"):
        sim1.image(T, FULL, 8.0)


@pytest.mark.parametrize(
    "contact, force, match",
    [
        (np.ones((2, 8)), 5.0, "1-D"),
        (np.ones(1), 5.0, "n >= 2"),
        (np.full(16, 1.5), 5.0, r"\[0, 1\]"),
        (np.full(16, np.nan), 5.0, r"\[0, 1\]"),
        (FULL, -1.0, "normal_force"),
        (FULL, float("nan"), "normal_force"),
    ],
)
def test_bad_coupling_input_raises(sim1, contact, force, match):
    with pytest.raises(ValueError, match=match):
        sim1.image(template_pose("phantom1"), contact, force)
    with pytest.raises(ValueError, match=match):
        sim1.coupled(contact, force)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"width_m": 0.0}, "width_m"),
        ({"image_shape": (8, 128)}, "image_shape"),
        ({"coupling_full_force_n": 0.2}, "coupling_full_force_n"),
        ({"dynamic_range_db": float("inf")}, "dynamic_range_db"),
        ({"acoustics": {"background": TissueAcoustics(1.0, 1.54, 0.5)}}, "acoustics"),
    ],
)
def test_config_validation_names_the_field(kwargs, field):
    with pytest.raises(ValueError, match=f"UltrasoundConfig.{field}"):
        UltrasoundConfig(**kwargs)


def test_bad_seed_raises():
    with pytest.raises(ValueError, match="seed"):
        UltrasoundSimulator("phantom1", seed=-1)


def test_other_image_size():
    cfg = UltrasoundConfig(image_shape=(96, 64), depth_m=0.05, width_m=0.03)
    sim = UltrasoundSimulator("phantom3", cfg)
    img = sim.image(template_pose("phantom3"), np.ones(5), 8.0)
    assert img.shape == (96, 64) and img.max() > 0


def test_speckle_free_rendering_is_the_mean_structure(sim1):
    pose = template_pose("phantom1")
    speckled = sim1.image(pose, FULL, 8.0).astype(float)
    smooth = sim1.image(pose, FULL, 8.0, speckle=False).astype(float)
    tissue = sim1.labels(pose) == LABEL_BACKGROUND
    assert abs(smooth[tissue].mean() - speckled[tissue].mean()) < 4  # same mean gray (log-speckle bias)
    assert smooth[tissue].std() < 0.4 * speckled[tissue].std()  # no speckle


def test_unchecked_inputs_give_the_same_image(sim1):
    """validate=False (the env's hot path) skips the checks, not any of the imaging."""
    rng = np.random.default_rng(4)
    for dx in (0.0, 0.004, -0.01):
        T = pressed_pose(sim1.phantom, 8.0, dx=dx)
        contact = np.clip(rng.uniform(-0.5, 1.5, 16), 0.0, 1.0)
        assert sim1.coupled(contact, 8.0, validate=False) == sim1.coupled(contact, 8.0)
        np.testing.assert_array_equal(sim1.image(T, contact, 8.0, validate=False), sim1.image(T, contact, 8.0))
