"""``solver="native"``: the compiled exact solver of :mod:`wrenchset.distribution.native`.

It handles ``min-norm`` and ``min-sum`` without user constraints, batched
over poses on every core, and computes the cable states at the optimum in
the same pass; this module only wraps its arrays into a
:class:`~wrenchset.distribution.solution.DistributionResult`.

``solver="native:specialize"`` always runs the kernel compiled for the
robot's number of cables (``specialize=True`` of
:func:`~wrenchset.distribution.native.solve_native`; by default only batches
of at least ``SPECIALIZE_BATCH`` poses do, counted over the whole batch call
when :func:`wrenchset.distribute` solves it in chunks), ``"native:generic"`` never does:
the same results either way, only the speed and the compilations differ.
"""

from __future__ import annotations

import time

import numpy as np

from ...exceptions import DistributionError
from ...batch import batch_size
from ..native import NATIVE_OBJECTIVES, SPECIALIZE_BATCH, NativeStatus, solve_native
from ..solution import OUTSIDE_AWS, DistributionResult, DistributionStatus
from . import register_backend

__all__ = ["STATUS_OF_NATIVE"]

#: NativeStatus -> DistributionStatus.
STATUS_OF_NATIVE = np.zeros(max(int(s) for s in NativeStatus) + 1, dtype=np.int8)
STATUS_OF_NATIVE[NativeStatus.OPTIMAL] = DistributionStatus.OPTIMAL
STATUS_OF_NATIVE[NativeStatus.INFEASIBLE_BOUNDS] = DistributionStatus.INFEASIBLE
STATUS_OF_NATIVE[NativeStatus.INFEASIBLE] = DistributionStatus.INFEASIBLE
STATUS_OF_NATIVE[NativeStatus.SINGULAR] = DistributionStatus.SINGULAR
STATUS_OF_NATIVE[NativeStatus.SOLVER_ERROR] = DistributionStatus.SOLVER_ERROR
STATUS_OF_NATIVE[NativeStatus.INVALID] = DistributionStatus.INVALID
STATUS_OF_NATIVE[NativeStatus.SAG_LIMIT] = DistributionStatus.SAG_LIMIT


#: solver="native[:option]" -> specialize= of solve_native
_OPTIONS = {None: None, "": None, "specialize": True, "generic": False}


def check_native(objective: str, has_constraints: bool) -> None:
    """Raise a DistributionError for what the native solver does not handle."""
    if objective not in NATIVE_OBJECTIVES:
        raise DistributionError(f"solver 'native' handles {' and '.join(NATIVE_OBJECTIVES)}, not {objective!r}: "
                                "use solver='cvxpy' (or 'qpsolvers:highs') for it")
    if has_constraints:
        raise DistributionError("solver 'native' takes no user constraints (A_eq, b_eq, G, h): use solver='cvxpy' "
                                "or 'qpsolvers:SOLVER' for them")


def solve(problem, option: str | None) -> DistributionResult:
    """All poses of ``problem`` with the native solver, in one pass that also computes the cable states."""
    if option not in _OPTIONS:
        raise DistributionError(f"solver 'native' takes the options 'native:specialize' (always the kernel compiled "
                                f"for the robot's m) and 'native:generic' (never), got 'native:{option}'")
    check_native(problem.objective, problem.has_constraints)
    start = time.perf_counter()
    sol = solve_native(problem.robot, problem.poses, problem.wrench, objective=problem.objective,
                       weights=problem.weights, reference=problem.reference if problem.reference_given else None,
                       validity=problem.validity, states=True, specialize=_specialize(option, len(problem)))
    elapsed = time.perf_counter() - start
    reason = sol.reasons()
    reason[sol.status == NativeStatus.INFEASIBLE] = OUTSIDE_AWS
    return DistributionResult.from_states(problem, sol.state, sol.unstrained_length, STATUS_OF_NATIVE[sol.status],
                                          reason, elapsed / max(len(problem), 1),
                                          solver=f"native:{option}" if option else "native",
                                          active=sol.active,
                                          residual=sol.residual, iterations=sol.iterations)


def _specialize(option: str | None, poses: int) -> bool:
    """``specialize=`` of :func:`~wrenchset.distribution.native.solve_native` for ``poses`` of a batch:
    by default chosen by the size of the whole batch call (:func:`wrenchset.batch.batch_size`), so
    that its chunks run the same kernel as the whole batch would."""
    chosen = _OPTIONS[option]
    return batch_size(poses) >= SPECIALIZE_BATCH if chosen is None else chosen


register_backend("native", solve)
