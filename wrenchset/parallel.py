"""When the batched numba kernels run on several threads.

Starting a parallel region costs little on an idle machine but up to tens of
milliseconds when the cores are busy with other work, because every thread
must be scheduled before the region ends.  A batch of a few poses is done long
before that, so small batches run on the calling thread alone.

:func:`run_chunks` shares a batch between threads a chunk at a time, for the
compiled functions that release the GIL instead of running a parallel loop.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from typing import Callable, Iterator

import numba as nb

__all__ = ["SERIAL_BATCH", "chunk_size", "run_chunks", "threads_for"]

#: Batches of fewer items than this run on one thread.
SERIAL_BATCH = 1024


@contextmanager
def threads_for(batch: int) -> Iterator[None]:
    """Within the block, numba ``parallel=True`` kernels use one thread if
    ``batch`` (poses, or cables times poses) is below :data:`SERIAL_BATCH`."""
    if batch >= SERIAL_BATCH:
        yield
        return
    previous = nb.get_num_threads()
    nb.set_num_threads(1)
    try:
        yield
    finally:
        nb.set_num_threads(previous)


def chunk_size(total: int, smallest: int = 256, largest: int = 16384) -> int:
    """Items per chunk for :func:`run_chunks`: eight chunks per thread, but none outside [smallest, largest]."""
    per_thread = -(-total // (8 * max(1, nb.get_num_threads())))
    return max(smallest, min(largest, per_thread))


def run_chunks(task: Callable[[int, int], None], total: int, chunk: int) -> None:
    """``task(first, last)`` over ``[0, total)`` in chunks of ``chunk`` >= 1 items, on numba's number of threads.

    Each chunk goes to the next free thread, so that a thread slowed by other
    work on the machine holds up nothing but its own chunk.  Batches below
    :data:`SERIAL_BATCH` run on the calling thread.  ``task`` must release
    the GIL (a numba ``nogil`` function) for the threads to run at once.  The
    first exception a chunk raises is raised here, once the chunks already
    running have ended; the chunks not yet started are dropped.
    """
    if chunk < 1:
        raise ValueError(f"chunk: expected a whole number of items >= 1, got {chunk!r}")
    spans = [(first, min(total, first + chunk)) for first in range(0, total, chunk)]
    threads = min(nb.get_num_threads(), len(spans)) if total >= SERIAL_BATCH else 1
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
