"""The pose loop shared by the general-purpose (per-pose) backends.

Poses whose bounds are empty or whose wrench matrix is rank-deficient get
their status without calling the solver; the others are solved one by one,
each warm-started from the previous pose's solution where the solver can use
it.  A pose the solver fails on gets ``solver-error`` with the solver's
message; it never stops the batch.  So does a pose whose solution, although
the solver calls it optimal, leaves a relative equilibrium residual above
:data:`RESIDUAL_ACCEPT` (``tol.residual_accept``; the solvers are asked for 1e-10).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Protocol, cast

import numpy as np

from ...statics import equilibrium_residual
from ...tolerances import tol
from ..objectives import PoseProgram
from ..solution import OUTSIDE_AWS, OUTSIDE_CONSTRAINED, DistributionResult, DistributionStatus, mark_sag_limit

__all__ = ["PoseBackend", "RESIDUAL_ACCEPT", "prepared_solve", "solve_each_pose", "rank_ratio"]

#: the default largest relative equilibrium residual (:func:`~wrenchset.statics.equilibrium_residual`)
#: of a solution reported optimal, ``tol.residual_accept`` (read at each solve); far above the solvers'
#: accuracy (``tol.solver_accuracy`` on forces of order one), so that only a solution that does not
#: balance the platform is refused.
RESIDUAL_ACCEPT = tol.residual_accept
#: the reason of an optimal-looking solution refused for its residual.
UNBALANCED = "the solver's solution does not balance the platform (relative residual {:.1e})"


class PoseBackend(Protocol):
    """A solver built once for a problem structure, called once per pose."""

    name: str
    #: the solution used last, the next pose's warm start (set by :func:`solve_each_pose`)
    last: np.ndarray | None

    def solve(self, program: PoseProgram, initvals: np.ndarray | None) -> tuple[int, np.ndarray | None, int, str]:
        """Returns (status, u or None, iterations, message) for one pose."""

    # optional: prepare(data) -> solve(initvals), the one-pose solve on the buffers of a
    # wrenchset.distribution.pose_data.PoseData, with the solver's matrices allocated once


def prepared_solve(backend: PoseBackend, data) -> Callable[[np.ndarray | None], tuple]:
    """``solve(initvals) -> (status, u, iterations, message)`` on the program of ``data``
    (a :class:`~wrenchset.distribution.pose_data.PoseData`): the backend's ``prepare`` when it has one,
    else its :meth:`PoseBackend.solve` on the program's buffers.
    """
    prepare = getattr(backend, "prepare", None)
    if prepare is not None:
        return prepare(data)
    program = data.program

    def solve(initvals: np.ndarray | None = None) -> tuple:
        return backend.solve(program, initvals)

    return solve


def rank_ratio(W: np.ndarray) -> np.ndarray:
    """Hadamard ratio of the rows of W (..., n, m): sqrt(det(W W^T)) / prod |row|, in [0, 1]."""
    gram = W @ np.swapaxes(W, -1, -2)
    norms = np.sqrt(np.einsum("...ii->...i", gram)).prod(axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(norms > 0, np.sqrt(np.maximum(np.linalg.det(gram), 0.0)) / norms, 0.0)


def solve_each_pose(problem, backend: PoseBackend, solver: str, warm_start: bool = True,
                    initvals: np.ndarray | None = None) -> DistributionResult:
    """Solve every pose of ``problem`` with ``backend``.

    ``initvals`` warm-starts the first pose (a previous solution in the
    solver's variables, ``u`` of :class:`~wrenchset.distribution.objectives.PoseProgram`);
    the solution used last is kept in ``backend.last``.
    """
    P, m = len(problem), problem.robot.m
    bounds = problem.bounds
    t = np.full((P, m), np.nan)
    status = np.full(P, DistributionStatus.SOLVER_ERROR, dtype=np.int8)
    reason = np.full(P, "", dtype=object)
    elapsed = np.zeros(P)
    iterations = np.full(P, -1, dtype=np.int64)
    feasible = bounds.feasible
    reason[~feasible] = bounds.reasons[~feasible]
    status[~feasible] = DistributionStatus.INFEASIBLE
    with np.errstate(invalid="ignore"):
        singular = feasible & ~(rank_ratio(problem.chord_matrix) >= tol.singular)
    status[singular] = DistributionStatus.SINGULAR
    reason[singular] = "the wrench matrix is rank-deficient at this pose"
    infeasible_reason = OUTSIDE_CONSTRAINED if problem.has_constraints else OUTSIDE_AWS
    previous = initvals
    for p in np.flatnonzero(feasible & ~singular):
        program = problem.program(p)
        start = time.perf_counter()
        st, u, its, msg = backend.solve(program, previous if warm_start else None)
        elapsed[p] = time.perf_counter() - start
        status[p] = st
        iterations[p] = its
        if st == DistributionStatus.OPTIMAL:
            u = cast(np.ndarray, u)  # an optimal solve returns its solution
            t[p] = u[:m] * program.scale
            res = equilibrium_residual(problem.chord_matrix[p:p + 1], t[p:p + 1], problem.cable_wrench[p:p + 1],
                                       problem.wrench[p:p + 1])[0]
            if not (res <= tol.residual_accept and np.isfinite(t[p]).all()):
                status[p] = DistributionStatus.SOLVER_ERROR
                reason[p] = UNBALANCED.format(res)
                continue
            previous = u
            backend.last = u
        else:
            reason[p] = infeasible_reason if st == DistributionStatus.INFEASIBLE else msg
    return mark_sag_limit(problem, DistributionResult.from_chord_forces(problem, t, status, reason, elapsed,
                                                                        solver=solver, iterations=iterations))
