"""Solver backends of the tension distribution, one module per backend.

Each backend registers ``solve(problem, option) -> DistributionResult`` in
:data:`BACKENDS` when its module imports (that is, when its solver library is
installed); ``solver="name:option"`` selects it and passes ``option``.  The
modules are imported on first use, so that a command line that only needs the
native solver does not pay for importing cvxpy; :func:`load_backends` imports
them all.
"""

from __future__ import annotations

import importlib
import logging
from collections.abc import Callable

from ...exceptions import DistributionError

__all__ = ["BACKENDS", "POSE_BACKENDS", "register_backend", "get_backend", "load_backends", "KNOWN_BACKENDS"]

log = logging.getLogger(__name__)

#: name -> solve(problem, option) of every backend whose import worked.
BACKENDS: dict[str, Callable] = {}
#: name -> make(robot, objective, n_eq, n_ineq, option) of the per-pose backends (for the planner).
POSE_BACKENDS: dict[str, Callable] = {}

#: backend name -> (module, package to install) of every backend wrenchset knows.
KNOWN_BACKENDS: dict[str, tuple[str, str]] = {
    "native": ("native_backend", "numba"),
    "cvxpy": ("cvxpy_backend", "cvxpy"),
    "qpsolvers": ("qpsolvers_backend", "qpsolvers"),
}

_FAILED: dict[str, str] = {}


def register_backend(name: str, solve: Callable, pose_backend: Callable | None = None) -> None:
    """Make ``solve(problem, option)`` available as ``solver=name[:option]``.

    ``pose_backend(robot, objective, n_eq, n_ineq, option)``, when given,
    builds the backend's one-pose solver (a
    :class:`~wrenchset.distribution.backends.per_pose.PoseBackend`) for
    :class:`~wrenchset.distribution.planner.TensionSolver`.
    """
    BACKENDS[name] = solve
    if pose_backend is not None:
        POSE_BACKENDS[name] = pose_backend


def _load(name: str) -> None:
    if name in BACKENDS or name in _FAILED:
        return
    module, _ = KNOWN_BACKENDS[name]
    try:
        importlib.import_module(f"{__name__}.{module}")
    except ImportError as exc:  # the solver library is not installed
        _FAILED[name] = str(exc)
        log.debug("backend %s unavailable: %s", name, exc)


def load_backends() -> dict[str, Callable]:
    """Import every known backend that can be; returns :data:`BACKENDS`."""
    for name in KNOWN_BACKENDS:
        _load(name)
    return BACKENDS


def get_backend(solver: str) -> tuple[Callable, str | None]:
    """The backend of ``solver="name[:option]"`` and its option.

    Raises
    ------
    DistributionError
        Unknown backend, or one whose library is not installed.
    """
    if not isinstance(solver, str) or not solver:
        raise DistributionError(f"solver: expected 'native', 'cvxpy[:SOLVER]' or 'qpsolvers:SOLVER', got {solver!r}")
    name, _, option = solver.partition(":")
    if name in KNOWN_BACKENDS:
        _load(name)
    if name in BACKENDS:
        return BACKENDS[name], option or None
    if name in KNOWN_BACKENDS:
        raise DistributionError(f"solver {solver!r} is not available ({_FAILED.get(name, 'import failed')}): "
                                f"pip install {KNOWN_BACKENDS[name][1]}")
    raise DistributionError(f"solver: unknown backend {name!r}; choose one of "
                            f"{', '.join(sorted(load_backends()))} (as 'name' or 'name:SOLVER')")
