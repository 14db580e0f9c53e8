"""``solver="qpsolvers:SOLVER"``: the distribution through any installed qpsolvers backend.

Each pose is passed as a :class:`qpsolvers.Problem` (sparse matrices for the
solvers that take them, dense for the others), warm-started from the previous
pose's solution for the solvers that use an initial guess.  When a solver
finds no solution, a linear feasibility check (HiGHS through
:func:`scipy.optimize.linprog`) tells an infeasible pose from a solver
failure.

For one pose at a time (:class:`~wrenchset.distribution.planner.TensionSolver`),
:meth:`QpsolversBackend.prepare` allocates the solver's matrices once and
refreshes them in place from :class:`~wrenchset.distribution.pose_data.PoseData`
at every pose.  DAQP is then called directly, ``daqp.solve`` with the very
arrays qpsolvers would build for it (the same problem, the same call), since
qpsolvers' own per-call set-up costs about twice DAQP's solve of these small
problems.
"""

from __future__ import annotations

import math
from collections.abc import Callable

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

_OPTIMAL = int(DistributionStatus.OPTIMAL)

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

    #: the solution used last, the next pose's warm start
    last: np.ndarray | None = None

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
        if self.sparse:
            P, A = sp.csc_matrix(P), sp.csc_matrix(A)
        if G.shape[0] == 0:
            return P, q, None, None, A, b, lb, ub
        return P, q, sp.csc_matrix(G) if self.sparse else G, h, A, b, lb, ub

    def solve(self, program: PoseProgram, initvals=None):
        """(status, u, iterations, message) of one pose."""
        problem = qpsolvers.Problem(*self._matrices(program))
        try:
            solution = qpsolvers.solve_problem(problem, solver=self.solver,
                                               initvals=initvals if self.warm else None, **self.options)
        except Exception as exc:  # a solver's own error must not stop the batch
            return DistributionStatus.SOLVER_ERROR, None, -1, f"{self.name}: {type(exc).__name__}: {exc}"
        found = solution.found and solution.x is not None
        return _verdict(self, program, np.asarray(solution.x, dtype=float) if found else None)

    def prepare(self, data) -> Callable[[np.ndarray | None], tuple]:
        """The one-pose solve on the program of ``data`` (a :class:`~wrenchset.distribution.pose_data.PoseData`).

        Returns ``solve(initvals) -> (status, u, iterations, message)``,
        which reads the program :meth:`~wrenchset.distribution.pose_data.PoseData.build`
        wrote last, in matrices allocated here.
        """
        if self.solver == "daqp":
            return _DaqpPose(self, data).solve
        return _QpsolversPose(self, data).solve


class _QpsolversPose:
    """``qpsolvers.solve_problem`` on matrices allocated once, refreshed from the pose's program."""

    def __init__(self, backend: QpsolversBackend, data):
        self.backend = backend
        self.program = program = data.program
        m, n = program.m, program.W.shape[0]
        self.min_max = backend.objective == "min-max"
        if self.min_max:
            # variables (u, r): u_i <= r hi_i as G (u, r) <= 0, as QpsolversBackend._matrices builds it
            self.P = np.zeros((m + 1, m + 1))
            self.q = np.zeros(m + 1)
            self.q[m] = 1.0
            self.A = np.zeros((n, m + 1))
            self.G: np.ndarray | None = np.hstack([np.eye(m), np.zeros((m, 1))])
            self.h: np.ndarray | None = np.zeros(m)
            self.lb = np.zeros(m + 1)
            self.ub = np.ones(m + 1)
        else:
            self.P, self.q, self.A, self.G, self.h = data.hessian, program.q, program.W, None, None
            self.lb, self.ub = program.lo, program.hi

    def _refresh(self) -> None:
        pr = self.program
        m = pr.m
        if self.min_max and self.G is not None:  # G is the min-max one's (u_i <= r hi_i)
            self.A[:, :m] = pr.W
            self.G[:, m] = -pr.hi
            self.lb[:m] = pr.lo
            self.ub[:m] = pr.hi

    def solve(self, initvals=None):
        self._refresh()
        backend = self.backend
        # copies: the pose's buffers must come back intact from any solver, whatever it does with its inputs
        convert = sp.csc_matrix if backend.sparse else np.array  # as QpsolversBackend._matrices passes them
        G = None if self.G is None else convert(self.G)
        h = None if self.h is None else self.h.copy()
        problem = qpsolvers.Problem(convert(self.P), self.q.copy(), G, h, convert(self.A), self.program.b.copy(),
                                    self.lb.copy(), self.ub.copy())
        try:
            solution = qpsolvers.solve_problem(problem, solver=backend.solver,
                                               initvals=initvals if backend.warm else None, **backend.options)
        except Exception as exc:  # a solver's own error is the pose's status, as in the batch
            return DistributionStatus.SOLVER_ERROR, None, -1, f"{backend.name}: {type(exc).__name__}: {exc}"
        found = solution.found and solution.x is not None
        return _verdict(backend, self.program, np.asarray(solution.x, dtype=float) if found else None)


class _DaqpPose:
    """``daqp.solve`` on the arrays qpsolvers' DAQP interface would pass, allocated once.

    qpsolvers gives DAQP the box bounds first, then the inequalities G, then
    the equalities (sense 5): bounds [lb, h, b] above and [lb, -1e30, -1e30]
    below, rows [G; A].  For min-norm and min-sum these are views of the
    pose's buffers and nothing is copied.
    """

    def __init__(self, backend: QpsolversBackend, data):
        import daqp

        self._solve = daqp.solve
        self.backend = backend
        self.program = program = data.program
        m, n = program.m, program.W.shape[0]
        self.min_max = backend.objective == "min-max"
        if self.min_max:
            k = m + 1
            self.H = np.zeros((k, k))
            self.f = np.zeros(k)
            self.f[m] = 1.0
            self.A = np.zeros((m + n, k))
            self.A[:m, :m] = np.eye(m)
            self.upper = np.zeros(k + m + n)
            self.upper[m] = 1.0  # r <= 1 is implied by u <= hi
            self.lower = np.full(k + m + n, -1e30)
            self.lower[m] = 0.0
            count = k + m + n
        else:
            self.H, self.f, self.A, self.upper, self.lower = data.hessian, program.q, program.W, data.upper, data.lower
            count = m + n
        self.sense = np.zeros(count, dtype=np.intc)
        self.sense[count - n:] = 5

    def solve(self, initvals=None):
        pr = self.program
        if self.min_max:
            m = pr.m
            self.A[:m, m] = -pr.hi
            self.A[m:, :m] = pr.W
            self.upper[:m] = pr.hi
            self.upper[2 * m + 1:] = pr.b
            self.lower[:m] = pr.lo
        try:
            x, _, exitflag, _ = self._solve(self.H, self.f, self.A, self.upper, self.lower, self.sense)
        except Exception as exc:  # a solver's own error is the pose's status, as in the batch
            return DistributionStatus.SOLVER_ERROR, None, -1, f"{self.backend.name}: {type(exc).__name__}: {exc}"
        return _verdict(self.backend, pr, x if exitflag > 0 else None)


def _verdict(backend: QpsolversBackend, program: PoseProgram, x: np.ndarray | None):
    """(status, u, iterations, message) from the solver's answer ``x`` (None: no solution).

    A finite answer is optimal; otherwise an LP feasibility check tells an
    infeasible pose from a solver failure.
    """
    # the sum is NaN or infinite with any entry (short of an overflow, far beyond a solution's forces of
    # order one), and a third of the cost of isfinite(x).all(): this is on the one-pose path
    if x is not None and math.isfinite(x.sum()):
        return _OPTIMAL, x, -1, ""
    if not _feasible(program):
        return DistributionStatus.INFEASIBLE, None, -1, ""
    return DistributionStatus.SOLVER_ERROR, None, -1, f"{backend.name}: no solution found"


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
