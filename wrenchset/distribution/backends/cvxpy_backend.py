"""``solver="cvxpy[:SOLVER]"``: the distribution as a DPP cvxpy problem.

The problem of a pose is built once per structure (cables, DOF, number of
user constraints, objective) with :class:`cvxpy.Parameter` for every
pose-dependent number, so that it is DPP (disciplined parametrised
programming): a new pose only sets parameter values and cvxpy does not
re-canonicalise (:meth:`CvxpyBackend.prepare` gives the one-pose solve of
:class:`~wrenchset.distribution.planner.TensionSolver` on its pose buffers).
Clarabel is the default solver; any installed cvxpy solver
that handles the problem class (QP for min-norm, LP otherwise) can be named.
"""

from __future__ import annotations

from functools import lru_cache

import cvxpy as cp
import numpy as np

from ..._optional import require
from ...exceptions import DistributionError, MissingSolverError
from ...tolerances import tol
from ..objectives import PoseProgram
from ..solution import DistributionStatus
from . import register_backend
from .per_pose import solve_each_pose

__all__ = ["CvxpyBackend", "DEFAULT_SOLVER"]

DEFAULT_SOLVER = "CLARABEL"
#: cvxpy solvers of the [solvers] extra -> the module that provides them.
EXTRA_SOLVERS = {"DAQP": "daqp", "HIGHS": "highspy"}


def _accuracy_options(solver: str) -> dict:
    """Tight tolerances for the solvers whose defaults are loose (forces are scaled to order one)."""
    eps = tol.solver_accuracy
    return {
        "CLARABEL": {"tol_gap_abs": eps, "tol_gap_rel": eps, "tol_feas": eps},
        "OSQP": {"eps_abs": eps, "eps_rel": eps, "max_iter": 200000},
        "ECOS": {"abstol": eps, "reltol": eps, "feastol": eps},
        "SCS": {"eps_abs": eps, "eps_rel": eps},
        "PIQP": {"eps_abs": eps, "eps_rel": eps},
        "PROXQP": {"eps_abs": eps, "eps_rel": 0.0},
    }.get(solver, {})


class CvxpyBackend:
    """One DPP cvxpy problem for distributions of a given structure.

    Parameters
    ----------
    m, n : int
        Cables and DOF.
    n_eq, n_ineq : int
        Number of user equalities and inequalities.
    objective : str
    solver : str
        A cvxpy solver name (``cvxpy.installed_solvers()``).
    """

    #: the solution used last, the next pose's warm start
    last: np.ndarray | None = None

    def __init__(self, m: int, n: int, n_eq: int, n_ineq: int, objective: str, solver: str = DEFAULT_SOLVER):
        self.name = f"cvxpy:{solver}"
        self.solver = solver
        self.options = _accuracy_options(solver)
        u = cp.Variable(m, name="u")
        self.W = cp.Parameter((n, m), name="W")
        self.b = cp.Parameter(n, name="b")
        self.lo = cp.Parameter(m, name="lo")
        self.hi = cp.Parameter(m, name="hi")
        cons = [self.W @ u == self.b, u >= self.lo, u <= self.hi]
        self.sqrt_p = self.q = self.A = self.beq = self.G = self.h = None
        if objective == "min-max":
            r = cp.Variable(name="r")
            cons.append(u <= self.hi * r)
            cost = r
        else:
            self.q = cp.Parameter(m, name="q")
            cost = self.q @ u
            if objective == "min-norm":
                self.sqrt_p = cp.Parameter(m, nonneg=True, name="sqrt_p")
                cost = 0.5 * cp.sum_squares(cp.multiply(self.sqrt_p, u)) + cost
        if n_eq:
            self.A = cp.Parameter((n_eq, m), name="A")
            self.beq = cp.Parameter(n_eq, name="beq")
            cons.append(self.A @ u == self.beq)
        if n_ineq:
            self.G = cp.Parameter((n_ineq, m), name="G")
            self.h = cp.Parameter(n_ineq, name="h")
            cons.append(self.G @ u <= self.h)
        self.u = u
        self.problem = cp.Problem(cp.Minimize(cost), cons)
        assert self.problem.is_dpp(), "the distribution problem must be DPP"

    def solve(self, program: PoseProgram, initvals=None):
        """(status, u, iterations, message) of one pose."""
        self.W.value = program.W
        self.b.value = program.b
        self.lo.value = program.lo
        self.hi.value = program.hi
        if self.q is not None:
            self.q.value = program.q
        if self.sqrt_p is not None:
            self.sqrt_p.value = np.sqrt(program.P)
        if self.A is not None and self.beq is not None:
            self.A.value = program.A
            self.beq.value = program.beq
        if self.G is not None and self.h is not None:
            self.G.value = program.G
            self.h.value = program.h
        if initvals is not None:
            self.u.value = initvals
        try:
            self.problem.solve(solver=self.solver, warm_start=True, **self.options)
        except Exception as exc:  # cvxpy's SolverError, or a solver's own: it must not stop the batch
            return DistributionStatus.SOLVER_ERROR, None, -1, f"{self.name}: {type(exc).__name__}: {exc}"
        st = self.problem.status
        its = self.problem.solver_stats.num_iters if self.problem.solver_stats else None
        its = -1 if its is None else int(its)
        if st == cp.OPTIMAL:
            u = None if self.u.value is None else np.array(self.u.value, dtype=float)
            if u is not None and np.isfinite(u).all():
                return DistributionStatus.OPTIMAL, u, its, ""
            return DistributionStatus.SOLVER_ERROR, None, its, f"{self.name}: optimal without a finite solution"
        if st in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
            return DistributionStatus.INFEASIBLE, None, its, ""
        return DistributionStatus.SOLVER_ERROR, None, its, f"{self.name}: {st}"

    def prepare(self, data):
        """The one-pose solve on the program of ``data`` (a :class:`~wrenchset.distribution.pose_data.PoseData`).

        Returns ``solve(initvals) -> (status, u, iterations, message)``: the
        parameters take the values of the program that
        :meth:`~wrenchset.distribution.pose_data.PoseData.build` wrote last,
        and the problem, canonicalised once, is solved again.
        """
        program = data.program
        return lambda initvals=None: self.solve(program, initvals)


def solver_name(option: str | None) -> str:
    """The cvxpy solver of ``option``, or a DistributionError if it is not installed."""
    name = DEFAULT_SOLVER if option is None else option.upper()
    if name in EXTRA_SOLVERS:
        require(EXTRA_SOLVERS[name], "solvers", f"solver 'cvxpy:{option}'", MissingSolverError)
    installed = cp.installed_solvers()
    if name not in installed:
        raise DistributionError(f"solver 'cvxpy:{option}': cvxpy solver {name} is not installed; installed: "
                                f"{', '.join(installed)} (or pip install the solver's package)")
    return name


@lru_cache(maxsize=32)
def cvxpy_backend(m: int, n: int, n_eq: int, n_ineq: int, objective: str, solver: str) -> CvxpyBackend:
    """The backend of one structure, built once and reused."""
    return CvxpyBackend(m, n, n_eq, n_ineq, objective, solver)


def pose_backend(robot, objective: str, n_eq: int, n_ineq: int, option: str | None) -> CvxpyBackend:
    """The one-pose solver of a problem structure (built once, cached)."""
    return cvxpy_backend(robot.m, robot.n, n_eq, n_ineq, objective, solver_name(option))


def solve(problem, option: str | None):
    """All poses of ``problem`` with cvxpy."""
    backend = pose_backend(problem.robot, problem.objective, problem.A_eq.shape[0], problem.G.shape[0], option)
    return solve_each_pose(problem, backend, backend.name)


register_backend("cvxpy", solve, pose_backend)
