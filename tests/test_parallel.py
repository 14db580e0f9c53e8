"""Work split between threads (wrenchset.parallel)."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from wrenchset.parallel import SERIAL_BATCH, chunk_size, run_chunks


@pytest.mark.parametrize("total, chunk", [(5000, 333), (5000, 5000), (SERIAL_BATCH - 1, 10), (0, 10)])
def test_every_item_is_done_once(total, chunk):
    seen = np.zeros(total, dtype=int)

    def task(first, last):
        seen[first:last] += 1

    run_chunks(task, total, chunk)
    assert (seen == 1).all()


def test_an_error_in_a_chunk_is_raised():
    def task(first, last):
        if first >= 2000:
            raise ValueError(f"chunk at {first}")

    with pytest.raises(ValueError, match="chunk at"):
        run_chunks(task, 5000, 1000)


def test_chunk_size_gives_each_thread_several_chunks():
    threads = numba.get_num_threads()
    assert chunk_size(10**6) == min(16384, -(-10**6 // (8 * threads)))
    assert chunk_size(100) == 256 and chunk_size(10**9) == 16384
