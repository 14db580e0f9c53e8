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
  (hyperplane shifting, :mod:`wrenchset.aws.tableau`); subsets spanning the
  same hyperplane are merged by the set of generators orthogonal to it;
* a vertex is ``c + G sigma`` for a sign vector sigma; the vertices of the
  facet of normal nu have ``sigma_i = sign(nu . g_i)`` off the facet's
  generators F and, on F, the sign vectors of the vertices of the (d - 1)-
  dimensional zonotope of F (all 2^(d-1) of them when |F| = d - 1, all but
  those of the one linear relation of F when |F| = d, else by recursion).

The loops over generators, hyperplanes and corners are compiled
(:mod:`wrenchset.aws.zonotope_kernels`).

Distances are measured in a scaled space ``w_s = scale * w`` so that, for
wrenches, forces [N] and moments [N m] / characteristic length compare.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
from scipy.linalg import null_space

from ..exceptions import WrenchError, short_repr
from ..tolerances import tol
from .zonotope_kernels import facet_list, hyperplane_table, merged_span, signs_of, vertices_of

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


def _hyperplane_table(hull: np.ndarray, merged: np.ndarray):
    """:func:`~wrenchset.aws.zonotope_kernels.hyperplane_table` of the
    pairwise non-parallel merged generators (n, g) in their span ``hull``
    (n, d), with the facets of more than d generators filled in: each is the
    (d - 1)-dimensional zonotope of its generators, in its hyperplane.
    """
    g, d = merged.shape[1], hull.shape[1]
    D, normals, on, side, table, keep, general = hyperplane_table(hull, merged, tol.flat, *index_sets(g, d))
    for h in np.flatnonzero(general):
        F = np.flatnonzero((on[h] >> np.arange(g)) & 1)
        basis = null_space(normals[h][None, :])
        sub = _vertex_signs(basis.T @ D[:, F])
        table[h, :len(sub)] = side[h] + (sub > 0).astype(np.int64) @ (np.int64(1) << F)
        keep[h, :len(sub)] = True
    return normals, on, side, table, keep


def _vertex_signs(D: np.ndarray) -> np.ndarray:
    """Sign vectors (V, g) of the vertices of the full-dimensional zonotope of
    the pairwise non-parallel directions D (d, g).
    """
    d, g = D.shape
    if d == 0:
        return np.ones((1, g), dtype=np.int8)
    eye = _identity(d)
    normals, _, _, table, keep = _hyperplane_table(eye, D)
    keys = facet_list(table, keep, g, normals, eye, np.zeros(d), D, np.ones(d))[4]
    return signs_of(keys, g)


@lru_cache(maxsize=8)
def _identity(n: int) -> np.ndarray:
    return _frozen(np.eye(n))


@dataclass(frozen=True)
class _Structure:
    group: np.ndarray  # (k,) merged generator of each generator, -1 for a zero one
    orient: np.ndarray  # (k,) +-1: generator i is orient_i times a positive multiple of its group's
    merged: np.ndarray  # (n, g) merged generators, scaled
    hull: np.ndarray  # (n, d) orthonormal basis of the span, scaled
    normal_space: np.ndarray  # (n, n - d) orthonormal basis of its complement, scaled
    normals: np.ndarray  # (F, n) unit facet normals, scaled
    offsets: np.ndarray  # (F,) scaled offsets
    euclidean_normals: np.ndarray  # (F, n) the unit facet normals in the given coordinates
    euclidean_offsets: np.ndarray  # (F,) and their offsets
    vertex_keys: np.ndarray  # (V,) sign keys over the merged generators
    facet_vertices: np.ndarray  # vertex indices of every facet, concatenated
    facet_counts: np.ndarray  # (F,) how many for each facet
    on: np.ndarray  # (F / 2,) keys of the merged generators in each facet hyperplane
    side: np.ndarray  # (F / 2,) keys of those off it on the side of normals[2 h]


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
    Every result is computed once, on first use, and the arrays handed out
    are read-only (copy one to change it).  Facets come in opposite pairs
    (``normals[2 h]``, ``normals[2 h + 1] = -normals[2 h]``).
    """

    centre: np.ndarray
    generators: np.ndarray
    scale: np.ndarray = None  # type: ignore[assignment]  # not given: __post_init__ sets ones

    def __post_init__(self):
        c = np.asarray(self.centre, dtype=float)
        G = np.asarray(self.generators, dtype=float)
        if c.ndim != 1 or G.ndim != 2 or G.shape[0] != c.shape[0]:
            raise WrenchError(f"zonotope: centre (n,) and generators (n, k) expected, got shapes "
                                 f"{np.shape(self.centre)} and {np.shape(self.generators)}")
        s = np.ones_like(c) if self.scale is None else np.asarray(self.scale, dtype=float)
        if s.shape != c.shape or not np.all(s > 0):
            raise WrenchError(f"zonotope: scale must be {c.shape[0]} positive numbers, got {short_repr(self.scale)}")
        if not (np.all(np.isfinite(c)) and np.all(np.isfinite(G))):
            raise WrenchError("zonotope: centre and generators must be finite")
        object.__setattr__(self, "centre", c)
        object.__setattr__(self, "generators", G)
        object.__setattr__(self, "scale", s)

    @classmethod
    def _of_checked(cls, centre: np.ndarray, generators: np.ndarray, scale: np.ndarray) -> Zonotope:
        """The zonotope of float arrays known to be valid (computed, not given): no checks, no copies."""
        z = object.__new__(cls)
        object.__setattr__(z, "centre", centre)
        object.__setattr__(z, "generators", generators)
        object.__setattr__(z, "scale", scale)
        return z

    # ----------------------------------------------------------------- structure
    @property
    def n(self) -> int:
        """Dimension of the ambient space."""
        return self.centre.shape[0]

    @cached_property
    def _s(self) -> _Structure:
        G = self.scale[:, None] * self.generators
        group, orient, merged, d, U = merged_span(G, tol.parallel, tol.flat)
        n, g = merged.shape
        if g > MAX_GENERATORS:
            raise WrenchError(f"zonotope: {g} distinct generator directions; exact enumeration is "
                                 f"limited to {MAX_GENERATORS}")
        # a full-dimensional zonotope is enumerated in its own coordinates, a flat one in those of its span
        hull, normal_space = (_identity(n), U[:, n:]) if d == n else (np.ascontiguousarray(U[:, :d]), U[:, d:])
        none = np.zeros(0, dtype=np.int64)
        if d == 0:
            facets = _frozen(np.zeros((0, n))), _frozen(np.zeros(0))
            return _Structure(group, orient, merged, hull, normal_space, *facets, *facets,
                              np.zeros(1, dtype=np.int64), none, none, none, none)
        normals_d, on, side, table, keep = _hyperplane_table(hull, merged)
        normals, offsets, euclidean_normals, euclidean_offsets, vkeys, inverse, counts = facet_list(
            table, keep, g, normals_d, hull, self.scale * self.centre, merged, self.scale)
        return _Structure(group, orient, merged, hull, normal_space, normals, offsets, _frozen(euclidean_normals),
                          _frozen(euclidean_offsets), vkeys, _frozen(inverse), counts, on, side)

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
        return self._s.euclidean_normals

    @property
    def offsets(self) -> np.ndarray:
        """(F,) facet offsets: the zonotope is ``normals @ w <= offsets``
        (and, when flat, :attr:`equalities`).
        """
        return self._s.euclidean_offsets

    @property
    def equalities(self) -> tuple[np.ndarray, np.ndarray]:
        """``(E, e)``, E (n - d, n) with unit rows: the affine hull ``E w = e``
        (empty arrays when the zonotope is full-dimensional).
        """
        raw = self._s.normal_space.T * self.scale
        norm = np.linalg.norm(raw, axis=1)
        E = raw / norm[:, None] if len(raw) else raw
        return E, E @ self.centre

    @property
    def hull_basis(self) -> np.ndarray:
        """(n, d) basis of the directions of the affine hull (orthonormal in the scaled metric)."""
        return self._s.hull / self.scale[:, None]

    @cached_property
    def _vertices(self) -> tuple[np.ndarray, np.ndarray]:
        s = self._s
        points, signs = vertices_of(s.vertex_keys, s.group, s.orient, self.centre, self.generators)
        return _frozen(points), _frozen(signs)

    @property
    def sign_vectors(self) -> np.ndarray:
        """(V, k) int8: vertex v is ``centre + generators @ sign_vectors[v]``
        (0 for a zero generator).
        """
        return self._vertices[1]

    @property
    def vertices(self) -> np.ndarray:
        """(V, n) the vertices."""
        return self._vertices[0]

    @cached_property
    def incidence(self) -> tuple[np.ndarray, ...]:
        """Indices into :attr:`vertices` of the vertices of each facet."""
        s = self._s
        ends = np.cumsum(s.facet_counts).tolist()
        return tuple(s.facet_vertices[a:b] for a, b in zip([0] + ends[:-1], ends, strict=True))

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
        of ``rtol`` (default ``tol.membership``) times :attr:`size`.
        """
        rt = tol.membership if rtol is None else rtol
        inside = self.point_margins(points) >= -rt * self.size
        return bool(inside[0]) if np.ndim(points) == 1 else inside


def _frozen(a: np.ndarray) -> np.ndarray:
    """``a`` made read-only: it is computed once and handed out on every call."""
    a.flags.writeable = False
    return a
