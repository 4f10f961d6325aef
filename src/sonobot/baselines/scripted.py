"""A privileged scripted controller: it reads the true target position (no learning).

It is the one thing that acts and reads ``info["privileged"]`` (the true target, the phantom's
pose, PyBullet's contact and the similarity to the true-pose template: the simulator's state,
:data:`sonobot.env.scan_env.PRIVILEGED_INFO`); the rest it reads from the sensor part of info.

It drives the same F2D action interface as the agent (a desired contact force, N, world
frame), so it proves that the task and its success criterion are reachable and bounds
what a learned policy can do. Phases: fly in a straight line to the surface point above
the target (the invisible hand: force = B · velocity), then, from ``press_distance`` before the
surface on, press with the imaging force while servoing laterally onto the target.

The imaging force has integral action on the image: once the probe has sat on a still
target for ``boost_delay_steps`` with the force settled, a similarity
(``info["privileged"]["us_similarity"]``) below ``similarity_goal`` raises the normal force step by
step, up to ``max_press_boost`` above ``press_force``, and a similarity above it lowers
it again. On a curved surface (the dome) the flat face, held vertical, couples only
partly at the nominal force and the image can stay below the success threshold with the
probe right on the target; pressing harder couples more of the face. Without the
feedback the dome's static success rate was 90%, with it 100% (``sonobot experiment
scripted --phantoms phantom3 [--max-press-boost 0]``, seeds 0-99). The delay leaves the
images that reach the goal on their own untouched; a moving target disables the
feedback, because there the margin to the 20 N limit is needed for the force spikes
when the surface moves under the probe.

While the robot is being pushed (interference, ``info["privileged"]["pushing"]``) it yields: it
commands no force until the push lets go (:data:`PUSH_RESPONSE_VERSION`).

Optionally (``recover_force``) the normal force drops to a light touch where the probe
touches far from the target, so that it slides back up a slope instead of being pushed
down it (the moving dome: 83% → 97%, ``sonobot experiment scripted --press-force 15
--max-press-boost 0 [--recover-force 4]``, seeds 0-99).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

PUSH_RESPONSE_VERSION = 2
"""Version of how the controller answers a push on the robot (interference "push"/"both"); cached
results of its episodes with pushes are keyed by it. 2 (issue 45): it yields while pushed (no
command): before, it servoed against the push with the full lateral force and, on the dome, landed
on the slope above the 20 N limit as the push let go (5 of 100 episodes of occlusion and pushes
on every built-in phantom; none with 2)."""

BOOST_MODES = ("integral", "proportional")
"""Values of :attr:`ScriptedConfig.boost_mode`."""


@dataclass(frozen=True)
class ScriptedConfig:
    """Gains and set-points of the privileged controller."""

    press_force: float = 12.0
    """Normal force (N) to hold on the tissue (paper: ~12 N)."""
    approach_speed: float = 0.027
    """Speed (m/s) of the straight-line approach (the commanded speed limit)."""
    approach_gain: float = 2.0
    """1/s: the approach slows down as speed = gain · distance within the last centimetres."""
    aim_below: float = 0.003
    """The approach aims this far (m) below the surface point, so it ends in contact."""
    admittance_damping: tuple[float, float, float] = (500.0, 500.0, 60.0)
    """B (N·s/m) of the F2D controller: force = B · desired velocity in free space."""
    press_distance: float = 0.02
    """Within this distance (m) of the aim point the controller already commands the contact
    action (press force down, lateral servo) before touching: in free space the press force
    only drives the probe down at the speed limit (the admittance saturates), and the
    command no longer jumps at first contact. Learners that imitate it from images, which
    cannot resolve the last millimetres above the surface, then press instead of hovering
    (measured: 9 of 12 DAgger failures hovered 0.5-4 mm above the target with the jump)."""
    lateral_gain: float = 1500.0
    """N per metre of lateral error in contact: the command that slides the probe onto the target."""
    max_force: float = 15.0
    """Per-axis bound (N) of the commands (the action space)."""
    similarity_goal: float = 0.70
    """Relative MI the pressing aims for on target: the success threshold (0.65) plus a
    margin for the speckle fluctuation of single frames."""
    press_boost_gain: float = 4.0
    """N of extra normal force per step and per unit of similarity below the goal (the
    integral gain: 0.15 below the goal adds 0.6 N per 0.1 s step)."""
    max_press_boost: float = 3.0
    """Largest extra normal force (N) above press_force (15 N in all with the defaults,
    within the action bound and 5 N below the 20 N safety limit)."""
    boost_radius: float = 0.003
    """The similarity feedback acts only within this lateral distance (m) of the target,
    where the image should show it, and with the normal force within boost_force_band of
    the command (settled)."""
    boost_force_band: float = 1.5
    """Normal-force tolerance (N) around the command for the similarity feedback to act."""
    boost_delay_steps: int = 10
    """Steps on target (force settled, target still) before the feedback acts: the success
    hold window at 10 Hz, so a view that is good at the nominal force is imaged at it."""
    boost_mode: str = "integral"
    """How the similarity raises the normal force: "integral" (the action above: step by step,
    after boost_delay_steps on a still target; the controller keeps state) or "proportional"
    (stateless: ``proportional_gain`` × (similarity_goal − similarity), up to max_press_boost,
    whenever the probe is coupled within boost_radius of the target). The proportional form
    is a function of the current state alone, so a learner can imitate it from images; the
    integral one's extra force depends on how long the probe has sat there, which one image
    does not show. Both image every static phantom (``sonobot experiment scripted
    [--boost-mode proportional]``, seeds 0-99: 100%); without feedback the static dome
    images 73% of seeds 5000-5029 (``--max-press-boost 0``), and the general DAgger policy
    pressed there at ~12 N and imaged 47% (integral labels) and 43% (proportional)."""
    proportional_gain: float = 20.0
    """N per unit of similarity below the goal for boost_mode "proportional" (0.15 below the
    goal: the full 3 N)."""
    recover_force: float | None = None
    """Normal force (N) to slide back with when the probe touches the surface far from the
    target (None: press with the imaging force wherever it touches). On a slope the press
    pushes the probe down the slope with press force × tan(slope), and on the dome's rim
    (44° at 50 mm from its centre) that push matches the 15 N lateral bound, so the probe
    cannot slide back, and the force's magnitude (15 N / cos 44° ≈ 21 N) trips the 20 N
    limit; a light touch slides back with little push against it."""
    recover_distance: tuple[float, float] = (0.02, 0.035)
    """Lateral distances (m) from the target between which the normal force goes from the
    imaging force down to recover_force (linearly; recover_force beyond the second). From
    20 mm on, where no image of the target succeeds (relative MI 0.29-0.58 at 20 mm off
    against the 0.65 threshold, docs/results.md), so that the force near the
    target, which a learner must copy from an image that cannot resolve millimetres, stays
    the imaging force (a ramp from 8 mm made the DAgger policy press 8-13 N on the soft
    phantom 2 and lose its images there)."""
    aim_offset: tuple[float, float] = (0.0, 0.0)
    """Lateral offset (m, world x and y) added to the true target the controller steers to.
    (0, 0), the default, is the controller of issue 5; an offset makes a controller that
    misjudges the target by a fixed amount, as a learned policy does, and measures how
    precisely a policy must place the probe to image (docs/results.md, Table I)."""
    yaw_blind: str = "never"
    """When to steer to where the target would lie were the phantom at yaw 0 (its position,
    motion and surface otherwise true; ``info["privileged"]["phantom_pose"]`` gives the yaw to undo):
    "never" (default), "always", or "unseen", only on phantoms whose yaw no camera can see
    (``info["privileged"]["phantom_yaw_visible"]`` false: the dome). The dome looks the same at every yaw,
    so a policy that sees only the camera image cannot tell where its off-centre lesion lies
    better than this controller does: blind, it measures what any RGB-only policy can reach
    there, and "unseen" labels for a learner only what the camera can show
    (docs/results.md, Table I)."""
    sweep_amplitude: float = 0.0
    """Half width (m) of a search along the target's arc while blind to the yaw: on the
    surface, the controller steers ``sweep_lead`` ahead along the circle about the
    phantom's centre through the target (the way the target moves when the phantom turns),
    keeps the direction of its last command (``info["last_action"]``, minus the measured
    force) and turns back beyond ± sweep_amplitude from the target, while the target is
    still (a search on a moving phantom added force-limit stops: 5 in 30 episodes on the
    moving dome). So the search needs no clock: its next command follows from the probe's
    place and the last command, both of which a policy with one step of history sees.
    0 (default): no search."""
    sweep_lead: float = 0.001
    """How far ahead (m) along the arc the search steers: its speed is lateral_gain ×
    sweep_lead / the admittance damping (1500 × 0.001 / 500 = 3 mm/s)."""
    camera_blind: bool = False
    """Hold the target where it was last seen while the scene camera is occluded (the world's
    occluder is up; needs the env): what a policy that sees only the camera can know of a
    target that moves behind the occluder, short of predicting its drift. False (default):
    the true target throughout."""
    still_target_step: float = 2e-4
    """Largest target displacement (m) between two steps for which the target counts as
    still (2 mm/s at 10 Hz; the "moving" phantom drifts at up to 20 mm/s)."""

    def __post_init__(self) -> None:
        if self.boost_mode not in BOOST_MODES:
            raise ValueError(f"ScriptedConfig.boost_mode must be one of {BOOST_MODES}, got {self.boost_mode!r}")
        for name, lo, hi in _POSITIVE_RANGES:  # finite, > lo and <= hi
            v = getattr(self, name)
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and lo < v <= hi):
                raise ValueError(f"ScriptedConfig.{name} must be a finite value in ({lo}, {hi}], got {v!r}")
        if not (isinstance(self.aim_below, (int, float)) and not isinstance(self.aim_below, bool) and math.isfinite(self.aim_below)
                and 0 <= self.aim_below <= 0.02):
            raise ValueError(f"ScriptedConfig.aim_below must be in [0, 0.02] m, got {self.aim_below!r}")
        d = self.admittance_damping
        if not (isinstance(d, (tuple, list)) and len(d) == 3 and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                                      and math.isfinite(v) and v > 0 for v in d)):
            raise ValueError(f"ScriptedConfig.admittance_damping must be three finite dampings > 0 (N·s/m, x y z), got {d!r}")
        for name in ("similarity_goal", "press_boost_gain", "max_press_boost", "boost_radius", "boost_force_band", "still_target_step",
                     "proportional_gain"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"ScriptedConfig.{name} must be a finite value >= 0, got {v!r}")
        rf = self.recover_force
        if rf is not None and (isinstance(rf, bool) or not isinstance(rf, (int, float)) or not (math.isfinite(rf) and 0 < rf <= self.max_force)):
            raise ValueError(f"ScriptedConfig.recover_force must be None or in (0, {self.max_force}] N, got {rf!r}")
        rd = self.recover_distance
        if not (_finite_pair(rd) and 0 <= rd[0] < rd[1]):
            raise ValueError(f"ScriptedConfig.recover_distance must be two distances 0 <= near < far (m), got {rd!r}")
        ao = self.aim_offset
        if not (_finite_pair(ao) and all(abs(v) <= 0.1 for v in ao)):
            raise ValueError(f"ScriptedConfig.aim_offset must be two lateral offsets (m) within ±0.1, got {ao!r}")
        if self.press_force + self.max_press_boost > self.max_force:
            raise ValueError(f"ScriptedConfig.press_force + max_press_boost must stay within max_force ({self.max_force} N), "
                             f"got {self.press_force} + {self.max_press_boost}")
        if not (isinstance(self.sweep_amplitude, (int, float)) and math.isfinite(self.sweep_amplitude) and 0 <= self.sweep_amplitude <= 0.03):
            raise ValueError(f"ScriptedConfig.sweep_amplitude must be in [0, 0.03] m, got {self.sweep_amplitude!r}")
        if not (isinstance(self.sweep_lead, (int, float)) and math.isfinite(self.sweep_lead) and 0 < self.sweep_lead <= 0.01):
            raise ValueError(f"ScriptedConfig.sweep_lead must be in (0, 0.01] m, got {self.sweep_lead!r}")
        if not isinstance(self.camera_blind, bool):
            raise ValueError(f"ScriptedConfig.camera_blind must be True or False, got {self.camera_blind!r}")
        if self.yaw_blind not in YAW_BLIND_MODES:
            raise ValueError(f"ScriptedConfig.yaw_blind must be one of {YAW_BLIND_MODES}, got {self.yaw_blind!r}")
        if not (isinstance(self.boost_delay_steps, int) and self.boost_delay_steps >= 0):
            raise ValueError(f"ScriptedConfig.boost_delay_steps must be an integer >= 0, got {self.boost_delay_steps!r}")


YAW_BLIND_MODES = ("never", "always", "unseen")
"""ScriptedConfig.yaw_blind values."""
_POSITIVE_RANGES = (("press_force", 0.0, 100.0), ("approach_speed", 0.0, 0.1), ("approach_gain", 0.0, 100.0),
                    ("press_distance", 0.0, 0.2), ("lateral_gain", 0.0, 1e5), ("max_force", 0.0, 100.0))
"""(field, low, high) of the ScriptedConfig fields that must be finite, > low and <= high (N, m, m/s, 1/s, N/m)."""


def _finite_pair(value) -> bool:
    """`value` is a tuple or list of two finite real numbers (bools excluded)."""
    return (isinstance(value, (tuple, list)) and len(value) == 2
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value))


def privileged_part(info) -> Mapping:
    """``info["privileged"]``; ValueError unless `info` is an env info that holds it."""
    priv = info.get("privileged") if isinstance(info, dict) else None
    if not isinstance(priv, Mapping):
        raise ValueError("PrivilegedController acts on the simulator's state: act(info) with the env's info, "
                         "which holds info['privileged'] (the true target and the phantom's pose)")
    return priv


def _at_yaw_zero(point: np.ndarray, priv: Mapping) -> np.ndarray:
    """`point` (world) turned about the phantom's vertical axis by minus its yaw (``priv``: info["privileged"])."""
    if "phantom_pose" not in priv:
        raise ValueError("ScriptedConfig.yaw_blind needs info['privileged']['phantom_pose'] (x, y, yaw) from the env")
    x, y, yaw = (float(v) for v in priv["phantom_pose"])
    dx, dy = point[0] - x, point[1] - y
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([x + c * dx + s * dy, y - s * dx + c * dy, point[2]])


class PrivilegedController:
    """``act(info) -> action``: F2D commands from the env's info, its privileged part
    included (true target position, PyBullet's contact, the true-pose similarity).

    One controller follows one env's episodes in order: its only state, the extra
    imaging force, restarts when ``info["time_s"]`` does not increase (a reset) and
    whenever the probe is off the surface.
    """

    def __init__(self, env=None, config: ScriptedConfig | None = None, noise_std: float = 0.0, rng: np.random.Generator | None = None) -> None:
        self.config = config or ScriptedConfig()
        self.noise_std = float(noise_std)
        self.rng = rng if rng is not None else np.random.default_rng(0)
        if env is not None and getattr(getattr(env, "cfg", None), "action_mode", "force") != "force":
            raise ValueError("PrivilegedController drives the F2D interface: the env's action_mode must be 'force'")
        if self.config.camera_blind and env is None:
            raise ValueError("ScriptedConfig.camera_blind needs the env (its world's occluder): PrivilegedController(env, config)")
        self._env = env
        self._aim = np.array([self.config.aim_offset[0], self.config.aim_offset[1], 0.0])
        self.press_boost = 0.0
        """Extra normal force (N) the similarity feedback currently adds to press_force."""
        self._last_time: float | None = None
        self._last_target: np.ndarray | None = None
        self._steps_on_target = 0

    def act(self, info: dict) -> np.ndarray:
        """The desired contact force (N, world frame) for the state described by `info`."""
        c = self.config
        priv = privileged_part(info)
        probe = np.asarray(info["probe_position"], dtype=float)
        target = np.asarray(priv["target_position"], dtype=float) + self._aim
        blind = c.yaw_blind == "always" or (c.yaw_blind == "unseen" and not priv.get("phantom_yaw_visible", True))
        if blind:
            target = _at_yaw_zero(target, priv)
        force = np.asarray(info["contact_force"], dtype=float)
        a = np.zeros(3)
        t = info.get("time_s")
        if t is not None:
            if self._last_time is not None and t <= self._last_time:  # a new episode
                self._restart_boost()
                self._last_target = None
            self._last_time = t
        if c.camera_blind and self._env.world.occluded and self._last_target is not None:
            target = self._last_target  # where the camera last saw it
        still = self._last_target is not None and float(np.linalg.norm(target - self._last_target)) <= c.still_target_step
        self._last_target = target
        if priv.get("pushing"):  # pushed off (interference): yield, rather than land on the tissue as the push lets go
            self._restart_boost()
            return np.zeros(3, dtype=np.float32)
        e = target - probe
        near = float(np.linalg.norm(e + np.array([0.0, 0.0, -c.aim_below]))) < c.press_distance
        if priv.get("in_contact") or near:
            if c.sweep_amplitude and blind and still:
                e = self._sweep(info, priv, target, force, e)
            # on the surface: hold the normal force, servo laterally against the measured
            # lateral force (friction, slope of the surface) so the probe goes where it is told
            a[:2] = force[:2] + c.lateral_gain * e[:2]
            a[2] = -self._normal_force(c.press_force + self._update_boost(info, priv, e, -float(force[2]), still), e)
        else:
            self._restart_boost()
            e = e + np.array([0.0, 0.0, -c.aim_below])
            dist = float(np.linalg.norm(e))
            speed = min(c.approach_speed, c.approach_gain * dist)
            a = np.asarray(c.admittance_damping) * (e / max(dist, 1e-9)) * speed
        if self.noise_std:
            a = a + self.rng.normal(0.0, self.noise_std, 3)
        return np.clip(a, -c.max_force, c.max_force).astype(np.float32)

    def _sweep(self, info: dict, priv: Mapping, target: np.ndarray, force: np.ndarray, e: np.ndarray) -> np.ndarray:
        """The lateral error (m, world) the search steers by (see ScriptedConfig.sweep_amplitude):
        onto the target's arc across, sweep_lead along it in the search's direction."""
        c = self.config
        radial = target[:2] - np.asarray(priv["phantom_pose"], dtype=float)[:2]  # blind: the pose is there
        r = float(np.hypot(*radial))
        tangent = np.array([-radial[1], radial[0]]) / r if r > 1e-3 else np.array([1.0, 0.0])  # world x at the centre
        along = float(-e[:2] @ tangent)  # the probe's place on the arc, from the target
        pushed = float((np.asarray(info.get("last_action", np.zeros(3)), dtype=float)[:2] - force[:2]) @ tangent)
        direction = -1.0 if pushed < 0 else 1.0  # the way the last command drove the probe
        if along >= c.sweep_amplitude:
            direction = -1.0
        elif along <= -c.sweep_amplitude:
            direction = 1.0
        out = e.copy()
        out[:2] = e[:2] + (along + direction * c.sweep_lead) * tangent
        return out

    def _normal_force(self, imaging: float, e: np.ndarray) -> float:
        """The normal force (N) to hold: `imaging` near the target, recover_force far from it."""
        c = self.config
        if c.recover_force is None:
            return imaging
        lo, hi = c.recover_distance
        w = min(1.0, max(0.0, (float(np.hypot(e[0], e[1])) - lo) / (hi - lo)))
        return imaging + w * (c.recover_force - imaging)

    def _restart_boost(self) -> None:
        self.press_boost = 0.0
        self._steps_on_target = 0

    def _update_boost(self, info: dict, priv: Mapping, e: np.ndarray, normal_force: float, still: bool) -> float:
        """Integral action of the image on the normal force (N). Off a still target it
        restarts; with the force not settled, no image or no similarity in `priv` (the
        true-pose one) it holds."""
        c = self.config
        if c.boost_mode == "proportional":
            return self._proportional_boost(info, priv, e)
        if not still or float(np.hypot(e[0], e[1])) > c.boost_radius:
            self._restart_boost()
            return 0.0
        similarity = priv.get("us_similarity")
        settled = abs(normal_force - (c.press_force + self.press_boost)) <= c.boost_force_band
        if similarity is None or not info.get("us_coupled", True) or not settled:
            return self.press_boost
        self._steps_on_target += 1
        if self._steps_on_target > c.boost_delay_steps:
            step = c.press_boost_gain * (c.similarity_goal - float(similarity))
            self.press_boost = min(c.max_press_boost, max(0.0, self.press_boost + step))
        return self.press_boost

    def _proportional_boost(self, info: dict, priv: Mapping, e: np.ndarray) -> float:
        """boost_mode "proportional": the extra normal force (N) from the current image alone."""
        c = self.config
        similarity = priv.get("us_similarity")
        if similarity is None or not info.get("us_coupled", True) or float(np.hypot(e[0], e[1])) > c.boost_radius:
            return 0.0
        return float(min(c.max_press_boost, max(0.0, c.proportional_gain * (c.similarity_goal - float(similarity)))))
