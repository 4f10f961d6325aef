"""The same CPU kernels on every x86-64 machine, so that a seed gives the same trajectory.

numpy's OpenBLAS and torch's oneDNN (the SR encoder's convolutions) choose their kernels by
the CPU they load on, AVX2 or AVX-512, and the last bit of a product depends on the kernel. A
contact-rich episode amplifies such a bit into another trajectory: on an AVX-512 machine, 45 of
120 seeded Table I episodes recorded on an AVX2 machine ran to another outcome or length (and
every one differed in some digit); with both libraries held to their AVX2 kernels, all 120
repeated to the last digit (``results/kernels_s25`` in git history, up to commit 5b3b19c).

:func:`pin_kernels` sets ``OPENBLAS_CORETYPE=Haswell`` (only where the CPU has AVX2 and FMA,
which those kernels need) and ``ONEDNN_MAX_CPU_ISA=AVX2`` (a ceiling, harmless anywhere), each
unless it is set already; ``SONOBOT_NATIVE_KERNELS=1`` leaves both alone. OpenBLAS reads its
variable once, when numpy loads, so this must run before numpy is imported: ``import sonobot``
runs it first, and :func:`kernel_settings` says whether it came in time. oneDNN reads its own at
its first primitive (the first convolution torch runs), so importing torch earlier does no harm.

MKL, which torch's dense layers use, is left to itself: holding it to AVX2 too (``MKL_CBWR``) made
every episode part again, so on the AMD machines seen it takes one path whatever the CPU; on an
Intel CPU it may choose otherwise (untested).

:func:`pin_kernels` reads only the environment and ``/proc/cpuinfo``, and imports nothing but the
standard library.
"""

from __future__ import annotations

import os
import sys

PINNED = {"OPENBLAS_CORETYPE": "Haswell", "ONEDNN_MAX_CPU_ISA": "AVX2"}
"""The variables :func:`pin_kernels` sets, and their values."""
NEEDS = {"OPENBLAS_CORETYPE": ("avx2", "fma")}
"""CPU flags without which a variable is left unset (its kernels would not run there)."""
OPT_OUT = "SONOBOT_NATIVE_KERNELS"
"""Set to 1 to let each library choose its kernels for this CPU (faster on some, not repeatable)."""
LIBRARIES = {"OPENBLAS_CORETYPE": "numpy"}
"""The module whose import reads a variable (oneDNN's is read later, at its first primitive)."""

_late: set[str] = set()  # variables set after the module that reads them had loaded


def cpu_info() -> tuple[str | None, set[str]]:
    """The CPU's model name and feature flags, from one read of ``/proc/cpuinfo`` (Linux; None
    and an empty set elsewhere)."""
    model, flags = None, None
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if model is None and line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                elif flags is None and line.startswith("flags"):
                    flags = set(line.split(":", 1)[1].split())
                if model is not None and flags is not None:
                    break
    except OSError:
        pass
    return model, flags or set()


def cpu_flags() -> set[str]:
    """The CPU's feature flags (Linux; an empty set elsewhere)."""
    return cpu_info()[1]


def pin_kernels(environ=None, flags: set[str] | None = None, loaded=None) -> dict[str, str]:
    """Set the variables of :data:`PINNED` that are unset and that this CPU can run, in
    `environ` (default ``os.environ``); returns those it set. `flags`: the CPU's flags (default
    :func:`cpu_flags`); `loaded`: the names of the modules already imported (default
    ``sys.modules``), to note a variable set too late to act."""
    environ = os.environ if environ is None else environ
    if environ.get(OPT_OUT, "") not in ("", "0"):
        return {}
    flags = cpu_flags() if flags is None else flags
    loaded = sys.modules if loaded is None else loaded
    done = {}
    for name, value in PINNED.items():
        if name in environ or not all(f in flags for f in NEEDS.get(name, ())):
            continue
        environ[name] = value
        done[name] = value
        if LIBRARIES.get(name) in loaded and environ is os.environ:
            _late.add(name)
    return done


def kernel_settings() -> dict:
    """What chose this process's kernels: each variable of :data:`PINNED` as set (None: unset),
    under "late" those that :func:`pin_kernels` set after their library had loaded, and under
    "openblas" the kernels each loaded OpenBLAS runs (loads numpy)."""
    from sonobot.utils.blas import openblas_cores

    return {**{name: os.environ.get(name) for name in PINNED}, "late": sorted(_late), "openblas": openblas_cores()}
