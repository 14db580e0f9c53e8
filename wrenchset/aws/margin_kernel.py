"""The compiled capacity margin of a batch of poses (:func:`margin_kernel`).

Per pose: the cables and the zonotope of :mod:`wrenchset.aws.pose_kernels`,
the tableau and the subsets of :mod:`wrenchset.aws.tableau`, and the smallest
signed distance from the required set to a facet (:func:`facet_minimum`).
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from ..bounds import cable_bounds_into
from ..pose_core import columns_into, pose_chords

# the status codes of :func:`margin_kernel` (:class:`wrenchset.aws.MarginStatus`); OK is also the
# :class:`~wrenchset.bounds.BoundCode` of a cable with feasible forces
from ..status import EMPTY, FLAT, OK
from .pose_kernels import cable_scratch, required_into, scaled_zonotope_into
from .tableau import column_minors, null_vector, split_basis, tableau_into, tableau_scratch

__all__ = ["EMPTY", "FLAT", "OK", "facet_minimum", "facet_scratch", "margin_kernel"]


@njit
def facet_scratch(m, n, extra):
    """Work arrays of :func:`facet_minimum` for m generators in R^n and
    ``extra`` columns of the required set: TN, weight, acc, rf.  The columns
    are padded to whole vectors of 4 doubles, the padding zero.
    """
    width = (max(m - n, 1) + extra + n + 3) // 4 * 4
    return np.zeros((n, width)), np.zeros(width), np.empty(width), np.empty(n + 1, dtype=np.int64)


@njit(fastmath={"reassoc", "contract"})
def facet_minimum(k_count, Jall, Joff, rowsets, drop, counts, TN, nnb, ng, kv, ref, HB, HN, activeN, box, rank_tol,
                  minors, y, weight, acc, rf) -> float:
    """``min (h_Z(nu) - h_R(nu)) / |nu|`` over both facets of every hyperplane.

    TN (n, >= nnb + 1 + ng + kv + n) holds, in basis coordinates, the
    non-basis generators, then ``r0 - c``, the required generators, the
    required vertices and ``E = A^-1`` (scaled), zero beyond: every dot
    product a facet needs, and its normal ``nu = E' y``, is one pass over the
    k + 1 rows of its y, all columns at once.  ``weight`` is HN on the
    non-basis generators (zero on those of the facet), -1 on the required
    generators, ``-box`` on the components of nu (the half-widths (n,) of
    the axis-aligned generators of the required set, scaled) and zero
    elsewhere: the support of the AWS less that of the required zonotope is
    ``sum_f HB_f |y_f| + sum_c weight_c |acc_c|``.

    The passes run over every column of TN, from 0, so that they are
    vectorised; the minimum is taken of ``num |num| / |nu|^2``, which orders
    the facets as the margin does, with one square root at the end.
    """
    nd = TN.shape[1]
    cd = nnb
    cv = nnb + 1 + ng
    ce = cv + kv
    n = HB.shape[0]
    best = np.inf
    for c in range(nd):
        weight[c] = 0.0
    for j in range(nnb):
        weight[j] = HN[j]
    for q in range(ng):
        weight[cd + 1 + q] = -1.0
    for c in range(n):
        weight[ce + c] = -box[c]
    for k in range(k_count):
        nf = k + 1
        for jq in range(Joff[k], Joff[k + 1]):
            skip = False
            for a in range(k):
                if not activeN[Jall[jq, a]]:
                    skip = True
            if skip:
                continue
            bound = rank_tol
            for a in range(k):
                weight[Jall[jq, a]] = 0.0
                bound *= ref[Jall[jq, a]]
            column_minors(k, Jall, jq, TN, rowsets, drop, counts, minors)
            for fi in range(counts[nf]):
                if not null_vector(k, fi, minors, drop, y, bound):
                    continue
                reach = 0.0
                for f in range(nf):
                    r = rowsets[nf, fi, f]
                    rf[f] = r
                    reach += HB[r] * abs(y[f])
                rows_times_y(nf, rf, y, TN, acc)
                for c in range(nd):
                    reach += weight[c] * abs(acc[c])
                norm2 = 0.0
                for c in range(ce, ce + n):
                    norm2 += acc[c] * acc[c]
                dlt = acc[cd]
                vmax = 0.0
                vmin = 0.0
                for v in range(kv):
                    a = acc[cv + v]
                    if v == 0 or a > vmax:
                        vmax = a
                    if v == 0 or a < vmin:
                        vmin = a
                num = reach - max(dlt + vmax, -dlt - vmin)
                best = min(best, num * abs(num) / norm2)
            for a in range(k):
                weight[Jall[jq, a]] = HN[Jall[jq, a]]
    return np.sign(best) * np.sqrt(abs(best))


@njit(inline="always")
def rows_times_y(nf, rf, y, TN, acc) -> None:
    """``acc = sum_f y[f] TN[rf[f], :]``, written out for up to three rows
    (every facet of a robot with m <= n + 2 cables) so that the column loop
    is one vectorised pass.
    """
    nd = TN.shape[1]
    if nf == 1:
        r0, y0 = rf[0], y[0]
        for c in range(nd):
            acc[c] = y0 * TN[r0, c]
    elif nf == 2:
        r0, r1, y0, y1 = rf[0], rf[1], y[0], y[1]
        for c in range(nd):
            acc[c] = y0 * TN[r0, c] + y1 * TN[r1, c]
    elif nf == 3:
        r0, r1, r2, y0, y1, y2 = rf[0], rf[1], rf[2], y[0], y[1], y[2]
        for c in range(nd):
            acc[c] = y0 * TN[r0, c] + y1 * TN[r1, c] + y2 * TN[r2, c]
    else:
        for c in range(nd):
            acc[c] = 0.0
        for f in range(nf):
            r, yf = rf[f], y[f]
            for c in range(nd):
                acc[c] += yf * TN[r, c]


@njit(nogil=True)
def margin_kernel(first, last, position, rpy, anchors, attachments, w, tension_min, tension_max, limits, rows, dscale,
                  Jall, Joff, rowsets, drop, counts, req_centre, req_gens, req_verts, req_box, force_centre, force_gens,
                  force_point, rank_tol, margin, status, size) -> None:
    """Capacity margin of a required set at every pose, in the scaled wrench space.

    Per pose: chord geometry, W_u and f_cab (``pose_core.columns_into``), chord-force
    bounds (``bounds.cable_bounds_into``), the basis tableau of
    ``[u_i | r0 - c | required generators | required vertices | I]``, then
    ``min (h_Z(nu) - h_R(nu)) / |nu|`` over both facets of every hyperplane
    (index sets of :func:`wrenchset.aws.zonotope.index_sets`).  The required
    set is ``r0 + Z(req_gens) + conv(req_verts)``, plus the box of half-widths
    ``req_box`` (n,) around it (generators along the wrench axes, taken
    through the normal's components rather than as tableau columns), plus
    the force zonotope ``force_centre + Z(force_gens)`` applied at the
    platform point ``force_point``; everything is scaled by ``dscale``
    (moments over the characteristic length) before use.  Poses ``first``
    to ``last - 1`` are done, with work arrays created once per call
    (:func:`wrenchset.parallel.run_batch` hands a batch to the threads a
    chunk at a time).

    No array is counted per pose: a view such as ``position[p]`` counts a
    reference on its memory (an atomic operation, on a cache line every
    thread shares), and so does each array a function passes on to others
    that may raise, at every call (about 6 ns an array).  The pose's inputs
    and the cable data go through thread-owned copies.

    Writes margin (P,) [N], status (P,) int8 (OK, EMPTY, FLAT) and the size
    (P,) [N] of the AWS, ``|c| + sum_i h_i |u_i|``, that scales tolerances.
    """
    if first < last:
        m = anchors.shape[0]
        n = rows.shape[0]
        ng = req_gens.shape[0] + force_gens.shape[0]
        kv = req_verts.shape[0]
        extra = 1 + ng + kv
        col_e = m + extra
        R, arm, chord, W, fcab, L, c, s, t_lo, t_hi, code = cable_scratch(m, n)
        hlen = np.empty(m)
        active = np.empty(m, dtype=np.bool_)
        centre = np.empty(n)
        X = np.empty((n, col_e + n))
        row_of, col_of_row, done, _, ref, HB, HN, activeN, nonbasis, minors, y = tableau_scratch(m, n, rowsets.shape[1])
        TN, weight, acc, rf = facet_scratch(m, n, extra)
        # thread-owned copies: a count of references on them per pose stays off the cache line both threads read
        w_, tension_min_, tension_max_ = w.copy(), tension_min.copy(), tension_max.copy()
        w6 = np.empty(6)
        box = np.empty(n)
        for r in range(n):
            box[r] = dscale[r] * req_box[r]
        pos = np.empty(3)
        ang = np.empty(3)
        for p in range(first, last):
            for k in range(3):
                pos[k] = position[p, k]
                ang[k] = rpy[p, k]
            # pose_cables, written out (it would count references on all its arrays)
            pose_chords(pos, ang, anchors, attachments, R, arm, chord)
            columns_into(arm, chord, w_, rows, W, fcab, L, c, s)
            cable_bounds_into(L, c, s, w_, tension_min_, tension_max_, limits, t_lo, t_hi, code)
            empty = False
            for i in range(m):
                empty |= code[i] != OK
            if empty:
                status[p] = EMPTY
                margin[p] = -np.inf
                size[p] = np.nan
                continue
            size[p] = scaled_zonotope_into(W, fcab, t_lo, t_hi, dscale, X, hlen, active, centre)
            required_into(R, rows, dscale, centre, req_centre, req_gens, req_verts, force_centre, force_gens,
                          force_point, X, m, w6)
            rank = tableau_into(X, m, active, rank_tol, row_of, col_of_row, done)
            if rank < n:
                status[p] = FLAT
                margin[p] = np.nan
                continue
            status[p] = OK
            nnb = split_basis(X, m, row_of, col_of_row, hlen, active, TN, ref, HB, HN, activeN, nonbasis)
            for r in range(n):
                for e in range(extra + n):
                    TN[r, nnb + e] = X[r, m + e]
            margin[p] = facet_minimum(Joff.shape[0] - 1, Jall, Joff, rowsets, drop, counts, TN, nnb, ng, kv, ref,
                                      HB, HN, activeN, box, rank_tol, minors, y, weight, acc, rf)
