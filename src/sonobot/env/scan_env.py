"""The Gymnasium environment for autonomous ultrasound imaging (paper Section II-A).

Observation: the scene camera's RGB image (uint8, HWC) — the paper's single observation —
or, with ``obs_mode="rgb_force_us"``, a Dict that adds the measured force and the US
state (Pipeline 2). Action: a desired contact force F_c in [−15, 15]³ N (F2D, default) or
a probe displacement increment (D2F), world frame. Reward: Eq. 6-9 with a safety penalty
(:mod:`sonobot.env.task`).

Info, every step: at its top level only what a real system measures or keeps
(:data:`SENSOR_INFO`: the F/T force, the joint state and the forward-kinematics pose, values
derived from the US image, time, the safety layer's event, the agent's last action and the
episode's bookkeeping); everything else under ``info["privileged"]`` (:data:`PRIVILEGED_INFO`:
the true target, the phantom's pose, PyBullet's contact, the occlusion and push flags, the
inputs of the reward and of success). Reward and success use privileged state (the
simulator is the referee); nothing that acts at test time may read it — only the privileged
controller, named as such (:class:`sonobot.baselines.scripted.PrivilegedController`), and
training-time targets. Two templates stand behind the US similarity
(:mod:`sonobot.ultrasound.templates`): the view at the phantom's true yaw and stiffness for
the reward and success (``info["privileged"]["us_similarity"]``), and a bank over the yaws the
phantom may lie at, at its nominal stiffness, for what acts (``info["us_similarity"]``,
``info["us_lateral_offset"]``): the phantom's identity is known, its drawn yaw and stiffness
are not.
``last_action`` is the action applied, clipped to the action space; ``force_peak`` the highest F/T
force magnitude over the step's control cycles (N), and ``safety_violation`` flags every step with a
control cycle above the force limit.

>>> import gymnasium as gym, sonobot.env
>>> env = gym.make("sonobot/UltrasoundScan-v0")
>>> obs, info = env.reset(seed=0)
>>> obs.shape, sorted(info)[:4], "target_position" in info, "target_position" in info["privileged"]
((128, 128, 3), ['contact_force', 'contact_ok', 'in_contact', 'is_success'], False, True)
>>> env.close()
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field, replace
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sonobot.control._validate import float_tuple
from sonobot.control.surface import FORCE_FRAMES
from sonobot.env.contact import ContactConfig, ForceContact
from sonobot.env.task import RewardConfig, SuccessConfig, contact_ok, reward_terms, stable_image
from sonobot.sim.camera import RENDERERS
from sonobot.sim.arm import ArmController, ControllerConfig
from sonobot.sim.motion import MOTION_KINDS, MotionConfig
from sonobot.sim.phantoms import PHANTOM_SETS, PhantomSpec, yaw_symmetry
from sonobot.sim.randomisation import RandomisationConfig, randomisation_config
from sonobot.sim.world import CameraConfig, InterferenceConfig, World, WorldConfig
from sonobot.ultrasound import TEMPLATE_FORCE_N, TemplateBank, TemplateMatcher, UltrasoundConfig, UltrasoundSimulator
from sonobot.ultrasound.templates import pressed_view, yaw_bank
from sonobot.utils.blas import single_blas_thread

OBS_MODES: tuple[str, ...] = ("rgb", "rgb_force_us")
INTERFERENCES: tuple[str, ...] = ("none", "occlusion", "push", "both")
N_CONTACT_RAYS = 16
MAX_TEMPLATES = 256
"""Templates kept per env (one per phantom, stiffness and yaw degree seen)."""
MAX_PHANTOM_MODELS = 8
"""US simulators and template banks kept per env (one per phantom seen: procedural phantoms are new at every reset)."""
US_STATE = ("coupled", "similarity", "coupled_fraction")
"""Components of the US state vector of obs_mode="rgb_force_us" (the similarity: the test-time one, info["us_similarity"])."""

SENSING_VERSION = 2
"""Version of what the env's info and observation give the acting side; cached results of
policies and controllers are keyed by it (2: the contact read from the F/T sensor, the US
similarity and lateral offset against the yaw bank at the nominal stiffness)."""

SENSOR_INFO: dict[str, str] = {
    "contact_force": "F/T force (N, world frame, 3-vector) the probe applies on the tissue, with the sensor's noise",
    "normal_force": "the pressing force, minus the F/T force's z component (N, >= 0)",
    "in_contact": "contact read from the F/T force with hysteresis (sonobot.env.contact.ForceContact)",
    "joint_positions": "the arm's joint angles (rad, 6)",
    "probe_position": "probe-face centre (m, world frame) from the arm's forward kinematics",
    "path_length": "probe path length (m) so far this episode, from the forward kinematics",
    "us_coupled": "whether the US image shows tissue (coupled contact)",
    "us_similarity": "relative MI of the US image with the best template of the yaw bank (0 without an image, at most 1)",
    "us_mi": "MI (nats) of the US image with that template",
    "us_lateral_offset": "where the probe sits along its array from that template's view (m, world 3-vector; zeros without an image)",
    "us_lateral_match": "the column profiles' correlation behind us_lateral_offset: how far to trust it (0 without an image)",
    "contact_ok": "a coupled US image with the measured normal force in the success band",
    "time_s": "simulated time (s) since the reset",
    "safety_violation": "the safety layer's stop this step (None: none)",
    "last_action": "the action applied last, clipped to the action space (env units; zeros after a reset)",
    "force_peak": "the highest F/T force magnitude (N) over the step's control cycles (the force read at reset after a reset)",
    "is_success": "the episode's success so far (bookkeeping for wrappers and Monitor; decided by the referee)",
    "privileged": "simulator state for the referee and the privileged controller only (PRIVILEGED_INFO)",
}
"""The top-level keys of the env's info and what each is: what a real system measures or keeps."""

PRIVILEGED_INFO: dict[str, str] = {
    "target_position": "the true target surface point (m, world frame)",
    "phantom_pose": "the phantom's pose: x, y (m, world) and yaw (rad)",
    "phantom_yaw_visible": "whether a camera can see the phantom's yaw (false on the rotationally symmetric dome)",
    "in_contact": "PyBullet's noise-free contact of probe and phantom",
    "occluded": "whether the scene camera's view is blocked now (interference)",
    "pushing": "whether the robot is being pushed now (interference)",
    "us_similarity": "relative MI of the US image with the template at the true yaw and stiffness: the success and reward input",
    "us_mi": "MI (nats) of the US image with that template",
    "imaging": "the success criterion holds at this step",
    "reward_terms": "the reward's terms of this step (Eq. 6-9 and the safety penalty)",
    "initial_distance": "distance (m) from the probe to the true target at the reset",
}
"""The keys of ``info["privileged"]`` and what each is."""


@dataclass(frozen=True)
class ScanConfig:
    """Options of :class:`UltrasoundScanEnv` (also accepted as keyword arguments)."""

    action_mode: str = "force"
    """"force" (F2D: desired contact force) or "position" (D2F: displacement increment)."""
    obs_mode: str = "rgb"
    """"rgb" (camera image only) or "rgb_force_us" (Dict: image, force, US state)."""
    phantom: str | PhantomSpec = "phantom1"
    """A built-in phantom name, "random" (one of the paper's three per episode), "any" (one of
    all built-in phantoms, the spine included), "procedural" or "procedural_heldout" (a procedural
    phantom per episode from the training or the held-out seeds, sonobot.sim.procedural) or a PhantomSpec."""
    motion: str = "static"
    """Phantom motion: "static", "moving", "breathing" or "lifting"."""
    interference: str = "none"
    """"none", "occlusion" (camera view blocked at times), "push" (robot pushed off) or "both"."""
    image_size: int = 128
    """Side (pixels) of the square camera image."""
    renderer: str = "tiny"
    """Camera renderer (sonobot.sim.camera.CameraConfig.renderer): "tiny", PyBullet's CPU renderer
    (the default, the shipped models' images), or "egl", OpenGL through PyBullet's EGL plugin (a
    GPU where its driver offers EGL, else software OpenGL); the images differ between the two."""
    agent_hz: float = 10.0
    """Agent decision rate (Hz); must divide the 240 Hz physics rate."""
    max_episode_seconds: float = 20.0
    """Time limit (s of simulated time): the paper's imaging time budget."""
    reward: RewardConfig = field(default_factory=RewardConfig)
    """Reward weights ω1..ω4 and the safety penalty."""
    success: SuccessConfig = field(default_factory=SuccessConfig)
    """Success criterion."""
    camera_pose: tuple[tuple[float, float, float], tuple[float, float, float]] | None = None
    """(eye, target) in metres, world frame, or None for the default view."""
    stiffness_range: tuple[float, float] | None = None
    """Draw the phantom stiffness (N/mm) per episode from this range (unknown to the agent)."""
    terminate_on_success: bool = False
    """End the episode at the first success (used in evaluation)."""
    force_noise_std: float = 0.05
    """F/T sensor noise (N per axis)."""
    force_frame: str = "world"
    """Frame of the desired force (F2D): "world" (the paper's) or "surface" (the press along the
    contact normal estimated from the measured force, :class:`~sonobot.sim.arm.ControllerConfig`)."""
    contact: ContactConfig = field(default_factory=ContactConfig)
    """Thresholds of the contact read from the F/T force (info["in_contact"])."""
    yaw_range_deg: float = 20.0
    """The phantom's yaw is drawn uniformly in ±yaw_range_deg (degrees) at every reset. 0 places
    every phantom square to the table with the same draws otherwise (its position is
    unchanged), which isolates what the yaw costs a policy (docs/results.md, Table I)."""
    randomisation: RandomisationConfig = field(default_factory=RandomisationConfig)
    """Domain randomisation drawn per reset (camera pose, lighting, colours, stiffness, friction;
    sonobot.sim.randomisation), all off by default; a table in TOML, ``--set env.randomisation.KEY=VALUE``."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "randomisation", randomisation_config(self.randomisation))
        if self.randomisation.stiffness_range is not None and self.stiffness_range is not None:
            raise ValueError("stiffness_range and randomisation.stiffness_range both draw the stiffness: set one")
        for name, allowed in (("action_mode", ("force", "position")), ("obs_mode", OBS_MODES), ("motion", MOTION_KINDS), ("interference", INTERFERENCES), ("force_frame", FORCE_FRAMES), ("renderer", tuple(RENDERERS))):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name} must be one of {allowed}, got {getattr(self, name)!r}")
        if not isinstance(self.image_size, (int, np.integer)) or not (16 <= self.image_size <= 512):
            raise ValueError(f"image_size must be an integer in [16, 512] pixels, got {self.image_size!r}")
        if not (isinstance(self.max_episode_seconds, (int, float)) and 0.1 <= self.max_episode_seconds <= 600):
            raise ValueError(f"max_episode_seconds must be in [0.1, 600] s, got {self.max_episode_seconds!r}")
        y = self.yaw_range_deg
        if isinstance(y, bool) or not (isinstance(y, (int, float)) and math.isfinite(y) and 0 <= y <= 180):
            raise ValueError(f"yaw_range_deg must be in [0, 180] degrees, got {y!r}")
        if not isinstance(self.contact, ContactConfig):
            raise ValueError(f"contact must be a ContactConfig (the F/T contact thresholds), got {type(self.contact).__name__}")
        if not isinstance(self.phantom, (str, PhantomSpec)):
            raise ValueError(f"phantom must be a name, one of {sorted(PHANTOM_SETS)} or a PhantomSpec, got {type(self.phantom).__name__}")
        if self.camera_pose is not None:
            pose = self.camera_pose
            if not (isinstance(pose, (tuple, list)) and len(pose) == 2):
                raise ValueError(f"camera_pose must be (eye, target), two (x, y, z) points in m, got {pose!r}")
            object.__setattr__(self, "camera_pose", tuple(float_tuple(v, f"camera_pose {part} (x, y, z m)", 3) for part, v in zip(("eye", "target"), pose)))
        if self.stiffness_range is not None:
            object.__setattr__(self, "stiffness_range", float_tuple(self.stiffness_range, "stiffness_range (lo, hi N/mm)", 2))
        n = self.force_noise_std
        if isinstance(n, bool) or not (isinstance(n, (int, float)) and math.isfinite(n) and 0 <= n <= 10):
            raise ValueError(f"force_noise_std must be in [0, 10] N, got {n!r}")
        if not isinstance(self.terminate_on_success, bool):
            raise ValueError(f"terminate_on_success must be True or False, got {self.terminate_on_success!r}")


def scan_config(config: ScanConfig | None, options: dict[str, Any]) -> ScanConfig:
    """`config` (default: ScanConfig()) with `options` replaced, as the env takes them; ValueError
    naming unknown options, and the config's own for bad values. Builds no world."""
    unknown = set(options) - set(ScanConfig.__dataclass_fields__)
    if unknown:
        raise ValueError(f"unknown option(s) {sorted(unknown)}; allowed: {sorted(ScanConfig.__dataclass_fields__)}")
    return replace(config or ScanConfig(), **options)


def _make_room(cache: dict, limit: int) -> None:
    """Drop the oldest entries of `cache` until one more fits under `limit`."""
    while len(cache) >= limit:
        cache.pop(next(iter(cache)))


class UltrasoundScanEnv(gym.Env):
    """Reach a soft phantom, press with a safe force and image the lesion, from RGB alone."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, render_mode: str | None = None, config: ScanConfig | None = None, **options: Any) -> None:
        self.cfg = scan_config(config, options)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        c = self.cfg
        cam = CameraConfig(width=c.image_size, height=c.image_size, renderer=c.renderer)
        if c.camera_pose is not None:
            eye, tgt = c.camera_pose
            cam = replace(cam, eye=tuple(eye), target=tuple(tgt))
        self.world_config = WorldConfig(
            phantom=c.phantom,
            camera=cam,
            motion=MotionConfig(kind=c.motion),
            interference=InterferenceConfig(occlusion=c.interference in ("occlusion", "both"), push=c.interference in ("push", "both")),
            stiffness_range=c.randomisation.stiffness_range or c.stiffness_range,
            randomisation=c.randomisation,
            sensor=replace(WorldConfig().sensor, force_noise_std=c.force_noise_std),
            yaw_range_deg=c.yaw_range_deg,
        )
        self.controller_config = ControllerConfig(action_mode=c.action_mode, agent_hz=c.agent_hz, force_frame=c.force_frame)
        self.controller_config.substeps(self.world_config.physics_hz)  # refuse a bad agent period now
        self.max_steps = max(1, int(round(c.max_episode_seconds * c.agent_hz)))
        self.hold_steps = max(1, int(math.ceil(c.success.hold_seconds * c.agent_hz - 1e-9)))
        bound = self.controller_config.action_bound
        self.action_space = spaces.Box(-bound, bound, shape=(3,), dtype=np.float32)
        image_space = spaces.Box(0, 255, shape=(c.image_size, c.image_size, 3), dtype=np.uint8)
        if c.obs_mode == "rgb":
            self.observation_space = image_space
        else:
            self.observation_space = spaces.Dict(
                {
                    "image": image_space,
                    "force": spaces.Box(-100.0, 100.0, shape=(3,), dtype=np.float32),
                    "us": spaces.Box(0.0, 10.0, shape=(len(US_STATE),), dtype=np.float32),
                }
            )
        self.us_config = UltrasoundConfig()
        self.world: World | None = None
        self.arm: ArmController | None = None
        self._us_sims: dict[tuple, UltrasoundSimulator] = {}
        self._matchers: dict[tuple, TemplateMatcher] = {}
        self._banks: dict[tuple, TemplateBank] = {}
        self._contact = ForceContact(c.contact)
        self.us_image = np.zeros(self.us_config.image_shape, dtype=np.uint8)
        self._force_trace: list[float] = []

    # ------------------------------------------------------------------ helpers
    def _ensure_world(self) -> None:
        if self.world is None:
            self.world = World(self.world_config, seed=0)
            self.arm = ArmController(self.world, self.controller_config)

    def _us_sim(self) -> UltrasoundSimulator:
        """The simulator of this phantom's geometry and interior (stiffness may vary per episode)."""
        spec = self.world.phantom
        key = (spec.name, spec.shape, spec.size, spec.regions, spec.bumps)
        if key not in self._us_sims:
            _make_room(self._us_sims, MAX_PHANTOM_MODELS)
            self._us_sims[key] = UltrasoundSimulator(spec, self.us_config, seed=0)
        return self._us_sims[key]

    def _matcher(self) -> TemplateMatcher:
        """The referee's template of this episode (privileged: it needs the true pose).

        The template is the view a probe with the env's orientation (lateral axis along
        world x, i.e. at minus the phantom's yaw in the phantom frame) gets when it presses
        the target with the nominal force, TEMPLATE_FORCE_N, on this phantom (its actual
        stiffness sets the indentation), as a pre-operative reference image would.
        """
        spec = self.world.phantom
        yaw_deg = int(round(math.degrees(-self.world.phantom_yaw)))
        key = (spec.name, spec.shape, spec.size, round(spec.stiffness, 2), yaw_deg)
        if key not in self._matchers:
            _make_room(self._matchers, MAX_TEMPLATES)  # random stiffness/yaw: bound the cache
            self._matchers[key] = TemplateMatcher(pressed_view(self._us_sim(), yaw_deg, TEMPLATE_FORCE_N, N_CONTACT_RAYS, spec))
        return self._matchers[key]

    def known_phantom(self) -> PhantomSpec:
        """The spec of the phantom on the table as a real system knows it: which phantom it is
        (its geometry and interior), at the stiffness it is made with; not its drawn yaw or
        stiffness (``stiffness_range``)."""
        if self.world_config.procedural_seeds is not None:  # drawn at the reset: as it is made
            return self.world.nominal_phantom
        name = self.world.phantom.name
        for spec in self.world_config.candidate_phantoms():
            if spec.name == name:
                return spec
        raise RuntimeError(f"the phantom {name!r} on the table is none of the env's candidates")  # World.reset draws from them

    def _bank(self) -> TemplateBank:
        """The test-time templates of this phantom: views over ±yaw_range_deg at its nominal
        stiffness (:func:`sonobot.ultrasound.templates.yaw_bank`); no true pose enters them."""
        spec = self.known_phantom()
        key = (spec.name, spec.shape, spec.size, spec.regions, spec.stiffness, spec.bumps)
        if key not in self._banks:
            _make_room(self._banks, MAX_PHANTOM_MODELS)
            self._banks[key] = yaw_bank(self._us_sim(), spec, self.cfg.yaw_range_deg, TEMPLATE_FORCE_N, N_CONTACT_RAYS)
        return self._banks[key]

    def _measure(self) -> dict[str, Any]:
        """Contact, US image, similarities from the current simulator state."""
        w = self.world
        force = self.arm.force
        normal = max(0.0, -float(force[2]))
        contact, T_probe = w.probe_view(N_CONTACT_RAYS)
        sim = self._us_sim()
        coupled = bool(sim.coupled(contact, normal, validate=False))
        if coupled:
            with single_blas_thread():  # 128x128 products: more threads only wait on busy cores
                sim.image(T_probe, contact, normal, out=self.us_image, validate=False)
                matcher, bank = self._matcher(), self._bank()
                weights = matcher.bin_weights(self.us_image)  # the image smoothed and binned once for both
                mi = float(matcher.similarity(self.us_image, weights=weights))
                seen = bank.match(self.us_image, weights=weights if matcher.same_sampling(bank.matchers[0]) else None)
            similarity = min(1.0, mi / matcher.self_similarity) if matcher.self_similarity > 0 else 0.0
            # the target's view lies `shift` columns over, so the probe sits -shift columns along its array
            lateral = (-seen.shift * self.us_config.pixel_spacing_m[1]) * T_probe[:3, 0]
            seen_similarity, seen_mi, match = seen.similarity, seen.mi, seen.correlation
        else:
            self.us_image[...] = 0
            mi = similarity = seen_similarity = seen_mi = match = 0.0
            lateral = np.zeros(3)  # not NaN: the env checkers compare infos for equality
        probe, target = self.arm.position.copy(), w.target_position()  # read once per step
        return {"force": force, "normal": normal, "contact": contact, "coupled": coupled, "similarity": similarity, "mi": mi,
                "seen_similarity": seen_similarity, "seen_mi": seen_mi, "lateral": lateral, "match": match,
                "in_contact": self._contact.update(force), "probe": probe, "target": target,
                "distance": float(np.linalg.norm(probe - target))}

    def _observation(self, m: dict[str, Any]):
        # the render is a view into the RGBA buffer; a contiguous copy (~10 us) pickles ~10x
        # faster, which is what a SubprocVecEnv worker does with every observation
        self._frame = np.ascontiguousarray(self.world.render())
        if self.cfg.obs_mode == "rgb":
            return self._frame
        us = np.array([float(m["coupled"]), m["seen_similarity"], float(np.mean(m["contact"]))], dtype=np.float32)
        return {"image": self._frame, "force": np.clip(m["force"], -100, 100).astype(np.float32), "us": np.clip(us, 0, 10)}

    def _info(self, m: dict[str, Any], terms: dict[str, float], violation: str | None) -> dict[str, Any]:
        """The step's info: :data:`SENSOR_INFO` at the top, :data:`PRIVILEGED_INFO` under "privileged"."""
        w = self.world
        privileged = {
            "target_position": m["target"],
            "phantom_pose": np.array([*w.phantom_position[:2], w.phantom_yaw]),
            "phantom_yaw_visible": self._yaw_visible,
            "in_contact": w.in_contact(),
            "occluded": bool(w.occluded),
            "pushing": bool(w.pushing),
            "us_similarity": m["similarity"],
            "us_mi": m["mi"],
            "imaging": self._imaging,
            "reward_terms": terms,
            "initial_distance": self._initial_distance,
        }
        return {
            "contact_force": np.asarray(m["force"], dtype=float).copy(),
            "normal_force": m["normal"],
            "in_contact": m["in_contact"],
            "joint_positions": w.joint_state()[0],
            "probe_position": m["probe"],
            "path_length": self._path_length,
            "us_coupled": m["coupled"],
            "us_similarity": m["seen_similarity"],
            "us_mi": m["seen_mi"],
            "us_lateral_offset": m["lateral"],
            "us_lateral_match": m["match"],
            "contact_ok": bool(self._window_ok[-1]) if self._window_ok else False,
            "time_s": self._steps / self.cfg.agent_hz,
            "safety_violation": violation,
            "last_action": self._last_action,  # replaced, never changed in place
            "force_peak": self._force_peak,
            "is_success": self._succeeded,
            "privileged": privileged,
        }

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._ensure_world()
        self.world.reset(rng=self.np_random)
        self._yaw_visible = yaw_symmetry(self.world.phantom) > 0  # the phantom is drawn at reset
        self.arm.reset()
        self._steps = 0
        self._us_sum = 0.0
        self._window_ok: deque[bool] = deque(maxlen=self.hold_steps)
        self._window_sim: deque[float] = deque(maxlen=self.hold_steps)
        self._imaging = False
        self._succeeded = False
        self._path_length = 0.0
        self._last_action = np.zeros(3)
        self._force_peak = float(np.linalg.norm(self.arm.force))
        self._force_trace = []
        self._contact.reset()
        m = self._measure()
        self._initial_distance = m["distance"]
        terms = reward_terms(self.cfg.reward, self._initial_distance, False, 0.0, 0.0, False)
        return self._observation(m), self._info(m, terms, None)

    def step(self, action):
        if self.world is None:
            raise RuntimeError("call reset() before step()")
        report = self.arm.apply(action)  # raises ValueError on a non-finite or complex action, before moving
        self._last_action = report.action  # the action applied, clipped to the action space
        self._force_peak = report.max_force
        self._steps += 1
        self._path_length += report.path_length
        m = self._measure()
        self._window_ok.append(contact_ok(self.cfg.success, m["coupled"], m["normal"]))
        self._window_sim.append(m["similarity"])
        self._imaging = stable_image(self.cfg.success, list(self._window_ok), list(self._window_sim), self.hold_steps)
        self._succeeded |= self._imaging
        if m["coupled"]:
            self._us_sum += self.cfg.reward.w_us
        distance = m["distance"]
        # a trip, or a cycle above the force limit while the retraction is latched: every such step is flagged
        violation = report.safety_event or ("force_limit" if report.cycles_over_limit else None)
        terms = reward_terms(self.cfg.reward, distance, m["coupled"], m["similarity"], self._us_sum, violation is not None)
        reward = float(sum(terms.values()))
        self._force_trace.append(m["normal"])
        terminated = violation is not None or (self.cfg.terminate_on_success and self._succeeded)
        truncated = not terminated and self._steps >= self.max_steps
        return self._observation(m), reward, terminated, truncated, self._info(m, terms, violation)

    def render(self):
        if self.render_mode != "rgb_array" or self.world is None:
            return None
        from sonobot.env.render import compose_frame

        return compose_frame(self._frame, self.us_image, self._force_trace, self.cfg.success)

    def close(self) -> None:
        if self.world is not None:
            self.world.close()
            self.world = None
            self.arm = None
