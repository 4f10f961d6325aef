"""The privileged controller: approach, lateral servo, integral action of the image on the force."""

import json
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest

import sonobot.env  # noqa: F401  (registers the env ids)
from sonobot.baselines.scripted import PrivilegedController, ScriptedConfig
from sonobot.cli import main
from sonobot.env.scan_env import PRIVILEGED_INFO, SENSOR_INFO

TARGET = np.array([0.33, 0.0, 0.05])


def env_layout(flat: dict) -> dict:
    """A flat info (as these tests write them) laid out as the env lays it out: the keys of
    PRIVILEGED_INFO under "privileged" (in_contact and the similarity in both places); an info
    that has its privileged part already is returned as is."""
    if "privileged" in flat:
        return flat
    info = {k: v for k, v in flat.items() if k in SENSOR_INFO or k not in PRIVILEGED_INFO}
    info["privileged"] = {k: v for k, v in flat.items() if k in PRIVILEGED_INFO}
    return info


class Flat(PrivilegedController):
    """The privileged controller acting on flat infos (:func:`env_layout`)."""

    def act(self, info: dict) -> np.ndarray:
        return super().act(env_layout(info))


def test_the_controller_reads_the_privileged_part_and_refuses_an_info_without_it():
    flat = {"probe_position": TARGET.copy(), "target_position": TARGET, "contact_force": np.array([0.0, 0.0, -12.0]),
            "in_contact": True, "us_coupled": True, "time_s": 0.0}
    with pytest.raises(ValueError, match=r"info\['privileged'\]"):
        PrivilegedController().act(flat)
    sensed = env_layout(flat)
    elsewhere = {**sensed, "privileged": {**sensed["privileged"], "target_position": TARGET + [0.01, 0.0, 0.0]}}
    assert PrivilegedController().act(elsewhere)[0] > 1.0  # it steers by the privileged target
    assert -PrivilegedController().act({**sensed, "in_contact": False})[2] == pytest.approx(12.0)  # and presses by PyBullet's contact


def pressing(t: float, similarity: float | None, target=TARGET, normal=12.0) -> dict:
    """The info of a step on the target, in contact, with the force `normal` (N) settled."""
    info = {"probe_position": target.copy(), "target_position": np.asarray(target, float), "contact_force": np.array([0.0, 0.0, -normal]),
            "in_contact": True, "us_coupled": True, "time_s": t}
    if similarity is not None:
        info["us_similarity"] = similarity
    return info


def normal_commands(ctrl, infos) -> list[float]:
    return [-float(ctrl.act(i)[2]) for i in infos]


def following(ctrl, similarity: float, steps: int, t0: float = 0.0) -> list[float]:
    """Normal-force commands (N) when the measured force follows the last command."""
    out, normal = [], ScriptedConfig().press_force
    for k in range(steps):
        normal = -float(ctrl.act(pressing(t0 + 0.1 * k, similarity, normal=normal))[2])
        out.append(normal)
    return out


def test_a_poor_image_on_a_still_target_raises_the_force_after_the_hold_window():
    c = ScriptedConfig()
    ctrl = Flat()
    forces = following(ctrl, 0.5, 40)
    n = c.boost_delay_steps + 1  # the first step has no previous target to call it still
    assert forces[:n] == [c.press_force] * n and forces[n] > c.press_force
    assert forces[-1] == pytest.approx(c.press_force + c.max_press_boost) and np.all(np.diff(forces) >= 0)
    # a new episode (time restarts) starts again from the nominal force
    assert normal_commands(ctrl, [pressing(0.0, 0.5)]) == [c.press_force]


def test_a_good_image_a_moving_target_or_no_similarity_keep_the_nominal_force():
    c = ScriptedConfig()
    good = normal_commands(Flat(), [pressing(0.1 * k, 0.8) for k in range(30)])
    moving = normal_commands(Flat(), [pressing(0.1 * k, 0.5, TARGET + [0.001 * k, 0, 0]) for k in range(30)])
    blind = normal_commands(Flat(), [pressing(0.1 * k, None) for k in range(30)])  # e.g. force tracking
    assert good == moving == blind == [c.press_force] * 30


def test_the_force_comes_down_when_the_image_recovers():
    ctrl = Flat()
    following(ctrl, 0.5, 20)
    boosted = ctrl.press_boost
    assert boosted > 0
    normal_commands(ctrl, [pressing(2.0 + 0.1 * k, 0.9, normal=12.0 + boosted) for k in range(5)])
    assert 0.0 <= ctrl.press_boost < boosted


def test_proportional_boost_is_a_function_of_the_current_step_alone():
    c = ScriptedConfig(boost_mode="proportional")
    ctrl = Flat(config=c)
    first = normal_commands(ctrl, [pressing(0.0, 0.6)])  # no hold window, no history
    assert first == [pytest.approx(c.press_force + c.proportional_gain * (c.similarity_goal - 0.6))]
    # the same state gives the same command whatever came before, moving target included
    later = normal_commands(ctrl, [pressing(0.1 * k, 0.6, TARGET + [0.001 * k, 0, 0]) for k in range(1, 20)])
    assert later == first * 19
    assert normal_commands(ctrl, [pressing(3.0, 0.2)]) == [pytest.approx(c.press_force + c.max_press_boost)]  # capped
    assert normal_commands(ctrl, [pressing(3.1, 0.9), pressing(3.2, None)]) == [c.press_force] * 2
    off = pressing(3.3, 0.2)
    off["probe_position"] = TARGET + [2 * c.boost_radius, 0, 0]
    assert normal_commands(ctrl, [off]) == [c.press_force]  # only on the target


@pytest.mark.parametrize("kwargs", [{"max_press_boost": -1.0}, {"max_press_boost": 4.0}, {"similarity_goal": float("nan")}, {"boost_delay_steps": 1.5},
                                    {"boost_mode": "derivative"}, {"proportional_gain": -2.0}, {"press_force": float("nan")},
                                    {"press_force": -float("inf")}, {"press_force": 0.0}, {"press_force": -5.0}, {"approach_speed": 0.0},
                                    {"lateral_gain": float("inf")}, {"aim_below": -0.001}, {"admittance_damping": (500.0, 500.0)},
                                    {"admittance_damping": (500.0, float("nan"), 60.0)}, {"max_force": True}, {"press_distance": -1.0}])
def test_bad_image_feedback_settings_are_refused(kwargs):
    with pytest.raises(ValueError, match=next(iter(kwargs))):
        ScriptedConfig(**kwargs)


def test_far_from_the_target_the_probe_slides_back_with_a_light_touch():
    c = ScriptedConfig(press_force=15.0, max_press_boost=0.0, recover_force=4.0)
    lo, hi = c.recover_distance

    def command(offset: float) -> np.ndarray:
        info = pressing(0.0, 0.5, normal=15.0)
        info["probe_position"] = TARGET + [0.0, offset, 0.0]
        info["contact_force"] = np.array([0.0, -6.0, -15.0])  # a slope's push towards the centre
        return Flat(config=c).act(info)

    near, mid, far = command(lo / 2), command((lo + hi) / 2), command(2 * hi)
    assert -near[2] == pytest.approx(15.0) and -mid[2] == pytest.approx(9.5) and -far[2] == pytest.approx(4.0)
    assert far[1] == -c.max_force  # the lateral servo still slides it back at full force
    # off (the default), the imaging force everywhere
    assert -Flat(config=ScriptedConfig(press_force=15.0, max_press_boost=0.0)).act(
        {**pressing(0.0, 0.5), "probe_position": TARGET + [0.0, 2 * hi, 0.0]})[2] == pytest.approx(15.0)


def test_while_the_robot_is_pushed_the_controller_yields_and_then_presses_again():
    info = {**pressing(0.0, 0.5), "probe_position": TARGET + [0.0, 0.03, 0.01]}  # pushed up and aside
    ctrl = Flat()
    assert np.array_equal(ctrl.act({**info, "pushing": True}), np.zeros(3))
    after = ctrl.act({**info, "pushing": False})  # let go: back to the target, pressing
    assert after[1] < 0 and after[2] < 0


@pytest.mark.parametrize("kwargs", [{"recover_force": 0.0}, {"recover_force": 16.0}, {"recover_force": float("nan")},
                                    {"recover_force": True},
                                    {"recover_distance": (0.02, 0.01)}, {"recover_distance": (-0.01, 0.01)}, {"recover_distance": 0.02},
                                    {"recover_distance": (0.01, "far")}])
def test_bad_recovery_settings_are_refused(kwargs):
    with pytest.raises(ValueError, match=next(iter(kwargs))):
        ScriptedConfig(**kwargs)


def test_an_aim_offset_steers_to_a_point_beside_the_target():
    c = ScriptedConfig(press_force=15.0, max_press_boost=0.0, aim_offset=(0.006, -0.003))
    info = {**pressing(0.0, 0.5), "probe_position": TARGET + [0.006, -0.003, 0.0], "contact_force": np.array([0.0, 0.0, -15.0])}
    held = Flat(config=c).act(info)
    assert held[:2] == pytest.approx([0.0, 0.0], abs=1e-6)  # on the aimed point: no lateral command
    plain = Flat(config=ScriptedConfig(press_force=15.0, max_press_boost=0.0)).act(info)
    assert plain[0] < -5 and plain[1] > 2  # the default steers back to the true target
    shifted = {**info, "target_position": TARGET + [0.006, -0.003, 0.0]}
    np.testing.assert_allclose(held, Flat(config=ScriptedConfig(press_force=15.0, max_press_boost=0.0)).act(shifted))


@pytest.mark.parametrize("bad", [(0.2, 0.0), (float("nan"), 0.0), 0.005, (0.001, True), (0.001,)])
def test_bad_aim_offsets_are_refused(bad):
    with pytest.raises(ValueError, match="aim_offset"):
        ScriptedConfig(aim_offset=bad)


def test_a_yaw_blind_controller_steers_to_the_target_turned_back_to_yaw_zero():
    c = ScriptedConfig(press_force=15.0, max_press_boost=0.0)
    centre, yaw = np.array([0.33, 0.0]), np.radians(20.0)
    lesion = np.array([0.0, 0.015])  # the dome's, in its frame
    rot = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    true = np.array([*(centre + rot @ lesion), 0.05])
    at_zero = np.array([*(centre + lesion), 0.05])
    info = {**pressing(0.0, 0.5, target=true), "probe_position": at_zero, "contact_force": np.array([0.0, 0.0, -15.0]),
            "phantom_pose": np.array([*centre, yaw])}
    blind = Flat(config=ScriptedConfig(press_force=15.0, max_press_boost=0.0, yaw_blind="always")).act(info)
    assert blind[:2] == pytest.approx([0.0, 0.0], abs=1e-9)  # already where the yaw-0 target lies
    assert abs(Flat(config=c).act(info)[0]) > 1.0  # the sighted one moves to the true target (5 mm off in x)
    square = {**info, "phantom_pose": np.array([*centre, 0.0])}
    np.testing.assert_allclose(Flat(config=ScriptedConfig(press_force=15.0, max_press_boost=0.0, yaw_blind="always")).act(square),
                               Flat(config=c).act(square))  # at yaw 0 the two agree
    without_pose = {k: v for k, v in info.items() if k != "phantom_pose"}
    with pytest.raises(ValueError, match="phantom_pose"):
        Flat(config=ScriptedConfig(yaw_blind="always")).act(without_pose)
    with pytest.raises(ValueError, match="yaw_blind"):
        ScriptedConfig(yaw_blind="sometimes")


def settled(ctrl, info: dict) -> np.ndarray:
    """The command for `info` after one step in the same state (the target counts as still)."""
    ctrl.act(info)
    return ctrl.act({**info, "time_s": info["time_s"] + 0.1})


def test_a_blind_search_runs_along_the_targets_arc_and_turns_back_at_its_ends():
    c = ScriptedConfig(press_force=15.0, max_press_boost=0.0, yaw_blind="always", sweep_amplitude=0.005)
    centre = np.array([0.33, -0.015])  # the target lies 15 mm from it along +y: its arc runs along x here
    lead = c.lateral_gain * c.sweep_lead

    def command(dx: float, last_x: float, visible: bool = False) -> np.ndarray:
        info = {**pressing(0.0, 0.5), "probe_position": TARGET + [dx, 0.0, 0.0], "contact_force": np.array([0.0, 0.0, -15.0]),
                "phantom_pose": np.array([*centre, 0.0]), "last_action": np.array([last_x, 0.0, -15.0]), "phantom_yaw_visible": visible}
        return settled(Flat(config=c), info)

    assert command(0.0, +2.0)[:2] == pytest.approx([lead, 0.0], abs=1e-6)  # keeps going +x
    assert command(0.002, -2.0)[:2] == pytest.approx([-lead, 0.0], abs=1e-6)  # keeps going -x
    assert command(0.006, +2.0)[:2] == pytest.approx([-lead, 0.0], abs=1e-6)  # past the end: back
    assert command(-0.006, -2.0)[:2] == pytest.approx([lead, 0.0], abs=1e-6)
    unseen = replace(c, yaw_blind="unseen")
    info = {**pressing(0.0, 0.5), "contact_force": np.array([0.0, 0.0, -15.0]), "phantom_pose": np.array([*centre, 0.0]),
            "last_action": np.array([2.0, 0.0, -15.0]), "phantom_yaw_visible": True}
    np.testing.assert_allclose(settled(Flat(config=unseen), info), settled(Flat(config=replace(c, yaw_blind="never")), info))
    assert settled(Flat(config=unseen), {**info, "phantom_yaw_visible": False})[0] == pytest.approx(lead, abs=1e-6)
    moving = Flat(config=unseen)
    moving.act({**info, "phantom_yaw_visible": False})
    shifted = {**info, "phantom_yaw_visible": False, "time_s": 0.1, "target_position": TARGET + [0.0, 0.003, 0.0]}
    assert moving.act(shifted)[0] == pytest.approx(0.0, abs=1e-6)  # no search while the target moves
    for bad in ({"sweep_amplitude": 0.05}, {"sweep_amplitude": float("nan")}, {"sweep_lead": 0.0}, {"yaw_blind": True}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            ScriptedConfig(**bad)


def test_no_feedback_without_boost():
    c = ScriptedConfig(max_press_boost=0.0)
    assert following(Flat(config=c), 0.3, 40) == [c.press_force] * 40


@pytest.mark.parametrize("kwargs", [{}, {"noise_std": 1.0, "rng": np.random.default_rng(1)}])
def test_commands_stay_in_the_action_space(kwargs):
    ctrl = Flat(**kwargs)
    far = {"probe_position": np.array([0.3, 0.0, 0.17]), "target_position": TARGET, "contact_force": np.zeros(3), "in_contact": False, "time_s": 0.0}
    for info in [far] + [pressing(0.1 * k, 0.3) for k in range(1, 60)]:
        assert np.all(np.abs(ctrl.act(info)) <= ScriptedConfig().max_force)


def test_scripted_experiment_runs_one_case(tmp_path):
    assert main(["experiment", "scripted", "--phantoms", "phantom1", "--motions", "static", "--episodes", "1", "--out-dir", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "scripted.json").read_text())
    assert set(summary) == {"phantom1/static", "seed", "max_press_boost", "boost_mode", "press_force", "recover_force", "aim_offset_mm", "yaw_blind",
                           "yaw_range_deg", "sweep_mm", "sweep_lead_mm", "interference", "camera_blind", "force_frame", "wall_s", "machine"}
    assert summary["interference"] == "none" and summary["camera_blind"] is False and summary["force_frame"] == "world"
    assert summary["phantom1/static"]["success_rate"] == 1.0 and summary["press_force"] == 12.0
    assert main(["experiment", "scripted", "--episodes", "1", "--aim-offset-mm", "200", "0", "--out-dir", str(tmp_path / "bad")]) == 2
    assert main(["experiment", "scripted", "--episodes", "1", "--yaw-range-deg", "-1", "--out-dir", str(tmp_path / "bad")]) == 2
    assert main(["experiment", "scripted", "--episodes", "1", "--camera-blind", "--out-dir", str(tmp_path / "bad")]) == 2
    with pytest.raises(SystemExit):  # argparse: not one of the frames
        main(["experiment", "scripted", "--episodes", "1", "--force-frame", "tool", "--out-dir", str(tmp_path / "bad")])
    assert not (tmp_path / "bad").exists()  # refused before anything ran


def test_scripted_experiment_presses_the_force_it_is_given_and_refuses_one_past_the_limit(tmp_path, capsys):
    args = ["experiment", "scripted", "--phantoms", "phantom1", "--motions", "static", "--episodes", "1", "--out-dir", str(tmp_path)]
    assert main([*args, "--press-force", "15", "--max-press-boost", "0"]) == 0
    summary = json.loads((tmp_path / "scripted.json").read_text())
    assert summary["press_force"] == 15.0 and summary["phantom1/static"]["success_rate"] == 1.0
    assert summary["phantom1/static"]["force_mean"] > 13.0  # 12 N presses gave ~11 (docs/results.md)
    (tmp_path / "scripted.json").unlink()
    assert main([*args, "--press-force", "15"]) != 0  # 15 N + the default 3 N boost > the controller's 15 N limit
    assert "press_force + max_press_boost must stay within max_force" in capsys.readouterr().err
    assert not (tmp_path / "scripted.json").exists()


def test_the_labeller_comes_back_from_the_dome_rim_only_with_a_light_touch():
    """Driven 30 mm past the dome's target for 8 s, then given the true target: pressing 15 N
    it stays on the steep rim; with recover_force it slides back and images the target (seed 1)."""

    def outcome(recover_force):
        env = gym.make("sonobot/UltrasoundScan-v0", phantom="phantom3", motion="static", terminate_on_success=True)
        ctrl = Flat(env.unwrapped, ScriptedConfig(press_force=15.0, max_press_boost=0.0, recover_force=recover_force))
        _, info = env.reset(seed=1)
        for t in range(200):
            priv = info["privileged"]
            shifted = {**info, "privileged": {**priv, "target_position": np.asarray(priv["target_position"]) + [0.0, 0.03 if t < 80 else 0.0, 0.0]}}
            _, _, terminated, truncated, info = env.step(ctrl.act(shifted))
            if t == 79:
                past = float(info["probe_position"][1] - info["privileged"]["target_position"][1])
            if terminated or truncated:
                break
        env.close()
        return bool(info["is_success"]), past

    stuck, past = outcome(None)
    assert past > 0.04 and not stuck  # slid past the 44-degree line of the rim and never came back
    assert outcome(4.0)[0]


def test_a_camera_blind_controller_holds_the_target_where_it_was_last_seen_while_the_camera_is_occluded():
    from types import SimpleNamespace

    env = SimpleNamespace(world=SimpleNamespace(occluded=False))
    blind = Flat(env, ScriptedConfig(camera_blind=True))
    sighted = Flat(env, ScriptedConfig())
    moved = TARGET + np.array([0.01, 0.0, 0.0])

    def lateral(ctrl, target, t):
        return ctrl.act(dict(pressing(t, None, target=target), probe_position=TARGET.copy()))[:2]

    for ctrl in (blind, sighted):
        np.testing.assert_allclose(lateral(ctrl, TARGET, 0.0), 0.0, atol=1e-6)  # seen, on target
    env.world.occluded = True  # the target moves behind the occluder
    np.testing.assert_allclose(lateral(blind, moved, 0.1), 0.0, atol=1e-6)  # it holds where it last saw it
    assert lateral(sighted, moved, 0.1)[0] > 1.0  # the sighted one steers after it
    env.world.occluded = False  # seen again
    assert lateral(blind, moved, 0.2)[0] > 1.0
    with pytest.raises(ValueError, match="needs the env"):
        Flat(None, ScriptedConfig(camera_blind=True))
    with pytest.raises(ValueError, match="camera_blind"):
        ScriptedConfig(camera_blind=1)
