"""Nothing that acts at test time reads ``info["privileged"]``: no assist, no policy (nor its env
stack), no baseline. Each runs on envs whose privileged part is a guard that records and
refuses every read; only the privileged controller, named as such, trips it."""

from collections.abc import Mapping

import gymnasium as gym
import numpy as np
import pytest

import sonobot.env  # noqa: F401  (registers the env ids)
from sonobot.agents.pipelines import PIPELINES
from sonobot.env.scan_env import UltrasoundScanEnv


class PrivilegedRead(AssertionError):
    """Something read the env's privileged state."""


class PrivilegedGuard(Mapping):
    """Stands in for ``info["privileged"]``: any read is recorded in `reads` and raises."""

    def __init__(self, reads: list) -> None:
        self._reads = reads

    def _refuse(self, what: str):
        self._reads.append(what)
        raise PrivilegedRead(f"read info['privileged'] ({what}) while acting")

    def __getitem__(self, key):
        self._refuse(f"[{key!r}]")

    def __iter__(self):
        self._refuse("iter")

    def __len__(self):
        self._refuse("len")

    def __contains__(self, key):
        self._refuse(f"{key!r} in")

    def get(self, key, default=None):
        self._refuse(f"get({key!r})")

    def keys(self):
        self._refuse("keys")

    def items(self):
        self._refuse("items")

    def values(self):
        self._refuse("values")


@pytest.fixture
def guarded(monkeypatch):
    """Every env's info["privileged"] is a guard from now on; returns the list of reads
    (kept apart from the exception, which a broad ``except`` could swallow)."""
    reads: list[str] = []
    original = UltrasoundScanEnv._info

    def guarded_info(self, *args, **kwargs):
        info = original(self, *args, **kwargs)
        info["privileged"] = PrivilegedGuard(reads)
        return info

    monkeypatch.setattr(UltrasoundScanEnv, "_info", guarded_info)
    return reads


def drive(env, act, steps: int, seed: int = 0) -> list[dict]:
    """`steps` steps of `act(obs, info)` from a seeded reset (restarting after an episode ends); the infos."""
    obs, info = env.reset(seed=seed)
    infos = []
    for _ in range(steps):
        obs, _, terminated, truncated, info = env.step(act(obs, info))
        infos.append(info)
        if terminated or truncated:
            obs, info = env.reset(seed=seed + 1)
    return infos


def test_the_guard_refuses_every_read(guarded):
    env = gym.make("sonobot/UltrasoundScan-v0", image_size=64)
    _, info = env.reset(seed=0)
    env.close()
    for read in (lambda p: p["target_position"], lambda p: "in_contact" in p, lambda p: p.get("phantom_pose"), list, dict):
        with pytest.raises(PrivilegedRead):
            read(info["privileged"])
    assert len(guarded) == 5


def test_every_assist_on_a_shipped_policy_reads_only_the_sensor_part(guarded):
    from sonobot.agents.policy import load_shipped_policy
    from sonobot.env.assists import ASSISTS, apply_assists

    policy = load_shipped_policy("phantom1")
    assists = [{"name": name} for name in ASSISTS]  # every one, in the switches' order
    assists[0].update(still_speed_mm_s=5.0)  # the sweep with its stillness gate (it reads the probe's position then)
    env = apply_assists(policy.make_env(max_episode_seconds=9.0), assists)
    infos = drive(env, policy.act, 90)
    env.close()
    assert any(i["in_contact"] for i in infos) and any(i["us_coupled"] for i in infos)  # they acted in contact too
    assert guarded == []


def test_the_default_and_an_ensemble_read_only_the_sensor_part(guarded, tmp_path):
    """The shipped default (its critic saw privileged state in training) and an ensemble's mean action."""
    from sonobot.agents.policy import EnsemblePolicy, load_policy, load_shipped_policy, write_ensemble

    ensemble = load_policy(write_ensemble(tmp_path / "ens", ["general", "general"]))
    assert isinstance(ensemble, EnsemblePolicy)
    for policy in (load_shipped_policy(), ensemble):
        env = policy.make_env(max_episode_seconds=2.0)
        drive(env, policy.act, 25)
        env.close()
    assert guarded == []


@pytest.mark.parametrize("pipeline", sorted(PIPELINES))
def test_every_pipelines_env_stack_reads_only_the_sensor_part(guarded, pipeline, sr_checkpoint, us_encoder):
    """The stack a policy acts on (what TrainedPolicy.make_env and `sonobot evaluate` build), the
    asymmetric critic's policies included: their privileged part is training's alone."""
    from sonobot.agents.pipelines import make_env, needs_sr, needs_us

    env = make_env(pipeline, {"image_size": 64, "max_episode_seconds": 1.0}, str(sr_checkpoint) if needs_sr(pipeline) else None, history=1
                   if pipeline != "p1" else 0, us_encoder=str(us_encoder) if needs_us(pipeline) else None)
    assert isinstance(env.observation_space, gym.spaces.Box)  # not the training Dict with a privileged part
    rng = np.random.default_rng(0)
    drive(env, lambda obs, info: rng.uniform(-1, 1, 3).astype(np.float32), 12)  # an episode end included
    env.close()
    assert guarded == []


def test_the_depth_camera_baseline_reads_only_the_sensor_part(guarded):
    from sonobot.baselines.depth_camera import DepthCameraBaseline

    env = gym.make("sonobot/UltrasoundScan-v0", action_mode="position", phantom="random", max_episode_seconds=8.0)
    baseline = DepthCameraBaseline(env, seed=0)
    infos = drive(env, baseline.act, 80)
    env.close()
    assert baseline.touched and any(i["in_contact"] for i in infos)
    assert guarded == []


def test_only_the_privileged_controller_named_as_such_reads_it(guarded):
    from sonobot.baselines.scripted import PrivilegedController

    env = gym.make("sonobot/UltrasoundScan-v0", image_size=64)
    ctrl = PrivilegedController(env.unwrapped)
    with pytest.raises(PrivilegedRead):
        drive(env, lambda obs, info: ctrl.act(info), 1)
    env.close()
    assert guarded
