"""``sonobot bench sim``: physics step, camera render and reset times (medians, one process).

``physics_step_us`` is one inner-loop step as the controller runs it: joint state read,
inverse dynamics + PD torques, the world step (motion, disturbances, Bullet). The goal
is physics plus one camera frame for one 10 Hz agent step at 128x128 within 10 ms.
"""

from __future__ import annotations

import numpy as np

from sonobot.sim.world import CameraConfig, World, WorldConfig
from sonobot.utils.timing import add_bench_arguments, machine, median_seconds, write_json

AGENT_HZ = 10


def _ik_comparison(world: World, repeats: int, n: int = 200) -> dict:
    """Analytic UR IK (sonobot.control) against PyBullet's iterative IK: time per call and the
    worst probe-face position error over `n` random reachable face poses (probe pointing down)."""
    import pybullet as p

    from sonobot.control.kinematics import fk, flange_from_tool, ik_nearest
    from sonobot.sim.arm import FACE_ORIENTATION, T_FLANGE_FACE
    from sonobot.sim.world import HOME_Q

    rng = np.random.default_rng(0)
    q_home = np.array(HOME_Q)
    targets = []
    for _ in range(n):
        T = np.eye(4)
        T[:3, :3] = FACE_ORIENTATION
        T[:3, 3] = (rng.uniform(0.22, 0.42), rng.uniform(-0.12, 0.12), rng.uniform(0.05, 0.2))
        targets.append(T)
    flanges = [flange_from_tool(T, T_FLANGE_FACE) for T in targets]
    cid = world._cid

    def analytic():
        return [ik_nearest(F, q_home) for F in flanges]

    def bullet():
        out = []
        for T in targets:
            for j, qj in zip(world.joint_ids, q_home):
                p.resetJointState(world.robot, j, qj, physicsClientId=cid)
            out.append(np.array(p.calculateInverseKinematics(world.robot, world.face_link, T[:3, 3].tolist(), [0, 0, 0, 1],
                                                             maxNumIterations=100, residualThreshold=1e-6, physicsClientId=cid))[:6])
        return out

    res = {}
    for name, fn in (("analytic", analytic), ("pybullet", bullet)):
        sols = fn()
        err = max(float(np.linalg.norm((fk(q) @ T_FLANGE_FACE)[:3, 3] - T[:3, 3])) for q, T in zip(sols, targets))
        res[name] = {"us": round(median_seconds(fn, max(3, repeats // 2)) / n * 1e6, 2), "max_error_m": err}
    return res


def add_arguments(parser) -> None:
    add_bench_arguments(parser)


def run(args) -> int:
    repeats = max(3, int(args.repeats))
    world = World(WorldConfig(phantom="phantom1"), seed=0)
    q0, _ = world.joint_state()

    def physics_step():
        q, qd = world.joint_state()
        world.step(world.inverse_dynamics(q, qd, 2500.0 * (q0 - q) - 100.0 * qd))

    physics_s = median_seconds(lambda: [physics_step() for _ in range(240)], repeats) / 240
    reset_s = median_seconds(lambda: world.reset(), repeats, number=5)
    ik = _ik_comparison(world, repeats)
    world.close()
    render_ms = {}
    for size in (64, 128, 256):
        w = World(WorldConfig(camera=CameraConfig(width=size, height=size)), seed=0)
        render_ms[str(size)] = median_seconds(w.render, repeats, number=10) * 1e3
        w.close()
    steps_per_agent = world.config.physics_hz // AGENT_HZ
    agent_ms = steps_per_agent * physics_s * 1e3 + render_ms["128"]
    result = {
        "physics_step_us": round(physics_s * 1e6, 2),
        "render_ms": {k: round(v, 3) for k, v in render_ms.items()},
        "reset_ms": round(reset_s * 1e3, 3),
        "agent_step_ms_10hz_128": round(agent_ms, 3),
        "ik": ik,
        "machine": machine(),
    }
    print(f"{'physics step':<28}{result['physics_step_us']:>10.1f} us")
    for k, v in result["render_ms"].items():
        print(f"{'render ' + k + 'x' + k:<28}{v:>10.2f} ms")
    print(f"{'reset':<28}{result['reset_ms']:>10.2f} ms")
    print(f"{'10 Hz agent step (128)':<28}{agent_ms:>10.2f} ms  (goal <= 10 ms)")
    for name, v in ik.items():
        print(f"{'IK ' + name:<28}{v['us']:>10.1f} us   max position error {v['max_error_m']:.1e} m")
    write_json(args.json, result)
    return 0
