"""The CPU kernels held to AVX2 so that a seed repeats on another machine (sonobot.utils.kernels)."""

import json
import subprocess
import sys

import pytest

from sonobot.utils.kernels import OPT_OUT, PINNED, cpu_flags, pin_kernels

AVX2 = {"sse2", "avx", "avx2", "fma", "avx512f"}


def test_pins_both_on_an_avx2_cpu_and_leaves_what_the_user_set():
    env = {}
    assert pin_kernels(env, AVX2, {}) == PINNED and env == PINNED
    env = {"OPENBLAS_CORETYPE": "Zen"}
    assert pin_kernels(env, AVX2, {}) == {"ONEDNN_MAX_CPU_ISA": "AVX2"} and env["OPENBLAS_CORETYPE"] == "Zen"


def test_never_asks_for_kernels_the_cpu_cannot_run_and_can_be_switched_off():
    env = {}
    assert pin_kernels(env, {"sse2", "avx"}, {}) == {"ONEDNN_MAX_CPU_ISA": "AVX2"}  # a ceiling only
    assert "OPENBLAS_CORETYPE" not in env
    env = {OPT_OUT: "1"}
    assert pin_kernels(env, AVX2, {}) == {} and env == {OPT_OUT: "1"}
    env = {OPT_OUT: "0"}
    assert pin_kernels(env, AVX2, {}) == PINNED


def _settings(code, **env):
    out = subprocess.run([sys.executable, "-c", code + "\nimport json\nfrom sonobot.utils.kernels import kernel_settings\n"
                          "print(json.dumps(kernel_settings()))"], capture_output=True, text=True, timeout=120,
                         env={k: v for k, v in __import__("os").environ.items() if k not in PINNED and k != OPT_OUT} | env)
    assert out.returncode == 0, out.stderr[-2000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.skipif(not {"avx2", "fma"} <= cpu_flags(), reason="needs an x86-64 CPU with AVX2 and FMA")
def test_import_sonobot_holds_numpys_openblas_to_its_avx2_kernels_unless_numpy_came_first():
    first = _settings("import sonobot")
    assert first["OPENBLAS_CORETYPE"] == "Haswell" and first["late"] == [] and set(first["openblas"]) == {"Haswell"}
    late = _settings("import numpy, sonobot")
    assert late["late"] == ["OPENBLAS_CORETYPE"]  # numpy had chosen its kernels already: said, not hidden
    assert "ONEDNN_MAX_CPU_ISA" not in _settings("import torch, sonobot")["late"]  # oneDNN reads it at its first primitive
    native = _settings("import sonobot", SONOBOT_NATIVE_KERNELS="1")
    assert native["OPENBLAS_CORETYPE"] is None and native["late"] == []
