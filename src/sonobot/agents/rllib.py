"""``sonobot train --engine rllib``: PPO on RLlib's new API stack (Ray >= 2.40), exported to
the project's checkpoint format.

The same run as the SB3 path (:func:`sonobot.agents.train.train`) where the two engines share
a notion: the env stack of :func:`sonobot.agents.pipelines.make_env` (pipeline, SR state,
history, action rescaling), the env options, the seed, and the PPO hyperparameters of
:class:`sonobot.agents.train.PPOConfig`, mapped as

=================  ==============================================================
PPOConfig          RLlib
=================  ==============================================================
n_steps            ``rollout_fragment_length``; the update batch is n_steps x all envs
batch_size         ``minibatch_size``
n_epochs           ``num_epochs``
learning_rate      ``lr``
gamma, gae_lambda  ``gamma``, ``lambda_``
clip_range         ``clip_param`` (no value clipping: ``vf_clip_param`` inf, as SB3)
ent_coef, vf_coef  ``entropy_coeff``, ``vf_loss_coeff``
net_arch           ``fcnet_hiddens`` (tanh, separate policy and value nets, as SB3's MlpPolicy)
log_std_init       the free (state-independent) log std, as SB3's
=================  ==============================================================

plus SB3's gradient clipping (global norm 0.5). The observation is normalized by RLlib's
``MeanStdFilter`` (SB3: VecNormalize); rewards are not normalized (RLlib has no counterpart
of VecNormalize's reward scaling). Not supported here, refused with a clear error: p1 (the
CNN), ``target_kl`` (SB3 stops epochs early, RLlib's KL term is a penalty), env variants, the
BC/DAgger warm start and ``--init-from``.

Scale: ``--env-runners`` processes sample (``num_env_runners``), each stepping
``--envs-per-env-runner`` envs; ``--learners`` learner processes update (0: in the driver).
``--ray-address`` joins a cluster (docs/distributed.md); without it a local Ray is started.

Export (:func:`export_checkpoint`): the RLlib module's policy and value nets are copied into
an SB3 PPO ``MlpPolicy`` of the same architecture, the filter's statistics into a
VecNormalize, and both written by :func:`sonobot.agents.rundir.save_checkpoint` as
``DIR/checkpoints/step_N/`` (model.zip, vecnormalize.pkl, run.json, sr.pt), which
:class:`sonobot.agents.policy.TrainedPolicy`, ``sonobot evaluate`` and ``sonobot demo`` load.
``DIR/progress.csv`` has one row per RLlib iteration.

Resume (``--resume``): with every export the algorithm's whole state (``Algorithm.save_to_path``:
the module, Adam's moments, the observation filter, the step counters) replaces
``DIR/rllib_state/`` (written beside it and renamed into place), with the step and wall time it
stands at. A resume restores it, drops the progress rows past it and continues to ``--steps``;
the runners and learners (``--env-runners``, ``--envs-per-env-runner``, ``--learners``) are
the run's ``rllib.json`` unless given again; ``--ray-address`` is the resuming command's. The
env runners start fresh episodes at the resume (their envs' random streams are not part of
RLlib's state), so a resumed run is not the uninterrupted one step for step, as it is on SB3.
"""

from __future__ import annotations

import csv
import json
import shutil
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import gymnasium as gym
import numpy as np

from sonobot.agents.config import TrainConfig

ENV_NAME = "sonobot_rllib_scan"
"""Name under which the env creator is registered with Ray."""
MODULE_ID = "default_policy"
STATE = "rllib_state"
"""The run folder's subfolder holding the algorithm's state at the last export (what a resume restores)."""
STATE_META = "sonobot.json"
"""File in the state folder: the env steps and the wall time (s) the state stands at."""
FILTER_EPSILON = 1e-8
"""What RLlib's MeanStdFilter adds to the std (ray.rllib.utils.numpy.SMALL_NUMBER)."""


@dataclass(frozen=True)
class RLlibConfig:
    """How an RLlib run spreads (the run itself is a :class:`TrainConfig`)."""

    env_runners: int = 2
    """Sampling processes (``num_env_runners``); 0 samples in the driver."""
    envs_per_env_runner: int = 1
    """Envs each sampler steps (``num_envs_per_env_runner``)."""
    learners: int = 0
    """Learner processes (``num_learners``); 0: the update runs in the driver."""
    ray_address: str | None = None
    """Ray cluster to join (HOST:6379 or 'auto'); None: a local Ray."""

    def __post_init__(self) -> None:
        for name, lo in (("env_runners", 0), ("envs_per_env_runner", 1), ("learners", 0)):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < lo:
                raise ValueError(f"{name} must be an integer >= {lo}, got {value!r}")

    @property
    def total_envs(self) -> int:
        """Envs sampling at once, over all samplers."""
        return max(self.env_runners, 1) * self.envs_per_env_runner


def check_supported(cfg: TrainConfig) -> None:
    """ValueError naming the option unless the RLlib path runs `cfg` as the SB3 path would."""
    from sonobot.env.task import RewardConfig

    refused = [(cfg.pipeline == "p1", "pipeline 'p1' (the CNN policy)"),
               (cfg.ppo.target_kl is not None, "--target-kl (SB3's early stop of an update's epochs)"),
               (bool(cfg.env_variants), "--env-variant"), (cfg.bc.active, "the behaviour-cloning warm start"),
               (cfg.init_from is not None, "--init-from"),
               (cfg.device != "cpu", "--device (RLlib places its learners itself: --learners)"),
               (cfg.ppo.asymmetric_critic, "ppo.asymmetric_critic"), (bool(cfg.ppo.critic_warmup_steps), "ppo.critic_warmup_steps"),
               (cfg.ppo.freeze_obs_norm, "ppo.freeze_obs_norm"), (not cfg.ppo.norm_reward, "ppo.norm_reward false"),
               (bool(cfg.success_bonus), "success_bonus"),
               (cfg.end_on_success, "end_on_success"), (cfg.reward != RewardConfig(), "reward (the training reward's weights)"),
               (cfg.pipeline == "us", "pipeline 'us'")]
    for bad, what in refused:
        if bad:
            raise ValueError(f"--engine rllib does not support {what}: use --engine sb3")


def add_rllib_arguments(parser) -> None:
    """The options of :class:`RLlibConfig` (read with ``--engine rllib``)."""
    parser.add_argument("--env-runners", type=int, default=RLlibConfig.env_runners, help="rllib: sampling processes (num_env_runners)")
    parser.add_argument("--envs-per-env-runner", type=int, default=RLlibConfig.envs_per_env_runner,
                        help="rllib: envs per sampling process (num_envs_per_env_runner)")
    parser.add_argument("--learners", type=int, default=RLlibConfig.learners, help="rllib: learner processes (num_learners; 0: in the driver)")
    parser.add_argument("--ray-address", default=None, metavar="ADDR", help="rllib: join the Ray cluster at ADDR (docs/distributed.md)")


def rllib_config_from_args(args) -> RLlibConfig:
    """The :class:`RLlibConfig` of the options of :func:`add_rllib_arguments`."""
    return RLlibConfig(env_runners=args.env_runners, envs_per_env_runner=args.envs_per_env_runner, learners=args.learners,
                       ray_address=args.ray_address)


def make_rllib_env(env_config: dict) -> gym.Env:
    """The run's env stack (Ray's env creator): `env_config` holds the run's config as JSON
    (``config``) and its SR checkpoint (``sr_path``)."""
    import torch

    from sonobot.agents.pipelines import make_env
    from sonobot.agents.config import config_from_dict

    torch.set_num_threads(1)
    cfg = config_from_dict(env_config["config"])
    return make_env(cfg.pipeline, cfg.env_kwargs(), env_config["sr_path"], history=cfg.history)


def algorithm_config(cfg: TrainConfig, rl: RLlibConfig, sr_path: str | None):
    """RLlib's ``PPOConfig`` of the run (the mapping of the module docstring)."""
    from ray.rllib.algorithms.ppo import PPOConfig as RLlibPPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    from sonobot.agents.config import config_dict

    p = cfg.ppo
    batch = p.n_steps * rl.total_envs
    return (RLlibPPOConfig()
            .environment(ENV_NAME, env_config={"config": config_dict(cfg), "sr_path": sr_path})
            .env_runners(num_env_runners=rl.env_runners, num_envs_per_env_runner=rl.envs_per_env_runner,
                         rollout_fragment_length=p.n_steps, env_to_module_connector=_mean_std_filter)
            .learners(num_learners=rl.learners)
            .training(lr=p.learning_rate, gamma=p.gamma, lambda_=p.gae_lambda, clip_param=p.clip_range,
                      entropy_coeff=p.ent_coef, vf_loss_coeff=p.vf_coef, vf_clip_param=float("inf"),
                      train_batch_size_per_learner=batch // max(rl.learners, 1), minibatch_size=p.batch_size,
                      num_epochs=p.n_epochs, use_kl_loss=False, kl_coeff=0.0, grad_clip=p.max_grad_norm, grad_clip_by="global_norm")
            .rl_module(model_config=DefaultModelConfig(fcnet_hiddens=list(p.net_arch), fcnet_activation="tanh",
                                                       vf_share_layers=False, free_log_std=True))
            .debugging(seed=cfg.seed, log_level="ERROR"))


def _mean_std_filter(env=None, spaces=None, device=None):
    from ray.rllib.connectors.env_to_module import MeanStdFilter

    return MeanStdFilter()


def _set_log_std(algo, value: float) -> None:
    """Start the policy's free log std at `value` (PPOConfig.log_std_init), in the learners and the samplers."""
    import torch

    weights = algo.learner_group.get_weights()
    log_std = weights[MODULE_ID]["pi.log_std"]
    weights[MODULE_ID]["pi.log_std"] = (torch.full_like(log_std, value) if isinstance(log_std, torch.Tensor)
                                        else np.full_like(log_std, value))
    algo.learner_group.set_weights(weights)
    algo.env_runner_group.sync_weights(from_worker_or_learner_group=algo.learner_group, inference_only=True)


def filter_statistics(algo) -> tuple[np.ndarray, np.ndarray, float] | None:
    """(mean, std, clip) of the observation filter the samplers apply, or None without one."""
    from ray.rllib.utils.filter import RunningStat

    state = algo.env_runner_group.local_env_runner.get_state(components="env_to_module_connector")
    per_agent = state.get("env_to_module_connector", {}).get("MeanStdFilter")
    if not per_agent:
        return None
    agent = next(iter(per_agent.values()))
    stats = RunningStat.from_state(agent["running_stats"][0])
    return np.asarray(stats.mean, np.float64), np.asarray(stats.std, np.float64), float(agent["clip_by_value"])


class _Spaces(gym.Env):
    """An env that only has the spaces of the run's env stack: what SB3 needs to build a policy."""

    def __init__(self, observation_space, action_space) -> None:
        self.observation_space, self.action_space = observation_space, action_space

    def reset(self, *, seed=None, options=None):
        return self.observation_space.sample(), {}

    def step(self, action):
        return self.observation_space.sample(), 0.0, True, False, {}


def sb3_model(cfg: TrainConfig, observation_space, action_space):
    """An SB3 PPO MlpPolicy of the run's architecture and hyperparameters on a stub env, and its
    VecNormalize (observation normalization only, per the run's pipeline)."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    p = cfg.ppo
    venv = VecNormalize(DummyVecEnv([lambda: _Spaces(observation_space, action_space)]), norm_obs=cfg.pipeline != "p1",
                        norm_reward=False, gamma=p.gamma)
    kwargs = {"net_arch": {"pi": list(p.net_arch), "vf": list(p.net_arch)}, "log_std_init": p.log_std_init}
    model = PPO("MlpPolicy", venv, n_steps=p.n_steps, batch_size=p.batch_size, n_epochs=p.n_epochs, learning_rate=p.learning_rate,
                gamma=p.gamma, gae_lambda=p.gae_lambda, clip_range=p.clip_range, ent_coef=p.ent_coef, vf_coef=p.vf_coef,
                policy_kwargs=kwargs, seed=cfg.seed, device="cpu", verbose=0)
    return model, venv


def copy_weights(module_state: dict, model, n_layers: int) -> None:
    """The RLlib PPO module's weights (``state_dict`` names of DefaultPPOTorchRLModule with
    separate actor and critic MLP encoders and a free log std) into SB3's ActorCriticPolicy."""
    import torch

    pairs = {"log_std": "pi.log_std", "action_net.weight": "pi.net.mlp.0.weight", "action_net.bias": "pi.net.mlp.0.bias",
             "value_net.weight": "vf.net.mlp.0.weight", "value_net.bias": "vf.net.mlp.0.bias"}
    for k in range(n_layers):
        for part in ("weight", "bias"):
            pairs[f"mlp_extractor.policy_net.{2 * k}.{part}"] = f"encoder.actor_encoder.net.mlp.{2 * k}.{part}"
            pairs[f"mlp_extractor.value_net.{2 * k}.{part}"] = f"encoder.critic_encoder.net.mlp.{2 * k}.{part}"
    ours = model.policy.state_dict()
    missing = sorted(set(ours) - set(pairs)) + sorted(v for v in pairs.values() if v not in module_state)
    if missing:
        raise ValueError(f"the RLlib module and the SB3 policy do not match: {missing}")
    model.policy.load_state_dict({k: torch.as_tensor(np.asarray(module_state[v]), dtype=ours[k].dtype) for k, v in pairs.items()})


def export_checkpoint(algo, cfg: TrainConfig, run_dir: Path, timesteps: int, spaces: tuple) -> Path:
    """The run's policy now as ``run_dir/checkpoints/step_{timesteps}`` in the SB3 format (see the module docstring)."""
    from sonobot.agents.rundir import save_checkpoint

    model, venv = sb3_model(cfg, *spaces)
    copy_weights(algo.learner_group.get_weights()[MODULE_ID], model, len(cfg.ppo.net_arch))
    stats = filter_statistics(algo)
    if venv.norm_obs:
        if stats is None:
            raise ValueError("the RLlib run has no observation filter to export")
        mean, std, clip = stats
        # TrainedPolicy divides by sqrt(var + epsilon), the filter by std + FILTER_EPSILON: the same with these
        venv.obs_rms.mean, venv.obs_rms.var, venv.epsilon = mean, (std + FILTER_EPSILON) ** 2, 0.0
        venv.clip_obs = clip
    model.num_timesteps = int(timesteps)
    return save_checkpoint(model, venv, cfg, run_dir)


def _spaces(cfg: TrainConfig, sr_path: str | None) -> tuple:
    """(observation space, action space) of the run's env stack."""
    from sonobot.agents.config import config_dict

    env = make_rllib_env({"config": config_dict(cfg), "sr_path": sr_path})
    try:
        return env.observation_space, env.action_space
    finally:
        env.close()


def train_rllib(cfg: TrainConfig, rl: RLlibConfig, resume: bool = False) -> Path:
    """Train, or with `resume` continue, a run on RLlib (local Ray, or the cluster of
    ``rl.ray_address``); returns the final exported checkpoint."""
    from sonobot.agents.pipelines import needs_sr
    from sonobot.agents.config import config_dict
    from sonobot.distributed import Spread, ray_session

    check_supported(cfg)
    cfg = replace(cfg, envs=rl.total_envs)  # what the run's files say: the envs that sampled (SB3's --envs is not read)
    run_dir = Path(cfg.run_dir)
    state = resume_state(run_dir) if resume else None
    if not resume and (run_dir / "checkpoints").exists():
        raise ValueError(f"{run_dir} already holds a run; use --resume to continue it or another --run-dir")
    run_dir.mkdir(parents=True, exist_ok=True)
    sr_path = None
    if needs_sr(cfg.pipeline):
        if resume:
            if not (run_dir / "sr.pt").is_file():
                raise ValueError(f"--resume: {run_dir / 'sr.pt'}, the run's SR model, is missing")
        else:
            from sonobot.representation.checkpoint import load_sr_checkpoint

            load_sr_checkpoint(cfg.sr_checkpoint, image_size=int(cfg.env_options.get("image_size", 128)))  # refuse a bad one now
            shutil.copy2(cfg.sr_checkpoint, run_dir / "sr.pt")
        sr_path = str((run_dir / "sr.pt").resolve())
    (run_dir / "config.json").write_text(json.dumps(config_dict(cfg), indent=2))
    (run_dir / "rllib.json").write_text(json.dumps(asdict(rl), indent=2))
    spaces = _spaces(cfg, sr_path)
    with ray_session(Spread(workers=max(rl.env_runners + rl.learners, 1), address=rl.ray_address)):
        from ray.tune.registry import register_env

        register_env(ENV_NAME, make_rllib_env)
        algo = algorithm_config(cfg, rl, sr_path).build_algo()
        try:
            if state is None:
                _set_log_std(algo, cfg.ppo.log_std_init)
                start = (0, 0.0)
            else:
                algo.restore_from_path(str(state.resolve()))
                meta = json.loads((state / STATE_META).read_text())
                start = (int(meta["timesteps"]), float(meta["wall_s"]))
            final = _train_loop(algo, cfg, run_dir, spaces, start)
        finally:
            algo.stop()
    return final


def resume_state(run_dir: Path) -> Path:
    """The saved algorithm state of the run in `run_dir` (one a kill left at ``rllib_state.old``
    put back); ValueError naming what is missing otherwise."""
    state = run_dir / STATE
    old = state.with_name(STATE + ".old")
    if not state.exists() and old.is_dir():  # killed between the two renames of rundir.write_folder
        old.rename(state)
    if not (state / STATE_META).is_file():
        raise ValueError(f"--resume: {run_dir} holds no RLlib state to continue ({state / STATE_META} is missing: the run "
                         f"stopped before its first checkpoint, or an older sonobot wrote it); move it away to train it again")
    return state


def save_state(algo, run_dir: Path, timesteps: int, wall_s: float) -> None:
    """Replace the run's algorithm state (:data:`STATE`) by the one now, at `timesteps` env steps."""
    from sonobot.agents.rundir import write_folder

    def write(tmp: Path) -> None:
        algo.save_to_path(str(tmp.resolve()))
        (tmp / STATE_META).write_text(json.dumps({"timesteps": int(timesteps), "wall_s": round(float(wall_s), 3)}))

    write_folder(run_dir / STATE, write)


def _train_loop(algo, cfg: TrainConfig, run_dir: Path, spaces: tuple, start: tuple[int, float] = (0, 0.0)) -> Path:
    """``algo.train()`` from `start` (env steps, wall s) until `cfg.steps` env steps are sampled, exporting
    and saving the state every `cfg.checkpoint_every`; progress.csv appended (its rows past `start` dropped)."""
    from sonobot.agents.rundir import trim_log

    sampled, wall0 = start
    next_ckpt, t0 = (sampled // cfg.checkpoint_every + 1) * cfg.checkpoint_every, time.perf_counter()
    log = run_dir / "progress.csv"
    if sampled:
        trim_log(log, "timesteps", sampled)
    new = not sampled or not log.exists()

    def wall() -> float:
        return wall0 + time.perf_counter() - t0

    with open(log, "w" if new else "a", newline="") as fh:
        w = csv.writer(fh)
        if new:
            w.writerow(["timesteps", "episode_return_mean", "episode_len_mean", "wall_s"])
        while sampled < cfg.steps:
            result = algo.train()
            runners = result.get("env_runners", {})
            sampled = int(runners.get("num_env_steps_sampled_lifetime", sampled))
            w.writerow([sampled, runners.get("episode_return_mean", ""), runners.get("episode_len_mean", ""), round(wall(), 2)])
            fh.flush()
            if sampled >= next_ckpt and sampled < cfg.steps:
                export_checkpoint(algo, cfg, run_dir, sampled, spaces)
                save_state(algo, run_dir, sampled, wall())
                next_ckpt = (sampled // cfg.checkpoint_every + 1) * cfg.checkpoint_every
    final = export_checkpoint(algo, cfg, run_dir, sampled, spaces)
    save_state(algo, run_dir, sampled, wall())
    with open(run_dir / "wall_time.csv", "a") as fh:
        fh.write(f"{sampled},{time.perf_counter() - t0:.1f}\n")
    return final


def run(args, cfg: TrainConfig, given: list[str]) -> Path:
    """``sonobot train --engine rllib``: `cfg` (built from `args` as for SB3) on RLlib; a resume
    keeps the run's runners and learners (rllib.json) but for those among `given` (the options
    on the command line)."""
    rl = rllib_config_from_args(args)
    saved = Path(cfg.run_dir) / "rllib.json"
    if args.resume and saved.is_file():
        flags = {"env_runners": "--env-runners", "envs_per_env_runner": "--envs-per-env-runner", "learners": "--learners"}
        try:
            before = RLlibConfig(**json.loads(saved.read_text()))
        except (OSError, ValueError, TypeError) as exc:
            raise ValueError(f"--resume: {saved} cannot be read: {exc}") from None
        # where to run is this command's (--ray-address or a local Ray), what spreads the run's unless given again
        rl = replace(before, ray_address=rl.ray_address, **{k: getattr(rl, k) for k, flag in flags.items() if flag in given})
    return train_rllib(cfg, rl, resume=args.resume)
