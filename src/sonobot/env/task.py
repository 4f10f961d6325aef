"""The imaging task: reward terms (paper Eq. 6-9), safety penalty, success criterion.

Pure functions of the quantities the environment measures, so they are tested without a
simulator (the dm_control pattern: the task reads the physics, it does not own it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class RewardConfig:
    """Weights of the reward terms. Defaults and the reason for each are below."""

    w_distance: float = 5.0
    """ω1 of Eq. 6 (per metre): R_distance = −ω1 ‖p_probe − p_target‖. Typical start
    distances are 0.05-0.2 m, so the dense term is −0.25..−1 per step at the start and
    fades to 0 on target: it guides the approach without swamping the imaging terms."""
    w_us: float = 0.5
    """ω2 of Eq. 7: reward per step while a US image exists (coupled contact). Makes
    touching the phantom worth more than hovering beside it (0.5 > ω1 · 0.1 m)."""
    w_lesion: float = 2.0
    """ω3 of Eq. 8: times the mutual information between US image and template, divided
    by the template's MI with itself (so the term lies in [0, ω3] whatever the phantom's
    contrast). The largest positive term on target, so sliding to the lesion pays."""
    w_maintain: float = 0.002
    """ω4 of Eq. 9: times Σ R_US over the episode so far. Grows while contact is kept,
    so holding a stable image is worth more the longer it lasts (after 10 s in contact at
    10 Hz: 0.002 · 100 · 0.5 = 0.1 per step); small, so it never outweighs ω3."""
    safety_penalty: float = 50.0
    """Subtracted once, and the episode ends, when the force exceeds the limit or the
    probe leaves the workspace: "harsh" — more than any episode's positive reward."""

    def __post_init__(self) -> None:
        for name in ("w_distance", "w_us", "w_lesion", "w_maintain", "safety_penalty"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and 0.0 <= v <= 1e4):
                raise ValueError(f"RewardConfig.{name} must be in [0, 1e4], got {v!r}")


@dataclass(frozen=True)
class SuccessConfig:
    """A stable US image of the target: what counts as success."""

    min_force: float = 3.0
    """Lower end (N) of the safe force band (normal force): below it coupling is weak."""
    max_force: float = 18.0
    """Upper end (N) of the safe force band; below the 20 N hard limit."""
    similarity_threshold: float = 0.65
    """Relative MI (MI / MI of the template with itself), averaged over the hold window, above
    which the view shows the target. Measured with the privileged controller held at offsets
    (steps 70-90, seeds 0-2, docs/results.md): on target 0.73-0.87 (phantom means), 5 mm off
    0.47-0.79, 10 mm off 0.34-0.70, 20 mm off 0.29-0.58: the threshold accepts the lesion in
    the image within roughly 5-10 mm along the array and 3-5 mm across it."""
    hold_seconds: float = 1.0
    """How long (s of simulated time) all conditions must hold without a break."""

    def __post_init__(self) -> None:
        if not (0.0 <= self.min_force < self.max_force <= 100.0):
            raise ValueError(f"SuccessConfig force band must satisfy 0 <= min_force < max_force <= 100 N, got {(self.min_force, self.max_force)}")
        if not (math.isfinite(self.similarity_threshold) and self.similarity_threshold >= 0):
            raise ValueError(f"SuccessConfig.similarity_threshold must be >= 0, got {self.similarity_threshold!r}")
        if not (0.0 <= self.hold_seconds <= 60.0):
            raise ValueError(f"SuccessConfig.hold_seconds must be in [0, 60] s, got {self.hold_seconds!r}")


def reward_terms(cfg: RewardConfig, distance: float, coupled: bool, similarity: float, us_sum: float, safety_violation: bool) -> dict[str, float]:
    """The reward terms of one step.

    distance: ‖p_probe − p_target‖ (m); coupled: a US image exists; similarity: MI of the
    image with the template (0 without an image); us_sum: Σ R_US over the episode up to and
    including this step; safety_violation: the safety layer tripped this step.
    """
    r_us = cfg.w_us if coupled else 0.0
    return {
        "distance": -cfg.w_distance * float(distance),
        "us": r_us,
        "lesion": cfg.w_lesion * float(similarity) if coupled else 0.0,
        "maintain": cfg.w_maintain * float(us_sum),
        "safety": -cfg.safety_penalty if safety_violation else 0.0,
    }


def contact_ok(cfg: SuccessConfig, coupled: bool, normal_force: float) -> bool:
    """Whether this step has a coupled US image with the force in the safe band."""
    return bool(coupled and cfg.min_force <= normal_force <= cfg.max_force)


def stable_image(cfg: SuccessConfig, window_ok: list[bool], window_similarity: list[float], hold_steps: int) -> bool:
    """Success: the last `hold_steps` steps all had contact_ok and their mean similarity is
    at least the threshold (the similarity of single frames fluctuates with speckle)."""
    if len(window_ok) < hold_steps or not all(window_ok[-hold_steps:]):
        return False
    return float(sum(window_similarity[-hold_steps:])) / hold_steps >= cfg.similarity_threshold
