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
import shutil
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path


from sonobot.agents.bc import BCConfig, WarmStartState, warm_start
from sonobot.agents.pipelines import FORCE_SCALE, PIPELINES, check_history, make_env, needs_sr, single_threaded_workers
from sonobot.baselines.scripted import BOOST_MODES, YAW_BLIND_MODES
from sonobot.control.surface import FORCE_FRAMES

RUN_FORMAT = 1


@dataclass(frozen=True)
class PPOConfig:
    """PPO hyperparameters (the same for every pipeline, as in the paper)."""

    n_steps: int = 512
    """Rollout length per environment between updates."""
    batch_size: int = 128
    """Minibatch size."""
    n_epochs: int = 10
    """Optimisation epochs per update."""
    learning_rate: float = 3e-4
    """Adam learning rate."""
    gamma: float = 0.98
    """Discount factor γ (Eq. 2); 0.98 at 10 Hz is a ~5 s horizon, the length of an approach."""
    gae_lambda: float = 0.95
    """GAE λ of the advantage estimator Â (Eq. 5)."""
    clip_range: float = 0.2
    """Clip ratio ε of Eq. 5."""
    ent_coef: float = 0.0
    """Entropy weight c2 of Eq. 3."""
    vf_coef: float = 0.5
    """Value-loss weight c1 of Eq. 3."""
    net_arch: tuple[int, ...] = (256, 256, 256)
    """Hidden layers of the MLP policy and value nets (paper: three hidden layers)."""
    log_std_init: float = -0.5
    """Initial log std of the Gaussian policy (actions in [-1, 1])."""
    target_kl: float | None = None
    """Stop an update's epochs early when the KL to the old policy exceeds this (None: never).
    With a warm start, 0.01-0.02 keeps PPO from undoing the cloned policy (measured: without
    it the first update had KL 0.17 and the success rate fell from 0.5 to 0.23 in 12k steps)."""


@dataclass(frozen=True)
class TrainConfig:
    """One training run."""

    pipeline: str = "ours"
    """"ours", "p1", "p2" or "p3" (see sonobot.agents.pipelines)."""
    action_mode: str = "force"
    """"force" (F2D) or "position" (D2F)."""
    steps: int = 1_000_000
    """Total PPO environment steps (over all processes); 0 with a warm start: the warm-started
    policy alone (its demonstration/DAgger steps are not counted here)."""
    seed: int = 0
    """Seed of PPO and of the environments (env k gets seed + k)."""
    envs: int = 2
    """Environment processes (SubprocVecEnv)."""
    run_dir: str = "runs/ours"
    """Output folder."""
    sr_checkpoint: str | None = None
    """SR checkpoint (from `sonobot train-sr`); required for ours, p2, p3."""
    checkpoint_every: int = 50_000
    """Save a checkpoint every this many steps."""
    env_options: dict = field(default_factory=dict)
    """Options of sonobot/UltrasoundScan-v0 (phantom, motion, image_size, ...)."""
    env_variants: tuple[dict, ...] = ()
    """Per-env overrides of env_options: env k runs with ``env_variants[k % len]`` on top (e.g.
    static and moving phantoms, with and without occlusion, in one run); () = all alike."""
    ppo: PPOConfig = field(default_factory=PPOConfig)
    """PPO hyperparameters."""
    bc: BCConfig = field(default_factory=BCConfig)
    """Behaviour-cloning warm start from the privileged controller (off by default)."""
    history: int = 0
    """Past steps in the observation (vector pipelines): the last `history` observations and
    the agent's own last actions are appended (sonobot.agents.pipelines.HistoryObservation);
    0 = the current observation only, as in the paper."""
    init_from: str | None = None
    """Checkpoint folder, or the name of a shipped policy ("general"), whose policy weights and
    observation normalization the run starts from instead of random ones (fine-tuning by a
    warm start and/or PPO); its pipeline, action mode, history and network must be this run's,
    and it brings its SR model (None: a fresh policy)."""

    def __post_init__(self) -> None:
        if self.pipeline not in PIPELINES:
            raise ValueError(f"pipeline must be one of {sorted(PIPELINES)}, got {self.pipeline!r}")
        if self.action_mode not in ("force", "position"):
            raise ValueError(f"action_mode must be 'force' or 'position', got {self.action_mode!r}")
        for name, lo in (("steps", 0 if self.bc.active else 1), ("envs", 1), ("checkpoint_every", 1)):
            if int(getattr(self, name)) < lo:
                raise ValueError(f"{name} must be >= {lo}, got {getattr(self, name)!r}")
        if needs_sr(self.pipeline) and not self.sr_checkpoint and not self.init_from:
            raise ValueError(f"pipeline {self.pipeline!r} needs --sr CKPT (a state-representation checkpoint)")
        check_env_variants(self.env_variants, self.env_options)
        check_history(self.pipeline, self.history)
        if self.bc.dagger_rounds and not self.bc.episodes and not self.init_from:
            raise ValueError("DAgger rounds without demonstrations (--bc-episodes 0) need --init-from: "
                             "a trained policy to drive the first round")
        if self.bc.active and self.action_mode != "force":
            raise ValueError("the behaviour-cloning warm start imitates the F2D privileged controller: it needs action_mode 'force'")

    def env_kwargs(self, rank: int = 0) -> dict:
        """Env options of env `rank` (its variant on top of env_options), with the action mode."""
        variant = self.env_variants[rank % len(self.env_variants)] if self.env_variants else {}
        return dict(self.env_options, **variant, action_mode=self.action_mode)


def check_env_variants(variants, env_options: dict) -> None:
    """ValueError naming the bad entry unless every variant is a dict of valid env options."""
    from sonobot.env.scan_env import ScanConfig

    if not isinstance(variants, tuple):
        raise ValueError(f"env_variants must be a tuple of dicts, got {type(variants).__name__}")
    for k, variant in enumerate(variants):
        if not isinstance(variant, dict):
            raise ValueError(f"env_variants[{k}] must be a dict of env options, got {variant!r}")
        unknown = set(variant) - set(ScanConfig.__dataclass_fields__) or set(variant) & {"action_mode"}
        if unknown:
            raise ValueError(f"env_variants[{k}]: unknown or not overridable option(s) {sorted(unknown)}")
        try:
            ScanConfig(**{**env_options, **variant})
        except (TypeError, ValueError) as exc:
            raise ValueError(f"env_variants[{k}] {variant}: {exc}") from None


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
    """SubprocVecEnv (DummyVecEnv for one env) of Monitor-wrapped envs, env k seeded seed + k,
    as ``make_vec_env`` does, but with each env's own variant of the options."""
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    single_threaded_workers()

    def factory(rank: int):
        kwargs = cfg.env_kwargs(rank)

        def make():
            import torch

            torch.set_num_threads(1)
            env = make_env(cfg.pipeline, kwargs, sr_path, history=cfg.history)
            env.action_space.seed(seed + rank)
            return Monitor(env, info_keywords=("episode_success", "episode_force_mean"))

        return make

    venv = (SubprocVecEnv if n_envs > 1 else DummyVecEnv)([factory(k) for k in range(n_envs)])
    venv.seed(seed)
    return venv


def _normalize(venv, cfg: TrainConfig, path: Path | None = None):
    from stable_baselines3.common.vec_env import VecNormalize

    if path is not None:
        return VecNormalize.load(str(path), venv)
    return VecNormalize(venv, norm_obs=cfg.pipeline != "p1", norm_reward=True, gamma=cfg.ppo.gamma)


def save_checkpoint(model, venv, cfg: TrainConfig, run_dir: Path) -> Path:
    """Write model, normalization and run metadata; point checkpoints/latest at it."""
    ckpt = run_dir / "checkpoints" / f"step_{model.num_timesteps}"
    ckpt.mkdir(parents=True, exist_ok=True)
    model.save(ckpt / "model.zip")
    venv.save(str(ckpt / "vecnormalize.pkl"))
    if needs_sr(cfg.pipeline):
        shutil.copy2(run_dir / "sr.pt", ckpt / "sr.pt")
    meta = {"format": RUN_FORMAT, "timesteps": model.num_timesteps, "config": _config_dict(cfg),
            "action_low": -1.0, "action_high": 1.0}
    (ckpt / "run.json").write_text(json.dumps(meta, indent=2))
    (run_dir / "checkpoints" / "latest").write_text(ckpt.name)
    return ckpt


def _config_dict(cfg: TrainConfig) -> dict:
    d = asdict(cfg)
    d["ppo"]["net_arch"] = list(cfg.ppo.net_arch)
    return d


def config_from_dict(d: dict) -> TrainConfig:
    """Inverse of the JSON form written in config.json / run.json."""
    d = dict(d)
    bc = BCConfig(**d.pop("bc", {}))
    ppo = dict(d.pop("ppo", {}))
    if "net_arch" in ppo:
        ppo["net_arch"] = tuple(ppo["net_arch"])
    opts = _tuples(d.pop("env_options", {}) or {})
    variants = tuple(_tuples(v) for v in d.pop("env_variants", ()) or ())
    return TrainConfig(**d, env_options=opts, env_variants=variants, ppo=PPOConfig(**ppo), bc=bc)


def _tuples(opts: dict) -> dict:
    """Env options read back from JSON: the tuple-valued ones as tuples again."""
    return {k: tuple(v) if k == "stiffness_range" and isinstance(v, list) else v for k, v in opts.items()}


class _Callbacks:
    """Builds the SB3 callback: episode curve CSV, periodic checkpoints."""

    @staticmethod
    def make(cfg: TrainConfig, run_dir: Path, venv):
        from stable_baselines3.common.callbacks import BaseCallback

        class Curves(BaseCallback):
            def _on_training_start(self) -> None:
                path = run_dir / "curves.csv"
                new = not path.exists()
                self._fh = open(path, "a", newline="")
                self._w = csv.writer(self._fh)
                if new:
                    self._w.writerow(["timesteps", "episode_reward", "episode_length", "success", "force_mean_n"])
                self._next_ckpt = (self.model.num_timesteps // cfg.checkpoint_every + 1) * cfg.checkpoint_every

            def _on_step(self) -> bool:
                for info in self.locals.get("infos", []):
                    ep = info.get("episode")
                    if ep is not None:
                        self._w.writerow([self.model.num_timesteps, round(float(ep["r"]), 4), int(ep["l"]),
                                          int(info.get("episode_success", 0)), round(float(info.get("episode_force_mean", 0.0)), 3)])
                        self.logger.record_mean("rollout/force_mean_n", float(info.get("episode_force_mean", 0.0)))
                if self.model.num_timesteps >= self._next_ckpt:
                    self._fh.flush()
                    save_checkpoint(self.model, venv, cfg, run_dir)
                    self._next_ckpt += cfg.checkpoint_every
                return True

            def _on_training_end(self) -> None:
                self._fh.close()

        return Curves()


def _warm_start(model, venv, cfg: TrainConfig, progress: bool) -> None:
    """Behaviour cloning + DAgger from the privileged controller before PPO (sonobot.agents.bc),
    on the training envs themselves (so the observation normalization sees the same data)."""
    summary = warm_start(model, venv, cfg.bc, FORCE_SCALE, cfg.seed + 100_000, progress, warm_state(Path(cfg.run_dir)))
    Path(cfg.run_dir, "bc.json").write_text(json.dumps({**summary, **asdict(cfg.bc)}, indent=2))


def warm_state(run_dir: Path) -> WarmStartState:
    """Where a run keeps its warm start's progress until the warm-started policy is saved."""
    return WarmStartState(run_dir / "warm_start")


def _resume_view(cfg: TrainConfig) -> dict:
    """What must match for a resume: the config without the step budget, the SR checkpoint
    as a resolved path (the same file named relatively or absolutely is the same run)."""
    d = _config_dict(cfg) | {"steps": 0}
    if d.get("sr_checkpoint"):
        d["sr_checkpoint"] = str(Path(d["sr_checkpoint"]).resolve())
    return d


def latest_checkpoint(run_dir: Path) -> Path | None:
    """The newest checkpoint folder of a run, or None."""
    marker = run_dir / "checkpoints" / "latest"
    if not marker.exists():
        return None
    path = run_dir / "checkpoints" / marker.read_text().strip()
    return path if path.exists() else None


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
    return latest_checkpoint(Path(run_dir)) is not None or warm_state(Path(run_dir)).exists()


def train(cfg: TrainConfig, resume: bool = False, progress: bool = True) -> Path:
    """Train (or resume) a run; returns the final checkpoint folder."""
    import torch
    from stable_baselines3 import PPO

    # one thread: the env processes need the cores; a 3x256 MLP update gains nothing from more
    # (measured 77 steps/s with torch's default 2 threads against the env workers)
    torch.set_num_threads(1)
    from stable_baselines3.common.logger import configure

    run_dir = Path(cfg.run_dir)
    ckpt = latest_checkpoint(run_dir) if resume else None
    warm = warm_state(run_dir).exists()  # a warm start stopped before its policy was saved
    if resume and ckpt is None and not warm:
        raise ValueError(f"--resume: no checkpoint in {run_dir / 'checkpoints'} and no warm start in progress in {run_dir / 'warm_start'}")
    if not resume and ((run_dir / "checkpoints").exists() or warm):
        raise ValueError(f"{run_dir} already holds a run; use --resume to continue it or another --run-dir")
    init = _init_policy(cfg) if cfg.init_from and ckpt is None else None  # a checkpoint holds what it brought
    sr_source = cfg.sr_checkpoint or (init.sr_path if init else None)
    run_dir.mkdir(parents=True, exist_ok=True)
    if resume:
        saved = config_from_dict(json.loads((run_dir / "config.json").read_text()))
        ours, theirs = _resume_view(cfg), _resume_view(saved)
        if ours != theirs:
            differ = sorted(k for k in ours if ours[k] != theirs.get(k))
            raise ValueError(f"--resume: the options differ from the run's config.json in {run_dir} (only --steps may change): {differ}")
    else:
        if needs_sr(cfg.pipeline):
            from sonobot.representation.checkpoint import load_sr_checkpoint

            load_sr_checkpoint(sr_source, image_size=int(cfg.env_options.get("image_size", 128)))  # refuse a bad one now
            shutil.copy2(sr_source, run_dir / "sr.pt")
        (run_dir / "config.json").write_text(json.dumps(_config_dict(cfg), indent=2))
    sr_path = str(run_dir / "sr.pt") if needs_sr(cfg.pipeline) else None
    start = ckpt or (init.path if init else None)  # where the normalization (and, below, the weights) come from
    venv = _normalize(_vec_env(cfg, sr_path, cfg.envs, cfg.seed), cfg, start / "vecnormalize.pkl" if start else None)
    p = cfg.ppo
    if ckpt is not None:
        model = PPO.load(ckpt / "model.zip", env=venv, device="cpu")
    else:
        policy = "CnnPolicy" if cfg.pipeline == "p1" else "MlpPolicy"
        kwargs = {"net_arch": {"pi": list(p.net_arch), "vf": list(p.net_arch)}, "log_std_init": p.log_std_init}
        model = PPO(policy, venv, n_steps=p.n_steps, batch_size=p.batch_size, n_epochs=p.n_epochs, learning_rate=p.learning_rate,
                    gamma=p.gamma, gae_lambda=p.gae_lambda, clip_range=p.clip_range, ent_coef=p.ent_coef, vf_coef=p.vf_coef,
                    target_kl=p.target_kl,
                    policy_kwargs=kwargs, seed=cfg.seed, device="cpu", verbose=0)
        if init is not None:
            model.set_parameters(str(init.path / "model.zip"), exact_match=True, device="cpu")
        if cfg.bc.active:
            _warm_start(model, venv, cfg, progress)
            save_checkpoint(model, venv, cfg, run_dir)  # step_0: the warm-started policy before PPO
            warm_state(run_dir).remove()  # step_0 holds it now; the rounds' data can be large
    model.set_logger(configure(str(run_dir), ["csv", "tensorboard"]))
    remaining = cfg.steps - model.num_timesteps
    t0 = time.perf_counter()
    if remaining > 0:
        model.learn(remaining, callback=_Callbacks.make(cfg, run_dir, venv), reset_num_timesteps=False, progress_bar=progress)
    final = save_checkpoint(model, venv, cfg, run_dir)
    with open(run_dir / "wall_time.csv", "a") as fh:
        fh.write(f"{model.num_timesteps},{time.perf_counter() - t0:.1f}\n")
    venv.close()
    return final


def add_arguments(parser) -> None:
    parser.add_argument("--pipeline", choices=sorted(PIPELINES), default="ours")
    parser.add_argument("--action-mode", choices=("force", "position"), default="force")
    parser.add_argument("--steps", type=int, default=1_000_000, help="total environment steps")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--envs", type=int, default=2, help="environment processes")
    parser.add_argument("--run-dir", required=True)
    parser.add_argument("--sr", default=None, metavar="CKPT", help="state-representation checkpoint (ours, p2, p3; with --init-from: its own)")
    parser.add_argument("--init-from", default=None, metavar="NAME|FOLDER",
                        help="start from this checkpoint's (or shipped policy's) weights and normalization: fine-tuning")
    parser.add_argument("--checkpoint-every", type=int, default=50_000)
    parser.add_argument("--resume", action="store_true", help="continue the run in --run-dir from its last checkpoint")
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
    return opts


def run(args) -> int:
    run_dir = Path(args.run_dir)
    if args.resume and (run_dir / "config.json").exists():
        saved = config_from_dict(json.loads((run_dir / "config.json").read_text()))
        cfg = replace(saved, steps=args.steps)
    else:
        cfg = TrainConfig(pipeline=args.pipeline, action_mode=args.action_mode, steps=args.steps, seed=args.seed, envs=args.envs,
                          run_dir=args.run_dir, sr_checkpoint=args.sr, checkpoint_every=args.checkpoint_every,
                          env_options=env_options_from_args(args),
                          env_variants=tuple(parse_env_variant(v) for v in args.env_variant or ()),
                          ppo=ppo_config_from_args(args),
                          bc=BCConfig(episodes=args.bc_episodes, dagger_rounds=args.dagger_rounds,
                                       dagger_episodes=args.dagger_episodes, epochs=args.bc_epochs, learning_rate=args.bc_learning_rate,
                                       **expert_options_from_args(args)),
                          history=args.history, init_from=args.init_from)
    if args.engine == "rllib":
        from sonobot.agents.rllib import run as run_rllib

        final = run_rllib(args, cfg)
    else:
        final = train(cfg, resume=args.resume)
    print(f"trained {cfg.pipeline} ({cfg.action_mode}) to {final}")
    return 0


__all__ = ["PPOConfig", "TrainConfig", "train", "latest_checkpoint", "can_resume"]
