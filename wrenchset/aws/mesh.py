"""Three-dimensional views of the available wrench set as trimesh meshes.

A robot with n = 3 degrees of freedom has a 3-D available wrench set (AWS),
meshed as it is.  A spatial robot's AWS lives in R^6 = forces x moments; it is
shown through two 3-D sets of forces:

* the **slice** at a moment M0 (default zero: the *available force set*), the
  forces f such that (f, M0) is in the AWS.  Substituting M = M0 in the 6-D
  facets ``n_f . f + n_m . M <= d`` gives the 3-D halfspaces
  ``n_f . f <= d - n_m . M0``; the slice's vertices are read off the
  zonotope's facets and each halfspace holding three of them or more not on
  a line is a polygon of the mesh (checked to close up), else the
  halfspaces are intersected about their Chebyshev centre;
* the **projection** onto the force subspace, every force the cables can
  produce whatever the moment: the 3-D zonotope of the force parts of the
  generators, built directly from them.

Every mesh is a closed convex polyhedron with outward normals
(``mesh.is_watertight``, ``mesh.is_winding_consistent``, ``mesh.volume > 0``)
whose coordinates are the wrench components themselves: forces in [N],
moments in [N m] (a planar robot's third axis, My).  ``mesh.metadata`` names
the axes and their units (``"axes"``, ``"axis_units"``), the view (``"view"``)
and, for a slice, the moment it was cut at.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import trimesh
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError

from ..exceptions import EmptySetError, FlatSetError, WrenchError, short_repr
from ..robot import WRENCH_NAMES
from ..tolerances import tol
from .mesh_kernels import facet_mesh, outward_faces, polygon_fans
from .polytope import chebyshev_center
from .slice_kernels import slice_polytope

__all__ = [
    "AXES",
    "AXIS_UNITS",
    "axis_metadata",
    "convex_hull_mesh",
    "force_projection",
    "force_slice",
    "halfspace_mesh",
    "polygon_faces",
    "slice_halfspaces",
    "wrench_set_mesh",
    "wrench_set_view",
    "zonotope_mesh",
]

#: names of the 6-D wrench components ``[Fx, Fy, Fz, Mx, My, Mz]`` and their units.
AXES: tuple[str, ...] = WRENCH_NAMES
AXIS_UNITS: tuple[str, ...] = ("N", "N", "N", "N m", "N m", "N m")


def axis_metadata(rows: Sequence[int], view: str, **extra: Any) -> dict[str, Any]:
    """Metadata of a mesh whose coordinates are the wrench components ``rows``."""
    return {"view": view, "axes": [AXES[r] for r in rows], "axis_units": [AXIS_UNITS[r] for r in rows],
            **extra}


def convex_hull_mesh(points: np.ndarray, metadata: dict[str, Any] | None = None) -> trimesh.Trimesh:
    """The convex hull of 3-D ``points`` as a closed mesh with outward normals.

    Raises
    ------
    FlatSetError
        The points span less than three dimensions.
    """
    pts = np.asarray(points, dtype=float)
    try:
        hull = ConvexHull(pts)
    except QhullError:
        raise FlatSetError(f"the {len(pts)} points span less than 3 dimensions: their hull has no volume, "
                           "so no closed mesh can be made (look at a lower-dimensional view)") from None
    faces = outward_faces(hull.points, hull.simplices, hull.equations, hull.vertices)
    return trimesh.Trimesh(hull.points[hull.vertices], faces, process=False, metadata=dict(metadata or {}))


def halfspace_mesh(normals: np.ndarray, offsets: np.ndarray, metadata: dict[str, Any] | None = None,
                   interior: np.ndarray | None = None, size: float | None = None) -> trimesh.Trimesh:
    """The bounded 3-D polytope ``{x : normals x <= offsets}`` as a closed mesh.

    Parameters
    ----------
    normals : ndarray (K, 3)
    offsets : ndarray (K,)
    metadata : dict, optional
        Stored in ``mesh.metadata``.
    interior : ndarray (3,), optional
        A point strictly inside; by default the Chebyshev centre.
    size : float, optional
        The scale of the polytope for the emptiness and flatness tests
        (default the largest offset; a caller that knows the extent of the
        set passes it, since a redundant, nearly parallel inequality can
        have an offset far beyond it).

    Raises
    ------
    EmptySetError
        No point satisfies every inequality.
    FlatSetError
        The polytope has no interior (its inscribed ball is smaller than
        ``tol.flat`` times ``size``).
    """
    A = np.asarray(normals, dtype=float)
    d = np.asarray(offsets, dtype=float)
    if interior is None:
        interior, radius = chebyshev_center(A, d)
        if size is None:
            size = float(np.max(np.abs(d) / np.linalg.norm(A, axis=1)))
        size = max(size, np.finfo(float).tiny)
        if radius < -tol.flat * size:
            raise EmptySetError("the inequalities have no common point: the set is empty "
                                f"(violated by at least {-radius:.6g} in the offsets' units)")
        if radius <= tol.flat * size:
            raise FlatSetError(f"the set has no interior (its largest inscribed ball has radius {radius:.3g} "
                               f"for a size of {size:.3g}): it is flat, so no closed mesh can be made")
    hs = HalfspaceIntersection(np.hstack([A, -d[:, None]]), np.asarray(interior, dtype=float))
    return convex_hull_mesh(hs.intersections, metadata)


def slice_halfspaces(normals: np.ndarray, offsets: np.ndarray, fixed: Sequence[int],
                     values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Fix the coordinates ``fixed`` of ``{w : normals w <= offsets}`` to ``values``.

    Returns the halfspaces (K', d - len(fixed)) of the slice in the
    remaining coordinates.  Rows left with no free part (facets parallel to
    the slice) are dropped when they hold and make the slice empty when they
    do not.

    Raises
    ------
    EmptySetError
        A dropped row is violated: the slice is empty.
    """
    A = np.asarray(normals, dtype=float)
    fixed = list(fixed)
    free = [k for k in range(A.shape[1]) if k not in fixed]
    d = np.asarray(offsets, dtype=float) - A[:, fixed] @ np.asarray(values, dtype=float)
    Af = A[:, free]
    size = np.linalg.norm(A, axis=1)
    keep = np.linalg.norm(Af, axis=1) > tol.flat * size
    worst = np.min(d[~keep] / size[~keep], initial=np.inf)
    scale = max(float(np.max(np.abs(offsets) / size)), np.finfo(float).tiny)
    if worst < -tol.flat * scale:
        raise EmptySetError(f"the slice is empty: the fixed values violate a facet parallel to the slice by "
                            f"{-worst:.6g}")
    return Af[keep], d[keep]


def polygon_faces(vertices: np.ndarray, facets: Sequence[np.ndarray], normals: np.ndarray) -> np.ndarray:
    """Triangles (T, 3) of convex polygonal facets, wound counter-clockwise
    about their outward ``normals`` (F, 3).

    Each facet, a list of indices into ``vertices`` in any order, is sorted
    by angle about its centroid in its own plane and split into a fan
    (:func:`~wrenchset.aws.mesh_kernels.polygon_fans`).
    """
    corners = [np.asarray(f, dtype=np.int64) for f in facets]
    counts = np.array([len(f) for f in corners], dtype=np.int64)
    return polygon_fans(np.asarray(vertices, dtype=float), np.concatenate(corners), counts,
                        np.ascontiguousarray(normals, dtype=float))


def zonotope_mesh(center: np.ndarray, generators: np.ndarray,
                  metadata: dict[str, Any] | None = None) -> trimesh.Trimesh:
    """The 3-D zonotope ``center + generators @ [-1, 1]^k`` as a closed mesh.

    Parameters
    ----------
    center : ndarray (3,)
    generators : ndarray (3, k)
        Half-generators.
    metadata : dict, optional
        Stored in ``mesh.metadata``.

    Raises
    ------
    FlatSetError
        The generators span less than R^3.

    Notes
    -----
    No hull is computed: the facets, their vertices and which vertex lies on
    which facet come from the zonotope's structure
    (:class:`~wrenchset.aws.zonotope.Zonotope`), and every facet polygon
    (a parallelogram, or a larger centrally symmetric polygon where three or
    more generators are coplanar) is split into triangles.  Vertices shared
    by neighbouring facets are the same vertex, so the mesh is closed by
    construction.
    """
    from .zonotope import Zonotope

    G = np.asarray(generators, dtype=float)
    if G.ndim != 2 or G.shape[0] != 3:
        raise WrenchError(f"zonotope_mesh: expected generators of shape (3, k), got {G.shape}")
    Z = Zonotope(np.asarray(center, dtype=float), G)
    if Z.dimension < 3:
        raise FlatSetError(f"the generators span {Z.dimension} of 3 dimensions: the zonotope is flat, "
                           "with no volume, so no closed mesh can be made")
    s = Z._s
    faces = polygon_fans(Z.vertices, s.facet_vertices, s.facet_counts, Z.normals)
    return trimesh.Trimesh(np.array(Z.vertices), faces, process=False, metadata=dict(metadata or {}))


# --------------------------------------------------------------------------- views of a wrench set
def _as_zonotope(aws):
    from .zonotope import Zonotope

    if isinstance(aws, Zonotope):
        return aws
    zonotope = getattr(aws, "zonotope", None)
    if isinstance(zonotope, Zonotope):
        return zonotope
    if getattr(aws, "empty", False):
        raise EmptySetError(f"the available wrench set is empty at this pose ({aws.reason}): there is nothing "
                            "to mesh")
    raise WrenchError(f"expected an available wrench set or a Zonotope, got {type(aws).__name__}")


def wrench_set_mesh(aws, rows: Sequence[int] = (0, 1, 2)) -> trimesh.Trimesh:
    """The 3-D available wrench set of a robot with n = 3 as a closed mesh.

    Parameters
    ----------
    aws
        The available wrench set (a 3-D zonotope) of one pose.
    rows
        Which wrench components its coordinates are (the robot's
        :attr:`~wrenchset.robot.Robot.wrench_rows`: ``(0, 1, 2)`` for a
        point-mass robot, ``(0, 2, 4)`` = Fx, Fz, My for a planar one).

    Raises
    ------
    FlatSetError
        The set is flat (a rank-deficient wrench matrix).
    """
    Z = _as_zonotope(aws)
    if Z.n != 3:
        raise WrenchError(f"wrench_set_mesh: the set is {Z.n}-D; mesh a 6-D set through force_slice "
                         "or force_projection")
    return zonotope_mesh(Z.centre, Z.generators, axis_metadata(rows, "available wrench set"))


def force_projection(aws) -> trimesh.Trimesh:
    """Every force [N] a 6-D available wrench set holds, whatever the moment.

    The projection of ``c + G [-1, 1]^m`` onto the forces is the 3-D
    zonotope of the force parts of the centre and generators, meshed
    directly (:func:`zonotope_mesh`).

    Raises
    ------
    FlatSetError
        The force parts of the generators span less than R^3.
    """
    Z = _as_zonotope(aws)
    _need_spatial(Z, "force_projection")
    return zonotope_mesh(Z.centre[:3], Z.generators[:3], axis_metadata((0, 1, 2), "force projection"))


def force_slice(aws, moment: Sequence[float] = (0.0, 0.0, 0.0)) -> trimesh.Trimesh:
    """The forces [N] a 6-D available wrench set holds together with ``moment`` [N m].

    The default moment, zero, gives the *available force set*.  The 6-D
    facets ``n_f . f + n_m . M <= d`` (and, for a flat set, its affine hull
    as two opposite inequalities per equation) become 3-D halfspaces
    ``n_f . f <= d - n_m . M0``.

    Notes
    -----
    A vertex of the slice is a vertex of the slice of one of the zonotope's
    facets; these are found without a hull
    (:func:`~wrenchset.aws.slice_kernels.slice_candidates`), and every
    halfspace holding three of them or more gives a polygon of the mesh
    (:func:`~wrenchset.aws.mesh_kernels.facet_mesh`).  That mesh is
    taken when every point lies in the slice, its polygons close up (each
    edge met once in each direction) and the slice has an interior, so that
    it is the slice's whole boundary; otherwise (and for a flat set) the
    halfspaces are intersected about their Chebyshev centre
    (:func:`halfspace_mesh`), which also decides between an empty and a
    flat slice.

    Raises
    ------
    EmptySetError
        No force balances ``moment`` at this pose together with the cables.
    FlatSetError
        The slice has no volume (a flat available wrench set, or a moment on
        the set's boundary).
    """
    Z = _as_zonotope(aws)
    _need_spatial(Z, "force_slice")
    M0 = np.asarray(moment, dtype=float)
    if M0.shape != (3,) or not np.all(np.isfinite(M0)):
        raise WrenchError(f"force_slice: moment must be 3 finite numbers [N m], got {short_repr(moment)}")
    meta = axis_metadata((0, 1, 2), "force slice", moment=M0.tolist(), moment_units="N m")
    mesh = None if Z.flat else _slice_mesh(Z, M0, meta)
    if mesh is not None:
        return mesh
    normals, offsets = Z.normals, Z.offsets
    E, e = Z.equalities
    if len(E):
        normals, offsets = np.vstack([normals, E, -E]), np.concatenate([offsets, e, -e])
    A, d = slice_halfspaces(normals, offsets, (3, 4, 5), M0)
    try:
        return halfspace_mesh(A, d, meta, size=_force_extent(Z))
    except EmptySetError:
        raise EmptySetError(f"the slice of the available wrench set at moment {M0.tolist()} N m is empty: the "
                            "cables cannot balance that moment at this pose (try a smaller moment, or the "
                            "force projection)") from None


def _slice_mesh(Z, M0: np.ndarray, metadata: dict[str, Any]) -> trimesh.Trimesh | None:
    """The slice of the full-dimensional 6-D zonotope Z at moment M0, meshed
    from points read off its facets (:func:`~wrenchset.aws.slice_kernels.slice_polytope`),
    or None when their facet mesh is not shown to be the slice with an
    interior (:func:`~wrenchset.aws.mesh_kernels.facet_mesh`).
    """
    s, scale = Z._s, Z.scale
    size = _force_extent(Z)
    points, A, d = slice_polytope(s.merged, scale * Z.centre, scale[3:] * M0, scale[:3], s.on, s.side, Z.normals,
                                  Z.offsets, M0, size, tol.flat, tol.membership)
    ok, vertices, faces = facet_mesh(points, A, d, tol.membership * size, tol.flat * size)
    if not ok:
        return None
    return trimesh.Trimesh(points[vertices], faces, process=False, metadata=dict(metadata))


def _force_extent(Z) -> float:
    """[N] The largest force coordinate of a 6-D zonotope, |c_f| + sum |g_f|: the scale of
    the slice's tolerances.
    """
    return max(float(np.max(np.abs(Z.centre[:3]) + np.abs(Z.generators[:3]).sum(axis=1))), np.finfo(float).tiny)


def _need_spatial(Z, name: str) -> None:
    if Z.n != 6:
        raise WrenchError(f"{name}: needs the 6-D available wrench set of a spatial robot, got a {Z.n}-D set "
                         "(a 3-D set is meshed as it is, with wrench_set_mesh)")


def wrench_set_view(aws, moment: Sequence[float] | None = None, project: bool = False) -> trimesh.Trimesh:
    """The 3-D mesh of an available wrench set people look at.

    A 3-D set (n = 3) as it is; a 6-D set as its force slice at ``moment``
    [N m] (default zero) or, with ``project``, its force projection.
    """
    Z = _as_zonotope(aws)
    rows = getattr(getattr(aws, "robot", None), "wrench_rows", tuple(range(Z.n)))
    if Z.n == 3:
        if moment is not None or project:
            raise WrenchError("a 3-D available wrench set is meshed as it is: it has no slice nor projection")
        return wrench_set_mesh(Z, rows)
    if project:
        if moment is not None:
            raise WrenchError("give a slice moment or the projection, not both")
        return force_projection(Z)
    return force_slice(Z, (0.0, 0.0, 0.0) if moment is None else moment)
