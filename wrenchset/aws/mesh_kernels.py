"""Compiled kernels of the meshes of 3-D polytopes: facets as triangle fans, outward faces.

:func:`facet_mesh` triangulates the facets of a 3-D polytope given by its
points and facet hyperplanes; :func:`outward_faces` orients a hull's
simplices outwards and :func:`polygon_fans` turns convex polygons into fans.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit

__all__ = ["facet_mesh", "outward_faces", "polygon_fans"]


@njit
def _cross(P2, a, b, c) -> float:
    return (P2[b, 0] - P2[a, 0]) * (P2[c, 1] - P2[a, 1]) - (P2[b, 1] - P2[a, 1]) * (P2[c, 0] - P2[a, 0])


@njit
def _polygon_ring(P2, order, atol, ring) -> int:
    """Convex hull of the 2-D points ``P2[order]``, counter-clockwise (Andrew's
    monotone chain), then without the corners within ``atol`` of the line
    through their neighbours; writes indices of P2 into ``ring`` (at least
    2 len(order) long) and returns their number.  ``order`` is sorted in place.
    """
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
    edge = edge[np.argsort(edge, kind="mergesort")]  # the module's one sort: no quicksort to compile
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
    ``equations[:, :3]``, indexed into ``points[vertices]``.
    """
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
    split into a fan from the smallest angle.
    """
    F = counts.shape[0]
    faces = np.empty((max(counts.sum() - 2 * F, 0), 3), dtype=np.int64)
    cmax = 1  # a loop, not counts.max(): numba's reduction is a compilation of its own
    for f in range(F):
        cmax = max(cmax, counts[f])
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
