"""``sonobot real finetune``: PPO continued from a sim-trained policy on real episodes (Section III-A:
the paper pretrained 2M steps in simulation, then trained 100 episodes on the robot).

:class:`RealScanEnv` is a Gymnasium env over a :class:`~sonobot.real.robot.Robot`: ``reset``
moves the TCP back to the start pose (:func:`~sonobot.real.loop.move_to`), zeroes the
force reading there and opens a recorded :class:`~sonobot.real.loop.Session`; ``step``
applies the action for one agent period. Its observation is the camera frame in the sim
env's format; its reward is the paper's Eq. 7-9 from what the robot measures: R_US while
the US frame shows an image and the probe presses (normal force > ``CONTACT_FORCE_N``),
R_lesion from the frame's MI with the template, R_maintain; no distance term (the target's
position is unknown on the robot). Episodes end by time (truncated).

It sits at the bottom of the policy's own env stack (:func:`~sonobot.real.policy.policy_stack`),
under the policy's normalization (``vecnormalize.pkl``), and SB3's PPO continues from the
policy's weights with one rollout per episode, so the update runs between episodes with the
arm at rest. After every update the run is checkpointed in the layout of ``sonobot train``
(``RUN_DIR/checkpoints/step_N``, loadable by ``sonobot real run --policy``); ``--resume``
continues from the latest, so the run resumes after any stop (a protective stop, a lost
connection, Ctrl-C): the episode in progress is lost, never the ones before it.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import replace
from pathlib import Path

import gymnasium as gym
import numpy as np

from sonobot.env.task import RewardConfig, reward_terms
from sonobot.real.control import LoopConfig
from sonobot.real.loop import FrameMissing, Session, move_to
from sonobot.real.policy import CONTACT_FORCE_N, StackInfo, policy_stack, sim_observation, us_coupled_columns
from sonobot.real.robot import Robot, RobotError


class RealScanEnv(gym.Env):
    """Episodes on a robot as a Gymnasium env (see the module docstring).

    Args:
        robot: connected; the start pose must be free space.
        config: the loop (its agent rate is the env's step rate).
        info: the policy's sim env (observation format, image size).
        observation_space, action_space: the sim env's.
        start: TCP start position (m, world frame).
        episode_seconds: episode length (s of robot time).
        recordings: folder of the episodes' recordings (``episode_NNNN.h5``).
        camera, us, matcher: the frame sources and the US template matcher.
        reward: the reward weights (the distance weight is unused).
        first_episode: index of the first episode (a resumed run goes on counting).
    """

    metadata = {"render_modes": []}

    def __init__(self, robot: Robot, config: LoopConfig, info: StackInfo, observation_space, action_space, *, start: np.ndarray,
                 episode_seconds: float, recordings: Path, camera, us, matcher, reward: RewardConfig | None = None,
                 first_episode: int = 0) -> None:
        self.robot, self.config, self.info = robot, config, info
        self.observation_space, self.action_space = observation_space, action_space
        self.start, self.episode_seconds = np.asarray(start, dtype=float), float(episode_seconds)
        self.recordings = Path(recordings)
        self.camera, self.us, self.matcher = camera, us, matcher
        self.reward_config = reward or RewardConfig()
        self.episode = first_episode
        self.session: Session | None = None
        self._obs = None
        self._us_sum = 0.0

    def _observe(self):
        obs = self.session.observe()
        if obs is not None:
            self._obs = obs
        return obs

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if self.session is not None:
            self.session.end()
        from sonobot.real.recording import Recorder, free_path

        move_to(self.robot, self.start, self.config)
        # a resumed run redoes the stopped episode: its first recording is kept beside the new one
        recorder = Recorder(free_path(self.recordings / f"episode_{self.episode:04d}.h5"), {"finetune_episode": self.episode, "loop": repr(self.config)},
                            self.camera.size if self.camera else None, self.us.size if self.us else None)
        self.episode += 1
        self.session = Session(self.robot, self.config, camera=self.camera, us=self.us, matcher=self.matcher, recorder=recorder,
                               seconds=self.episode_seconds)
        self._us_sum = 0.0
        try:
            self.session.begin()
            obs = self._observe()
        except (RobotError, FrameMissing, ValueError) as exc:
            self._abort(exc)
            raise
        return sim_observation(obs, self.info, self.session.t0)

    def _abort(self, exc: BaseException) -> None:
        """The arm stopped mid-episode: close the episode with the reason in its recording."""
        session, self.session = self.session, None
        session.end(exc)

    def step(self, action):
        try:
            self.session.apply(np.asarray(action, dtype=float), self._obs.similarity)
            done = self.session.done or self._observe() is None
        except (RobotError, FrameMissing, ValueError) as exc:
            self._abort(exc)
            raise
        obs = self._obs
        sim_obs, info = sim_observation(obs, self.info, self.session.t0)
        coupled = bool(us_coupled_columns(obs.us).any()) and info["normal_force"] > CONTACT_FORCE_N
        if coupled:
            self._us_sum += self.reward_config.w_us
        terms = reward_terms(self.reward_config, 0.0, coupled, info["us_similarity"], self._us_sum, False)
        info = dict(info, reward_terms=terms, us_coupled=coupled)
        if done:
            self.session.end()
            self.session = None
        return sim_obs, float(sum(terms.values())), False, done, info

    def close(self) -> None:
        """End an episode in progress (an error in its recording); one that has not stepped yet
        (the auto-reset after the last episode) is dropped with its recording."""
        if self.session is None:
            return
        session, self.session = self.session, None
        if session.steps == 0:
            result = session.end()
            if result.recording is not None:
                result.recording.unlink(missing_ok=True)
            self.episode -= 1
        else:
            session.end(RuntimeError("closed mid-episode"))


def finetune(policy_path: str, robot: Robot, config: LoopConfig, run_dir: Path, *, episodes: int, episode_seconds: float,
             start: np.ndarray, camera, us, matcher, resume: bool = False, progress: bool = False) -> Path:
    """Continue PPO on the robot for `episodes` episodes in all (see the module docstring);
    returns the last checkpoint folder. A stop (RobotError, FrameMissing) propagates after
    the last checkpoint was written; ``resume=True`` then continues the run."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from sonobot.agents.policy import policy_or_shipped
    from sonobot.agents.rundir import save_checkpoint
    from sonobot.agents.train import latest_checkpoint

    torch.set_num_threads(1)
    run_dir = Path(run_dir)
    ckpt = latest_checkpoint(run_dir) if resume else None
    if resume and ckpt is None:
        raise ValueError(f"--resume: no checkpoint in {run_dir / 'checkpoints'}")
    if not resume and (run_dir / "checkpoints").exists():
        raise ValueError(f"{run_dir} already holds a fine-tuning run; use --resume to continue it or another --run-dir")
    policy = policy_or_shipped(str(ckpt) if ckpt else policy_path)
    if hasattr(policy, "members"):
        raise ValueError(f"--policy {policy_path}: an ensemble cannot be fine-tuned; start from one of its members")
    if policy.config.ppo.asymmetric_critic or policy.config.pipeline == "us":
        raise ValueError(f"--policy {policy_path}: its {'critic reads privileged simulator state' if policy.config.ppo.asymmetric_critic else 'pipeline us'}"
                         ", which a real robot does not give: fine-tune it in simulation (sonobot train --init-from)")
    steps = int(round(episode_seconds * config.agent_hz))
    if steps < 2:
        raise ValueError(f"an episode must hold at least 2 agent steps, got {episode_seconds:g} s at {config.agent_hz:g} Hz")
    run_dir.mkdir(parents=True, exist_ok=True)
    if policy.sr_path and not (run_dir / "sr.pt").exists():
        shutil.copy2(policy.sr_path, run_dir / "sr.pt")
    done_episodes = 0
    if ckpt is not None:
        done_episodes = int(json.loads((ckpt / "run.json").read_text())["timesteps"]) // steps
    holder: dict[str, RealScanEnv] = {}

    def bottom(obs_space, act_space):
        env = RealScanEnv(robot, config, None, obs_space, act_space, start=start, episode_seconds=episode_seconds,
                          recordings=run_dir / "episodes", camera=camera, us=us, matcher=matcher, first_episode=done_episodes)
        holder["env"] = env
        return env

    stack, real, info = policy_stack(policy, bottom)
    real.info = info
    cfg = replace(policy.config, run_dir=str(run_dir), steps=episodes * steps)
    venv = VecNormalize.load(str(policy.path / "vecnormalize.pkl"), DummyVecEnv([lambda: stack]))
    venv.training = True  # the normalization goes on learning from the robot's observations
    batch = min(policy.config.ppo.batch_size, steps)
    model = PPO.load(policy.path / "model.zip", env=venv, device="cpu", custom_objects={"n_steps": steps, "batch_size": batch})
    if ckpt is None:
        model.num_timesteps = 0  # count the robot's steps, not the simulator's

    class _Checkpoint(BaseCallback):
        """After each update (= each episode): the run's checkpoint."""

        def _on_rollout_start(self) -> None:
            if self.model.num_timesteps > 0 and self.model.num_timesteps % steps == 0:
                save_checkpoint(self.model, venv, cfg, run_dir)

        def _on_step(self) -> bool:
            return True

    remaining = cfg.steps - model.num_timesteps
    try:
        if remaining > 0:
            model.learn(remaining, callback=_Checkpoint(), reset_num_timesteps=False, progress_bar=progress)
        return save_checkpoint(model, venv, cfg, run_dir)
    finally:
        real.close()
