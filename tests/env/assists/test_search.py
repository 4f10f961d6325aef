"""The US-similarity search (sonobot.env.assists.search): pure numpy, no simulator."""

import numpy as np
import pytest

from sonobot.env.assists import SearchConfig, USSearch

from .stub import stub


def search_on_stub(config=None) -> USSearch:
    """A search on a stand-in env in the [-1, 1] scaling (15 N per unit), reset."""
    search = USSearch(stub(), config)
    search.reset()
    return search

DT = 0.1
DAMPING = 500.0  # N·s/m: the F2D admittance's lateral damping (force = B · velocity in free sliding)


def info(t, xy, contact=True, similarity=0.3):
    return {"in_contact": contact, "time_s": t, "probe_position": np.array([xy[0], xy[1], 0.05]), "us_similarity": similarity}


def ridge(xy, peak=(0.0, 0.0)):
    """A similarity map like the spine's: a ridge along x (the array), narrow across it, 0.3 beside it."""
    dx, dy = (xy[0] - peak[0]) * 1e3, (xy[1] - peak[1]) * 1e3
    return 0.3 + 0.55 * np.exp(-0.5 * (dx / 10.0) ** 2 - 0.5 * (dy / 2.5) ** 2)


def flat_ridge(xy, peak=(0.0, 0.0)):
    """The spine's ridge beside a vertebra: flat along the array (0.65 within ±16 mm) with a sharp
    peak (0.87 within ±3 mm), narrow across it, 0.3 beside it."""
    dx, dy = (xy[0] - peak[0]) * 1e3, (xy[1] - peak[1]) * 1e3
    along = 0.35 / (1.0 + np.exp((abs(dx) - 16.0) / 1.5)) + 0.22 * np.exp(-0.5 * (dx / 1.5) ** 2)
    return 0.3 + np.exp(-0.5 * (dy / 2.5) ** 2) * along


def run(search, start, seconds, noise=0.03, seed=0, peak=(0.0, 0.0), landscape=ridge):
    """Slide a probe by the admittance's first-order law under the search (the policy holds still:
    lateral command 0, normal -0.8) on the similarity map `landscape`; return the positions and
    similarities."""
    rng = np.random.default_rng(seed)
    xy, t, s = np.array(start, float), DT, 0.3
    track = []
    for _ in range(int(round(seconds / DT))):
        action = search(np.array([0.0, 0.0, -0.8], np.float32), info(t, xy, similarity=s))  # search: finish(action, info)
        xy = xy + DT * 15.0 * action[:2] / DAMPING
        s = float(landscape(xy, peak) + noise * rng.standard_normal())
        track.append((xy.copy(), s))
        t += DT
    return track


@pytest.mark.parametrize("field,value", [("gain_n_per_m", 0.0), ("period_s", -1.0), ("step_fraction", 1.5), ("temperature", float("nan")),
                                         ("similarity_floor", 0.8), ("min_amplitude", 2.0), ("amplitude_mm", (1.0,)),
                                         ("amplitude_mm", (10.0, 0.0)), ("still_window_s", True), ("max_growth", 0.5), ("grow_s", 0.0),
                                         ("hold_press", 1), ("grow_slower", "yes"), ("keep_along", 1.5)])
def test_config_refuses_bad_settings_naming_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        SearchConfig(**{field: value})


def test_search_leaves_the_policy_alone_in_free_air_and_before_it_settles():
    search = search_on_stub()
    a = np.array([0.3, -0.2, -0.5], np.float32)
    assert np.array_equal(search.finish(a, info(0.1, (0.0, 0.0), contact=False)), a)
    # touching but still sliding at 10 mm/s: the policy's own approach
    for k in range(20):
        assert np.array_equal(search.finish(a, info(0.2 + DT * k, (0.001 * k, 0.0))), a)
    assert not search.searching


def test_search_takes_the_lateral_command_once_settled_and_keeps_the_normal_force():
    search = search_on_stub()
    a = np.array([0.3, -0.2, -0.5], np.float32)
    outs = [search.finish(a, info(0.1 * k, (0.01, 0.0))) for k in range(1, 13)]
    assert search.searching
    assert outs[-1][2] == pytest.approx(-0.5)  # the policy's normal command
    assert not np.allclose(outs[-1][:2], a[:2])
    # the command drives the probe towards the scan's set-point
    sp = search.set_point(1.2)
    assert np.sign(outs[-1][0]) == np.sign(sp[0] - 0.01) or abs(sp[0] - 0.01) < 1e-6


@pytest.mark.parametrize("hold", [True, False])
def test_search_holds_the_press_the_policy_settled_with(hold):
    search = search_on_stub(SearchConfig(hold_press=hold))
    for k in range(1, 12):
        search.finish(np.array([0.0, 0.0, -0.8], np.float32), info(0.1 * k, (0.0, 0.0)))
    assert search.searching
    eased = search.finish(np.array([0.0, 0.0, -0.1], np.float32), info(1.2, (0.0, 0.0)))  # the policy eases its press
    assert eased[2] == pytest.approx(-0.8 if hold else -0.1)


def test_search_climbs_the_similarity_to_the_target_from_20_mm_beside_it():
    track = run(search_on_stub().finish, start=(0.020, 0.006), seconds=15.0)
    end = np.array([p for p, _ in track[-10:]]).mean(axis=0) * 1e3
    # on the ridge (across the plane, within 2 mm) and along it where the view is good enough:
    # the scan shrinks as the similarity reaches its goal, so the centre slows before the peak
    assert abs(end[1]) < 2.0 and abs(end[0]) < 8.0
    assert np.mean([s for _, s in track[-10:]]) >= 0.65  # a stable image: the env's success threshold
    # without the search the probe stays where the policy put it, beside the ridge
    idle = run(lambda a, i: a, start=(0.020, 0.006), seconds=15.0)
    assert np.mean([s for _, s in idle[-10:]]) < 0.5


def test_scan_across_the_array_grows_on_the_plateau_until_it_finds_the_ridge():
    start = (0.010, 0.013)  # 13 mm across the array: beyond what the ±8 mm scan reaches through its servo's lag
    found = run(search_on_stub().finish, start=start, seconds=15.0)
    assert np.mean([s for _, s in found[-10:]]) >= 0.65
    stuck = run(search_on_stub(SearchConfig(max_growth=1.0)).finish, start=start, seconds=15.0)
    assert np.mean([s for _, s in stuck[-10:]]) < 0.5
    search = search_on_stub()
    for k in range(1, 80):  # 8 s on the plateau: the scan grows to its limit
        search.finish(np.zeros(3, np.float32), info(0.1 * k, start, similarity=0.3))
    assert search.growth(7.9) == pytest.approx(2.5)
    search.finish(np.zeros(3, np.float32), info(8.0, start, similarity=0.6))  # one frame: the mean of three steps 0.4, below 0.45
    assert search.growth(8.0) == pytest.approx(2.5)
    search.finish(np.zeros(3, np.float32), info(8.1, start, similarity=0.9))  # the mean of three 0.6: a view above the plateau
    assert search.growth(8.1) == pytest.approx(1.0)


def test_grown_scan_turns_slower_so_the_probe_follows_it_across_the_array():
    # on a flat plateau the scan grows to 2.5 × ±8 mm; at its ungrown rate the set-point would
    # move ~80 mm/s, and the probe (30 mm/s at the lateral bound here) swings only ±8-10 mm
    def swing(grow_slower):
        track = run(search_on_stub(SearchConfig(grow_slower=grow_slower)).finish, start=(0.0, 0.0), seconds=15.0, noise=0.0,
                    landscape=lambda xy, peak: 0.3)
        return 1e3 * max(abs(p[1]) for p, _ in track[60:])  # after 6 s, grown to its limit

    assert swing(True) > 14.0
    assert swing(False) < 10.5
    start = (0.010, 0.019)  # 19 mm across the array: the grown scan finds the ridge only when the probe can follow it
    for seed in (0, 1):
        assert np.mean([s for _, s in run(search_on_stub().finish, start=start, seconds=15.0, seed=seed)[-10:]]) >= 0.65
        assert np.mean([s for _, s in run(search_on_stub(SearchConfig(grow_slower=False)).finish, start=start, seconds=15.0, seed=seed)[-10:]]) < 0.5


def test_scan_along_the_array_keeps_its_size_until_it_finds_the_sharp_peak():
    start = (0.012, 0.001)  # on the flat part of the ridge, 12 mm from the peak: similarity ~0.63
    for seed in (0, 1, 2):
        track = run(search_on_stub().finish, start=start, seconds=15.0, seed=seed, landscape=flat_ridge)
        end = np.array([p for p, _ in track[-10:]]).mean(axis=0) * 1e3
        assert np.hypot(*end) < 2.0 and np.mean([s for _, s in track[-10:]]) >= 0.75
    # shrunk with the scan across the array (versions 1-4), the scan stays on the flat part
    for seed in (0, 2):
        track = run(search_on_stub(SearchConfig(keep_along=0.0)).finish, start=start, seconds=15.0, seed=seed, landscape=flat_ridge)
        end = np.array([p for p, _ in track[-10:]]).mean(axis=0) * 1e3
        assert abs(end[0]) > 4.0 and np.mean([s for _, s in track[-10:]]) < 0.65


def test_search_never_goes_farther_than_its_radius():
    start = np.array([0.020, 0.006])
    for radius, reaches_the_ridge in ((5.0, False), (30.0, True)):
        search, centres = search_on_stub(SearchConfig(max_radius_mm=radius)), []

        def recorded(action, i):
            out = search.finish(action, i)
            if search.searching:
                centres.append(search.centre.copy())
            return out

        track = run(recorded, start=start, seconds=15.0)
        far = max(np.linalg.norm(c - centres[0]) for c in centres) * 1e3
        assert far <= radius + 1e-6
        assert (np.mean([s for _, s in track[-10:]]) >= 0.65) == reaches_the_ridge  # 20 mm away: out of a 5 mm radius's reach


def test_search_restarts_on_a_reset_and_hands_back_when_the_contact_is_lost():
    search = search_on_stub()
    a = np.zeros(3, np.float32)
    for k in range(1, 13):
        search.finish(a, info(0.1 * k, (0.0, 0.0)))
    assert search.searching
    search.reset()  # a new episode: its own reset, whatever the time says
    assert not search.searching
    assert np.array_equal(search.finish(a, info(1.3, (0.0, 0.0))), a)  # not settled yet in this episode
    for k in range(14, 25):
        search.finish(a, info(0.1 * k, (0.0, 0.0)))
    assert search.searching
    assert np.array_equal(search.finish(a, info(2.5, (0.0, 0.0), contact=False)), a)
    assert not search.searching


def test_search_is_deterministic_and_refuses_a_missing_info_or_an_env_that_does_not_act_by_force():
    first, again = run(search_on_stub().finish, (0.02, 0.006), 5.0), run(search_on_stub().finish, (0.02, 0.006), 5.0)
    assert all(np.array_equal(p, q) and s == r for (p, s), (q, r) in zip(first, again))
    with pytest.raises(ValueError, match="us_similarity"):
        search_on_stub().finish(np.zeros(3, np.float32), {"in_contact": True, "time_s": 0.1, "probe_position": np.zeros(3)})
    with pytest.raises(ValueError, match="info"):
        search_on_stub().finish(np.zeros(3, np.float32), None)
    with pytest.raises(ValueError, match="action mode is 'position'"):
        USSearch(stub(action_mode="position"))
    with pytest.raises(RuntimeError, match="reset"):
        USSearch(stub()).step(np.zeros(3, np.float32))


def test_search_settings_from_the_command_line():
    from argparse import Namespace

    from sonobot.agents.finishers import BY_NAME

    search_config_from_args = BY_NAME["us_search"].config_from_args

    assert search_config_from_args(Namespace(us_search=False, us_search_settings=None)) is None
    assert search_config_from_args(Namespace(us_search=True, us_search_settings=None)) == SearchConfig()
    first = search_config_from_args(Namespace(us_search=True, us_search_settings='{"max_growth": 1, "hold_press": false, "amplitude_mm": [10, 8]}'))
    assert first == SearchConfig(max_growth=1.0, hold_press=False)  # the first version of docs/results.md
    for text, message in (('{"max_growth": 1}', None), ("{nope", "not JSON"), ('{"nope": 1}', "SearchConfig fields"), ("[1]", "SearchConfig fields"),
                          ('{"max_growth": 0.5}', "max_growth")):
        us_search = message is not None
        with pytest.raises(ValueError, match=message or "give that too"):
            search_config_from_args(Namespace(us_search=us_search, us_search_settings=text))
