"""The available wrench set as an exact polytope: facets, vertices, incidence, degenerate cases.

Oracles: the hull (qhull) of all 2^m corner wrenches, pycapacity's hyperplane shifting, and
an LP on tau_x (scipy's HiGHS) for membership.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pycapacity.algorithms import hyper_plane_shift_method
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

import wrenchset as ws
from aws_cases import (
    corners,
    hull_facets,
    lp_feasible,
    point_robot,
    robot,
    same_rows,
    singular_cube_robot,
    statics,
    twelve_robot,
)
from conftest import CONFIGS
from wrenchset.aws import Zonotope, available_wrench_set
from wrenchset.exceptions import PoseError, WrenchError


@pytest.fixture(scope="module")
def camera() -> ws.Robot:
    return ws.load_robot(CONFIGS / "stadium_cam_4x3.yaml")


def cables_of(base: ws.Robot, index) -> ws.Robot:
    """A robot with some of ``base``'s cables (repeats allowed), same cables and platform."""
    return robot(base.anchors[index], base.attachments[index], rho=base.linear_density[0],
                 tmin=base.tension_min[0], tmax=base.tension_max[0], mass=base.mass,
                 payload=(base.payload_min, base.payload_max))


def assert_matches_corner_hull(rob: ws.Robot, position, rpy=(0.0, 0.0, 0.0)):
    aws = available_wrench_set(rob, position, rpy)
    Wx, fcab, lo, hi = statics(rob, position, rpy)
    pts = corners(Wx, fcab, lo, hi)
    normals, offsets, verts = hull_facets(pts)
    size = np.abs(pts).max()
    assert same_rows(np.c_[aws.normals, aws.offsets / size], np.c_[normals, offsets / size], 1e-9)
    assert same_rows(aws.vertices / size, np.unique(np.round(verts / size, 12), axis=0), 1e-9)
    return aws


# --------------------------------------------------------------------------- facets and vertices
def test_point_robot_facets_and_vertices_match_the_hull_of_every_corner(camera):
    rob = point_robot(np.r_[camera.anchors, [[0.0, 60.0, 40.0]]], rho=0.3, tmin=100.0, tmax=10000.0)
    aws = assert_matches_corner_hull(rob, [10.0, -5.0, 20.0])
    assert len(aws.normals) == 2 * 10  # 2 C(5, 2): five cables in general position
    assert len(aws.vertices) == 2 * (1 + 4 + 6)


def test_planar_robot_facets_and_vertices_match_the_hull_of_every_corner():
    rob = ws.load_robot(CONFIGS / "planar_4x3.yaml")
    aws = assert_matches_corner_hull(rob, [1.0, 0.0, 4.0], [0.0, 0.2, 0.0])
    assert len(aws.normals) == 12 and len(aws.vertices) == 14  # rows Fx, Fz, My


@pytest.mark.parametrize("m", [7, 8])
def test_six_dof_facets_and_vertices_match_the_hull_of_every_corner(suspended, m):
    rob = suspended if m == 8 else cables_of(suspended, list(range(7)))
    aws = assert_matches_corner_hull(rob, [3.0, -2.0, 12.0], [0.05, -0.03, 0.2])
    assert len(aws.normals) == 2 * (56 if m == 8 else 21)  # 2 C(m, 5)
    assert len(aws.vertices) == (240 if m == 8 else 126)  # 2 sum_{k<6} C(m-1, k)


@pytest.mark.parametrize("name", ["suspended", "twelve"])
def test_facets_match_pycapacity_hyperplane_shifting(suspended, name):
    rob = suspended if name == "suspended" else twelve_robot()
    position = [2.0, 1.0, 10.0]
    aws = available_wrench_set(rob, position)
    Wx, fcab, lo, hi = statics(rob, position)
    H, d = hyper_plane_shift_method(Wx, lo, hi)
    H, d = np.asarray(H), np.asarray(d).ravel() + np.asarray(H) @ fcab
    size = np.abs(aws.offsets).max()
    ours = np.c_[aws.normals, aws.offsets / size]
    # pycapacity keeps the repeats of a hyperplane spanned by several subsets (its merge
    # tolerance is 1e-15): the same set of facets, each once here
    assert same_rows(ours, np.c_[H, d / size], 1e-9, count=False)
    assert np.abs(ours[:, None] - ours[None]).max(-1)[np.triu_indices(len(ours), 1)].min() > 1e-6


def test_every_facet_holds_its_vertices_and_no_other(suspended):
    aws = available_wrench_set(suspended, [-4.0, 3.0, 8.0], [0.0, 0.1, -0.3])
    V, scale = aws.vertices, np.abs(aws.offsets).max()
    for normal, offset, on in zip(aws.normals, aws.offsets, aws.incidence, strict=True):
        gap = offset - V @ normal
        assert np.all(np.abs(gap[on]) <= 1e-10 * scale)
        assert np.all(np.delete(gap, on) > 1e-9 * scale)
        assert len(on) == 32  # each facet a 5-parallelotope
    assert np.allclose(aws.normals[1::2], -aws.normals[0::2])
    assert np.allclose(np.linalg.norm(aws.normals, axis=1), 1.0)


def test_vertices_are_the_wrenches_of_their_chord_forces(suspended):
    aws = available_wrench_set(suspended, [0.0, 0.0, 15.0])
    t = aws.vertex_chord_forces
    assert np.all(np.isclose(t, aws.t_lo) | np.isclose(t, aws.t_hi))
    assert np.allclose(aws.cable_weight + t @ aws.wrench_matrix.T, aws.vertices, rtol=0, atol=1e-9 * 1e4)
    # tau_x = t cos(beta_0): the paper's variable and the chord force give the same set
    Wx, fcab, lo, hi = statics(suspended, [0.0, 0.0, 15.0])
    assert np.allclose(aws.tau_x_min, lo) and np.allclose(aws.tau_x_max, hi)
    assert np.allclose(aws.centre, fcab + Wx @ (0.5 * (lo + hi)))


# --------------------------------------------------------------------------- membership
@settings(max_examples=40)
@given(seed=st.integers(0, 2**31 - 1), spread=st.floats(0.2, 1.6))
def test_membership_agrees_with_an_lp_on_tau_x(suspended, seed, spread):
    rng = np.random.default_rng(seed)
    lo_ws, hi_ws = suspended.workspace.bounds
    position = lo_ws + rng.uniform(size=3) * (hi_ws - lo_ws)
    rpy = rng.uniform(-0.15, 0.15, 3)
    aws = available_wrench_set(suspended, position, rpy)
    Wx, fcab, lo, hi = statics(suspended, position, rpy)
    w = aws.centre + aws.generators @ rng.uniform(-spread, spread, suspended.m)
    margin = aws.zonotope.point_margins(w)[0]
    if abs(margin) < 1e-7 * aws.zonotope.size:
        return  # on the boundary to rounding: either answer is right
    assert aws.contains(w) == lp_feasible(Wx, fcab, lo, hi, w)


def test_contains_takes_batches_and_checks_shapes(suspended):
    aws = available_wrench_set(suspended, [0.0, 0.0, 12.0])
    w = np.array([aws.centre, aws.centre + 1e6])
    assert aws.contains(w).tolist() == [True, False]
    with pytest.raises(WrenchError, match=r"expected shape \(6,\) or \(K, 6\)"):
        aws.contains(np.zeros(5))


# --------------------------------------------------------------------------- degenerate geometry
def test_parallel_columns_from_coincident_anchors_merge_into_one_generator(camera):
    # two cables from the same anchor to the point mass: identical columns
    anchors = np.r_[camera.anchors, camera.anchors[:1]]
    rob = point_robot(anchors, rho=0.3, tmin=100.0, tmax=10000.0)
    aws = assert_matches_corner_hull(rob, [5.0, 5.0, 25.0])
    assert len(aws.normals) == 2 * 6  # the four distinct directions only: 2 C(4, 2)
    signs = aws.vertex_signs
    assert np.array_equal(signs[:, 0], signs[:, 4])  # the twin cables share their bound
    merged = Zonotope(aws.centre, np.c_[aws.generators[:, 0] + aws.generators[:, 4], aws.generators[:, 1:4]])
    assert same_rows(np.c_[aws.normals, aws.offsets], np.c_[merged.normals, merged.offsets], 1e-9 * 1e4)


def test_duplicated_cable_of_a_six_dof_robot(suspended):
    twin = cables_of(suspended, [0, 1, 2, 3, 4, 5, 0])
    aws = assert_matches_corner_hull(twin, [1.0, -1.0, 10.0])
    assert len(aws.normals) == 12 and len(aws.vertices) == 64  # a parallelotope of six merged generators


def test_square_robot_is_a_parallelotope(robocrane):
    aws = assert_matches_corner_hull(robocrane, [0.5, -0.3, 2.0])
    assert len(aws.normals) == 12 and len(aws.vertices) == 64
    assert all(len(on) == 32 for on in aws.incidence)


def test_rank_deficient_wrench_matrix_gives_a_flat_set():
    # every attachment at O_B on a 6-DOF platform: no moment can be produced
    rob = robot([[-5, -5, 6], [5, -5, 6], [5, 5, 6], [-5, 5, 6], [0, 0, 0], [0, 6, 0]], np.zeros((6, 3)),
                tmin=10.0, tmax=5000.0, rho=0.1)
    aws = available_wrench_set(rob, [0.5, 0.0, 3.0])
    assert aws.flat and aws.dimension == 3
    E, e = aws.equalities
    assert E.shape == (3, 6) and np.allclose(np.abs(E[:, :3]), 0) and np.allclose(e, 0)
    Wx, fcab, lo, hi = statics(rob, [0.5, 0.0, 3.0])
    forces = corners(Wx, fcab, lo, hi)[:, :3]
    normals, offsets, verts = hull_facets(forces)  # the hull of the forces in R^3
    assert same_rows(aws.normals[:, :3], normals, 1e-9) and np.allclose(aws.normals[:, 3:], 0)
    assert same_rows(aws.vertices[:, :3], np.unique(np.round(verts, 9), axis=0), 1e-6)
    inside = aws.centre.copy()
    assert aws.contains(inside)
    assert not aws.contains(inside + [0, 0, 0, 1.0, 0, 0])  # any moment is out
    assert aws.margin(inside) == pytest.approx(0.0, abs=1e-9 * aws.zonotope.size)
    assert aws.margin(inside + [0, 0, 0, 0, 2.0, 0]) < 0


def test_structurally_singular_robot_is_flat_in_six_d():
    rob = singular_cube_robot()
    aws = available_wrench_set(rob, [0.2, 0.1, 3.0])
    assert aws.flat and aws.dimension == 5
    E, e = aws.equalities
    assert np.allclose(E @ aws.vertices.T, e[:, None], atol=1e-9 * np.abs(aws.vertices).max())
    Wx, fcab, lo, hi = statics(rob, [0.2, 0.1, 3.0])
    assert np.allclose(E @ Wx, 0, atol=1e-9)


def test_zonotope_of_coplanar_generators_has_polygon_facets():
    # three coplanar generators: the facets in their plane are hexagons, found by recursion
    G = np.array([[1.0, 0, 0], [0, 1, 0], [1, 1, 0], [0, 0, 1]]).T
    z = Zonotope(np.zeros(3), G)
    sizes = sorted(len(on) for on in z.incidence)
    assert sizes == [4] * 6 + [6, 6]
    assert len(z.vertices) == 12


@settings(max_examples=30)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(3, 4), more=st.integers(0, 2),
       twists=st.sets(st.sampled_from(["parallel", "opposite", "zero", "three in a plane", "four in a plane"])))
def test_degenerate_random_zonotopes_against_the_corner_hull(seed, n, more, twists):
    """Parallel (either sense) and zero generators merged; three or four in a plane give facets of
    d or more generators (one linear relation, or recursion into the facet): the facets are the
    corner hull's, and the vertices are exactly the extreme corners.
    """
    rng = np.random.default_rng(seed)
    G = rng.normal(size=(n, n + more))
    extra = {"parallel": [2.0 * G[:, 0]], "opposite": [-0.5 * G[:, 1]], "zero": [np.zeros(n)],
             "three in a plane": [0.6 * G[:, 1] - 0.8 * G[:, 2]],
             "four in a plane": [0.6 * G[:, 1] + 0.3 * G[:, 2], 0.2 * G[:, 1] - 0.9 * G[:, 2]]}
    G = np.column_stack([G] + [col for t in sorted(twists) for col in extra[t]])
    z = Zonotope(rng.normal(size=n), G)
    signs = np.array(np.unravel_index(np.arange(2 ** G.shape[1]), (2,) * G.shape[1])).T * 2.0 - 1.0
    pts = z.centre + signs @ G.T
    normals, offsets, _ = hull_facets(pts)
    assert same_rows(np.c_[z.normals, z.offsets], np.c_[normals, offsets], 1e-9)
    ours = ConvexHull(z.vertices)
    assert len(ours.vertices) == len(z.vertices)  # every vertex is extreme
    assert ours.volume == pytest.approx(ConvexHull(pts).volume, rel=1e-9)
    np.testing.assert_allclose(z.centre + z.sign_vectors @ G.T, z.vertices, atol=1e-12)


def test_results_are_read_only(suspended):
    aws = available_wrench_set(suspended, [0.0, 0.0, 12.0])
    for values in (aws.normals, aws.offsets, aws.vertices, aws.vertex_signs, aws.incidence[0]):
        with pytest.raises(ValueError, match="read-only"):
            values[0] = 0


def test_zero_width_bounds_and_a_point_set():
    z = Zonotope(np.ones(3), np.zeros((3, 2)))
    assert z.dimension == 0 and z.vertices.tolist() == [[1.0, 1.0, 1.0]]
    assert z.contains(np.ones(3)) and not z.contains(np.ones(3) + 1e-3)


def test_empty_set_when_a_cable_cannot_carry_its_weight(suspended):
    weak = suspended.with_changes(tension_min=np.r_[1.0, suspended.tension_min[1:]],
                                  tension_max=np.r_[5.0, suspended.tension_max[1:]])
    aws = available_wrench_set(weak, [0.0, 0.0, 10.0])
    assert aws.empty and aws.dimension == -1 and "cable 0" in aws.reason
    assert not aws.contains(aws.centre) and aws.margin() == -np.inf and not aws.feasible()
    with pytest.raises(WrenchError, match="empty at this pose"):
        aws.normals  # noqa: B018 - the look-up raises


def test_one_pose_only(suspended):
    with pytest.raises(PoseError, match="one pose, got 2"):
        available_wrench_set(suspended, [[0, 0, 10.0], [0, 0, 11.0]])


def test_bad_zonotope_input():
    with pytest.raises(WrenchError, match=r"centre \(n,\) and generators \(n, k\)"):
        Zonotope(np.zeros(3), np.zeros((4, 2)))
    with pytest.raises(WrenchError, match="scale must be 3 positive numbers"):
        Zonotope(np.zeros(3), np.eye(3), scale=[1.0, 0.0, 1.0])


def test_symmetric_pose_with_polygonal_facets_against_the_corner_hull():
    # at the centre the twelve-cable robot's generators are far from general position:
    # facets with seven generators, found by recursion into their hyperplanes
    rob = twelve_robot()
    aws = available_wrench_set(rob, [0.0, 0.0, 10.0])
    assert {len(on) for on in aws.incidence} == {128}
    Wx, fcab, lo, hi = statics(rob, [0.0, 0.0, 10.0])
    pts = corners(Wx, fcab, lo, hi)
    normals, offsets, verts = hull_facets(pts)
    size = np.abs(pts).max()
    assert same_rows(np.c_[aws.normals, aws.offsets / size], np.c_[normals, offsets / size], 1e-9)
    # qhull also lists some boundary corners as vertices; they are not: no direction
    # makes their sign vector the signs of W_u^T x
    near = np.abs(verts[:, None, :] - aws.vertices[None]).max(-1).min(1) <= 1e-9 * size
    assert same_rows(aws.vertices / size, verts[near] / size, 1e-9)
    signs = np.array(np.unravel_index(np.arange(len(pts)), (2,) * rob.m)).T * 2.0 - 1.0
    for p in verts[~near]:
        sigma = signs[np.abs(pts - p).max(1).argmin()]
        assert abs(aws.zonotope.point_margins(p)[0]) <= 1e-9 * size
        cone = linprog(np.zeros(6), A_ub=-(sigma[:, None] * aws.wrench_matrix.T), b_ub=-np.ones(rob.m),
                       bounds=[(None, None)] * 6, method="highs")
        assert cone.status == 2
