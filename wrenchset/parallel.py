"""How the batched kernels share a batch between threads.

Every batch kernel is a compiled ``nogil`` function of a range of poses
``first`` to ``last - 1``; :func:`run_batch` and :func:`run_chunks` hand a
batch to numba's number of threads a chunk at a time, so that a thread slowed
by other work on the machine holds up nothing but its own chunk.  No kernel
runs a numba parallel region: starting one costs up to tens of milliseconds
when the cores are busy, which a pose or a few never earn back, and its
compilation (the parfor pass) costs seconds.  Batches below
:data:`SERIAL_BATCH` run on the calling thread alone.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numba as nb

__all__ = ["SERIAL_BATCH", "chunk_size", "run_batch", "run_chunks", "set_threads"]

#: Batches of fewer items than this run on one thread.
SERIAL_BATCH = 1024


def set_threads(threads: int) -> int:
    """Run this process's kernels on ``threads`` of numba's threads, held to [1, ``NUMBA_NUM_THREADS``];
    returns the number set (a sweep's worker processes share the cores this way).
    """
    threads = max(1, min(int(threads), nb.config.NUMBA_NUM_THREADS))
    nb.set_num_threads(threads)
    return threads


def chunk_size(total: int, smallest: int = 256, largest: int = 16384) -> int:
    """Items per chunk for :func:`run_chunks`: eight chunks per thread, but none outside [smallest, largest]."""
    per_thread = -(-total // (8 * max(1, nb.get_num_threads())))
    return max(smallest, min(largest, per_thread))


def run_chunks(task: Callable[[int, int], None], total: int, chunk: int, *, serial: bool | None = None) -> None:
    """``task(first, last)`` over ``[0, total)`` in chunks of ``chunk`` >= 1 items, on numba's number of threads.

    Each chunk goes to the next free thread, so that a thread slowed by other
    work on the machine holds up nothing but its own chunk.  Batches below
    :data:`SERIAL_BATCH` run on the calling thread (or as ``serial`` says, when given).  ``task`` must release
    the GIL (a numba ``nogil`` function) for the threads to run at once.  The
    first exception a chunk raises is raised here, once the chunks already
    running have ended; the chunks not yet started are dropped.
    """
    if chunk < 1:
        raise ValueError(f"chunk: expected a whole number of items >= 1, got {chunk!r}")
    spans = [(first, min(total, first + chunk)) for first in range(0, total, chunk)]
    if serial is None:
        serial = total < SERIAL_BATCH
    threads = 1 if serial else min(nb.get_num_threads(), len(spans))
    if threads <= 1:
        for first, last in spans:
            task(first, last)
        return
    pool = ThreadPoolExecutor(max_workers=threads)
    try:
        for future in [pool.submit(task, first, last) for first, last in spans]:
            future.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def run_batch(kernel: Callable[..., None], total: int, *args, cost: int = 1) -> None:
    """``kernel(first, last, *args)`` over ``[0, total)`` items, in chunks on numba's threads.

    ``kernel`` is a compiled ``nogil`` function that writes the items
    ``first`` to ``last - 1`` of its output arguments.  A batch whose
    ``total * cost`` is below :data:`SERIAL_BATCH` runs on the calling thread,
    so that one pose never waits for threads to start; ``cost`` is an item's
    work in units of one pose's statics.
    """
    if total * cost < SERIAL_BATCH:
        kernel(0, total, *args)
        return
    run_chunks(lambda first, last: kernel(first, last, *args), total, chunk_size(total, max(16, 256 // cost)),
               serial=False)
