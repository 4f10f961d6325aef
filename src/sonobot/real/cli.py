"""``sonobot real run | check | replay``: the policy on a UR (or its stand-in), the stand-in
check of the whole path, and the replay of a recording. See docs/real.md.

``run`` refuses to move a real arm without ``--confirm``; that refusal comes before any
robot, camera or US source is opened. ``--dry-run`` checks the configuration, the camera
and the US source, prints what it would do, and never connects to the robot.
``--stand-in`` runs the same code against the simulated robot behind the RTDE interface.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
from pathlib import Path

import numpy as np

from sonobot.real.control import ACTION_MODES, LoopConfig

DEFAULT_OUT = "runs/real"
"""Default folder of the recordings."""
from sonobot.real.check import CHECK_NOISE_N, CHECK_WINDOW_S

def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="real_command", required=True, metavar="{run,check,replay}")
    run = sub.add_parser("run", help="Run the policy on the robot (refuses a real arm without --confirm).")
    run.add_argument("--robot-ip", default=None, help="The UR controller's address (not needed with --stand-in).")
    run.add_argument("--camera", default="none", help="Camera: device index, URL, folder of frames, video file, 'sim' (with --stand-in) or 'none'.")
    run.add_argument("--us-source", default="none", help="US frames: device index, URL, folder, video file, 'sim' (with --stand-in) or 'none'.")
    run.add_argument("--policy", default="press", help="'press' (approach and hold --force), or a trained policy: a checkpoint or ensemble "
                     "folder or a shipped policy's name (us_ppo, general, phantom1); it needs --camera.")
    run.add_argument("--us-template", default=None, help="Template image (PNG/JPEG/.npy) for the US similarity; with --stand-in the simulated one.")
    run.add_argument("--force", type=float, default=12.0, help="Normal force (N) of the press policy.")
    run.add_argument("--seconds", type=float, default=20.0, help="Episode length (s of robot time).")
    run.add_argument("--action-mode", choices=ACTION_MODES, default="force", help="F2D ('force') or the D2F baseline ('position').")
    run.add_argument("--rate-hz", type=float, default=125.0, help="Control-loop rate = RTDE frequency (Hz; CB3 125, e-series <= 500).")
    run.add_argument("--image-size", type=int, default=128, help="Camera frames are resized to this square size (pixels); a trained policy sets its own.")
    run.add_argument("--max-missing-frames", type=int, default=2, help="Agent steps in a row a source may miss a frame before the episode ends.")
    run.add_argument("--out", default=DEFAULT_OUT, help="Folder of the episode recordings (episode.h5, then episode_2.h5, ...; never replaced).")
    run.add_argument("--dry-run", action="store_true", help="Check config, camera and US source and print the plan; never connect to the robot.")
    run.add_argument("--confirm", action="store_true", help="Required to move a real arm: you have gone through the safety checklist of docs/real.md.")
    run.add_argument("--stand-in", action="store_true", help="Run against the simulated robot behind the RTDE interface (no arm).")
    run.add_argument("--rt-priority", type=int, default=None, help="Run the loop under SCHED_FIFO at this priority (1-99), as ur_rtde's rt_priority.")
    run.set_defaults(_real=_run)
    check = sub.add_parser("check", help="The whole real-robot path against the stand-in: force, loop rate, stops; writes JSON.")
    check.add_argument("--stand-in", action="store_true", required=True, help="Required: the check runs against the stand-in only.")
    check.add_argument("--json", required=True, help="Where to write the figures (JSON).")
    check.add_argument("--force", type=float, default=12.0, help="Target normal force (N).")
    check.add_argument("--seconds", type=float, default=CHECK_WINDOW_S, help="Length (s) of the force window.")
    check.add_argument("--no-realtime", action="store_true", help="Do not pace the loop on the wall clock (loop_hz is then not a rate).")
    check.add_argument("--out", default=DEFAULT_OUT + "/check", help="Folder of the check's recordings.")
    check.add_argument("--rt-priority", type=int, default=None, help="Run the loop under SCHED_FIFO at this priority (1-99), as ur_rtde's rt_priority.")
    check.set_defaults(_real=_check)
    tune = sub.add_parser("finetune", help="Continue PPO from a sim-trained policy on robot episodes (resumable).")
    tune.add_argument("--policy", required=True, help="The sim-trained checkpoint folder or shipped policy's name (not an ensemble).")
    tune.add_argument("--robot-ip", default=None, help="The UR controller's address (not needed with --stand-in).")
    tune.add_argument("--camera", required=True, help="Camera: device index, URL, folder, video file, or 'sim' (with --stand-in).")
    tune.add_argument("--us-source", required=True, help="US frames: device index, URL, folder, video file, or 'sim' (with --stand-in).")
    tune.add_argument("--us-template", default=None, help="Template image for the US similarity (the reward's R_lesion); with --stand-in the simulated one.")
    tune.add_argument("--episodes", type=int, default=100, help="Episodes in all (the paper: 100); a resumed run counts those done.")
    tune.add_argument("--episode-seconds", type=float, default=20.0, help="Episode length (s).")
    tune.add_argument("--rate-hz", type=float, default=120.0, help="Control-loop rate (Hz); the policy's agent rate must divide it.")
    tune.add_argument("--run-dir", default=DEFAULT_OUT + "/finetune", help="The run's folder (checkpoints/, episodes/).")
    tune.add_argument("--resume", action="store_true", help="Continue the run in --run-dir from its latest checkpoint.")
    tune.add_argument("--confirm", action="store_true", help="Required to move a real arm (see the safety checklist in docs/real.md).")
    tune.add_argument("--stand-in", action="store_true", help="Run against the simulated robot behind the RTDE interface.")
    tune.add_argument("--rt-priority", type=int, default=None, help="Run the loop under SCHED_FIFO at this priority (1-99).")
    tune.set_defaults(_real=_finetune, force=12.0)
    replay = sub.add_parser("replay", help="Write a recording as a video with the force trace.")
    replay.add_argument("file", help="A recording (.h5) from `sonobot real run` or `check`.")
    replay.add_argument("--out", default=None, help="The video (.mp4 or .gif); default: beside the recording.")
    replay.set_defaults(_real=_replay)


def run(args: argparse.Namespace) -> int:
    try:
        return int(args._real(args) or 0)
    except ImportError as exc:  # an optional dependency of the real system is missing
        print(f"sonobot real {args.real_command}: error: {exc}", file=sys.stderr)
        return 2


def _policy_and_config(args):
    """(policy, loop config, camera image side in pixels): 'press' at --rate-hz, --action-mode
    and --image-size, or a trained policy at its own agent rate, action mode, action bound
    and image size."""
    from sonobot.real.loop import PressPolicy

    if args.policy == "press":
        config = LoopConfig(rate_hz=args.rate_hz, action_mode=args.action_mode)
        return PressPolicy(args.force, config.action_mode, config.max_step), config, args.image_size
    from sonobot.real.policy import CheckpointPolicy

    policy = CheckpointPolicy(args.policy)
    bound = {"max_force": policy.action_bound} if policy.action_mode == "force" else {"max_step": policy.action_bound}
    try:
        config = LoopConfig(rate_hz=args.rate_hz, agent_hz=policy.agent_hz, action_mode=policy.action_mode, **bound)
    except ValueError as exc:
        raise ValueError(f"{exc}: the policy acts at {policy.agent_hz:g} Hz; pick a --rate-hz it divides (e.g. 120, 250 or 500)") from None
    return policy, config, policy.image_size


def _refuse_without_confirm(args) -> None:
    """The first thing `run` and `finetune` do: refuse a real arm without --confirm, before anything is opened."""
    if not (getattr(args, "dry_run", False) or args.stand_in or args.confirm):
        raise ValueError("refusing to move a real arm without --confirm (go through the safety checklist in docs/real.md, "
                         "then add --confirm; or use --stand-in" + (" or --dry-run)" if hasattr(args, "dry_run") else ")"))
    if not args.stand_in and not args.robot_ip:
        raise ValueError("--robot-ip is required (or --stand-in)")


def _run(args) -> int:
    _refuse_without_confirm(args)
    if args.policy != "press" and args.camera == "none":
        raise ValueError(f"--policy {args.policy!r} sees the camera: give --camera")
    policy, config, image_size = _policy_and_config(args)
    if getattr(policy, "us_shape", None) and args.us_source == "none":
        raise ValueError(f"--policy {args.policy!r} reads the US image: give --us-source")
    if not (0 < args.seconds <= 600):
        raise ValueError(f"--seconds must be in (0, 600], got {args.seconds!r}")
    if args.max_missing_frames < 0:
        raise ValueError(f"--max-missing-frames must be >= 0, got {args.max_missing_frames}")
    if args.dry_run:
        return _dry_run(args, config, image_size)
    return _run_episode(args, config, policy, image_size)


def _dry_run(args, config: LoopConfig, image_size: int) -> int:
    from sonobot.real.recording import free_path

    if args.policy != "press":
        print(f"policy: {args.policy} ({config.action_mode} mode, agent {config.agent_hz:g} Hz, camera {image_size} px)")
    from sonobot.real.capture import open_source

    size = (image_size, image_size)
    for kind, spec in (("camera", args.camera), ("us", args.us_source)):
        if spec == "sim":
            print(f"{kind}: the simulator's ({'needs --stand-in' if not args.stand_in else 'stand-in'})")
            continue
        source = open_source(spec, kind, size if kind == "camera" else _us_size())
        if source is None:
            print(f"{kind}: none")
            continue
        try:
            frame = source.read()
        finally:
            source.close()
        if frame is None:
            raise ValueError(f"{kind} source {spec!r} gave no frame")
        print(f"{kind}: {source.description}, frames {frame.shape} {frame.dtype}")
    if args.us_template:
        from sonobot.ultrasound.templates import load_template

        print(f"US template: {args.us_template}, {load_template(args.us_template).shape}")
    target = "the stand-in (simulated UR3)" if args.stand_in else f"the UR at {args.robot_ip}"
    s = config.safety
    what = f"{config.action_mode} mode, {args.force:g} N" if args.policy == "press" else f"{config.action_mode} mode"
    print(f"would connect to {target} at {config.rate_hz:g} Hz (watchdog {config.rate_hz:g} Hz), zero the F/T sensor in free space, "
          f"then run policy {args.policy!r} ({what}) for {args.seconds:g} s, agent at {config.agent_hz:g} Hz; "
          f"protective stop on |F| > {s.force_limit:g} N or the TCP outside {list(s.workspace_low)}..{list(s.workspace_high)} m; "
          f"speed <= {config.admittance.max_speed:g} m/s; recording to {free_path(Path(args.out) / 'episode.h5')}")
    print("dry run: nothing was moved")
    return 0


def _us_size() -> tuple[int, int]:
    from sonobot.ultrasound import UltrasoundConfig

    return tuple(UltrasoundConfig().image_shape)


class _Rig:
    """What a run opens, in order, and closes in reverse whatever happens: the stand-in's
    world (with --stand-in), the camera and US sources, the robot."""

    def __init__(self, args, config: LoopConfig, image_size: int, start_z: float) -> None:
        self.args, self.config, self.image_size, self.start_z = args, config, image_size, start_z
        self.world = self.robot = None
        self.sources: list = []

    def __enter__(self) -> "_Rig":
        from sonobot.real.capture import open_source
        from sonobot.real.ur import URConfig, URRobot

        args, config = self.args, self.config
        try:
            modules, ip = None, args.robot_ip
            if args.stand_in:
                from sonobot.real.standin import StandIn, stand_in_world

                self.world = stand_in_world(config.rate_hz, start_z=self.start_z, force_noise_std=CHECK_NOISE_N, image_size=self.image_size)
                standin = StandIn(self.world, realtime=True)
                modules, ip = standin.modules(), standin.hostname
            self.camera = open_source(args.camera, "camera", (self.image_size, self.image_size), self.world)
            self.us = open_source(args.us_source, "us", _us_size(), self.world)
            self.sources = [s for s in (self.camera, self.us) if s is not None]
            self.matcher = _matcher(args, self.world, self.us)
            self.robot = URRobot(URConfig(ip, rate_hz=config.rate_hz), modules=modules)
        except BaseException:
            self.__exit__(None, None, None)
            raise
        return self

    def __exit__(self, *exc) -> None:
        for s in self.sources:
            s.close()
        if self.robot is not None:
            self.robot.close()
        if self.world is not None:
            self.world.close()


def _run_episode(args, config: LoopConfig, policy, image_size: int) -> int:
    from sonobot.real.loop import run_episode, set_realtime_priority
    from sonobot.real.recording import Recorder, free_path

    set_realtime_priority(args.rt_priority)
    # a trained policy starts where the simulator's episodes do (17 cm up), the press closer
    with _Rig(args, config, image_size, 0.09 if args.policy == "press" else 0.17) as rig:
        path = free_path(Path(args.out) / "episode.h5")
        meta = {"command": " ".join(sys.argv), "loop": repr(config), "robot": "stand-in" if args.stand_in else args.robot_ip, "policy": args.policy}
        recorder = Recorder(path, meta, rig.camera.size if rig.camera else None, rig.us.size if rig.us else None)
        result = run_episode(rig.robot, config, policy, seconds=args.seconds, camera=rig.camera, us=rig.us, matcher=rig.matcher,
                             recorder=recorder, max_missing_frames=args.max_missing_frames)
    normal = -result.forces[:, 2] if result.cycles else np.zeros(1)
    print(f"{result.cycles} cycles, {result.loop_hz:.1f} Hz, {result.late_cycles} late; normal force last second "
          f"{normal[-int(config.rate_hz):].mean():.2f} N; recording {result.recording}")
    if result.status != "completed":
        print(f"sonobot real run: error: {result.error_type}: {result.error} (the arm was stopped; recording saved to {result.recording})", file=sys.stderr)
        return 3
    return 0


def _finetune(args) -> int:
    from sonobot.real.finetune import finetune
    from sonobot.real.loop import FrameMissing, set_realtime_priority
    from sonobot.real.robot import RobotError

    _refuse_without_confirm(args)
    if args.policy == "press":
        raise ValueError("--policy press has nothing to learn: fine-tune a trained checkpoint")
    if args.episodes < 1 or not (0 < args.episode_seconds <= 600):
        raise ValueError(f"--episodes must be >= 1 and --episode-seconds in (0, 600], got {args.episodes}, {args.episode_seconds}")
    policy, config, image_size = _policy_and_config(args)
    policy.close()  # finetune loads its own stack
    set_realtime_priority(args.rt_priority)
    with _Rig(args, config, image_size, 0.17) as rig:
        start = rig.robot.read().position  # episodes start where the arm stands now
        try:
            last = finetune(args.policy, rig.robot, config, Path(args.run_dir), episodes=args.episodes, episode_seconds=args.episode_seconds,
                            start=start, camera=rig.camera, us=rig.us, matcher=rig.matcher, resume=args.resume)
        except (RobotError, FrameMissing) as exc:
            print(f"sonobot real finetune: stopped: {type(exc).__name__}: {exc}; the arm was stopped. The episodes before it are "
                  f"checkpointed in {args.run_dir}: continue with --resume", file=sys.stderr)
            return 3
    print(f"fine-tuned policy: {last}")
    return 0


def _matcher(args, world, us):
    """The US similarity's template matcher: --us-template, else the simulated target view with the stand-in's sim US."""
    from sonobot.ultrasound import TemplateMatcher

    if args.us_template:
        from sonobot.ultrasound.templates import load_template

        return TemplateMatcher(load_template(args.us_template))
    if world is not None and args.us_source == "sim":
        from sonobot.ultrasound.templates import template

        return TemplateMatcher(template(world.phantom, normal_force=args.force))
    return None


def _check(args) -> int:
    from sonobot.real.check import run_check
    from sonobot.real.loop import set_realtime_priority

    set_realtime_priority(args.rt_priority)
    figures = run_check(force=args.force, window_s=args.seconds, realtime=not args.no_realtime, out=Path(args.out))
    figures["command"] = (f"sonobot real check --stand-in --json {args.json} --force {args.force:g} --seconds {args.seconds:g}"
                          + (" --no-realtime" if args.no_realtime else "") + (f" --out {args.out}" if args.out != DEFAULT_OUT + "/check" else "")
                          + (f" --rt-priority {args.rt_priority}" if args.rt_priority is not None else ""))
    figures["rt_priority"] = args.rt_priority
    figures["machine"] = {"python": platform.python_version(), "platform": platform.platform(), "processor": platform.processor() or platform.machine()}
    path = Path(args.json)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(figures, indent=2) + "\n")
    print(json.dumps({k: figures[k] for k in ("force_mean", "force_std", "loop_hz", "late_cycle_fraction", "stop_latency_cycles")}))
    failed = [k for k, ok in figures["targets_met"].items() if not ok]
    if failed:
        print(f"sonobot real check: targets not met: {', '.join(failed)} (see {path})", file=sys.stderr)
        return 1
    return 0


def _replay(args) -> int:
    from sonobot.real.recording import replay

    src = Path(args.file)
    out = Path(args.out) if args.out else src.with_suffix(".mp4")
    n = replay(src, out)
    print(f"wrote {out} ({n} frames)")
    return 0
