"""What the tests of tests/ray share. The folder has no ``__init__.py``: a package named ``ray``
under tests/ would hide Ray itself. Each module that needs Ray skips, with the reason, where the
optional extra is missing (``pytest.importorskip("ray", reason=NEEDS_RAY)``)."""

import pytest

NEEDS_RAY = "Ray is an optional extra (pip install 'sonobot[ray]'): this test needs it"


@pytest.fixture(scope="session")
def local_ray():
    """A local Ray of 2 CPUs without its dashboard (the code under test uses a Ray already
    connected and leaves it running), shut down at the end of the session by whoever started it."""
    import os
    from pathlib import Path

    import ray

    from sonobot.distributed import WORKER_ENV

    # the workers import the recipes of these tests from this folder
    path = os.pathsep.join(filter(None, (os.environ.get("PYTHONPATH"), str(Path(__file__).resolve().parent))))
    started = not ray.is_initialized()
    if started:
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, runtime_env={"env_vars": dict(WORKER_ENV, PYTHONPATH=path)})
    yield ray
    if started:
        ray.shutdown()
