"""``sonobot bench env``: the timed workload stays in contact and never outlives an episode."""

import numpy as np

from sonobot.bench import env as bench


def test_slide_action_sweeps_about_the_landing_point():
    xs = np.array([bench.slide_action(k)[0] for k in range(400)])
    assert np.all(np.abs(xs) == bench.SLIDE_N)
    path = np.cumsum(xs) / bench.SLIDE_N  # lateral travel in steps of the slide speed
    assert path.min() == -10 and path.max() == 10  # ±4 mm at 4 mm/s and 10 Hz
    assert all(bench.slide_action(k)[2] == -bench.PRESS_N for k in range(40))


def test_every_timed_step_has_a_us_image():
    res = bench._single_env(64, steps=10, repeats=3)
    assert res["coupled_fraction"] == 1.0 and res["steps_per_s"] > 0 and res["cpu_ms"] > 0 and res["raw_in_contact_s"] > 0
    prof = res["profile_ms"]
    assert min(prof.values()) > -0.5 and prof["render"] > 0 and prof["us_image"] > 0 and prof["physics"] > 0
    assert prof["yaw_bank"] > 0 and prof["similarity"] > 0  # both read in every coupled step
    r = bench.ratios(res)
    assert r["env_over_raw_in_contact"] > 1.0 and r["env_over_raw_in_contact_cpu"] > 1.0  # the env does more than its floor
    assert r["us_over_frame"] == round((prof["us_image"] + prof["similarity"] + prof["yaw_bank"]) / prof["render"], 3)


def test_raw_step_times_physics_and_a_frame():
    wall, cpu = bench._raw_home_s(64, repeats=1)
    assert 0 < cpu and 0 < wall < 1.0
