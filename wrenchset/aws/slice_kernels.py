"""Compiled kernels of the slices of a zonotope by an affine 3-flat (a moment, or a force, held fixed).

The vertices of a slice are the points where the flat meets the zonotope's
2-faces (:func:`slice_candidates`); :func:`slice_polytope` keeps the distinct
ones with the facets they lie on, for :mod:`wrenchset.aws.mesh_kernels`.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from .zonotope_kernels import bits_list

__all__ = ["distinct_points", "slice_candidates", "slice_polytope"]


@njit
def _triple_inverses(Gm, flat_tol):
    """For every 3-set T of the columns of Gm (3, g) whose unit columns have a
    determinant above ``flat_tol``: ``inv_T = Gm_T^-1`` and
    ``B_T = Gm_T^-1 Gm``.  ``tid[i, j, l]`` (i < j < l) indexes them, -1 for
    a singular T.
    """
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
    ``(tid, x, y, z)`` of ``out``, x < y < z positions in F; returns how many.
    """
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
    order: ``members[starts[t]:starts[t + 1]]``.
    """
    g = tid.shape[0]
    F = np.empty(g, dtype=np.int64)
    triples = np.empty((g * (g - 1) * (g - 2) // 6 + 1, 4), dtype=np.int64)
    starts = np.zeros(nT + 1, dtype=np.int64)
    for pass_ in range(2):
        fill = starts[:-1].copy()
        members = np.empty(starts[nT], dtype=np.int64)
        for h in range(on.shape[0]):
            for i in range(_triples_in(F, bits_list(on[h], F), tid, triples)):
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
    Gm = np.empty((merged.shape[0] - 3, merged.shape[1]))  # a copy by loops: no ascontiguousarray to compile
    for r in range(Gm.shape[0]):
        for j in range(Gm.shape[1]):
            Gm[r, j] = merged[r + 3, j]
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
        nF = bits_list(on[h], F)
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
    earlier kept one, in their order.
    """
    P = points.shape[0]
    first = np.empty(P)
    for p in range(P):
        first[p] = points[p, 0]
    order = np.argsort(first, kind="mergesort")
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
    for q in range(nk):  # element by element: a row assignment compiles a shape-mismatch error path
        for j in range(3):
            out[q, j] = points[kept[q], j]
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
