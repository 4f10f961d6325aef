"""The scene-reconstruction baseline: noise model, calibration, model fit, occlusion, an episode, bad input."""

import math

import gymnasium as gym
import numpy as np
import pytest

import sonobot.env  # noqa: F401  (registers the env ids)
from sonobot.baselines.depth_camera import (
    CameraCalibration,
    DepthBaselineConfig,
    DepthCamera,
    DepthCameraBaseline,
    DepthCameraConfig,
    DepthNoiseConfig,
    ReconstructionConfig,
    fit_phantom_pose,
    model_signed_distance,
    reconstruct,
    simulate_depth_noise,
)
from sonobot.evaluation import run_episode
from sonobot.sim.phantoms import PHANTOMS
from sonobot.sim.world import InterferenceConfig, World, WorldConfig, rot_z

IDEAL = DepthNoiseConfig(sigma_0=0.0, sigma_z2=0.0, dropout=0.0)
TARGET_TOLERANCE = 0.004
"""Measured: phantom1, default noise, reset seeds 0-19: largest horizontal target error 3.4 mm
(mean 0.4 mm); the worst views see the phantom's +x wall at a grazing angle (~20 points)."""


@pytest.fixture(scope="module")
def world():
    w = World(WorldConfig(phantom="phantom1"), seed=0)
    yield w
    w.close()


def scan(world, camera):
    depth, calib = camera.capture(world)
    return reconstruct(calib.back_project(depth), world.phantom, probe_position=world.probe_pose()[0])


def to_world(local, pose):
    x, y, yaw = pose
    return local @ rot_z(yaw).T + np.array([x, y, 0.0])


def box_cloud(spec, pose, rng, sigma=0.0005):
    """Points on the top, +x and −y walls of a box phantom at `pose`, with Gaussian noise."""
    sx, sy, h = spec.size
    u, v, w = np.linspace(-sx / 2, sx / 2, 40), np.linspace(-sy / 2, sy / 2, 30), np.linspace(0.006, h, 10)
    top = np.array([(a, b, h) for a in u for b in v])
    front = np.array([(sx / 2, b, c) for b in v for c in w])
    side = np.array([(a, -sy / 2, c) for a in u for c in w])
    pts = to_world(np.vstack([top, front, side]), pose)
    return pts + rng.normal(0.0, sigma, pts.shape)


# ---------------------------------------------------------------------------- noise model
def test_noise_std_grows_with_distance_as_configured():
    cfg = DepthNoiseConfig(dropout=0.0)
    rng = np.random.default_rng(0)
    stds = []
    for z in (0.3, 0.6, 1.2):
        out = simulate_depth_noise(np.full((80, 80), z), cfg, rng)
        assert np.isfinite(out).all()
        stds.append(float(np.std(out.astype(np.float64) - z)))
        assert stds[-1] == pytest.approx(float(cfg.sigma(z)), rel=0.1)
    assert stds[0] < stds[1] < stds[2]


def test_dropout_fraction_range_and_edges():
    flat = np.full((100, 100), 0.5)
    out = simulate_depth_noise(flat, DepthNoiseConfig(dropout=0.1), np.random.default_rng(1))
    assert np.isnan(out).mean() == pytest.approx(0.1, abs=0.015)
    # a 10 cm step between columns 49 and 50: a discontinuity, no measurement beside it
    step = np.where(np.arange(100)[None, :] < 50, 0.5, 0.6) * np.ones((100, 1))
    for width, cols in ((1, [49, 50]), (2, [48, 49, 50, 51]), (0, [])):
        out = simulate_depth_noise(step, DepthNoiseConfig(dropout=0.0, edge_width=width), np.random.default_rng(2))
        missing = np.where(np.isnan(out).all(axis=0))[0].tolist()
        assert missing == cols and np.isfinite(np.delete(out, cols, axis=1)).all()
    # out of range (the floor far below): missing
    far = simulate_depth_noise(np.full((8, 8), 2.0), DepthNoiseConfig(dropout=0.0), np.random.default_rng(3))
    assert np.isnan(far).all()


def test_noise_is_seeded(world):
    a = simulate_depth_noise(np.full((32, 32), 0.5), DepthNoiseConfig(), np.random.default_rng(7))
    b = simulate_depth_noise(np.full((32, 32), 0.5), DepthNoiseConfig(), np.random.default_rng(7))
    c = simulate_depth_noise(np.full((32, 32), 0.5), DepthNoiseConfig(), np.random.default_rng(8))
    assert np.array_equal(a, b, equal_nan=True) and not np.array_equal(a, c, equal_nan=True)
    world.reset(seed=0)
    d1, _ = DepthCamera(seed=5).capture(world)
    d2, _ = DepthCamera(seed=5).capture(world)
    assert np.array_equal(d1, d2, equal_nan=True)


# ---------------------------------------------------------------------------- calibration and fit
def test_calibrated_cloud_lies_on_the_true_phantom(world):
    """Noise-free depth back-projected with the known calibration: the phantom's points lie
    on the true model to 0.1 mm, the table's at z = 0."""
    world.reset(seed=3)
    depth, calib = DepthCamera(DepthCameraConfig(noise=IDEAL)).capture(world)
    assert isinstance(calib, CameraCalibration) and calib.K[0, 0] > 0
    rec = reconstruct(calib.back_project(depth), world.phantom, probe_position=world.probe_pose()[0])
    local = (rec.points - world.phantom_position) @ rot_z(world.phantom_yaw)
    assert np.percentile(np.abs(model_signed_distance(world.phantom, local)), 95) < 1e-4
    pts = calib.back_project(depth).reshape(-1, 3)
    far = np.linalg.norm(pts[:, :2] - world.phantom_position[:2], axis=1) > 0.15
    table = pts[far & (np.abs(pts[:, 2]) < 0.003) & (pts[:, 0] > 0.1)]
    assert len(table) > 1000 and np.percentile(np.abs(table[:, 2]), 95) < 1e-4
    assert world.render_depth().shape == (world.config.camera.height, world.config.camera.width)
    with pytest.raises(ValueError, match="aspect"):
        world.render_depth(100, 50)


def test_fit_recovers_pose_and_resolves_symmetry_by_the_prior():
    spec = PHANTOMS["phantom1"]
    rng = np.random.default_rng(0)
    truth = (0.34, -0.03, math.radians(12.0))
    for turned in (0.0, math.pi):  # a box turned by π looks the same: the yaw nearest the prior (0) comes back
        pts = box_cloud(spec, (truth[0], truth[1], truth[2] + turned), rng)
        fit = fit_phantom_pose(pts, spec, ReconstructionConfig())
        assert np.allclose(fit.pose[:2], truth[:2], atol=5e-4)
        assert fit.pose[2] == pytest.approx(truth[2], abs=math.radians(0.5))
        assert np.all(np.sqrt(np.diag(fit.covariance)[:2]) < 1e-3)
    # dome: yaw is not observable, the prior is returned; the centre is found
    dome = PHANTOMS["phantom3"]
    g = np.linspace(-0.06, 0.06, 40)
    xx, yy = np.meshgrid(g, g)
    keep = xx**2 + yy**2 < 0.06**2
    local = np.stack([xx[keep], yy[keep], dome.surface_height(xx[keep], yy[keep])], axis=1)
    fit = fit_phantom_pose(to_world(local, (0.3, 0.05, 0.3)) + rng.normal(0, 5e-4, local.shape), dome, ReconstructionConfig())
    assert np.allclose(fit.pose, (0.3, 0.05, 0.0), atol=5e-4)


def test_reconstruction_accuracy_static_phantom1(world):
    camera = DepthCamera(seed=0)
    for seed in range(5):
        world.reset(seed=seed)
        rec = scan(world, camera)
        assert rec.ok, rec.reason
        err = np.linalg.norm(rec.target[:2] - world.target_position()[:2])
        assert err < TARGET_TOLERANCE, f"seed {seed}: target off by {err * 1000:.2f} mm"
        assert rec.target[2] == pytest.approx(world.target_position()[2], abs=1e-9)  # the model's known height
        assert abs(rec.pose[2] - world.phantom_yaw) < math.radians(0.5)
        assert rec.n_points > 1000 and rec.inlier_fraction > 0.95


def test_occlusion_degrades_the_reconstruction():
    """The occluder (real geometry) hides part of the phantom: fewer points, and a view that
    does not constrain the pose is rejected rather than trusted."""
    occl = InterferenceConfig(occlusion=True, occlusion_rate=100.0, occlusion_duration=(5.0, 5.0))
    w = World(WorldConfig(phantom="phantom1", interference=occl), seed=0)
    camera = DepthCamera(seed=0)
    rejected = 0
    try:
        for seed in range(4):
            w.reset(seed=seed)
            clear = scan(w, camera)
            q, _ = w.joint_state()
            while not w.occluded:  # the occluder appears within a few physics steps at this rate
                w.step(w.inverse_dynamics(q, np.zeros(6), np.zeros(6)))
            occluded = scan(w, camera)
            assert clear.ok and occluded.n_points < 0.7 * clear.n_points
            if not occluded.ok:
                rejected += 1
                assert occluded.reason
    finally:
        w.close()
    assert rejected >= 2  # measured: seeds 1-3 (0, 185 and 149 points left of ~1600-2000)


# ---------------------------------------------------------------------------- controller
def test_episode_reaches_success_without_the_true_target():
    env = gym.make("sonobot/UltrasoundScan-v0", action_mode="position", phantom="phantom1", terminate_on_success=True, image_size=64)
    ctl = DepthCameraBaseline(env, seed=0)

    def act(obs, info):
        blind = {k: v for k, v in info.items() if k != "privileged"}  # the sensor part alone
        action = ctl.act(obs, blind)
        assert env.action_space.contains(action)
        return action

    try:
        for seed in (0, 1):  # one instance, two episodes
            result = run_episode(env, act, seed=seed)
            assert result.success and result.safety_violation is None
            assert 3.0 <= result.force_mean <= 15.0 + 2.0
            # where it ended, in the phantom frame: on phantom 1's target (x = +20 mm, y = 0)
            assert result.final_offset_mm < 5.0 and abs(result.final_probe_x_mm - 20.0) < 5.0 and abs(result.final_probe_y_mm) < 5.0
            assert ctl.phase == "press" and ctl.scans >= 1 and ctl.estimate is not None
    finally:
        env.close()


def test_bad_input_is_refused():
    for cls, kwargs, name in (
        (DepthNoiseConfig, {"sigma_0": -1e-3}, "sigma_0"),
        (DepthNoiseConfig, {"edge_width": 1.5}, "edge_width"),
        (DepthNoiseConfig, {"dropout": 1.0}, "dropout"),
        (DepthNoiseConfig, {"min_range": 1.0, "max_range": 0.5}, "max_range"),
        (DepthCameraConfig, {"width": 0}, "width"),
        (DepthCameraConfig, {"noise": "low"}, "noise"),
        (ReconstructionConfig, {"region_low": (0.5, 0.0), "region_high": (0.1, 0.3)}, "region"),
        (ReconstructionConfig, {"min_points": 0}, "min_points"),
        (ReconstructionConfig, {"max_yaw_offset": -0.1}, "max_yaw_offset"),
        (DepthBaselineConfig, {"press_depth": -0.001}, "press_depth"),
        (DepthBaselineConfig, {"rescan_period_s": -1.0}, "rescan_period_s"),
        (DepthBaselineConfig, {"force_limit": float("nan")}, "force_limit"),
    ):
        with pytest.raises(ValueError, match=name):
            cls(**kwargs)
    with pytest.raises(ValueError, match="rng"):
        simulate_depth_noise(np.ones((4, 4)), DepthNoiseConfig(), rng=0)
    with pytest.raises(ValueError, match="depth"):
        simulate_depth_noise(np.ones(4), DepthNoiseConfig(), np.random.default_rng(0))
    calib = CameraCalibration.from_opengl(np.eye(4), np.eye(4), 8, 8)
    with pytest.raises(ValueError, match="shape"):
        calib.back_project(np.ones((4, 4)))
    with pytest.raises(ValueError, match="PhantomSpec"):
        reconstruct(np.zeros((4, 4, 3)), "phantom1")
    with pytest.raises(ValueError, match="UltrasoundScanEnv"):
        DepthCameraBaseline(object())
    env = gym.make("sonobot/UltrasoundScan-v0", action_mode="force", image_size=64)
    try:
        with pytest.raises(ValueError, match="action_mode"):
            DepthCameraBaseline(env)
    finally:
        env.close()
