"""The compiled native tension-distribution solver against independent solvers.

Optimality is checked directly on the KKT conditions (stationarity, primal
feasibility, complementarity, dual signs, to 1e-9) and against HiGHS
(``scipy.optimize.linprog``) for min-sum and quadprog / Clarabel for
min-norm (to 1e-6 relative); infeasible poses must agree with HiGHS's verdict.
The problem data of the references (W_u, f_cab, bounds) come from the numpy
paths of wrenchset, not from the compiled kernel.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import qpsolvers
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import sparse
from scipy.linalg import lu
from scipy.optimize import linprog

import wrenchset as ws
from reference import kkt_errors
from wrenchset.bounds import BoundCode, sag_factor, tension_bounds
from wrenchset.cables.parabolic import parabolic_state
from wrenchset.cables.stretch import unstrained_length
from wrenchset.distribution import _kernels as K
from wrenchset.distribution.native import NativeStatus, PoseSolver, solve_native
from wrenchset.exceptions import DistributionError

OPTIMAL = NativeStatus.OPTIMAL


#: a distribution found: optimal, or optimal with a cable at the sag limit of the model (tension.min 0)
FOUND = (NativeStatus.OPTIMAL, NativeStatus.SAG_LIMIT)

# ------------------------------------------------------------------ independent problem data and checks
def pose_data(robot, poses, fe, validity=0.0):
    """W_u (P, n, m), rhs = f_e - f_cab (P, n), bounds (P, m) x 2 and cos beta_0 (P, m)."""
    g = ws.chord_geometry(robot, poses)
    W = ws.wrench_matrix(robot, geometry=g, basis="chord")
    rhs = fe - ws.cable_weight_wrench(robot, geometry=g)
    b = tension_bounds(robot, g, validity=validity)
    return W, rhs, b.t_lo, b.t_hi, g.cos_beta, b.code


def gradient(objective, t, c, weights, ref):
    """d/dt of sum w (c t - ref)^2, or of sum c t."""
    return 2.0 * weights * c * (c * t - ref) if objective == "min-norm" else c.copy()


def assert_kkt(sol, p, W, rhs, lo, hi, c, weights, ref, tol=1e-9):
    grad = gradient(sol.objective, sol.chord_force[p], c, weights, ref)
    active = sol.active[p]
    errors = kkt_errors(sol.chord_force[p], W, rhs, lo, hi, grad, active < 0, active > 0)
    bad = {k: v for k, v in errors.items() if not v <= tol}
    assert not bad, f"pose {p}: KKT violated {bad}"


def test_the_kkt_check_tells_the_optimum():
    """min t_0 + 2 t_1, t_0 + t_1 = 1, 0 <= t <= 1: the optimum (1, 0) passes; (0, 1) fails
    whichever bounds it is said to sit on (its multipliers would have the wrong sign).
    """
    W, rhs, lo, hi, grad = np.array([[1.0, 1.0]]), np.array([1.0]), np.zeros(2), np.ones(2), np.array([1.0, 2.0])
    ok = kkt_errors(np.array([1.0, 0.0]), W, rhs, lo, hi, grad, np.array([False, True]), np.array([True, False]))
    assert max(ok.values()) < 1e-15
    for upper in ([False, False], [False, True]):
        bad = kkt_errors(np.array([0.0, 1.0]), W, rhs, lo, hi, grad, np.array([True, False]), np.array(upper))
        assert bad["stationarity"] == pytest.approx(0.25)
    off = kkt_errors(np.array([1.2, -0.1]), W, rhs, lo, hi, grad, np.array([False, True]), np.array([False, False]))
    assert off["bounds"] == pytest.approx(0.2) and off["complementarity"] == pytest.approx(0.1)
    assert off["equilibrium"] == pytest.approx(0.1 / 1.2)


def highs(W, rhs, lo, hi, cost):
    """(feasible, objective value) of min cost^T t by HiGHS."""
    res = linprog(cost, A_eq=W, b_eq=rhs, bounds=list(zip(lo, np.where(np.isfinite(hi), hi, None), strict=True)),
                  method="highs")
    assert res.status in (0, 2), res.message
    return res.status == 0, res.fun


def reference_min_norm(W, rhs, lo, hi, c, weights, ref, solver="quadprog"):
    """The min-norm optimum by an independent QP solver (None: infeasible)."""
    H = np.diag(2.0 * weights * c * c)
    q = -2.0 * weights * c * ref
    if solver == "clarabel":  # an interior-point method, asked for a tight gap
        return qpsolvers.solve_qp(sparse.csc_matrix(H), q, A=sparse.csc_matrix(W), b=rhs, lb=lo, ub=hi,
                                  solver=solver, tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12)
    return qpsolvers.solve_qp(H, q, A=W, b=rhs, lb=lo, ub=hi, solver=solver)


def middle(lo, hi, c):
    return c * 0.5 * (lo + hi)


def check_against_references(robot, poses, fe, validity=0.0):
    """Both objectives at every pose: KKT, the reference optimum, the verdict."""
    W, rhs, lo, hi, c, code = pose_data(robot, poses, fe, validity)
    weights = np.ones(robot.m)
    for objective in ("min-norm", "min-sum"):
        sol = solve_native(robot, poses, fe, objective=objective, validity=validity)
        for p in range(len(poses)):
            if code[p].any():
                assert sol.status[p] == NativeStatus.INFEASIBLE_BOUNDS
                assert sol.cable[p] == np.flatnonzero(code[p])[0] and sol.code[p] == code[p][sol.cable[p]]
                continue
            feasible, best = highs(W[p], rhs[p], lo[p], hi[p], c[p])
            found = sol.status[p] in FOUND
            assert found == feasible, f"pose {p}: {NativeStatus(sol.status[p])!r}, HiGHS {feasible}"
            if sol.status[p] == NativeStatus.SAG_LIMIT:  # these robots have tension.min 0: the sag limit is the bound
                i = sol.cable[p]
                assert sol.active[p, i] == -1 and "sag limit" in sol.reason(p)
                assert lo[p, i] == sag_factor(robot.max_sag_ratio) * robot.weight_per_length[i] * \
                    ws.chord_geometry(robot, poses[p]).length[0, i]
            if not feasible:
                assert sol.status[p] == NativeStatus.INFEASIBLE and np.isnan(sol.tau_x[p]).all()
                continue
            ref = middle(lo[p], hi[p], c[p])
            assert_kkt(sol, p, W[p], rhs[p], lo[p], hi[p], c[p], weights, ref)
            np.testing.assert_allclose(sol.tau_x[p], c[p] * sol.chord_force[p], rtol=1e-15)
            if objective == "min-sum":
                assert c[p] @ sol.chord_force[p] == pytest.approx(best, rel=1e-6, abs=1e-6)
            else:
                t_ref = reference_min_norm(W[p], rhs[p], lo[p], hi[p], c[p], weights, ref)
                assert t_ref is not None
                assert np.abs(sol.chord_force[p] - t_ref).max() <= 1e-6 * np.abs(t_ref).max()
    return sol


# ------------------------------------------------------------------ random robots, m = n+1 ... n+6
def random_robot(motion: str, extra: int, rng: np.random.Generator) -> ws.Robot:
    """Anchors on a ring overhead (some low for the spatial robots), attachments on a small platform."""
    n = 6 if motion == "spatial" else 3
    m = n + extra
    radius = rng.uniform(5.0, 12.0)
    height = rng.uniform(6.0, 12.0)
    angle = np.sort(rng.uniform(0, 2 * np.pi, m))
    anchors = np.column_stack([radius * np.cos(angle), radius * np.sin(angle), height + rng.uniform(-1, 1, m)])
    if motion == "spatial":
        anchors[rng.random(m) < 0.2, 2] = rng.uniform(-2.0, 0.0)
    size = rng.uniform(0.3, 1.0)
    attach = np.column_stack([size * rng.uniform(-1, 1, (m, 2)), 0.3 * rng.uniform(-1, 1, m)])
    if motion == "planar":
        anchors[:, 1] = 0.0
        attach[:, 1] = 0.0
    cables = [{"anchor": a.tolist()} | ({} if motion == "point" else {"attachment": b.tolist()})
              for a, b in zip(anchors, attach, strict=True)]
    return ws.robot_from_mapping({
        "name": f"random-{motion}-{m}", "motion": motion,
        "platform": {"mass": float(rng.uniform(20, 400)), "center_of_mass": [0.0, 0.0, -0.2]
                     if motion == "spatial" else [0.0, 0.0, 0.0]},
        "cable": {"linear_density": float(rng.uniform(0.05, 1.0)),
                  "tension": {"min": float(rng.uniform(0, 200)), "max": float(rng.uniform(5e3, 5e4))}},
        "cables": cables})


def random_poses(robot: ws.Robot, rng: np.random.Generator, P: int):
    spread = 0.3 * np.abs(robot.anchors[:, :2]).max()
    pos = np.column_stack([rng.uniform(-spread, spread, (P, 2)), rng.uniform(0.0, 4.0, P)])
    if robot.motion == "planar":
        pos[:, 1] = 0.0
        rpy = np.column_stack([np.zeros(P), rng.uniform(-0.2, 0.2, P), np.zeros(P)])
    elif robot.motion == "point":
        rpy = np.zeros((P, 3))
    else:
        rpy = rng.uniform(-0.15, 0.15, (P, 3))
    poses = ws.as_poses(pos, rpy)
    wrench = rng.normal(0.0, 100.0, (P, 6))
    return poses, ws.external_wrench(robot, poses, rng.uniform(0, 300, P), wrench)


@settings(max_examples=60)
@given(motion=st.sampled_from(["spatial", "point", "planar"]), extra=st.integers(1, 6),
       seed=st.integers(0, 2**32 - 1))
def test_random_robots_agree_with_independent_solvers(motion, extra, seed):
    rng = np.random.default_rng(seed)
    robot = random_robot(motion, extra, rng)
    poses, fe = random_poses(robot, rng, 6)
    check_against_references(robot, poses, fe)


def test_random_robots_cover_both_verdicts():
    """The random family above is not trivially feasible (or infeasible)."""
    rng = np.random.default_rng(3)
    counts = np.zeros(5, dtype=int)
    for motion in ("spatial", "point", "planar"):
        for extra in (1, 3, 6):
            robot = random_robot(motion, extra, rng)
            poses, fe = random_poses(robot, rng, 20)
            counts += np.bincount(solve_native(robot, poses, fe).status, minlength=5)
    assert counts[OPTIMAL] > 40 and counts[NativeStatus.INFEASIBLE] > 10


def test_suspended_robot_workspace(suspended):
    rng = np.random.default_rng(11)
    lo, hi = suspended.workspace.bounds
    poses = ws.as_poses(rng.uniform(lo, hi, (40, 3)), rng.uniform(-0.1, 0.1, (40, 3)))
    fe = ws.external_wrench(suspended, poses, rng.uniform(0, 3000, 40), rng.normal(0, 300, (40, 6)))
    check_against_references(suspended, poses, fe)
    check_against_references(suspended, poses, fe, validity=1.0)


def test_weights_and_reference(suspended):
    rng = np.random.default_rng(5)
    poses = ws.as_poses(rng.uniform([-10, -6, 5], [10, 6, 18], (10, 3)))
    fe = ws.external_wrench(suspended, poses, 400.0)
    W, rhs, lo, hi, c, _ = pose_data(suspended, poses, fe)
    weights = rng.uniform(0.2, 5.0, suspended.m)
    ref = rng.uniform(0, 6000, suspended.m)
    sol = solve_native(suspended, poses, fe, weights=weights, reference=ref)
    assert sol.optimal.all()
    for p in range(len(poses)):
        assert_kkt(sol, p, W[p], rhs[p], lo[p], hi[p], c[p], weights, ref)
        t_ref = reference_min_norm(W[p], rhs[p], lo[p], hi[p], c[p], weights, ref)
        assert np.abs(sol.chord_force[p] - t_ref).max() <= 1e-6 * np.abs(t_ref).max()
    assert (sol.active != 0).any()  # the reference pulls some cables onto their bounds


# ------------------------------------------------------------------ limits, invariances, the square case
def test_square_robot_is_eq26_with_the_bound_check(robocrane):
    rng = np.random.default_rng(2)
    poses = ws.as_poses(np.column_stack([rng.uniform(-6, 6, (30, 2)), rng.uniform(0, 5, 30)]))
    fe = ws.external_wrench(robocrane, poses, rng.uniform(0, 4000, 30))
    t, *_ = ws.statics.linear_square_solve(robocrane, poses, fe, robocrane.weight_per_length)
    check_against_references(robocrane, poses, fe)
    for objective in ("min-norm", "min-sum"):  # d = 0: one solution, whatever the objective
        sol = solve_native(robocrane, poses, fe, objective=objective)
        ok = sol.optimal
        assert ok.sum() > 10 and (~ok).sum() > 0
        np.testing.assert_allclose(sol.chord_force[ok], t[ok], rtol=1e-11)


def test_cable_order_does_not_matter(suspended):
    rng = np.random.default_rng(8)
    poses = ws.as_poses(rng.uniform([-12, -8, 4], [12, 8, 19], (20, 3)), rng.uniform(-0.1, 0.1, (20, 3)))
    fe = ws.external_wrench(suspended, poses, 250.0)
    order = rng.permutation(suspended.m)
    shuffled = suspended.with_changes(anchors=suspended.anchors[order], attachments=suspended.attachments[order])
    for objective in ("min-norm", "min-sum"):
        a = solve_native(suspended, poses, fe, objective=objective)
        b = solve_native(shuffled, poses, fe, objective=objective)
        np.testing.assert_array_equal(a.status, b.status)
        assert np.nanmax(np.abs(a.tau_x[:, order] - b.tau_x)) <= 1e-8 * np.nanmax(a.tau_x)


def point_robot(anchors, *, tension_min=1.0, tension_max=1e4, density=0.2, mass=20.0):
    return ws.robot_from_mapping({
        "name": "point", "motion": "point", "platform": {"mass": mass},
        "cable": {"linear_density": density, "tension": {"min": tension_min, "max": tension_max}},
        "anchors": [list(map(float, a)) for a in anchors]})


def test_vertical_cable():
    """c = 0: tau_x = 0 whatever t, the objective has no curvature in t, the equilibrium fixes it."""
    robot = point_robot([[0, 0, 10], [-6, -5, 10], [6, -5, 10], [0, 7, 10]])
    poses = ws.as_poses([[0.0, 0.0, 4.0], [0.0, 0.0, 6.0]])
    fe = ws.external_wrench(robot, poses)
    W, rhs, lo, hi, c, _ = pose_data(robot, poses, fe)
    assert (c[:, 0] == 0).all()
    for objective in ("min-norm", "min-sum"):
        sol = solve_native(robot, poses, fe, objective=objective)
        assert np.isin(sol.status, FOUND).all() and (sol.tau_x[:, 0] == 0).all() and (sol.chord_force[:, 0] > 0).all()
        for p in range(2):
            ref = middle(lo[p], hi[p], c[p])
            assert_kkt(sol, p, W[p], rhs[p], lo[p], hi[p], c[p], np.ones(4), ref)
            if objective == "min-norm":  # H is singular: quadprog cannot, Clarabel can
                t_ref = reference_min_norm(W[p], rhs[p], lo[p], hi[p], c[p], np.ones(4), ref, solver="clarabel")
                assert np.abs(sol.chord_force[p] - t_ref).max() <= 1e-6 * np.abs(t_ref).max()
            else:
                assert c[p] @ sol.chord_force[p] == pytest.approx(highs(W[p], rhs[p], lo[p], hi[p], c[p])[1],
                                                                   rel=1e-9)


def test_identical_vertical_cables_are_singular_for_min_norm():
    """Two identical vertical cables: min-norm does not fix how they share the load."""
    robot = point_robot([[0, 0, 10], [0, 0, 10], [-6, -5, 10], [6, -5, 10], [0, 7, 10]])
    poses = ws.as_poses([[0.0, 0.0, 5.0]])
    sol = solve_native(robot, poses)
    assert sol.status[0] == NativeStatus.SINGULAR and np.isnan(sol.tau_x[0]).all()
    assert "vertical" in sol.reason(0)
    lp = solve_native(robot, poses, objective="min-sum")  # the LP has a (non-unique) optimum
    W, rhs, lo, hi, c, _ = pose_data(robot, poses, ws.external_wrench(robot, poses))
    assert lp.status[0] in FOUND
    assert c[0] @ lp.chord_force[0] == pytest.approx(highs(W[0], rhs[0], lo[0], hi[0], c[0])[1], rel=1e-9)


def test_parallel_cables_from_coincident_anchors(suspended):
    """Two cables from one anchor to one attachment: equal columns, the QP still has one optimum."""
    anchors = suspended.anchors.copy()
    attach = suspended.attachments.copy()
    anchors[1], attach[1] = anchors[0], attach[0]
    twin = suspended.with_changes(anchors=anchors, attachments=attach)
    rng = np.random.default_rng(4)
    poses = ws.as_poses(rng.uniform([-10, -6, 5], [10, 6, 18], (12, 3)))
    fe = ws.external_wrench(twin, poses, 100.0)
    sol = check_against_references(twin, poses, fe)
    qp = solve_native(twin, poses, fe)
    ok = qp.optimal
    assert ok.sum() > 3
    np.testing.assert_allclose(qp.chord_force[ok, 0], qp.chord_force[ok, 1], rtol=1e-9)
    assert sol.optimal[ok].all()


def test_rank_deficient_wrench_matrix(robocrane):
    flat = robocrane.with_changes(attachments=np.zeros((6, 3)))
    coplanar = point_robot([[-5, 0, 10], [5, 0, 10], [0, 0, 12], [-2, 0, 11]])
    for robot, pose in ((flat, [0, 0, 2]), (coplanar, [0, 0, 5])):
        for objective in ("min-norm", "min-sum"):
            sol = solve_native(robot, ws.as_poses([pose]), objective=objective)
            assert sol.status[0] == NativeStatus.SINGULAR and sol.code[0] == 1
            assert sol.reason(0) == "the wrench matrix is rank-deficient at this pose"


# ------------------------------------------------------------------ infeasible poses
def test_infeasible_poses_and_their_reasons(suspended):
    poses = ws.as_poses([[0, 0, 10], [30, 0, 10], suspended.anchors[2] - suspended.attachments[2], [0, 0, 10]])
    fe = ws.external_wrench(suspended, poses, [0.0, 0.0, 0.0, 1e5])
    sol = solve_native(suspended, poses, fe)
    assert sol.status.tolist() == [OPTIMAL, NativeStatus.INFEASIBLE, NativeStatus.INFEASIBLE_BOUNDS,
                                   NativeStatus.INFEASIBLE]
    assert sol.reason(1) == "no cable forces within the bounds balance the wrench"  # outside the anchors' hull
    assert sol.reason(2) == "cable 2: the attachment point is on the anchor (zero chord)"
    assert sol.reason(0) == ""
    assert np.isnan(sol.chord_force[1:]).all() and (sol.active[1:] == 0).all()
    alone = solve_native(suspended, poses[:1], fe[:1])
    np.testing.assert_array_equal(alone.chord_force[0], sol.chord_force[0])  # bad poses cost the others nothing


def test_states_of_the_same_pass_match_the_separate_computation(suspended):
    """The cable states and unstrained lengths written by the kernel equal those computed
    afterwards from its chord forces by the batched parabolic and elastic paths.
    """
    rng = np.random.default_rng(5)
    lo, hi = suspended.workspace.bounds
    poses = ws.as_poses(np.vstack([rng.uniform(lo, hi, (400, 3)), [[30.0, 0.0, 10.0]]]),
                        np.vstack([rng.uniform(-0.05, 0.05, (400, 3)), [[0.0, 0.0, 0.0]]]))
    fe = ws.external_wrench(suspended, poses)
    fe[-1, 0] += 1e6  # one pose outside the available set: NaN states
    sol = solve_native(suspended, poses, fe, states=True, geometry=True)
    ok = sol.optimal
    assert ok[:-1].mean() > 0.9 and not ok[-1]
    ref = parabolic_state(sol.chord_force, sol.length, sol.cos_beta, sol.sin_beta, suspended.weight_per_length)
    for field in ("tau_x", "tau_z", "length", "tension_a", "tension_b", "tension_max", "validity_ratio", "sag"):
        got, want = getattr(sol.state, field), getattr(ref, field)
        np.testing.assert_array_equal(got[ok], want[ok], err_msg=field)
        assert np.isnan(got[~ok]).all(), field
    l0 = unstrained_length(ref.length, ref.tau_x, ref.tau_z, suspended.weight_per_length, suspended.axial_stiffness)
    np.testing.assert_array_equal(sol.unstrained_length[ok], l0[ok])
    np.testing.assert_array_equal(sol.state.chord_force, sol.chord_force)
    plain = solve_native(suspended, poses, fe)
    np.testing.assert_array_equal(plain.chord_force, sol.chord_force)
    assert plain.state is None and plain.unstrained_length is None


def test_reasons_of_a_batch_are_the_reason_of_each_pose(suspended):
    poses = ws.as_poses([[0, 0, 10], [30, 0, 10], suspended.anchors[2] - suspended.attachments[2], [0, 0, 10],
                         suspended.anchors[5] - suspended.attachments[5]])
    fe = ws.external_wrench(suspended, poses, [0.0, 0.0, 0.0, 1e5, 0.0])
    sol = solve_native(suspended, poses, fe)
    assert sol.reasons().tolist() == [sol.reason(p) for p in range(len(poses))]
    assert sol.reasons()[4] == "cable 5: the attachment point is on the anchor (zero chord)"


def test_empty_bounds(suspended):
    crossing = suspended.with_changes(tension_min=np.full(suspended.m, 17990.0))
    sol = solve_native(crossing, ws.as_poses([[0, 0, 10]]))
    assert sol.status[0] == NativeStatus.INFEASIBLE_BOUNDS and sol.code[0] == BoundCode.CROSSING
    assert "bounds cross" in sol.reason(0)
    sol = solve_native(suspended, ws.as_poses([[0, 0, 10]]), validity=200.0)
    assert sol.status[0] == NativeStatus.INFEASIBLE_BOUNDS and sol.code[0] == BoundCode.VALIDITY
    assert "Eq 13" in sol.reason(0)


def test_iteration_cap_is_a_solver_error(suspended):
    poses = ws.as_poses([[0.0, 0.0, 10.0]])
    saved = ws.tol.distribution_max_iter
    try:
        ws.tol.distribution_max_iter = 0
        sol = solve_native(suspended, poses, objective="min-sum")
    finally:
        ws.tol.distribution_max_iter = saved
    assert sol.status[0] == NativeStatus.SOLVER_ERROR and sol.reason(0) == "active-set iteration cap reached"
    assert NativeStatus(sol.status[0]).label == "solver-error"


# ------------------------------------------------------------------ the planning entry point
def test_pose_solver_matches_the_batch(suspended):
    """One pose per call, gravity of platform and payload built inside the kernel (centre of mass off O_B)."""
    robot = suspended.with_changes(center_of_mass=np.array([0.1, -0.2, -0.4]))
    rng = np.random.default_rng(9)
    P = 15
    pose = np.column_stack([rng.uniform([-12, -8, 4], [12, 8, 19], (P, 3)), rng.uniform(-0.1, 0.1, (P, 3))])
    wrench = rng.normal(0, 200, (P, 6))
    poses = ws.as_poses(pose[:, :3], pose[:, 3:])
    for objective in ("min-norm", "min-sum"):
        batch = solve_native(robot, poses, ws.external_wrench(robot, poses, 350.0, wrench), objective=objective)
        solver = PoseSolver(robot, objective, payload=350.0)
        for p in range(P):
            status = solver.solve(pose[p], wrench[p])
            assert status == batch.status[p] == solver.status
            np.testing.assert_allclose(solver.tau_x, batch.tau_x[p], rtol=1e-10, atol=1e-9)
            np.testing.assert_array_equal(solver.active, batch.active[p])
            assert solver.info[3] == batch.iterations[p]
    solver.set_payload(0.0)
    solver.solve(pose[0][:3])  # a position alone: zero orientation and no applied wrench
    alone = solve_native(robot, ws.as_poses(pose[0][:3]), objective="min-sum")
    np.testing.assert_allclose(solver.tau_x, alone.tau_x[0], rtol=1e-10)


def test_pose_solver_errors(suspended):
    solver = PoseSolver(suspended)
    with pytest.raises(DistributionError, match="3 or 6"):
        solver.solve([1.0, 2.0])
    with pytest.raises(DistributionError, match="non-finite"):
        solver.solve(np.array([0.0, 0.0, np.nan, 0.0, 0.0, 0.0]))
    with pytest.raises(DistributionError, match="wrench"):
        solver.solve(np.zeros(6), [1.0, 2.0])
    with pytest.raises(DistributionError, match="payload"):
        solver.set_payload(-1.0)


# ------------------------------------------------------------------ error paths
def test_argument_errors(suspended):
    poses = ws.as_poses([[0, 0, 10]])
    with pytest.raises(DistributionError, match="min-max"):
        solve_native(suspended, poses, objective="min-max")
    with pytest.raises(DistributionError, match="weights"):
        solve_native(suspended, poses, weights=[1.0, 2.0])
    with pytest.raises(DistributionError, match="weights"):
        solve_native(suspended, poses, weights=-1.0)
    with pytest.raises(DistributionError, match="reference"):
        solve_native(suspended, poses, reference=np.ones(3))
    with pytest.raises(DistributionError, match="reference"):
        solve_native(suspended, poses, reference=np.full(8, np.inf))
    with pytest.raises(DistributionError, match="external"):
        solve_native(suspended, poses, np.zeros((2, 6)))
    # a non-finite external wrench is a pose's status, not an error of the batch
    two = ws.as_poses([[0, 0, 10], [0, 0, 12]])
    fe = ws.external_wrench(suspended, two)
    fe[0, 2] = np.nan
    sol = solve_native(suspended, two, fe)
    assert sol.status[0] == NativeStatus.INVALID and "external wrench has a non-finite value" in sol.reason(0)
    assert (sol.status[1:] == NativeStatus.OPTIMAL).all() and np.isnan(sol.tau_x[0]).all()
    with pytest.raises(DistributionError, match="validity"):
        solve_native(suspended, poses, validity=-1.0)
    full = point_robot([[-5, 0, 10], [5, 0, 10], [0, 5, 10]])
    short = dataclasses.replace(full, **{k: getattr(full, k)[:2] for k in (
        "anchors", "attachments", "linear_density", "axial_stiffness", "tension_min", "tension_max",
        "cable_names")})
    with pytest.raises(DistributionError, match="at least as many cables"):
        solve_native(short, poses)
    with pytest.raises(DistributionError, match="at least as many cables"):
        PoseSolver(short)


def test_empty_batch(suspended):
    sol = solve_native(suspended, ws.as_poses(np.zeros((0, 3))), objective="min-sum", geometry=True)
    assert sol.chord_force.shape == (0, suspended.m) and sol.status.shape == (0,) and sol.length.shape == (0, 8)


def assert_same_solutions(a, b):
    """Every field of two NativeSolutions equal to the bit (NaN where NaN)."""
    for field in dataclasses.fields(a):
        x, y = getattr(a, field.name), getattr(b, field.name)
        if isinstance(x, ws.CableState):
            assert_same_solutions(x, y)
        elif isinstance(x, np.ndarray):
            np.testing.assert_array_equal(x, y, err_msg=field.name, strict=True)
        else:
            assert x == y, field.name


@pytest.mark.parametrize("motion", ["spatial", "planar"])
def test_specialized_kernel_gives_the_same_results_to_the_bit(suspended, motion):
    """specialize=True compiles m and n in; the arithmetic, and so every output, stays the same."""
    rng = np.random.default_rng(21)
    if motion == "spatial":
        robot = suspended
        lo, hi = robot.workspace.bounds
        poses = ws.as_poses(rng.uniform(lo - 3.0, hi + 3.0, (3000, 3)), rng.uniform(-0.1, 0.1, (3000, 3)))
        fe = ws.external_wrench(robot, poses, rng.uniform(0, 400, 3000))
    else:
        robot = random_robot("planar", 2, rng)
        poses, fe = random_poses(robot, rng, 3000)
    for objective in ("min-norm", "min-sum"):
        generic = solve_native(robot, poses, fe, objective=objective, geometry=True, states=True, specialize=False)
        fixed = solve_native(robot, poses, fe, objective=objective, geometry=True, states=True, specialize=True)
        assert_same_solutions(generic, fixed)
        counts = np.bincount(generic.status, minlength=5)
        assert counts[OPTIMAL] > 100 and counts[OPTIMAL] < 3000  # both kinds of pose were compared


def test_large_batches_take_the_specialized_kernel(suspended, monkeypatch):
    from wrenchset.distribution import native

    chosen = []
    size_tokens = native._size_tokens
    monkeypatch.setattr(native, "_size_tokens", lambda robot, specialize: chosen.append(specialize) or
                        size_tokens(robot, specialize))
    monkeypatch.setattr(native, "SPECIALIZE_BATCH", 1500)
    poses = ws.as_poses(np.tile([[0.0, 0.0, 10.0]], (1500, 1)))
    solve_native(suspended, poses[:1499])
    solve_native(suspended, poses)
    solve_native(suspended, poses, specialize=False)
    solve_native(suspended, poses[:10], specialize=True)
    assert chosen == [False, True, False, True]


def test_chunks_and_threads_do_not_change_the_results(suspended):
    import numba

    rng = np.random.default_rng(8)
    lo, hi = suspended.workspace.bounds
    poses = ws.as_poses(rng.uniform(lo, hi, (5000, 3)), rng.uniform(-0.05, 0.05, (5000, 3)))
    reference = solve_native(suspended, poses)
    assert_same_solutions(reference, solve_native(suspended, poses, block=1))
    assert_same_solutions(reference, solve_native(suspended, poses, block=5000))
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        assert_same_solutions(reference, solve_native(suspended, poses, block=300))
    finally:
        numba.set_num_threads(threads)


def test_the_batch_kernel_releases_the_gil():
    """run_chunks shares a batch between threads only if the compiled block solve drops the GIL."""
    from wrenchset.distribution import native_kernel

    assert native_kernel.solve_block.targetoptions.get("nogil") is True


@pytest.mark.parametrize("block", [0, -5, 2.5, "64", True])
def test_block_must_be_a_positive_whole_number(suspended, block):
    with pytest.raises(DistributionError, match="block: expected a whole number"):
        solve_native(suspended, ws.as_poses([[0, 0, 10]]), block=block)


# ------------------------------------------------------------------ the elimination
def run_null_space(W, r):
    """K.null_space on the matrices W (L, n, m) and right-hand sides r (L, n), one per lane:
    the ratios (L,), perms (L, m), bases Z (L, m, d) and solutions t0 (L, m).
    """
    lanes, n, m = W.shape
    U, b = W.transpose(1, 2, 0).copy(), r.T.copy()  # copies: the elimination overwrites them
    perm, X = np.empty((m, lanes), dtype=np.int64), np.empty((n, m - n + 1, lanes))
    ratio, big, factor, pivot, mask = (np.empty(lanes), np.empty(lanes), np.empty(lanes),
                                       np.empty(lanes, dtype=np.int64), np.empty((m, lanes)))
    K.null_space(U, b, perm, X, ratio, big, factor, pivot, mask, lanes)
    Z, t0 = np.empty((lanes, m, m - n)), np.empty((lanes, m))
    for lane in range(lanes):
        K.scatter_null_space(perm, X, lane, Z[lane], t0[lane])
    return ratio, perm.T, Z, t0


@settings(max_examples=60, deadline=None)
@given(n=st.sampled_from([3, 6]), d=st.integers(1, 6), lanes=st.integers(1, 9), seed=st.integers(0, 2**31 - 1))
def test_null_space_is_lu_with_partial_pivoting_of_w_transposed(n, d, lanes, seed):
    """In every lane, t0 solves W t = r, Z spans ker W with the identity in the free rows, the
    basis is the one LAPACK's LU of W^T with partial pivoting picks (random matrices: no ties),
    the ratio is |det B| / prod of row norms, and the lane's result is the one it gets alone (to
    the bit).
    """
    rng = np.random.default_rng(seed)
    m = n + d
    Ws = rng.normal(size=(lanes, n, m)) * rng.uniform(0.1, 10.0, size=(lanes, n, 1))
    rs = rng.normal(size=(lanes, n))
    ratios, perms, Zs, t0s = run_null_space(Ws, rs)
    for W, r, ratio, perm, Z, t0 in zip(Ws, rs, ratios, perms, Zs, t0s, strict=True):
        scale = np.abs(W).max() * np.abs(t0).max()
        assert np.abs(W @ t0 - r).max() <= 1e-12 * max(scale, 1.0)
        assert np.abs(W @ Z).max() <= 1e-12 * np.abs(W).max() * max(np.abs(Z).max(), 1.0)
        np.testing.assert_array_equal(Z[perm[n:]], np.eye(d))
        np.testing.assert_array_equal(t0[perm[n:]], 0.0)
        np.testing.assert_array_equal(perm[n:], np.sort(perm[n:]))
        np.testing.assert_array_equal(np.sort(perm), np.arange(m))
        p, _, _ = lu(W.T)
        np.testing.assert_array_equal(perm[:n], np.argmax(p, axis=0)[:n])
        expected = abs(np.linalg.det(W[:, perm[:n]])) / np.prod(np.linalg.norm(W, axis=1))
        assert ratio == pytest.approx(expected, rel=1e-10)
        alone = run_null_space(W[None], r[None])
        for x, y in zip(alone, (ratio, perm, Z, t0), strict=True):
            np.testing.assert_array_equal(x[0], y)


def test_null_space_of_a_rank_deficient_matrix_has_ratio_zero():
    W = np.array([[[1.0, 2.0, 3.0, 4.0], [2.0, 4.0, 6.0, 8.0]],  # dependent rows
                  [[1.0, 2.0, 3.0, 4.0], [0.0, 0.0, 0.0, 0.0]],  # a zero row
                  [[1.0, 2.0, 3.0, 4.0], [0.0, 1.0, 0.0, 1.0]]])
    ratio, perm, _, _ = run_null_space(W, np.ones((3, 2)))
    assert ratio[0] == pytest.approx(0.0, abs=1e-15)
    assert ratio[1] == 0.0
    np.testing.assert_array_equal(perm[2], [3, 2, 0, 1])  # pivots 4, then -0.75 of [-0.25, 0.5, -0.75, 0]
    assert ratio[2] == pytest.approx(0.75 * 4 / np.prod(np.linalg.norm(W[2], axis=1)), rel=1e-15)


def test_null_space_of_zero_square_matrices():
    """m = n with every pivot zero (a lane that holds no pose): ratio 0, every index in range."""
    ratio, perm, _, _ = run_null_space(np.zeros((3, 4, 4)), np.zeros((3, 4)))
    np.testing.assert_array_equal(ratio, 0.0)
    assert perm.min() >= 0 and perm.max() < 4


@pytest.mark.parametrize("m, n, lanes", [(8, 6, 1), (8, 6, 64), (6, 6, 1), (4, 3, 7), (12, 6, 64)])
def test_work_buffers_hold_the_carved_work_arrays_exactly(m, n, lanes):
    """Buffers of the lengths of work_sizes, cut by carve_work, give the documented shapes and dtypes, those of
    the batch kernel's work_arrays, none overlapping another (every entry written is read back),
    and fill the buffers exactly.
    """
    from wrenchset.distribution.native_layout import carve_work, work_arrays, work_sizes

    d = m - n
    floats, ints, bytes_ = work_sizes(m, n, lanes)
    fbuf, ibuf, bbuf = np.zeros(floats), np.zeros(ints, dtype=np.int64), np.zeros(bytes_, dtype=np.int8)
    (pose, group), used = getattr(carve_work, "py_func", carve_work)(fbuf, ibuf, bbuf, m, n, lanes)
    assert used == (fbuf.size, ibuf.size, bbuf.size)
    allocated = getattr(work_arrays, "py_func", work_arrays)(m, n, lanes)  # the batch kernel's own arrays
    for carved_part, allocated_part in zip((pose, group), allocated, strict=True):
        assert carved_part._fields == allocated_part._fields
        for name, x, y in zip(carved_part._fields, carved_part, allocated_part, strict=True):
            assert (x.shape, x.dtype) == (y.shape, y.dtype), name
    shapes = {"R3": (3, 3), "arm": (m, 3), "W": (n, m), "Z": (m, d), "G": (d, d), "u": (d + 1,), "active": (d + 1,),
              "in_set": (2 * m,), "U": (n, m, lanes), "X": (n, d + 1, lanes), "ratio": (lanes,),
              "bounds_l": (5, m, lanes), "bcode_l": (m, lanes)}
    named = {**pose._asdict(), **group._asdict()}
    for name, shape in shapes.items():
        assert named[name].shape == shape, name
    assert (named["active"].dtype, named["perm"].dtype, named["in_set"].dtype, named["bcode_l"].dtype) == \
        (np.int64, np.int64, np.int8, np.int8)
    views = list(named.values())
    for k, x in enumerate(views):
        x[...] = k + 1
    for k, x in enumerate(views):
        assert np.all(x == k + 1)
    assert sum(x.size for x in views if x.dtype == np.float64) == fbuf.size
    assert sum(x.size for x in views if x.dtype == np.int64) == ibuf.size
    assert sum(x.size for x in views if x.dtype == np.int8) == bbuf.size


def test_null_space_breaks_a_tie_for_the_lower_cable():
    """Row 0 has two largest entries (cables 0 and 1): cable 0 is basic; row 1 then pivots on
    cable 2, and cable 1 is free.
    """
    W = np.array([[[1.0, -1.0, 0.5], [0.0, 1.0, 2.0]]])
    ratio, perm, Z, t0 = run_null_space(W, np.array([[1.0, 2.0]]))
    np.testing.assert_array_equal(perm[0], [0, 2, 1])
    assert np.abs(W[0] @ Z[0]).max() < 1e-15
    np.testing.assert_allclose(W[0] @ t0[0], [1.0, 2.0], rtol=1e-15)
    assert ratio[0] == pytest.approx(2.0 / np.prod(np.linalg.norm(W[0], axis=1)), rel=1e-15)
