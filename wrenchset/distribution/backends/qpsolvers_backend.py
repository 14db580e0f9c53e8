"""``solver="qpsolvers:SOLVER"``: the distribution through any installed qpsolvers backend.

Each pose is passed as a :class:`qpsolvers.Problem` (sparse matrices for the
solvers that take them, dense for the others), warm-started from the previous
pose's solution for the solvers that use an initial guess.  When a solver
finds no solution, a linear feasibility check (HiGHS through
:func:`scipy.optimize.linprog`) tells an infeasible pose from a solver
failure.
"""

from __future__ import annotations

import numpy as np
import qpsolvers
import scipy.sparse as sp
from scipy.optimize import linprog

from ..._optional import require
from ...exceptions import DistributionError, MissingSolverError
from ...tolerances import tol
from ..objectives import PoseProgram
from ..solution import DistributionStatus
from . import register_backend
from .per_pose import solve_each_pose

__all__ = ["QpsolversBackend"]

#: solvers that take sparse matrices (dense input would be converted, with a warning, on every call).
_SPARSE = {"clarabel", "highs", "osqp", "qpalm", "qtqp", "scs", "gurobi", "mosek", "kvxopt"}
#: solvers that use ``initvals``.
_WARM = {"osqp", "proxqp", "qpalm"}
#: solvers that need a positive-definite Hessian (no LP, no vertical cable in min-norm).
_STRICTLY_CONVEX = {"quadprog", "ecos"}
#: solvers of the [solvers] extra -> the module that provides them.
EXTRA_SOLVERS = {"daqp": "daqp", "quadprog": "quadprog", "highs": "highspy"}


def _accuracy_options(solver: str) -> dict:
    eps = tol.solver_accuracy
    return {
        "clarabel": {"tol_gap_abs": eps, "tol_gap_rel": eps, "tol_feas": eps},
        "osqp": {"eps_abs": eps, "eps_rel": eps, "max_iter": 200000},
        "proxqp": {"eps_abs": eps, "eps_rel": 0.0},
        "piqp": {"eps_abs": eps, "eps_rel": eps},
        "qpalm": {"eps_abs": eps, "eps_rel": eps},
        "scs": {"eps_abs": eps, "eps_rel": eps},
    }.get(solver, {})


class QpsolversBackend:
    """Distributions of one objective through the qpsolvers solver ``solver``."""

    def __init__(self, objective: str, solver: str):
        if solver in EXTRA_SOLVERS:
            require(EXTRA_SOLVERS[solver], "solvers", f"solver 'qpsolvers:{solver}'", MissingSolverError)
        if solver not in qpsolvers.available_solvers:
            raise DistributionError(f"solver 'qpsolvers:{solver}': not installed; installed qpsolvers backends: "
                                    f"{', '.join(qpsolvers.available_solvers)} (pip install the solver's package)")
        if solver in _STRICTLY_CONVEX and objective != "min-norm":
            raise DistributionError(f"solver 'qpsolvers:{solver}' needs a strictly convex objective and "
                                    f"{objective!r} is linear: use min-norm, or another solver such as "
                                    "qpsolvers:highs or qpsolvers:clarabel")
        self.name = f"qpsolvers:{solver}"
        self.solver = solver
        self.objective = objective
        self.options = _accuracy_options(solver)
        self.sparse = solver in _SPARSE
        self.warm = solver in _WARM

    def _matrices(self, program: PoseProgram):
        """(P, q, G, h, A, b, lb, ub) of the QP (variables (u, r) for min-max)."""
        m = program.m
        A = np.vstack([program.W, program.A])
        b = np.concatenate([program.b, program.beq])
        G, h = program.G, program.h
        if self.objective == "min-max":
            A = np.hstack([A, np.zeros((A.shape[0], 1))])
            G = np.block([[G, np.zeros((G.shape[0], 1))], [np.eye(m), -program.hi[:, None]]])
            h = np.concatenate([h, np.zeros(m)])
            P = np.zeros((m + 1, m + 1))
            q = np.zeros(m + 1)
            q[m] = 1.0
            lb = np.append(program.lo, 0.0)
            ub = np.append(program.hi, 1.0)  # r <= 1 is implied by u <= hi
        else:
            P, q, lb, ub = np.diag(program.P), program.q, program.lo, program.hi
        if G.shape[0] == 0:
            G = h = None
        if self.sparse:
            P, A = sp.csc_matrix(P), sp.csc_matrix(A)
            G = None if G is None else sp.csc_matrix(G)
        return P, q, G, h, A, b, lb, ub

    def solve(self, program: PoseProgram, initvals=None):
        """(status, u, iterations, message) of one pose."""
        problem = qpsolvers.Problem(*self._matrices(program))
        try:
            solution = qpsolvers.solve_problem(problem, solver=self.solver,
                                               initvals=initvals if self.warm else None, **self.options)
        except Exception as exc:  # a solver's own error must not stop the batch
            return DistributionStatus.SOLVER_ERROR, None, -1, f"{self.name}: {type(exc).__name__}: {exc}"
        if solution.found and solution.x is not None and np.all(np.isfinite(solution.x)):
            return DistributionStatus.OPTIMAL, np.asarray(solution.x, dtype=float), -1, ""
        if not _feasible(program):
            return DistributionStatus.INFEASIBLE, None, -1, ""
        return DistributionStatus.SOLVER_ERROR, None, -1, f"{self.name}: no solution found"


def _feasible(program: PoseProgram) -> bool:
    """Whether some u satisfies the constraints of the pose (an LP feasibility check)."""
    A = np.vstack([program.W, program.A])
    b = np.concatenate([program.b, program.beq])
    res = linprog(np.zeros(program.m), A_ub=program.G if program.G.shape[0] else None,
                  b_ub=program.h if program.G.shape[0] else None, A_eq=A, b_eq=b,
                  bounds=np.column_stack([program.lo, program.hi]), method="highs")
    return res.status == 0


def pose_backend(robot, objective: str, n_eq: int, n_ineq: int, option: str | None) -> QpsolversBackend:
    """The one-pose solver of ``qpsolvers:option``."""
    if not option:
        raise DistributionError("solver 'qpsolvers' needs a solver name, e.g. 'qpsolvers:daqp'; installed: "
                                f"{', '.join(qpsolvers.available_solvers)}")
    return QpsolversBackend(objective, option.lower())


def solve(problem, option: str | None):
    """All poses of ``problem`` with qpsolvers."""
    backend = pose_backend(problem.robot, problem.objective, problem.A_eq.shape[0], problem.G.shape[0], option)
    return solve_each_pose(problem, backend, backend.name)


register_backend("qpsolvers", solve, pose_backend)
