"""The catenary models: endpoint equations (Eqs 1-4, docs/conventions.md), their Newton solves, limits."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import wrenchset as ws
from reference import catenary_end, point_robot
from wrenchset.cables.catenary import catenary_endpoint, catenary_given_tau_x, catenary_jacobian
from wrenchset.geometry import chord_geometry
from wrenchset.workspace import section_grid

stiffness = st.one_of(st.just(np.inf), st.floats(5.0, 9.0).map(lambda e: 10.0**e))
cable_ends = st.tuples(st.floats(10.0, 1e4), st.floats(-1e4, 1e4), st.floats(1.0, 50.0), st.floats(0.5, 10.0),
                       stiffness)


@pytest.fixture(scope="module")
def workspace_solutions(robocrane):
    """Both catenary solutions over the z = 0 and z = 5 m sections, empty and fully loaded."""
    poses = [section_grid(robocrane, z, resolution=13).poses for z in (0.0, 5.0)]
    poses = ws.as_poses(np.vstack([p.position for p in poses]))
    out = {}
    for payload in (0.0, robocrane.payload_max):
        for model in ("catenary", "elastic-catenary"):
            out[model, payload] = ws.solve_statics(robocrane, poses, model=model, payload=payload)
    return poses, out


@given(cable_ends)
def test_endpoint_matches_the_equations_written_naively(case):
    tau_x, tau_z, l0, w, ea = case
    bx, bz = catenary_endpoint(np.array(tau_x), np.array(tau_z), np.array(l0), w, 1.0 / ea)
    nx, nz = catenary_end(tau_x, tau_z, l0, w, ea)
    # The naive B_z subtracts two tensions: it loses digits in proportion to T / (w l0).
    cond = 1.0 + np.hypot(tau_x, abs(tau_z) + w * l0) / (w * l0)
    assert abs(bx - nx) <= 1e-14 * cond * l0
    assert abs(bz - nz) <= 1e-14 * cond * l0


@given(cable_ends)
def test_jacobian_matches_finite_differences(case):
    tau_x, tau_z, l0, w, ea = case
    x0 = np.array([tau_x, tau_z, l0])
    J = np.array(catenary_jacobian(*x0, w, 1.0 / ea)).reshape(2, 3)
    fd = np.empty((2, 3))
    for k in range(3):
        h = 1e-6 * max(abs(x0[k]), 1.0)
        up, down = x0.copy(), x0.copy()
        up[k] += h
        down[k] -= h
        fd[:, k] = (np.array(catenary_endpoint(*up, w, 1.0 / ea))
                    - np.array(catenary_endpoint(*down, w, 1.0 / ea))) / (2 * h)
    scale = np.abs(fd).max(axis=1, keepdims=True)
    assert np.all(np.abs(J - fd) <= 1e-6 * scale)


def test_endpoint_of_a_weightless_cable_is_a_stretched_straight_bar():
    tau_x, tau_z, l0, ea = 300.0, -400.0, 10.0, 1e5
    bx, bz = catenary_endpoint(np.array(tau_x), np.array(tau_z), np.array(l0), 0.0, 1.0 / ea)
    stretched = l0 * (1.0 + 500.0 / ea)
    assert bx == pytest.approx(stretched * 0.6, rel=1e-15)
    assert bz == pytest.approx(-stretched * 0.8, rel=1e-15)


def test_endpoint_of_a_vertical_cable_is_finite_and_exact():
    load, l0, w, ea = 800.0, 12.0, 3.0, 2e6
    bx, bz = catenary_endpoint(np.array(0.0), np.array(-load), np.array(l0), w, 1.0 / ea)
    assert bx == 0.0
    # Hanging: the strain at the unstrained abscissa s is (load + w (l0 - s)) / EA.
    assert bz == pytest.approx(-(l0 + (load * l0 + w * l0**2 / 2) / ea), rel=1e-15)


def test_solutions_satisfy_the_catenary_equations(robocrane, workspace_solutions):
    poses, solutions = workspace_solutions
    geom = chord_geometry(robocrane, poses)
    w, ea = robocrane.weight_per_length, robocrane.axial_stiffness
    for (model, _), result in solutions.items():
        assert np.all(result.ok)
        c = result.cables
        modulus = np.inf if model == "catenary" else ea
        for bx, bz in (catenary_end(c.tau_x, c.tau_z, c.length, w, modulus),
                       catenary_endpoint(c.tau_x, c.tau_z, c.length, w, 1.0 / modulus)):
            assert np.max(np.abs(bx - geom.span) / geom.length) <= 1e-10
            assert np.max(np.abs(bz - geom.rise) / geom.length) <= 1e-10


def test_inextensible_length_is_eq3(robocrane, workspace_solutions):
    poses, solutions = workspace_solutions
    geom = chord_geometry(robocrane, poses)
    w = robocrane.weight_per_length
    for payload in (0.0, robocrane.payload_max):
        c = solutions["catenary", payload].cables
        eq3 = -(c.tau_x * np.sinh(np.arcsinh(c.tau_z / c.tau_x) - w * geom.span / c.tau_x) - c.tau_z) / w
        assert np.allclose(c.length, eq3, rtol=1e-10, atol=0)
        # ... and Eq 4, in which the length no longer appears.
        ratio = c.tau_z / c.tau_x
        eq4 = c.tau_x / w * (np.sqrt(ratio**2 + 1) - np.cosh(np.arcsinh(ratio) - w * geom.span / c.tau_x))
        assert np.allclose(eq4, geom.rise, rtol=0, atol=1e-10 * geom.length.max())


def test_newton_converges_in_a_few_steps_from_the_parabolic_start(workspace_solutions):
    _, solutions = workspace_solutions
    for result in solutions.values():
        assert np.all(result.residual <= 1e-10)
        assert result.iterations.max() <= 4
        assert result.iterations.min() >= 1  # the parabolic start is not already the catenary


def test_elastic_catenary_tends_to_the_inextensible_one(robocrane):
    poses = ws.as_poses([[0.0, 0.0, 0.0], [1.5, -1.0, 3.0]])
    stiff = ws.solve_statics(robocrane, poses, model="catenary")
    gaps = []
    for ea in (1e7, 1e8, 1e9):
        soft = ws.solve_statics(robocrane.with_changes(axial_stiffness=ea), poses, model="elastic-catenary")
        gaps.append(np.max(np.abs(soft.cables.tension_max / stiff.cables.tension_max - 1)))
        # The stretch: the unstrained length is shorter than the inextensible arc length.
        assert np.all(soft.cables.length < stiff.cables.length)
    assert gaps[2] < 1e-4
    assert gaps[0] / gaps[1] == pytest.approx(10.0, rel=0.05)  # first order in 1 / EA
    assert gaps[1] / gaps[2] == pytest.approx(10.0, rel=0.05)


def test_newton_iteration_cap_gives_not_converged(robocrane, monkeypatch):
    monkeypatch.setattr(ws.tol, "newton_max_iter", 1)
    for model in ("catenary", "elastic-catenary"):
        result = ws.solve_statics(robocrane, [[0.0, 0.0, 0.0], [1.0, 1.0, 2.0]], model=model)
        assert result.status_labels() == ["not-converged", "not-converged"]
        assert np.all(result.iterations == 1)
        assert np.all(result.residual > 1e-10)


def test_given_tau_x_recovers_the_coupled_solution(robocrane, workspace_solutions):
    poses, solutions = workspace_solutions
    geom = chord_geometry(robocrane, poses)
    para = ws.solve_statics(robocrane, poses, model="parabolic")
    for model, compliance in (("catenary", np.zeros(6)), ("elastic-catenary", 1.0 / robocrane.axial_stiffness)):
        exact = solutions[model, 0.0].cables
        tau_z, l0, residual = catenary_given_tau_x(geom, exact.tau_x, robocrane.weight_per_length, compliance,
                                                   para.cables.tau_z, para.cables.length)
        assert tau_z.shape == l0.shape == residual.shape == exact.tau_x.shape
        assert np.all(residual <= ws.tol.newton_rtol)
        assert np.allclose(tau_z, exact.tau_z, rtol=0, atol=1e-9 * np.abs(exact.tau_z).max())
        assert np.allclose(l0, exact.length, rtol=1e-10, atol=0)
        # The residual is the misfit of the returned point itself.
        bx, bz = catenary_endpoint(exact.tau_x, tau_z, l0, robocrane.weight_per_length, compliance)
        assert np.allclose(residual, np.maximum(abs(bx - geom.span), abs(bz - geom.rise)) / geom.length,
                           rtol=0, atol=1e-15)


def test_given_tau_x_from_a_poor_start_and_for_odd_cables():
    # One vertical cable (anchor straight above) and two nearly horizontal ones.
    robot = point_robot([[0, 0, 10], [10, 0, 0], [0, 10, 0]])
    poses = ws.as_poses([0.0, 0.0, 0.0])
    geom = chord_geometry(robot, poses)
    w, compliance = robot.weight_per_length, 1.0 / robot.axial_stiffness
    tau_x = np.array([[0.0, 1000.0, 2000.0]])
    tau_z, l0, residual = catenary_given_tau_x(geom, tau_x, w, compliance, np.array([[-300.0, -5e3, 5e3]]),
                                               3.0 * geom.length)
    assert np.all(residual <= ws.tol.newton_rtol)
    assert tau_z[0, 0] == -300.0  # a vertical cable's vertical force is not fixed by its geometry
    assert l0[0, 0] == pytest.approx(10.0 / (1.0 + (300.0 + w[0] * l0[0, 0] / 2) / robot.axial_stiffness[0]),
                                     rel=1e-12)
    # Horizontal chords: the cable hangs symmetrically, so tau_z carries half its weight.
    assert tau_z[0, 1:] == pytest.approx(w[1:] * l0[0, 1:] / 2, rel=1e-10)
    # Non-finite or negative tau_x: reported, never raised.
    _, _, residual = catenary_given_tau_x(geom, np.array([[np.nan, -1.0, 2000.0]]), w, compliance,
                                          np.zeros((1, 3)), geom.length)
    assert np.all(np.isinf(residual[0, :2])) and residual[0, 2] <= ws.tol.newton_rtol


def test_given_tau_x_respects_the_iteration_cap(robocrane):
    poses = ws.as_poses([[0.5, 0.5, 1.0]])
    geom = chord_geometry(robocrane, poses)
    exact = ws.solve_statics(robocrane, poses, model="catenary").cables
    _, _, one = catenary_given_tau_x(geom, exact.tau_x, robocrane.weight_per_length, np.zeros(6),
                                     -exact.tau_x, geom.length, max_iter=1)
    _, _, many = catenary_given_tau_x(geom, exact.tau_x, robocrane.weight_per_length, np.zeros(6),
                                      -exact.tau_x, geom.length)
    assert np.all(one > ws.tol.newton_rtol) and np.all(many <= ws.tol.newton_rtol)


def test_elastic_catenary_needs_the_axial_stiffness(robocrane):
    robot = robocrane.with_changes(axial_stiffness=[7.85e6, np.nan, 7.85e6, 7.85e6, 7.85e6, np.nan])
    with pytest.raises(ws.ModelError, match=r"cable.axial_stiffness .* not given for cable 2, cable 6"):
        ws.solve_statics(robot, [0.0, 0.0, 0.0], model="elastic-catenary")
    assert ws.solve_statics(robot, [0.0, 0.0, 0.0], model="catenary").ok[0]
