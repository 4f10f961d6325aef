"""Procedural phantoms: drawn from a seed, valid PyBullet bodies with the lesion inside, imaged as the built-ins."""

import gymnasium as gym
import numpy as np
import pytest

import sonobot.env  # noqa: F401
from sonobot.baselines.scripted import PrivilegedController
from sonobot.evaluation import run_episode
from sonobot.sim.phantoms import PhantomSpec
from sonobot.sim.procedural import (BASE_SIZE, CURVED_HEIGHT, FACE_REACH, SEED_RANGES, SHAPES, SIZE_SCALE, face_on_one_part, face_relief,
                                   procedural_phantom)
from sonobot.sim.world import World, WorldConfig
from sonobot.ultrasound import UltrasoundConfig, UltrasoundSimulator
from sonobot.ultrasound.simulator import FIRST_REGION_LABEL, LABEL_BACKGROUND, probe_pose_on_surface

HELDOUT = SEED_RANGES["procedural_heldout"]


def first_of_each_shape(seeds: range) -> dict[str, PhantomSpec]:
    found: dict[str, PhantomSpec] = {}
    for seed in seeds:
        spec = procedural_phantom(seed)
        found.setdefault(spec.shape, spec)
        if len(found) == len(SHAPES):
            return found
    raise AssertionError("not every shape drawn")


SPECS = first_of_each_shape(HELDOUT)


def test_the_same_seed_gives_the_same_phantom_within_the_ranges():
    assert procedural_phantom(123) == procedural_phantom(123) != procedural_phantom(124)
    for seed in range(40):
        spec = procedural_phantom(seed)
        lo, hi = SIZE_SCALE
        sx, sy, h = spec.size
        assert all(lo * b - 1e-12 <= s <= hi * b + 1e-12 for s, b in zip((sx, sy), BASE_SIZE))
        curved = spec.shape in ("ellipsoid", "cylinder")
        assert h <= hi * BASE_SIZE[2] + 1e-12 and (h <= CURVED_HEIGHT * min(sx, sy) / 2 + 1e-12 if curved else h >= lo * BASE_SIZE[2] - 1e-12)
        assert face_relief(spec, *spec.target_center[:2]) < 0.006  # a face held vertical couples on it
    with pytest.raises(ValueError, match="seed must be an integer >= 0"):
        procedural_phantom(-1)


def test_training_and_heldout_draws_never_meet():
    train, held = SEED_RANGES["procedural"], SEED_RANGES["procedural_heldout"]
    assert set(range(train.start, train.stop)).isdisjoint(range(held.start, held.stop))
    specs = {procedural_phantom(s) for s in range(train.start, train.start + 150)}
    assert specs.isdisjoint(procedural_phantom(s) for s in range(held.start, held.start + 150))
    for name, seeds in SEED_RANGES.items():  # a world draws from its own range only
        w = World(WorldConfig(phantom=name), seed=0)
        try:
            drawn = set()
            for k in range(12):
                w.reset(seed=k)
                drawn.add(int(w.phantom.name.removeprefix("procedural")))
            assert drawn <= set(seeds) and len(drawn) == 12
        finally:
            w.close()


def test_a_bumpy_lesion_lies_where_the_face_holds_on_one_part_of_the_solid():
    spec = SPECS["bumpy"]
    parts = spec.convex_parts()
    assert len(parts) == 1 + len(spec.bumps)
    for pts, (cx, cy, rx, ry) in zip(parts[1:], spec.bump_rings()):  # no bump hull reaches past where its bump leaves the top
        assert np.all(((pts[:, 0] - cx) / rx) ** 2 + ((pts[:, 1] - cy) / ry) ** 2 <= 1 + 1e-6)
        assert pts[:, 2].min() == 0.0 and pts[:, 2].max() <= spec.surface_height(cx, cy) + 1e-9
    for seed in range(HELDOUT.start, HELDOUT.start + 60):
        drawn = procedural_phantom(seed)
        if drawn.shape == "bumpy":
            assert face_on_one_part(drawn, *drawn.target_center[:2]), drawn.name
    one = PhantomSpec(name="b", shape="bumpy", size=(0.14, 0.11, 0.04), bumps=((0, 0, 0.03, 0.05, 0.05, 0.015),))  # its ring: 37 mm
    assert np.allclose(one.bump_rings(), [(0, 0, 0.05 * np.sqrt(5 / 9), 0.05 * np.sqrt(5 / 9))])
    assert face_on_one_part(one, 0, 0) and face_on_one_part(one, 0.065, 0)  # on the bump, beside it
    assert not face_on_one_part(one, 0.05 - FACE_REACH, 0)  # across its edge


@pytest.mark.parametrize("shape", SHAPES)
def test_a_procedural_phantom_is_a_body_with_its_lesion_inside(shape):
    spec = SPECS[shape]
    lesion = spec.regions[spec.target_region]
    cx, cy, cz = lesion.center
    assert 0 < cz - lesion.half_extents[2] and cz + lesion.half_extents[2] < spec.surface_height(cx, cy)
    w = World(WorldConfig(phantom=spec), seed=0)
    try:
        w.reset(seed=0, pose=(0.33, 0.0, 0.3))
        assert w.client.getCollisionShapeData(w.phantom_id, -1)
        T = w.phantom_pose()
        rng = np.random.default_rng(0)
        points = [(cx, cy)] + [tuple(rng.uniform(-0.3, 0.3) * np.asarray(spec.size[:2])) for _ in range(8)]
        for x, y in points:  # a ray down meets the body where the surface height says, and the lesion lies below it
            top = spec.surface_height(x, y)
            a, b = (T @ np.array([x, y, top + 0.01, 1.0]))[:3], (T @ np.array([x, y, -0.001, 1.0]))[:3]
            hit = w.client.rayTest(a.tolist(), b.tolist())[0]
            assert hit[0] == w.phantom_id and abs(hit[3][2] - top) < 0.0008, (x, y, hit[3][2], top)
    finally:
        w.close()


@pytest.mark.parametrize("shape", SHAPES)
def test_the_us_image_shows_the_lesion_when_the_probe_is_over_it(shape):
    spec = SPECS[shape]
    sim = UltrasoundSimulator(spec, UltrasoundConfig(), seed=0)
    cx, cy, _ = spec.target_center
    pose = probe_pose_on_surface(spec, cx, cy, indent_m=0.002)
    img, labels = sim.image(pose, np.ones(16), 8.0).astype(float), sim.labels(pose)
    lesion, tissue = labels == FIRST_REGION_LABEL + spec.target_region, labels == LABEL_BACKGROUND
    assert lesion.sum() > 150 and tissue.sum() > 1000
    ratio = img[lesion].mean() / img[tissue].mean()
    echo = spec.regions[spec.target_region].echogenicity
    assert ratio < 0.85 if echo is None else ratio > 1.1
    beside = probe_pose_on_surface(spec, cx + 0.035 * (1 if cx < 0 else -1), cy, indent_m=0.002)  # 3 cm over: no lesion
    assert not np.any(sim.labels(beside) == FIRST_REGION_LABEL + spec.target_region)


def test_the_privileged_controller_images_every_shape():
    for shape, spec in SPECS.items():
        env = gym.make("sonobot/UltrasoundScan-v0", phantom=spec, terminate_on_success=True)
        controller = PrivilegedController(env.unwrapped)
        result = run_episode(env, lambda obs, info: controller.act(info), 1)
        env.close()
        assert result.success and result.safety_violation is None, (shape, result)


def test_procedural_phantoms_in_the_env_keep_few_models():
    from sonobot.env.scan_env import MAX_PHANTOM_MODELS
    from sonobot.sim.world import MAX_MESH_BODIES

    env = gym.make("sonobot/UltrasoundScan-v0", phantom="procedural_heldout")
    for seed in range(MAX_PHANTOM_MODELS + 3):
        env.reset(seed=seed)
        env.step(np.zeros(3))
    u = env.unwrapped
    assert len(u._us_sims) <= MAX_PHANTOM_MODELS and u.known_phantom() is u.world.nominal_phantom
    meshes = [k for k in u.world._phantom_bodies if k[0] in ("ellipsoid", "cylinder", "bumpy")]
    assert len(meshes) <= MAX_MESH_BODIES
    env.close()
