"""Tension distribution of redundant robots (m >= n cables for n DOF).

The chord forces t (tau_x = t cos(beta_0)) that balance the platform,
W_x tau_x = f_e - f_cab (Eq 22), within the bounds the tension limits give,
chosen by an objective (min-norm, min-sum, min-max), batched over poses::

    import wrenchset as ws
    robot = ws.load_robot("configs/suspended_8x6.yaml")
    result = ws.distribute(robot, [[0, 0, 10]], payload=200)
    result.tau_x, result.tension_max, result.status

One result type for every backend (``solver="native"`` (default),
``"cvxpy[:SOLVER]"``, ``"qpsolvers:SOLVER"``); for planning code calling one
pose at a time, :class:`TensionSolver`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import attach
from .backends import BACKENDS, load_backends, register_backend
from .objectives import OBJECTIVES

if TYPE_CHECKING:
    from ..bounds import Bounds, tension_bounds
    from .check import CHECK_MODELS, ModelCheck, check_distribution
    from .planner import TensionSolver
    from .problem import DistributionProblem, distribution_problem
    from .solution import OUTSIDE_AWS, DistributionResult, DistributionStatus, mark_sag_limit
    from .solve import distribute, solve_problem, solve_valid

__all__ = [
    "BACKENDS",
    "Bounds",
    "CHECK_MODELS",
    "DistributionProblem",
    "DistributionResult",
    "DistributionStatus",
    "ModelCheck",
    "OBJECTIVES",
    "OUTSIDE_AWS",
    "TensionSolver",
    "check_distribution",
    "distribute",
    "distribution_problem",
    "load_backends",
    "register_backend",
    "mark_sag_limit",
    "solve_problem",
    "solve_valid",
    "tension_bounds",
]


# The problem, its bounds and the results need compiled kernels: they are imported on first use, so
# that reading the objectives and backends (the command line's parser does) stays light.
__getattr__, __dir__ = attach(__name__, {
    "Bounds": "..bounds",
    "tension_bounds": "..bounds",
    "CHECK_MODELS": ".check",
    "ModelCheck": ".check",
    "check_distribution": ".check",
    "TensionSolver": ".planner",
    "DistributionProblem": ".problem",
    "distribution_problem": ".problem",
    "OUTSIDE_AWS": ".solution",
    "DistributionResult": ".solution",
    "DistributionStatus": ".solution",
    "mark_sag_limit": ".solution",
    "distribute": ".solve",
    "solve_problem": ".solve",
    "solve_valid": ".solve",
})
