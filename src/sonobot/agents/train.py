"""``sonobot train``: PPO (Stable-Baselines3) for one pipeline, with checkpoints and resume.

Run directory layout::

    DIR/config.json                 the full TrainConfig
    DIR/sr.pt                       copy of the SR checkpoint (pipelines ours, p2, p3)
    DIR/progress.csv, DIR/tb/       SB3 logs (CSV, TensorBoard)
    DIR/curves.csv                  per episode: timesteps, reward, length, success, force
    DIR/checkpoints/step_N/         model.zip, vecnormalize.pkl, run.json (all a policy needs)
    DIR/checkpoints/latest          name of the newest checkpoint
    DIR/warm_start/                 a BC/DAgger warm start's saved rounds, until step_0 is written
    DIR/bc.json                     the warm start's per-round figures and wall time

``--resume`` continues from ``checkpoints/latest`` up to ``--steps`` in total; a run stopped
inside its warm start resumes at the round after the last one saved (same policy as a run
that never stopped).
"""

from __future__ import annotations

import csv
import json
import os
import pickle
import shutil
import time
from dataclasses import asdict, replace
from pathlib import Path


from sonobot.agents import rundir
from sonobot.agents.bc import BCConfig, WarmStartState, warm_start
from sonobot.agents.config import RUN_FORMAT, PPOConfig, TrainConfig, config_dict, config_from_dict
from sonobot.agents.pipelines import FORCE_SCALE, PIPELINES, make_env, needs_sr, needs_us, single_threaded_workers
from sonobot.agents.rundir import atomic_write_text, save_checkpoint, write_checkpoint
from sonobot.baselines.scripted import BOOST_MODES, YAW_BLIND_MODES
from sonobot.control.surface import FORCE_FRAMES
from sonobot.sim.randomisation import add_randomise_argument, randomisation_from_assignments

def parse_env_variant(text: str) -> dict:
    """``"motion=moving,interference=occlusion"`` -> {"motion": "moving", "interference": "occlusion"}
    (values are strings; ``none`` stays the string "none", as the env options spell it)."""
    out = {}
    for item in filter(None, (part.strip() for part in text.split(","))):
        key, sep, value = item.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise ValueError(f"--env-variant wants KEY=VALUE[,KEY=VALUE...], got {text!r}")
        out[key.strip().replace("-", "_")] = value.strip()
    return out


def _vec_env(cfg: TrainConfig, sr_path: str | None, n_envs: int, seed: int):
    """The VecEnv (:func:`sonobot.agents.vecenv.make_vec_env`, ``cfg.envs_per_worker`` per
    process) of Monitor-wrapped envs, env k seeded seed + k, as SB3's ``make_vec_env`` does, but
    with each env's own variant of the options. Grouped ``ours`` envs without history leave
    the SR encoding to their group (:class:`~sonobot.representation.wrapper.SRStateVecEnv`)."""
    from stable_baselines3.common.monitor import Monitor

    from sonobot.agents.vecenv import make_vec_env

    single_threaded_workers()
    group_encoding = cfg.envs_per_worker > 1 and cfg.pipeline == "ours" and not cfg.history and not cfg.ppo.asymmetric_critic

    def factory(rank: int):
        kwargs = cfg.training_env_kwargs(rank)

        def make():
            import torch

            torch.set_num_threads(1)
            env = training_env(cfg, make_env(cfg.pipeline, kwargs, sr_path, history=cfg.history, encode=not group_encoding,
                                             us_encoder=_us_path(cfg)))
            env.action_space.seed(seed + rank)
            return Monitor(env, info_keywords=("episode_success", "episode_force_mean"))

        return make

    wrapper = _GroupEncoder(sr_path) if group_encoding else None
    venv = make_vec_env([factory(k) for k in range(n_envs)], cfg.envs_per_worker, wrapper)
    venv.seed(seed)
    return venv


class _GroupEncoder:
    """The group wrapper of grouped ``ours`` envs: SR encoding of a group's frames in one batch."""

    def __init__(self, sr_path: str) -> None:
        self.sr_path = sr_path

    def __call__(self, venv):
        import torch

        from sonobot.representation.wrapper import SRStateVecEnv

        torch.set_num_threads(1)
        return SRStateVecEnv(venv, self.sr_path)


def _us_path(cfg: TrainConfig) -> str | None:
    """The run's copy of its US encoder (pipeline us), None for the other pipelines."""
    return str(Path(cfg.run_dir) / "us.pt") if needs_us(cfg.pipeline) else None


def training_env(cfg: TrainConfig, env):
    """The pipeline's env stack `env` as PPO trains on it: the success bonus added to the reward
    (sonobot.agents.shaping) and, with the asymmetric critic, the privileged part added to the
    observation for the critic (sonobot.agents.asymmetric) and, with ppo.anchor_coef, the privileged
    controller's labels for the demonstration anchor; the stack a policy acts on has none of them."""
    from sonobot.agents.asymmetric import ExpertLabel, PrivilegedCritic
    from sonobot.agents.shaping import SuccessBonus

    if cfg.success_bonus:
        env = SuccessBonus(env, cfg.success_bonus)
    if cfg.ppo.asymmetric_critic:
        env = PrivilegedCritic(env, max_steps=int(env.unwrapped.max_steps))
    if cfg.ppo.anchor_coef:
        env = ExpertLabel(env, cfg.bc.expert_config(), FORCE_SCALE)
    return env


def _normalize(venv, cfg: TrainConfig, path: Path | None = None, own: bool = True):
    """VecNormalize of the training envs: loaded from `path` (a checkpoint of this run when `own`,
    else the --init-from policy's, whose return statistics are left behind: its reward may differ),
    with this run's reward scaling; the actor's observation statistics frozen with ppo.freeze_obs_norm."""
    from stable_baselines3.common.running_mean_std import RunningMeanStd
    from stable_baselines3.common.vec_env import VecNormalize

    from sonobot.agents.asymmetric import ACTOR_KEY, PRIVILEGED_KEY, frozen

    keys = [ACTOR_KEY, PRIVILEGED_KEY] if cfg.ppo.asymmetric_critic else None  # the anchor's labels stay as they are
    norm = VecNormalize(venv, norm_obs=cfg.pipeline != "p1", norm_reward=cfg.ppo.norm_reward, gamma=cfg.ppo.gamma, norm_obs_keys=keys)
    if path is None:
        return norm
    if own:
        saved = VecNormalize.load(str(path), venv)
        saved.norm_reward = cfg.ppo.norm_reward
        return saved
    with open(path, "rb") as fh:  # the policy's: its observation may be this run's actor part alone
        theirs = vars(pickle.load(fh)).get("obs_rms")
    if norm.norm_obs:
        actor = frozen(theirs) if cfg.ppo.freeze_obs_norm else theirs
        if isinstance(norm.obs_rms, dict):  # the asymmetric critic's Dict: the actor's part from the policy
            privileged = norm.obs_rms["privileged"]
            if isinstance(theirs, dict):
                actor = frozen(theirs[ACTOR_KEY]) if cfg.ppo.freeze_obs_norm else theirs[ACTOR_KEY]
                privileged = theirs["privileged"]
            norm.obs_rms = {ACTOR_KEY: actor, "privileged": privileged}
        else:
            if isinstance(theirs, dict):
                raise ValueError(f"--init-from {path.parent}: its policy has an asymmetric critic; start it with ppo.asymmetric_critic too")
            norm.obs_rms = actor
    norm.ret_rms = RunningMeanStd(shape=())
    return norm


class _Callbacks:
    """Builds the SB3 callback: episode curve CSV (appended), periodic checkpoints."""

    @staticmethod
    def make(cfg: TrainConfig, run_dir: Path, venv, clock):
        """`clock()`: the run's PPO wall time so far (s), saved with each checkpoint."""
        from stable_baselines3.common.callbacks import BaseCallback

        class Curves(BaseCallback):
            def _on_training_start(self) -> None:
                path = run_dir / "curves.csv"
                new = not path.exists()
                self._fh = open(path, "a", newline="")
                self._w = csv.writer(self._fh, lineterminator="\n")
                if new:
                    self._w.writerow(CURVES_HEADER)
                self._next_ckpt = (self.model.num_timesteps // cfg.checkpoint_every + 1) * cfg.checkpoint_every

            def _on_step(self) -> bool:
                for info in self.locals.get("infos", []):
                    ep = info.get("episode")
                    if ep is not None:
                        self._w.writerow([self.model.num_timesteps, round(float(ep["r"]), 4), int(ep["l"]),
                                          int(info.get("episode_success", 0)), round(float(info.get("episode_force_mean", 0.0)), 3)])
                        self.logger.record_mean("rollout/force_mean_n", float(info.get("episode_force_mean", 0.0)))
                if self.model.num_timesteps >= self._next_ckpt:
                    self._fh.flush()  # every row up to the checkpoint is on disk before it
                    save_checkpoint(self.model, venv, cfg, run_dir, clock())
                    self._next_ckpt = (self.model.num_timesteps // cfg.checkpoint_every + 1) * cfg.checkpoint_every
                return True

            def _on_training_end(self) -> None:
                self._fh.close()

        return Curves()


CURVES_HEADER = ("timesteps", "episode_reward", "episode_length", "success", "force_mean_n")
"""Columns of curves.csv."""


def _warm_start(model, venv, cfg: TrainConfig, progress: bool) -> None:
    """Behaviour cloning + DAgger from the privileged controller before PPO (sonobot.agents.bc),
    on the training envs themselves (so the observation normalization sees the same data)."""
    summary = warm_start(model, venv, cfg.bc, FORCE_SCALE, cfg.seed + 100_000, progress, warm_state(Path(cfg.run_dir)))
    atomic_write_text(Path(cfg.run_dir, "bc.json"), json.dumps({**summary, **asdict(cfg.bc)}, indent=2))


def warm_state(run_dir: Path) -> WarmStartState:
    """Where a run keeps its warm start's progress until the warm-started policy is saved."""
    return WarmStartState(run_dir / "warm_start")


def _resume_view(cfg: TrainConfig) -> dict:
    """What must match for a resume: the config without the step budget, the SR checkpoint
    as a resolved path (the same file named relatively or absolutely is the same run)."""
    d = config_dict(cfg)
    for name in RESUME_APPLIES:
        d.pop(name)
    if d.get("sr_checkpoint"):
        d["sr_checkpoint"] = str(Path(d["sr_checkpoint"]).resolve())
    return d


def latest_checkpoint(run_dir: Path, warn: bool = True) -> Path | None:
    """The newest whole checkpoint folder of a run, or None (sonobot.agents.rundir.latest_checkpoint:
    a corrupt latest one is fallen back from, with a warning)."""
    return rundir.latest_checkpoint(Path(run_dir), needs_sr=(Path(run_dir) / "sr.pt").exists(), warn=warn)


def finished_checkpoint(run_dir: Path, steps: int) -> Path | None:
    """The last checkpoint of the run in `run_dir` if it reached `steps` PPO steps, else None."""
    ckpt = latest_checkpoint(Path(run_dir))
    if ckpt is None:
        return None
    return ckpt if json.loads((ckpt / "run.json").read_text())["timesteps"] >= steps else None


def _init_policy(cfg: TrainConfig):
    """The policy `cfg.init_from` names (sonobot.agents.policy.TrainedPolicy), checked to fit the
    run: ValueError naming what differs."""
    from sonobot.agents.policy import EnsemblePolicy, policy_or_shipped, same_file

    try:
        init = policy_or_shipped(cfg.init_from)
    except ValueError as exc:
        raise ValueError(f"--init-from: {exc}") from None
    if isinstance(init, EnsemblePolicy):
        raise ValueError(f"--init-from {cfg.init_from} is an ensemble of policies: start from one of its members' checkpoints")
    theirs = init.config
    for name, ours, them in (("pipeline", cfg.pipeline, theirs.pipeline), ("action_mode", cfg.action_mode, theirs.action_mode),
                             ("history", cfg.history, theirs.history), ("net_arch", cfg.ppo.net_arch, theirs.ppo.net_arch)):
        if ours != them:
            raise ValueError(f"--init-from {cfg.init_from}: its {name} is {them!r}, this run's {ours!r}")
    if cfg.sr_checkpoint and init.sr_path and not same_file(cfg.sr_checkpoint, init.sr_path):
        raise ValueError(f"--init-from {cfg.init_from}: its policy reads the states of its own SR model ({init.sr_path}), "
                         f"not of --sr {cfg.sr_checkpoint}; leave --sr out")
    return init


def can_resume(run_dir: Path) -> bool:
    """Whether `run_dir` holds a run that ``--resume`` continues: a checkpoint, or a warm start
    stopped after one of its rounds."""
    return latest_checkpoint(Path(run_dir), warn=False) is not None or warm_state(Path(run_dir)).exists()


def _new_model(cfg: TrainConfig, venv):
    """A fresh SB3 PPO of the run's settings on `venv`: the asymmetric critic's policy with
    ppo.asymmetric_critic, else SB3's MLP (CNN for p1) policy."""
    from stable_baselines3 import PPO

    from sonobot.agents.asymmetric import AsymmetricCriticPolicy

    p = cfg.ppo
    policy = AsymmetricCriticPolicy if p.asymmetric_critic else "CnnPolicy" if cfg.pipeline == "p1" else "MlpPolicy"
    kwargs = {"net_arch": {"pi": list(p.net_arch), "vf": list(p.net_arch)}, "log_std_init": p.log_std_init}
    return PPO(policy, venv, n_steps=p.n_steps, batch_size=p.batch_size, n_epochs=p.n_epochs, learning_rate=p.learning_rate,
               gamma=p.gamma, gae_lambda=p.gae_lambda, clip_range=p.clip_range, ent_coef=p.ent_coef, vf_coef=p.vf_coef,
               max_grad_norm=p.max_grad_norm, target_kl=p.target_kl, policy_kwargs=kwargs, seed=cfg.seed, device=cfg.device, verbose=0)


def _load_init(model, cfg: TrainConfig, init) -> None:
    """The --init-from policy's weights into `model`: all of them, or (an asymmetric critic
    starting from a plain actor-critic) the actor's alone; then its log std set to
    ppo.init_log_std where given, the exploration this run starts with."""
    import torch

    from sonobot.agents.asymmetric import is_asymmetric, load_actor

    theirs_asymmetric = init.config.ppo.asymmetric_critic
    if cfg.ppo.asymmetric_critic and not theirs_asymmetric:
        load_actor(model, str(init.path / "model.zip"))
    elif theirs_asymmetric and not is_asymmetric(model):
        raise ValueError(f"--init-from {cfg.init_from}: its policy has an asymmetric critic; start it with ppo.asymmetric_critic too")
    else:
        model.set_parameters(str(init.path / "model.zip"), exact_match=True, device=cfg.device)
    if cfg.ppo.init_log_std is not None:
        with torch.no_grad():
            model.policy.log_std.fill_(cfg.ppo.init_log_std)


def train(cfg: TrainConfig, resume: bool = False, progress: bool = True, eval_every: int = 0, watch_config=None) -> Path:
    """Train (or resume) a run; returns the final checkpoint folder. `progress`: a progress bar with
    steps/s, success rate and force while imaging; `eval_every` > 0: evaluate the policy every
    that many steps (success, efficiency and force to TensorBoard and progress.csv, with a video;
    :mod:`sonobot.agents.watch`), with `watch_config`'s episodes and seed (a WatchConfig)."""
    import torch
    from stable_baselines3 import PPO

    # one thread: the env processes need the cores; a 3x256 MLP update gains nothing from more
    # (measured 77 steps/s with torch's default 2 threads against the env workers)
    torch.set_num_threads(1)

    run_dir = Path(cfg.run_dir)
    if cfg.device != "cpu" and not torch.cuda.is_available():
        raise ValueError(f"device {cfg.device!r}: torch sees no CUDA device here (torch.cuda.is_available() is false); use device 'cpu'")
    if not resume and len(cfg.env_variants) > cfg.envs:
        raise ValueError(f"env_variants has {len(cfg.env_variants)} entries but --envs is {cfg.envs}: env k runs variant k % "
                         f"{len(cfg.env_variants)}, so variants {cfg.envs + 1}-{len(cfg.env_variants)} (from 1) would never run; give --envs "
                         f"{len(cfg.env_variants)} or more (--envs-per-worker groups them in fewer processes)")
    ckpt = latest_checkpoint(run_dir) if resume else None
    warm = warm_state(run_dir).exists()  # a warm start stopped before its policy was saved
    if resume and ckpt is None and not warm:
        raise ValueError(f"--resume: no whole checkpoint in {run_dir / 'checkpoints'} and no warm start in progress in {run_dir / 'warm_start'}")
    if not resume and (latest_checkpoint(run_dir, warn=False) is not None or warm):
        raise ValueError(f"{run_dir} already holds a run; use --resume to continue it or another --run-dir")
    init = _init_policy(cfg) if cfg.init_from and ckpt is None else None  # a checkpoint holds what it brought
    sr_source = cfg.sr_checkpoint or (init.sr_path if init else None)
    if resume:
        cfg = resumable(cfg, config_from_dict(json.loads((run_dir / "config.json").read_text())), run_dir)
    elif needs_sr(cfg.pipeline):
        from sonobot.representation.checkpoint import load_sr_checkpoint

        load_sr_checkpoint(sr_source, image_size=int(cfg.env_options.get("image_size", 128)))  # refuse a bad one now
    run_dir.mkdir(parents=True, exist_ok=True)
    if not resume and needs_sr(cfg.pipeline):
        tmp = run_dir / ".sr.pt.tmp"
        shutil.copy2(sr_source, tmp)
        os.replace(tmp, run_dir / "sr.pt")
    if not resume and needs_us(cfg.pipeline):
        from sonobot.representation.us import load_us_encoder

        us_source = cfg.us_encoder or (init.us_path if init else None)
        load_us_encoder(us_source)  # refuse a bad one before the run starts
        shutil.copy2(us_source, run_dir / ".us.pt.tmp")
        os.replace(run_dir / ".us.pt.tmp", run_dir / "us.pt")
    atomic_write_text(run_dir / "config.json", json.dumps(config_dict(cfg), indent=2))  # the options this segment runs with
    rundir.remove_partial(run_dir)
    done, wall_base = _trim_logs(run_dir, ckpt)
    sr_path = str(run_dir / "sr.pt") if needs_sr(cfg.pipeline) else None
    start = ckpt or (init.path if init else None)  # where the normalization (and, below, the weights) come from
    venv = _normalize(_vec_env(cfg, sr_path, cfg.envs, cfg.seed), cfg, start / "vecnormalize.pkl" if start else None, own=ckpt is not None)
    p = cfg.ppo
    if ckpt is not None:
        model = PPO.load(ckpt / "model.zip", env=venv, device=cfg.device)
    else:
        model = _new_model(cfg, venv)
        if init is not None:
            _load_init(model, cfg, init)
            rundir.write_init_steps(run_dir, init.path)
        if cfg.bc.active:
            _warm_start(model, venv, cfg, progress)
            save_checkpoint(model, venv, cfg, run_dir)  # step_0: the warm-started policy before PPO
            warm_state(run_dir).remove()  # step_0 holds it now; the rounds' data can be large
    model.set_logger(_logger(run_dir))
    remaining = cfg.steps - model.num_timesteps
    t0 = time.perf_counter()

    def clock() -> float:
        return wall_base + time.perf_counter() - t0

    if remaining > 0:
        from sonobot.agents.watch import WatchCallback, WatchConfig

        from sonobot.agents.asymmetric import CriticWarmup, DemonstrationAnchor

        watch = WatchCallback(replace(watch_config or WatchConfig(), eval_every=eval_every, progress=progress), run_dir=run_dir,
                              make_eval_env=lambda: make_env(cfg.pipeline, dict(cfg.env_kwargs(0), terminate_on_success=True), sr_path,
                                                             history=cfg.history, us_encoder=_us_path(cfg)))
        callbacks = [_Callbacks.make(cfg, run_dir, venv, clock), watch] + ([CriticWarmup(p.critic_warmup_steps)] if p.critic_warmup_steps else [])
        callbacks += [DemonstrationAnchor(p.anchor_coef, p.anchor_epochs)] if p.anchor_coef else []  # after the warm-up's freeze
        model.learn(remaining, callback=callbacks, reset_num_timesteps=False, progress_bar=False)
    total = clock()
    final = save_checkpoint(model, venv, cfg, run_dir, total)
    with open(run_dir / "wall_time.csv", "a") as fh:  # this segment's share: the sum of the rows is the run's PPO wall time
        fh.write(f"{model.num_timesteps},{total - done:.1f}\n")
    venv.close()
    return final


RESUME_APPLIES = ("steps", "envs", "envs_per_worker", "device", "checkpoint_every", "run_dir")
"""TrainConfig fields a resume may change: the budget, the number of envs and their processes, the
torch device, the checkpoint period and the folder (a moved or copied run resumes where it is)."""


def resumable(cfg: TrainConfig, saved: TrainConfig, run_dir: Path) -> TrainConfig:
    """`cfg` if it may continue the run whose config.json says `saved`: every field but
    RESUME_APPLIES must match (the SR checkpoint compared as a resolved path); ValueError
    naming the fields that differ otherwise."""
    ours, theirs = _resume_view(cfg), _resume_view(saved)
    differ = sorted(k for k in ours if ours[k] != theirs.get(k))
    if differ:
        raise ValueError(f"--resume: {', '.join(differ)} differ(s) from the run's config.json in {run_dir} "
                         f"(a resume may change only {', '.join(RESUME_APPLIES)}); leave those options out to continue the run")
    return replace(cfg, run_dir=str(run_dir))


def _trim_logs(run_dir: Path, ckpt: Path | None) -> tuple[float, float]:
    """Drop the log rows past the checkpoint a run resumes from (all rows without one), so that
    the segments append each update and episode once. Returns the wall time (s) the kept
    wall_time.csv rows sum to and the PPO wall time of the run up to the checkpoint."""
    steps = -1
    wall_base = None
    if ckpt is not None:
        meta = json.loads((ckpt / "run.json").read_text())
        steps, wall_base = int(meta["timesteps"]), meta.get("train_wall_s")
    rundir.trim_log(run_dir / "progress.csv", "time/total_timesteps", steps)
    rundir.trim_log(run_dir / "curves.csv", "timesteps", steps)
    rundir.trim_log(run_dir / "wall_time.csv", 0, steps)
    done = rundir.wall_seconds(run_dir) or 0.0
    # a checkpoint of a segment that was stopped holds the wall time up to it; older ones do not
    return done, float(wall_base) if wall_base is not None else done


def _logger(run_dir: Path):
    """SB3's logger of a run: progress.csv appended across resumes, TensorBoard under run_dir."""
    from stable_baselines3.common.logger import configure

    logger = configure(str(run_dir), ["tensorboard"])
    logger.output_formats.append(rundir.appending_csv_format(run_dir / "progress.csv"))
    return logger


def add_arguments(parser) -> None:
    parser.add_argument("--pipeline", choices=sorted(PIPELINES), default="ours")
    parser.add_argument("--action-mode", choices=("force", "position"), default="force")
    parser.add_argument("--steps", type=int, default=1_000_000, help="total environment steps")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--envs", type=int, default=2, help="environments (one process each unless --envs-per-worker)")
    parser.add_argument("--envs-per-worker", type=int, default=1, help="environments per worker process (sonobot.agents.vecenv)")
    parser.add_argument("--device", default="cpu", help="torch device of PPO's policy and updates: cpu (default), cuda or cuda:N (TrainConfig.device)")
    parser.add_argument("--run-dir", required=True)
    parser.add_argument("--sr", default=None, metavar="CKPT", help="state-representation checkpoint (ours, p2, p3, us; with --init-from: its own)")
    parser.add_argument("--us-encoder", default=None, metavar="CKPT", help="US image encoder checkpoint (pipeline us, from `sonobot train-us`)")
    parser.add_argument("--init-from", default=None, metavar="NAME|FOLDER",
                        help="start from this checkpoint's (or shipped policy's) weights and normalization: fine-tuning")
    parser.add_argument("--checkpoint-every", type=int, default=50_000)
    parser.add_argument("--resume", action="store_true", help="continue the run in --run-dir from its last checkpoint")
    parser.add_argument("--eval-every", type=int, default=0, metavar="N",
                        help="evaluate the policy every N steps: success, efficiency and force to TensorBoard, with a video (default 0: never)")
    add_ppo_arguments(parser)
    parser.add_argument("--bc-episodes", type=int, default=0, help="privileged demonstrations for a behaviour-cloning warm start")
    parser.add_argument("--dagger-rounds", type=int, default=0, help="DAgger rounds after the demonstrations (needs --bc-episodes, or --init-from: its policy drives from the first round)")
    parser.add_argument("--dagger-episodes", type=int, default=BCConfig.dagger_episodes, help="policy-driven episodes per DAgger round")
    parser.add_argument("--bc-epochs", type=int, default=BCConfig.epochs, help="passes over the warm-start data after each round")
    parser.add_argument("--bc-learning-rate", type=float, default=BCConfig.learning_rate,
                        help="Adam learning rate of the warm start's actor fits (lower it to fine-tune an --init-from policy)")
    add_expert_arguments(parser)
    parser.add_argument("--history", type=int, default=0, metavar="H",
                        help="append the last H observations and actions to the observation (vector pipelines; default 0)")
    parser.add_argument("--env-variant", action="append", default=None, metavar="KEY=VALUE[,...]",
                        help="options of one env on top of the others (repeat: env k gets variant k mod count), "
                             "e.g. --env-variant motion=static --env-variant motion=moving,interference=occlusion")
    add_env_arguments(parser)
    parser.add_argument("--eval-episodes", type=int, default=None,
                        help="seeded episodes of each --eval-every evaluation (default: WatchConfig.eval_episodes, 5)")
    parser.add_argument("--eval-seed", type=int, default=None,
                        help="seed of the first evaluation episode, the same at every evaluation (default: WatchConfig.eval_seed, 50000)")
    parser.add_argument("--config", metavar="FILE", default=None, dest="train_config",
                        help="TOML file of TrainConfig settings (sonobot.agents.config; tables ppo, bc, reward, env_options), "
                             "applied over the options above, e.g. [ppo] asymmetric_critic = true")
    parser.add_argument("--set", metavar="KEY=VALUE", action="append", default=[], dest="train_set",
                        help="one TrainConfig setting, applied last (dotted keys, VALUE read as TOML), e.g. --set ppo.critic_warmup_steps=8192 "
                             "--set reward.w_lesion=3 --set success_bonus=10 (repeatable)")
    parser.add_argument("--engine", choices=("sb3", "rllib"), default="sb3", help="PPO of Stable-Baselines3 (default) or RLlib (sonobot.agents.rllib)")
    from sonobot.agents.rllib import add_rllib_arguments  # here: sonobot.agents.rllib imports this module

    add_rllib_arguments(parser)


def add_expert_arguments(parser) -> None:
    """The options of the controller that labels the warm-start data (train and the learning studies)."""
    parser.add_argument("--expert-boost", choices=BOOST_MODES, default=BCConfig.expert_boost,
                        help="similarity feedback of the labelling controller (see ScriptedConfig.boost_mode; default integral)")
    parser.add_argument("--expert-press-force", type=float, default=BCConfig.expert_press_force,
                        help=f"normal force (N) the labelling controller presses with (default {BCConfig.expert_press_force})")
    parser.add_argument("--expert-max-boost", type=float, default=BCConfig.expert_max_boost,
                        help=f"most force (N) the labelling controller's image feedback adds; 0: labels without it (default {BCConfig.expert_max_boost})")
    parser.add_argument("--expert-recover-force", type=float, default=BCConfig.expert_recover_force,
                        help="light normal force (N) the labelling controller slides back with when it touches far from the target "
                             "(see ScriptedConfig.recover_force; default: none, the imaging force everywhere)")
    parser.add_argument("--expert-yaw-blind", choices=YAW_BLIND_MODES, default=BCConfig.expert_yaw_blind,
                        help="where the labelling controller steers to the target as at phantom yaw 0: never (default), always, or "
                             "unseen (only where no camera can see the yaw: the dome); see ScriptedConfig.yaw_blind")
    parser.add_argument("--expert-sweep-mm", type=float, default=1000 * BCConfig.expert_sweep,
                        help="half width (mm) of the labelling controller's search along the target's arc while blind to the yaw "
                             "(see ScriptedConfig.sweep_amplitude; default 0: none)")


def expert_options_from_args(args) -> dict:
    """The BCConfig fields of the options of :func:`add_expert_arguments`."""
    return {"expert_boost": args.expert_boost, "expert_press_force": args.expert_press_force, "expert_max_boost": args.expert_max_boost,
            "expert_recover_force": args.expert_recover_force, "expert_yaw_blind": args.expert_yaw_blind,
            "expert_sweep": args.expert_sweep_mm / 1000.0}


def add_ppo_arguments(parser) -> None:
    """The PPO hyperparameters settable on the command line (train and the learning studies)."""
    parser.add_argument("--n-steps", type=int, default=PPOConfig.n_steps, help="PPO rollout length per environment")
    parser.add_argument("--batch-size", type=int, default=PPOConfig.batch_size, help="PPO minibatch size")
    parser.add_argument("--log-std-init", type=float, default=PPOConfig.log_std_init, help="initial log std of the policy")
    parser.add_argument("--learning-rate", type=float, default=PPOConfig.learning_rate, help="PPO Adam learning rate")
    parser.add_argument("--target-kl", type=float, default=None, help="PPO early-stopping KL per update (0.01-0.02 with a warm start)")


def ppo_config_from_args(args) -> PPOConfig:
    """The PPOConfig of the options of :func:`add_ppo_arguments` (the rest at their defaults)."""
    return PPOConfig(n_steps=args.n_steps, batch_size=args.batch_size, log_std_init=args.log_std_init,
                     learning_rate=args.learning_rate, target_kl=args.target_kl)


def add_env_arguments(parser) -> None:
    """Env options shared by train and evaluate."""
    parser.add_argument("--phantom", default=None, help="phantom name, 'random' or 'any' (default: the env's)")
    parser.add_argument("--motion", default=None, choices=("static", "moving", "breathing", "lifting"))
    parser.add_argument("--interference", default=None, choices=("none", "occlusion", "push", "both"))
    parser.add_argument("--image-size", type=int, default=None)
    parser.add_argument("--agent-hz", type=float, default=None)
    parser.add_argument("--max-episode-seconds", type=float, default=None)
    parser.add_argument("--stiffness-range", type=float, nargs=2, default=None, metavar=("LO", "HI"), help="N/mm")
    add_randomise_argument(parser)
    add_force_frame_argument(parser, default=None)


def add_force_frame_argument(parser, who: str = "", default: str | None = "world") -> None:
    """``--force-frame``: the env's ``force_frame`` (F2D's desired force in the world or the surface frame); `who`
    prefixes the help, and `default` None leaves it unset (the env's default, "world")."""
    parser.add_argument("--force-frame", default=default, choices=FORCE_FRAMES,
                        help=f"{who}frame of the desired force, 'world' (the paper's F2D; the default) or 'surface' (the press along "
                             "the contact normal read from the measured force; ScanConfig.force_frame, sonobot.control.surface)")


def env_options_from_args(args) -> dict:
    """The env options given on the command line (unset ones are left out)."""
    opts = {k: getattr(args, k) for k in ("phantom", "motion", "interference", "image_size", "agent_hz", "max_episode_seconds",
                                          "force_frame") if getattr(args, k, None) is not None}
    if getattr(args, "stiffness_range", None):
        opts["stiffness_range"] = tuple(args.stiffness_range)
    if getattr(args, "randomise", None):
        opts["randomisation"] = randomisation_from_assignments(args.randomise)  # checked now; a table in run.json
    return opts


def settings_over(base, args) -> TrainConfig:
    """The TrainConfig of `base` (a TrainConfig, or a dict of its fields as the options give them)
    with the ``--config`` file's settings and then the ``--set`` ones applied (:mod:`sonobot.config`);
    checked whole at the end. ValueError naming a bad key or value."""
    import dataclasses

    from sonobot.config import from_dict, merge, nest, parse_value, read_toml, split_assignment, to_dict

    file = getattr(args, "train_config", None)
    sets = list(getattr(args, "train_set", None) or ())
    if not file and not sets:
        return base if isinstance(base, TrainConfig) else TrainConfig(**base)
    fields = dataclasses.asdict(base) if isinstance(base, TrainConfig) else base
    data = {k: to_dict(v) if dataclasses.is_dataclass(v) else v for k, v in fields.items()}
    if file:
        data = merge(data, read_toml(file))
    data = merge(data, nest({key: parse_value(text) for key, text in map(split_assignment, sets)}))
    try:
        return from_dict(TrainConfig, data)
    except ValueError as exc:
        raise ValueError(f"--config {file}: {exc}" if file else str(exc)) from None


def config_from_args(args) -> TrainConfig:
    """The TrainConfig of `sonobot train`'s options (without --config and --set: :func:`settings_over`)."""
    return TrainConfig(**option_fields(args))


def option_fields(args) -> dict:
    """The TrainConfig fields that `sonobot train`'s options give (not yet checked together)."""
    return dict(pipeline=args.pipeline, action_mode=args.action_mode, steps=args.steps, seed=args.seed, envs=args.envs,
                envs_per_worker=args.envs_per_worker, device=args.device, run_dir=args.run_dir, sr_checkpoint=args.sr, us_encoder=getattr(args, "us_encoder", None), checkpoint_every=args.checkpoint_every,
                env_options=env_options_from_args(args),
                env_variants=tuple(parse_env_variant(v) for v in args.env_variant or ()),
                ppo=ppo_config_from_args(args),
                bc=BCConfig(episodes=args.bc_episodes, dagger_rounds=args.dagger_rounds,
                            dagger_episodes=args.dagger_episodes, epochs=args.bc_epochs, learning_rate=args.bc_learning_rate,
                            **expert_options_from_args(args)),
                history=args.history, init_from=args.init_from)


def given_options(args, add=None) -> list[str]:
    """The options (``--envs``) given on the command line that made `args`: its words
    (``args._argv``, set by sonobot.cli.main) parsed again by the parser that `add(parser)`
    builds (default: this command's) with every default suppressed. Without the words,
    the options whose values differ from the defaults."""
    import argparse

    parser = argparse.ArgumentParser(add_help=False)
    (add or add_arguments)(parser)
    flags = {a.dest: a.option_strings[0] for a in parser._actions if a.option_strings}
    argv = getattr(args, "_argv", None)
    if argv is None:
        return [flags[a.dest] for a in parser._actions if a.option_strings and getattr(args, a.dest, a.default) != a.default]
    for action in parser._actions:
        action.default, action.required = argparse.SUPPRESS, False
    words = list(argv)
    words = words[words.index(args.command) + 1:] if getattr(args, "command", None) in words else words
    given, _ = parser.parse_known_args(words)
    return [flags[d] for d in vars(given) if d in flags]


def _resumed_config(args) -> TrainConfig:
    """The saved config of the run in --run-dir, with the options given on this command line
    applied where a resume may change them (RESUME_APPLIES); ValueError naming any other
    option given with a value that differs from the run's."""
    run_dir = Path(args.run_dir)
    try:
        saved = config_from_dict(json.loads((run_dir / "config.json").read_text()))
    except (OSError, ValueError, TypeError) as exc:
        raise ValueError(f"--resume: {run_dir / 'config.json'} cannot be read: {exc}") from None
    changes = {"run_dir": str(run_dir), "steps": args.steps}
    not_config = ("--run-dir", "--resume", "--steps", "--eval-every", "--eval-episodes", "--eval-seed", "--config", "--set")
    given = [o for o in given_options(args) if o not in not_config]  # not the run's config (--config/--set: checked by resumable)
    applies = {"--envs": "envs", "--envs-per-worker": "envs_per_worker", "--device": "device", "--checkpoint-every": "checkpoint_every"}
    changes.update({field: getattr(args, field) for o, field in applies.items() if o in given})
    others = [o for o in given if o not in applies]
    refused = _options_that_change(args, others, saved)
    if refused:
        raise ValueError(f"--resume: {'; '.join(refused)} (config.json in {run_dir}); a resume may change only --steps, --envs, "
                         f"--envs-per-worker, --device and --checkpoint-every: leave the others out to continue the run")
    return replace(saved, **changes)


def args_from_config(cfg: TrainConfig) -> dict:
    """The values of `sonobot train`'s options (by argparse dest) that make `cfg`, as far as
    options can set it: the inverse of :func:`config_from_args`."""
    p, bc, env = cfg.ppo, cfg.bc, cfg.env_options
    out = {"pipeline": cfg.pipeline, "action_mode": cfg.action_mode, "steps": cfg.steps, "seed": cfg.seed, "envs": cfg.envs,
           "envs_per_worker": cfg.envs_per_worker, "device": cfg.device, "run_dir": cfg.run_dir, "sr": cfg.sr_checkpoint, "us_encoder": cfg.us_encoder, "init_from": cfg.init_from, "checkpoint_every": cfg.checkpoint_every,
           "n_steps": p.n_steps, "batch_size": p.batch_size, "log_std_init": p.log_std_init, "learning_rate": p.learning_rate,
           "target_kl": p.target_kl, "bc_episodes": bc.episodes, "dagger_rounds": bc.dagger_rounds, "dagger_episodes": bc.dagger_episodes,
           "bc_epochs": bc.epochs, "bc_learning_rate": bc.learning_rate, "expert_boost": bc.expert_boost,
           "expert_press_force": bc.expert_press_force, "expert_max_boost": bc.expert_max_boost,
           "expert_recover_force": bc.expert_recover_force, "expert_yaw_blind": bc.expert_yaw_blind,
           "expert_sweep_mm": 1000.0 * bc.expert_sweep, "history": cfg.history,
           "env_variant": [",".join(f"{k}={v}" for k, v in variant.items()) for variant in cfg.env_variants] or None,
           "stiffness_range": list(env["stiffness_range"]) if env.get("stiffness_range") else None}
    out.update({k: env.get(k) for k in ("phantom", "motion", "interference", "image_size", "agent_hz", "max_episode_seconds", "force_frame")})
    return out


def _options_that_change(args, options: list[str], saved: TrainConfig) -> list[str]:
    """For each of `options` (given on the command line) that, set on top of the run's own
    options, changes a field of the run: "--opt V would change the run's FIELD"."""
    import argparse

    parser = argparse.ArgumentParser()
    add_arguments(parser)
    dests = {a.option_strings[0]: a.dest for a in parser._actions if a.option_strings}
    own = {**vars(args), **args_from_config(saved)}
    base = _resume_view(config_from_args(argparse.Namespace(**own)))
    out = []
    for option in options:
        dest = dests[option]
        try:
            view = _resume_view(config_from_args(argparse.Namespace(**{**own, dest: getattr(args, dest)})))
        except ValueError as exc:
            out.append(f"{option} {getattr(args, dest)!r} is refused ({exc})")
            continue
        changed = sorted(k for k in base if view.get(k) != base[k])
        if changed:
            out.append(f"{option} {getattr(args, dest)!r} would change the run's {', '.join(changed)}")
    return out


def run(args) -> int:
    run_dir = Path(args.run_dir)
    if args.resume and (run_dir / "config.json").exists():
        cfg = _resumed_config(args)
        cfg = resumable(settings_over(cfg, args), cfg, run_dir)
    else:
        cfg = settings_over(option_fields(args), args)
    if args.engine == "rllib":
        from sonobot.agents.rllib import run as run_rllib

        final = run_rllib(args, cfg, given_options(args))
    else:
        from sonobot.agents.watch import WatchConfig

        final = train(cfg, resume=args.resume, eval_every=args.eval_every,
                      watch_config=WatchConfig(**{k: v for k in ("eval_episodes", "eval_seed") if (v := getattr(args, k, None)) is not None}))
    print(f"trained {cfg.pipeline} ({cfg.action_mode}) to {final}")
    return 0


__all__ = ["PPOConfig", "TrainConfig", "train", "latest_checkpoint", "can_resume"]
