"""Solving a tension-distribution problem: the entry points :func:`distribute` and
:func:`solve_problem`, the non-finite guard :func:`solve_valid` and the square case (m = n).

They live apart from the package's ``__init__`` so that :mod:`~wrenchset.distribution.planner`
imports them from here, without an import cycle through the package.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np

from ..tolerances import tol
from .backends import get_backend

if TYPE_CHECKING:
    from .problem import DistributionProblem
    from .solution import DistributionResult

__all__ = ["distribute", "solve_problem", "solve_valid"]


def solve_problem(problem: DistributionProblem, solver: str = "native", check: str | None = None) -> DistributionResult:
    """Solve a :class:`DistributionProblem` with a backend.

    With as many cables as DOF and no user constraints the distribution is
    unique: Eq 26 is solved directly and checked against the bounds,
    whatever the objective and solver (whose name is still validated).

    Parameters
    ----------
    problem
    solver : str
        ``"native"``, ``"cvxpy[:SOLVER]"`` or ``"qpsolvers:SOLVER"``.
    check : {"elastic-catenary", "catenary"}, optional
        Also check the distribution with that model (``result.check``).

    Every backend's result is finished the same way: a pose or external
    wrench with a non-finite value is not solved and gets status
    ``invalid`` (:func:`solve_valid`); an optimal pose with a cable at the
    sag limit of the model as its lower bound gets ``sag-limit`` (the native
    kernel tells it, the other backends call
    :func:`~wrenchset.distribution.solution.mark_sag_limit`).

    Raises
    ------
    DistributionError
        Unknown or unavailable solver, or one that does not handle the
        objective or the constraints.  Bad poses never raise: they get their
        status and reason.
    """
    solve, option = get_backend(solver)
    if problem.robot.m == problem.robot.n and not problem.has_constraints:
        result = solve_valid(problem, lambda sub: _square(sub, solver), f"{solver} (square)")
    else:
        result = solve_valid(problem, lambda sub: solve(sub, option), solver)
    if check is not None:
        from .check import check_distribution

        result = result.with_check(check_distribution(problem, result, check))
    return result


def distribute(robot, position, rpy=None, *, payload=None, wrench=None, external=None, objective: str = "min-norm",
               solver: str = "native", weights=None, reference=None, validity: bool | float = False, A_eq=None,
               b_eq=None, G=None, h=None, check: str | None = None) -> DistributionResult:
    """Tension distributions of ``robot`` at one pose or a batch.

    Builds the problem with :func:`~wrenchset.distribution.problem.distribution_problem`
    (see it for every argument) and solves it with :func:`solve_problem`.

    Examples
    --------
    >>> result = distribute(robot, [[0, 0, 10]], payload=200, objective="min-sum")   # doctest: +SKIP
    >>> result.status, result.tau_x                                                   # doctest: +SKIP
    """
    from .problem import distribution_problem

    problem = distribution_problem(robot, position, rpy, payload=payload, wrench=wrench, external=external,
                                   objective=objective, weights=weights, reference=reference, validity=validity,
                                   A_eq=A_eq, b_eq=b_eq, G=G, h=h)
    return solve_problem(problem, solver, check)


def solve_valid(problem: DistributionProblem, solve, solver: str) -> DistributionResult:
    """``solve(sub)`` on the poses of ``problem`` whose pose and external wrench are finite; the
    other poses get status ``invalid`` and their reason.
    """
    from ..status import NON_FINITE_POSE, NON_FINITE_WRENCH
    from .solution import DistributionResult, DistributionStatus

    poses = problem.poses
    if np.isfinite(poses.position).all() and np.isfinite(poses.rpy).all() and np.isfinite(problem.wrench).all():
        return solve(problem)  # one reduction each for the usual case
    finite_pose = poses.finite
    valid = finite_pose & np.isfinite(problem.wrench).all(axis=1)
    if valid.all():
        return solve(problem)
    reason = np.where(finite_pose, NON_FINITE_WRENCH, NON_FINITE_POSE).astype(object)
    if not valid.any():
        P, m = len(problem), problem.robot.m
        with np.errstate(invalid="ignore", divide="ignore"):  # the geometry of non-finite poses
            return DistributionResult.from_chord_forces(problem, np.full((P, m), np.nan),
                                                        np.full(P, DistributionStatus.INVALID), reason, 0.0,
                                                        solver=solver)
    sub = problem.take(np.flatnonzero(valid))
    return solve(sub).expanded(valid, reason)


def _square(problem: DistributionProblem, solver: str) -> DistributionResult:
    """m = n: the unique solution of Eq 26, then the bound check."""
    from ..cables import StaticsStatus
    from ..statics import linear_square_solve
    from .solution import OUTSIDE_AWS, DistributionResult, DistributionStatus, mark_sag_limit

    start = time.perf_counter()
    robot = problem.robot
    t, L, c, s, code, _ = linear_square_solve(robot, problem.poses, problem.wrench, robot.weight_per_length)
    elapsed = (time.perf_counter() - start) / max(len(problem), 1)
    bounds = problem.bounds
    status = np.full(len(problem), DistributionStatus.OPTIMAL, dtype=np.int8)
    reason = np.full(len(problem), "", dtype=object)
    slack = tol.distribution_feasibility * np.nanmax(np.abs(bounds.t_hi), axis=1, initial=1.0)[:, None]
    with np.errstate(invalid="ignore"):
        outside = ((t < bounds.t_lo - slack) | (t > bounds.t_hi + slack)).any(axis=1)
    status[outside] = DistributionStatus.INFEASIBLE
    reason[outside] = OUTSIDE_AWS
    empty = ~bounds.feasible
    status[empty] = DistributionStatus.INFEASIBLE
    reason[empty] = bounds.reasons[empty]
    singular = code == StaticsStatus.SINGULAR
    status[singular] = DistributionStatus.SINGULAR
    reason[singular] = "the wrench matrix is singular at this pose"
    return mark_sag_limit(problem, DistributionResult.from_chord_forces(problem, t, status, reason, elapsed,
                                                                        solver=f"{solver} (square)",
                                                                        chords=(L, c, s)))
