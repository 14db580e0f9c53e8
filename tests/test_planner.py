"""The planning API (TensionSolver) and the example of docs/distribution.md."""

from __future__ import annotations

import os
import re

import numpy as np
import pytest

import wrenchset as ws
from conftest import ROOT
from reference import coincident_point_robot
from wrenchset.distribution import DistributionStatus, TensionSolver, distribute, distribution_problem
from wrenchset.exceptions import DistributionError, PoseError

OPTIMAL, INFEASIBLE = DistributionStatus.OPTIMAL, DistributionStatus.INFEASIBLE


PATH = np.column_stack([np.linspace(-8, 8, 9), np.linspace(-4, 4, 9), np.linspace(6, 16, 9)])


def test_native_solve_matches_the_batch(suspended):
    solver = TensionSolver(suspended, payload=150)
    batch = distribute(suspended, PATH, payload=150)
    for p, xyz in enumerate(PATH):
        assert solver.solve(np.r_[xyz, 0.0, 0.0, 0.0]) == DistributionStatus.OPTIMAL
        np.testing.assert_allclose(solver.tau_x, batch.tau_x[p], rtol=1e-12)
        np.testing.assert_array_equal(solver.active, batch.active[p])
    # a 3-vector pose, a wrench and a new payload
    wrench = [100.0, -50.0, 0.0, 0.0, 20.0, 0.0]
    assert solver.solve(PATH[0], wrench=wrench, payload=300) == 0
    one = distribute(suspended, PATH[:1], payload=300, wrench=wrench)
    np.testing.assert_allclose(solver.tau_x, one.tau_x[0], rtol=1e-12)
    assert solver.reason == "" and solver.residual < 1e-12
    assert solver.solve([60.0, 0.0, 10.0]) == DistributionStatus.INFEASIBLE
    assert solver.status == DistributionStatus.INFEASIBLE and np.isnan(solver.tau_x).all()
    assert solver.reason == distribute(suspended, [[60.0, 0.0, 10.0]]).reason[0]


@pytest.mark.parametrize("name", ["cvxpy", "qpsolvers:osqp", "qpsolvers:daqp"])
def test_per_pose_backends_along_a_trajectory(suspended, name):
    native = TensionSolver(suspended, payload=150).solve_trajectory(PATH)
    solver = TensionSolver(suspended, solver=name, payload=150)
    along = solver.solve_trajectory(PATH)  # warm-started pose to pose
    assert along.optimal.all() and along.solver.startswith(name.split(":")[0])
    scale = np.abs(native.tau_x).max(axis=1, keepdims=True)
    assert np.all(np.abs(along.tau_x - native.tau_x) / scale < 1e-6)
    assert solver.solve(np.r_[PATH[3], 0, 0, 0]) == 0
    assert np.abs(solver.tau_x - native.tau_x[3]).max() < 1e-6 * scale[3, 0]


def test_min_max_planning_with_cvxpy(suspended):
    solver = TensionSolver(suspended, objective="min-max", solver="cvxpy")
    result = solver.solve_trajectory(PATH[:3])
    assert result.optimal.all() and result.objective == "min-max"


def test_planner_errors(suspended):
    with pytest.raises(DistributionError, match="unknown backend"):
        TensionSolver(suspended, solver="fast")
    with pytest.raises(DistributionError, match="use solver='cvxpy'"):
        TensionSolver(suspended, objective="min-max")
    with pytest.raises(DistributionError, match="unknown"):
        TensionSolver(suspended, objective="least")
    solver = TensionSolver(suspended)
    with pytest.raises(ws.WrenchsetError, match="pose"):
        solver.solve([1.0, 2.0])
    with pytest.raises(ws.WrenchsetError, match="wrench"):
        solver.solve([0.0, 0.0, 10.0], wrench=[1.0, 2.0])
    with pytest.raises(DistributionError, match="payload"):
        solver.solve([0.0, 0.0, 10.0], payload=-1.0)
    cv = TensionSolver(suspended, solver="cvxpy")
    with pytest.raises(DistributionError, match="pose"):
        cv.solve([1.0, 2.0])


def test_documented_example_runs(capsys):
    text = (ROOT / "docs" / "distribution.md").read_text()
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        exec(compile(code, "docs/distribution.md", "exec"), {})
    finally:
        os.chdir(cwd)
    out = capsys.readouterr().out.splitlines()
    assert "wrench outside the available set" in out[0]
    assert out[-3:] == ["True", "True", "True"]


# ------------------------------------------------------------------ the one-pose path of the per-pose backends
def _poses(robot: ws.Robot, count: int, seed: int = 3):
    """(count, 3) positions and orientations in the workspace, with one pose outside the anchors (infeasible
    wrench) and one with cable 0's attachment on its anchor (empty bounds).
    """
    rng = np.random.default_rng(seed)
    lo, hi = robot.workspace.bounds
    position = rng.uniform(lo, hi, (count, 3))
    rpy = rng.uniform(-0.05, 0.05, (count, 3))
    if robot.motion == "planar":
        rpy[:, [0, 2]] = 0.0
    position[4] = [4.0 * hi[0], 0.0, hi[2]]
    position[7], rpy[7] = robot.anchors[0] - robot.attachments[0], 0.0
    return position, rpy


def _objective_value(objective: str, chord_force: np.ndarray, tau_x: np.ndarray, t_max: np.ndarray) -> float:
    """What the objective ranks by: the LPs may have several optima, min-norm has one."""
    if objective == "min-sum":
        return float(tau_x.sum())
    return float((chord_force / t_max).max())


@pytest.mark.filterwarnings("ignore:OSQP exited with status")
@pytest.mark.parametrize("config", ["suspended", "planar"])
@pytest.mark.parametrize("name", ["qpsolvers:daqp", "qpsolvers:osqp", "cvxpy"])
@pytest.mark.parametrize("objective", ["min-norm", "min-sum", "min-max"])
def test_one_pose_solve_matches_the_batch(request, config, name, objective):
    """The one-pose program is the batch's: the same statuses and reasons, the same solutions to the solvers'
    tolerance (the min-norm optimum is unique; the LPs are compared by their objective's value).
    """
    robot = request.getfixturevalue(config)
    position, rpy = _poses(robot, 30)
    batch = distribute(robot, position, rpy, objective=objective, solver=name)
    assert (batch.status == OPTIMAL).sum() >= 24 and batch.status[4] == INFEASIBLE and batch.status[7] == INFEASIBLE
    problem = distribution_problem(robot, position, rpy)
    with np.errstate(invalid="ignore"):  # the zero chord of pose 7
        t_max, cos_beta = problem.bounds.t_hi, problem.geometry.cos_beta
    rtol = 1e-10 if name == "qpsolvers:daqp" and objective == "min-norm" else 1e-6
    solver = TensionSolver(robot, objective, name)
    for p, (xyz, angles) in enumerate(zip(position, rpy, strict=True)):
        status = solver.solve(np.r_[xyz, angles])
        assert status == batch.status[p] and solver.status == status, p
        assert solver.reason == batch.reason[p]
        if status != OPTIMAL:
            assert np.isnan(solver.tau_x).all() and np.isnan(solver.chord_force).all()
            assert (solver.active == 0).all() and np.isnan(solver.residual)
            continue
        assert solver.residual < 1e-8
        np.testing.assert_allclose(solver.tau_x, solver.chord_force * cos_beta[p], rtol=1e-14)
        scale = np.abs(batch.tau_x[p]).max()
        if objective == "min-norm":
            assert np.abs(solver.tau_x - batch.tau_x[p]).max() <= rtol * scale
            if name == "qpsolvers:daqp":
                np.testing.assert_array_equal(solver.active, batch.active[p])
        else:
            ours = _objective_value(objective, solver.chord_force, solver.tau_x, t_max[p])
            theirs = _objective_value(objective, batch.chord_force[p], batch.tau_x[p], t_max[p])
            assert abs(ours - theirs) <= rtol * max(abs(theirs), 1.0)


@pytest.mark.parametrize("name", ["qpsolvers:daqp", "cvxpy"])
def test_one_pose_wrench_payload_and_centre_of_mass(suspended, name):
    """f_e is built in the compiled call: gravity at an offset centre of mass, an applied wrench, a new payload."""
    robot = suspended.with_changes(center_of_mass=np.array([0.15, -0.1, -0.3]))
    position, rpy = _poses(robot, 10, seed=5)
    wrench = np.array([150.0, -80.0, 40.0, 30.0, -20.0, 10.0])
    solver = TensionSolver(robot, "min-norm", name, payload=120.0)
    rtol = 1e-10 if name == "qpsolvers:daqp" else 1e-6
    for kwargs in ({"payload": 120.0}, {"payload": 120.0, "wrench": wrench}, {"payload": 420.0, "wrench": wrench},
                   {"payload": 420.0}):
        batch = distribute(robot, position, rpy, solver=name, **kwargs)
        for p in (0, 1, 2, 3):
            assert solver.solve(np.r_[position[p], rpy[p]], **kwargs) == batch.status[p] == OPTIMAL
            assert np.abs(solver.tau_x - batch.tau_x[p]).max() <= rtol * np.abs(batch.tau_x[p]).max()
    # a 3-vector pose is at zero orientation
    assert solver.solve(position[0]) == OPTIMAL
    np.testing.assert_allclose(solver.tau_x, distribute(robot, position[0], payload=420.0, solver=name).tau_x[0],
                               rtol=rtol * 10)


def test_one_pose_data_are_the_batch_data(suspended, planar):
    """The compiled one-pose kernel writes the arrays the numpy batch path builds, to rounding."""
    for robot in (suspended, planar):
        position, rpy = _poses(robot.with_changes(center_of_mass=np.array([0.1, 0.0, -0.2])), 10, seed=9)
        robot = robot.with_changes(center_of_mass=np.array([0.1, 0.0, -0.2]))
        for objective in ("min-norm", "min-sum", "min-max"):
            solver = TensionSolver(robot, objective, "qpsolvers:daqp", validity=0.5, payload=10.0,
                                   weights=np.linspace(1.0, 2.0, robot.m))
            problem = distribution_problem(robot, position, rpy, objective=objective, validity=0.5, payload=10.0,
                                           weights=np.linspace(1.0, 2.0, robot.m))
            data = solver._data
            with np.errstate(invalid="ignore", divide="ignore"):  # the zero chord of pose 7
                feasible = np.flatnonzero(problem.bounds.feasible)
                programs = {p: problem.program(p) for p in feasible}
            assert feasible.size >= 7
            for p in feasible:
                assert data.build(np.r_[position[p], rpy[p]]) == OPTIMAL
                ref = programs[p]
                assert data.program.scale == pytest.approx(ref.scale, rel=1e-14)
                for field in ("W", "b", "lo", "hi", "c", "P", "q"):
                    np.testing.assert_allclose(getattr(data.program, field), getattr(ref, field), rtol=1e-12,
                                               atol=1e-14, err_msg=field)
                np.testing.assert_allclose(data.external, problem.wrench[p], rtol=1e-14, atol=1e-12)
                np.testing.assert_allclose(data.hessian, np.diag(ref.P), rtol=1e-14)
                np.testing.assert_allclose(data.lower, np.r_[ref.lo, np.full(robot.n, -1e30)], rtol=1e-12)
                np.testing.assert_allclose(data.upper, np.r_[ref.hi, ref.b], rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("name", ["qpsolvers:daqp", "qpsolvers:osqp", "cvxpy"])
def test_one_pose_bad_input_raises_and_the_batch_gives_it_a_status(suspended, name):
    """A non-finite pose raises in the one-pose call (there are no other poses to spare) and gets
    status ``invalid`` in a batch; a non-finite wrench argument raises in both.
    """
    solver = TensionSolver(suspended, solver=name)
    for pose, wrench in (([0.0, np.nan, 10.0], None), ([0.0, 0.0, 10.0, 0.0, np.inf, 0.0], None),
                         ([0.0, 0.0, 10.0], [0.0, 0.0, np.nan, 0.0, 0.0, 0.0])):
        args = (suspended, np.reshape(pose, (1, -1))[:, :3], np.reshape(pose, (1, -1))[:, 3:] if len(pose) == 6
                else None)
        if wrench is None:
            batch = distribute(*args, solver=name)
            assert batch.status.tolist() == [DistributionStatus.INVALID]
            assert batch.reason[0] == "the pose has a non-finite value"
        else:
            with pytest.raises(PoseError, match="non-finite"):
                distribute(*args, wrench=wrench, solver=name)
        with pytest.raises(PoseError, match="non-finite"):
            solver.solve(pose, wrench=wrench)
    with pytest.raises(DistributionError, match="pose: expected 3 or 6 numbers"):
        solver.solve([0.0, 0.0, 10.0, 0.0])
    with pytest.raises(PoseError, match="wrench: expected 6 or 6 numbers"):
        solver.solve([0.0, 0.0, 10.0], wrench=[1.0, 2.0])
    with pytest.raises(DistributionError, match="payload"):
        solver.solve([0.0, 0.0, 10.0], payload=np.nan)
    with pytest.raises(DistributionError, match="payload"):
        TensionSolver(suspended, solver=name, payload=-1.0)
    with pytest.raises(DistributionError, match="weights"):
        TensionSolver(suspended, solver=name, weights=np.zeros(suspended.m))
    # a bad call leaves the solver usable
    assert solver.solve([0.0, 0.0, 10.0]) == OPTIMAL


def test_one_pose_statuses_without_the_solver(suspended):
    """Empty bounds and a rank-deficient W_u are told without calling the solver, as in the batch."""
    solver = TensionSolver(suspended, solver="qpsolvers:daqp")

    def no_call(initvals=None):
        raise AssertionError("the solver was called")

    solver._solve_program = no_call
    assert solver.solve(np.r_[suspended.anchors[0] - suspended.attachments[0], 0, 0, 0]) == INFEASIBLE
    assert solver.reason == "cable 0: the attachment point is on the anchor (zero chord)"
    crossing = TensionSolver(suspended.with_changes(tension_min=np.full(suspended.m, 17995.0)), solver="cvxpy")
    crossing._solve_program = no_call
    assert crossing.solve([0.0, 0.0, 10.0]) == INFEASIBLE and "bounds cross" in crossing.reason
    robot = coincident_point_robot()
    for name in ("qpsolvers:daqp", "cvxpy"):
        point = TensionSolver(robot, solver=name)
        point._solve_program = no_call
        for pose in ([0, 0, 5], [0, 1, 5]):
            assert point.solve(pose) == DistributionStatus.SINGULAR
            assert point.reason == distribute(robot, [pose], solver=name).reason[0]


def test_one_pose_optimal_only_with_a_balancing_finite_solution(suspended, monkeypatch):
    solver = TensionSolver(suspended, solver="qpsolvers:daqp")
    pose = np.array([1.0, -2.0, 12.0, 0.0, 0.0, 0.0])
    assert solver.solve(pose) == OPTIMAL
    good = solver.chord_force.copy()
    prepared = solver._solve_program
    # the solver says optimal, but its answer does not balance the platform
    solver._solve_program = lambda initvals=None: (OPTIMAL, np.full(suspended.m, 0.3), -1, "")
    assert solver.solve(pose) == DistributionStatus.SOLVER_ERROR
    assert "does not balance" in solver.reason
    assert np.isnan(solver.tau_x).all() and np.isnan(solver.residual) and (solver.active == 0).all()
    # DAQP reports a solution that is not finite: as in the batch, a feasible pose is then a solver error
    solver._solve_program = prepared
    daqp_pose = prepared.__self__
    monkeypatch.setattr(daqp_pose, "_solve", lambda *a: (np.full(suspended.m, np.nan), 0.0, 1, {}))
    assert solver.solve(pose) == DistributionStatus.SOLVER_ERROR
    assert solver.reason == "qpsolvers:daqp: no solution found"
    monkeypatch.undo()
    assert solver.solve(pose) == OPTIMAL
    np.testing.assert_array_equal(solver.chord_force, good)


def test_batch_refuses_an_unbalanced_optimum(suspended):
    from wrenchset.distribution.backends.per_pose import solve_each_pose

    class Liar:
        name = "liar"

        def solve(self, program, initvals=None):
            return OPTIMAL, np.full(program.m, 0.3), -1, ""

    problem = distribution_problem(suspended, [[0.0, 0.0, 10.0], suspended.anchors[0] - suspended.attachments[0]])
    with np.errstate(invalid="ignore", divide="ignore"):  # the zero chord
        result = solve_each_pose(problem, Liar(), "liar")
    assert result.status.tolist() == [DistributionStatus.SOLVER_ERROR, INFEASIBLE]
    assert "does not balance" in result.reason[0] and np.isnan(result.tau_x[0]).all()
