"""``sonobot real check --stand-in``: the whole real-robot path against the stand-in, measured.

Three episodes through :class:`~sonobot.real.ur.URRobot`, the stand-in's RTDE modules and the
PyBullet arm (phantom 1 under the probe, F/T noise ``CHECK_NOISE_N``), each recorded with the
simulated US frames and their similarity:

1. press: approach from 9 cm above the table and hold the target force (F2D) for the
   window (from the first cycle at which the normal force reaches the target); gives
   ``force_mean`` and ``force_std`` over the window, ``loop_hz`` (cycles per second of
   wall clock, paced by ``waitPeriod``) and ``late_cycle_fraction`` over the episode;
2. the connection drops ``CHECK_FAULT_AFTER_S`` after the force reached the target;
3. a push on the wrist presses the probe in (the force goes over 20 N) at the same time.

``stop_latency_cycles`` is the larger of faults 2 and 3: the robot cycles from the fault
(the drop; the first cycle whose physics saw |F| > 20 N) to the first cycle in which the
arm was commanded to rest (its watchdog; the protective stop), as the stand-in logged
them. Each fault must end its episode with an error and a saved recording.
"""

from __future__ import annotations

from pathlib import Path

from sonobot.real.control import LoopConfig
from sonobot.real.loop import PressPolicy, run_episode

CHECK_WINDOW_S = 10.0
"""Length (s) of the check's force window, from the first time the force reaches the target."""
CHECK_NOISE_N = 0.2
"""F/T noise std (N per axis) of the stand-in's sensor in the check (a real F/T sensor's order)."""
CHECK_FAULT_AFTER_S = 1.0
"""The check's faults happen this long (s) after the force first reaches the target."""
TARGETS = {"force_mean_error_max": 0.5, "force_std_max": 1.0, "loop_hz_min": 120.0, "late_cycle_fraction_max": 0.01, "stop_latency_cycles_max": 1}


def _episode(name: str, out: Path, config: LoopConfig, force: float, realtime: bool, faults, *, until=None, seconds=None):
    """One recorded stand-in episode; returns (result, the stand-in's log)."""
    from sonobot.real.capture import SimUltrasoundSource
    from sonobot.real.recording import Recorder
    from sonobot.real.standin import StandIn, stand_in_world
    from sonobot.real.ur import URConfig, URRobot
    from sonobot.ultrasound import TemplateMatcher
    from sonobot.ultrasound.templates import template

    world = stand_in_world(config.rate_hz, start_z=0.09, force_noise_std=CHECK_NOISE_N, seed=0)
    try:
        standin = StandIn(world, faults=faults, realtime=realtime, force_limit=config.safety.force_limit)
        robot = URRobot(URConfig(standin.hostname, rate_hz=config.rate_hz), modules=standin.modules())
        us = SimUltrasoundSource(world)
        matcher = TemplateMatcher(template(world.phantom, normal_force=force))
        recorder = Recorder(out / f"{name}.h5", {"check": name, "loop": repr(config), "faults": repr(faults)}, us_size=us.size,
                            overwrite=True)  # the check's own files, replaced by the next check
        result = run_episode(robot, config, PressPolicy(force), until=until, seconds=seconds, us=us, matcher=matcher, recorder=recorder)
        robot.close()
        standin.run_unattended(0.2)  # the arm on its own after the client is gone
        return result, standin.log
    finally:
        world.close()


def run_check(force: float = 12.0, window_s: float = 10.0, realtime: bool = True, out: Path = Path("runs/real/check")) -> dict:
    """Run the three episodes (module docstring); returns the figures, the targets and whether each is met."""
    from sonobot.real.standin import StandInFaults

    if not (1.0 <= window_s <= 120.0):
        raise ValueError(f"the check's window must be in [1, 120] s, got {window_s!r}")
    config = LoopConfig()
    reached: list[float] = []

    def until(state) -> bool:
        if not reached and -state.force[2] >= force:
            reached.append(state.time)
        return bool(reached) and state.time - reached[0] >= window_s

    press, _ = _episode("press", out, config, force, realtime, StandInFaults(), until=until)
    if press.status != "completed" or not reached:
        raise RuntimeError(f"the check's press episode failed: {press.error_type}: {press.error}")
    window = press.times >= reached[0]
    normal = -press.forces[window, 2]
    fault_at = reached[0] + CHECK_FAULT_AFTER_S
    faults = {"connection_drop": StandInFaults(drop_connection_at=fault_at), "force_over_limit": StandInFaults(push_at=fault_at)}
    latency, errors, recordings = {}, {}, {"press": str(press.recording)}
    for name, fault in faults.items():
        result, log = _episode(name, out, config, force, realtime, fault, seconds=fault_at + 2.0)
        start = log.faults.get("drop") if name == "connection_drop" else log.over_limit
        stop = log.first_stop()
        latency[name] = None if start is None or stop is None else int(stop - start)
        errors[name] = f"{result.error_type}: {result.error}" if result.status != "completed" else "(no error: the fault did not stop the run)"
        recordings[name] = str(result.recording)
    stop_latency = max((v for v in latency.values() if v is not None), default=None)
    if any(v is None for v in latency.values()):
        stop_latency = None
    figures = {
        "force_mean": round(float(normal.mean()), 4),
        "force_std": round(float(normal.std()), 4),
        "loop_hz": round(press.loop_hz, 2),
        "late_cycle_fraction": round(press.late_fraction, 5),
        "stop_latency_cycles": stop_latency,
        "stop_latency_cycles_by_fault": latency,
        "fault_errors": errors,
        "target_force": force,
        "window_s": window_s,
        "window_cycles": int(window.sum()),
        "press_cycles": press.cycles,
        "rate_hz": config.rate_hz,
        "force_noise_std": CHECK_NOISE_N,
        "realtime": realtime,
        "recordings": recordings,
        "targets": TARGETS,
    }
    figures["targets_met"] = {
        "force_mean": abs(figures["force_mean"] - force) <= TARGETS["force_mean_error_max"],
        "force_std": figures["force_std"] <= TARGETS["force_std_max"],
        "loop_hz": (not realtime) or figures["loop_hz"] >= TARGETS["loop_hz_min"],
        "late_cycle_fraction": figures["late_cycle_fraction"] <= TARGETS["late_cycle_fraction_max"],
        "stop_latency_cycles": stop_latency is not None and stop_latency <= TARGETS["stop_latency_cycles_max"],
        "faults_end_with_error": all(not e.startswith("(no error") for e in errors.values()),
    }
    return figures
