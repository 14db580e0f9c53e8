"""When the batched numba kernels run on several threads.

Starting a parallel region costs little on an idle machine but up to tens of
milliseconds when the cores are busy with other work, because every thread
must be scheduled before the region ends.  A batch of a few poses is done long
before that, so small batches run on the calling thread alone.
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Iterator

import numba as nb

__all__ = ["SERIAL_BATCH", "threads_for"]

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
