"""``sonobot experiment force-tracking``: constant-force tracking with F2D (paper Fig. 7-8).

A 12 N normal force is commanded on (a) a static phantom, (b) a phantom moving in x-y
(drift and shifts by hand), (c) a breathing phantom (10 mm amplitude, 0.25 Hz) and (d) a
lifting platform, each with the phantom stiffness unknown to the controller, drawn
uniformly over 1-6 N/mm per run. The lateral position follows the target with the
privileged controller (the force command is the same 12 N throughout). Fz and probe z
are recorded at the physics rate. Per case: mean, std, RMS error over the imaging phase
(from 2 s after first contact), overshoot at first contact, settling time (±5%),
phase lag of the probe behind the surface for breathing, and the largest force.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from sonobot.config import add_config_arguments, config_from_args
from sonobot.baselines.scripted import PrivilegedController, ScriptedConfig
from sonobot.sim.arm import ArmController, ControllerConfig
from sonobot.sim.motion import MotionConfig
from sonobot.sim.world import SensorConfig, World, WorldConfig
from sonobot.utils.timing import machine, write_json

CASES: dict[str, MotionConfig] = {
    "static": MotionConfig(kind="static"),
    "moving": MotionConfig(kind="moving"),
    "breathing": MotionConfig(kind="breathing", breathing_amplitude=(0.01, 0.01), breathing_period=(4.0, 4.0)),
    "lifting": MotionConfig(kind="lifting"),
}
COMMAND_N = 12.0
SENSOR_NOISE_N = 0.05
"""F/T noise std (N per axis), as in the environment."""
SETTLE_BAND = 0.05
IMAGING_DELAY_S = 2.0
PAPER = {"static": "11.9 ± 1.7 N", "breathing": "11.3 ± 4.8 N (volunteer)", "lifting": "12.1 N (mean)"}


@dataclass(frozen=True)
class Config:
    """Settings of ``sonobot experiment force-tracking``."""

    runs: int = 5
    """Runs per case (the phantom's stiffness drawn per run)."""
    seconds: float = 20.0
    """Simulated seconds per run."""
    seed: int = 0
    """Base seed (run k of case i: seed + 1000 i + k)."""
    json: str = "results/force_tracking.json"
    """Summary JSON to write."""
    out_dir: str = "results"
    """Folder for the CSV traces and the PNG plot."""

    def __post_init__(self) -> None:
        if self.runs < 1 or not self.seconds > 0:
            raise ValueError(f"runs must be >= 1 and seconds > 0, got {self.runs}, {self.seconds}")


def add_arguments(parser) -> None:
    add_config_arguments(parser, Config)


def run_case(motion: MotionConfig, seed: int, seconds: float, controller: ControllerConfig | None = None) -> dict:
    """One run: returns the traces (t, normal force, probe z, surface z) and the stiffness."""
    rng = np.random.default_rng(seed)
    stiffness = float(rng.uniform(1.0, 6.0))
    world = World(WorldConfig(phantom="phantom1", motion=motion, sensor=SensorConfig(force_noise_std=SENSOR_NOISE_N)), seed=seed)
    world.reset(rng=rng, phantom=world.phantom.with_stiffness(stiffness))
    arm = ArmController(world, controller or ControllerConfig())
    policy = PrivilegedController(config=replace(ScriptedConfig(), press_force=COMMAND_N))
    trace: list[tuple[float, float, float, float]] = []
    step = world.step

    def recording_step(tau):
        step(tau)
        trace.append((world.t, -float(arm.force[2]), float(arm.position[2]), float(world.target_position()[2]), float(world.in_contact())))

    world.step = recording_step
    for _ in range(int(round(seconds * arm.config.agent_hz))):  # the info the privileged controller reads, in the env's layout
        info = {"probe_position": arm.position, "contact_force": arm.force,
                "privileged": {"target_position": world.target_position(), "in_contact": world.in_contact()}}
        arm.apply(policy.act(info))
    world.close()
    t, f, z, zs, contact = (np.array(v) for v in zip(*trace))
    return {"t": t, "force": f, "z": z, "surface_z": zs, "contact": contact > 0, "stiffness": stiffness}


def metrics(run: dict, breathing_period: float | None = None) -> dict:
    """Tracking figures of one run (forces in N, times in s)."""
    t, f = run["t"], run["force"]
    touched = np.nonzero(run["contact"])[0]
    if touched.size == 0:
        return {"contact": False}
    t0 = t[touched[0]]
    phase = t >= t0 + IMAGING_DELAY_S
    err = f[phase] - COMMAND_N
    outside = np.nonzero(np.abs(f - COMMAND_N) > SETTLE_BAND * COMMAND_N)[0]
    outside = outside[t[outside] >= t0]
    settle = float(t[outside[-1]] - t0) if outside.size else 0.0
    window = (t >= t0) & (t <= t0 + 3.0)
    out = {
        "contact": True,
        "stiffness_n_per_mm": run["stiffness"],
        "mean": float(f[phase].mean()),
        "std": float(f[phase].std()),
        "rms_error": float(np.sqrt(np.mean(err**2))),
        "overshoot": float(max(0.0, f[window].max() - COMMAND_N) / COMMAND_N),
        "settle_s": settle,
        "max_force": float(f.max()),
    }
    if breathing_period:
        w = 2 * math.pi / breathing_period
        tt = t[phase]
        basis = np.stack([np.sin(w * tt), np.cos(w * tt), np.ones_like(tt)], axis=1)
        (a1, b1, _), *_ = np.linalg.lstsq(basis, run["surface_z"][phase], rcond=None)
        (a2, b2, _), *_ = np.linalg.lstsq(basis, run["z"][phase], rcond=None)
        lag = (math.atan2(b1, a1) - math.atan2(b2, a2)) % (2 * math.pi)
        out["phase_lag_deg"] = float(math.degrees(lag if lag <= math.pi else lag - 2 * math.pi))
    return out


def run(args) -> int:
    config_from_args(args, Config)
    out_dir = Path(args.out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    summary: dict = {}
    runs: dict[str, list[dict]] = {}
    rows = []
    for ci, (name, motion) in enumerate(CASES.items()):
        period = motion.breathing_period[0] if motion.kind == "breathing" else None
        runs[name] = [run_case(motion, args.seed + 1000 * ci + k, args.seconds) for k in range(args.runs)]
        ms = [metrics(r, period) for r in runs[name]]
        if not all(m["contact"] for m in ms):
            raise RuntimeError(f"force-tracking case {name!r}: the probe never touched the phantom")
        agg = {key: float(np.mean([m[key] for m in ms])) for key in ("mean", "std", "rms_error", "overshoot", "settle_s")}
        agg["max_force"] = float(max(m["max_force"] for m in ms))
        if period:
            agg["phase_lag_deg"] = float(np.mean([m["phase_lag_deg"] for m in ms]))
        agg["runs"] = len(ms)
        agg["stiffness_n_per_mm"] = [round(m["stiffness_n_per_mm"], 3) for m in ms]
        summary[name] = agg
        for k, m in enumerate(ms):
            rows.append({"case": name, "run": k, **{key: m[key] for key in m if key != "contact"}})
        print(f"{name:<10} mean {agg['mean']:6.2f} N  std {agg['std']:5.2f}  rms {agg['rms_error']:5.2f}  overshoot {100 * agg['overshoot']:5.1f}%  "
              f"settle {agg['settle_s']:5.2f} s  max {agg['max_force']:5.2f} N" + (f"  lag {agg['phase_lag_deg']:6.1f} deg" if period else ""))
    summary["max_force"] = float(max(summary[n]["max_force"] for n in CASES))
    summary["command_n"] = COMMAND_N
    summary["seconds_per_run"] = args.seconds
    summary["seed"] = args.seed
    summary["paper"] = PAPER
    summary["machine"] = machine()
    write_json(args.json, summary)
    with open(out_dir / "force_tracking_runs.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=sorted({k for r in rows for k in r}, key=lambda k: (k not in ("case", "run"), k)))
        writer.writeheader()
        writer.writerows(rows)
    with open(out_dir / "force_tracking_traces.csv", "w", newline="") as fh:  # first run of each case, 60 Hz
        writer = csv.writer(fh)
        writer.writerow(["case", "t_s", "normal_force_n", "probe_z_m", "surface_z_m"])
        for name in CASES:
            r = runs[name][0]
            for i in range(0, r["t"].size, 4):
                writer.writerow([name, f"{r['t'][i]:.4f}", f"{r['force'][i]:.4f}", f"{r['z'][i]:.5f}", f"{r['surface_z'][i]:.5f}"])
    _plot(runs, out_dir / "force_tracking.png")
    print(f"wrote {args.json}, {out_dir / 'force_tracking.png'}, {out_dir / 'force_tracking_traces.csv'}")
    return 0


def _plot(runs: dict[str, list[dict]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(runs), figsize=(4 * len(runs), 5.5), sharex=True)
    for j, (name, rs) in enumerate(runs.items()):
        r = rs[0]
        axes[0, j].plot(r["t"], r["force"], lw=0.8)
        axes[0, j].axhline(COMMAND_N, color="k", ls="--", lw=0.6)
        axes[0, j].axhline(20.0, color="r", lw=0.6)
        axes[0, j].set_ylim(-1, 22)
        axes[0, j].set_title(f"{name} (k = {r['stiffness']:.1f} N/mm)")
        axes[1, j].plot(r["t"], 1000 * r["z"], lw=0.8, label="probe face")
        axes[1, j].plot(r["t"], 1000 * r["surface_z"], lw=0.8, label="surface (undeformed)")
        axes[1, j].set_xlabel("time (s)")
    axes[0, 0].set_ylabel("normal force Fz (N)")
    axes[1, 0].set_ylabel("z (mm)")
    axes[1, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
