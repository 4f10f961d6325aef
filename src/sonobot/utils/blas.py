"""One BLAS thread for a block of small matrix products, the rest of the process untouched.

The ultrasound image multiplies 128x128 matrices every env step. OpenBLAS splits such a
product over all cores; on a machine whose cores are busy (other env workers, training)
the main thread then waits for helper threads the scheduler has not run yet, and the
helpers spin when they do run (measured in the env: the B-mode image took 61 ms with 2
threads on 2 shared cores against 1 ms with one). Environment variables such as
OPENBLAS_NUM_THREADS only act before numpy is imported; :class:`single_blas_thread`
sets the count of the BLAS libraries loaded in this process for the duration of a
``with`` block and restores it afterwards.

The libraries are found by threadpoolctl (the scikit-learn project's: OpenBLAS, MKL, BLIS,
FlexiBLAS), once, when first asked (numpy's BLAS is loaded first). Its
``threadpool_limits`` context scans the loaded libraries on every entry (about a
millisecond); the block here keeps the controllers it found and calls only their get and
set (microseconds), as the env does every step. The count is process-wide while the block
runs: a BLAS call from another Python thread at that moment also runs on one thread.

>>> import numpy as np
>>> with single_blas_thread():
...     float((np.ones((64, 64)) @ np.ones(64))[0])
64.0
"""

from __future__ import annotations

_controllers: list | None = None


def _blas_controllers() -> list:
    """threadpoolctl's controller of every BLAS loaded into this process (numpy's first), found once."""
    global _controllers
    if _controllers is None:
        import numpy  # noqa: F401  (numpy's BLAS must be loaded to be found)
        from threadpoolctl import ThreadpoolController

        _controllers = [c for c in ThreadpoolController().lib_controllers if c.user_api == "blas"]
    return _controllers


def openblas_cores() -> list[str]:
    """The kernel family (e.g. "Haswell", "SkylakeX") each loaded OpenBLAS chose for this CPU,
    in load order; empty if none was found (:mod:`sonobot.utils.kernels` says how it is held)."""
    return [c.architecture for c in _blas_controllers() if c.internal_api == "openblas"]


def blas_threads() -> list[int]:
    """Current thread count of each loaded BLAS (empty if none was found)."""
    return [c.get_num_threads() for c in _blas_controllers()]


class single_blas_thread:
    """``with single_blas_thread(): ...`` runs the block's BLAS calls on one thread (see the module doc)."""

    __slots__ = ("_saved",)

    def __enter__(self) -> "single_blas_thread":
        saved = []
        for c in _blas_controllers():
            n = c.get_num_threads()
            if n != 1:
                c.set_num_threads(1)
                saved.append((c, n))
        self._saved = saved
        return self

    def __exit__(self, *exc) -> None:
        for c, n in self._saved:
            c.set_num_threads(n)
