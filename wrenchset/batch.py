"""Batch calls a chunk of poses at a time, so that their working memory stays bounded.

:func:`wrenchset.solve_statics` with a catenary model (whose Newton solve needs work arrays
several times its result) solves its poses :data:`BATCH_CHUNK` at a time with :func:`chunked`:
the first chunk's result gives the layout of the whole one, whose arrays of P poses are
allocated once and filled chunk by chunk.  The peak memory of a call is then its result, its
inputs and the temporaries of one chunk, whatever the number of poses; every pose is computed
as in one call on the whole batch, so the results are the same to the bit.  The calls whose
kernels write only their result (the linear models' statics, :func:`wrenchset.distribute`,
:func:`wrenchset.aws.capacity_margin`) run whole: a chunk would only add its copy.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["BATCH_CHUNK", "chunked"]

#: Poses a batch entry point solves at a time (the temporaries of one chunk are a few tens of MB).
BATCH_CHUNK = 32768


def chunked(P: int, solve: Callable[[int, int], Any], *, shared: dict[str, Any] | None = None,
            size: int | None = None) -> Any:
    """``solve(start, stop)`` on the poses ``start:stop`` of a batch of ``P``, :data:`BATCH_CHUNK` at
    a time, gathered into one result.

    ``solve`` returns a dataclass whose arrays with the poses first are per pose; its other
    values (text, numbers, arrays of another length) are the same for every chunk and are taken
    from the first one.  Nested dataclasses are gathered the same way, except the fields named in
    ``shared``, whose values (the whole batch's, e.g. its poses) are set as given.  With at most
    one chunk it is ``solve(0, P)`` itself.  ``size``: poses per chunk (default
    :data:`BATCH_CHUNK`).
    """
    size = max(int(BATCH_CHUNK if size is None else size), 1)
    if P <= size:
        return solve(0, P)
    whole = None
    for start in range(0, P, size):
        stop = min(start + size, P)
        part = solve(start, stop)
        if whole is None:
            whole = _allocate(part, stop - start, P, shared or {})  # the layout of the first chunk
        _fill(whole, part, stop - start, slice(start, stop), P, shared or {})
    return whole


def _per_pose(value: Any, n: int) -> bool:
    return isinstance(value, np.ndarray) and value.ndim >= 1 and value.shape[0] == n


def _allocate(part: Any, n: int, P: int, shared: dict[str, Any], made: dict[int, np.ndarray] | None = None) -> Any:
    """An object laid out as ``part`` (a chunk of ``n`` poses) with arrays of ``P`` poses; an array
    that ``part`` holds in several places is one array of the whole result too (``made``).
    """
    made = {} if made is None else made
    if _per_pose(part, n):
        if id(part) not in made:
            made[id(part)] = np.empty((P,) + part.shape[1:], dtype=part.dtype)
        return made[id(part)]
    if not dataclasses.is_dataclass(part) or isinstance(part, type):
        return part
    fields = {}
    for f in dataclasses.fields(part):
        value = getattr(part, f.name)
        fields[f.name] = shared[f.name] if f.name in shared else _allocate(value, n, P, {}, made)
    return type(part)(**fields)


def _fill(whole: Any, part: Any, n: int, rows: slice, P: int, shared: dict[str, Any]) -> None:
    """Copy the per-pose arrays of ``part`` (``n`` poses) into ``rows`` of ``whole``."""
    if not dataclasses.is_dataclass(part) or isinstance(part, type):
        return
    for f in dataclasses.fields(part):
        if f.name in shared:
            continue
        value, into = getattr(part, f.name), getattr(whole, f.name)
        if _per_pose(value, n) and _per_pose(into, P):
            into[rows] = value
        else:
            _fill(into, value, n, rows, P, {})
