"""The robot-side control chain that turns an agent action into joint torques.

F2D ("force", the paper's Section II-C): desired contact force F_c (N, world frame) →
admittance law (Eq. 10) → probe-face position correction → analytic IK → joint targets
→ inverse dynamics + PD (Eq. 12-13) → joint torques (PyBullet's motors disabled,
torques clamped to the UR3 limits). D2F ("position", the baseline): the action is a
bounded probe displacement increment executed by the same IK → ID → PD chain without
the admittance law. Both run at the physics rate; the agent acts every
``physics_hz / agent_hz`` physics steps. The safety layer (force limit with retraction,
speed limit, workspace box, non-finite actions refused) sits below any policy.

The numerical parts are the pure-numpy modules of :mod:`sonobot.control`; this module
only connects them to a :class:`~sonobot.sim.world.World`.
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from sonobot.control.admittance import Admittance, AdmittanceParams
from sonobot.control.dynamics import PDGains, computed_torque
from sonobot.control.kinematics import IKError, fk, flange_from_tool, ik_nearest, jacobian
from sonobot.control.limits import UR3_LIMITS
from sonobot.control.safety import SafetyConfig, SafetyMonitor, validate_action
from sonobot.control.surface import DEFAULT_MAX_TILT_DEG, DEFAULT_MIN_FORCE, FORCE_FRAMES, surface_command_unchecked
from sonobot.sim import urdf
from sonobot.sim.world import World

ActionMode = Literal["force", "position"]
ACTION_MODES: tuple[str, ...] = ("force", "position")
ForceFrame = Literal["world", "surface"]

# probe face in the flange (tool0) frame: along the flange axis, z flipped (points back out)
T_FLANGE_FACE = np.array(
    [[1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, -1.0, urdf.PROBE.sensor_length + urdf.PROBE.probe_length], [0.0, 0.0, 0.0, 1.0]]
)
SPEED_LIMIT = 0.03
"""The paper's probe speed limit (m/s); the measured probe speed never exceeds it."""
COMMANDED_SPEED_LIMIT = 0.027
"""Commanded speed limit (m/s): 10% under SPEED_LIMIT, the margin the joint PD's tracking
error needs when a command reverses (measured: <= 7% overshoot at PD_NATURAL_FREQUENCY)."""
ADMITTANCE_DAMPING = (500.0, 500.0, 60.0)
"""B of Eq. 10 (N·s/m) per world axis, tuned with ``sonobot experiment force-tracking``
(M = 1 kg, K = 0). Lateral 500: the largest per-axis action (15 N) gives the paper's
3 cm/s, so the invisible hand is proportional over the whole action range. Normal 60: a
moving surface (breathing, 10 mm at 0.25 Hz, peaks at 16 mm/s) is followed with a force
error of only B·v ≈ 1 N, against 8 N at B = 500 (measured std 0.65 N against 4.6 N);
the contact loop's time constant B/k_env is then 10-60 ms on 1-6 N/mm, still slower than
the 25 ms joint PD, so no oscillation (overshoot ≤ 5% at 6 N/mm). In free space the z
speed saturates at the commanded limit for |F_z| ≥ 1.6 N."""
PD_NATURAL_FREQUENCY = 40.0
"""Joint PD natural frequency (rad/s, critically damped): Kp = 1600, Kd = 80; ω·dt = 0.17 at 240 Hz."""
WORKSPACE_LOW = SafetyConfig.workspace_low
WORKSPACE_HIGH = SafetyConfig.workspace_high
"""The probe-face workspace box (m, world frame): the phantom placement area with margin."""
FACE_ORIENTATION = np.eye(3)
"""Desired probe-face orientation (world frame): probe axis normal to the table, pointing down."""


@dataclass(frozen=True)
class ControllerConfig:
    """The action interface and the control chain below it."""

    action_mode: ActionMode = "force"
    """"force" (F2D: action = desired contact force) or "position" (D2F: action = displacement increment)."""
    agent_hz: float = 10.0
    """Agent decision rate (Hz); physics_hz / agent_hz must be a whole number."""
    max_force: float = 15.0
    """Action bound (N) per axis in force mode (paper: ±15 N)."""
    max_step: float = 0.003
    """Action bound (m) per axis per agent step in position mode (3 mm at 10 Hz = 3 cm/s)."""
    admittance: AdmittanceParams = field(default_factory=lambda: AdmittanceParams(damping=ADMITTANCE_DAMPING, max_speed=COMMANDED_SPEED_LIMIT))
    """Admittance law (Eq. 10) parameters and the commanded probe speed limit."""
    gains: PDGains = field(default_factory=lambda: PDGains.critically_damped(PD_NATURAL_FREQUENCY))
    """Joint PD gains of the computed-torque law (Eq. 13)."""
    safety: SafetyConfig = field(default_factory=SafetyConfig)
    """Force limit, speed limit, workspace box (default: the table area in front of the robot), retraction."""
    max_acceleration: float = 0.5
    """Largest acceleration (m/s²) of the commanded probe position: a velocity reversal is
    spread over ~0.1 s, so the joint PD tracks it without speed overshoot."""
    force_filter_hz: float = 30.0
    """Cut-off (Hz) of the first-order low-pass on the measured force fed to the admittance law."""
    force_frame: ForceFrame = "world"
    """Frame of the desired force in force mode: "world" (the paper's Eq. 10, x and y along the
    table, z the press) or "surface" (the command rotated so that its z axis lies along the
    contact normal estimated from the filtered measured force, :mod:`sonobot.control.surface`:
    the press acts along the normal and the lateral command along the slope)."""
    surface_min_force: float = DEFAULT_MIN_FORCE
    """"surface" frame: contact force (N) below which the command is not rotated."""
    surface_max_tilt_deg: float = DEFAULT_MAX_TILT_DEG
    """"surface" frame: largest tilt (degrees) of the estimated normal from the vertical."""

    def __post_init__(self) -> None:
        if self.action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode must be one of {ACTION_MODES}, got {self.action_mode!r}")
        if self.force_frame not in FORCE_FRAMES:
            raise ValueError(f"ControllerConfig.force_frame must be one of {FORCE_FRAMES}, got {self.force_frame!r}")
        if self.force_frame != "world" and self.action_mode != "force":
            raise ValueError(f"ControllerConfig.force_frame {self.force_frame!r} needs action_mode 'force', got {self.action_mode!r}")
        for name, lo, hi in (("agent_hz", 0.5, 1000.0), ("max_force", 0.1, 100.0), ("max_acceleration", 0.01, 100.0), ("max_step", 1e-4, 0.05),
                             ("force_filter_hz", 0.1, 1000.0), ("surface_min_force", 0.1, 50.0), ("surface_max_tilt_deg", 0.0, 89.0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and lo <= v <= hi):
                raise ValueError(f"ControllerConfig.{name} must be in [{lo}, {hi}], got {v!r}")

    def substeps(self, physics_hz: int) -> int:
        """Physics steps per agent step; refuses an agent period that is not a whole multiple."""
        n = physics_hz / self.agent_hz
        if abs(n - round(n)) > 1e-9 or round(n) < 1:
            raise ValueError(
                f"agent_hz={self.agent_hz} does not divide physics_hz={physics_hz}: the agent period must be a whole "
                f"multiple of the physics period (e.g. agent_hz in {[h for h in (5, 10, 20, 30, 40, 60, 120, 240) if physics_hz % h == 0]})"
            )
        return int(round(n))

    @property
    def action_bound(self) -> float:
        """Per-axis bound of the action in its mode (N or m)."""
        return self.max_force if self.action_mode == "force" else self.max_step


@dataclass
class StepReport:
    """What happened during one agent step."""

    safety_event: str | None = None
    """None, or the reason the safety layer tripped during the step ("force_limit", "workspace")."""
    max_force: float = 0.0
    """Largest measured F/T force magnitude (N) over the step's control cycles (the env's
    ``info["force_peak"]``)."""
    cycles_over_limit: int = 0
    """Control cycles (physics substeps) of the step whose measured |F| exceeded the force limit."""
    cycle_forces: list[float] = field(default_factory=list)
    """Measured |F| (N) of each control cycle of the step, in order (with the force read at
    reset first on an episode's first step)."""
    path_length: float = 0.0
    """Distance (m) the probe face travelled during the step."""
    torque_clamped: bool = False
    """Whether any joint torque hit the UR3 limit during the step."""
    ik_failed: bool = False
    """Whether a desired pose was out of reach (the previous joint target was held)."""
    action: np.ndarray | None = None
    """The action applied: the agent's, clipped to the action space (env units, world frame)."""

    def add_cycle(self, magnitude: float, force_limit: float) -> bool:
        """Record one control cycle's measured |F| (N): its place in cycle_forces, the peak, and
        whether it is above `force_limit` (N, counted in cycles_over_limit; returned)."""
        self.cycle_forces.append(magnitude)
        if magnitude > self.max_force:
            self.max_force = magnitude
        over = magnitude > force_limit
        if over:
            self.cycles_over_limit += 1
        return over


class ArmController:
    """F2D / D2F control of the world's UR3 through torques."""

    def __init__(self, world: World, config: ControllerConfig | None = None) -> None:
        self.world = world
        self.config = config or ControllerConfig()
        self.n_sub = self.config.substeps(world.config.physics_hz)
        self.dt = world.dt
        self.admittance = Admittance(self.config.admittance)
        self.safety = SafetyMonitor(self.config.safety)
        bound = self.config.action_bound
        self.action_low = np.full(3, -bound)
        self.action_high = np.full(3, bound)
        self._torque_limits = np.asarray(UR3_LIMITS.torque)
        self._ws_low = np.asarray(self.config.safety.workspace_low)
        self._ws_high = np.asarray(self.config.safety.workspace_high)
        sc = self.config.safety
        # the trip box: floor_tolerance below the table top (the command's box stays the workspace)
        self._ws_low_t = (sc.workspace_low[0], sc.workspace_low[1], sc.workspace_low[2] - sc.floor_tolerance)
        self._ws_high_t = tuple(sc.workspace_high)
        self._alpha = 1.0 - math.exp(-2.0 * math.pi * self.config.force_filter_hz * self.dt)
        self._surface = self.config.force_frame == "surface"
        self._max_tilt = math.radians(self.config.surface_max_tilt_deg)
        self.reference = False
        """Run every substep in the numpy loop of :meth:`apply` (the reference the float loop,
        :meth:`_substeps_in_floats`, is tested against), not only those the float loop leaves."""
        self.reset()

    def reset(self) -> None:
        """Re-anchor on the current probe pose (call after the world's reset)."""
        q, _ = self.world.joint_state()
        self.q_des = q.copy()
        self.qd_des = np.zeros(6)
        self.anchor = (fk(q) @ T_FLANGE_FACE)[:3, 3]
        self.p_des = self.anchor.copy()
        self.v_des = np.zeros(3)
        self.admittance.reset()
        self.safety.reset()
        self.force, _, self.position, _ = self.world.sense()
        self.force_filtered = self.force.copy()
        self._checked = False
        self.last_report: StepReport | None = None

    def apply(self, action: np.ndarray) -> StepReport:
        """Run one agent step with `action` (force mode: desired contact force F_c, N,
        world frame, the force the probe should apply on the tissue; position mode:
        probe displacement increment, m, world frame).

        A non-finite action raises ValueError before anything moves; an out-of-range one
        is clipped to the action space.
        """
        a = validate_action(action, self.action_low, self.action_high)
        force_mode = self.config.action_mode == "force"
        report = StepReport(action=a)
        self.last_report = report
        step_target = a / self.n_sub  # position mode: spread the increment over the substeps
        self._linearize(report)
        safety, world, alpha = self.safety, self.world, self._alpha
        force_limit = safety.config.force_limit
        f = self.force
        if not self._checked:  # the force and pose read at reset: checked before the first command
            self._check(report, f, self.position, force_limit)
        done = 0
        if force_mode and not safety.tripped and not self.reference:
            done = self._substeps_in_floats(a, report)
            f = self.force
        for _ in range(done, self.n_sub):
            self.force_filtered = self.force_filtered + alpha * (f - self.force_filtered)
            if safety.retracting:
                v = safety.retract_velocity()
                self.admittance.reset()
                self.anchor = self.p_des + v * self.dt
                p_new = self.anchor.copy()
            elif safety.tripped:  # retraction done: hold still until reset
                p_new = self.p_des.copy()
            elif force_mode:
                desired = surface_command_unchecked(a, self.force_filtered, self.config.surface_min_force, self._max_tilt) if self._surface else a
                p_new = self.anchor + self.admittance.advance(desired - self.force_filtered, self.dt)
            else:
                p_new = self.p_des + safety.clamp_step(step_target, self.dt)
            if not safety.tripped:
                p_new = self._stop_pressing(self._limit_acceleration(self._slow_near_floor(p_new)), f)
            p_new = self._keep_in_workspace(p_new)
            self._track(p_new, report)
            f, pos = world.sense_force()
            self.force = f
            d = pos - self.position
            report.path_length += math.sqrt(float(d @ d))
            self.position = pos
            # the safety check of this control cycle, on the force just measured: a trip acts
            # from the next command on (the retraction), within this agent step
            self._check(report, f, pos, force_limit)
        return report

    def _substeps_in_floats(self, a: np.ndarray, report: StepReport) -> int:
        """The force-mode substeps of :meth:`apply` until the safety layer trips, in plain floats.

        The same law as the loop of :meth:`apply` (force filter, admittance, slowdown near the
        table, acceleration limit, press stop, workspace box, linearised IK, computed-torque PD,
        physics step, F/T read, safety check), each operation in the same order on the same
        float64 values, so it gives the same numbers (``tests/sim/test_arm.py`` compares them
        on random states); only the two matrix-vector products stay numpy's (its BLAS kernels
        round differently from a plain sum). It saves the ~40 small-array numpy calls per
        substep. Returns the substeps done: all of them, or those up to the one that tripped
        the safety layer (the rest then run in :meth:`apply`'s loop, which retracts).
        The state is written back to the controller's arrays before it returns.
        """
        world, safety, cfg = self.world, self.safety, self.config
        dt, alpha, sc = self.dt, self._alpha, cfg.safety
        adm = self.admittance
        coeffs = adm._coefficients(dt)
        p00, p01, g0, p10, p11, g1 = (c.tolist() for c in coeffs)
        vlim = adm.params.max_speed
        xlim = vlim * dt
        acc_lim = cfg.max_acceleration * dt
        press_stop = safety.press_stop_force
        force_limit = sc.force_limit
        (lx, ly, lz), (hx, hy, hz) = self._ws_low_t, self._ws_high_t
        wlo, whi = sc.workspace_low, sc.workspace_high
        floor_z, slowdown, floor_speed, top_speed = sc.workspace_low[2], sc.floor_slowdown, sc.floor_min_speed, sc.max_speed
        kp, kd = cfg.gains.kp_array.tolist(), cfg.gains.kd_array.tolist()
        tau_lim = self._torque_limits.tolist()
        surface = self._surface
        q0, dq_dp, (p0x, p0y, p0z) = self._q0.tolist(), self._dq_dp, self._p0.tolist()
        ax, ay, az = a.tolist()
        fx, fy, fz = self.force.tolist()
        ffx, ffy, ffz = self.force_filtered.tolist()
        px, py, pz = self.position.tolist()
        dx_, dy_, dz_ = self.p_des.tolist()  # the desired face position
        vx, vy, vz = self.v_des.tolist()
        nx_, ny_, nz_ = self.anchor.tolist()  # the admittance anchor
        xx, xy, xz = adm._x.tolist()
        wx, wy, wz = adm._xdot.tolist()
        q_des, qd_des = self.q_des.tolist(), self.qd_des.tolist()
        saturated = adm.saturated
        done = 0
        for done in range(1, self.n_sub + 1):
            ffx, ffy, ffz = ffx + alpha * (fx - ffx), ffy + alpha * (fy - ffy), ffz + alpha * (fz - ffz)
            if surface:
                cx, cy, cz = surface_command_unchecked(a, np.array([ffx, ffy, ffz]), cfg.surface_min_force, self._max_tilt).tolist()
            else:
                cx, cy, cz = ax, ay, az
            # Admittance.advance
            ex, ey, ez = cx - ffx, cy - ffy, cz - ffz
            x1x, x1y, x1z = p00[0] * xx + p01[0] * wx + g0[0] * ex, p00[1] * xy + p01[1] * wy + g0[1] * ey, p00[2] * xz + p01[2] * wz + g0[2] * ez
            wx, wy, wz = p10[0] * xx + p11[0] * wx + g1[0] * ex, p10[1] * xy + p11[1] * wy + g1[1] * ey, p10[2] * xz + p11[2] * wz + g1[2] * ez
            norm = math.sqrt(wx * wx + wy * wy + wz * wz)
            v_clamped = not norm <= vlim  # as clamp_norm
            if v_clamped:
                k = vlim / norm
                wx, wy, wz = wx * k, wy * k, wz * k
            sx, sy, sz = x1x - xx, x1y - xy, x1z - xz
            norm = math.sqrt(sx * sx + sy * sy + sz * sz)
            x_clamped = not norm <= xlim
            if x_clamped:
                k = xlim / norm
                sx, sy, sz = sx * k, sy * k, sz * k
            xx, xy, xz = xx + sx, xy + sy, xz + sz
            saturated = v_clamped or x_clamped
            rx, ry, rz = nx_ + xx, ny_ + xy, nz_ + xz  # the command p_new
            # _slow_near_floor
            height = dz_ - floor_z
            if not (slowdown <= 0 or height >= slowdown):
                allowed = max(floor_speed, top_speed * height / slowdown) * dt
                if not dz_ - rz <= allowed:
                    lim_z = dz_ - allowed
                    nz_ = nz_ + (lim_z - rz)
                    rz = lim_z
            # _limit_acceleration
            ux, uy, uz = (rx - dx_) / dt, (ry - dy_) / dt, (rz - dz_) / dt
            ex, ey, ez = ux - vx, uy - vy, uz - vz
            norm = math.sqrt(ex * ex + ey * ey + ez * ez)
            if norm > acc_lim:
                k = acc_lim / norm
                ux, uy, uz = vx + ex * k, vy + ey * k, vz + ez * k
                lx_, ly_, lz_ = dx_ + ux * dt, dy_ + uy * dt, dz_ + uz * dt
                nx_, ny_, nz_ = nx_ + (lx_ - rx), ny_ + (ly_ - ry), nz_ + (lz_ - rz)
                rx, ry, rz = lx_, ly_, lz_
            vx, vy, vz = ux, uy, uz
            # _stop_pressing
            magnitude = math.sqrt(fx * fx + fy * fy + fz * fz)
            if magnitude > press_stop:
                mx, my, mz = fx / magnitude, fy / magnitude, fz / magnitude
                along = (rx - dx_) * mx + (ry - dy_) * my + (rz - dz_) * mz
                if along > 0.0:
                    lx_, ly_, lz_ = rx - along * mx, ry - along * my, rz - along * mz
                    vx, vy, vz = (lx_ - dx_) / dt, (ly_ - dy_) / dt, (lz_ - dz_) / dt
                    nx_, ny_, nz_ = nx_ + (lx_ - rx), ny_ + (ly_ - ry), nz_ + (lz_ - rz)
                    rx, ry, rz = lx_, ly_, lz_
            # _keep_in_workspace
            if not (lx <= rx <= hx and ly <= ry <= hy and lz <= rz <= hz):
                cx, cy, cz = min(max(rx, wlo[0]), whi[0]), min(max(ry, wlo[1]), whi[1]), min(max(rz, wlo[2]), whi[2])
                if cx != rx or cy != ry or cz != rz:
                    nx_, ny_, nz_ = nx_ + (cx - rx), ny_ + (cy - ry), nz_ + (cz - rz)
                rx, ry, rz = cx, cy, cz
            # _track: linearised IK, computed-torque PD (computed_torque), one physics step
            dx_, dy_, dz_ = rx, ry, rz
            dq = (dq_dp @ np.array([rx - p0x, ry - p0y, rz - p0z])).tolist()
            q, qd = world.joint_lists()
            qdd_cmd = []
            for j in range(6):
                qn = q0[j] + dq[j]
                qdn = (qn - q_des[j]) / dt
                qdd_cmd.append((qdn - qd_des[j]) / dt + kp[j] * (qn - q[j]) + kd[j] * (qdn - qd[j]))
                q_des[j], qd_des[j] = qn, qdn  # lists of this loop (written back as arrays at the end)
            tau = world.inverse_dynamics_list(q, qd, qdd_cmd)
            if len(tau) != 6 or not all(map(math.isfinite, tau)):
                raise ValueError(f"inverse_dynamics must return 6 finite torques (N*m), got {tau!r}")
            if any(map(operator.gt, map(abs, tau), tau_lim)):
                report.torque_clamped = True
                tau = [min(max(t, -lim), lim) for t, lim in zip(tau, tau_lim)]
            world.step(tau)
            (fx, fy, fz), (qx, qy, qz) = world.sense_force_lists()
            ex, ey, ez = qx - px, qy - py, qz - pz
            report.path_length += math.sqrt(ex * ex + ey * ey + ez * ez)
            px, py, pz = qx, qy, qz
            # _check
            over = report.add_cycle(math.sqrt(fx * fx + fy * fy + fz * fz), force_limit)
            if over or not (lx <= px <= hx and ly <= py <= hy and lz <= pz <= hz):  # not tripped: checked above
                event = safety.check(np.array([fx, fy, fz]), np.array([px, py, pz]), validate=False)
                if event is not None:
                    if report.safety_event is None:
                        report.safety_event = event.reason.value
                    break
        self.force, self.force_filtered, self.position = np.array([fx, fy, fz]), np.array([ffx, ffy, ffz]), np.array([px, py, pz])
        self.p_des, self.v_des, self.anchor = np.array([dx_, dy_, dz_]), np.array([vx, vy, vz]), np.array([nx_, ny_, nz_])
        adm._x, adm._xdot, adm.saturated = np.array([xx, xy, xz]), np.array([wx, wy, wz]), saturated
        self.q_des, self.qd_des = np.array(q_des), np.array(qd_des)
        return done

    def _check(self, report: StepReport, f: np.ndarray, pos: np.ndarray, force_limit: float) -> None:
        """One control cycle's safety check on the measured force `f` (N, world) and probe-face
        position `pos` (m, world): the step's peak, its cycles above the limit, and a trip."""
        self._checked = True
        over = report.add_cycle(math.sqrt(float(f @ f)), force_limit)
        # the monitor only has news when it is latched or a limit is crossed
        if over or self.safety.tripped or not self._in_box(pos, self._ws_low_t, self._ws_high_t):
            event = self.safety.check(f, pos, validate=False)
            if event is not None and report.safety_event is None:
                report.safety_event = event.reason.value

    @staticmethod
    def _in_box(p: np.ndarray, low: tuple, high: tuple) -> bool:
        """Whether all of low <= p <= high (False for NaN), in plain float comparisons."""
        x, y, z = p.tolist()
        return low[0] <= x <= high[0] and low[1] <= y <= high[1] and low[2] <= z <= high[2]

    def _shift(self, p_new: np.ndarray, limited: np.ndarray) -> np.ndarray:
        """Command `limited` instead of `p_new`, the admittance anchor shifted with it (no wind-up)."""
        self.anchor = self.anchor + (limited - p_new)
        return limited

    def _slow_near_floor(self, p_new: np.ndarray) -> np.ndarray:
        """Within floor_slowdown of the table top, bound the downward command speed by the height
        (floor_min_speed at the top): an approach speed limit near the one obstacle whose place is known."""
        sc = self.config.safety
        height = float(self.p_des[2]) - sc.workspace_low[2]
        if sc.floor_slowdown <= 0 or height >= sc.floor_slowdown:
            return p_new
        down = float(self.p_des[2] - p_new[2])
        allowed = max(sc.floor_min_speed, sc.max_speed * height / sc.floor_slowdown) * self.dt
        if down <= allowed:
            return p_new
        limited = p_new.copy()
        limited[2] = self.p_des[2] - allowed
        return self._shift(p_new, limited)

    def _stop_pressing(self, p_new: np.ndarray, f: np.ndarray) -> np.ndarray:
        """Above the monitor's press_stop_force, drop the command's motion along the measured force `f` (N, world:
        the force the probe applies), so the probe presses no further into what it touches: its
        own force peaks stay under the limit. Motion away from it and across it is kept."""
        magnitude = math.sqrt(float(f @ f))
        if magnitude <= self.safety.press_stop_force:
            return p_new
        n = f / magnitude
        along = float((p_new - self.p_des) @ n)
        if along <= 0.0:
            return p_new
        limited = p_new - along * n
        self.v_des = (limited - self.p_des) / self.dt
        return self._shift(p_new, limited)

    def _limit_acceleration(self, p_new: np.ndarray) -> np.ndarray:
        """Bound the change of the commanded velocity to max_acceleration·dt (the admittance
        state is shifted with the command, so no error winds up)."""
        v = (p_new - self.p_des) / self.dt
        dv = v - self.v_des
        lim = self.config.max_acceleration * self.dt
        n = math.sqrt(float(dv @ dv))
        if n > lim:
            v = self.v_des + dv * (lim / n)
            limited = self.p_des + v * self.dt
            self.anchor = self.anchor + (limited - p_new)
            p_new = limited
        self.v_des = v
        return p_new

    def _keep_in_workspace(self, p_new: np.ndarray) -> np.ndarray:
        """Never command a pose outside the workspace box; stop the correction at its wall."""
        if self._in_box(p_new, self._ws_low_t, self._ws_high_t):
            return p_new
        clipped = np.minimum(np.maximum(p_new, self._ws_low), self._ws_high)
        if (clipped != p_new).any():
            self.anchor = self.anchor + (clipped - p_new)
        return clipped

    def _linearize(self, report: StepReport) -> None:
        """Exact analytic IK of the current desired pose, and the Jacobian there.

        Within one agent step the desired face moves by at most max_speed / agent_hz
        (2.7 mm at 10 Hz) with a fixed orientation, so the joint targets of the substeps
        are q0 + J⁻¹ Δp (second-order error < 0.1 mm, re-anchored exactly every agent step):
        one analytic IK per agent step instead of one per physics step.
        """
        T_face = np.eye(4)
        T_face[:3, :3] = FACE_ORIENTATION
        T_face[:3, 3] = self.p_des
        try:
            self._q0 = ik_nearest(flange_from_tool(T_face, T_FLANGE_FACE), self.q_des)
        except IKError:
            report.ik_failed = True
            self._q0 = self.q_des.copy()
        self._p0 = self.p_des.copy()
        J = jacobian(self._q0, point_in_flange=T_FLANGE_FACE[:3, 3])
        self._dq_dp = np.linalg.solve(J, np.vstack([np.eye(3), np.zeros((3, 3))]))  # (6, 3) rad per m

    def _track(self, p_new: np.ndarray, report: StepReport) -> None:
        """Joint targets for the new desired face position, then one computed-torque physics step."""
        self.p_des = p_new
        q_new = self._q0 + self._dq_dp @ (p_new - self._p0)
        qd_des = (q_new - self.q_des) / self.dt
        qdd_des = (qd_des - self.qd_des) / self.dt  # feed-forward: bounded by the acceleration limit
        self.q_des, self.qd_des = q_new, qd_des
        q, qd = self.world.joint_state()
        cmd = computed_torque(q, qd, q_new, qd_des, qdd_des, self.world.inverse_dynamics, self.config.gains, self._torque_limits, validate=False)
        report.torque_clamped |= bool(cmd.clamped)
        self.world.step(cmd.tau)
