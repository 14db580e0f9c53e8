"""Work split between threads (wrenchset.parallel)."""

from __future__ import annotations

import time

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


def test_chunks_not_started_are_dropped_after_an_error():
    started = []

    def task(first, last):
        started.append(first)
        time.sleep(0.002)
        if first == 0:
            raise ValueError("first chunk")

    with pytest.raises(ValueError, match="first chunk"):
        run_chunks(task, 200 * SERIAL_BATCH, SERIAL_BATCH)
    assert len(started) < 100


@pytest.mark.parametrize("chunk", [0, -3])
def test_chunk_must_be_positive(chunk):
    with pytest.raises(ValueError, match="chunk: expected a whole number"):
        run_chunks(lambda first, last: None, 10, chunk)


def test_chunk_size_gives_each_thread_several_chunks():
    threads = numba.get_num_threads()
    assert chunk_size(10**6) == min(16384, -(-10**6 // (8 * threads)))
    assert chunk_size(100) == 256 and chunk_size(10**9) == 16384
