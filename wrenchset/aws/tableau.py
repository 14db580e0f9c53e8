"""The facet normals of a zonotope by hyperplane shifting: a tableau per pose, a null vector per subset.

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

__all__ = ["column_minors", "hyperplane_normals", "null_vector", "split_basis", "tableau_into", "tableau_scratch"]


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
    the number of non-basis generators.
    """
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
    row_of, col_of_row, done, TN, ref, HB, HN, activeN, nonbasis, minors, y.
    """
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
