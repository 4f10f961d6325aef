"""Training you can watch: an SB3 callback with a progress bar and periodic evaluations.

:class:`WatchCallback` shows a progress bar with the steps per second, the success rate and the
mean force while imaging (over the last episodes the training envs finished, from the
``episode_success`` and ``episode_force_mean`` that :class:`sonobot.agents.pipelines.EpisodeStats`
adds). Every ``eval_every`` steps it runs the current policy (deterministic, with the training
envs' observation normalization) on seeded evaluation episodes of its own env and logs
``eval/success_rate``, ``eval/efficiency``, ``eval/force_mean_n`` and ``eval/time_to_image_s``
to the model's logger (TensorBoard, CSV); the first evaluation episode is recorded as a labelled
MP4 (:mod:`sonobot.viz.video`) into ``DIR/eval/step_N/`` with the run folder ``sonobot report``
reads, and goes to TensorBoard as an animated image (``eval/video``; TensorBoard's own video
summary needs moviepy, which is not a dependency).
"""

from __future__ import annotations

import io
import time
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from sonobot.evaluation import evaluate


@dataclass(frozen=True)
class WatchConfig:
    """What :class:`WatchCallback` shows and how often it evaluates."""

    eval_every: int = 50_000
    """Environment steps (over all envs) between evaluations; 0: never evaluate."""
    eval_episodes: int = 5
    """Seeded episodes per evaluation (>= 1)."""
    eval_seed: int = 50_000
    """Seed of the first evaluation episode (every evaluation runs the same seeds, apart from training's 0..)."""
    video: bool = True
    """Record the first evaluation episode as a video."""
    gif_frames: int = 60
    """Frames of the TensorBoard animation at most (half size; every other video frame, then cut)."""
    window: int = 50
    """Training episodes the progress bar's success rate and force are averaged over (>= 1)."""
    progress: bool = True
    """Show the progress bar."""

    def __post_init__(self) -> None:
        for name, lo in (("eval_every", 0), ("eval_episodes", 1), ("gif_frames", 1), ("window", 1)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < lo:
                raise ValueError(f"WatchConfig.{name} must be a whole number >= {lo}, got {value!r}")


class WatchCallback(BaseCallback):
    """Progress bar and periodic evaluations (see the module's doc) of one training run.

    `make_eval_env`: a factory of one env with the training envs' observation stack (e.g.
    ``lambda: make_env(cfg.pipeline, dict(cfg.env_kwargs(0), terminate_on_success=True), sr_path,
    history=cfg.history)``), built at the first evaluation; `run_dir`: where evaluation videos go."""

    def __init__(self, config: WatchConfig = WatchConfig(), make_eval_env: Callable | None = None,
                 run_dir: str | Path | None = None) -> None:
        super().__init__()
        if config.eval_every and make_eval_env is None:
            raise ValueError("WatchCallback evaluates every eval_every steps: give make_eval_env too (or eval_every=0)")
        self.config, self.make_eval_env = config, make_eval_env
        self.run_dir = Path(run_dir) if run_dir is not None else None
        self.successes: deque[float] = deque(maxlen=config.window)
        self.forces: deque[float] = deque(maxlen=config.window)
        self.evaluations: list[dict] = []
        self._bar = None
        self._env = None

    # ------------------------------------------------------------ SB3 hooks
    def _on_training_start(self) -> None:
        self._t0, self._steps0 = time.perf_counter(), self.num_timesteps
        every = self.config.eval_every
        self._next_eval = (self.num_timesteps // every + 1) * every if every else None
        if self.config.progress:
            from tqdm import tqdm

            total = int(self.locals.get("total_timesteps", self.num_timesteps))
            self._bar = tqdm(total=total, initial=self.num_timesteps, unit="step", dynamic_ncols=True, desc="train")

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", ()):
            if "episode_success" in info:
                self.successes.append(float(info["episode_success"]))
                if info.get("episode_force_mean", 0.0) > 0.0:  # 0: no coupled US image in the episode
                    self.forces.append(float(info["episode_force_mean"]))
        if self._bar is not None:
            self._bar.n = self.num_timesteps
            self._bar.set_postfix_str(self.status(), refresh=False)
            self._bar.update(0)
        if self._next_eval is not None and self.num_timesteps >= self._next_eval:
            self.run_evaluation()
            self._next_eval += self.config.eval_every
        return True

    def _on_training_end(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        if self._env is not None:
            self._env.close()
            self._env = None

    # ------------------------------------------------------------ parts
    def status(self) -> str:
        """The progress bar's text: steps/s, success rate and force of the last training episodes."""
        rate = (self.num_timesteps - self._steps0) / max(time.perf_counter() - self._t0, 1e-9)
        success = f"{np.mean(self.successes):.0%}" if self.successes else "-"
        force = f"{np.mean(self.forces):.1f} N" if self.forces else "-"
        return f"{rate:.0f} steps/s, success {success}, force while imaging {force} (last {len(self.successes)} episodes)"

    def act(self, obs, info=None) -> np.ndarray:
        """The current policy's deterministic action, on observations normalized as in training."""
        from sonobot.agents.asymmetric import normalize_actor_obs, predict_actor

        return predict_actor(self.model, normalize_actor_obs(self.training_env, obs))

    def run_evaluation(self) -> dict:
        """Evaluate the current policy; log and return its summary (with the timesteps)."""
        from sonobot.viz.record import run_label, write_run
        from sonobot.viz.video import EpisodeRecorder

        c = self.config
        if self._env is None:
            self._env = self.make_eval_env()
        step = self.num_timesteps
        env, out, what = self._env, None, f"policy in training after {step} PPO steps"
        if c.video and self.run_dir is not None:
            out = self.run_dir / "eval" / f"step_{step}"
            env = EpisodeRecorder(self._env, out, videos=1, heading=what)
        summary, results = evaluate(env, self.act, c.eval_episodes, c.eval_seed, progress=False)
        summary["timesteps"] = step
        for key, name in (("success_rate", "success_rate"), ("efficiency_mean", "efficiency"),
                          ("force_mean", "force_mean_n"), ("time_to_image_s", "time_to_image_s")):
            if summary.get(key) is not None:
                self.logger.record(f"eval/{name}", summary[key])
        if out is not None:
            write_run(out, summary, results, env.traces, label=run_label(False, []), made=what)
            video = out / env.traces[0].video
            if video.suffix == ".mp4":
                self._log_animation(video, step)
        self.logger.record("time/total_timesteps", step)  # the row's steps: the curve's x, and what a resume trims progress.csv by
        self.logger.dump(step)
        self.evaluations.append(summary)
        return summary

    def _log_animation(self, video: Path, step: int) -> None:
        """The MP4 as an animated GIF image summary in the logger's TensorBoard files, if it writes any."""
        from stable_baselines3.common.logger import TensorBoardOutputFormat

        writers = [f.writer for f in self.logger.output_formats if isinstance(f, TensorBoardOutputFormat)]
        if not writers:
            return
        import imageio.v2 as imageio
        from tensorboard.compat.proto.summary_pb2 import Summary

        reader = imageio.get_reader(video)
        frames = [f[::2, ::2] for k, f in enumerate(reader) if k % 2 == 0][: self.config.gif_frames]
        reader.close()
        buf = io.BytesIO()
        imageio.mimwrite(buf, frames, format="GIF", duration=200, loop=0)
        h, w = frames[0].shape[:2]
        image = Summary.Image(height=h, width=w, colorspace=3, encoded_image_string=buf.getvalue())
        for writer in writers:
            writer.file_writer.add_summary(Summary(value=[Summary.Value(tag="eval/video", image=image)]), step)
            writer.flush()
