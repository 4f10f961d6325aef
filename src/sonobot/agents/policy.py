"""Load a trained policy checkpoint (from ``sonobot train``) and act with it.

A checkpoint folder holds ``model.zip`` (SB3 PPO), ``vecnormalize.pkl`` (observation
normalization), ``run.json`` (pipeline, env options, action scaling, format) and, for the
SR pipelines, ``sr.pt``. An ensemble folder (``sonobot ensemble``) holds ``ensemble.json``,
one such folder per member and the members' shared ``sr.pt``; it acts with the mean of its
members' actions. A folder holds the policy only: what finishes its command at test time is
an assist (:mod:`sonobot.env.assists`), never part of a checkpoint, and a folder that still
holds a ``sweep.json`` from an earlier version is refused. Anything missing, corrupt or
mismatched is refused with a ValueError that names the file.
"""

from __future__ import annotations

import json
import pickle
import zipfile
from pathlib import Path

import numpy as np

from sonobot.agents.pipelines import make_env, needs_sr, needs_us
from sonobot.agents.config import RUN_FORMAT, config_from_dict

PRETRAINED_DIR = Path(__file__).resolve().parent.parent / "pretrained"
"""The shipped policy's checkpoint folder inside the package."""


def _read_json(path: Path, what: str):
    """The JSON in `path`; ValueError naming `what` (its folder) and the file if it is missing or corrupt."""
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"{what} {path.parent}: {path.name} is missing") from None
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"{what} {path} is corrupt: {exc}") from None


class TrainedPolicy:
    """``act(obs, info) -> action`` of a checkpoint, on env stacks built by :meth:`make_env`."""

    def __init__(self, path: str | Path, sr_path: str | Path | None = None) -> None:
        """`sr_path`: the SR model to use instead of the folder's own sr.pt (an ensemble's members share one)."""
        path = Path(path)
        if not path.is_dir():
            raise ValueError(f"policy checkpoint {path} is not a folder (expected model.zip, vecnormalize.pkl, run.json)")
        meta_path = path / "run.json"
        meta = _read_json(meta_path, "policy checkpoint")
        fmt = meta.get("format") if isinstance(meta, dict) else None
        if fmt != RUN_FORMAT or "config" not in meta:
            raise ValueError(f"policy checkpoint {meta_path}: format {fmt!r} is not {RUN_FORMAT} (made by another sonobot version?)")
        self.path = path
        self.config = config_from_dict(meta["config"])
        self.sr_path = str(sr_path or path / "sr.pt") if needs_sr(self.config.pipeline) else None
        if self.sr_path and not Path(self.sr_path).exists():
            raise ValueError(f"policy checkpoint {path}: {self.sr_path} is missing (pipeline {self.config.pipeline} needs it)")
        self.us_path = str(path / "us.pt") if needs_us(self.config.pipeline) else None
        if self.us_path and not Path(self.us_path).exists():
            raise ValueError(f"policy checkpoint {path}: {self.us_path} is missing (pipeline {self.config.pipeline} needs its US encoder)")
        self._load_model(path / "model.zip")
        self._load_normalization(path / "vecnormalize.pkl")
        refuse_sweep(path)

    def _load_model(self, model_path: Path) -> None:
        from stable_baselines3 import PPO

        if not model_path.exists():
            raise ValueError(f"policy checkpoint {self.path}: {model_path.name} is missing")
        try:
            self.model = PPO.load(model_path, device="cpu")
        except (zipfile.BadZipFile, KeyError, ValueError, RuntimeError, EOFError, pickle.UnpicklingError) as exc:
            raise ValueError(f"policy checkpoint {model_path} is corrupt or not an SB3 PPO model: {exc}") from None

    def _load_normalization(self, norm_path: Path) -> None:
        if not norm_path.exists():
            raise ValueError(f"policy checkpoint {self.path}: {norm_path.name} is missing")
        try:
            with open(norm_path, "rb") as fh:
                norm = pickle.load(fh)
        except (pickle.UnpicklingError, EOFError, AttributeError, ModuleNotFoundError) as exc:
            raise ValueError(f"policy checkpoint {norm_path} is corrupt: {exc}") from None
        self.norm_obs = bool(norm.norm_obs)
        # read from the instance: an unpickled VecNormalize has no venv, and its attribute
        # lookup recurses where the attribute is missing (no obs_rms without norm_obs: p1)
        self.obs_rms = vars(norm).get("obs_rms")
        if isinstance(self.obs_rms, dict):  # an asymmetric critic's training observation: the actor's part is what it reads
            from sonobot.agents.asymmetric import ACTOR_KEY

            self.obs_rms = self.obs_rms[ACTOR_KEY]
        self.clip_obs = float(norm.clip_obs)
        self.epsilon = float(norm.epsilon)

    def make_env(self, render_mode: str | None = None, **overrides):
        """The policy's env stack, with env options overridden (e.g. phantom, motion).

        Sets torch to one thread: observations are encoded one frame per step, where more
        threads only contend (measured 4 ms against 100 ms per frame with 2 threads)."""
        import torch

        torch.set_num_threads(1)
        options = dict(self.config.env_kwargs(), **overrides)
        env = make_env(self.config.pipeline, options, self.sr_path, render_mode=render_mode, history=self.config.history,
                       us_encoder=self.us_path)
        from sonobot.agents.asymmetric import actor_space

        expected = actor_space(self.model).shape  # an asymmetric critic's privileged part is training's alone
        if _as_model_sees(env.observation_space).shape != expected:
            env.close()
            raise ValueError(f"policy checkpoint {self.path} expects observations of shape {expected}, "
                             f"the env gives {env.observation_space.shape} (image_size or pipeline mismatch)")
        return env

    def act(self, obs, info=None) -> np.ndarray:
        """Deterministic action (in the env stack's [-1, 1] scaling) for `obs`; `info` is not read."""
        return self.predict(obs)

    def predict(self, obs) -> np.ndarray:
        """The model's deterministic action for `obs` (the actor's alone where the critic was asymmetric)."""
        from sonobot.agents.asymmetric import predict_actor

        if self.norm_obs:
            obs = np.clip((obs - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + self.epsilon), -self.clip_obs, self.clip_obs).astype(np.float32)
        return predict_actor(self.model, obs)


def check_acts_by_force(action_mode: str, what: str) -> None:
    """ValueError starting with `what` (what needs it) unless a policy's `action_mode` is force
    (F2D): the assists (:mod:`sonobot.env.assists`) set forces."""
    if action_mode != "force":
        raise ValueError(f"{what}, but the policy's action mode is {action_mode!r}, not 'force'")


SWEEP_FILE = "sweep.json"
"""What an earlier version kept a policy folder's sweep in."""


def refuse_sweep(path: Path) -> None:
    """ValueError naming the file if the policy folder `path` holds a sweep.json: a checkpoint
    holds the policy only, and the sweep is an assist (:mod:`sonobot.env.assists.sweep`)."""
    file = path / SWEEP_FILE
    if file.exists():
        try:
            settings = {k: v for k, v in json.loads(file.read_text()).items() if k != "format"}
        except (OSError, ValueError, AttributeError):
            settings = "its settings"
        raise ValueError(f"policy folder {path} holds {file.name}: a policy folder holds the policy only; remove the file and "
                         f"give the sweep as an assist instead: --sweep --sweep-settings '{json.dumps(settings)}'")


ENSEMBLE_FILE = "ensemble.json"
ENSEMBLE_FORMAT = 1


def policy_digest(policy) -> str:
    """SHA-1 of the files a loaded policy was read from: the files in its folder and, for an
    ensemble, in each member's (READMEs left out). A policy retrained or replaced at the same
    path, such as a shipped one, gets another digest, so results cached by policy stay apart."""
    import hashlib

    digest = hashlib.sha1()
    for folder in (policy.path, *(m.path for m in getattr(policy, "members", ()))):
        for file in sorted(Path(folder).iterdir()):
            if file.is_file() and file.suffix != ".md":
                digest.update(file.name.encode() + b"\0" + file.read_bytes())
    return digest.hexdigest()


class EnsemblePolicy:
    """Acts with the mean of its members' deterministic actions (each member normalizes the
    observation its own way); its envs are those of its first member. The members are
    checkpoints of one pipeline, action mode and history reading one SR model, so that they
    see the same observation. Averaging policies fitted on different data lowers the variance
    of where they send the probe (session 12, docs/results.md)."""

    def __init__(self, path: str | Path) -> None:
        path = Path(path)
        spec_path = path / ENSEMBLE_FILE
        spec = _read_json(spec_path, "policy ensemble")
        members = spec.get("members") if isinstance(spec, dict) else None
        if not isinstance(spec, dict) or spec.get("format") != ENSEMBLE_FORMAT or not isinstance(members, list) or len(members) < 2 \
                or not all(isinstance(m, str) and m and "/" not in m and m not in (".", "..") for m in members):
            raise ValueError(f"policy ensemble {spec_path}: want format {ENSEMBLE_FORMAT} and 'members', a list of at least "
                             f"two subfolder names, got {spec!r}")
        sr = path / "sr.pt"
        self.path = path
        self.members = [TrainedPolicy(path / m, sr_path=sr if sr.exists() else None) for m in members]
        check_members_fit(self.members)
        self.config = self.members[0].config
        self.sr_path = self.members[0].sr_path
        refuse_sweep(path)

    def make_env(self, render_mode: str | None = None, **overrides):
        """The first member's env stack (see TrainedPolicy.make_env)."""
        return self.members[0].make_env(render_mode=render_mode, **overrides)

    def act(self, obs, info=None) -> np.ndarray:
        """The mean of the members' deterministic actions; `info` is not read."""
        return np.mean([m.predict(obs) for m in self.members], axis=0).astype(np.float32)


def same_file(a: str | Path | None, b: str | Path | None) -> bool:
    """Whether `a` and `b` name one file or two with the same bytes (None only equals None);
    an ensemble's members share one SR model, so its loads read no bytes."""
    if a is None or b is None:
        return a is b
    return Path(a).resolve() == Path(b).resolve() or Path(a).read_bytes() == Path(b).read_bytes()


def check_members_fit(members: list[TrainedPolicy]) -> None:
    """ValueError naming the member and what differs unless every member sees the observation
    the first one sees (pipeline, action mode, history, observation shape, SR model)."""
    first = members[0]

    def view(m: TrainedPolicy) -> dict:
        return {"pipeline": m.config.pipeline, "action mode": m.config.action_mode, "history": m.config.history,
                "observation shape": m.model.observation_space.shape}

    ours = view(first)
    for m in members[1:]:
        theirs = view(m)
        differ = [k for k in ours if ours[k] != theirs[k]] + ([] if same_file(first.sr_path, m.sr_path) else ["SR model"])
        if differ:
            raise ValueError(f"ensemble member {m.path} does not fit {first.path}: its {', '.join(differ)} differ")


def write_ensemble(out: str | Path, members: list[str | Path]) -> Path:
    """Write the ensemble folder `out` of the checkpoints (or shipped policy names) `members`:
    each member's model, normalization and run.json in member_K/, their one SR model beside.
    An ensemble among `members` adds its own members (so a shipped ensemble can be extended).
    Refuses a folder that exists, and members that do not fit, before writing anything."""
    import shutil

    out = Path(out)
    if out.exists():
        raise ValueError(f"ensemble folder {out} exists already: give a new one")
    policies = [q for p in map(policy_or_shipped, members) for q in (p.members if isinstance(p, EnsemblePolicy) else [p])]
    if len(policies) < 2:
        raise ValueError(f"an ensemble needs at least two members, got {len(policies)}")
    check_members_fit(policies)
    names = [f"member_{k}" for k in range(len(policies))]
    tmp = out.with_name(out.name + ".partial")
    shutil.rmtree(tmp, ignore_errors=True)
    for name, policy in zip(names, policies):
        (tmp / name).mkdir(parents=True)
        for f in ("model.zip", "vecnormalize.pkl", "run.json"):
            shutil.copy2(policy.path / f, tmp / name / f)
    if policies[0].sr_path:
        shutil.copy2(policies[0].sr_path, tmp / "sr.pt")
    (tmp / ENSEMBLE_FILE).write_text(json.dumps({"format": ENSEMBLE_FORMAT, "members": names,
                                                 "made_from": [str(m) for m in members]}, indent=2))
    tmp.rename(out)
    return out


def load_policy(path: str | Path) -> TrainedPolicy | EnsemblePolicy:
    """The checkpoint or ensemble folder `path`."""
    return EnsemblePolicy(path) if (Path(path) / ENSEMBLE_FILE).exists() else TrainedPolicy(path)


def _as_model_sees(space):
    """`space` as SB3 stores it in the model: an HWC image space channel first (its predict
    transposes the env's images), any other space unchanged."""
    from stable_baselines3.common.preprocessing import is_image_space, is_image_space_channels_first
    from stable_baselines3.common.vec_env import VecTransposeImage

    if is_image_space(space) and not is_image_space_channels_first(space):
        return VecTransposeImage.transpose_space(space)
    return space


SHIPPED_POLICIES: dict[str, Path] = {"us_ppo": PRETRAINED_DIR / "us_ppo", "general": PRETRAINED_DIR / "general",
                                     "phantom1": PRETRAINED_DIR}
"""The policies shipped in the package, by the name ``--policy`` takes: "us_ppo" (the default:
the us pipeline, which observes the SR state, a learned encoding of the US image and the measured
force, warm-started by imitation and fine-tuned by 204,800 PPO steps), "general" (an imitation
warm start on the SR state alone: phantoms 1-3 and the spine, static and moving, with camera
occlusions; 0 PPO steps) and "phantom1" (an imitation warm start on phantom 1, static; its folder
holds the SR model trained with the paper's two losses that PPO from scratch starts from). Their
READMEs say how each was made."""

DEFAULT_POLICY = "us_ppo"
"""The shipped policy the commands use when no ``--policy`` is given."""

POLICY_HELP = "checkpoint or ensemble folder, or the name of a shipped policy: " + ", ".join(
    f"{name} (the default)" if name == DEFAULT_POLICY else name for name in SHIPPED_POLICIES)
"""The help of the commands' ``--policy`` (None: the default shipped policy, see policy_or_shipped)."""


def policy_label(policy: str | None, default: str | None = None) -> str:
    """How results name the policy a command ran: `policy` as given, or (None) the default shipped one,
    marked so: `default`, the one a result recorded, or else DEFAULT_POLICY."""
    return policy or f"{default or DEFAULT_POLICY} (the default)"


def names_shipped_policy(path) -> bool:
    """Whether `path` (as given on the command line) is the name of a shipped policy rather than a folder."""
    return isinstance(path, str) and path in SHIPPED_POLICIES and not Path(path).exists()


def policy_or_shipped(path: str | Path | None) -> TrainedPolicy | EnsemblePolicy:
    """The checkpoint folder `path`, the shipped policy a name of SHIPPED_POLICIES names, or
    the default shipped policy when `path` is None (ValueError if it does not ship)."""
    if isinstance(path, str) and path in SHIPPED_POLICIES:
        if not names_shipped_policy(path):
            raise ValueError(f"--policy {path!r} is both a folder here and the name of a shipped policy: "
                             f"pass ./{path} for the folder")
        policy = load_shipped_policy(path)
        if policy is None:
            raise ValueError(f"this installation does not ship the policy {path!r} ({SHIPPED_POLICIES[path]} has no run.json or {ENSEMBLE_FILE})")
        return policy
    if path:
        return load_policy(path)
    policy = load_shipped_policy()
    if policy is None:
        raise ValueError("no --policy given and this installation ships no trained policy")
    return policy


def load_shipped_policy(name: str = DEFAULT_POLICY) -> TrainedPolicy | EnsemblePolicy | None:
    """The shipped policy `name` (a key of SHIPPED_POLICIES), or None if this installation lacks it."""
    if name not in SHIPPED_POLICIES:
        raise ValueError(f"no shipped policy is called {name!r}; shipped: {', '.join(SHIPPED_POLICIES)}")
    folder = SHIPPED_POLICIES[name]
    if not ((folder / "run.json").exists() or (folder / ENSEMBLE_FILE).exists()):
        return None
    return load_policy(folder)
