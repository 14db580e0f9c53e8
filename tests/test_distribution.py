"""Tension distribution of redundant robots: optimality (KKT), backends, bad poses, errors."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import wrenchset as ws
from reference import coincident_point_robot, kkt_errors
from wrenchset.distribution import DistributionStatus, distribute, distribution_problem, load_backends, solve_problem
from wrenchset.exceptions import DistributionError

OPTIMAL, INFEASIBLE, SINGULAR = DistributionStatus.OPTIMAL, DistributionStatus.INFEASIBLE, DistributionStatus.SINGULAR


@pytest.fixture(scope="module")
def workspace_poses(suspended):
    rng = np.random.default_rng(7)
    lo, hi = suspended.workspace.bounds
    return ws.as_poses(rng.uniform(lo, hi, (12, 3)), rng.uniform(-0.05, 0.05, (12, 3)))


def kkt_residual(problem, result, p: int, active_rtol: float = 1e-6) -> float:
    """Stationarity residual of the KKT conditions at pose p, with the dual signs imposed.

    With f the objective in the chord forces t: grad f + W_u^T lam - mu_lo + mu_hi = 0,
    mu >= 0 and only on the bounds t sits on (within ``active_rtol`` of t_max) by
    :func:`reference.kkt_errors`; the residual is relative to the largest term.
    """
    b = problem.bounds
    t = result.chord_force[p]
    g = problem.geometry
    c = g.cos_beta[p]
    W = problem.chord_matrix[p]
    if problem.objective == "min-norm":
        ref = np.where(np.isnan(problem.reference[p]), c * 0.5 * (b.t_lo[p] + b.t_hi[p]), problem.reference[p])
        grad = 2 * problem.weights * c * (c * t - ref)
    else:
        grad = c.copy()
    scale = b.t_hi[p]
    # primal feasibility
    assert np.all(t >= b.t_lo[p] - 1e-9 * scale) and np.all(t <= b.t_hi[p] + 1e-9 * scale)
    assert result.residual[p] < 1e-9
    lower = t - b.t_lo[p] <= active_rtol * scale
    upper = b.t_hi[p] - t <= active_rtol * scale
    errors = kkt_errors(t, W, problem.wrench[p] - problem.cable_wrench[p], b.t_lo[p], b.t_hi[p], grad, lower, upper)
    return float(errors["stationarity"])


@pytest.mark.parametrize("objective", ["min-norm", "min-sum"])
@pytest.mark.parametrize("solver", ["native", "cvxpy"])
def test_kkt_conditions(suspended, workspace_poses, objective, solver):
    problem = distribution_problem(suspended, workspace_poses, payload=300, objective=objective)
    result = solve_problem(problem, solver)
    assert result.optimal.all()
    for p in range(len(problem)):
        assert kkt_residual(problem, result, p) < 1e-6, p


def test_min_norm_active_bounds_shift_the_solution(suspended):
    """A reference below the bounds puts cables on their lower bounds; the KKT signs must hold there."""
    problem = distribution_problem(suspended, [[0, 0, 10]], payload=0, objective="min-norm",
                                   reference=np.r_[-1e4, -1e4, np.zeros(suspended.m - 2)])
    result = solve_problem(problem, "native")
    np.testing.assert_allclose(result.chord_force[0, :2], problem.bounds.t_lo[0, :2], rtol=1e-12)
    assert set(np.flatnonzero(result.active[0])) <= {0, 1, 4, 5}  # 4 and 5 sit there by symmetry
    assert kkt_residual(problem, result, 0) < 1e-9


def _installed_solvers(objective):
    import cvxpy as cp
    import qpsolvers

    names = ["native"] if objective != "min-max" else []
    names += [f"cvxpy:{s}" for s in ("CLARABEL", "OSQP", "HIGHS", "PIQP", "DAQP") if s in cp.installed_solvers()
              and not (s == "OSQP" and objective == "min-max")]  # OSQP stalls on some of these LPs
    wanted = ("clarabel", "osqp", "daqp", "proxqp", "quadprog", "highs", "piqp")
    for s in wanted:
        if s in qpsolvers.available_solvers:
            if s == "quadprog" and objective != "min-norm":
                continue  # needs a strictly convex objective (tested among the errors)
            if s == "proxqp" and objective == "min-max":
                continue  # fails on this LP (reported as solver-error, tested below)
            names.append(f"qpsolvers:{s}")
    return names


def minmax_ratio(result, problem):
    return np.max(result.chord_force / problem.bounds.t_hi, axis=1)


@pytest.mark.parametrize("objective", ["min-norm", "min-sum", "min-max"])
def test_backends_agree(suspended, workspace_poses, objective):
    problem = distribution_problem(suspended, workspace_poses[:5], payload=200, objective=objective)
    results = {s: solve_problem(problem, s) for s in _installed_solvers(objective)}
    ref = results.pop("native" if objective != "min-max" else "cvxpy:CLARABEL")
    assert ref.optimal.all()
    for name, res in results.items():
        assert res.optimal.all(), name
        if objective == "min-norm":
            scale = np.abs(ref.tau_x).max(axis=1, keepdims=True)
            np.testing.assert_array_less(np.abs(res.tau_x - ref.tau_x) / scale, 1e-6, err_msg=name)
        elif objective == "min-sum":
            np.testing.assert_allclose(res.tau_x.sum(1), ref.tau_x.sum(1), rtol=1e-6, err_msg=name)
        else:
            np.testing.assert_allclose(minmax_ratio(res, problem), minmax_ratio(ref, problem), rtol=1e-6,
                                       err_msg=name)


def test_min_max_minimises_the_ratio(suspended, workspace_poses):
    kw = dict(payload=500, solver="cvxpy")
    problem = distribution_problem(suspended, workspace_poses, payload=500, objective="min-max")
    mm = minmax_ratio(solve_problem(problem, "cvxpy"), problem)
    for other in ("min-norm", "min-sum"):
        r = distribute(suspended, workspace_poses, objective=other, **kw)
        assert np.all(mm <= minmax_ratio(r, problem) * (1 + 1e-7))


def test_user_constraints(suspended, workspace_poses):
    m = suspended.m
    A = np.zeros((1, m))
    A[0, :2] = [1.0, -1.0]  # tau_x,0 - tau_x,1 = half its free value, per pose
    free = distribute(suspended, workspace_poses, payload=200, solver="cvxpy")
    gap = 0.5 * (free.tau_x[:, 0] - free.tau_x[:, 1])[:, None]
    cap = 0.98 * free.tau_x[:, 2:3]
    G = np.zeros((1, m))
    G[0, 2] = 1.0
    statuses = []
    for solver in ("cvxpy", "qpsolvers:clarabel"):
        r = distribute(suspended, workspace_poses, payload=200, solver=solver, A_eq=A, b_eq=gap, G=G, h=cap)
        ok = r.optimal
        assert ok.sum() >= 10
        assert set(r.reason[~ok]) == {"no cable forces within the bounds and the user constraints balance the wrench"}
        np.testing.assert_allclose(r.tau_x[ok, 0] - r.tau_x[ok, 1], gap[ok, 0], rtol=1e-6, atol=1e-6)
        assert r.residual[ok].max() < 1e-8
        assert np.all(r.tau_x[ok, 2] <= cap[ok, 0] * (1 + 1e-8))
        # the cap binds (the free solution broke it) wherever the equality left cable 2 above it
        assert np.isclose(r.tau_x[ok, 2], cap[ok, 0], rtol=1e-6).sum() >= ok.sum() - 2
        statuses.append(r.status)
    np.testing.assert_array_equal(*statuses)
    with pytest.raises(DistributionError, match="no user constraints"):
        distribute(suspended, workspace_poses, solver="native", G=G, h=cap)


def test_square_robot_matches_statics(robocrane):
    poses = ws.as_poses([[0, 0, 2], [1, -1, 4], [0.5, 0.5, 0]])
    r = distribute(robocrane, poses, payload=100, solver="cvxpy")
    s = ws.solve_statics(robocrane, poses, payload=100)
    assert r.optimal.all()
    np.testing.assert_allclose(r.tau_x, s.cables.tau_x, rtol=1e-12)
    np.testing.assert_allclose(r.tension_max, s.cables.tension_max, rtol=1e-12)


def test_result_quantities(suspended, workspace_poses):
    r = distribute(suspended, workspace_poses, payload=100)
    g = ws.chord_geometry(suspended, workspace_poses)
    w = suspended.weight_per_length
    np.testing.assert_allclose(r.tau_z, 0.5 * w * g.length + r.tau_x * g.rise / g.span, rtol=1e-12)  # Eq 17
    np.testing.assert_allclose(r.tension_max, np.maximum(r.tension_a, r.tension_b))
    assert np.all(r.length > g.length) and np.all(r.unstrained_length < r.length)
    # l = l0 + (1/EA) int_0^l0 T(s) ds, with T(s) of Eq 27 integrated finely here
    l0 = r.unstrained_length
    u = np.linspace(0.0, 1.0, 2001)
    V = r.tau_z[..., None] - w[:, None] * l0[..., None] * (1.0 - u)
    mean_tension = np.trapezoid(np.hypot(r.tau_x[..., None], V), u, axis=-1)
    np.testing.assert_allclose(r.length - l0, mean_tension * l0 / suspended.axial_stiffness, rtol=1e-4)
    assert np.all(r.solve_time > 0) and np.all(r.tension_max <= suspended.tension_max * (1 + 1e-9))
    json.dumps(r.to_records(), allow_nan=False)


def test_elastic_catenary_check(suspended, workspace_poses):
    r = distribute(suspended, workspace_poses, payload=300, check="elastic-catenary")
    ck = r.check
    assert ck.converged.all()
    # the paper's bounds on the parabolic maximal-tension error (Section VI): 3.3 %, and 1.5 % where Eq 13 holds
    assert np.all(ck.max_tension_error < 0.033) and np.all(ck.residual < 5e-3)
    assert r.validity_ratio.min() < 1.0
    valid = distribute(suspended, workspace_poses, payload=300, check="elastic-catenary", validity=True)
    assert valid.optimal.all() and valid.validity_ratio.min() >= 1.0 - 1e-9
    assert np.all(valid.check.max_tension_error < 0.015)
    # ... and it is the parabolic model's, not a numerical one: the residual is far above rounding
    assert np.all(ck.residual > 1e-8)
    stiff = suspended.with_changes(axial_stiffness=np.full(suspended.m, 1e15))
    rs = distribute(stiff, workspace_poses, payload=300, check="elastic-catenary")
    rc = distribute(stiff, workspace_poses, payload=300, check="catenary")
    np.testing.assert_allclose(rs.check.tension_max, rc.check.tension_max, rtol=1e-6)
    with pytest.raises(DistributionError, match="unknown model"):
        distribute(suspended, workspace_poses[:1], check="massless")


# ------------------------------------------------------------------ seeded random robots
def random_robot(n_dof: int, extra: int, seed: int) -> ws.Robot:
    rng = np.random.default_rng(seed)
    m = n_dof + extra
    angles = np.sort(rng.uniform(0, 2 * np.pi, m)) + rng.uniform(0, 0.2, m)
    radius = rng.uniform(8, 12, m)
    anchors = np.column_stack([radius * np.cos(angles), radius * np.sin(angles), rng.uniform(9, 11, m)])
    cables = []
    for i in range(m):
        spec = {"anchor": anchors[i].tolist()}
        if n_dof == 6:
            # attachments on a ring above the centre of mass, turned one radian back and forth from their
            # anchors' bearing so that neighbouring cables cross and the moments are held
            a = angles[i] + (1.0 if i % 2 else -1.0)
            spec["attachment"] = [0.5 * np.cos(a), 0.5 * np.sin(a), rng.uniform(0.2, 0.4)]
        cables.append(spec)
    data = {"name": f"random-{n_dof}-{m}", "gravity": 9.81, "motion": "spatial" if n_dof == 6 else "point",
            "platform": {"mass": float(rng.uniform(20, 80)), "payload": {"min": 0.0, "max": 10.0}},
            "cable": {"linear_density": float(rng.uniform(0.05, 0.6)), "axial_stiffness": 1e7,
                      "tension": {"min": 20.0, "max": 20000.0}},
            "cables": cables}
    return ws.robot_from_mapping(data)


optimal_poses: list[int] = []


@settings(max_examples=24)
@given(n_dof=st.sampled_from([3, 6]), extra=st.integers(1, 6), seed=st.integers(0, 2**16))
def test_random_robots_native_agrees_with_qpsolvers(n_dof, extra, seed):
    robot = random_robot(n_dof, extra, seed)
    rng = np.random.default_rng(seed)
    rpy = rng.uniform(-0.05, 0.05, (4, 3)) if n_dof == 6 else None
    poses = ws.as_poses(np.column_stack([rng.uniform(-3, 3, (4, 2)), rng.uniform(2, 6, 4)]), rpy)
    for objective in ("min-norm", "min-sum"):
        problem = distribution_problem(robot, poses, objective=objective)
        a = solve_problem(problem, "native")
        b = solve_problem(problem, "qpsolvers:clarabel")
        feasible = a.optimal | b.optimal
        np.testing.assert_array_equal(a.status[feasible], b.status[feasible])
        optimal_poses.append(a.optimal.sum())
        for p in np.flatnonzero(a.optimal):
            assert kkt_residual(problem, a, p) < 1e-6
            if objective == "min-norm":
                scale = np.abs(a.tau_x[p]).max()
                assert np.abs(a.tau_x[p] - b.tau_x[p]).max() < 1e-6 * scale
            else:
                assert a.tau_x[p].sum() == pytest.approx(b.tau_x[p].sum(), rel=1e-6)


def test_random_robots_were_mostly_feasible():
    """The property test above must have compared solutions, not only verdicts."""
    assert sum(optimal_poses) >= 0.5 * 4 * len(optimal_poses)


# ------------------------------------------------------------------ infeasible and degenerate poses
@pytest.mark.parametrize("solver", ["native", "cvxpy", "qpsolvers:daqp"])
def test_bad_poses_get_their_status_and_cost_nothing(suspended, solver):
    good = [[0.0, 0.0, 10.0], [3.0, -2.0, 12.0]]
    poses = ws.as_poses([good[0], [60.0, 0.0, 10.0], suspended.anchors[0] - suspended.attachments[0], good[1]])
    payload = [200.0, 200.0, 200.0, 200.0]
    r = distribute(suspended, poses, payload=payload, solver=solver)
    assert r.status.tolist() == [OPTIMAL, INFEASIBLE, INFEASIBLE, OPTIMAL]
    assert r.reason[1] == "wrench outside the available set"  # outside the anchors' hull
    assert r.reason[2] == "cable 0: the attachment point is on the anchor (zero chord)"
    assert np.isnan(r.tau_x[1:3]).all() and (r.active[1:3] == 0).all()
    alone = distribute(suspended, good, payload=200, solver=solver)
    np.testing.assert_allclose(r.tau_x[[0, 3]], alone.tau_x, rtol=1e-9)


@pytest.mark.parametrize("solver", ["native", "cvxpy"])
def test_payload_too_heavy(suspended, solver):
    r = distribute(suspended, [[0, 0, 10]], payload=1e5, solver=solver)
    assert r.status[0] == INFEASIBLE and r.reason[0] == "wrench outside the available set"


@pytest.mark.parametrize("solver", ["native", "cvxpy"])
def test_crossing_bounds(suspended, solver):
    crossing = suspended.with_changes(tension_min=np.full(suspended.m, 17995.0))
    r = distribute(crossing, [[0, 0, 10]], solver=solver)
    assert r.status[0] == INFEASIBLE and "bounds cross" in r.reason[0]


@pytest.mark.parametrize("solver", ["native", "cvxpy", "qpsolvers:clarabel"])
def test_singular_parallel_cables(solver):
    """Four point-robot cables from two coincident anchor pairs: W_u has rank 2 < 3."""
    robot = coincident_point_robot()
    r = distribute(robot, [[0, 0, 5], [0, 1, 5]], solver=solver)
    assert r.status[0] == SINGULAR  # the four cables lie in one vertical plane
    assert r.status[1] == SINGULAR  # two pairs of identical columns span a plane only


def test_singular_square_robot(robocrane):
    flat = robocrane.with_changes(attachments=np.zeros((6, 3)))  # every cable at O_B: no moment
    r = distribute(flat, [[0, 0, 2]], solver="native")
    assert r.status[0] == SINGULAR


# ------------------------------------------------------------------ error paths
def test_errors(suspended):
    pose = [[0, 0, 10]]
    with pytest.raises(DistributionError, match="unknown backend 'gurobi'"):
        distribute(suspended, pose, solver="gurobi")
    with pytest.raises(DistributionError, match="unknown 'min-tension'"):
        distribute(suspended, pose, objective="min-tension")
    with pytest.raises(DistributionError, match="MOSEK is not installed"):
        distribute(suspended, pose, solver="cvxpy:mosek")
    with pytest.raises(DistributionError, match="'qpsolvers:nosuchsolver': not installed"):
        distribute(suspended, pose, solver="qpsolvers:nosuchsolver")
    with pytest.raises(DistributionError, match="needs a solver name"):
        distribute(suspended, pose, solver="qpsolvers")
    with pytest.raises(DistributionError, match="strictly convex"):
        distribute(suspended, pose, objective="min-sum", solver="qpsolvers:quadprog")
    with pytest.raises(DistributionError, match="use solver='cvxpy'"):
        distribute(suspended, pose, objective="min-max", solver="native")
    with pytest.raises(DistributionError, match="takes the options 'native:specialize'.*got 'native:fast'"):
        distribute(suspended, pose, solver="native:fast")
    with pytest.raises(ws.PoseError, match="wrench: expected shape"):
        distribute(suspended, pose, wrench=[1.0, 2.0])
    with pytest.raises(DistributionError, match=r"external: expected shape \(6,\) or \(1, 6\)"):
        distribute(suspended, pose, external=np.zeros((2, 6)))
    with pytest.raises(DistributionError, match="weights"):
        distribute(suspended, pose, weights=np.ones(3))
    with pytest.raises(DistributionError, match="A_eq and b_eq go together"):
        distribute(suspended, pose, A_eq=np.ones((1, 8)), solver="cvxpy")
    with pytest.raises(DistributionError, match=r"G: expected a finite matrix \(k, 8\)"):
        distribute(suspended, pose, G=np.ones((1, 5)), h=[1.0], solver="cvxpy")
    # a robot file cannot have fewer cables than DOF; a robot built in code can
    few = dataclasses.replace(suspended, anchors=suspended.anchors[:5], attachments=suspended.attachments[:5],
                              linear_density=suspended.linear_density[:5],
                              axial_stiffness=suspended.axial_stiffness[:5], tension_min=suspended.tension_min[:5],
                              tension_max=suspended.tension_max[:5], cable_names=suspended.cable_names[:5])
    with pytest.raises(DistributionError, match="at least as many cables"):
        distribute(few, pose)


def test_cvxpy_problem_is_dpp_and_built_once(suspended, workspace_poses):
    from wrenchset.distribution.backends import cvxpy_backend

    problem = distribution_problem(suspended, workspace_poses[:3], objective="min-norm")
    backend = cvxpy_backend.pose_backend(suspended, "min-norm", 0, 0, None)
    assert backend.problem.is_dpp()
    assert cvxpy_backend.pose_backend(suspended, "min-norm", 0, 0, "clarabel") is backend
    backend.solve(problem.program(0))
    compiled = backend.problem._cache.param_prog
    assert compiled is not None
    backend.solve(problem.program(1))
    assert backend.problem._cache.param_prog is compiled  # a new pose only sets parameters


def test_backend_registry():
    backends = load_backends()
    assert {"native", "cvxpy", "qpsolvers"} <= set(backends)


def test_native_options_give_the_same_result(suspended, workspace_poses, monkeypatch):
    from wrenchset.distribution import native

    monkeypatch.setattr(native, "SPECIALIZE_BATCH", 1)  # the default takes the kernel compiled for m here
    default = distribute(suspended, workspace_poses, payload=150)
    for option in ("specialize", "generic"):
        other = distribute(suspended, workspace_poses, payload=150, solver=f"native:{option}")
        assert (default.solver, other.solver) == ("native", f"native:{option}")
        for name in ("status", "tau_x", "tau_z", "tension_max", "length", "unstrained_length", "active", "residual"):
            np.testing.assert_array_equal(getattr(default, name), getattr(other, name), err_msg=name)
