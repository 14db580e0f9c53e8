"""The memory layouts of the native solver: its work arrays and its packed robot model.

Each layout is written once, here, and named: the kernels read the arrays by
field name, never by position.

Work arrays
-----------
:func:`carve_work` cuts three flat buffers (float64, int64, int8, of the
lengths :func:`work_sizes` gives) into the arrays of the pose solve, as two
named tuples:

* :class:`PoseWork`, the arrays of one pose: R3 (3, 3), arm, chord (m, 3),
  W (n, m), rhs, fcab (n,), L, c, s, lo, hi, h, g (m,), Z (m, d), t0 (m,),
  G (d, d), a (d,), J, Rg (d, d), y (d,), t (m,), dv, z, r (d,), u (d + 1,),
  active (d + 1,) int64, in_set (2 m,) int8, pos, ang (3,), with d = m - n;
* :class:`GroupWork`, the arrays of a group of L poses, one per lane (the
  innermost index): U (n, m, L), b (n, L), perm (m, L) int64,
  X (n, d + 1, L), ratio, big, factor (L,), pivot (L,) int64, mask (m, L)
  for the elimination (:func:`~wrenchset.distribution._kernels.null_space`);
  W_l (n, m, L), rhs_l, fe_l (n, L), t_l (m, L) and lane_res (2, L) for the
  residuals (:func:`wrenchset.pose_core.balance_residual`); bounds_l
  (5, m, L): lo, hi, cos, sin and length, with cable_l (3, m, L) (rho g,
  tension_min and tension_max repeated over the lanes) and bcode_l (m, L)
  int8 for the bounds of the group (:func:`wrenchset.bounds.cable_bounds_into`
  on them as arrays of m L cables).

The buffers are zeroed: a lane that holds no pose computes on zeros or on an
earlier pose's data (NaN included), and what it computes is never read.
Where m and n are compile-time constants, so are the shapes of the views.

Packed model
------------
:func:`pack_model` puts everything the one-pose solve needs of a robot into
one float64 array: anchors (3 m), attachments (3 m), rho g, tension_min,
tension_max, min-norm weights and reference (m each), the centre of mass (3),
then the scalars of :data:`MODEL_TAIL`; :func:`model_arrays` reads it back.
"""

from __future__ import annotations

from collections import namedtuple
from typing import Any

import numpy as np

from .._jit import njit

__all__ = ["GroupWork", "MODEL_TAIL", "PoseWork", "TAIL", "borrowed_view", "carve_work", "model_arrays", "model_size",
           "tail_index", "take", "view", "work_arrays", "work_sizes"]

PoseWork = namedtuple("PoseWork", "R3 arm chord W rhs fcab L c s lo hi h g Z t0 G a J Rg y t dv z r u active in_set "
                                  "pos ang")
GroupWork = namedtuple("GroupWork", "U b perm X ratio big factor pivot mask W_l rhs_l fe_l t_l lane_res bounds_l "
                                    "cable_l bcode_l")

#: The scalars at the end of a packed model, in order: the weight of platform and payload [N], the
#: validity factor k of Eq 13, the objective code, the tolerances (feasibility, pivot, singular,
#: iteration cap), the sag factor q (:func:`wrenchset.bounds.model_limits`) and the accepted residual.
MODEL_TAIL = ("weight", "validity_k", "objective", "feasibility", "pivot", "singular", "max_iter", "sag_q", "accept")
#: Offset of each scalar of :data:`MODEL_TAIL` from the start of the tail.
TAIL: Any = namedtuple("ModelTail", MODEL_TAIL)(*range(len(MODEL_TAIL)))  # field names known at run time


@njit(inline="always")
def take(buf, start, size):
    """``buf[start:start + size]`` and the offset after it."""
    return buf[start:start + size], start + size


def _view_intrinsic(owned: bool):
    """An intrinsic ``f(buf, start, shape)``: the C-contiguous array of ``shape`` (a tuple of ints)
    over the elements of the C-contiguous ``buf`` from flat index ``start`` on, sharing its memory;
    counted as a reference to ``buf``'s memory when ``owned``, else not counted at all.

    What ``buf.ravel()[start:start + size].reshape(shape)`` gives, with its strides computed in the
    compiled code from the shape (numba's reshape calls a helper the compiler cannot see into, so
    that every stride would be a run-time value), and, not owned, without the two atomic updates
    of a reference count that every owned view costs: some forty views cost a one-pose solve
    more than the solve itself.  The caller keeps ``start + size`` within ``buf``.
    """
    from numba.core import cgutils, types
    from numba.core.extending import intrinsic
    from numba.core.imputils import impl_ret_borrowed, impl_ret_untracked
    from numba.np.arrayobj import make_array, populate_array

    def typer(typingctx, buf, start, shape):
        if not (isinstance(buf, types.Array) and buf.layout == "C" and isinstance(shape, types.BaseTuple)):
            return None
        result = types.Array(buf.dtype, len(shape), "C")

        def codegen(context, builder, sig, args):
            source = make_array(sig.args[0])(context, builder, args[0])
            intp = context.get_value_type(types.intp)
            dims = [context.cast(builder, d, t, types.intp)
                    for d, t in zip(cgutils.unpack_tuple(builder, args[2]), sig.args[2], strict=True)]
            itemsize = intp(context.get_abi_sizeof(context.get_data_type(sig.args[0].dtype)))
            strides, step = [], itemsize
            for dim in reversed(dims):
                strides.insert(0, step)
                step = builder.mul(step, dim)
            offset = context.cast(builder, args[1], sig.args[1], types.intp)
            out = make_array(sig.return_type)(context, builder)
            populate_array(out, data=cgutils.gep_inbounds(builder, source.data, offset), shape=dims,
                           strides=strides, itemsize=itemsize, meminfo=source.meminfo if owned else None,
                           parent=None)
            finish = impl_ret_borrowed if owned else impl_ret_untracked
            return finish(context, builder, sig.return_type, out._getvalue())

        return result(buf, start, shape), codegen

    typer.__name__ = "view" if owned else "borrowed_view"
    return intrinsic(typer)


try:
    #: ``view(buf, start, shape)``: a view of part of ``buf`` that keeps ``buf``'s memory alive.
    view = _view_intrinsic(owned=True)
    #: ``borrowed_view(buf, start, shape)``: the same view, not reference-counted: only of a buffer
    #: that an outer caller holds for as long as the view is used (an argument of the compiled entry
    #: point), and never returned to Python.
    borrowed_view = _view_intrinsic(owned=False)
except ImportError:  # pragma: no cover - numba is a dependency
    view = borrowed_view = None


@njit(inline="always")
def _piece(buf, start, shape):
    """The C-contiguous ``shape`` array at ``buf[start:]`` (:data:`borrowed_view`: ``buf`` is held by
    the caller of the kernel) and the offset after it.
    """
    size = 1
    for dim in shape:
        size *= dim
    return borrowed_view(buf, start, shape), start + size


@njit(inline="always")
def work_arrays(m, n, lanes):
    """The arrays of :func:`carve_work`, the same named tuples, each allocated on its own (the group's
    zeroed): the batch kernel's, because the compiler knows that separate allocations do not
    overlap and optimises the pose solve around them (views of one buffer cost the batch some
    5 to 10 % per pose).  ``tests/test_native.py`` checks that both give the same shapes and dtypes.
    """
    d = m - n
    pose = PoseWork(np.empty((3, 3)), np.empty((m, 3)), np.empty((m, 3)), np.empty((n, m)), np.empty(n), np.empty(n),
                    np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.empty(m),
                    np.empty((m, d)), np.empty(m), np.empty((d, d)), np.empty(d), np.empty((d, d)), np.empty((d, d)),
                    np.empty(d), np.empty(m), np.empty(d), np.empty(d), np.empty(d), np.empty(d + 1),
                    np.empty(d + 1, dtype=np.int64), np.zeros(2 * m, dtype=np.int8), np.empty(3), np.empty(3))
    group = GroupWork(np.zeros((n, m, lanes)), np.zeros((n, lanes)), np.zeros((m, lanes), dtype=np.int64),
                      np.zeros((n, d + 1, lanes)), np.zeros(lanes), np.zeros(lanes), np.zeros(lanes),
                      np.zeros(lanes, dtype=np.int64), np.zeros((m, lanes)), np.zeros((n, m, lanes)),
                      np.zeros((n, lanes)), np.zeros((n, lanes)), np.zeros((m, lanes)), np.zeros((2, lanes)),
                      np.zeros((5, m, lanes)), np.zeros((3, m, lanes)), np.zeros((m, lanes), dtype=np.int8))
    return pose, group


@njit(inline="always")
def carve_work(f, i, b, m, n, lanes):
    """The work arrays for m cables, n DOF and ``lanes`` poses a group, as views of the buffers
    f (float64), i (int64) and b (int8), held by the caller: ``((PoseWork, GroupWork), (floats,
    ints, bytes) used)``.  The one-pose entry's: three arrays to pass rather than some forty.
    """
    d = m - n
    fo = io = bo = 0
    R3, fo = _piece(f, fo, (3, 3))
    arm, fo = _piece(f, fo, (m, 3))
    chord, fo = _piece(f, fo, (m, 3))
    W, fo = _piece(f, fo, (n, m))
    rhs, fo = _piece(f, fo, (n,))
    fcab, fo = _piece(f, fo, (n,))
    L, fo = _piece(f, fo, (m,))
    c, fo = _piece(f, fo, (m,))
    s, fo = _piece(f, fo, (m,))
    lo, fo = _piece(f, fo, (m,))
    hi, fo = _piece(f, fo, (m,))
    h, fo = _piece(f, fo, (m,))
    g, fo = _piece(f, fo, (m,))
    Z, fo = _piece(f, fo, (m, d))
    t0, fo = _piece(f, fo, (m,))
    G, fo = _piece(f, fo, (d, d))
    a, fo = _piece(f, fo, (d,))
    J, fo = _piece(f, fo, (d, d))
    Rg, fo = _piece(f, fo, (d, d))
    y, fo = _piece(f, fo, (d,))
    t, fo = _piece(f, fo, (m,))
    dv, fo = _piece(f, fo, (d,))
    z, fo = _piece(f, fo, (d,))
    r, fo = _piece(f, fo, (d,))
    u, fo = _piece(f, fo, (d + 1,))
    active, io = _piece(i, io, (d + 1,))
    in_set, bo = _piece(b, bo, (2 * m,))
    pos, fo = _piece(f, fo, (3,))
    ang, fo = _piece(f, fo, (3,))
    U, fo = _piece(f, fo, (n, m, lanes))
    rhs_b, fo = _piece(f, fo, (n, lanes))
    perm, io = _piece(i, io, (m, lanes))
    X, fo = _piece(f, fo, (n, d + 1, lanes))
    ratio, fo = _piece(f, fo, (lanes,))
    big, fo = _piece(f, fo, (lanes,))
    factor, fo = _piece(f, fo, (lanes,))
    pivot, io = _piece(i, io, (lanes,))
    mask, fo = _piece(f, fo, (m, lanes))
    W_l, fo = _piece(f, fo, (n, m, lanes))
    rhs_l, fo = _piece(f, fo, (n, lanes))
    fe_l, fo = _piece(f, fo, (n, lanes))
    t_l, fo = _piece(f, fo, (m, lanes))
    lane_res, fo = _piece(f, fo, (2, lanes))
    bounds_l, fo = _piece(f, fo, (5, m, lanes))
    cable_l, fo = _piece(f, fo, (3, m, lanes))
    bcode_l, bo = _piece(b, bo, (m, lanes))
    pose = PoseWork(R3, arm, chord, W, rhs, fcab, L, c, s, lo, hi, h, g, Z, t0, G, a, J, Rg, y, t, dv, z, r, u, active,
                    in_set, pos, ang)
    group = GroupWork(U, rhs_b, perm, X, ratio, big, factor, pivot, mask, W_l, rhs_l, fe_l, t_l, lane_res, bounds_l,
                      cable_l, bcode_l)
    return (pose, group), (fo, io, bo)


def work_sizes(m: int, n: int, lanes: int) -> tuple[int, int, int]:
    """Lengths of the float64, int64 and int8 buffers that :func:`carve_work` cuts for m cables, n DOF
    and ``lanes`` poses a group (``tests/test_native.py`` checks that the carver uses them exactly).
    """
    d = m - n
    pose_floats = 9 + 6 * m + n * m + 2 * n + 7 * m + m * d + m + 3 * d * d + 5 * d + m + d + 1 + 6
    group_floats = lanes * (2 * n * m + 3 * n + n * (d + 1) + 3 + 2 * m + 2 + 8 * m)
    return pose_floats + group_floats, d + 1 + lanes * (m + 1), 2 * m + lanes * m


def model_size(m: int) -> int:
    """Length of the packed model of m cables."""
    return 11 * m + 3 + len(MODEL_TAIL)


def tail_index(m: int, name: str) -> int:
    """Index of the scalar ``name`` of :data:`MODEL_TAIL` in the packed model of m cables."""
    return model_size(m) - len(MODEL_TAIL) + MODEL_TAIL.index(name)


@njit(inline="always")
def model_arrays(model, m):
    """The arrays of a packed model of m cables, as views: anchors and attachments (m, 3), rho g,
    tension_min, tension_max, weights, reference (m,), centre of mass (3,), and the offset of its
    tail (the scalars of :data:`MODEL_TAIL`, at ``offset + TAIL.<name>``).
    """
    o = 0
    anchors, o = _piece(model, o, (m, 3))
    attachments, o = _piece(model, o, (m, 3))
    w, o = _piece(model, o, (m,))
    tension_min, o = _piece(model, o, (m,))
    tension_max, o = _piece(model, o, (m,))
    weights, o = _piece(model, o, (m,))
    ref, o = _piece(model, o, (m,))
    com, o = _piece(model, o, (3,))
    return anchors, attachments, w, tension_min, tension_max, weights, ref, com, o
