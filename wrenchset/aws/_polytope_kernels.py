"""Compiled kernels of the one-pose polytopes: zonotope structure and slices.

The structure of a zonotope (merged generators, span, facet hyperplanes,
the sign keys of every facet's vertices) and the vertices of its slice by an
affine 3-flat are small combinatorial loops over a few dozen generators: a
compiled loop costs less than the numpy calls it replaces.  The facet
normals themselves come from :func:`wrenchset.aws.kernels.hyperplane_normals`.

Sign keys pack one bit per merged generator into an int64 (bit j set: the
generator at +1), as in :mod:`wrenchset.aws.zonotope`.

Every sort here is numba's stable merge sort of a contiguous array (of
int64 keys or float64 angles and coordinates): each sort algorithm, dtype
and layout is a compilation of its own, about a second each.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit

from .kernels import hyperplane_normals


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
    live = np.flatnonzero(norm > 0)
    nl = live.shape[0]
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
    rank_of = np.cumsum(is_rep) - 1
    g = int(is_rep.sum())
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
def _bits_list(x, out) -> int:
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
    then back substitution with the last unknown at 1."""
    d = M.shape[0]
    col = np.arange(d)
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
    raw, ok, _ = hyperplane_normals(np.ascontiguousarray(D), flat_tol, Jall, Joff, rowsets, drop, counts)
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
    cand = np.flatnonzero(ok)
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
        normals[h] = raw[q]
        on[h] = on_all[q]
        side[h] = side_all[q]
        size[h] = _popcount(on[h])
    width = np.int64(1) << max(size.max(), 0) if H else 1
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
        r = _bits_list(on[h], F)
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
    as from :func:`merged_span`; 0 for a zero generator)."""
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


# --------------------------------------------------------------------------- slices
@njit
def _triple_inverses(Gm, flat_tol):
    """For every 3-set T of the columns of Gm (3, g) whose unit columns have a
    determinant above ``flat_tol``: ``inv_T = Gm_T^-1`` and
    ``B_T = Gm_T^-1 Gm``.  ``tid[i, j, l]`` (i < j < l) indexes them, -1 for
    a singular T."""
    g = Gm.shape[1]
    tid = np.full((g, g, g), -1, dtype=np.int64)
    nT = g * (g - 1) * (g - 2) // 6
    inv = np.empty((max(nT, 1), 3, 3))
    B = np.empty((max(nT, 1), 3, g))
    norm = np.empty(g)
    for j in range(g):
        norm[j] = np.sqrt(Gm[0, j] ** 2 + Gm[1, j] ** 2 + Gm[2, j] ** 2)
    adj = np.empty((3, 3))
    t = 0
    for i in range(g):
        for j in range(i + 1, g):
            for l in range(j + 1, g):
                x, y, z = Gm[:, i], Gm[:, j], Gm[:, l]
                # the inverse is the adjugate (rows: cross products of the columns) over the determinant
                adj[0, 0] = y[1] * z[2] - y[2] * z[1]
                adj[0, 1] = y[2] * z[0] - y[0] * z[2]
                adj[0, 2] = y[0] * z[1] - y[1] * z[0]
                adj[1, 0] = z[1] * x[2] - z[2] * x[1]
                adj[1, 1] = z[2] * x[0] - z[0] * x[2]
                adj[1, 2] = z[0] * x[1] - z[1] * x[0]
                adj[2, 0] = x[1] * y[2] - x[2] * y[1]
                adj[2, 1] = x[2] * y[0] - x[0] * y[2]
                adj[2, 2] = x[0] * y[1] - x[1] * y[0]
                det = x[0] * adj[0, 0] + x[1] * adj[0, 1] + x[2] * adj[0, 2]
                if not abs(det) > flat_tol * norm[i] * norm[j] * norm[l]:
                    continue
                for p in range(3):
                    for q in range(3):
                        inv[t, p, q] = adj[p, q] / det
                    for c in range(g):
                        B[t, p, c] = inv[t, p, 0] * Gm[0, c] + inv[t, p, 1] * Gm[1, c] + inv[t, p, 2] * Gm[2, c]
                tid[i, j, l] = t
                t += 1
    return tid, inv, B


@njit
def _triples_in(F, nF, tid, out) -> int:
    """The 3-sets of ``F[:nF]`` with an inverse (``tid`` >= 0): rows
    ``(tid, x, y, z)`` of ``out``, x < y < z positions in F; returns how many."""
    c = 0
    for x in range(nF):
        for y in range(x + 1, nF):
            for z in range(y + 1, nF):
                t = tid[F[x], F[y], F[z]]
                if t >= 0:
                    out[c, 0], out[c, 1], out[c, 2], out[c, 3] = t, x, y, z
                    c += 1
    return c


@njit
def _triples_of_hyperplanes(on, tid, nT):
    """For every 3-set T (index ``tid``), the hyperplanes holding it, in
    order: ``members[starts[t]:starts[t + 1]]``."""
    g = tid.shape[0]
    F = np.empty(g, dtype=np.int64)
    triples = np.empty((g * (g - 1) * (g - 2) // 6 + 1, 4), dtype=np.int64)
    starts = np.zeros(nT + 1, dtype=np.int64)
    for pass_ in range(2):
        fill = starts[:-1].copy()
        members = np.empty(starts[nT], dtype=np.int64)
        for h in range(on.shape[0]):
            for i in range(_triples_in(F, _bits_list(on[h], F), tid, triples)):
                t = triples[i, 0]
                if pass_ == 0:
                    starts[t + 1] += 1
                else:
                    members[fill[t]] = h
                    fill[t] += 1
        if pass_ == 0:
            for t in range(nT):
                starts[t + 1] += starts[t]
    return starts, members


@njit
def slice_candidates(merged, centre, moment, on, side, flat_tol, slack):
    """Points of the slice ``{f : (f, moment) in Z}`` of the 6-D zonotope
    ``Z = centre + merged [-1, 1]^g`` among which are all its vertices.

    The facet of Z on the side s of hyperplane h is
    ``centre + s sum_{j not in F} sign(normal . g_j) g_j + Z(g_F)``; its
    slice is the image of ``{u_F in [-1, 1]^F : Gm_F u_F = moment - ...}``,
    whose vertices have every coordinate at a bound but on a basis T of 3
    columns.  A vertex of the slice is a vertex of the slice of a facet (a
    face of a face), hence such a point for some facet and T: the point of
    the sign vector sigma (off T) and T, kept when within ``slack`` of the
    box.  Each (T, sigma) is taken from the first facet holding it; facets
    and (facet, T) whose moments cannot reach ``moment`` (box tests) and
    singular T are skipped.

    Parameters
    ----------
    merged : (6, g), centre : (6,), moment : (3,)
        The zonotope and the moment, in the same (scaled) coordinates.
    on, side : int64 (H,)
        Keys of the generators in each facet hyperplane and of those on its
        + side (:func:`hyperplane_table`).

    Returns
    -------
    points : (P, 3)
        Forces, in the coordinates of ``merged``.
    """
    g = merged.shape[1]
    full = (np.int64(1) << g) - 1
    Gf = merged[:3]
    Gm = np.ascontiguousarray(merged[3:])
    rhs = np.empty(3)
    for p in range(3):
        rhs[p] = moment[p] - centre[3 + p]
    tid, inv, B = _triple_inverses(Gm, flat_tol)
    starts, members = _triples_of_hyperplanes(on, tid, inv.shape[0])
    triples = np.empty((g * (g - 1) * (g - 2) // 6 + 1, 4), dtype=np.int64)
    cap = 256
    points = np.empty((cap, 3))
    count = 0
    F = np.empty(g, dtype=np.int64)
    rest = np.empty(g, dtype=np.int64)
    spread = np.empty(3)
    cols = np.empty((g, 3))  # the columns of B_T of F - T
    u = np.empty(3)
    pf = np.empty(3)
    pm = np.empty(3)
    reach = np.empty(3)
    meets = np.empty(2, dtype=np.bool_)
    for h in range(on.shape[0]):
        nF = _bits_list(on[h], F)
        if nF < 3:
            continue
        off = full & ~on[h]
        for r in range(3):
            pf[r] = 0.0
            pm[r] = 0.0
            reach[r] = 0.0
        for j in range(g):
            if (on[h] >> j) & 1:
                for r in range(3):
                    reach[r] += abs(Gm[r, j])
            else:
                sj = 1.0 if (side[h] >> j) & 1 else -1.0
                for r in range(3):
                    pf[r] += sj * Gf[r, j]
                    pm[r] += sj * Gm[r, j]
        # the moments of facet (h, s) fill a zonotope inside the box s pm +- reach about the centre's
        for q in range(2):
            sgn = 1.0 - 2.0 * q
            meets[q] = True
            for r in range(3):
                if abs(rhs[r] - sgn * pm[r]) > reach[r] * (1.0 + slack):
                    meets[q] = False
        if not (meets[0] or meets[1]):
            continue
        for i in range(_triples_in(F, nF, tid, triples)):
            t, x, y, z = triples[i, 0], triples[i, 1], triples[i, 2], triples[i, 3]
            nr = 0
            for w in range(nF):
                if w != x and w != y and w != z:
                    rest[nr] = F[w]
                    nr += 1
            for r in range(3):
                spread[r] = 0.0
                for e in range(nr):
                    cols[e, r] = B[t, r, rest[e]]
                    spread[r] += abs(cols[e, r])
            for q in range(2):
                if not meets[q]:
                    continue
                sgn = 1.0 - 2.0 * q
                # u_T with the signs off F and every sign on F - T at -1: Gm_T^-1 (rhs - s pm) + sum
                reachable = True
                for r in range(3):
                    v = (inv[t, r, 0] * (rhs[0] - sgn * pm[0]) + inv[t, r, 1] * (rhs[1] - sgn * pm[1])
                         + inv[t, r, 2] * (rhs[2] - sgn * pm[2]))
                    if abs(v) > 1.0 + slack + spread[r]:
                        reachable = False
                    u[r] = v
                    for e in range(nr):
                        u[r] += cols[e, r]
                if not reachable:
                    continue
                fixed = side[h] if q == 0 else off ^ side[h]  # the signs off F, as a key
                # the signs on F - T in Gray-code order: one flips at each step
                for c in range(np.int64(1) << nr):
                    gray = c ^ (c >> 1)
                    if c > 0:
                        e = 0  # the lowest set bit of c
                        while not (c >> e) & 1:
                            e += 1
                        step = -2.0 if (gray >> e) & 1 else 2.0
                        for r in range(3):
                            u[r] += step * cols[e, r]
                    if not (abs(u[0]) <= 1.0 + slack and abs(u[1]) <= 1.0 + slack and abs(u[2]) <= 1.0 + slack):
                        continue
                    key = fixed
                    for e in range(nr):
                        if (gray >> e) & 1:
                            key |= np.int64(1) << rest[e]
                    earlier = False
                    for p in range(starts[t], starts[t + 1]):
                        h2 = members[p]
                        if h2 >= h:
                            break
                        off2 = full & ~on[h2]
                        if (key & off2) == side[h2] or (key & off2) == (off2 ^ side[h2]):
                            earlier = True
                            break
                    if earlier:
                        continue
                    if count == cap:
                        cap *= 2
                        grown = np.empty((cap, 3))
                        for q in range(count):
                            for r in range(3):
                                grown[q, r] = points[q, r]
                        points = grown
                    for r in range(3):
                        v = centre[r] + sgn * pf[r]
                        for e in range(nr):
                            v += (1.0 if (gray >> e) & 1 else -1.0) * Gf[r, rest[e]]
                        points[count, r] = v + Gf[r, F[x]] * u[0] + Gf[r, F[y]] * u[1] + Gf[r, F[z]] * u[2]
                    count += 1
    return points[:count]


@njit
def distinct_points(points, atol):
    """The points (P, 3) without those within ``atol`` (max norm) of an
    earlier kept one, in their order."""
    P = points.shape[0]
    order = np.argsort(np.ascontiguousarray(points[:, 0]), kind="mergesort")
    kept = np.empty(P, dtype=np.int64)
    nk = 0
    start = 0
    for p in range(P):
        i = order[p]
        while start < nk and points[kept[start], 0] < points[i, 0] - atol:
            start += 1
        dup = False
        for q in range(start, nk):
            j = kept[q]
            if (abs(points[i, 0] - points[j, 0]) <= atol and abs(points[i, 1] - points[j, 1]) <= atol
                    and abs(points[i, 2] - points[j, 2]) <= atol):
                dup = True
                break
        if not dup:
            kept[nk] = i
            nk += 1
    out = np.empty((nk, 3))
    kept = kept[:nk][np.argsort(kept[:nk], kind="mergesort")]
    for q, i in enumerate(kept):
        out[q] = points[i]
    return out


@njit
def slice_polytope(merged, centre, moment, force_scale, on, side, normals, offsets, M0, extent, flat_tol, slack):
    """The slice at moment M0 [N m] of a full-dimensional 6-D zonotope:
    points that include its vertices (:func:`slice_candidates`, repeats
    within ``flat_tol`` times the size removed) and its halfspaces.

    Parameters
    ----------
    merged, centre, moment
        The zonotope's merged generators and centre, and M0, scaled.
    force_scale : (3,)
        The scale of the forces (points are divided by it).
    on, side
        Its hyperplane keys (:func:`hyperplane_table`).
    normals, offsets : (F, 6), (F,)
        Its unit facets in the given coordinates.
    extent : float
        [N] the largest force coordinate the zonotope reaches, |c_f| + sum
        |g_f|: the scale of the tolerances.  Not the offsets of the slice's
        halfspaces: a facet whose force part is nearly zero gives a redundant
        halfspace with a huge offset, which would merge distinct vertices.

    Returns
    -------
    points : (P, 3)
        [N]
    A, d : (K, 3), (K,)
        The halfspaces ``A f <= d`` of the slice, unit rows; facets parallel
        to the slice (no force part) are left out.
    """
    raw = slice_candidates(merged, centre, moment, on, side, flat_tol, slack)
    K = 0
    keep = np.zeros(normals.shape[0], dtype=np.bool_)
    for k in range(normals.shape[0]):
        keep[k] = np.sqrt(normals[k, 0] ** 2 + normals[k, 1] ** 2 + normals[k, 2] ** 2) > flat_tol
        K += keep[k]
    A = np.empty((K, 3))
    d = np.empty(K)
    q = 0
    for k in range(normals.shape[0]):
        if keep[k]:
            norm = np.sqrt(normals[k, 0] ** 2 + normals[k, 1] ** 2 + normals[k, 2] ** 2)
            for r in range(3):
                A[q, r] = normals[k, r] / norm
            d[q] = (offsets[k] - normals[k, 3] * M0[0] - normals[k, 4] * M0[1] - normals[k, 5] * M0[2]) / norm
            q += 1
    for i in range(raw.shape[0]):
        for r in range(3):
            raw[i, r] /= force_scale[r]
    return distinct_points(raw, flat_tol * extent), A, d


@njit
def _cross(P2, a, b, c) -> float:
    return (P2[b, 0] - P2[a, 0]) * (P2[c, 1] - P2[a, 1]) - (P2[b, 1] - P2[a, 1]) * (P2[c, 0] - P2[a, 0])


@njit
def _polygon_ring(P2, order, atol, ring) -> int:
    """Convex hull of the 2-D points ``P2[order]``, counter-clockwise (Andrew's
    monotone chain), then without the corners within ``atol`` of the line
    through their neighbours; writes indices of P2 into ``ring`` (at least
    2 len(order) long) and returns their number.  ``order`` is sorted in place."""
    n = order.shape[0]
    for i in range(1, n):  # lexicographic: insertion sort of a few points
        j = i
        while j > 0 and (P2[order[j - 1], 0] > P2[order[j], 0]
                         or (P2[order[j - 1], 0] == P2[order[j], 0] and P2[order[j - 1], 1] > P2[order[j], 1])):
            order[j - 1], order[j] = order[j], order[j - 1]
            j -= 1
    k = 0
    n_lower = 0
    for step in range(2 * n - 1):
        i = order[step] if step < n else order[2 * n - 2 - step]
        floor = 2 if step < n else n_lower + 1
        while k >= floor and _cross(P2, ring[k - 2], ring[k - 1], i) <= 0:
            k -= 1
        ring[k] = i
        k += 1
        if step == n - 1:
            n_lower = k
    k -= 1  # the last point is the first
    changed = True
    while changed and k > 2:
        changed = False
        for q in range(k):
            a, b, c = ring[q - 1 if q > 0 else k - 1], ring[q], ring[q + 1 if q + 1 < k else 0]
            length = np.sqrt((P2[c, 0] - P2[a, 0]) ** 2 + (P2[c, 1] - P2[a, 1]) ** 2)
            if _cross(P2, a, b, c) <= atol * length:  # b is no corner
                for r in range(q, k - 1):
                    ring[r] = ring[r + 1]
                k -= 1
                changed = True
                break
    return k


@njit
def facet_mesh(points, A, d, atol, flat_atol):
    """The polytope ``{x : A x <= d}`` (unit rows) as a closed triangle mesh
    on the given points, when they include its vertices and lie in it.

    The facets are the planes holding three points or more not on a line
    (one for the points of several; a plane holding only points of one
    found before is that one); each is the counter-clockwise hull of its
    points in its plane, split into a fan.  The mesh is accepted when every
    point is within ``atol`` of the polytope, every polygon edge is met once
    in each direction (a closed surface on the polytope's boundary: the
    whole boundary), and the mean vertex is more than ``flat_atol`` inside
    every halfspace (the polytope has an interior).

    Returns
    -------
    ok : bool
    vertices : int64 (V,)
        Indices of the points that are vertices.
    faces : int64 (T, 3)
        Triangles on ``points[vertices]``, wound counter-clockwise seen from
        outside.
    """
    P, K = points.shape[0], A.shape[0]
    none = np.zeros(0, dtype=np.int64)
    no_faces = np.zeros((0, 3), dtype=np.int64)
    active = np.zeros((K, P), dtype=np.bool_)
    count = np.zeros(K, dtype=np.int64)
    for k in range(K):
        for v in range(P):
            gap = A[k, 0] * points[v, 0] + A[k, 1] * points[v, 1] + A[k, 2] * points[v, 2] - d[k]
            if gap > atol:
                return False, none, no_faces
            if gap >= -atol:
                active[k, v] = True
                count[k] += 1
    # a plane whose points are all on a facet found before (most points first) is that facet
    words = (P + 63) // 64
    bits = np.zeros((K, words), dtype=np.uint64)
    for k in range(K):
        if count[k] >= 3:
            for v in range(P):
                if active[k, v]:
                    bits[k, v // 64] |= np.uint64(1) << np.uint64(v % 64)
    rings = np.empty(2 * int(count.sum()) + 1, dtype=np.int64)
    starts = np.zeros(K + 1, dtype=np.int64)
    planes = np.empty(K, dtype=np.int64)
    nf = 0
    P2 = np.empty((P, 2))
    idx = np.empty(P, dtype=np.int64)
    u = np.empty(3)
    w = np.empty(3)
    for k in np.argsort(-count, kind="mergesort"):
        if count[k] < 3:
            break
        repeat = False
        for f in range(nf):
            q = planes[f]
            repeat = True
            for x in range(words):
                if bits[k, x] & ~bits[q, x]:
                    repeat = False
                    break
            if repeat:
                break
        if repeat:
            continue
        # u, w: an orthonormal basis of the plane with u x w = A[k], u orthogonal to its smallest axis
        ax = 0
        for r in range(1, 3):
            if abs(A[k, r]) < abs(A[k, ax]):
                ax = r
        b, c = (ax + 1) % 3, (ax + 2) % 3
        norm = np.sqrt(A[k, b] ** 2 + A[k, c] ** 2)
        u[ax], u[b], u[c] = 0.0, -A[k, c] / norm, A[k, b] / norm
        w[0] = A[k, 1] * u[2] - A[k, 2] * u[1]
        w[1] = A[k, 2] * u[0] - A[k, 0] * u[2]
        w[2] = A[k, 0] * u[1] - A[k, 1] * u[0]
        n = 0
        for v in range(P):
            if active[k, v]:
                idx[n] = v
                n += 1
                P2[v, 0] = u[0] * points[v, 0] + u[1] * points[v, 1] + u[2] * points[v, 2]
                P2[v, 1] = w[0] * points[v, 0] + w[1] * points[v, 1] + w[2] * points[v, 2]
        size = _polygon_ring(P2, idx[:n], atol, rings[starts[nf]:])
        if size < 3:  # a plane touching along an edge or at a vertex
            continue
        planes[nf] = k
        starts[nf + 1] = starts[nf] + size
        nf += 1
    if nf < 4:
        return False, none, no_faces
    # every directed edge once, and its reverse once
    E = starts[nf]
    edge = np.empty(E, dtype=np.int64)
    for f in range(nf):
        a, b = starts[f], starts[f + 1]
        for i in range(a, b):
            edge[i] = rings[i] * P + rings[i + 1 if i + 1 < b else a]
    edge.sort()
    for i in range(E):
        if i > 0 and edge[i] == edge[i - 1]:
            return False, none, no_faces
        back = (edge[i] % P) * P + edge[i] // P
        j = np.searchsorted(edge, back)
        if j == E or edge[j] != back:
            return False, none, no_faces
    used = np.full(P, -1, dtype=np.int64)
    nv = 0
    for i in range(E):
        if used[rings[i]] < 0:
            used[rings[i]] = nv
            nv += 1
    vertices = np.empty(nv, dtype=np.int64)
    inner = np.zeros(3)
    for v in range(P):
        if used[v] >= 0:
            vertices[used[v]] = v
            for r in range(3):
                inner[r] += points[v, r] / nv
    for k in range(K):
        if d[k] - (A[k, 0] * inner[0] + A[k, 1] * inner[1] + A[k, 2] * inner[2]) <= flat_atol:
            return False, none, no_faces
    faces = np.empty((E - 2 * nf, 3), dtype=np.int64)
    t = 0
    for f in range(nf):
        a = starts[f]
        for i in range(a + 1, starts[f + 1] - 1):
            faces[t, 0] = used[rings[a]]
            faces[t, 1] = used[rings[i]]
            faces[t, 2] = used[rings[i + 1]]
            t += 1
    return True, vertices, faces


@njit
def outward_faces(points, simplices, equations, vertices):
    """Triangles of a qhull hull wound counter-clockwise about their outward
    ``equations[:, :3]``, indexed into ``points[vertices]``."""
    index = np.full(points.shape[0], -1, dtype=np.int64)
    for q in range(vertices.shape[0]):
        index[vertices[q]] = q
    faces = np.empty(simplices.shape, dtype=np.int64)
    for s in range(simplices.shape[0]):
        a, b, c = simplices[s, 0], simplices[s, 1], simplices[s, 2]
        u0, u1, u2 = points[b, 0] - points[a, 0], points[b, 1] - points[a, 1], points[b, 2] - points[a, 2]
        v0, v1, v2 = points[c, 0] - points[a, 0], points[c, 1] - points[a, 1], points[c, 2] - points[a, 2]
        turn = ((u1 * v2 - u2 * v1) * equations[s, 0] + (u2 * v0 - u0 * v2) * equations[s, 1]
                + (u0 * v1 - u1 * v0) * equations[s, 2])
        if turn < 0:
            a, c = c, a
        faces[s, 0] = index[a]
        faces[s, 1] = index[b]
        faces[s, 2] = index[c]
    return faces


@njit
def polygon_fans(vertices, corners, counts, normals):
    """Triangles of convex polygons wound counter-clockwise about their
    outward ``normals`` (F, 3): polygon f is ``vertices[corners[a:a + counts[f]]]``
    (a the sum of the counts before), in any order; its corners are sorted
    by angle about their centroid in its plane, from the first one, and
    split into a fan from the smallest angle."""
    F = counts.shape[0]
    faces = np.empty((max(counts.sum() - 2 * F, 0), 3), dtype=np.int64)
    cmax = max(counts.max(), 1) if F else 1
    rel = np.empty((cmax, 3))
    angle = np.empty(cmax)
    start = 0
    t = 0
    for f in range(F):
        k = counts[f]
        mean = np.zeros(3)
        for i in range(k):
            for r in range(3):
                mean[r] += vertices[corners[start + i], r] / k
        for i in range(k):
            for r in range(3):
                rel[i, r] = vertices[corners[start + i], r] - mean[r]
        norm = np.sqrt(rel[0, 0] ** 2 + rel[0, 1] ** 2 + rel[0, 2] ** 2)
        u0, u1, u2 = rel[0, 0] / norm, rel[0, 1] / norm, rel[0, 2] / norm
        n0, n1, n2 = normals[f, 0], normals[f, 1], normals[f, 2]
        w0, w1, w2 = n1 * u2 - n2 * u1, n2 * u0 - n0 * u2, n0 * u1 - n1 * u0
        for i in range(k):
            angle[i] = np.arctan2(rel[i, 0] * w0 + rel[i, 1] * w1 + rel[i, 2] * w2,
                                  rel[i, 0] * u0 + rel[i, 1] * u1 + rel[i, 2] * u2)
        order = np.argsort(angle[:k], kind="mergesort")
        for i in range(1, k - 1):
            faces[t, 0] = corners[start + order[0]]
            faces[t, 1] = corners[start + order[i]]
            faces[t, 2] = corners[start + order[i + 1]]
            t += 1
        start += k
    return faces
