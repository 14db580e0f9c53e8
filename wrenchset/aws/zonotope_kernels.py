"""Compiled kernels of a zonotope's structure: merged generators, span, facet hyperplanes, vertices.

The structure of a zonotope (merged generators, span, facet hyperplanes,
the sign keys of every facet's vertices) is a small combinatorial loop over
a few dozen generators: a compiled loop costs less than the numpy calls it
replaces.  The facet normals themselves come from
:func:`wrenchset.aws.tableau.hyperplane_normals`.

Sign keys pack one bit per merged generator into an int64 (bit j set: the
generator at +1), as in :mod:`wrenchset.aws.zonotope`.

Every sort here and in :mod:`wrenchset.aws.slice_kernels` and
:mod:`wrenchset.aws.mesh_kernels` is numba's stable merge sort of a
contiguous array (of int64 keys or float64 angles and coordinates): each sort
algorithm, dtype and layout is a compilation of its own, about a second each.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from .tableau import hyperplane_normals

__all__ = ["bits_list", "facet_list", "hyperplane_table", "merged_span", "null_vector_into", "signs_of", "unique_keys",
           "vertices_of"]


@njit
def merged_span(G, parallel_tol, flat_tol):
    """Merge the parallel columns of G (n, k) and find the rank of the result.

    Columns i and j are parallel when their unit vectors differ, up to sign,
    by at most ``parallel_tol``; each joins the group of the first
    representative (a column that joined no earlier group) it is parallel
    to, so that a chain of nearly parallel columns cannot split a group
    (zero columns join none).

    Returns
    -------
    group : int64 (k,)
        Merged generator of each column, -1 for a zero column.
    orient : int8 (k,)
        Column i is ``orient[i]`` times a positive multiple of its group.
    merged : (n, g)
        Sums of the oriented columns of each group.
    rank : int
        Singular values above ``flat_tol`` times the largest.
    U : (n, n)
        Left singular vectors of ``merged`` (identity when g = 0).
    """
    n, k = G.shape
    norm = np.zeros(k)
    for i in range(k):
        acc = 0.0
        for r in range(n):
            acc += G[r, i] * G[r, i]
        norm[i] = np.sqrt(acc)
    nl = 0
    live = np.empty(k, dtype=np.int64)
    for i in range(k):
        if norm[i] > 0:
            live[nl] = i
            nl += 1
    first = np.empty(nl, dtype=np.int64)
    orient = np.zeros(k, dtype=np.int8)
    for a in range(nl):
        i = live[a]
        first[a] = a  # a representative unless it matches an earlier one
        orient[i] = 1
        for b in range(a):
            if first[b] != b:
                continue
            j = live[b]
            dot = 0.0
            for r in range(n):
                dot += G[r, i] * G[r, j]
            o = -1.0 if dot < 0 else 1.0
            gap = 0.0
            for r in range(n):
                v = G[r, i] / norm[i] - o * G[r, j] / norm[j]
                gap += v * v
            if np.sqrt(gap) <= parallel_tol:
                first[a] = b
                orient[i] = -1 if dot < 0 else 1
                break
    is_rep = np.zeros(nl, dtype=np.bool_)
    for a in range(nl):
        is_rep[first[a]] = True
    rank_of = np.empty(nl, dtype=np.int64)
    g = 0
    for a in range(nl):
        g += is_rep[a]
        rank_of[a] = g - 1
    group = np.full(k, -1, dtype=np.int64)
    merged = np.zeros((n, g))
    for a in range(nl):
        i = live[a]
        group[i] = rank_of[first[a]]
        for r in range(n):
            merged[r, group[i]] += orient[i] * G[r, i]
    if g == 0:
        return group, orient, merged, 0, np.eye(n)
    U, sv, _ = np.linalg.svd(merged)
    rank = 0
    for s in sv:
        if s > flat_tol * sv[0]:
            rank += 1
    return group, orient, merged, rank, U


@njit
def _popcount(x) -> int:
    c = 0
    while x:
        x &= x - 1
        c += 1
    return c


@njit
def bits_list(x, out) -> int:
    """Write the set bits of x into out (ascending); return how many."""
    c = 0
    j = 0
    while x:
        if x & 1:
            out[c] = j
            c += 1
        x >>= 1
        j += 1
    return c


@njit
def null_vector_into(M, x) -> None:
    """A null vector x (d,) of the square matrix M of rank d - 1 (overwritten):
    Gaussian elimination with complete pivoting over its first d - 1 pivots,
    then back substitution with the last unknown at 1.
    """
    d = M.shape[0]
    col = np.empty(d, dtype=np.int64)
    for k in range(d):
        col[k] = k
    for k in range(d - 1):
        best, br, bc = -1.0, k, k
        for i in range(k, d):
            for j in range(k, d):
                if abs(M[i, j]) > best:
                    best, br, bc = abs(M[i, j]), i, j
        for j in range(d):
            M[k, j], M[br, j] = M[br, j], M[k, j]
        for i in range(d):
            M[i, k], M[i, bc] = M[i, bc], M[i, k]
        col[k], col[bc] = col[bc], col[k]
        for i in range(k + 1, d):
            f = M[i, k] / M[k, k]
            for j in range(k, d):
                M[i, j] -= f * M[k, j]
    y = np.empty(d)
    y[d - 1] = 1.0
    for k in range(d - 2, -1, -1):
        acc = -M[k, d - 1]
        for j in range(k + 1, d - 1):
            acc -= M[k, j] * y[j]
        y[k] = acc / M[k, k]
    for k in range(d):
        x[col[k]] = y[k]


@njit
def hyperplane_table(hull, merged, flat_tol, Jall, Joff, rowsets, drop, counts):
    """The distinct facet hyperplanes of the full-dimensional zonotope of the
    merged generators in the coordinates of their span, and the corner
    sign keys of the facets on their + side.

    Parameters
    ----------
    hull : (n, d)
        Orthonormal basis of the span of ``merged`` (n, g).
    flat_tol : float
        Rank tolerance (``tol.flat``).
    Jall, Joff, rowsets, drop, counts
        :func:`wrenchset.aws.zonotope.index_sets` of (g, d).

    Returns
    -------
    D : (d, g)
        Unit generator directions in the span's coordinates.
    normals : (H, d)
        Unit normals, one per hyperplane, in the order subsets first span them.
    on, side : int64 (H,)
        Keys of the generators in each hyperplane, and of those off it with
        ``normal . d_j > 0``.
    table, keep : (H, 2^max|F|) int64, bool
        Vertex keys of facet ``+normals[h]`` and which entries are vertices.
        A parallelotope facet (|F| = d - 1) has all 2^(d-1) corners
        (``itertools.product`` order over F); one more generator (|F| = d)
        drops the corners equal to +-sign(lambda) on the support of the
        single linear relation lambda of F (no direction in the hyperplane
        makes every ``lambda_i d_i . x`` of one sign; :func:`null_vector_into`).
    general : bool (H,)
        Hyperplanes with more generators, left to the caller (recursion).
    """
    n, d = hull.shape
    g = merged.shape[1]
    D = np.empty((d, g))
    for j in range(g):
        acc = 0.0
        for a in range(d):
            v = 0.0
            for r in range(n):
                v += hull[r, a] * merged[r, j]
            D[a, j] = v
            acc += v * v
        acc = np.sqrt(acc)
        for a in range(d):
            D[a, j] /= acc
    raw, ok, _ = hyperplane_normals(D, flat_tol, Jall, Joff, rowsets, drop, counts)
    S = raw.shape[0]
    for q in range(S):
        if ok[q]:
            acc = 0.0
            for a in range(d):
                acc += raw[q, a] * raw[q, a]
            acc = np.sqrt(acc)
            for a in range(d):
                raw[q, a] /= acc
    # loops, not ``raw @ D``: numba's matmul brings BLAS bindings and its shape-error messages to compile
    dots = np.zeros((S, g))
    for q in range(S):
        for j in range(g):
            v = 0.0
            for a in range(d):
                v += raw[q, a] * D[a, j]
            dots[q, j] = v
    on_all = np.zeros(S, dtype=np.int64)
    side_all = np.zeros(S, dtype=np.int64)
    for q in range(S):
        if ok[q]:
            on_q = np.int64(0)
            side_q = np.int64(0)
            for j in range(g):
                v = dots[q, j]
                if abs(v) <= flat_tol:
                    on_q |= np.int64(1) << j
                elif v > 0:
                    side_q |= np.int64(1) << j
            on_all[q] = on_q
            side_all[q] = side_q
    # the first subset spanning each hyperplane stands for it
    count = 0
    cand = np.empty(ok.shape[0], dtype=np.int64)
    for q in range(ok.shape[0]):
        if ok[q]:
            cand[count] = q
            count += 1
    cand = cand[:count]
    order = cand[np.argsort(on_all[cand], kind="mergesort")]
    firsts = np.empty(order.shape[0], dtype=np.int64)
    H = 0
    for p in range(order.shape[0]):
        q = order[p]
        if p == 0 or on_all[q] != on_all[order[p - 1]]:
            firsts[H] = q
            H += 1
        elif q < firsts[H - 1]:
            firsts[H - 1] = q
    firsts = firsts[:H][np.argsort(firsts[:H], kind="mergesort")]
    normals = np.empty((H, d))
    on = np.empty(H, dtype=np.int64)
    side = np.empty(H, dtype=np.int64)
    size = np.empty(H, dtype=np.int64)
    for h in range(H):
        q = firsts[h]
        for j in range(d):  # element by element: a row assignment compiles a shape-mismatch error path
            normals[h, j] = raw[q, j]
        on[h] = on_all[q]
        side[h] = side_all[q]
        size[h] = _popcount(on[h])
    largest = 0  # a loop, not size.max(): numba's reduction is a compilation of its own
    for h in range(H):
        largest = max(largest, size[h])
    width = np.int64(1) << largest if H else 1
    table = np.zeros((H, width), dtype=np.int64)
    keep = np.zeros((H, width), dtype=np.bool_)
    general = np.zeros(H, dtype=np.bool_)
    F = np.empty(g, dtype=np.int64)
    M = np.empty((d, d))
    lam = np.empty(d)
    code = np.empty(width, dtype=np.int64)  # bit p: position p of the corner at +1
    lowest = np.zeros(width, dtype=np.int64)  # the index of the lowest set bit of c
    for c in range(2, width):
        lowest[c] = 0 if c & 1 else lowest[c >> 1] + 1
    for h in range(H):
        r = bits_list(on[h], F)
        if r > d:
            general[h] = True
            continue
        support = np.int64(0)
        own = np.int64(0)
        if r == d:
            for a in range(d):
                for p in range(d):
                    M[a, p] = D[a, F[p]]
            null_vector_into(M, lam)
            big = 0.0
            for p in range(d):
                big = max(big, abs(lam[p]))
            for p in range(d):
                if abs(lam[p]) > flat_tol * big:
                    support |= np.int64(1) << p
                    if lam[p] > 0:
                        own |= np.int64(1) << p
        # corner c in itertools.product order: position p at +1 when bit r - 1 - p of c is set;
        # each corner is an earlier one with its lowest set bit added
        table[h, 0] = side[h]
        code[0] = 0
        keep[h, 0] = r == d - 1 or (0 != own and 0 != (own ^ support))
        for c in range(1, np.int64(1) << r):
            p = r - 1 - lowest[c]
            table[h, c] = table[h, c & (c - 1)] | (np.int64(1) << F[p])
            code[c] = code[c & (c - 1)] | (np.int64(1) << p)
            on_support = code[c] & support
            keep[h, c] = r == d - 1 or (on_support != own and on_support != (own ^ support))
    return D, normals, on, side, table, keep, general


@njit
def facet_list(table, keep, g, normals_d, hull, centre, merged, scale):
    """The facets of a zonotope from its hyperplane table: both sides of each
    hyperplane (facet 2h = +normal, 2h + 1 = -normal), their offsets, and the
    distinct vertex keys with each facet's vertices as indices into them.

    ``centre`` and ``merged`` are scaled by ``scale`` (n,).

    Returns
    -------
    normals : (2H, n)
        Unit normals in the ambient scaled coordinates.
    offsets : (2H,)
        ``normal . centre + sum_j |normal . merged_j|``.
    euclidean_normals, euclidean_offsets : (2H, n), (2H,)
        The same facets in the unscaled coordinates, unit normals.
    vertex_keys : int64 (V,)
        Sorted distinct vertex keys.
    facet_vertices : int64
        Indices into ``vertex_keys`` of every facet's vertices, concatenated.
    facet_counts : int64 (2H,)
    """
    H, width = table.shape
    n, d = hull.shape
    full = (np.int64(1) << g) - 1
    normals = np.empty((2 * H, n))
    offsets = np.empty(2 * H)
    for h in range(H):
        for r in range(n):
            v = 0.0
            for a in range(d):
                v += normals_d[h, a] * hull[r, a]
            normals[2 * h, r] = v
            normals[2 * h + 1, r] = -v
        lin = 0.0
        for r in range(n):
            lin += normals[2 * h, r] * centre[r]
        spread = 0.0
        for j in range(g):
            v = 0.0
            for r in range(n):
                v += normals[2 * h, r] * merged[r, j]
            spread += abs(v)
        offsets[2 * h] = lin + spread
        offsets[2 * h + 1] = -lin + spread
    euclidean_normals = np.empty((2 * H, n))
    euclidean_offsets = np.empty(2 * H)
    for f in range(2 * H):
        norm = 0.0
        for r in range(n):
            euclidean_normals[f, r] = normals[f, r] * scale[r]
            norm += euclidean_normals[f, r] ** 2
        norm = np.sqrt(norm)
        for r in range(n):
            euclidean_normals[f, r] /= norm
        euclidean_offsets[f] = offsets[f] / norm
    facet_counts = np.zeros(2 * H, dtype=np.int64)
    total = 0
    for h in range(H):
        for c in range(width):
            if keep[h, c]:
                facet_counts[2 * h] += 1
        facet_counts[2 * h + 1] = facet_counts[2 * h]
        total += 2 * facet_counts[2 * h]
    keys = np.empty(total, dtype=np.int64)
    q = 0
    for h in range(H):
        for s in range(2):
            for c in range(width):
                if keep[h, c]:
                    keys[q] = table[h, c] if s == 0 else full ^ table[h, c]
                    q += 1
    vertex_keys, facet_vertices = unique_keys(keys, g)
    return normals, offsets, euclidean_normals, euclidean_offsets, vertex_keys, facet_vertices, facet_counts


@njit
def unique_keys(keys, g):
    """Sorted distinct keys and the index of each key among them."""
    index = np.empty(keys.shape[0], dtype=np.int64)
    if g <= 30 and (np.int64(1) << g) <= 8 * keys.shape[0]:  # a table over every possible key beats sorting
        rank = np.zeros(np.int64(1) << g, dtype=np.int64)
        for key in keys:
            rank[key] = 1
        count = 0
        for key in range(rank.shape[0]):
            if rank[key]:
                rank[key] = count
                count += 1
        distinct = np.empty(count, dtype=np.int64)
        for i in range(keys.shape[0]):
            index[i] = rank[keys[i]]
            distinct[index[i]] = keys[i]
        return distinct, index
    order = np.argsort(keys, kind="mergesort")
    distinct = np.empty(keys.shape[0], dtype=np.int64)
    count = 0
    for p in range(order.shape[0]):
        key = keys[order[p]]
        if count == 0 or key != distinct[count - 1]:
            distinct[count] = key
            count += 1
        index[order[p]] = count - 1
    return distinct[:count].copy(), index


@njit
def signs_of(keys, g):
    """Sign vectors (V, g) int8 of the keys."""
    out = np.empty((keys.shape[0], g), dtype=np.int8)
    for v in range(keys.shape[0]):
        for j in range(g):
            out[v, j] = 1 if (keys[v] >> j) & 1 else -1
    return out


@njit
def vertices_of(keys, group, orient, centre, generators):
    """Vertices (V, n) ``centre + generators @ sign`` and the sign vectors
    (V, k) int8 of the keys over the merged generators (``group``, ``orient``
    as from :func:`merged_span`; 0 for a zero generator).
    """
    n, k = generators.shape
    V = keys.shape[0]
    signs = np.zeros((V, k), dtype=np.int8)
    points = np.empty((V, n))
    for v in range(V):
        for r in range(n):
            points[v, r] = centre[r]
        for i in range(k):
            if group[i] < 0:
                continue
            s = orient[i] if (keys[v] >> group[i]) & 1 else -orient[i]
            signs[v, i] = s
            for r in range(n):
                points[v, r] += s * generators[r, i]
    return points, signs
