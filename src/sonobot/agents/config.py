"""The configuration of a training run and its JSON form (``config.json``, a checkpoint's
``run.json``): what :mod:`sonobot.agents.train` writes and :mod:`sonobot.agents.policy`
reads, so neither imports the other for it."""

from __future__ import annotations

import math
import re
from dataclasses import asdict, dataclass, field

from sonobot.agents.bc import BCConfig
from sonobot.agents.pipelines import PIPELINES, check_history, needs_sr, needs_us
from sonobot.env.task import RewardConfig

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
    max_grad_norm: float = 0.5
    """Largest gradient norm of an update (SB3's clipping)."""
    asymmetric_critic: bool = False
    """The value net also sees privileged simulator state during training (the true target, the
    phantom pose, noise-free contact; sonobot.agents.asymmetric); the actor never does, and a
    checkpoint acts without it."""
    critic_warmup_steps: int = 0
    """PPO environment steps at the start of the run in which only the critic learns (the actor
    frozen): a fresh critic's advantages are noise that would push a warm-started actor around."""
    norm_reward: bool = True
    """Scale rewards by a running estimate of the return's std (SB3 VecNormalize)."""
    init_log_std: float | None = None
    """Log std (per action axis, actions in [-1, 1]) that replaces an --init-from policy's: the
    exploration a fine-tune starts with (None: the policy's own)."""
    freeze_obs_norm: bool = False
    """Keep the observation normalization the run starts from (its --init-from's) instead of
    updating it: the warm-started actor keeps the inputs it was fitted on."""
    anchor_coef: float = 0.0
    """Weight of the demonstration anchor (sonobot.agents.asymmetric.DemonstrationAnchor): after PPO's
    update on each rollout, the actor's mean action on the rollout's states is fitted to the privileged
    controller's labels of those states (the warm start's labeller, TrainConfig.bc's expert settings; MSE of
    actions scaled to [-1, 1], times this weight, with PPO's optimizer): PPO improves what the reward pays and
    the labels hold the rest, as demonstration-augmented policy gradient does (Rajeswaran et al. 2018).
    Needs asymmetric_critic (the labels travel in the training observation beside the critic's part). 0: off."""
    anchor_epochs: int = 1
    """Passes over the rollout's states (in minibatches of batch_size) of each anchor fit."""

    def __post_init__(self) -> None:
        for name in ("n_steps", "batch_size", "n_epochs"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"PPOConfig.{name} must be an integer >= 1, got {v!r}")
        for name, lo, hi, lo_open in (("learning_rate", 0.0, 1.0, True), ("gamma", 0.0, 1.0, True), ("gae_lambda", 0.0, 1.0, False),
                                      ("clip_range", 0.0, 10.0, True), ("ent_coef", 0.0, 10.0, False), ("vf_coef", 0.0, 10.0, False),
                                      ("log_std_init", -20.0, 5.0, False)):
            _check_number(f"PPOConfig.{name}", getattr(self, name), lo, hi, lo_open)
        _check_number("PPOConfig.max_grad_norm", self.max_grad_norm, 0.0, 1e6, True)
        for name, lo in (("critic_warmup_steps", 0), ("anchor_epochs", 1)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise ValueError(f"PPOConfig.{name} must be an integer >= {lo}, got {v!r}")
        _check_number("PPOConfig.anchor_coef", self.anchor_coef, 0.0, 1e4, False)
        if self.anchor_coef and not self.asymmetric_critic:
            raise ValueError("PPOConfig.anchor_coef needs asymmetric_critic: the privileged controller's labels travel in the "
                             "training observation beside the critic's privileged part")
        for name in ("asymmetric_critic", "norm_reward", "freeze_obs_norm"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"PPOConfig.{name} must be true or false, got {getattr(self, name)!r}")
        if self.target_kl is not None:
            _check_number("PPOConfig.target_kl", self.target_kl, 0.0, 10.0, True)
        if self.init_log_std is not None:
            _check_number("PPOConfig.init_log_std", self.init_log_std, -20.0, 5.0, False)
        arch = self.net_arch
        if not (isinstance(arch, tuple) and arch and all(isinstance(n, int) and not isinstance(n, bool) and 1 <= n <= 65536 for n in arch)):
            raise ValueError(f"PPOConfig.net_arch must be a non-empty tuple of layer widths (integers >= 1), got {arch!r}")


def _check_number(name: str, v, lo: float, hi: float, lo_open: bool) -> None:
    """ValueError naming `name` unless `v` is a finite real number in (lo, hi] (`lo_open`) or [lo, hi]."""
    ok = not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v) and (lo < v if lo_open else lo <= v) and v <= hi
    if not ok:
        raise ValueError(f"{name} must be a finite number in {'(' if lo_open else '['}{lo}, {hi}], got {v!r}")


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
    """Environments stepped together (with envs_per_worker 1, one process each: SubprocVecEnv)."""
    envs_per_worker: int = 1
    """Environments per worker process (:func:`sonobot.agents.vecenv.make_vec_env`): 1 is SB3's
    SubprocVecEnv, one process per env; more group them (``ours`` without history then encodes
    a group's frames in one batch), and ``envs_per_worker >= envs`` runs them all in this process."""
    device: str = "cpu"
    """Torch device of PPO's policy and updates: "cpu" (the default: a 3x256 MLP on 256 numbers gains
    little from a GPU) or "cuda" / "cuda:N" where torch sees a CUDA device (refused otherwise). The
    envs and their SR encoding stay on the CPU; checkpoints load on the CPU for evaluation."""
    run_dir: str = "runs/ours"
    """Output folder."""
    sr_checkpoint: str | None = None
    """SR checkpoint (from `sonobot train-sr`); required for ours, p2, p3, us."""
    us_encoder: str | None = None
    """US image encoder checkpoint (from `sonobot train-us`); required for pipeline us (with
    --init-from: that policy's own)."""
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
    and it brings its SR model (None: a fresh policy). With ppo.asymmetric_critic, a checkpoint of a
    plain actor-critic brings its actor only (the critic, which reads more, starts fresh)."""
    reward: RewardConfig = field(default_factory=RewardConfig)
    """The training envs' reward weights (paper Eq. 6-9 and the safety penalty; evaluation
    measures success and efficiency, not reward)."""
    success_bonus: float = 0.0
    """Added once to the reward of the step an episode first succeeds (sonobot.agents.shaping)."""
    end_on_success: bool = False
    """End the training episodes at their first success (evaluation always does); False: they run to
    the time limit and R_lesion and R_maintain pay for holding the image."""

    def __post_init__(self) -> None:
        if self.pipeline not in PIPELINES:
            raise ValueError(f"pipeline must be one of {sorted(PIPELINES)}, got {self.pipeline!r}")
        if self.action_mode not in ("force", "position"):
            raise ValueError(f"action_mode must be 'force' or 'position', got {self.action_mode!r}")
        for name, lo in (("steps", 0 if self.bc.active else 1), ("envs", 1), ("envs_per_worker", 1), ("checkpoint_every", 1), ("seed", 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int):
                raise ValueError(f"TrainConfig.{name} must be an integer, got {v!r}")
            if v < lo:
                raise ValueError(f"{name} must be >= {lo}, got {getattr(self, name)!r}")
        if not isinstance(self.device, str) or not re.fullmatch(r"cpu|cuda(:\d+)?", self.device):
            raise ValueError(f"device must be 'cpu', 'cuda' or 'cuda:N', got {self.device!r}")
        if needs_sr(self.pipeline) and not self.sr_checkpoint and not self.init_from:
            raise ValueError(f"pipeline {self.pipeline!r} needs --sr CKPT (a state-representation checkpoint)")
        if needs_us(self.pipeline) and not self.us_encoder and not self.init_from:
            raise ValueError(f"pipeline {self.pipeline!r} needs --us-encoder CKPT (a US image encoder from `sonobot train-us`)")
        check_env_variants(self.env_variants, self.env_options)
        check_history(self.pipeline, self.history)
        if self.bc.dagger_rounds and not self.bc.episodes and not self.init_from:
            raise ValueError("DAgger rounds without demonstrations (--bc-episodes 0) need --init-from: "
                             "a trained policy to drive the first round")
        _check_number("TrainConfig.success_bonus", self.success_bonus, 0.0, 1e4, False)
        if not isinstance(self.reward, RewardConfig):
            raise ValueError(f"TrainConfig.reward must be a RewardConfig, got {type(self.reward).__name__}")
        if not isinstance(self.end_on_success, bool):
            raise ValueError(f"TrainConfig.end_on_success must be true or false, got {self.end_on_success!r}")
        if self.ppo.asymmetric_critic and self.bc.active:
            raise ValueError("ppo.asymmetric_critic with a behaviour-cloning warm start in the same run is not supported: "
                             "make the warm start in a run of its own and start from it with --init-from")
        if self.ppo.asymmetric_critic and self.pipeline == "p1":
            raise ValueError("ppo.asymmetric_critic needs a vector observation: pipeline 'p1' (raw image) has none")
        if self.bc.active and self.action_mode != "force":
            raise ValueError("the behaviour-cloning warm start imitates the F2D privileged controller: it needs action_mode 'force'")

    def env_kwargs(self, rank: int = 0) -> dict:
        """Env options of env `rank` (its variant on top of env_options), with the action mode."""
        variant = self.env_variants[rank % len(self.env_variants)] if self.env_variants else {}
        return dict(self.env_options, **variant, action_mode=self.action_mode)

    def training_env_kwargs(self, rank: int = 0) -> dict:
        """Env options of training env `rank`: :meth:`env_kwargs` with the run's reward and episode end."""
        return dict(self.env_kwargs(rank), reward=self.reward, terminate_on_success=self.end_on_success)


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


def config_dict(cfg: TrainConfig) -> dict:
    d = asdict(cfg)  # the reward (a dataclass) as its dict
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
    reward = RewardConfig(**d.pop("reward", {}))  # an older run.json has none: the default reward
    return TrainConfig(**d, env_options=opts, env_variants=variants, ppo=PPOConfig(**ppo), bc=bc, reward=reward)


def _tuples(opts: dict) -> dict:
    """Env options read back from JSON: the tuple-valued ones as tuples again."""
    return {k: tuple(v) if k == "stiffness_range" and isinstance(v, list) else v for k, v in opts.items()}
