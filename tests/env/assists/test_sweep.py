"""The sweep: a lateral force turning in a circle, added to a policy's command in contact."""

import math

import numpy as np
import pytest

from sonobot.env.assists import Sweep, SweepConfig

from .stub import stub


def sweep_on_stub(config: SweepConfig, raw: bool = False) -> Sweep:
    """A sweep on a stand-in env ([-1, 1] scaling, or newtons with `raw`), reset."""
    sweep = Sweep(stub(raw=raw), config)
    sweep.reset()
    return sweep


def test_the_sweep_force_has_a_constant_magnitude_and_turns_once_per_period():
    s = SweepConfig(force_n=3.0, period_s=8.0)
    times = np.linspace(0.0, 8.0, 33)
    forces = np.array([s.offset(t) for t in times])
    np.testing.assert_allclose(np.linalg.norm(forces, axis=1), 3.0)
    np.testing.assert_allclose(forces[0], forces[-1], atol=1e-12)  # one turn per period
    np.testing.assert_allclose(forces[8], [3.0, 0.0], atol=1e-12)  # a quarter turn at 2 s
    angles = np.unwrap(np.arctan2(forces[:, 0], forces[:, 1]))
    assert np.all(np.diff(angles) > 0) and math.isclose(angles[-1] - angles[0], 2 * math.pi)


def test_the_sweep_is_added_only_in_contact_in_the_actions_units_and_clipped_to_its_bound():
    s = sweep_on_stub(SweepConfig(force_n=3.0, period_s=8.0))
    a = np.array([0.1, 0.95, -0.5], np.float32)
    assert s.finish(a, {"in_contact": False, "time_s": 2.0}) is a  # free air: the policy's own command
    touched = s.finish(a, {"in_contact": True, "time_s": 0.0})  # +3 N along y: past the bound
    np.testing.assert_allclose(touched, [0.1, 1.0, -0.5], rtol=1e-6)
    np.testing.assert_allclose(a, [0.1, 0.95, -0.5])  # the input is not changed
    raw = sweep_on_stub(SweepConfig(force_n=3.0, period_s=8.0), raw=True).finish(np.array([0.0, 0.0, -12.0]), {"in_contact": True, "time_s": 2.0})
    np.testing.assert_allclose(raw, [3.0, 0.0, -12.0], atol=1e-6)  # the raw env's newtons
    for info in (None, {"in_contact": True}, {"time_s": 1.0}):
        with pytest.raises(ValueError, match="info"):
            s.finish(a, info)


def test_the_sweep_wrapper_reads_the_info_of_the_last_step_and_passes_its_action_on():
    infos = [{"in_contact": False, "time_s": 0.0}, {"in_contact": True, "time_s": 0.1}, {"in_contact": True, "time_s": 2.0}]
    env = Sweep(stub(infos), SweepConfig(force_n=3.0, period_s=8.0))
    env.reset(seed=0)
    for _ in infos:
        env.step(np.zeros(3, np.float32))
    reached = np.array(env.unwrapped.actions)  # newtons, at the env
    np.testing.assert_allclose(reached[0], 0.0, atol=1e-6)  # the reset's info: free air
    np.testing.assert_allclose(reached[1], [3.0 * math.sin(2 * math.pi * 0.1 / 8), 3.0 * math.cos(2 * math.pi * 0.1 / 8), 0.0], atol=1e-5)
    np.testing.assert_allclose(reached[2], [3.0, 0.0, 0.0], atol=1e-5)


@pytest.mark.parametrize("kwargs", [{"force_n": 0.0}, {"force_n": -1.0}, {"force_n": 15.5}, {"force_n": float("nan")},
                                    {"force_n": True}, {"period_s": 0.0}, {"period_s": float("inf")}, {"period_s": "8"}])
def test_a_sweep_out_of_range_is_refused_naming_the_setting(kwargs):
    with pytest.raises(ValueError, match=f"SweepConfig.{next(iter(kwargs))}"):
        SweepConfig(**kwargs)


def test_the_sweep_moves_the_probe_round_a_circle_on_the_phantom_and_keeps_it_coupled():
    import gymnasium as gym

    import sonobot.env  # noqa: F401
    from sonobot.baselines.scripted import PrivilegedController

    def lateral_path(config):
        env = gym.make("sonobot/UltrasoundScan-v0", phantom="phantom1", max_episode_seconds=20.0)
        sweep = None if config is None else Sweep(env, config)
        obs, info = (sweep or env).reset(seed=3)
        ctrl = PrivilegedController(env.unwrapped)
        points, coupled = [], []
        for _ in range(190):
            action = ctrl.act(info)
            if sweep is not None and info["time_s"] >= 8.0:  # the controller has settled on the target
                action = sweep.finish(action, info)
            obs, _, terminated, truncated, info = env.step(action)
            if sweep is not None:
                sweep.info = info  # stepped past the wrapper: keep its view of the last step
            if info["time_s"] > 10.0:  # the last 10 s: after the sweep's first 2 s
                points.append(info["probe_position"][:2] - info["privileged"]["target_position"][:2])
                coupled.append(info["in_contact"])
            assert not (terminated or truncated)
        env.close()
        return np.array(points), np.array(coupled)

    still, _ = lateral_path(None)
    swept, coupled = lateral_path(SweepConfig(force_n=3.0, period_s=8.0))
    assert np.linalg.norm(still - still.mean(0), axis=1).max() < 1e-3  # the controller holds the probe (0.6 mm)
    radius = np.linalg.norm(swept - swept.mean(0), axis=1)
    assert 1.5e-3 < np.median(radius) < 10e-3  # a circle of millimetres about where it holds it (2.5 mm)
    assert radius.max() < 2 * np.median(radius)  # round, not a drift away
    assert coupled.all()


def test_the_stillness_gate_sweeps_only_once_the_probe_has_stayed_within_its_speed_for_the_window():
    gated = sweep_on_stub(SweepConfig(force_n=3.0, period_s=8.0, still_speed_mm_s=5.0, still_window_s=2.0))
    a = np.zeros(3, np.float32)

    def step(t, x_mm, contact=True):
        return gated.finish(a, {"in_contact": contact, "time_s": t, "probe_position": np.array([x_mm * 1e-3, 0.0, 0.1])})

    assert step(0.0, 0.0) is a  # a reset: no history yet
    assert all(step(0.1 * k, 0.0) is a for k in range(1, 20))  # still, but not yet for 2 s
    assert step(2.0, 0.0) is not a  # 2 s still: it sweeps
    assert step(2.1, 12.0) is a  # 12 mm in 2 s (6 mm/s): the probe follows a moving phantom
    assert step(2.2, 12.0) is a
    gated.reset()  # a new episode forgets the last
    assert step(0.0, 0.0) is a
    assert all(step(0.1 * k, 0.4 * k) is a for k in range(1, 20))  # 4 mm/s, but not 2 s of it before t = 2 s
    assert step(2.0, 8.0) is not a  # 4 mm/s over the window: below the gate
    assert step(2.2, 9.0, contact=False) is a  # still, but in free air
    always = sweep_on_stub(SweepConfig(force_n=3.0))  # no gate: no memory, no probe position needed
    assert always.finish(a, {"in_contact": True, "time_s": 0.0}) is not a
    with pytest.raises(ValueError, match="probe_position"):
        step_info = {"in_contact": True, "time_s": 3.0}
        gated.finish(a, step_info)
    with pytest.raises(ValueError, match="still_speed_mm_s"):
        SweepConfig(still_speed_mm_s=0.0)
    with pytest.raises(ValueError, match="still_window_s"):
        SweepConfig(still_speed_mm_s=5.0, still_window_s=-1.0)
