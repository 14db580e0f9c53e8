"""Zonotopes in H- and V-representation, built from their generators.

A zonotope ``Z = {c + G u : |u_i| <= 1}`` (c (n,), G (n, k) half-generators)
is the Minkowski sum of the segments ``[-g_i, g_i]``.  Its structure is read
off the generators, without a general convex hull:

* parallel generators add up to one segment, zero ones vanish (merged first);
* its dimension d is the rank of G; when d < n the zonotope is *flat* and
  lives in the affine hull ``{w : E w = e}``, handled in coordinates of that
  hull;
* every facet is parallel to a set of d - 1 merged generators of rank d - 1,
  normal nu, offset the support ``h_Z(nu) = nu . c + sum_i |nu . g_i|``
  (hyperplane shifting, :mod:`wrenchset.aws.kernels`); subsets spanning the
  same hyperplane are merged by the set of generators orthogonal to it;
* a vertex is ``c + G sigma`` for a sign vector sigma; the vertices of the
  facet of normal nu have ``sigma_i = sign(nu . g_i)`` off the facet's
  generators F and, on F, the sign vectors of the vertices of the (d - 1)-
  dimensional zonotope of F (all 2^(d-1) of them when |F| = d - 1, else by
  recursion).

Distances are measured in a scaled space ``w_s = scale * w`` so that, for
wrenches, forces [N] and moments [N m] / characteristic length compare.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
from scipy.linalg import null_space

from ..exceptions import WrenchSetError
from ..tolerances import tol
from .kernels import hyperplane_normals

__all__ = ["Zonotope", "index_sets"]

#: sign vectors are packed into int64 keys, one bit per merged generator.
MAX_GENERATORS = 62


@lru_cache(maxsize=64)
def index_sets(g: int, d: int) -> tuple[np.ndarray, ...]:
    """The (d - 1)-subsets of g generators, as the kernels enumerate them.

    Relative to a basis of d generators, a subset S is a set J of k of the
    g - d others together with the basis minus a set F of k + 1 of its rows,
    k = 0 .. min(g - d, d - 1): ``sum_k C(g - d, k) C(d, k + 1) = C(g, d - 1)``
    pairs (J, F), J outer, F inner.

    Returns
    -------
    J, J_offsets : int64 arrays
        Rows ``J[J_offsets[k]:J_offsets[k + 1], :k]`` are the k-sets of
        ``range(g - d)``, lexicographic (padded).
    rowsets : int64 (d + 1, C_max, d)
        ``rowsets[s, i, :s]``: the i-th s-set of ``range(d)``, lexicographic.
    drop : int64 (d + 1, C_max, d)
        ``drop[s, i, p]``: the index of row set (s, i) without its p-th row.
    counts : int64 (d + 1,)
        ``C(d, s)``.
    """
    kmax = min(g - d, d - 1)
    Js = [list(itertools.combinations(range(g - d), k)) for k in range(kmax + 1)]
    width = max(kmax, 1)
    J = np.array([list(t) + [0] * (width - len(t)) for grp in Js for t in grp], dtype=np.int64).reshape(-1, width)
    J_offsets = np.cumsum([0] + [len(grp) for grp in Js]).astype(np.int64)
    sets = [list(itertools.combinations(range(d), sz)) for sz in range(d + 1)]
    cmax = max(len(x) for x in sets)
    rowsets = np.zeros((d + 1, cmax, max(d, 1)), dtype=np.int64)
    drop = np.zeros((d + 1, cmax, max(d, 1)), dtype=np.int64)
    for sz in range(1, d + 1):
        where = {t: i for i, t in enumerate(sets[sz - 1])}
        for i, t in enumerate(sets[sz]):
            rowsets[sz, i, :sz] = t
            drop[sz, i, :sz] = [where[t[:p] + t[p + 1:]] for p in range(sz)]
    counts = np.array([len(x) for x in sets], dtype=np.int64)
    return J, J_offsets, rowsets, drop, counts


@lru_cache(maxsize=16)
def _corner_bits(r: int) -> np.ndarray:
    """(2^r, r) 0/1 table of every corner of the r-cube."""
    return np.array(list(itertools.product((0, 1), repeat=r)), dtype=np.int64).reshape(-1, r)


def _unit_columns(D: np.ndarray) -> np.ndarray:
    return D / np.linalg.norm(D, axis=0)


def _hyperplanes(D: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distinct facet hyperplanes of the full-dimensional zonotope of the unit,
    pairwise non-parallel directions D (d, g): unit normals (H, d) and the
    generators orthogonal to each, (H, g) bool."""
    d, g = D.shape
    normals, ok, _ = hyperplane_normals(np.ascontiguousarray(D), tol.flat, *index_sets(g, d))
    normals = normals[ok]
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    on = np.abs(normals @ D) <= tol.flat
    _, first = np.unique(np.packbits(on, axis=1), axis=0, return_index=True)
    first = np.sort(first)
    return normals[first], on[first]


def _facet_keys(D: np.ndarray, normals: np.ndarray, on: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertex keys of the facets ``+normals[h]`` and ``-normals[h]``, interleaved
    (facet 2h, then 2h + 1), concatenated; and the number of vertices of each."""
    d, g = D.shape
    H = len(normals)
    side = normals @ D > 0  # signs off the facet generators (entries on F are ignored)
    bits = np.int64(1) << np.arange(g, dtype=np.int64)
    full = (np.int64(1) << g) - 1
    base = np.where(on, 0, side.astype(np.int64)) @ bits
    count = on.sum(axis=1)
    if np.all(count == d - 1):  # every facet a parallelotope: all 2^(d-1) corners
        F = np.nonzero(on)[1].reshape(H, d - 1)
        plus = base[:, None] + bits[F] @ _corner_bits(d - 1).T  # (H, 2^(d-1))
        keys = np.stack([plus, full ^ plus], axis=1)
        return keys.ravel(), np.full(2 * H, plus.shape[1])
    # facets of the same generator count together: keys (H, C) of every corner, and which are vertices
    width = 1 << int(count.max())
    table = np.zeros((H, width), dtype=np.int64)
    keep = np.zeros((H, width), dtype=bool)
    for size in np.unique(count):
        rows = np.flatnonzero(count == size)
        F = np.nonzero(on[rows])[1].reshape(len(rows), size)
        corner = _corner_bits(size)
        if size <= d:
            table[rows, :len(corner)] = base[rows, None] + (bits[F] @ corner.T)
            keep[rows, :len(corner)] = True if size == d - 1 else _one_excess_vertices(D, F, corner)
            continue
        for a, h in enumerate(rows):  # the facet is the (d-1)-zonotope of its generators, in its hyperplane
            basis = null_space(normals[h][None, :])
            sub = _vertex_signs(_unit_columns(basis.T @ D[:, F[a]]))
            table[h, :len(sub)] = base[h] + (sub > 0).astype(np.int64) @ bits[F[a]]
            keep[h, :len(sub)] = True
    both = np.stack([table, full ^ table], axis=1)  # (H, 2, C): facet 2h, then 2h + 1
    mask = np.stack([keep, keep], axis=1)
    return both[mask], mask.sum(axis=2).ravel()


def _one_excess_vertices(D: np.ndarray, F: np.ndarray, corner: np.ndarray) -> np.ndarray:
    """Which corners (C, d) 0/1 of each facet (H, d generators F spanning a
    (d-1)-dimensional hyperplane) are its vertices: (H, C) bool.

    The d generators have a single linear relation lambda (one circuit, its
    support).  A sign vector is a vertex unless it equals +-sign(lambda) on
    that support: no direction in the hyperplane makes every
    ``lambda_i g_i . x`` of one sign, and the generators off the support are
    free.
    """
    _, _, vt = np.linalg.svd(np.transpose(D[:, F], (1, 0, 2)))
    lam = vt[:, -1, :]  # (H, d)
    bits = np.int64(1) << np.arange(corner.shape[1], dtype=np.int64)
    support = (np.abs(lam) > tol.flat * np.abs(lam).max(axis=1, keepdims=True)).astype(np.int64) @ bits
    own = (lam > 0).astype(np.int64) @ bits & support
    code = corner @ bits  # (C,)
    on_support = code[None, :] & support[:, None]
    return (on_support != own[:, None]) & (on_support != (own ^ support)[:, None])


def _unique_keys(keys: np.ndarray, g: int) -> tuple[np.ndarray, np.ndarray]:
    """Sorted distinct keys and the index of each key among them."""
    if g <= 22:  # a table over every possible key beats sorting
        present = np.zeros(1 << g, dtype=np.bool_)
        present[keys] = True
        index = np.cumsum(present) - 1
        return np.flatnonzero(present).astype(np.int64), index[keys]
    return np.unique(keys, return_inverse=True)


def _vertex_signs(D: np.ndarray) -> np.ndarray:
    """Sign vectors (V, g) of the vertices of the full-dimensional zonotope of
    the unit, pairwise non-parallel directions D (d, g)."""
    d, g = D.shape
    if d == 0:
        return np.ones((1, g), dtype=np.int8)
    normals, on = _hyperplanes(D)
    keys, _ = _facet_keys(D, normals, on)
    return _signs_of(_unique_keys(keys, g)[0], g)


def _signs_of(keys: np.ndarray, g: int) -> np.ndarray:
    return (((keys[:, None] >> np.arange(g, dtype=np.int64)) & 1) * 2 - 1).astype(np.int8)


@dataclass(frozen=True)
class _Structure:
    group: np.ndarray  # (k,) merged generator of each generator, -1 for a zero one
    orient: np.ndarray  # (k,) +-1: generator i is orient_i times a positive multiple of its group's
    merged: np.ndarray  # (n, g) merged generators, scaled
    hull: np.ndarray  # (n, d) orthonormal basis of the span, scaled
    normal_space: np.ndarray  # (n, n - d) orthonormal basis of its complement, scaled
    normals: np.ndarray  # (F, n) unit facet normals, scaled
    offsets: np.ndarray  # (F,) scaled offsets
    vertex_keys: np.ndarray  # (V,) sign keys over the merged generators
    facet_vertices: np.ndarray  # vertex indices of every facet, concatenated
    facet_counts: np.ndarray  # (F,) how many for each facet


@dataclass(frozen=True, eq=False)
class Zonotope:
    """The zonotope ``{centre + generators @ u : |u_i| <= 1}``.

    Parameters
    ----------
    centre : ndarray (n,)
    generators : ndarray (n, k)
        Half-generators, one per column.
    scale : ndarray (n,), optional
        Weights of the metric in which distances are measured:
        ``|w|_s = |scale * w|`` (default ones).  For wrenches, 1 on forces
        and 1 / characteristic length on moments.

    Notes
    -----
    Every result is computed once, on first use.  Facets come in opposite
    pairs (``normals[2 h]``, ``normals[2 h + 1] = -normals[2 h]``).
    """

    centre: np.ndarray
    generators: np.ndarray
    scale: np.ndarray | None = None

    def __post_init__(self):
        c = np.asarray(self.centre, dtype=float)
        G = np.asarray(self.generators, dtype=float)
        if c.ndim != 1 or G.ndim != 2 or G.shape[0] != c.shape[0]:
            raise WrenchSetError(f"zonotope: centre (n,) and generators (n, k) expected, got shapes "
                                 f"{np.shape(self.centre)} and {np.shape(self.generators)}")
        s = np.ones_like(c) if self.scale is None else np.asarray(self.scale, dtype=float)
        if s.shape != c.shape or not np.all(s > 0):
            raise WrenchSetError(f"zonotope: scale must be {c.shape[0]} positive numbers, got {self.scale!r}")
        if not (np.all(np.isfinite(c)) and np.all(np.isfinite(G))):
            raise WrenchSetError("zonotope: centre and generators must be finite")
        object.__setattr__(self, "centre", c)
        object.__setattr__(self, "generators", G)
        object.__setattr__(self, "scale", s)

    # ----------------------------------------------------------------- structure
    @property
    def n(self) -> int:
        """Dimension of the ambient space."""
        return self.centre.shape[0]

    @cached_property
    def _s(self) -> _Structure:
        G = self.scale[:, None] * self.generators
        group, orient, merged = _merge_parallel(G)
        n, g = merged.shape
        if g > MAX_GENERATORS:
            raise WrenchSetError(f"zonotope: {g} distinct generator directions; exact enumeration is "
                                 f"limited to {MAX_GENERATORS}")
        if g:
            U, sv, _ = np.linalg.svd(merged)
            d = int(np.sum(sv > tol.flat * sv[0]))
        else:
            U, d = np.eye(n), 0
        hull, normal_space = U[:, :d], U[:, d:]
        if d == 0:
            return _Structure(group, orient, merged, hull, normal_space, np.zeros((0, n)), np.zeros(0),
                              np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64))
        D = _unit_columns(hull.T @ merged)
        normals_d, on = _hyperplanes(D)
        keys, counts = _facet_keys(D, normals_d, on)
        vkeys, inverse = _unique_keys(keys, g)
        normals = np.repeat(normals_d @ hull.T, 2, axis=0)
        normals[1::2] *= -1.0
        c = self.scale * self.centre
        offsets = normals @ c + np.abs(normals @ merged).sum(axis=1)
        return _Structure(group, orient, merged, hull, normal_space, normals, offsets, vkeys, inverse, counts)

    @property
    def dimension(self) -> int:
        """Dimension d of the zonotope (the rank of its generators)."""
        return self._s.hull.shape[1]

    @property
    def flat(self) -> bool:
        """True when the zonotope has no interior in R^n (d < n)."""
        return self.dimension < self.n

    @property
    def size(self) -> float:
        """``|centre|_s + sum_i |g_i|_s``: the scale of rounding errors in its offsets."""
        G = self.scale[:, None] * self.generators
        return float(np.linalg.norm(self.scale * self.centre) + np.linalg.norm(G, axis=0).sum())

    @property
    def normals(self) -> np.ndarray:
        """(F, n) unit outward facet normals (Euclidean in the given coordinates)."""
        raw = self._s.normals * self.scale
        return raw / np.linalg.norm(raw, axis=1)[:, None]

    @property
    def offsets(self) -> np.ndarray:
        """(F,) facet offsets: the zonotope is ``normals @ w <= offsets``
        (and, when flat, :attr:`equalities`)."""
        raw = self._s.normals * self.scale
        return self._s.offsets / np.linalg.norm(raw, axis=1)

    @property
    def equalities(self) -> tuple[np.ndarray, np.ndarray]:
        """``(E, e)``, E (n - d, n) with unit rows: the affine hull ``E w = e``
        (empty arrays when the zonotope is full-dimensional)."""
        raw = self._s.normal_space.T * self.scale
        norm = np.linalg.norm(raw, axis=1)
        E = raw / norm[:, None] if len(raw) else raw
        return E, E @ self.centre

    @property
    def hull_basis(self) -> np.ndarray:
        """(n, d) basis of the directions of the affine hull (orthonormal in the scaled metric)."""
        return self._s.hull / self.scale[:, None]

    @property
    def sign_vectors(self) -> np.ndarray:
        """(V, k) int8: vertex v is ``centre + generators @ sign_vectors[v]``
        (0 for a zero generator)."""
        s = self._s
        merged = _signs_of(s.vertex_keys, s.merged.shape[1])
        out = np.zeros((len(merged), len(s.group)), dtype=np.int8)
        used = s.group >= 0
        out[:, used] = merged[:, s.group[used]] * s.orient[used]
        return out

    @property
    def vertices(self) -> np.ndarray:
        """(V, n) the vertices."""
        return self.centre + self.sign_vectors @ self.generators.T

    @cached_property
    def incidence(self) -> tuple[np.ndarray, ...]:
        """Indices into :attr:`vertices` of the vertices of each facet."""
        s = self._s
        return tuple(np.split(s.facet_vertices, np.cumsum(s.facet_counts)[:-1])) if len(s.facet_counts) else ()

    # ----------------------------------------------------------------- queries
    def support(self, directions: np.ndarray) -> np.ndarray:
        """``max_{w in Z} d . w`` for each row d of ``directions`` (K, n)."""
        D = np.atleast_2d(np.asarray(directions, dtype=float))
        return D @ self.centre + np.abs(D @ self.generators).sum(axis=1)

    def margins(self, required_support) -> np.ndarray:
        """Signed scaled distance of each facet (and each side of each
        equality) to a set given by its support function, positive inside.

        ``required_support(directions (K, n)) -> (K,)`` in the unscaled
        coordinates.
        """
        s = self._s
        c = self.scale * self.centre
        facet = s.offsets - required_support(s.normals * self.scale)
        E = s.normal_space.T
        if not len(E):
            return facet
        up = E @ c - required_support(E * self.scale)
        down = -E @ c - required_support(-E * self.scale)
        return np.concatenate([facet, up, down])

    def point_margins(self, points: np.ndarray) -> np.ndarray:
        """Capacity margin of each point (K, n) [scaled units], positive inside."""
        P = np.atleast_2d(np.asarray(points, dtype=float)) * self.scale
        s = self._s
        out = np.min(s.offsets[None, :] - P @ s.normals.T, axis=1, initial=np.inf)
        E = s.normal_space.T
        if len(E):
            out = np.minimum(out, -np.abs((P - self.scale * self.centre) @ E.T).max(axis=1))
        return out

    def contains(self, points: np.ndarray, rtol: float | None = None) -> np.ndarray | bool:
        """Whether each point (n,) or (K, n) lies in the zonotope, with a slack
        of ``rtol`` (default ``tol.membership``) times :attr:`size`."""
        rt = tol.membership if rtol is None else rtol
        inside = self.point_margins(points) >= -rt * self.size
        return bool(inside[0]) if np.ndim(points) == 1 else inside


def _merge_parallel(G: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Group parallel columns of G (n, k): group index per column (-1 when
    zero), orientation, and the merged generators (n, g).

    Columns i and j are parallel when their unit vectors differ, up to sign,
    by at most ``tol.flat``; each joins the group of the first column it is
    parallel to.
    """
    n, k = G.shape
    norm = np.linalg.norm(G, axis=0)
    live = np.flatnonzero(norm > 0)
    U = G[:, live] / norm[live]
    dot = U.T @ U
    orient_ij = np.where(dot < 0, -1.0, 1.0)
    gap = np.linalg.norm(U.T[:, None, :] - orient_ij[:, :, None] * U.T[None, :, :], axis=-1)
    first = np.argmax(gap <= tol.flat, axis=1) if len(live) else np.zeros(0, dtype=np.int64)  # the diagonal matches
    reps, group_live = np.unique(first, return_inverse=True)
    group = np.full(k, -1, dtype=np.int64)
    orient = np.zeros(k, dtype=np.int8)
    group[live] = group_live
    orient[live] = orient_ij[np.arange(len(live)), first].astype(np.int8)
    merged = np.zeros((n, len(reps)))
    np.add.at(merged.T, group_live, (orient[live] * G[:, live]).T)
    return group, orient, merged
