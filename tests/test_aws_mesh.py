"""Meshes of wrench sets and their files: volumes, closedness, orientation, units."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

import wrenchset as ws
from aws_cases import same_rows, twelve_robot
from conftest import CONFIGS
from wrenchset.aws import available_wrench_set
from wrenchset.aws.mesh import (
    _slice_mesh,
    axis_metadata,
    convex_hull_mesh,
    force_slice,
    halfspace_mesh,
    slice_halfspaces,
    wrench_set_mesh,
    wrench_set_view,
    zonotope_mesh,
)
from wrenchset.aws.mesh_kernels import facet_mesh
from wrenchset.aws.polytope import chebyshev_center
from wrenchset.aws.zonotope import Zonotope
from wrenchset.exceptions import EmptySetError, ExportError, FlatSetError, WrenchError
from wrenchset.exchange import FORMATS, export_mesh, export_scene, units_line


def zonotope_volume(G: np.ndarray) -> float:
    """Volume of {G u : |u_j| <= 1} in 3-D: 2^3 sum over 3-subsets of |det|.

    (With full generators 2 g_j the sum of |det| alone; the half-generators
    double every edge, hence the factor 8.)
    """
    return 8.0 * sum(abs(np.linalg.det(G[:, list(s)])) for s in itertools.combinations(range(G.shape[1]), 3))


def corner_points(center: np.ndarray, G: np.ndarray) -> np.ndarray:
    """All 2^k points center + G u, u in {-1, 1}^k."""
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=G.shape[1])))
    return center + signs @ G.T


def assert_closed_outward(mesh: trimesh.Trimesh) -> None:
    assert mesh.is_watertight
    assert mesh.is_winding_consistent
    assert mesh.volume > 0
    # convex: every face's outward normal points away from the interior point
    inside = mesh.vertices.mean(axis=0)
    out = np.einsum("ij,ij->i", mesh.face_normals, mesh.triangles_center - inside)
    assert np.all(out > 0)


generators = st.integers(3, 8).flatmap(
    lambda k: st.integers(0, 2**31 - 1).map(lambda seed: np.random.default_rng(seed).normal(size=(3, k))))


# --------------------------------------------------------------------------- zonotopes
@given(G=generators, shift=st.tuples(*[st.floats(-1e3, 1e3)] * 3))
def test_zonotope_mesh_has_the_analytic_volume(G, shift):
    scale = 1e3  # forces of kN size, as a robot's
    mesh = zonotope_mesh(np.array(shift), scale * G)
    assert mesh.volume == pytest.approx(zonotope_volume(scale * G), rel=1e-10)
    assert_closed_outward(mesh)
    k = G.shape[1]
    assert len(mesh.vertices) == k * k - k + 2  # generic zonotope: 2 sum_{i<3} C(k-1, i)


@given(G=generators)
def test_zonotope_mesh_is_the_hull_of_its_corners(G):
    c = np.array([0.5, -2.0, 3.0])
    mesh = zonotope_mesh(c, G)
    hull = ConvexHull(corner_points(c, G))
    assert mesh.volume == pytest.approx(hull.volume, rel=1e-10)
    # the mesh's vertices are exactly the hull's
    got = np.array(sorted(map(tuple, np.round(mesh.vertices, 9))))
    want = np.array(sorted(map(tuple, np.round(hull.points[hull.vertices], 9))))
    np.testing.assert_allclose(got, want, atol=1e-9)


def test_coplanar_generators_take_the_halfspace_route():
    # four generators in the x-y plane: the top and bottom facets are octagons
    G = np.array([[1, 0, 0], [0, 1, 0], [1, 1, 0], [1, -1, 0], [0, 0, 2]], dtype=float).T
    mesh = zonotope_mesh(np.zeros(3), G)
    assert mesh.volume == pytest.approx(zonotope_volume(G), rel=1e-12)
    assert_closed_outward(mesh)
    assert len(mesh.vertices) == 16  # two octagons


def test_parallel_generators_add_up():
    G = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [-2, 0, 0], [0, 0, 0]], dtype=float).T
    mesh = zonotope_mesh(np.zeros(3), G)
    assert mesh.volume == pytest.approx(2 * 2 * 6, rel=1e-12)  # a 6 x 2 x 2 box
    assert len(mesh.vertices) == 8
    assert_closed_outward(mesh)


@pytest.mark.parametrize("angle", [0.8e-9, 1.1e-9, 1.6e-9, 5e-9, 0.9e-8, 1.1e-8, 1e-7])
@pytest.mark.parametrize("chain", [False, True])
def test_nearly_parallel_generators_close_the_mesh(angle, chain):
    """Generators a few times the rank tolerance apart, in a pair or a chain of three whose ends
    differ by twice the merging tolerance: either merged or independent, the mesh is closed and
    has the analytic volume.
    """
    turn = [np.array([np.cos(k * angle), np.sin(k * angle), 0.0]) for k in range(3 if chain else 2)]
    G = np.column_stack(turn + [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0]])
    mesh = zonotope_mesh(np.zeros(3), G)
    assert_closed_outward(mesh)
    assert mesh.volume == pytest.approx(zonotope_volume(G), rel=1e-7)


@pytest.mark.parametrize("G", [np.array([[1, 0, 0], [0, 1, 0], [1, 1, 0]], dtype=float).T,
                               np.array([[1, 2, 3], [-2, -4, -6]], dtype=float).T,
                               np.zeros((3, 4))])
def test_flat_zonotope_is_refused(G):
    with pytest.raises(FlatSetError, match="flat|dimensions|parallel"):
        zonotope_mesh(np.zeros(3), G)


# --------------------------------------------------------------------------- halfspaces
BOX = (np.vstack([np.eye(3), -np.eye(3)]), np.array([1.0, 2.0, 3.0, 1.0, 2.0, 3.0]))


def test_halfspace_mesh_of_a_box():
    mesh = halfspace_mesh(*BOX, axis_metadata((0, 1, 2), "box"))
    assert mesh.volume == pytest.approx(2 * 4 * 6, rel=1e-12)
    assert_closed_outward(mesh)
    np.testing.assert_allclose(mesh.bounds, [[-1, -2, -3], [1, 2, 3]], atol=1e-12)
    assert mesh.metadata["axes"] == ["Fx", "Fy", "Fz"]


def test_chebyshev_center_of_a_box():
    centre, radius = chebyshev_center(BOX[0], BOX[1] + np.array([1, 0, 0, -1, 0, 0]))
    np.testing.assert_allclose(centre[0], 1.0, atol=1e-9)
    assert radius == pytest.approx(1.0, rel=1e-9)


def test_empty_and_flat_halfspaces_are_refused():
    normals, offsets = BOX
    with pytest.raises(EmptySetError, match="empty"):
        halfspace_mesh(normals, np.array([1.0, 2.0, 3.0, -2.0, 2.0, 3.0]))  # x <= 1 and x >= 2
    with pytest.raises(FlatSetError, match="flat"):
        halfspace_mesh(normals, np.array([1.0, 2.0, 3.0, -1.0, 2.0, 3.0]))  # x = 1


# --------------------------------------------------------------------------- slices of a 6-D set
def sheared_box(b: np.ndarray, half: np.ndarray):
    """H-rep of {(f, M): f = u, M = diag(b) u + v, |u_i|, |v_i| <= half}: a 6-D zonotope
    with generators [e_i; b_i e_i] and [0; e_i], written by hand: |f_i| <= h, |M_i - b_i f_i| <= h.
    """
    rows = []
    for i in range(3):
        f = np.zeros(6)
        f[i] = 1.0
        g = np.zeros(6)
        g[i], g[3 + i] = -b[i], 1.0
        rows += [f, -f, g, -g]
    return np.array(rows), np.full(len(rows), float(half))


def test_slice_at_zero_moment_of_a_box_like_zonotope():
    b, h = np.array([2.0, 4.0, 0.5]), 1.0
    normals, offsets = sheared_box(b, h)
    A, d = slice_halfspaces(normals, offsets, (3, 4, 5), np.zeros(3))
    mesh = halfspace_mesh(A, d)
    # at M = 0, |b_i f_i| <= 1 and |f_i| <= 1: a box of half-widths min(1, 1/b_i)
    half = np.minimum(1.0, 1.0 / b)
    assert mesh.volume == pytest.approx(np.prod(2 * half), rel=1e-12)
    np.testing.assert_allclose(mesh.bounds, [-half, half], atol=1e-12)
    assert_closed_outward(mesh)


def test_slice_at_a_moment_shifts_the_force_box():
    b = np.array([2.0, 4.0, 0.5])
    normals, offsets = sheared_box(b, 1.0)
    M0 = np.array([1.0, -2.0, 0.25])
    mesh = halfspace_mesh(*slice_halfspaces(normals, offsets, (3, 4, 5), M0))
    lo = np.maximum(-1.0, (M0 - 1.0) / b)
    hi = np.minimum(1.0, (M0 + 1.0) / b)
    np.testing.assert_allclose(mesh.bounds, [lo, hi], atol=1e-12)
    assert mesh.volume == pytest.approx(np.prod(hi - lo), rel=1e-12)


def test_slice_beyond_the_moments_is_empty():
    normals, offsets = sheared_box(np.array([2.0, 4.0, 0.5]), 1.0)
    with pytest.raises(EmptySetError, match="empty"):
        halfspace_mesh(*slice_halfspaces(normals, offsets, (3, 4, 5), np.array([10.0, 0.0, 0.0])))


def test_slice_parallel_facet_violated_is_empty():
    # a facet with no force part (M_x <= 1) cannot be met at M_x = 2
    normals = np.zeros((7, 4))
    normals[:6, :3] = BOX[0]
    normals[6, 3] = 1.0
    offsets = np.r_[BOX[1], 1.0]
    with pytest.raises(EmptySetError, match="parallel to the slice"):
        slice_halfspaces(normals, offsets, (3,), np.array([2.0]))
    A, d = slice_halfspaces(normals, offsets, (3,), np.array([0.5]))
    assert A.shape == (6, 3)


def test_projection_is_the_hull_of_the_corner_forces():
    rng = np.random.default_rng(11)
    G6 = rng.normal(size=(6, 8))
    c6 = rng.normal(size=6)
    mesh = zonotope_mesh(c6[:3], G6[:3])
    brute = ConvexHull(corner_points(c6, G6)[:, :3])
    assert mesh.volume == pytest.approx(brute.volume, rel=1e-10)


# --------------------------------------------------------------------------- files
@pytest.fixture(scope="module")
def force_mesh() -> trimesh.Trimesh:
    G = 1e3 * np.random.default_rng(5).normal(size=(3, 6))
    return zonotope_mesh(np.array([0.0, 0.0, 2e3]), G, axis_metadata((0, 1, 2), "force-projection"))


@pytest.mark.parametrize("fmt", FORMATS)
def test_export_reread_keeps_the_volume_and_states_units(fmt, force_mesh, tmp_path):
    path = export_mesh(force_mesh, tmp_path / f"aws.{fmt}")
    back = trimesh.load(path, force="mesh")
    # STL, PLY and GLB store float32 coordinates
    assert back.volume == pytest.approx(force_mesh.volume, rel=1e-6)
    assert back.is_watertight and back.is_winding_consistent
    line = units_line(force_mesh)
    assert "x=Fx [N], y=Fy [N], z=Fz [N]" in line
    raw = path.read_bytes()
    if fmt == "glb":
        assert back.metadata["axis_units"] == ["N", "N", "N"]
        assert trimesh.load(path).metadata["axes"] == ["Fx", "Fy", "Fz"]
    else:
        assert line.encode() in raw[:400]
    if fmt == "stl":
        assert back.metadata["header"] == line


def test_glb_scene_has_both_sets_the_marker_and_units(force_mesh, tmp_path):
    required = np.array([[0.0, 0.0, 500.0], [0.0, 0.0, 2500.0]])  # a segment: thickened
    worst = required[1]
    path = export_scene(tmp_path / "scene.glb", force_mesh, required=required, worst=worst,
                        metadata={"capacity_margin": 12.5})
    scene = trimesh.load(path)
    assert set(scene.geometry) == {"available_wrench_set", "required_wrench_set", "worst_margin_point"}
    assert scene.metadata["axis_units"] == ["N", "N", "N"]
    assert scene.metadata["capacity_margin"] == 12.5
    for geom in scene.geometry.values():
        assert geom.is_watertight and geom.volume > 0
        assert geom.metadata["axis_units"] == ["N", "N", "N"]
    aws = scene.geometry["available_wrench_set"]
    assert aws.volume == pytest.approx(force_mesh.volume, rel=1e-6)
    marker = scene.geometry["worst_margin_point"]
    np.testing.assert_allclose(marker.vertices.mean(axis=0), worst, atol=1e-3 * np.max(force_mesh.extents))
    req = scene.geometry["required_wrench_set"]
    assert req.bounds[0][2] < 500.0 and req.bounds[1][2] > 2500.0  # the segment lies inside its drawing


def test_required_box_is_drawn_as_it_is(force_mesh, tmp_path):
    corners = corner_points(np.zeros(3), 100.0 * np.eye(3))
    scene = trimesh.load(export_scene(tmp_path / "s.glb", force_mesh, required=corners))
    assert scene.geometry["required_wrench_set"].volume == pytest.approx(200.0**3, rel=1e-6)
    assert "worst_margin_point" not in scene.geometry


@pytest.mark.parametrize("name", ["aws.step", "aws", "aws.STL.txt"])
def test_unknown_export_extension_is_refused(name, force_mesh, tmp_path):
    with pytest.raises(ExportError, match=r"\.stl, \.obj, \.ply, \.glb"):
        export_mesh(force_mesh, tmp_path / name)
    assert not (tmp_path / name).exists()


def test_scene_needs_glb(force_mesh, tmp_path):
    with pytest.raises(ExportError, match=r"\.glb"):
        export_scene(tmp_path / "scene.stl", force_mesh)


def test_convex_hull_of_coplanar_points_is_flat():
    with pytest.raises(FlatSetError, match="less than 3 dimensions"):
        convex_hull_mesh(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0]]))


@settings(max_examples=25)
@given(seed=st.integers(0, 2**31 - 1), m=st.integers(6, 9))
def test_force_slice_support_matches_a_linear_programme(seed, m):
    """Oracle: max d . f over {c_f + G_f u : G_m u = M0 - c_m, |u| <= 1}, an LP on the
    generator coefficients, equals the slice mesh's support along d.
    """
    rng = np.random.default_rng(seed)
    G = rng.normal(size=(6, m)) * np.r_[[1e3] * 3, [1e2] * 3][:, None]
    c = rng.normal(size=6) * 100.0
    Z = Zonotope(c, G)
    M0 = c[3:] + 0.3 * G[3:] @ rng.uniform(-1.0, 1.0, m)  # inside the moments available
    mesh = force_slice(Z, M0)
    assert_closed_outward(mesh)
    for d in rng.normal(size=(6, 3)):
        lp = linprog(-(d @ G[:3]), A_eq=G[3:], b_eq=M0 - c[3:], bounds=[(-1.0, 1.0)] * m, method="highs")
        assert lp.status == 0
        want = d @ c[:3] - lp.fun
        assert (mesh.vertices @ d).max() == pytest.approx(want, rel=1e-7, abs=1e-7 * np.abs(G).sum())


# --------------------------------------------------------------------------- slices read off the facets
def halfspace_route(Z: Zonotope, moment) -> trimesh.Trimesh:
    """Oracle: the slice's halfspaces intersected by qhull about their Chebyshev centre."""
    return halfspace_mesh(*slice_halfspaces(Z.normals, Z.offsets, (3, 4, 5), np.asarray(moment, dtype=float)))


def assert_same_slice(Z: Zonotope, moment) -> trimesh.Trimesh:
    """The slice from the zonotope's facets is taken (no fallback) and is the oracle's polytope."""
    mesh = _slice_mesh(Z, np.asarray(moment, dtype=float), {})
    assert mesh is not None
    assert_closed_outward(mesh)
    want = halfspace_route(Z, moment)
    size = np.abs(want.vertices).max()
    # qhull may list a vertex where more than three facets meet more than once: same points, maybe not as many
    assert same_rows(mesh.vertices / size, want.vertices / size, 1e-9, count=False)
    assert len(mesh.vertices) <= len(want.vertices)
    assert mesh.volume == pytest.approx(want.volume, rel=1e-9)
    np.testing.assert_array_equal(force_slice(Z, moment).vertices, mesh.vertices)
    return mesh


@pytest.mark.parametrize("config, position, rpy", [
    ("suspended_8x6", (0.0, 0.0, 10.0), (0.0, 0.0, 0.0)),  # symmetric: vertices on up to 16 planes
    ("suspended_8x6", (3.0, -2.0, 12.0), (0.05, -0.03, 0.2)),
    ("robocrane_6x6", (0.5, -0.3, 2.0), (0.0, 0.0, 0.0)),  # m = n: the slice of a parallelotope
    ("twelve", (0.0, 0.0, 10.0), (0.0, 0.0, 0.0)),  # facets of seven generators
    ("twelve", (3.0, 2.0, 12.0), (0.0, 0.1, 0.0)),
])
def test_slice_from_facets_is_the_halfspace_intersection(config, position, rpy):
    rob = twelve_robot() if config == "twelve" else ws.load_robot(CONFIGS / f"{config}.yaml")
    Z = available_wrench_set(rob, position, rpy).zonotope
    assert_same_slice(Z, np.zeros(3))
    half = np.abs(Z.generators[3:]).sum(axis=1)
    assert_same_slice(Z, Z.centre[3:] + 0.4 * half * [1.0, -0.5, 0.25])


@settings(max_examples=30)
@given(seed=st.integers(0, 2**31 - 1), m=st.integers(6, 10), twist=st.sampled_from(["none", "parallel", "coplanar"]))
def test_slice_from_facets_of_random_zonotopes(seed, m, twist):
    rng = np.random.default_rng(seed)
    G = rng.normal(size=(6, m)) * np.r_[[1e3] * 3, [1e2] * 3][:, None]
    if twist == "parallel":
        G = np.c_[G, -0.5 * G[:, 0]]
    elif twist == "coplanar":  # three generators in a plane: facets of six generators
        G = np.c_[G, 0.3 * G[:, 1] + 0.7 * G[:, 2]]
    c = rng.normal(size=6) * 100.0
    assert_same_slice(Zonotope(c, G), c[3:] + 0.3 * G[3:] @ rng.uniform(-1.0, 1.0, G.shape[1]))


@pytest.mark.parametrize("eps", [1e-3, 1e-7, 2e-9])
def test_slice_next_to_a_facet_without_force_part(eps):
    """Five generators orthogonal to (eps, 0, 0, 1, 0, 0): a facet whose force part is tiny gives a
    redundant slice halfspace with an offset ~ 1/eps; the tolerances must not grow with it.  Every
    vertex the LP support finds must be on the mesh, and the set must not be called flat.
    """
    five = np.array([[0, 1, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1],
                     [1, 0, 0, -eps, 0, 0]], dtype=float).T
    rest = np.array([[-0.2, -1.4, 1.3], [0.5, 2.1, 0.1], [-0.5, -1.4, 1.3], [2.6, -0.8, -0.6], [0.6, -0.8, -0.3],
                     [-0.3, 0.2, 1.1]])
    G = np.hstack([five, rest])
    Z = Zonotope(np.zeros(6), G)
    mesh = force_slice(Z, np.zeros(3))
    assert_closed_outward(mesh)
    for d in np.random.default_rng(3).normal(size=(40, 3)):
        lp = linprog(-(d @ G[:3]), A_eq=G[3:], b_eq=np.zeros(3), bounds=[(-1.0, 1.0)] * G.shape[1], method="highs")
        assert (mesh.vertices @ d).max() == pytest.approx(-lp.fun, rel=1e-9, abs=1e-9)
    assert mesh.volume == pytest.approx(119.854, rel=1e-4 if eps > 1e-5 else 1e-5)


def test_slice_beyond_the_moments_falls_back_to_the_empty_error():
    Z = Zonotope(np.zeros(6), np.random.default_rng(4).normal(size=(6, 8)))
    beyond = 1.5 * np.abs(Z.generators[3:]).sum(axis=1)
    assert _slice_mesh(Z, beyond, {}) is None
    with pytest.raises(EmptySetError, match="cannot balance that moment"):
        force_slice(Z, beyond)


def test_slice_on_the_moment_boundary_is_flat():
    # the moment of the largest Mz the cables can make: the slice is one point, the vertex reaching it
    Z = Zonotope(np.zeros(6), np.random.default_rng(6).normal(size=(6, 8)))
    corner = Z.generators[3:] @ np.sign(Z.generators[5])
    assert _slice_mesh(Z, corner, {}) is None
    with pytest.raises(FlatSetError, match="flat"):
        force_slice(Z, corner)


CUBE = (np.vstack([np.eye(3), -np.eye(3)]), np.ones(6))
CORNERS = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))


def test_facet_mesh_keeps_the_vertices_and_drops_other_points():
    extra = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.2, -1.0, 0.3]])  # inside, face, edges
    points = np.r_[extra[:2], CORNERS, extra[2:]]
    ok, vertices, faces = facet_mesh(points, *CUBE, 1e-9, 1e-9)
    assert ok
    np.testing.assert_array_equal(np.sort(vertices), np.arange(2, 10))
    mesh = trimesh.Trimesh(points[vertices], faces, process=False)
    assert mesh.volume == pytest.approx(8.0, rel=1e-12)
    assert_closed_outward(mesh)
    assert len(faces) == 12


@pytest.mark.parametrize("case", ["missing corner", "outside", "flat"])
def test_facet_mesh_refuses_what_is_not_the_polytope(case):
    normals, offsets = CUBE
    points = CORNERS
    if case == "missing corner":
        points = CORNERS[1:]
    elif case == "outside":
        points = np.r_[CORNERS, [[0.0, 0.0, 1.5]]]
    else:  # the square z = 1: a polytope without interior
        offsets = np.r_[1.0, 1.0, 1.0, 1.0, 1.0, -1.0]
        points = CORNERS[CORNERS[:, 2] > 0]
    assert not facet_mesh(points, normals, offsets, 1e-9, 1e-9)[0]


def test_views_refuse_what_they_cannot_show():
    rng = np.random.default_rng(2)
    Z6, Z3 = Zonotope(np.zeros(6), rng.normal(size=(6, 8))), Zonotope(np.zeros(3), rng.normal(size=(3, 4)))
    with pytest.raises(WrenchError, match="not both"):
        wrench_set_view(Z6, moment=(0, 0, 0), project=True)
    with pytest.raises(WrenchError, match="meshed as it is"):
        wrench_set_view(Z3, project=True)
    with pytest.raises(WrenchError, match="6-D set through force_slice"):
        wrench_set_mesh(Z6)
    with pytest.raises(WrenchError, match="needs the 6-D available wrench set"):
        force_slice(Z3)
    with pytest.raises(WrenchError, match="3 finite numbers"):
        force_slice(Z6, (0.0, np.nan, 0.0))
    assert wrench_set_view(Z6).metadata["view"] == "force slice"
    assert wrench_set_view(Z6, project=True).metadata["view"] == "force projection"
    assert wrench_set_view(Z3).metadata["axes"] == ["Fx", "Fy", "Fz"]


def test_empty_available_set_has_no_mesh(robocrane):
    weak = robocrane.with_changes(tension_min=1.0, tension_max=2.0)  # below the cables' own weight
    aws = available_wrench_set(weak, [0.0, 0.0, 2.0])
    assert aws.empty
    with pytest.raises(EmptySetError, match="nothing to mesh"):
        force_slice(aws)
