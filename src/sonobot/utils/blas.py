"""One BLAS thread for a block of small matrix products, the rest of the process untouched.

The ultrasound image multiplies 128x128 matrices every env step. OpenBLAS splits such a
product over all cores; on a machine whose cores are busy (other env workers, training)
the main thread then waits for helper threads the scheduler has not run yet, and the
helpers spin when they do run (measured in the env: the B-mode image took 61 ms with 2
threads on 2 shared cores against 1 ms with one). Environment variables such as
OPENBLAS_NUM_THREADS only act before numpy is imported; :class:`single_blas_thread`
sets the count of the OpenBLAS libraries loaded in this process for the duration of a
``with`` block and restores it afterwards (two C calls, under a microsecond).

It finds OpenBLAS through the shared objects mapped into the process (Linux) and the
``openblas_get/set_num_threads`` entry points, with the prefixes and suffixes of the
scipy-openblas builds that numpy's wheels bundle. Anywhere else (another BLAS, another
OS) it does nothing. The count is process-wide while the block runs: a BLAS call from
another Python thread at that moment also runs on one thread.

>>> import numpy as np
>>> with single_blas_thread():
...     float((np.ones((64, 64)) @ np.ones(64))[0])
64.0
"""

from __future__ import annotations

import ctypes
import os

_PREFIXES = ("scipy_", "")
_SUFFIXES = ("64_", "")


def _loaded_openblas_paths() -> list[str]:
    """Paths of the OpenBLAS shared objects mapped into this process (Linux), in load order."""
    paths: list[str] = []
    try:
        with open(f"/proc/{os.getpid()}/maps") as f:
            for line in f:
                path = line.rsplit(None, 1)[-1]
                if path.startswith("/") and "openblas" in os.path.basename(path).lower() and path not in paths:
                    paths.append(path)
    except OSError:
        pass
    return paths


def _entry(lib: ctypes.CDLL, name: str):
    for prefix in _PREFIXES:
        for suffix in _SUFFIXES:
            fn = getattr(lib, f"{prefix}{name}{suffix}", None)
            if fn is not None:
                return fn
    return None


_libs: list[ctypes.CDLL] | None = None


def _openblas_libs() -> list[ctypes.CDLL]:
    """Every OpenBLAS loaded into this process (numpy's first), opened once."""
    global _libs
    if _libs is None:
        import numpy  # noqa: F401  (numpy's BLAS must be loaded to be found)

        found = []
        for path in _loaded_openblas_paths():
            try:
                found.append(ctypes.CDLL(path))
            except OSError:
                continue
        _libs = found
    return _libs


_controls: list[tuple] | None = None


def _openblas_controls() -> list[tuple]:
    """(get, set) thread-count functions of every loaded OpenBLAS, found once."""
    global _controls
    if _controls is None:
        found = []
        for lib in _openblas_libs():
            get, set_ = _entry(lib, "openblas_get_num_threads"), _entry(lib, "openblas_set_num_threads")
            if get is not None and set_ is not None:
                get.restype, get.argtypes = ctypes.c_int, []
                set_.restype, set_.argtypes = None, [ctypes.c_int]
                found.append((get, set_))
        _controls = found
    return _controls


def openblas_cores() -> list[str]:
    """The kernel family (e.g. "Haswell", "SkylakeX") each loaded OpenBLAS chose for this CPU,
    in load order; empty if none was found (:mod:`sonobot.utils.kernels` says how it is held)."""
    cores = []
    for lib in _openblas_libs():
        fn = _entry(lib, "openblas_get_corename")
        if fn is not None:
            fn.restype, fn.argtypes = ctypes.c_char_p, []
            cores.append(fn().decode())
    return cores


def blas_threads() -> list[int]:
    """Current thread count of each loaded OpenBLAS (empty if none was found)."""
    return [get() for get, _ in _openblas_controls()]


class single_blas_thread:
    """``with single_blas_thread(): ...`` runs the block's BLAS calls on one thread (see the module doc)."""

    __slots__ = ("_saved",)

    def __enter__(self) -> "single_blas_thread":
        saved = []
        for get, set_ in _openblas_controls():
            n = get()
            if n != 1:
                set_(1)
                saved.append((set_, n))
        self._saved = saved
        return self

    def __exit__(self, *exc) -> None:
        for set_, n in self._saved:
            set_(n)
