"""Target templates: the view the agent should reach, simulated or supplied by the user.

The paper compares the live image with a segmented pre-operative image of the target. Here the
default template is the simulator's own image at the target view (:func:`target_pose`: probe
vertical above the target centre, lateral axis along phantom x, pressed with
`TEMPLATE_FORCE_N`); a user can load their own image with :func:`load_template`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sonobot.sim.phantoms import PhantomSpec, get_phantom
from sonobot.ultrasound.config import UltrasoundConfig
from sonobot.ultrasound.simulator import UltrasoundSimulator, target_pose

TEMPLATE_FORCE_N = 8.0
"""Normal force (N) of the template view: well inside the saturated coupling range."""


def template_pose(phantom: PhantomSpec | str, normal_force: float = TEMPLATE_FORCE_N) -> np.ndarray:
    """Pose (4x4, phantom frame) of the template view: the target view with the face pressed
    into the surface by the static indentation normal_force / stiffness."""
    spec = get_phantom(phantom)
    return target_pose(spec, indent_m=normal_force / spec.stiffness_n_per_m)


def template(
    phantom: PhantomSpec | str,
    config: UltrasoundConfig | None = None,
    *,
    seed: int = 0,
    normal_force: float = TEMPLATE_FORCE_N,
) -> np.ndarray:
    """The simulated target view (H, W) uint8 of a phantom, face fully in contact.

    `seed` is the speckle seed: use the simulator's seed to get exactly the image it gives at
    :func:`template_pose`."""
    sim = UltrasoundSimulator(phantom, config, seed=seed)
    contact = np.ones(sim.config.contact_rays, dtype=bool)
    return sim.image(template_pose(sim.phantom, normal_force), contact, normal_force)
