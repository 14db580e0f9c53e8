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
``k x (k + 1)`` block of T formed by the k generators of S outside B and the
k + 1 rows of the basis generators outside S.  With m cables, k <= m - n, so
for 8 cables in 6-D the block is at most 2 x 3.  Every dot product that the
support functions need is then a dot product over those k + 1 rows.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ..bounds import cable_bounds_into
from ..geometry import pose_chords
from ..statics import _columns

#: status codes of :func:`margin_kernel`, see :class:`wrenchset.aws.MarginStatus`.
OK, EMPTY, FLAT = 0, 1, 2


@nb.njit(cache=True, inline="always")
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
        for j in range(m):
            if active[j] and row_of[j] < 0:
                for r in range(n):
                    if not done[r]:
                        v = abs(X[r, j])
                        if v > best:
                            best = v
                            br = r
                            bc = j
        if best <= rank_tol * big0:
            return step
        done[br] = True
        row_of[bc] = br
        col_of_row[br] = bc
        inv = 1.0 / X[br, bc]
        for k in range(ncols):
            X[br, k] *= inv
        X[br, bc] = 1.0
        for r in range(n):
            if r != br:
                f = X[r, bc]
                if f != 0.0:
                    for k in range(ncols):
                        X[r, k] -= f * X[br, k]
                    X[r, bc] = 0.0
    return n


@nb.njit(cache=True, inline="always")
def subset_normal(X, subset, row_of, used, free, outside, B, perm, y, rank_tol) -> int:
    """The normal of the generators ``subset`` in basis coordinates.

    Writes y on the rows ``free[:count]`` (the basis generators outside the
    subset; y is zero elsewhere) and the subset's generators outside the
    basis into ``outside[:count - 1]``.  Returns count, or -1 when the subset
    has rank below n - 1 (a pivot of the small block below ``rank_tol``
    times the size of its columns).
    """
    n = X.shape[0]
    for r in range(n):
        used[r] = False
    k = 0
    for a in range(subset.shape[0]):
        j = subset[a]
        r = row_of[j]
        if r >= 0:
            used[r] = True
        else:
            outside[k] = j
            k += 1
    nf = 0
    for r in range(n):
        if not used[r]:
            free[nf] = r
            nf += 1
    if k == 0:
        y[0] = 1.0
        return 1
    # the block is small next to its columns when the subset is rank deficient;
    # basis columns in the subset are unit vectors, hence the 1
    scale = 1.0
    for a in range(k):
        for r in range(n):
            scale = max(scale, abs(X[r, outside[a]]))
        for f in range(nf):
            B[a, f] = X[free[f], outside[a]]
    for f in range(nf):
        perm[f] = f
    for st in range(k):
        best = 0.0
        ba = st
        bf = st
        for a in range(st, k):
            for f in range(st, nf):
                v = abs(B[a, perm[f]])
                if v > best:
                    best = v
                    ba = a
                    bf = f
        if best <= rank_tol * scale:
            return -1
        if ba != st:
            for f in range(nf):
                B[st, f], B[ba, f] = B[ba, f], B[st, f]
        perm[st], perm[bf] = perm[bf], perm[st]
        piv = B[st, perm[st]]
        for a in range(st + 1, k):
            fct = B[a, perm[st]] / piv
            if fct != 0.0:
                for f in range(st, nf):
                    B[a, perm[f]] -= fct * B[st, perm[f]]
    y[perm[k]] = 1.0
    for st in range(k - 1, -1, -1):
        acc = 0.0
        for f in range(st + 1, nf):
            acc += B[st, perm[f]] * y[perm[f]]
        y[perm[st]] = -acc / B[st, perm[st]]
    return nf


@nb.njit(cache=True, inline="always")
def _in_outside(j, outside, k) -> bool:
    for a in range(k):
        if outside[a] == j:
            return True
    return False


@nb.njit(cache=True)
def hyperplane_normals(directions, active, subsets, rank_tol):
    """Normals (S, d) of the hyperplanes spanned by each subset of the unit
    generator directions (d, k), and which subsets have rank d - 1.

    Returns ``(normals, ok, rank)``; when ``rank < d`` the generators do not
    span R^d and nothing else is computed.
    """
    d, k = directions.shape
    S = subsets.shape[0]
    normals = np.zeros((S, d))
    ok = np.zeros(S, dtype=np.bool_)
    X = np.zeros((d, k + d))
    X[:, :k] = directions
    for r in range(d):
        X[r, k + r] = 1.0
    row_of = np.empty(k, dtype=np.int64)
    col_of_row = np.empty(d, dtype=np.int64)
    done = np.empty(d, dtype=np.bool_)
    rank = tableau_into(X, k, active, rank_tol, row_of, col_of_row, done)
    if rank < d:
        return normals, ok, rank
    used = np.empty(d, dtype=np.bool_)
    free = np.empty(d, dtype=np.int64)
    outside = np.empty(d, dtype=np.int64)
    B = np.empty((d, d + 1))
    perm = np.empty(d + 1, dtype=np.int64)
    y = np.empty(d + 1)
    for q in range(S):
        skip = False
        for a in range(subsets.shape[1]):
            if not active[subsets[q, a]]:
                skip = True
        if skip:
            continue
        nf = subset_normal(X, subsets[q], row_of, used, free, outside, B, perm, y, rank_tol)
        if nf < 0:
            continue
        ok[q] = True
        for c in range(d):
            acc = 0.0
            for f in range(nf):
                acc += y[f] * X[free[f], k + c]
            normals[q, c] = acc
    return normals, ok, rank


@nb.njit(cache=True, parallel=True)
def margin_kernel(position, rpy, anchors, attachments, w, tmin, tmax, validity_k, rows, dscale, subsets,
                  req_centre, req_gens, req_verts, force_centre, force_gens, force_point,
                  rank_tol, block):
    """Capacity margin of a required set at every pose, in the scaled wrench space.

    Per pose: chord geometry, W_u and f_cab (``statics._columns``), chord-force
    bounds (``bounds.cable_bounds_into``), the basis tableau of
    ``[u_i | r0 - c | required generators | required vertices | I]``, then
    ``min_S (h_Z(nu) - h_R(nu)) / |nu|`` over both facets of every subset.
    The required set is ``r0 + Z(req_gens) + conv(req_verts)`` plus the
    force zonotope ``force_centre + Z(force_gens)`` applied at the platform
    point ``force_point``; everything is scaled by ``dscale`` (moments over
    the characteristic length) before use.

    Returns margin (P,) [N], status (P,) int8 (OK, EMPTY, FLAT) and the size
    (P,) [N] of the AWS, ``|c| + sum_i h_i |u_i|``, that scales tolerances.
    """
    P, m = position.shape[0], anchors.shape[0]
    n = rows.shape[0]
    kq = req_gens.shape[0]
    kf = force_gens.shape[0]
    kv = req_verts.shape[0]
    ng = kq + kf
    col_d = m
    col_q = m + 1
    col_v = col_q + ng
    col_e = col_v + kv
    ncols = col_e + n
    margin = np.empty(P)
    status = np.zeros(P, dtype=np.int8)
    size = np.empty(P)
    nblocks = (P + block - 1) // block
    for blk in nb.prange(nblocks):
        R = np.empty((3, 3))
        arm = np.empty((m, 3))
        chord = np.empty((m, 3))
        W = np.empty((n, m))
        rhs = np.empty(n)
        L = np.empty(m)
        c = np.empty(m)
        s = np.empty(m)
        t_lo = np.empty(m)
        t_hi = np.empty(m)
        code = np.zeros(m, dtype=np.int8)
        hlen = np.empty(m)
        active = np.empty(m, dtype=np.bool_)
        centre = np.empty(n)
        X = np.empty((n, ncols))
        Mx = np.empty((n, n))
        w6 = np.empty(6)
        f3 = np.empty(3)
        row_of = np.empty(m, dtype=np.int64)
        col_of_row = np.empty(n, dtype=np.int64)
        done = np.empty(n, dtype=np.bool_)
        used = np.empty(n, dtype=np.bool_)
        free = np.empty(n, dtype=np.int64)
        outside = np.empty(n, dtype=np.int64)
        nonbasis = np.empty(m, dtype=np.int64)
        Bk = np.empty((n, n + 1))
        perm = np.empty(n + 1, dtype=np.int64)
        y = np.empty(n + 1)
        for p in range(blk * block, min(P, (blk + 1) * block)):
            pose_chords(position[p], rpy[p], anchors, attachments, R, arm, chord)
            rhs[:] = 0.0
            _columns(arm, chord, w, rows, W, rhs, L, c, s)
            cable_bounds_into(L, c, s, w, tmin, tmax, validity_k, t_lo, t_hi, code)
            empty = False
            for i in range(m):
                if code[i] != 0:
                    empty = True
            if empty:
                status[p] = EMPTY
                margin[p] = -np.inf
                size[p] = np.nan
                continue
            # centre c = f_cab + W_u t_mid, scaled; unit scaled directions and half-lengths
            for r in range(n):
                centre[r] = -rhs[r]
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
                for r in range(n):
                    X[r, i] /= nrm
                hlen[i] = 0.5 * (t_hi[i] - t_lo[i]) * nrm
                active[i] = hlen[i] > 0.0
                total += hlen[i]
            cnorm = 0.0
            for r in range(n):
                centre[r] *= dscale[r]
                cnorm += centre[r] * centre[r]
            size[p] = np.sqrt(cnorm) + total
            # the required set at this pose: forces applied at Q force_point
            ax = R[0, 0] * force_point[0] + R[0, 1] * force_point[1] + R[0, 2] * force_point[2]
            ay = R[1, 0] * force_point[0] + R[1, 1] * force_point[1] + R[1, 2] * force_point[2]
            az = R[2, 0] * force_point[0] + R[2, 1] * force_point[1] + R[2, 2] * force_point[2]
            for g in range(kf + 1):
                if g == 0:
                    f3[0], f3[1], f3[2] = force_centre[0], force_centre[1], force_centre[2]
                else:
                    f3[0], f3[1], f3[2] = force_gens[g - 1, 0], force_gens[g - 1, 1], force_gens[g - 1, 2]
                w6[0], w6[1], w6[2] = f3[0], f3[1], f3[2]
                w6[3] = ay * f3[2] - az * f3[1]
                w6[4] = az * f3[0] - ax * f3[2]
                w6[5] = ax * f3[1] - ay * f3[0]
                for r in range(n):
                    if g == 0:
                        X[r, col_d] = dscale[r] * (req_centre[r] + w6[rows[r]]) - centre[r]
                    else:
                        X[r, col_q + kq + g - 1] = dscale[r] * w6[rows[r]]
            for r in range(n):
                for q in range(kq):
                    X[r, col_q + q] = dscale[r] * req_gens[q, r]
                for v in range(kv):
                    X[r, col_v + v] = dscale[r] * req_verts[v, r]
                for e in range(n):
                    X[r, col_e + e] = 1.0 if e == r else 0.0
            rank = tableau_into(X, m, active, rank_tol, row_of, col_of_row, done)
            if rank < n:
                status[p] = FLAT
                margin[p] = np.nan
                continue
            for r1 in range(n):
                for r2 in range(n):
                    acc = 0.0
                    for e in range(n):
                        acc += X[r1, col_e + e] * X[r2, col_e + e]
                    Mx[r1, r2] = acc
            nnb = 0
            for j in range(m):
                if row_of[j] < 0:
                    nonbasis[nnb] = j
                    nnb += 1
            best = np.inf
            for q in range(subsets.shape[0]):
                skip = False
                for a in range(subsets.shape[1]):
                    if not active[subsets[q, a]]:
                        skip = True
                if skip:
                    continue
                nf = subset_normal(X, subsets[q], row_of, used, free, outside, Bk, perm, y, rank_tol)
                if nf < 0:
                    continue
                k = nf - 1
                norm2 = 0.0
                reach = 0.0
                for f in range(nf):
                    acc = 0.0
                    for g in range(nf):
                        acc += Mx[free[f], free[g]] * y[g]
                    norm2 += y[f] * acc
                    reach += hlen[col_of_row[free[f]]] * abs(y[f])
                for a in range(nnb):
                    j = nonbasis[a]
                    if _in_outside(j, outside, k):
                        continue
                    acc = 0.0
                    for f in range(nf):
                        acc += y[f] * X[free[f], j]
                    reach += hlen[j] * abs(acc)
                dlt = 0.0
                for f in range(nf):
                    dlt += y[f] * X[free[f], col_d]
                for g in range(ng):
                    acc = 0.0
                    for f in range(nf):
                        acc += y[f] * X[free[f], col_q + g]
                    reach -= abs(acc)
                vmax = 0.0
                vmin = 0.0
                for v in range(kv):
                    acc = 0.0
                    for f in range(nf):
                        acc += y[f] * X[free[f], col_v + v]
                    if v == 0 or acc > vmax:
                        vmax = acc
                    if v == 0 or acc < vmin:
                        vmin = acc
                val = (reach - max(dlt + vmax, -dlt - vmin)) / np.sqrt(norm2)
                if val < best:
                    best = val
            margin[p] = best
    return margin, status, size
