"""Episodes and tasks on Ray workers give what the serial loop gives, in its order."""

import json
from dataclasses import asdict
from functools import partial

import numpy as np
import pytest

from sonobot.distributed import Spread, fan_out, map_episodes
from ray_fixtures import NEEDS_RAY, local_ray  # noqa: F401 (a fixture)

ray = pytest.importorskip("ray", reason=NEEDS_RAY)


def scripted_episodes(sr_path: str) -> tuple:
    """The privileged controller on the SR pipeline's env stack at 64 px, 2 s episodes: a
    deterministic act that reacts to what each seed's episode shows."""
    from sonobot.agents.pipelines import FORCE_SCALE, make_env
    from sonobot.baselines.scripted import PrivilegedController

    env = make_env("ours", {"image_size": 64, "max_episode_seconds": 2.0}, sr_path)
    controller = PrivilegedController(env.unwrapped)
    return env, lambda obs, info: (controller.act(info) / FORCE_SCALE).astype(np.float32)


def square(x: int) -> int:
    return x * x


def test_episodes_on_two_ray_workers_equal_the_serial_ones_byte_for_byte(local_ray, sr_checkpoint):
    make = partial(scripted_episodes, str(sr_checkpoint))
    seeds = [40, 41, 42, 43, 44]
    serial = map_episodes(make, seeds, Spread())
    spread = map_episodes(make, seeds, Spread(workers=2))
    assert [r.seed for r in spread] == seeds
    assert json.dumps([asdict(r) for r in spread]) == json.dumps([asdict(r) for r in serial])
    assert len({(r.final_probe_x_mm, r.final_probe_y_mm) for r in serial}) > 1  # the seeds gave different episodes


def test_fan_out_keeps_the_order_and_raises_a_task_error(local_ray):
    assert fan_out(square, range(6), Spread(workers=2)) == [0, 1, 4, 9, 16, 25]
    with pytest.raises(Exception, match="multiply sequence"):
        fan_out(square, [1, "a"], Spread(workers=2))


@pytest.mark.expensive
def test_table_one_cells_as_ray_tasks_equal_the_serial_ones(local_ray, tmp_path):
    from sonobot.cli import main

    out = {}
    for workers in ("1", "2"):
        assert main(["experiment", "robustness", "--trials", "2", "--phantoms", "phantom1", "--conditions", "static", "moved",
                     "--methods", "baseline", "--workers", workers, "--out-dir", str(tmp_path / workers),
                     "--cache-dir", str(tmp_path / f"cache{workers}")]) == 0
        out[workers] = (tmp_path / workers / "robustness_episodes.csv").read_text()
    assert out["1"] == out["2"] and out["1"].count("\n") == 5  # header and 2 cells x 2 trials


def test_the_ray_bench_times_the_same_episodes_both_ways_and_refuses_a_serial_spread(local_ray, sr_checkpoint):
    from sonobot.bench.ray import bench

    make = partial(scripted_episodes, str(sr_checkpoint))
    out = bench(make, [40, 41, 42], Spread(workers=2))
    assert out["identical"] and out["episodes"] == 3 and out["seed"] == 40
    assert 0 <= out["ray_start_s"] and 0 <= out["ray_stop_s"] and out["ray_start_s"] + out["ray_stop_s"] <= out["ray_s"]
    assert out["speedup"] == pytest.approx(out["serial_s"] / out["ray_s"], rel=0.02, abs=2e-3)  # rounded to 3 decimals
    with pytest.raises(ValueError, match="--workers >= 2"):
        bench(make, [40], Spread())
