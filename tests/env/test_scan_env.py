"""The Gymnasium environment: registration, checkers, determinism, info, bad input."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import sonobot
from sonobot.baselines.scripted import PrivilegedController
from sonobot.env import ENV_IDS
from sonobot.env.contact import ForceContact
from sonobot.env.scan_env import PRIVILEGED_INFO, SENSOR_INFO
from sonobot.sim.phantoms import PhantomSpec


def test_ids_are_registered_on_import():
    assert sonobot.env.ENV_IDS and all(i in gym.registry for i in ENV_IDS)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_gymnasium_and_sb3_checkers_pass(env_id):
    env = gym.make(env_id, max_episode_seconds=1.0, image_size=64)
    gym_check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped, warn=False)
    env.close()


@pytest.mark.parametrize("obs_mode", ["rgb", "rgb_force_us"])
def test_observation_modes(obs_mode):
    env = gym.make("sonobot/UltrasoundScan-v0", obs_mode=obs_mode, max_episode_seconds=1.0, image_size=64)
    gym_check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert set(info) == set(SENSOR_INFO) and set(info["privileged"]) == set(PRIVILEGED_INFO)  # every key documented
    assert info["joint_positions"].shape == (6,) and info["in_contact"] is False and info["privileged"]["in_contact"] is False
    image = obs if obs_mode == "rgb" else obs["image"]
    assert image.flags.c_contiguous  # pickles fast to a SubprocVecEnv parent
    env.close()


def rollout(seed, actions, **kw):
    env = gym.make("sonobot/UltrasoundScan-v0", image_size=64, **kw)
    obs, info = env.reset(seed=seed)
    out = [obs.astype(float).ravel()[::97]]
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append(np.concatenate([obs.astype(float).ravel()[::97], [r], info["probe_position"], info["contact_force"]]))
    env.close()
    return out


def test_same_seed_same_actions_same_trajectory():
    rng = np.random.default_rng(0)
    actions = rng.uniform(-15, 15, (15, 3)).astype(np.float32)
    a = rollout(3, actions, motion="moving", interference="both")
    b = rollout(3, actions, motion="moving", interference="both")
    assert all(np.allclose(x, y) for x, y in zip(a, b))
    c = rollout(4, actions, motion="moving", interference="both")
    assert not all(np.allclose(x, y) for x, y in zip(a, c))


def test_nan_action_is_refused_and_the_robot_untouched():
    env = gym.make("sonobot/UltrasoundScan-v0", image_size=64)
    _, info = env.reset(seed=0)
    with pytest.raises(ValueError, match="non-finite"):
        env.step(np.array([np.nan, 0, 0], np.float32))
    w = env.unwrapped.world
    assert w.t == 0.0 and np.allclose(w.probe_pose()[0], info["probe_position"])
    env.close()


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(action_mode="torque"), "action_mode"),
        (dict(obs_mode="depth"), "obs_mode"),
        (dict(phantom="phantom9"), "phantom"),
        (dict(motion="spinning"), "motion"),
        (dict(interference="rain"), "interference"),
        (dict(agent_hz=7.0), "whole multiple"),
        (dict(image_size=0), "image_size"),
        (dict(colour="red"), "unknown option"),
        (dict(phantom={"shape": "box"}), "phantom"),
        (dict(yaw_range_deg=-5.0), "yaw_range_deg"),
        (dict(yaw_range_deg=float("nan")), "yaw_range_deg"),
        (dict(force_frame="tool"), "force_frame"),
        (dict(force_frame="surface", action_mode="position"), "action_mode 'force'"),
        (dict(camera_pose=((0.6, -0.3, float("nan")), (0.3, 0.0, 0.07))), "camera_pose eye"),
        (dict(camera_pose=((0.6, -0.3, 0.4), (0.3, 0.0, 0.07), (1, 2, 3))), "camera_pose must be"),
        (dict(camera_pose=((0.6, -0.3), (0.3, 0.0, 0.07))), r"camera_pose eye .*shape \(3,\)"),
        (dict(stiffness_range=(1.0, 2.0, 3.0)), r"stiffness_range .*shape \(2,\)"),
        (dict(stiffness_range=(1.0, float("inf"))), "stiffness_range"),
        (dict(force_noise_std=float("nan")), "force_noise_std"),
        (dict(contact={"on_n": 1.0}), "ContactConfig"),
    ],
)
def test_bad_options_fail_at_construction(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make("sonobot/UltrasoundScan-v0", **kwargs)


def test_a_zero_yaw_range_squares_the_phantom_and_keeps_every_other_draw():
    poses = []
    for yaw_range in (20.0, 0.0):
        env = gym.make("sonobot/UltrasoundScan-v0", image_size=64, phantom="random", yaw_range_deg=yaw_range)
        _, info = env.reset(seed=3)
        w = env.unwrapped.world
        pose = info["privileged"]["phantom_pose"]
        np.testing.assert_allclose(pose, [*w.phantom_position[:2], w.phantom_yaw])
        poses.append((pose, w.phantom.name))
        env.close()
    (tilted, name20), (square, name0) = poses
    assert abs(tilted[2]) > 1e-3 and square[2] == 0.0
    np.testing.assert_allclose(square[:2], tilted[:2])  # the same placement, only the yaw differs
    assert name0 == name20


def test_user_phantom_spec_is_accepted():
    spec = PhantomSpec("mine", "box", (0.12, 0.09, 0.05), stiffness=2.5)
    env = gym.make("sonobot/UltrasoundScan-v0", phantom=spec, image_size=64)
    env.reset(seed=1)
    assert env.unwrapped.world.phantom.name == "mine"
    env.close()


def test_render_shows_camera_us_and_force():
    env = gym.make("sonobot/UltrasoundScan-v0", image_size=64, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (64, 192, 3) and frame.dtype == np.uint8
    env.close()


def test_privileged_controller_reaches_a_stable_image_of_the_target():
    env = gym.make("sonobot/UltrasoundScan-v0", terminate_on_success=True, image_size=64)
    obs, info = env.reset(seed=0)
    ctrl = PrivilegedController(env.unwrapped)
    d0 = np.linalg.norm(info["probe_position"] - info["privileged"]["target_position"])
    assert d0 == pytest.approx(info["privileged"]["initial_distance"])
    sensed, truth, contact = [], [], ForceContact()
    for _ in range(env.unwrapped.max_steps):
        obs, r, term, trunc, info = env.step(ctrl.act(info))
        sensed.append(info["in_contact"])
        truth.append(info["privileged"]["in_contact"])
        assert info["in_contact"] == contact.update(info["contact_force"])  # read from the F/T force alone
        if term or trunc:
            break
    assert info["is_success"] and info["safety_violation"] is None
    assert info["privileged"]["us_similarity"] >= env.unwrapped.cfg.success.similarity_threshold
    assert info["us_similarity"] > 0.5  # the test-time template (a yaw bank) sees the target too
    assert 0.5 < d0 / info["path_length"] <= 1.0  # efficiency index, paper Section III-B
    assert any(sensed) and np.mean(np.equal(sensed, truth)) >= 0.95  # the sensor's contact agrees with PyBullet's
    env.close()


def test_info_reports_the_applied_action_and_whether_the_yaw_can_be_seen():
    for phantom, visible in (("phantom1", True), ("phantom3", False)):
        env = gym.make("sonobot/UltrasoundScan-v0", image_size=64, phantom=phantom)
        _, info = env.reset(seed=0)
        assert info["privileged"]["phantom_yaw_visible"] is visible and info["last_action"].tolist() == [0.0, 0.0, 0.0]
        _, _, _, _, info = env.step(np.array([1.0, -2.0, 3.0], dtype=np.float32))
        assert info["last_action"].tolist() == [1.0, -2.0, 3.0]
        _, _, _, _, info = env.step(np.array([1e300, -1e300, 3.0]))
        assert info["last_action"].tolist() == [15.0, -15.0, 3.0]  # the action applied, clipped
        env.close()


def test_complex_action_is_refused_and_force_peak_is_the_steps_highest_cycle():
    env = gym.make("sonobot/UltrasoundScan-v0", image_size=16)
    _, info = env.reset(seed=0)
    assert info["force_peak"] == pytest.approx(np.linalg.norm(info["contact_force"]))
    with pytest.raises(ValueError, match="real numbers"):
        env.step(np.array([1 + 1j, 0, 0]))
    assert env.unwrapped.world.t == 0.0
    arm = env.unwrapped.arm
    for _ in range(80):  # down onto the phantom and press
        _, _, _, _, info = env.step(np.array([0.0, 0.0, -12.0], np.float32))
        cycles = arm.last_report.cycle_forces
        assert info["force_peak"] == max(cycles) >= np.linalg.norm(info["contact_force"]) - 1e-12
    assert info["force_peak"] > 11.0
    env.close()


def test_the_test_time_template_needs_no_true_pose():
    """The same US image reads the same test-time similarity and lateral offset whatever the
    phantom's drawn yaw and stiffness; the referee's true-pose similarity does not."""
    from sonobot.ultrasound.templates import pressed_view

    env = gym.make("sonobot/UltrasoundScan-v0", image_size=64, stiffness_range=(1.0, 6.0)).unwrapped
    readings, referee, draws, images = [], [], [], None
    for seed in (0, 1, 2):
        env.reset(seed=seed)
        draws.append((env.world.phantom_yaw, env.world.phantom.stiffness))
        assert env.known_phantom() == env.world_config.candidate_phantoms()[0]  # the nominal spec, not the drawn one
        if images is None:  # views of the target at three yaws, the same images in every episode
            images = [pressed_view(env._us_sim(), yaw, spec=env.known_phantom()) for yaw in (-12.0, 0.0, 7.0)]
        readings.append([tuple(env._bank().match(image)) for image in images])
        referee.append([env._matcher().relative(image) for image in images])
    env.close()
    assert len({round(y, 6) for y, _ in draws}) == 3 and len({round(k, 6) for _, k in draws}) == 3
    assert readings[0] == readings[1] == readings[2]
    assert readings[0][1][0] == pytest.approx(1.0) and readings[0][1][4] == 0.0  # the yaw-0 view matches the yaw-0 template
    assert not np.allclose(referee[0], referee[1])  # the true-pose template moves with the draw
