"""single_blas_thread: one OpenBLAS thread inside the block, the previous count after it."""

import numpy as np
import pytest

from sonobot.utils.blas import blas_threads, single_blas_thread


def test_one_thread_inside_the_block_and_restored_after():
    before = blas_threads()
    if not before:
        pytest.skip("no OpenBLAS found in this process (another BLAS or OS)")
    a = np.random.default_rng(0).random((128, 128), dtype=np.float32)
    expected = a @ a
    with single_blas_thread():
        assert blas_threads() == [1] * len(before)
        np.testing.assert_allclose(a @ a, expected, rtol=1e-5)  # same products, one thread (summed in another order)
    assert blas_threads() == before


def test_restored_when_the_block_raises():
    before = blas_threads()
    with pytest.raises(RuntimeError), single_blas_thread():
        raise RuntimeError
    assert blas_threads() == before
