"""Policy-independent safety layer, pure numpy.

Whatever the agent outputs, the robot is protected by three checks that do not depend
on the policy: actions are refused when non-finite and clipped to the action space
(the paper's desired forces lie in [-15, 15] N per axis, Section II-C); the probe
speed is bounded by the paper's 3 cm/s; and a contact force above a limit or a probe
leaving its workspace box latches a straight-up retraction, after which the episode
should end. Forces are those the probe applies on the environment (N, world frame);
positions are the probe face (x, y, z) in metres, world frame.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from sonobot.control._validate import clamp_norm, finite_array, finite_scalar, float_tuple

Vector3 = tuple[float, float, float]


@dataclass(frozen=True)
class SafetyConfig:
    """Limits of the safety layer. Defaults suit sonobot's scene: a UR3 with its base at the
    world origin scanning phantoms placed around (0.33, 0) m on a table whose top is z = 0."""

    force_limit: float = 20.0
    """Largest contact-force magnitude |F| (N) before retraction, > 0 (actions reach 15 N per axis)."""

    max_speed: float = 0.03
    """Largest probe speed (m/s), > 0 (paper: 3 cm/s); bounds each step of :func:`clamp_step`."""

    workspace_low: Vector3 = (0.14, -0.22, 0.0)
    """Lower corner (x, y, z) of the allowed probe-face box, metres, world frame."""

    workspace_high: Vector3 = (0.52, 0.22, 0.30)
    """Upper corner (x, y, z) of the allowed probe-face box, metres, world frame; > workspace_low."""

    retract_distance: float = 0.05
    """Height (m) the probe climbs straight up after a trip, >= 0."""

    retract_speed: float = 0.03
    """Speed (m/s) of the retraction along world +z, > 0."""

    press_stop_fraction: float = 0.85
    """Fraction of force_limit, in (0, 1], above which the controller stops moving the probe
    further along the measured force (into what it presses): 17 N of the 20 N limit, so the
    controller's own force peaks stay under the limit whatever the action. The privileged
    controller, which presses at ~12 N (at most 15.6 N in any control cycle, seeds 0-7 on
    every phantom set), never reaches it."""

    floor_tolerance: float = 0.002
    """Depth (m) below workspace_low's z that the measured probe face may reach without a
    workspace trip, >= 0: workspace_low's z is the table top, and a probe that only touches
    the table sinks up to ~1 mm into the simulated rigid contact. The command itself never
    goes below the table top; pressing on the table trips the force limit instead."""

    floor_slowdown: float = 0.01
    """Height (m) above workspace_low's z within which the commanded downward speed falls in
    proportion to the height (to floor_min_speed at the table top), >= 0 (0: no slowdown): a probe
    that reaches the table meets it slowly instead of at the speed limit."""

    floor_min_speed: float = 0.003
    """Downward speed (m/s) still allowed at the table top, > 0."""

    def __post_init__(self) -> None:
        low = float_tuple(self.workspace_low, "workspace_low", 3)
        high = float_tuple(self.workspace_high, "workspace_high", 3)
        if not all(lo < hi for lo, hi in zip(low, high)):
            raise ValueError(f"SafetyConfig.workspace_high must exceed workspace_low on every axis, got low={low}, high={high}")
        object.__setattr__(self, "workspace_low", low)
        object.__setattr__(self, "workspace_high", high)
        for name, strict in (("force_limit", True), ("max_speed", True), ("retract_distance", False),
                             ("retract_speed", True), ("press_stop_fraction", True), ("floor_tolerance", False),
                             ("floor_slowdown", False), ("floor_min_speed", True)):
            object.__setattr__(self, name, finite_scalar(getattr(self, name), f"SafetyConfig.{name}", low=0.0, strict=strict))
        if self.press_stop_fraction > 1.0:
            raise ValueError(f"SafetyConfig.press_stop_fraction must be in (0, 1], got {self.press_stop_fraction}")


class SafetyReason(str, enum.Enum):
    """Why the safety layer tripped."""

    FORCE_LIMIT = "force_limit"
    """|F| exceeded ``SafetyConfig.force_limit``."""

    WORKSPACE = "workspace"
    """The probe face left the workspace box."""


@dataclass(frozen=True)
class SafetyEvent:
    """A safety trip, as returned by :meth:`SafetyMonitor.check`."""

    reason: SafetyReason
    """What tripped."""

    message: str
    """Human-readable explanation with the measured value and the limit."""

    force: Vector3
    """Contact force (N, world frame) at the trip."""

    position: Vector3
    """Probe-face position (x, y, z) in metres, world frame, at the trip."""


def validate_action(action: object, low: object, high: object) -> np.ndarray:
    """Refuse a non-finite or mis-shaped action, clip a finite one to ``[low, high]``.

    Args:
        action: the agent's action (e.g. desired force, N, world frame).
        low, high: bounds, scalars or arrays of the action's shape (e.g. -15 and 15 N).

    Returns:
        The clipped action as a new float64 array.

    Raises:
        ValueError: if the action has a wrong shape, is not numeric (complex numbers
            included: their imaginary part would be dropped), or holds NaN/inf
            (the robot must then not be moved), or if ``low > high`` anywhere.
    """
    lo, hi = np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64)
    if np.isnan(lo).any() or np.isnan(hi).any() or (lo > hi).any():
        raise ValueError(f"action bounds must satisfy low <= high, got low={lo.tolist()}, high={hi.tolist()}")
    try:
        raw = np.asarray(action)
        if np.iscomplexobj(raw):
            raise ValueError(f"action must be real numbers, got the complex {raw.tolist()!r}; refused, robot not moved")
        a = np.asarray(raw, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        if "complex" in str(exc):
            raise
        raise ValueError(f"action must be numeric, got {action!r}; refused, robot not moved") from exc
    expected = np.broadcast_shapes(lo.shape, hi.shape)
    if expected != () and a.shape != expected:
        raise ValueError(f"action must have shape {expected}, got shape {a.shape}; refused, robot not moved")
    if not np.isfinite(a).all():
        raise ValueError(f"non-finite action {a.tolist()} refused, robot not moved")
    return np.clip(a, lo, hi)


def clamp_step(delta: np.ndarray, dt: float, max_speed: float) -> np.ndarray:
    """Limit a Cartesian displacement for one step to ``max_speed * dt`` (direction kept).

    For the position-mode (D2F) baseline, whose action is a bounded probe displacement.

    Args:
        delta: displacement (m), shape (3,), world frame.
        dt: step duration (s), > 0.
        max_speed: largest speed (m/s), > 0.

    Returns:
        The (possibly shortened) displacement (m), a new array.
    """
    delta = finite_array(delta, "delta", (3,))
    dt = finite_scalar(dt, "dt", low=0.0, strict=True)
    max_speed = finite_scalar(max_speed, "max_speed", low=0.0, strict=True)
    return clamp_norm(delta, max_speed * dt)[0].copy()


class SafetyMonitor:
    """Watches contact force and probe position; on a violation latches a retraction.

    Life cycle: :meth:`check` every control step. The first violation returns a
    :class:`SafetyEvent` and latches :attr:`tripped`; from then on :attr:`retracting` is
    true and :meth:`retract_velocity` gives the straight-up velocity to command, until the
    positions passed to :meth:`check` show the probe has climbed ``retract_distance``
    above the trip point (or reached the workspace ceiling), when
    :attr:`done_retracting` becomes true. Only :meth:`reset` clears the latch. If the
    probe cannot climb (blocked), the retraction never completes: end the episode on
    :attr:`tripped` and let the time limit stop it.
    """

    def __init__(self, config: SafetyConfig | None = None) -> None:
        self.config = config if config is not None else SafetyConfig()
        self._low = np.asarray(self.config.workspace_low) - np.array([0.0, 0.0, self.config.floor_tolerance])
        self._high = np.asarray(self.config.workspace_high)
        self.reset()

    def reset(self) -> None:
        """Clear the latch (new episode)."""
        self._event: SafetyEvent | None = None
        self._trip_height = 0.0
        self._done = False

    @property
    def press_stop_force(self) -> float:
        """|F| (N) above which the controller presses no further: press_stop_fraction of force_limit."""
        return self.config.press_stop_fraction * self.config.force_limit

    @property
    def event(self) -> SafetyEvent | None:
        """The latched trip, or ``None`` if none since :meth:`reset`."""
        return self._event

    @property
    def tripped(self) -> bool:
        """Whether a violation occurred since :meth:`reset`."""
        return self._event is not None

    @property
    def retracting(self) -> bool:
        """Whether the probe should currently retract (tripped, retraction not complete)."""
        return self.tripped and not self._done

    @property
    def done_retracting(self) -> bool:
        """Whether the latched retraction has covered its distance."""
        return self.tripped and self._done

    def check(self, force_world: np.ndarray, probe_position: np.ndarray, validate: bool = True) -> SafetyEvent | None:
        """Check one sample; return a new :class:`SafetyEvent` on the step that trips, else ``None``.

        Args:
            force_world: contact force the probe applies on the environment (N), shape (3,), world frame.
            probe_position: probe-face position (x, y, z) in metres, world frame.
            validate: check the inputs (default); the control loop passes False for the
                simulator's own float64 arrays (hot path).

        Raises:
            ValueError: if either input is not a finite 3-vector.
        """
        if validate:
            force = finite_array(force_world, "force_world", (3,))
            position = finite_array(probe_position, "probe_position", (3,))
        else:
            force, position = force_world, probe_position
        cfg = self.config
        if self.tripped:
            climbed = position[2] - self._trip_height
            if climbed >= cfg.retract_distance or position[2] >= cfg.workspace_high[2]:
                self._done = True
            return None
        magnitude = math.sqrt(float(force @ force))
        if magnitude > cfg.force_limit:
            reason = SafetyReason.FORCE_LIMIT
            message = f"contact force |F| = {magnitude:.3g} N exceeds the {cfg.force_limit:g} N limit"
        elif (position < self._low).any() or (position > self._high).any():  # floor_tolerance below the table top
            reason = SafetyReason.WORKSPACE
            message = (
                f"probe at {np.round(position, 4).tolist()} m left the workspace box "
                f"{list(cfg.workspace_low)} .. {list(cfg.workspace_high)} m"
            )
        else:
            return None
        self._event = SafetyEvent(reason, message, tuple(force.tolist()), tuple(position.tolist()))
        self._trip_height = float(position[2])
        self._done = cfg.retract_distance == 0.0 or position[2] >= cfg.workspace_high[2]
        return self._event

    def retract_velocity(self) -> np.ndarray:
        """Probe velocity (m/s, world frame) to command: ``(0, 0, retract_speed)`` while
        :attr:`retracting`, zeros otherwise."""
        if self.retracting:
            return np.array([0.0, 0.0, self.config.retract_speed])
        return np.zeros(3)

    def clamp_step(self, delta: np.ndarray, dt: float) -> np.ndarray:
        """:func:`clamp_step` with this monitor's ``max_speed``."""
        return clamp_step(delta, dt, self.config.max_speed)
