"""The planning API (TensionSolver) and the example of docs/distribution.md."""

from __future__ import annotations

import os
import re

import numpy as np
import pytest

import wrenchset as ws
from conftest import CONFIGS, ROOT
from wrenchset.distribution import DistributionStatus, TensionSolver, distribute
from wrenchset.exceptions import DistributionError


@pytest.fixture(scope="module")
def suspended() -> ws.Robot:
    return ws.load_robot(CONFIGS / "suspended_8x6.yaml")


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
    assert solver.solve([60.0, 0.0, 10.0]) == DistributionStatus.INFEASIBLE
    assert solver.status == DistributionStatus.INFEASIBLE and np.isnan(solver.tau_x).all()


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
