"""Domain randomisation: what a reset may draw of the world beyond the phantom's pose and motion.

:class:`RandomisationConfig` holds one range per quantity (camera pose, lighting, colours,
stiffness, friction), all off by default; a world (``WorldConfig.randomisation``, set from the
env's ``ScanConfig.randomisation``) draws them at every reset from the generator the reset is
given (the env's seeded ``np_random``), after every draw it made before randomisation existed, so
that a world with randomisation off makes exactly the draws, and the episodes, it made before.
:func:`draw` makes the draws; :class:`~sonobot.sim.world.World` applies them.

From the command line, e.g. ``sonobot evaluate --set env.randomisation.camera_eye_m=0.15`` or, in a
TOML file, a table ``[env.randomisation]``; ``sonobot train --randomise camera_eye_m=0.15`` (``sonobot collect`` too).

>>> cfg = RandomisationConfig(camera_roll_deg=10.0, friction_range=(0.05, 0.5))
>>> d = draw(np.random.default_rng(0), cfg, (0.6, -0.3, 0.4), (0.32, 0.0, 0.07), (0.0, 0.0, 1.0), 45.0)
>>> d == draw(np.random.default_rng(0), cfg, (0.6, -0.3, 0.4), (0.32, 0.0, 0.07), (0.0, 0.0, 1.0), 45.0), 0.05 <= d["friction"] <= 0.5
(True, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from sonobot.control._validate import float_tuple, in_range
from sonobot.sim.phantoms import STIFFNESS_RANGE_N_PER_MM

LIMITS: dict[str, float] = {"camera_eye_m": 0.3, "camera_target_m": 0.1, "camera_roll_deg": 30.0, "camera_fov_deg": 20.0,
                            "colour_jitter": 0.3}
"""The largest value each half range accepts."""
FRICTION_LIMITS = (0.0, 2.0)
"""Friction coefficients a friction range may span."""
LIGHT_AMBIENT, LIGHT_DIFFUSE, LIGHT_SPECULAR = (0.35, 0.85), (0.15, 0.6), (0.0, 0.3)
"""Ranges of TinyRenderer's ambient, diffuse and specular coefficients drawn with ``lighting``
(its defaults: 0.6, 0.35, 0.05)."""
LIGHT_COLOUR = (0.75, 1.0)
"""Range of each channel of the light's colour (RGB in [0, 1])."""
LIGHT_ELEVATION_DEG = (25.0, 90.0)
"""Range (degrees above the table) of the direction the light comes from; its azimuth is drawn
over the full circle."""


@dataclass(frozen=True)
class RandomisationConfig:
    """Ranges drawn at every reset (uniformly, from the reset's generator); all off by default."""

    camera_eye_m: float = 0.0
    """Half range (m) of the offset of the camera's eye, per world axis (the issue's range: 0.15); at most 0.3."""
    camera_target_m: float = 0.0
    """Half range (m) of the offset of the point it looks at, per world axis (0.05); at most 0.1."""
    camera_roll_deg: float = 0.0
    """Half range (degrees) of the camera's roll about its optical axis (10); at most 30."""
    camera_fov_deg: float = 0.0
    """Half range (degrees) of the change of its vertical field of view (10); at most 20."""
    lighting: bool = False
    """Draw TinyRenderer's light: direction (LIGHT_ELEVATION_DEG), colour (LIGHT_COLOUR) and its
    ambient, diffuse and specular coefficients (LIGHT_AMBIENT, LIGHT_DIFFUSE, LIGHT_SPECULAR)."""
    colour_jitter: float = 0.0
    """Half range of an offset of each RGB channel (0-1 scale) of the table's and of the phantom's
    colour, drawn apart for each; at most 0.3."""
    stiffness_range: tuple[float, float] | None = None
    """Draw the phantom's stiffness (N/mm) from this range (the issue's: 0.5-10); within 0.2-50.
    Replaces the env's own ``stiffness_range``, which may not be set with it."""
    friction_range: tuple[float, float] | None = None
    """Draw the phantom's friction coefficient (probe on couplant and gel) from this range (the
    issue's: 0.05-0.5) in place of its spec's; within 0-2."""

    def __post_init__(self) -> None:
        for name, high in LIMITS.items():
            in_range(getattr(self, name), f"randomisation.{name}", 0.0, high)
        if not isinstance(self.lighting, bool):
            raise ValueError(f"randomisation.lighting must be true or false, got {self.lighting!r}")
        for name, (low, high), unit in (("stiffness_range", STIFFNESS_RANGE_N_PER_MM, " N/mm"), ("friction_range", FRICTION_LIMITS, "")):
            value = getattr(self, name)
            if value is None:
                continue
            lo, hi = float_tuple(value, f"randomisation.{name} (lo, hi{unit})", 2)
            if not (low <= lo <= hi <= high):
                raise ValueError(f"randomisation.{name} must satisfy {low:g} <= lo <= hi <= {high:g}{unit}, got {value!r}")
            object.__setattr__(self, name, (lo, hi))

    @property
    def camera(self) -> bool:
        """Whether any of the camera's pose or field of view is drawn."""
        return any((self.camera_eye_m, self.camera_target_m, self.camera_roll_deg, self.camera_fov_deg))

    @property
    def active(self) -> bool:
        """Whether a reset draws anything of it (the stiffness aside: the world draws it where it drew the old range)."""
        return self.camera or self.lighting or bool(self.colour_jitter) or self.friction_range is not None


def randomisation_config(value: Any) -> RandomisationConfig:
    """`value` as a RandomisationConfig: one already, or a table (dict) of its fields as a TOML file
    or ``--set env.randomisation.KEY=VALUE`` gives it; ValueError naming an unknown or bad field."""
    if isinstance(value, RandomisationConfig):
        return value
    if not isinstance(value, dict):
        raise ValueError(f"randomisation must be a table of {sorted(f.name for f in fields(RandomisationConfig))}, got {value!r}")
    from sonobot.config import from_dict

    return from_dict(RandomisationConfig, value, prefix="randomisation.")


def add_randomise_argument(parser) -> None:
    """``--randomise KEY=VALUE`` (repeatable) of the commands that build envs (train, collect)."""
    parser.add_argument("--randomise", action="append", default=None, metavar="KEY=VALUE",
                        help="domain randomisation drawn per reset (repeatable), a field of sonobot.sim.randomisation.RandomisationConfig: "
                             "e.g. --randomise camera_eye_m=0.15 --randomise lighting=true --randomise 'friction_range=[0.05, 0.5]'")


def randomisation_from_assignments(assignments: list[str]) -> dict:
    """The env option ``randomisation`` that ``--randomise`` assignments give: every field, checked
    now (ValueError naming a bad one), as the table a run.json or dataset manifest records."""
    import json
    from dataclasses import asdict

    from sonobot.config import parse_value, split_assignment

    table = asdict(randomisation_config({k: parse_value(v) for k, v in map(split_assignment, assignments)}))
    return json.loads(json.dumps(table))  # ranges as lists, as a manifest read back holds them


def _rolled_up(eye: np.ndarray, target: np.ndarray, up: np.ndarray, roll: float) -> np.ndarray:
    """`up` turned by `roll` radians about the optical axis (eye to target; Rodrigues' formula)."""
    k = (target - eye) / np.linalg.norm(target - eye)
    return up * math.cos(roll) + np.cross(k, up) * math.sin(roll) + k * np.dot(k, up) * (1 - math.cos(roll))


def draw(rng: np.random.Generator, cfg: RandomisationConfig, eye, target, up, fov_deg: float) -> dict[str, Any]:
    """One reset's draws of `cfg` from `rng`, around the camera's pose (eye, target, up: m and a
    vector, world frame) and field of view (degrees): a dict with "camera" (eye, target, up,
    fov_deg) where the camera is drawn, "light" (TinyRenderer's getCameraImage keywords),
    "table_rgb_offset" and "phantom_rgb_offset" (offsets the world adds to its colours) where colours are, "friction" where friction is. No draw for
    an option that is off."""
    out: dict[str, Any] = {}
    if cfg.camera:
        eye = np.asarray(eye, float) + rng.uniform(-cfg.camera_eye_m, cfg.camera_eye_m, 3)
        target = np.asarray(target, float) + rng.uniform(-cfg.camera_target_m, cfg.camera_target_m, 3)
        roll = math.radians(rng.uniform(-cfg.camera_roll_deg, cfg.camera_roll_deg))
        fov = float(fov_deg) + rng.uniform(-cfg.camera_fov_deg, cfg.camera_fov_deg)
        out["camera"] = (tuple(eye.tolist()), tuple(target.tolist()), tuple(_rolled_up(eye, target, np.asarray(up, float), roll).tolist()), fov)
    if cfg.lighting:
        azimuth, elevation = rng.uniform(0, 2 * math.pi), math.radians(rng.uniform(*LIGHT_ELEVATION_DEG))
        out["light"] = {"lightDirection": [math.cos(elevation) * math.cos(azimuth), math.cos(elevation) * math.sin(azimuth), math.sin(elevation)],
                        "lightColor": rng.uniform(*LIGHT_COLOUR, 3).tolist(), "lightAmbientCoeff": float(rng.uniform(*LIGHT_AMBIENT)),
                        "lightDiffuseCoeff": float(rng.uniform(*LIGHT_DIFFUSE)), "lightSpecularCoeff": float(rng.uniform(*LIGHT_SPECULAR))}
    if cfg.colour_jitter:
        j = cfg.colour_jitter
        out["table_rgb_offset"], out["phantom_rgb_offset"] = (tuple(rng.uniform(-j, j, 3).tolist()) for _ in range(2))
    if cfg.friction_range is not None:
        out["friction"] = float(rng.uniform(*cfg.friction_range))
    return out
