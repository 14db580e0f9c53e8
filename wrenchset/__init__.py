"""wrenchset: static analysis of large cable-driven parallel robots with heavy cables.

The statics of the platform with Irvine's parabolic cables is linear,
``W_x tau_x + f_cab = f_e`` (Gouttefarde et al. 2011, Eq 22); wrenchset
computes it, batched over poses, beside the massless, inextensible-catenary
and elastic-catenary models.

Data flows one way: robot file -> :class:`Robot` -> :class:`Poses` -> cable
model -> result.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from . import exceptions as _exceptions
from ._lazy import attach
from .exceptions import (ConfigError, DistributionError, EmptySetError, ExportError, FlatSetError, MissingDependencyError,
                         MissingSolverError, ModelError, PoseError, SweepError, WrenchError, WrenchsetError)
from .tolerances import Tolerances, tol

if TYPE_CHECKING:
    from .aws import (AvailableWrenchSet, MarginResult, MarginStatus, RequiredWrenchSet, available_wrench_set,
                      capacity_margin, required_wrench_set)
    from .bounds import Bounds, tension_bounds
    from .cables import CableState, StaticsResult, StaticsStatus, get_model
    from .distribution import (DistributionProblem, DistributionResult, DistributionStatus, TensionSolver, distribute,
                               distribution_problem)
    from .geometry import ChordGeometry, chord_geometry
    from .poses import Poses, as_poses, read_poses_csv, rotation_matrices
    from .exchange.robot_reader import load_robot, robot_from_mapping
    from .robot import Robot
    from .statics import cable_weight_wrench, external_wrench, solve_statics, wrench_matrix
    from .warmup import warm_up

#: The version of wrenchset; ``pyproject.toml`` reads it from here.
__version__ = "0.1.0"

#: Public name -> the module that defines it; each is imported on first use.
_LAZY = {
    "AvailableWrenchSet": ".aws",
    "MarginResult": ".aws",
    "MarginStatus": ".aws",
    "RequiredWrenchSet": ".aws",
    "available_wrench_set": ".aws",
    "capacity_margin": ".aws",
    "required_wrench_set": ".aws",
    "Bounds": ".bounds",
    "tension_bounds": ".bounds",
    "CableState": ".cables",
    "StaticsResult": ".cables",
    "StaticsStatus": ".cables",
    "get_model": ".cables",
    "DistributionProblem": ".distribution",
    "DistributionResult": ".distribution",
    "DistributionStatus": ".distribution",
    "TensionSolver": ".distribution",
    "distribute": ".distribution",
    "distribution_problem": ".distribution",
    "ChordGeometry": ".geometry",
    "chord_geometry": ".geometry",
    "Poses": ".poses",
    "as_poses": ".poses",
    "read_poses_csv": ".poses",
    "rotation_matrices": ".poses",
    "Robot": ".robot",
    "load_robot": ".exchange.robot_reader",
    "robot_from_mapping": ".exchange.robot_reader",
    "cable_weight_wrench": ".statics",
    "external_wrench": ".statics",
    "solve_statics": ".statics",
    "wrench_matrix": ".statics",
    "warm_up": ".warmup",
}

__all__ = sorted([
    "ConfigError",
    "DistributionError",
    "EmptySetError",
    "ExportError",
    "FlatSetError",
    "MissingDependencyError",
    "MissingSolverError",
    "ModelError",
    "PoseError",
    "SweepError",
    "Tolerances",
    "WrenchError",
    "WrenchsetError",
    "tol",
    *_LAZY,
])

# The computations need numba and large libraries; they are imported when a name that needs them is
# first used, so that `import wrenchset` and the command line's start stay light.
_lazy_getattr, __dir__ = attach(__name__, _LAZY)


def __getattr__(name: str):
    if name in _exceptions.RENAMED:  # a former name of an error: the same class, with a DeprecationWarning
        return _exceptions.renamed(__name__, name)
    return _lazy_getattr(name)
