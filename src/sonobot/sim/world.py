"""The PyBullet world: table, UR3 with F/T sensor and probe, a soft phantom, camera.

One :class:`World` owns one PyBullet client (never the global one), so several worlds
live in one process; :meth:`World.close` frees it. Its F/T sensor
(:class:`sonobot.sim.sensor.FTSensor`) and scene camera (:class:`sonobot.sim.camera.Camera`)
draw through that client. World frame: origin at the robot base on the table top, z up,
metres. The phantom rests on the table in front of the robot (+x).

>>> w = World(WorldConfig(phantom="phantom1"), seed=0)
>>> w.reset(seed=1)
>>> w.read_wrench()[0].shape
(3,)
>>> w.close()
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pybullet as p
from pybullet_utils import bullet_client

from sonobot.control._validate import float_tuple, in_range
from sonobot.sim import urdf
from sonobot.sim.camera import Camera, CameraConfig, egl_plugin_path
from sonobot.sim.motion import MotionConfig, PhantomMotion
from sonobot.sim.phantoms import MESH_SHAPES, PHANTOM_SETS, PHANTOMS, PhantomSpec, get_phantom
from sonobot.sim.procedural import MAX_FOOTPRINT_RADIUS, SEED_RANGES, procedural_phantom
from sonobot.sim.randomisation import RandomisationConfig, draw
from sonobot.sim.sensor import FTSensor, SensorConfig

__all__ = ["GRAVITY", "HOME_Q", "CameraConfig", "InterferenceConfig", "RandomisationConfig", "SensorConfig", "World", "WorldConfig", "WorldState",
           "face_points", "rot_z"]

GRAVITY = 9.81
HULL_MARGIN = 0.001
"""PyBullet's collision margin (m) around a mesh's convex hull (its gUrdfDefaultCollisionMargin): the
hulls of a mesh-shaped phantom are shrunk by it, so that contact starts at its surface."""
MAX_MESH_BODIES = 4
"""Bodies of mesh-shaped (procedural) phantoms a world keeps; the oldest is removed for a new one."""
HOME_Q = (2.7577, -1.6547, 1.6678, -1.5839, -1.5708, -1.9547)
"""Joint configuration (rad): probe face at (0.30, 0, 0.17) m, pointing straight down, its
lateral axis along world x (IK of that pose, see sonobot.sim.arm.FACE_ORIENTATION)."""


@dataclass(frozen=True)
class InterferenceConfig:
    """Disturbances: camera occlusion and the robot being pushed off the surface."""

    occlusion: bool = False
    """A hand-like object comes and goes between camera and scene, partly blocking the view."""
    occlusion_rate: float = 0.15
    """Mean occlusions started per second."""
    occlusion_duration: tuple[float, float] = (1.0, 3.0)
    """Range (s) of how long one occlusion lasts."""
    push: bool = False
    """External pushes on the wrist pull the probe off the surface."""
    push_rate: float = 0.08
    """Mean pushes per second."""
    push_force: float = 40.0
    """Push magnitude (N), applied to the wrist (above the F/T sensor), mostly upward."""
    push_duration: float = 0.4
    """Duration (s) of one push."""

    def __post_init__(self) -> None:
        in_range(self.occlusion_rate, "InterferenceConfig.occlusion_rate", 0.0, 100.0)
        in_range(self.push_rate, "InterferenceConfig.push_rate", 0.0, 100.0)
        in_range(self.push_force, "InterferenceConfig.push_force", 0.0, 200.0)
        in_range(self.push_duration, "InterferenceConfig.push_duration", 0.0, 10.0)
        lo, hi = self.occlusion_duration
        if not (0 < lo <= hi <= 60):
            raise ValueError(f"InterferenceConfig.occlusion_duration must be a range within (0, 60] s, got {self.occlusion_duration!r}")


@dataclass(frozen=True)
class WorldConfig:
    """Everything that defines a world. Validated at construction, before any simulation."""

    phantom: str | PhantomSpec = "phantom1"
    """A built-in phantom name (see sonobot.sim.phantoms.PHANTOMS), "random" (one of the
    paper's three per reset), "any" (one of all built-in phantoms per reset, the spine
    included), "procedural" or "procedural_heldout" (a procedural phantom per reset from the
    training or the held-out seeds, sonobot.sim.procedural), or a PhantomSpec."""
    physics_hz: int = 240
    """Physics (and inner control loop) rate in Hz (>= 240)."""
    solver_iterations: int = 30
    """Bullet constraint-solver iterations per physics step."""
    stiffness_range: tuple[float, float] | None = None
    """If set, the phantom's surface stiffness (N/mm) is drawn uniformly from this range at
    every reset (unknown to the controller); None keeps the spec's stiffness."""
    placement_center: tuple[float, float] = (0.33, 0.0)
    """Centre (x, y) in metres, world frame, of the region where phantoms are placed."""
    placement_half_extent: tuple[float, float] = (0.05, 0.08)
    """Half sizes (m) of the placement region; the phantom centre is drawn uniformly in it."""
    yaw_range_deg: float = 20.0
    """Phantom yaw is drawn uniformly in ±yaw_range_deg (degrees) at every reset."""
    camera: CameraConfig = field(default_factory=CameraConfig)
    """Scene camera."""
    sensor: SensorConfig = field(default_factory=SensorConfig)
    """F/T sensor noise and bias."""
    motion: MotionConfig = field(default_factory=MotionConfig)
    """Phantom motion."""
    interference: InterferenceConfig = field(default_factory=InterferenceConfig)
    """Occlusion and push disturbances."""
    table_stiffness: float = 30.0
    """Contact stiffness (N/mm) of the table top, > 0, applied at each contact point: the
    compliance of the probe's housing and the table's surface against it. Bullet's default
    rigid contact resolves a probe pressed onto the table by position correction, and its
    force chatters between 0.5 and 32 N from one physics step to the next while the probe
    slides on it (``sonobot bench safety``, random pressing actions); a stiff spring keeps
    the force continuous. Ten or more times a phantom's stiffness: the table stays much
    harder than tissue, the probe sinks under 0.2 mm into it at the force limit."""
    table_damping: float = 300.0
    """Contact damping (N·s/m) of the table top, >= 0."""
    randomisation: RandomisationConfig = field(default_factory=RandomisationConfig)
    """Domain randomisation drawn at every reset after the draws above (camera, lighting, colours,
    friction; its stiffness range is the env's to pass as stiffness_range); all off by default."""
    split_stiffness_before_step: bool = True
    """Split the phantom's contact stiffness over the probe's contact points as the step's
    collision detection finds them, before the step is solved (True), or after the step, as
    found at its end (False: the behaviour before issue 49). After the step, a step whose
    contact points change (1 to 4 as the face lands flat) is solved with the last step's
    split, and its force jumps for one physics step: measured up to 31 N from 11 N under
    random pressing actions, the F/T sensor reading the jump (``sonobot bench safety``).
    Before costs one more collision detection per physics step and changes a seeded
    episode in the steps whose contact points change."""

    def __post_init__(self) -> None:
        if not (isinstance(self.table_stiffness, (int, float)) and math.isfinite(self.table_stiffness) and 0.0 < self.table_stiffness <= 1e4):
            raise ValueError(f"WorldConfig.table_stiffness must be in (0, 10000] N/mm, got {self.table_stiffness!r}")
        if not (isinstance(self.table_damping, (int, float)) and math.isfinite(self.table_damping) and 0.0 <= self.table_damping <= 1e5):
            raise ValueError(f"WorldConfig.table_damping must be in [0, 100000] N·s/m, got {self.table_damping!r}")
        if not isinstance(self.split_stiffness_before_step, bool):
            raise ValueError(f"WorldConfig.split_stiffness_before_step must be True or False, got {self.split_stiffness_before_step!r}")
        if isinstance(self.phantom, str):
            if self.phantom not in PHANTOMS and self.phantom not in PHANTOM_SETS and self.phantom not in SEED_RANGES:
                raise ValueError(f"WorldConfig.phantom must be one of {sorted(PHANTOMS)}, one of {sorted(PHANTOM_SETS)}, "
                                 f"one of {sorted(SEED_RANGES)} or a PhantomSpec, got {self.phantom!r}")
        elif not isinstance(self.phantom, PhantomSpec):
            raise ValueError(f"WorldConfig.phantom must be a name, one of {sorted(PHANTOM_SETS)} or a PhantomSpec, got {type(self.phantom).__name__}")
        if not isinstance(self.physics_hz, (int, np.integer)) or not (240 <= self.physics_hz <= 2000):
            raise ValueError(f"WorldConfig.physics_hz must be an integer in [240, 2000] Hz, got {self.physics_hz!r}")
        if not isinstance(self.solver_iterations, (int, np.integer)) or not (1 <= self.solver_iterations <= 500):
            raise ValueError(f"WorldConfig.solver_iterations must be in [1, 500], got {self.solver_iterations!r}")
        if self.stiffness_range is not None:
            lo, hi = float_tuple(self.stiffness_range, "WorldConfig.stiffness_range (lo, hi N/mm)", 2)
            if not (0.2 <= lo <= hi <= 50.0):
                raise ValueError(f"WorldConfig.stiffness_range must satisfy 0.2 <= lo <= hi <= 50 N/mm, got {self.stiffness_range!r}")
        in_range(self.yaw_range_deg, "WorldConfig.yaw_range_deg", 0.0, 180.0)
        cx, cy = self.placement_center
        hx, hy = self.placement_half_extent
        if hx < 0 or hy < 0:
            raise ValueError(f"WorldConfig.placement_half_extent must be >= 0, got {self.placement_half_extent!r}")
        if not isinstance(self.randomisation, RandomisationConfig):
            raise ValueError(f"WorldConfig.randomisation must be a RandomisationConfig, got {type(self.randomisation).__name__}")
        footprints = [(spec.name, spec.footprint_radius) for spec in self.candidate_phantoms()]
        if self.procedural_seeds is not None:
            footprints.append((f"{self.phantom} (the largest)", MAX_FOOTPRINT_RADIUS))
        for name, r in footprints:
            # the phantom must fit the table and stay within the UR3's reach with the probe down
            for sx in (-1, 1):
                for sy in (-1, 1):
                    x, y = cx + sx * hx, cy + sy * hy
                    reach = math.hypot(x, y)
                    if not (0.18 <= reach <= 0.45) or x < 0.1:
                        raise ValueError(
                            f"WorldConfig.placement_center/half_extent put phantom '{name}' at ({x:.2f}, {y:.2f}) m, "
                            "outside the workspace: every corner must be 0.18-0.45 m from the robot base with x >= 0.1 m"
                        )
                    if abs(x) + r > 0.75 or abs(y) + r > 0.5:
                        raise ValueError(f"WorldConfig placement puts phantom '{name}' off the table (|x| <= 0.75, |y| <= 0.5 m)")

    @property
    def procedural_seeds(self) -> range | None:
        """The seeds a reset draws a procedural phantom from (None: the phantom is no procedural set)."""
        return SEED_RANGES.get(self.phantom) if isinstance(self.phantom, str) else None

    def candidate_phantoms(self) -> tuple[PhantomSpec, ...]:
        """The phantoms a reset may choose from (none listed for a procedural set: it draws one per reset)."""
        if isinstance(self.phantom, PhantomSpec):
            return (self.phantom,)
        if self.procedural_seeds is not None:
            return ()
        if self.phantom in PHANTOM_SETS:
            return tuple(PHANTOMS[n] for n in PHANTOM_SETS[self.phantom])
        return (get_phantom(self.phantom),)


@dataclass
class WorldState:
    """A snapshot from :meth:`World.save_state` (valid for the world that made it)."""

    bullet_state: int
    python_state: dict


def face_points(position: np.ndarray, rotation: np.ndarray, n: int) -> np.ndarray:
    """`n` points (n, 3) across the probe face's lateral axis (column 0 of `rotation`),
    centred on `position`, from the −x to the +x edge, in the frame of the inputs."""
    half = urdf.PROBE.face_width / 2
    s = np.linspace(-half, half, n)
    return np.asarray(position)[None, :] + s[:, None] * np.asarray(rotation)[:, 0][None, :]


def convex_parts_obj(parts: list[np.ndarray], margin: float = HULL_MARGIN) -> str:
    """Wavefront OBJ text with one object per convex part (points (N, 3), m): each the part's hull
    shrunk by `margin` (m), which PyBullet loads as one convex child of a compound shape and grows
    by its collision margin again, so that the body's surface is the parts' hull."""
    from scipy.spatial import ConvexHull, HalfspaceIntersection

    lines, base = [], 1
    for k, pts in enumerate(parts):
        planes = ConvexHull(pts).equations  # n . x + d <= 0 inside, |n| = 1
        shrunk = HalfspaceIntersection(planes + np.c_[np.zeros((len(planes), 3)), np.full(len(planes), margin)], pts.mean(axis=0))
        hull = ConvexHull(shrunk.intersections)
        lines.append(f"o part{k}")
        lines += [f"v {x:.9f} {y:.9f} {z:.9f}" for x, y, z in hull.points]
        lines += [f"f {a + base} {b + base} {c + base}" for a, b, c in hull.simplices]
        base += len(hull.points)
    return "\n".join(lines) + "\n"


def rot_z(yaw: float) -> np.ndarray:
    """Rotation matrix (3x3) about z by `yaw` radians."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class World:
    """The simulated scene; owns its PyBullet client. Its F/T sensor (:attr:`ft_sensor`) and
    scene camera (:attr:`camera`) share that client; :meth:`read_wrench`, :meth:`sense`,
    :meth:`sense_force`, :meth:`render`, :meth:`render_depth` and :meth:`camera_matrices`
    read them."""

    N_JOINTS = 6

    def __init__(self, config: WorldConfig | None = None, seed: int | None = None) -> None:
        self.config = config or WorldConfig()
        self.dt = 1.0 / self.config.physics_hz
        self.client = bullet_client.BulletClient(connection_mode=p.DIRECT)
        self._cid = self.client._client  # hot paths call pybullet directly with it (no wrapper overhead)
        self._closed = False
        c = self.client
        self._egl = None
        if self.config.camera.renderer == "egl":
            try:
                self._egl = c.loadPlugin(egl_plugin_path(), "_eglRendererPlugin")
                if self._egl < 0:
                    raise ValueError("renderer 'egl': PyBullet could not load its EGL renderer plugin (no EGL display: a GPU driver or "
                                     "Mesa's libEGL); use renderer 'tiny' (the CPU renderer, the default)")
            except ValueError:
                c.disconnect()  # the world is not made: nothing else will close its client
                raise
        c.setGravity(0, 0, -GRAVITY)
        c.setPhysicsEngineParameter(fixedTimeStep=self.dt, numSolverIterations=self.config.solver_iterations, numSubSteps=0)
        self.bodies: dict[str, int] = {}
        self._build_table()
        self._build_robot()
        self._phantom_bodies: dict[tuple, int] = {}
        self._occluder = self._build_occluder()
        self.motion = PhantomMotion(self.config.motion, self.dt)
        self._disturbances = self.config.interference.occlusion or self.config.interference.push
        self.rng = np.random.default_rng(seed)
        seeds = self.config.procedural_seeds
        self.phantom: PhantomSpec = self.config.candidate_phantoms()[0] if seeds is None else procedural_phantom(seeds.start)
        self.nominal_phantom = self.phantom
        """The phantom of this episode as it is made: its spec before a stiffness drawn at the reset."""
        self.randomised: dict = {}
        """This reset's draws of domain randomisation (sonobot.sim.randomisation.draw; empty when off)."""
        self._table_rgba = (0.55, 0.42, 0.32, 1.0)
        self.t = 0.0
        self.camera = Camera(c, self.config.camera)
        self._home_state = None
        for spec in self.config.candidate_phantoms():
            self._phantom_body(spec)
        self._home_state = c.saveState()  # every reset starts from this exact Bullet state
        self.reset(seed=seed)

    # ------------------------------------------------------------------ building
    def _build_table(self) -> None:
        c = self.client
        half = (0.55, 0.55, 0.02)
        col = c.createCollisionShape(p.GEOM_BOX, halfExtents=half)
        vis = c.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=(0.55, 0.42, 0.32, 1))  # World._table_rgba
        self.bodies["table"] = table = c.createMultiBody(0, col, vis, basePosition=(0.2, 0.0, -half[2]))
        cfg = self.config
        c.changeDynamics(table, -1, contactStiffness=1000.0 * cfg.table_stiffness, contactDamping=cfg.table_damping)
        floor_vis = c.createVisualShape(p.GEOM_BOX, halfExtents=(3, 3, 0.01), rgbaColor=(0.32, 0.34, 0.38, 1))
        self.bodies["floor"] = c.createMultiBody(0, -1, floor_vis, basePosition=(0, 0, -0.75))

    def _build_robot(self) -> None:
        c = self.client
        rid = c.loadURDF(str(urdf.UR3_PROBE_URDF), useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE)
        self.bodies["robot"] = self.robot = rid
        names = {c.getJointInfo(rid, j)[1].decode(): j for j in range(c.getNumJoints(rid))}
        self.joint_ids = [names[n] for n in urdf.JOINT_NAMES]
        self.ft_joint = names["ft_probe_joint"]
        self.probe_link = self.ft_joint  # child link index == joint index
        self.face_link = names["probe_face_joint"]
        self.wrist_link = names["wrist_3_joint"]
        # The base is bolted to the table top and the shoulder turns above it: neither rubs on
        # the table. (Their collision shapes reach 5.6 cm into it, and the contact pressed the
        # shoulder link with ~1.7 kN, a friction torque against the pan joint.)
        for link in (-1, names["shoulder_pan_joint"]):
            c.setCollisionFilterPair(rid, self.bodies["table"], link, -1, enableCollision=0)
        # torque control: disable the default velocity motors
        c.setJointMotorControlArray(rid, self.joint_ids, p.VELOCITY_CONTROL, forces=[0.0] * 6)
        for j in range(-1, c.getNumJoints(rid)):
            c.changeDynamics(rid, j, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0)
        self.probe_mass = urdf.PROBE.probe_mass + 0.001  # probe + face marker carried by the sensor
        self.ft_sensor = FTSensor(c, rid, self.ft_joint, self.face_link, self.probe_mass, GRAVITY, self.config.sensor)
        # contact: the probe face against the soft phantom
        c.changeDynamics(rid, self.probe_link, lateralFriction=1.0)

    def _build_occluder(self) -> int:
        c = self.client
        vis = c.createVisualShape(p.GEOM_CAPSULE, radius=0.035, length=0.22, rgbaColor=(0.86, 0.67, 0.55, 1))
        return c.createMultiBody(0, -1, vis, basePosition=(0, 0, -5))

    def _phantom_body(self, spec: PhantomSpec) -> int:
        """Create (once) and return the body of `spec`; its base frame is the phantom frame."""
        key = (spec.shape, spec.size, spec.color, spec.bumps)  # contact properties are set per reset
        if key in self._phantom_bodies:
            return self._phantom_bodies[key]
        c = self.client
        boxes = spec.boxes()
        if spec.shape in MESH_SHAPES:  # convex hulls (procedural phantoms), drawn as a mesh of the surface
            meshes = [k for k in self._phantom_bodies if k[0] in MESH_SHAPES]
            if len(meshes) >= MAX_MESH_BODIES:  # one per reset: keep the last few only
                c.removeBody(self._phantom_bodies.pop(meshes[0]))
            vertices, indices = spec.surface_mesh()
            with tempfile.TemporaryDirectory() as tmp:  # the convex parts as the objects of one OBJ: a compound of hulls
                path = Path(tmp) / "phantom.obj"
                path.write_text(convex_parts_obj(spec.convex_parts()))
                col = c.createCollisionShape(p.GEOM_MESH, fileName=str(path))
            vis = c.createVisualShape(p.GEOM_MESH, vertices=vertices.tolist(), indices=indices.ravel().tolist(), rgbaColor=spec.color)
        elif boxes is not None:  # box and tiered: boxes give Bullet's robust box-box manifolds
            he = [tuple(b[3:]) for b in boxes]
            pos = [tuple(b[:3]) for b in boxes]
            col = c.createCollisionShapeArray([p.GEOM_BOX] * len(boxes), halfExtents=he, collisionFramePositions=pos)
            vis = c.createVisualShapeArray([p.GEOM_BOX] * len(boxes), halfExtents=he, visualFramePositions=pos,
                                           rgbaColors=[spec.color] * len(boxes))
        else:  # dome: a sphere whose cap above the table is the phantom (sphere-box contact is exact)
            r = spec.curvature_radius
            frame = (0, 0, spec.size[2] - r)
            col = c.createCollisionShape(p.GEOM_SPHERE, radius=r, collisionFramePosition=frame)
            vis = c.createVisualShape(p.GEOM_SPHERE, radius=r, visualFramePosition=frame, rgbaColor=spec.color)
        body = c.createMultiBody(0, col, vis, basePosition=(0, 0, -5))
        self._phantom_bodies[key] = body
        if self._home_state is not None:  # called right after restoring home: extend the snapshot
            c.removeState(self._home_state)
            self._home_state = c.saveState()
        return body

    # ------------------------------------------------------------------ episode
    def reset(self, seed: int | None = None, rng: np.random.Generator | None = None, phantom: PhantomSpec | None = None,
              pose: tuple[float, float, float] | None = None, q: np.ndarray | None = None) -> None:
        """Start a new episode: place a phantom, home the robot, reset motion and disturbances.

        Randomness comes from `rng` if given, else from a generator seeded with `seed`
        (if given), else from the world's own generator. `pose` = (x, y, yaw) fixes the
        placement (m, m, rad); `phantom` fixes the phantom spec.
        """
        if rng is not None:
            self.rng = rng
        elif seed is not None:
            self.rng = np.random.default_rng(seed)
        rng = self.rng
        cfg = self.config
        c = self.client
        cands, seeds = cfg.candidate_phantoms(), cfg.procedural_seeds
        if phantom is None and seeds is not None:
            spec = procedural_phantom(int(rng.integers(seeds.start, seeds.stop)))
        else:
            spec = phantom or cands[int(rng.integers(len(cands)))]
        self.nominal_phantom = spec
        if cfg.stiffness_range is not None:
            spec = spec.with_stiffness(rng.uniform(*cfg.stiffness_range))
        c.restoreState(stateId=self._home_state)  # clears contact caches and solver warm starts
        # park the previous phantom, bring in this one
        for body in self._phantom_bodies.values():
            c.resetBasePositionAndOrientation(body, (0, 0, -5), (0, 0, 0, 1))
        self.phantom = spec
        self._target_local = spec.target_surface_point  # phantom frame, fixed per spec
        self.phantom_id = self._phantom_body(spec)
        c.changeDynamics(self.phantom_id, -1, lateralFriction=spec.friction, restitution=0.0)
        self._contact_points = 0
        self._split_stiffness(1)
        if pose is None:
            (cx, cy), (hx, hy) = cfg.placement_center, cfg.placement_half_extent
            pose = (cx + rng.uniform(-hx, hx), cy + rng.uniform(-hy, hy), math.radians(rng.uniform(-cfg.yaw_range_deg, cfg.yaw_range_deg)))
        x, y, yaw = (float(v) for v in pose)
        if not all(math.isfinite(v) for v in (x, y, yaw)):
            raise ValueError(f"phantom pose must be finite (x, y, yaw), got {pose!r}")
        self.phantom_rest = np.array([x, y, 0.0])
        self.phantom_yaw = yaw
        self.motion.reset(rng)
        self._set_phantom_pose(self.phantom_rest)
        # robot home
        q = np.asarray(HOME_Q if q is None else q, dtype=float)
        for j, qj in zip(self.joint_ids, q):
            c.resetJointState(self.robot, j, float(qj), 0.0)
        self.camera.reset(rng)  # with optional jitter
        self.randomised = self._randomise(rng) if cfg.randomisation.active else {}
        # disturbances
        self.t = 0.0
        self._occl_until = -1.0
        self._push_until = -1.0
        self._push_force = np.zeros(3)
        self.pushing = False
        self.occluded = False
        c.resetBasePositionAndOrientation(self._occluder, (0, 0, -5), (0, 0, 0, 1))
        self._settle()

    def _randomise(self, rng: np.random.Generator) -> dict:
        """Draw and apply this reset's domain randomisation (camera, light, colours, friction)."""
        cam = self.config.camera
        d = draw(rng, self.config.randomisation, self.camera.eye, self.camera.target, cam.up, cam.fov_deg)
        self._apply_randomised(d)
        return d

    def _apply_randomised(self, d: dict) -> None:
        """Put the draws `d` of :func:`sonobot.sim.randomisation.draw` into the scene."""
        cam = self.config.camera
        if "camera" in d or "light" in d:
            eye, target, up, fov = d.get("camera", (self.camera.eye, self.camera.target, cam.up, cam.fov_deg))
            self.camera.place(eye, target, up, fov, d.get("light"))
        if "table_rgb_offset" in d:
            for body, rgba, offset in ((self.bodies["table"], self._table_rgba, d["table_rgb_offset"]),
                                       (self.phantom_id, self.phantom.color, d["phantom_rgb_offset"])):
                colour = np.clip(np.asarray(rgba[:3]) + offset, 0.0, 1.0).tolist()
                self.client.changeVisualShape(body, -1, rgbaColor=[*colour, 1.0])
        if "friction" in d:
            self.client.changeDynamics(self.phantom_id, -1, lateralFriction=d["friction"])

    def _settle(self) -> None:
        """One physics step holding the arm with gravity-compensating torques, so that the
        F/T sensor reports the new state rather than the previous episode's (time stays 0)."""
        q, qd = self.joint_state()
        tau = self.inverse_dynamics(q, np.zeros(6), np.zeros(6))
        p.setJointMotorControlArray(self.robot, self.joint_ids, p.TORQUE_CONTROL, forces=tau.tolist(), physicsClientId=self._cid)
        p.stepSimulation(physicsClientId=self._cid)
        for j, qj in zip(self.joint_ids, q):  # undo the (sub-micrometre) motion of that step
            p.resetJointState(self.robot, j, float(qj), 0.0, physicsClientId=self._cid)

    def _set_phantom_pose(self, position: np.ndarray) -> None:
        self.phantom_position = np.asarray(position, dtype=float)
        self._phantom_T = self._phantom_T_inv = None  # derived from the pose on demand
        self.client.resetBasePositionAndOrientation(
            self.phantom_id, self.phantom_position.tolist(), self.client.getQuaternionFromEuler((0, 0, self.phantom_yaw))
        )

    # ------------------------------------------------------------------ stepping
    def step(self, torques: np.ndarray) -> None:
        """One physics step with joint `torques` (N·m, 6): motion, disturbances, then physics."""
        cid = self._cid
        forces = torques if type(torques) in (list, tuple) else np.asarray(torques, dtype=float).tolist()  # the control loop's floats as they are
        p.setJointMotorControlArray(self.robot, self.joint_ids, p.TORQUE_CONTROL, forces=forces, physicsClientId=cid)
        if self.motion.kind != "static":
            self._set_phantom_pose(self.phantom_rest + self.motion.step())
        else:
            self.motion.t += self.dt
        if self._disturbances or self.pushing:
            self._disturb()
        split_before = self.config.split_stiffness_before_step
        if split_before:  # the contact manifold this step will solve with, found first
            p.performCollisionDetection(physicsClientId=cid)
            self._split_for_contacts()
        p.stepSimulation(physicsClientId=cid)
        self.t += self.dt
        if not split_before:
            self._split_for_contacts()

    def _split_for_contacts(self) -> None:
        """Split the phantom's stiffness over the probe's current contact points (see _split_stiffness)."""
        n = len(p.getContactPoints(self.robot, self.phantom_id, self.probe_link, -1, physicsClientId=self._cid))
        if n and n != self._contact_points:
            self._split_stiffness(n)

    def _split_stiffness(self, n: int) -> None:
        """Bullet applies the contact stiffness at every point of the contact manifold (a flat
        face on a flat top makes 4, on a cylinder 1-3); dividing it by the number of points
        makes the force-indentation slope the phantom's stiffness whatever the geometry."""
        self._contact_points = n
        spec = self.phantom
        self.client.changeDynamics(self.phantom_id, -1, contactStiffness=spec.stiffness_n_per_m / n, contactDamping=spec.damping / n)

    def _disturb(self) -> None:
        ic, rng, dt = self.config.interference, self.rng, self.dt
        if ic.occlusion:
            if self.t >= self._occl_until and self.occluded:
                self.occluded = False
                self.client.resetBasePositionAndOrientation(self._occluder, (0, 0, -5), (0, 0, 0, 1))
            elif not self.occluded and rng.random() < ic.occlusion_rate * dt:
                self.occluded = True
                self._occl_until = self.t + rng.uniform(*ic.occlusion_duration)
                eye, tgt = self.camera.eye, self.camera.target  # this episode's view
                pos = eye + (tgt - eye) * rng.uniform(0.35, 0.6) + rng.normal(0, 0.04, 3)
                orn = self.client.getQuaternionFromEuler(rng.uniform(-1.2, 1.2, 3).tolist())
                self.client.resetBasePositionAndOrientation(self._occluder, pos.tolist(), orn)
        if self.pushing and self.t >= self._push_until:
            self.pushing = False
        elif ic.push and not self.pushing and rng.random() < ic.push_rate * dt:
            ang = rng.uniform(0, 2 * math.pi)
            self.push(ic.push_force * np.array([0.6 * math.cos(ang), 0.6 * math.sin(ang), 0.8]), ic.push_duration)
        if self.pushing:
            at = self.client.getLinkState(self.robot, self.wrist_link)[0]  # the wrist's centre of mass
            self.client.applyExternalForce(self.robot, self.wrist_link, self._push_force.tolist(), at, p.WORLD_FRAME)

    def push(self, force: np.ndarray, duration: float) -> None:
        """Start a push now: `force` (N, world frame) on the wrist for `duration` seconds."""
        self.pushing = True
        self._push_until = self.t + float(duration)
        self._push_force = np.asarray(force, dtype=float)

    # ------------------------------------------------------------------ robot state
    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Joint positions (rad) and velocities (rad/s), shape (6,)."""
        q, qd = self.joint_lists()
        return np.array(q), np.array(qd)

    def joint_lists(self) -> tuple[list[float], list[float]]:
        """:meth:`joint_state` as two lists of 6 floats (the control loop's form)."""
        states = p.getJointStates(self.robot, self.joint_ids, physicsClientId=self._cid)
        return [s[0] for s in states], [s[1] for s in states]

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """Joint torques (N·m) D(q) q̈ + C(q, q̇) q̇ + G(q) of the arm with sensor and probe (Eq. 12)."""
        return np.asarray(self.inverse_dynamics_list(q.tolist(), qd.tolist(), qdd.tolist()))

    def inverse_dynamics_list(self, q: list[float], qd: list[float], qdd: list[float]) -> tuple[float, ...]:
        """:meth:`inverse_dynamics` on lists of 6 floats, returning PyBullet's tuple of 6 (the control loop's form)."""
        return p.calculateInverseDynamics(self.robot, q, qd, qdd, physicsClientId=self._cid)

    def probe_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Probe-face pose: centre of the face (m, world) and rotation (3x3) whose z axis
        points back out of the tissue (up when the probe points down)."""
        ls = p.getLinkState(self.robot, self.face_link, computeForwardKinematics=True, physicsClientId=self._cid)
        return np.array(ls[4]), np.array(p.getMatrixFromQuaternion(ls[5])).reshape(3, 3)

    def probe_velocity(self) -> np.ndarray:
        """Linear velocity (m/s, world frame) of the probe face."""
        ls = self.client.getLinkState(self.robot, self.face_link, computeLinkVelocity=True, computeForwardKinematics=True)
        return np.array(ls[6])

    def read_wrench(self) -> tuple[np.ndarray, np.ndarray]:
        """F/T reading: force (N) and torque (N·m, about the sensor's measuring plane) that the
        probe applies ON the environment, world frame, probe weight compensated, with the
        configured noise and bias. Pressing straight down gives a negative z force.

        From PyBullet's joint force-torque sensor on the fixed joint between sensor and
        probe (the force of the sensor on the probe, in the probe link frame).
        """
        force, torque, _, _ = self.sense()
        return force, torque

    def sense(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """One read of the sensors the controller needs: (force, torque) as in
        :meth:`read_wrench`, and the probe-face pose (position m, rotation 3x3), world frame."""
        force, torque, position, R_face = self.ft_sensor.read(self.rng, with_torque=True)
        return force, torque, position, R_face

    def sense_force(self) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`sense` less what the control loop does not use: the F/T force (N, world
        frame, as in :meth:`read_wrench`) and the probe-face centre (m, world frame). Draws
        the same sensor noise, so either call leaves the world's generator in the same state."""
        force, _, position, _ = self.ft_sensor.read(self.rng, with_torque=False)
        return force, position

    def sense_force_lists(self) -> tuple[list[float], tuple[float, float, float]]:
        """:meth:`sense_force` as plain floats (a list and a tuple), for the control loop
        (:meth:`FTSensor.read_force <sonobot.sim.sensor.FTSensor.read_force>`)."""
        return self.ft_sensor.read_force(self.rng)

    def in_contact(self) -> bool:
        """Whether the probe touches the phantom (PyBullet contact points exist)."""
        return len(self.client.getContactPoints(self.robot, self.phantom_id, self.probe_link, -1)) > 0

    def face_contact(self, n: int = 16, tolerance: float = 0.0005) -> np.ndarray:
        """Per-lateral-position coupling of the probe face, shape (n,), in [0, 1].

        `n` points across the face's lateral (array) axis, from its −x to its +x edge, are
        expressed in the phantom frame and compared to the phantom's surface (the same
        primitive geometry as the collision shape; see PhantomSpec.face_contact).
        """
        return self._face_contact(*self.probe_pose(), n, tolerance)

    def probe_view(self, n: int = 16, tolerance: float = 0.0005) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`face_contact` and :meth:`probe_in_phantom` from one read of the probe pose
        (what the ultrasound image of a step needs): ((n,) coupling in [0, 1], 4x4 transform)."""
        pos, R = self.probe_pose()
        return self._face_contact(pos, R, n, tolerance), self._probe_in_phantom(pos, R)

    def _face_contact(self, pos: np.ndarray, R: np.ndarray, n: int, tolerance: float) -> np.ndarray:
        pts = face_points(pos, R, n)
        local = (pts - self.phantom_position) @ rot_z(self.phantom_yaw)  # world -> phantom frame
        return self.phantom.face_contact(local, tolerance)

    # ------------------------------------------------------------------ phantom frame
    def phantom_pose(self) -> np.ndarray:
        """4x4 transform world <- phantom frame (current, including motion); a new array."""
        return self._phantom_transform().copy()

    def _phantom_transform(self) -> np.ndarray:
        """phantom_pose(), computed once per phantom pose (do not modify)."""
        if self._phantom_T is None:
            T = np.eye(4)
            T[:3, :3] = rot_z(self.phantom_yaw)
            T[:3, 3] = self.phantom_position
            self._phantom_T = T
        return self._phantom_T

    def probe_in_phantom(self) -> np.ndarray:
        """4x4 transform phantom <- probe-face frame (for the ultrasound simulator)."""
        return self._probe_in_phantom(*self.probe_pose())

    def _probe_in_phantom(self, pos: np.ndarray, R: np.ndarray) -> np.ndarray:
        if self._phantom_T_inv is None:
            self._phantom_T_inv = np.linalg.inv(self._phantom_transform())
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, pos
        return self._phantom_T_inv @ T

    def target_position(self) -> np.ndarray:
        """The surface point above the target (m, world frame), moving with the phantom."""
        T = self._phantom_transform()
        return T[:3, :3] @ self._target_local + T[:3, 3]

    # ------------------------------------------------------------------ camera
    def render(self, depth: bool = False):
        """Camera image: RGB uint8 (H, W, 3); with `depth`, also metric depth (m) float32 (H, W)
        (:meth:`Camera.render <sonobot.sim.camera.Camera.render>`)."""
        return self.camera.render(depth)

    def render_depth(self, width: int | None = None, height: int | None = None) -> np.ndarray:
        """Metric depth (m) float32 (H, W) from the scene camera's view, optionally at another
        resolution of its aspect ratio (:meth:`Camera.render_depth <sonobot.sim.camera.Camera.render_depth>`)."""
        return self.camera.render_depth(width, height)

    def camera_matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """(view, projection) 4x4 OpenGL matrices of the scene camera
        (:meth:`Camera.camera_matrices <sonobot.sim.camera.Camera.camera_matrices>`)."""
        return self.camera.camera_matrices()

    # ------------------------------------------------------------------ state
    def save_state(self) -> WorldState:
        """Snapshot physics and the world's own state (motion, disturbances, time, rng, the draws of
        domain randomisation). With procedural phantoms a snapshot holds until the next reset, which
        builds a new body (Bullet restores no snapshot of another set of bodies)."""
        py = {
            "t": self.t,
            "motion": self.motion.state(),
            "rng": self.rng.bit_generator.state,
            "phantom": self.phantom,
            "nominal_phantom": self.nominal_phantom,
            "phantom_id": self.phantom_id,
            "phantom_rest": self.phantom_rest.copy(),
            "phantom_position": self.phantom_position.copy(),
            "phantom_yaw": self.phantom_yaw,
            "disturb": (self._occl_until, self._push_until, self._push_force.copy(), self.pushing, self.occluded),
            "camera": self.camera.state(),
            "contact_points": self._contact_points,
            "randomised": self.randomised,
        }
        return WorldState(self.client.saveState(), py)

    def restore_state(self, state: WorldState) -> None:
        """Return to a snapshot from :meth:`save_state`."""
        py = state.python_state
        self.client.restoreState(stateId=state.bullet_state)
        self.t = py["t"]
        self.rng.bit_generator.state = py["rng"]
        self.motion.set_state(py["motion"])
        self.phantom, self.phantom_id, self.phantom_yaw = py["phantom"], py["phantom_id"], py["phantom_yaw"]
        self.nominal_phantom = py["nominal_phantom"]
        self._target_local = self.phantom.target_surface_point
        self.phantom_rest = py["phantom_rest"].copy()
        self._set_phantom_pose(py["phantom_position"])
        self._occl_until, self._push_until, pf, self.pushing, self.occluded = py["disturb"]
        self._push_force = pf.copy()
        self.randomised = py["randomised"]
        self._apply_randomised(self.randomised)  # colours and friction: not in Bullet's snapshot
        self.camera.set_state(py["camera"])
        self._split_stiffness(py["contact_points"])  # the contact stiffness as split then (not part of Bullet's state)

    def close(self) -> None:
        """Disconnect the PyBullet client (idempotent)."""
        if not self._closed:
            if self._egl is not None:
                self.client.unloadPlugin(self._egl)
            self.client.disconnect()
            self._closed = True

    def __enter__(self) -> "World":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:  # pragma: no cover
        try:
            self.close()
        except Exception:
            pass

