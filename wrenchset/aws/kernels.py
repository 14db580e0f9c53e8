"""Compiled kernels of the available wrench set: facets by hyperplane shifting.

A zonotope ``Z = c + sum_i h_i [-1, 1] u_i`` in R^n (u_i unit generator
directions, h_i >= 0 half-lengths) has one pair of facets for every set S of
n-1 generators of rank n-1: the normal is orthogonal to u_i, i in S, and
the offset is the support function
``h_Z(nu) = nu . c + sum_{i not in S} h_i |nu . u_i|``
(Bouchard, Gosselin and Moore; Gouttefarde and Krut 2010).

The normals are not found by a null-space computation per subset.  Once per
pose a Gauss-Jordan elimination with complete pivoting picks a basis B of n
generators and rewrites everything in its coordinates, ``T = A^-1 [u_1 ...
u_m]`` with ``A = [u_b]_{b in B}`` (so ``T[:, b]`` are unit vectors).  In
these coordinates a normal is ``nu = A^-T y`` with y zero on the rows of the
basis generators in S; what is left is a null vector of the small
``k x (k + 1)`` block of T formed by the k generators J of S outside B and
the k + 1 rows F of the basis generators outside S.  With m cables,
k <= m - n, so for 8 cables in 6-D the block is at most 2 x 3 and y is a
cross product.  Every dot product that the support functions need is then a
dot product over those k + 1 rows.  The subsets are enumerated as the pairs
(J, F) (:func:`wrenchset.aws.zonotope.index_sets`).
"""

from __future__ import annotations

import numpy as np

from .._jit import njit

from ..bounds import cable_bounds_into
from ..pose_core import columns_into, pose_chords
# the status codes of :func:`margin_kernel` (:class:`wrenchset.aws.MarginStatus`); OK is also the
# :class:`~wrenchset.bounds.BoundCode` of a cable with feasible forces
from ..status import EMPTY, FLAT, OK


@njit
def tableau_into(X, m, active, rank_tol, row_of, col_of_row, done) -> int:
    """Gauss-Jordan elimination of X (n, m + e) with complete pivoting over the
    active columns among its first m; returns the rank found.

    On return (full rank) X holds ``A^-1 X`` with A the basis columns: basis
    column j is the unit vector of row ``row_of[j]`` (-1 off the basis), and
    ``col_of_row`` is the inverse map.  Pivots below ``rank_tol`` times the
    largest active entry end the elimination (rank deficient).
    """
    n = X.shape[0]
    ncols = X.shape[1]
    big0 = 0.0
    for j in range(m):
        row_of[j] = -1
        if active[j]:
            for r in range(n):
                big0 = max(big0, abs(X[r, j]))
    for r in range(n):
        done[r] = False
        col_of_row[r] = -1
    if big0 == 0.0:
        return 0
    for step in range(n):
        best = 0.0
        br = -1
        bc = -1
        for r in range(n):
            if not done[r]:
                for j in range(m):
                    v = abs(X[r, j])
                    # ties go to the lowest column, then the lowest row
                    if (v > best or (v == best and j < bc)) and active[j] and row_of[j] < 0:
                        best = v
                        br = r
                        bc = j
        if best <= rank_tol * big0:
            return step
        done[br] = True
        row_of[bc] = br
        col_of_row[br] = bc
        # Every row operation runs over all the columns, from 0: a loop from a
        # variable start is not vectorised (the index might wrap), and on the
        # earlier basis columns (zero in row br) the update is exact anyway.
        inv = 1.0 / X[br, bc]
        for k in range(ncols):
            X[br, k] *= inv
        X[br, bc] = 1.0
        for r in range(n):
            if r != br:
                f = X[r, bc]
                for k in range(ncols):
                    X[r, k] -= f * X[br, k]
                X[r, bc] = 0.0
    return n


@njit(inline="always")
def column_minors(k, Jall, jq, TN, rowsets, drop, counts, minors) -> None:
    """Every s x s minor of the non-basis columns ``J = Jall[jq]``, s = 1..k.

    ``minors[s, i] = det TN[rowsets[s, i, :s], J[:s]]``, by Laplace expansion
    along the last column from the minors of size s - 1 (``drop[s, i, p]``
    is the row set i of size s without its p-th row).  Rows are indexed,
    never sliced: a view per subset would cost more than the arithmetic.
    """
    j = Jall[jq, 0]
    for i in range(counts[1]):
        minors[1, i] = TN[rowsets[1, i, 0], j]
    for sz in range(2, k + 1):
        j = Jall[jq, sz - 1]
        for i in range(counts[sz]):
            acc = 0.0
            sign = 1.0 if sz % 2 == 1 else -1.0
            for p in range(sz):
                acc += sign * TN[rowsets[sz, i, p], j] * minors[sz - 1, drop[sz, i, p]]
                sign = -sign
            minors[sz, i] = acc


@njit(inline="always")
def null_vector(k, fi, minors, drop, y, bound) -> bool:
    """The normal of one facet hyperplane in basis coordinates.

    y (k + 1,) on the k + 1 basis rows F (row set ``fi`` of size k + 1) with
    ``sum_f y_f TN[F_f, J_a] = 0`` for the k non-basis generators J: the
    generalised cross product ``y_f = (-1)^f det TN[F - F_f, J]``
    (a 2-D and a 3-D cross product for k = 1, 2).  False when the subset
    has rank below n - 1: every minor is below ``bound`` (the tolerance times
    Hadamard's bound of the columns).
    """
    if k == 0:
        y[0] = 1.0
        return True
    big = 0.0
    sign = 1.0
    for f in range(k + 1):
        v = sign * minors[k, drop[k + 1, fi, f]]
        y[f] = v
        big = max(big, abs(v))
        sign = -sign
    return big > bound


@njit
def split_basis(X, m, row_of, col_of_row, hlen, active, TN, ref, HB, HN, activeN, nonbasis) -> int:
    """Copy the non-basis generator columns of the tableau X into TN (n, m - n)
    with their sizes ``ref`` (max(1, max |entry|)), half-lengths HN and
    activity; HB the half-lengths of the basis generators by row.  Returns
    the number of non-basis generators."""
    n = X.shape[0]
    nn = 0
    for j in range(m):
        if row_of[j] < 0:
            big = 1.0
            for r in range(n):
                TN[r, nn] = X[r, j]
                big = max(big, abs(X[r, j]))
            ref[nn] = big
            HN[nn] = hlen[j]
            activeN[nn] = active[j]
            nonbasis[nn] = j
            nn += 1
    for r in range(n):
        HB[r] = hlen[col_of_row[r]]
    return nn


@njit
def tableau_scratch(m, n, cmax):
    """Work arrays of the tableau and the facet loop for m generators in R^n:
    row_of, col_of_row, done, TN, ref, HB, HN, activeN, nonbasis, minors, y."""
    nn = max(m - n, 1)
    return (np.empty(m, dtype=np.int64), np.empty(n, dtype=np.int64), np.empty(n, dtype=np.bool_),
            np.empty((n, nn)), np.empty(nn), np.empty(n), np.empty(nn), np.empty(nn, dtype=np.bool_),
            np.empty(nn, dtype=np.int64), np.empty((n + 1, cmax)), np.empty(n + 1))


@njit
def hyperplane_normals(directions, rank_tol, Jall, Joff, rowsets, drop, counts):
    """Normals (S, d) of the facet hyperplanes of the zonotope of the unit
    generator directions (d, g), one per subset in the order of
    :func:`wrenchset.aws.zonotope.index_sets`, and which are proper (rank d - 1).

    Returns ``(normals, ok, rank)``; when ``rank < d`` the directions do not
    span R^d and nothing else is computed.
    """
    d, g = directions.shape
    S = 0
    for k in range(Joff.shape[0] - 1):
        S += (Joff[k + 1] - Joff[k]) * counts[k + 1]
    normals = np.zeros((S, d))
    ok = np.zeros(S, dtype=np.bool_)
    X = np.zeros((d, g + d))
    for r in range(d):
        for c in range(g):
            X[r, c] = directions[r, c]
    for r in range(d):
        X[r, g + r] = 1.0
    active = np.ones(g, dtype=np.bool_)
    row_of, col_of_row, done, TN, ref, HB, HN, activeN, nonbasis, minors, y = tableau_scratch(g, d, rowsets.shape[1])
    rank = tableau_into(X, g, active, rank_tol, row_of, col_of_row, done)
    if rank < d:
        return normals, ok, rank
    split_basis(X, g, row_of, col_of_row, np.ones(g), active, TN, ref, HB, HN, activeN, nonbasis)
    q = 0
    for k in range(Joff.shape[0] - 1):
        for jq in range(Joff[k], Joff[k + 1]):
            bound = rank_tol
            for a in range(k):
                bound *= ref[Jall[jq, a]]
            column_minors(k, Jall, jq, TN, rowsets, drop, counts, minors)
            for fi in range(counts[k + 1]):
                if null_vector(k, fi, minors, drop, y, bound):
                    ok[q] = True
                    for c in range(d):
                        acc = 0.0
                        for f in range(k + 1):
                            acc += y[f] * X[rowsets[k + 1, fi, f], g + c]
                        normals[q, c] = acc
                q += 1
    return normals, ok, rank


@njit
def pose_cables(position, rpy, anchors, attachments, w, tension_min, tension_max, limits, rows,
                R, arm, chord, W, fcab, L, c, s, t_lo, t_hi, code) -> bool:
    """One pose's unit-chord wrench matrix W (n, m), f_cab (n,), chords
    (L, cos and sin of beta_0) and chord-force bounds with their codes;
    False when some cable has no feasible force."""
    pose_chords(position, rpy, anchors, attachments, R, arm, chord)
    for r in range(fcab.shape[0]):
        fcab[r] = 0.0
    columns_into(arm, chord, w, rows, W, fcab, L, c, s)
    for r in range(fcab.shape[0]):
        fcab[r] = -fcab[r]  # columns_into subtracts f_cab from a right-hand side
    cable_bounds_into(L, c, s, w, tension_min, tension_max, limits, t_lo, t_hi, code)
    for i in range(code.shape[0]):
        if code[i] != OK:
            return False
    return True


@njit
def cable_scratch(m, n):
    """Work arrays of :func:`pose_cables`: R, arm, chord, W, f_cab, L, c, s, t_lo, t_hi, code."""
    return (np.empty((3, 3)), np.empty((m, 3)), np.empty((m, 3)), np.empty((n, m)), np.empty(n), np.empty(m),
            np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.zeros(m, dtype=np.int8))


@njit
def pose_aws(position, rpy, anchors, attachments, w, tension_min, tension_max, limits, rows):
    """W_u (n, m), f_cab (n,), cos(beta_0) (m,), t_lo, t_hi (m,) [N] and the
    bound codes (m,) of one pose (a scalar path: no thread start-up)."""
    R, arm, chord, W, fcab, L, c, s, t_lo, t_hi, code = cable_scratch(anchors.shape[0], rows.shape[0])
    pose_cables(position, rpy, anchors, attachments, w, tension_min, tension_max, limits, rows,
                R, arm, chord, W, fcab, L, c, s, t_lo, t_hi, code)
    return W, fcab, c, t_lo, t_hi, code


@njit
def scaled_zonotope_into(W, fcab, t_lo, t_hi, dscale, X, hlen, active, centre) -> float:
    """The AWS in the scaled wrench space: unit directions X[:, :m], half-lengths
    hlen, which are non-zero (active) and the centre ``f_cab + W_u t_mid``;
    returns its size ``|c| + sum_i h_i``."""
    n, m = W.shape
    for r in range(n):
        centre[r] = fcab[r]
    total = 0.0
    for i in range(m):
        mid = 0.5 * (t_lo[i] + t_hi[i])
        nrm = 0.0
        for r in range(n):
            centre[r] += W[r, i] * mid
            v = dscale[r] * W[r, i]
            X[r, i] = v
            nrm += v * v
        nrm = np.sqrt(nrm)
        inv = 1.0 / nrm
        for r in range(n):
            X[r, i] *= inv
        hlen[i] = 0.5 * (t_hi[i] - t_lo[i]) * nrm
        active[i] = hlen[i] > 0.0
        total += hlen[i]
    cnorm = 0.0
    for r in range(n):
        centre[r] *= dscale[r]
        cnorm += centre[r] * centre[r]
    return np.sqrt(cnorm) + total


@njit
def required_into(R, rows, dscale, centre, req_centre, req_gens, req_verts, force_centre, force_gens, force_point,
                  X, col_d, w6) -> None:
    """Columns ``col_d ..`` of the tableau X: the scaled required set relative
    to the AWS centre (``r0 - c``), its generators (its own, then the forces
    at ``Q force_point``), its vertices, then the identity.  ``w6`` (6,) is
    work space for one wrench (an array, not a tuple: indexing a tuple by a
    variable can raise, and that path costs reference counts on every call)."""
    n = rows.shape[0]
    kq = req_gens.shape[0]
    kf = force_gens.shape[0]
    col_q = col_d + 1
    col_v = col_q + kq + kf
    col_e = col_v + req_verts.shape[0]
    ax = R[0, 0] * force_point[0] + R[0, 1] * force_point[1] + R[0, 2] * force_point[2]
    ay = R[1, 0] * force_point[0] + R[1, 1] * force_point[1] + R[1, 2] * force_point[2]
    az = R[2, 0] * force_point[0] + R[2, 1] * force_point[1] + R[2, 2] * force_point[2]
    for g in range(kf + 1):
        if g == 0:
            fx, fy, fz = force_centre[0], force_centre[1], force_centre[2]
        else:
            fx, fy, fz = force_gens[g - 1, 0], force_gens[g - 1, 1], force_gens[g - 1, 2]
        w6[0], w6[1], w6[2] = fx, fy, fz
        w6[3], w6[4], w6[5] = ay * fz - az * fy, az * fx - ax * fz, ax * fy - ay * fx
        for r in range(n):
            if g == 0:
                X[r, col_d] = dscale[r] * (req_centre[r] + w6[rows[r]]) - centre[r]
            else:
                X[r, col_q + kq + g - 1] = dscale[r] * w6[rows[r]]
    for r in range(n):
        for q in range(kq):
            X[r, col_q + q] = dscale[r] * req_gens[q, r]
        for v in range(req_verts.shape[0]):
            X[r, col_v + v] = dscale[r] * req_verts[v, r]
        for e in range(n):
            X[r, col_e + e] = 1.0 if e == r else 0.0


@njit
def facet_scratch(m, n, extra):
    """Work arrays of :func:`facet_minimum` for m generators in R^n and
    ``extra`` columns of the required set: TN, weight, acc, rf.  The columns
    are padded to whole vectors of 4 doubles, the padding zero."""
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
    is one vectorised pass."""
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
            for r in range(n):
                fcab[r] = 0.0
            columns_into(arm, chord, w_, rows, W, fcab, L, c, s)
            for r in range(n):
                fcab[r] = -fcab[r]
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
