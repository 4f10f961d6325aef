"""Reward terms (Eq. 6-9) and the success criterion, without a simulator."""

import pytest

from sonobot.env.task import RewardConfig, SuccessConfig, contact_ok, reward_terms, stable_image


def test_reward_terms_follow_equations_6_to_9():
    cfg = RewardConfig(w_distance=2.0, w_us=0.5, w_lesion=3.0, w_maintain=0.01, safety_penalty=40.0)
    t = reward_terms(cfg, distance=0.1, coupled=True, similarity=0.4, us_sum=5.0, safety_violation=False)
    assert t == pytest.approx({"distance": -0.2, "us": 0.5, "lesion": 1.2, "maintain": 0.05, "safety": 0.0})
    t = reward_terms(cfg, distance=0.1, coupled=False, similarity=0.9, us_sum=5.0, safety_violation=True)
    assert t["us"] == 0.0 and t["lesion"] == 0.0 and t["safety"] == -40.0 and t["maintain"] == pytest.approx(0.05)


def test_success_needs_coupling_force_band_and_similarity_held():
    s = SuccessConfig(min_force=3, max_force=18, similarity_threshold=0.3)
    assert contact_ok(s, True, 12.0)
    assert not contact_ok(s, False, 12.0)
    assert not contact_ok(s, True, 19.0) and not contact_ok(s, True, 2.0)
    assert stable_image(s, [True] * 3, [0.2, 0.4, 0.4], 3)  # mean 0.33
    assert not stable_image(s, [True] * 3, [0.2, 0.3, 0.3], 3)
    assert not stable_image(s, [True, False, True], [0.9] * 3, 3)
    assert not stable_image(s, [True] * 2, [0.9] * 2, 3)  # not held long enough


@pytest.mark.parametrize("bad", [dict(w_us=-1.0), dict(w_distance=float("nan"))])
def test_bad_weights_are_refused(bad):
    with pytest.raises(ValueError, match=next(iter(bad))):
        RewardConfig(**bad)
