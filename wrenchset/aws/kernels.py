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
def null_vector(k, Jall, jq, Fall, fq, TN, ref, y, B, perm, rank_tol) -> bool:
    """The normal of one facet hyperplane in basis coordinates.

    y (k + 1,) on the basis rows ``F = Fall[fq]`` with
    ``sum_f y_f TN[F_f, J_a] = 0`` for the k non-basis generators
    ``J = Jall[jq]`` (rows are indexed, not sliced: a view per subset would
    cost more than the arithmetic).  Closed forms for k <= 2 (a 2-D and a 3-D cross
    product), Gaussian elimination with complete pivoting above.  False when
    the generators have rank below n - 1: the result is small next to
    ``rank_tol`` times the product of the columns' sizes ``ref`` (>= 1, the
    basis columns being unit vectors).
    """
    if k == 0:
        y[0] = 1.0
        return True
    if k == 1:
        j = Jall[jq, 0]
        a0 = TN[Fall[fq, 0], j]
        a1 = TN[Fall[fq, 1], j]
        y[0] = a1
        y[1] = -a0
        return max(abs(a0), abs(a1)) > rank_tol * ref[j]
    if k == 2:
        j0, j1 = Jall[jq, 0], Jall[jq, 1]
        f0, f1, f2 = Fall[fq, 0], Fall[fq, 1], Fall[fq, 2]
        a0, a1, a2 = TN[f0, j0], TN[f1, j0], TN[f2, j0]
        b0, b1, b2 = TN[f0, j1], TN[f1, j1], TN[f2, j1]
        y[0] = a1 * b2 - a2 * b1
        y[1] = a2 * b0 - a0 * b2
        y[2] = a0 * b1 - a1 * b0
        return max(abs(y[0]), abs(y[1]), abs(y[2])) > rank_tol * ref[j0] * ref[j1]
    nf = k + 1
    scale = 1.0
    for a in range(k):
        scale = max(scale, ref[Jall[jq, a]])
        for f in range(nf):
            B[a, f] = TN[Fall[fq, f], Jall[jq, a]]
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
            return False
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
    return True


@nb.njit(cache=True, inline="always")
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


@nb.njit(cache=True)
def hyperplane_normals(directions, rank_tol, Jall, Joff, Fall, Foff):
    """Normals (S, d) of the facet hyperplanes of the zonotope of the unit
    generator directions (d, g), one per index pair of
    :func:`wrenchset.aws.zonotope.index_sets`, and which are proper (rank d - 1).

    Returns ``(normals, ok, rank)``; when ``rank < d`` the directions do not
    span R^d and nothing else is computed.
    """
    d, g = directions.shape
    S = 0
    for k in range(Joff.shape[0] - 1):
        S += (Joff[k + 1] - Joff[k]) * (Foff[k + 1] - Foff[k])
    normals = np.zeros((S, d))
    ok = np.zeros(S, dtype=np.bool_)
    X = np.zeros((d, g + d))
    X[:, :g] = directions
    for r in range(d):
        X[r, g + r] = 1.0
    active = np.ones(g, dtype=np.bool_)
    row_of = np.empty(g, dtype=np.int64)
    col_of_row = np.empty(d, dtype=np.int64)
    done = np.empty(d, dtype=np.bool_)
    rank = tableau_into(X, g, active, rank_tol, row_of, col_of_row, done)
    if rank < d:
        return normals, ok, rank
    nn = max(g - d, 1)
    TN = np.empty((d, nn))
    ref = np.empty(nn)
    HB = np.empty(d)
    HN = np.empty(nn)
    activeN = np.empty(nn, dtype=np.bool_)
    nonbasis = np.empty(nn, dtype=np.int64)
    split_basis(X, g, row_of, col_of_row, np.ones(g), active, TN, ref, HB, HN, activeN, nonbasis)
    B = np.empty((d, d + 1))
    perm = np.empty(d + 1, dtype=np.int64)
    y = np.empty(d + 1)
    q = 0
    for k in range(Joff.shape[0] - 1):
        for jq in range(Joff[k], Joff[k + 1]):
            for fq in range(Foff[k], Foff[k + 1]):
                if null_vector(k, Jall, jq, Fall, fq, TN, ref, y, B, perm, rank_tol):
                    ok[q] = True
                    for c in range(d):
                        acc = 0.0
                        for f in range(k + 1):
                            acc += y[f] * X[Fall[fq, f], g + c]
                        normals[q, c] = acc
                q += 1
    return normals, ok, rank


@nb.njit(cache=True, parallel=True)
def margin_kernel(position, rpy, anchors, attachments, w, tmin, tmax, validity_k, rows, dscale,
                  Jall, Joff, Fall, Foff, req_centre, req_gens, req_verts, force_centre, force_gens, force_point,
                  rank_tol, block):
    """Capacity margin of a required set at every pose, in the scaled wrench space.

    Per pose: chord geometry, W_u and f_cab (``statics._columns``), chord-force
    bounds (``bounds.cable_bounds_into``), the basis tableau of
    ``[u_i | r0 - c | required generators | required vertices | I]``, then
    ``min (h_Z(nu) - h_R(nu)) / |nu|`` over both facets of every hyperplane
    (index sets of :func:`wrenchset.aws.zonotope.index_sets`).  The required
    set is ``r0 + Z(req_gens) + conv(req_verts)`` plus the force zonotope
    ``force_centre + Z(force_gens)`` applied at the platform point
    ``force_point``; everything is scaled by ``dscale`` (moments over the
    characteristic length) before use.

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
    nn = max(m - n, 1)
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
        TN = np.empty((n, nn))
        ref = np.empty(nn)
        HB = np.empty(n)
        HN = np.empty(nn)
        activeN = np.empty(nn, dtype=np.bool_)
        nonbasis = np.empty(nn, dtype=np.int64)
        inJ = np.zeros(nn, dtype=np.bool_)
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
            # |nu|^2 = y' E E' y with E = A^-1 (scaled)
            for r1 in range(n):
                for r2 in range(n):
                    acc = 0.0
                    for e in range(n):
                        acc += X[r1, col_e + e] * X[r2, col_e + e]
                    Mx[r1, r2] = acc
            nnb = split_basis(X, m, row_of, col_of_row, hlen, active, TN, ref, HB, HN, activeN, nonbasis)
            best = np.inf
            for k in range(Joff.shape[0] - 1):
                nf = k + 1
                for jq in range(Joff[k], Joff[k + 1]):
                    skip = False
                    for a in range(k):
                        if not activeN[Jall[jq, a]]:
                            skip = True
                    if skip:
                        continue
                    for a in range(k):
                        inJ[Jall[jq, a]] = True
                    for fq in range(Foff[k], Foff[k + 1]):
                        if not null_vector(k, Jall, jq, Fall, fq, TN, ref, y, Bk, perm, rank_tol):
                            continue
                        norm2 = 0.0
                        reach = 0.0
                        dlt = 0.0
                        for f in range(nf):
                            rf = Fall[fq, f]
                            acc = 0.0
                            for g in range(nf):
                                acc += Mx[rf, Fall[fq, g]] * y[g]
                            norm2 += y[f] * acc
                            reach += HB[rf] * abs(y[f])
                            dlt += y[f] * X[rf, col_d]
                        for j in range(nnb):
                            if inJ[j]:
                                continue
                            acc = 0.0
                            for f in range(nf):
                                acc += y[f] * TN[Fall[fq, f], j]
                            reach += HN[j] * abs(acc)
                        for g in range(ng):
                            acc = 0.0
                            for f in range(nf):
                                acc += y[f] * X[Fall[fq, f], col_q + g]
                            reach -= abs(acc)
                        vmax = 0.0
                        vmin = 0.0
                        for v in range(kv):
                            acc = 0.0
                            for f in range(nf):
                                acc += y[f] * X[Fall[fq, f], col_v + v]
                            if v == 0 or acc > vmax:
                                vmax = acc
                            if v == 0 or acc < vmin:
                                vmin = acc
                        val = (reach - max(dlt + vmax, -dlt - vmin)) / np.sqrt(norm2)
                        if val < best:
                            best = val
                    for a in range(k):
                        inJ[Jall[jq, a]] = False
            margin[p] = best
    return margin, status, size
