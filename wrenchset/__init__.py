"""wrenchset: static analysis of large cable-driven parallel robots with heavy cables.

The statics of the platform with Irvine's parabolic cables is linear,
``W_x tau_x + f_cab = f_e`` (Gouttefarde et al. 2011, Eq 22); wrenchset
computes it, batched over poses, beside the massless, inextensible-catenary
and elastic-catenary models.

Data flows one way: robot file -> :class:`Robot` -> :class:`Poses` -> cable
model -> result.

Where each concept lives
------------------------
* the robot: ``robot`` (:class:`Robot` and its checks), ``regions`` (the
  workspace), ``exchange`` (robot files: ``robot_file`` reads the YAML within
  limits, ``robot_schema`` its keys, ``robot_reader`` builds the robot;
  ``export`` writes meshes), ``_validate`` (the rules on values);
* poses and geometry: ``poses``, ``geometry`` (chords), ``pose_core`` (the one
  per-pose kernel core: rotation, chords, W_u and f_cab, the balance);
* cable models: ``cables`` (``massless``, ``parabolic``, ``catenary``,
  ``elastic``, ``stretch`` for the unstrained length, behind ``base``);
* statics and bounds: ``statics`` (W_x, f_cab, the square statics, with the LU of ``linalg``),
  ``bounds`` (chord-force bounds from the tension limits, Eq 13);
* tension distribution: ``distribution`` (``problem`` and ``validation``,
  ``objectives``, ``solve``, ``solution``, ``check``; the native solver in
  ``native``, ``native_kernel``, ``native_pose``, ``native_layout`` and the
  active-set routines ``_kernels``; the other solvers in ``backends``; the
  planner ``planner`` with ``pose_data``);
* available wrench sets: ``aws`` (``available``, ``zonotope`` with
  ``zonotope_kernels`` and ``tableau``, ``margin`` with ``margin_kernel`` and
  ``pose_kernels``, ``mesh`` with ``slice_kernels`` and ``mesh_kernels``,
  ``required``, ``polytope``);
* workspaces and reports: ``workspace`` (lattices), ``sweep`` (the chunked,
  resumable evaluation), ``report`` (tables, maps, the HTML page);
* outcomes and errors: ``status`` (one numbering of every status),
  ``exceptions``, ``tolerances`` (one tolerance object, :data:`tol`);
* compilation and threads: ``_jit`` (the kernel cache), ``warmup``,
  ``parallel``, ``batch``; the command line: ``cli``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from . import exceptions as _exceptions
from ._lazy import attach

# Each public name is imported as itself (`X as X`), the form that marks it exported to type
# checkers and linters: they cannot evaluate the __all__ built below.
from .exceptions import ConfigError as ConfigError
from .exceptions import DistributionError as DistributionError
from .exceptions import EmptySetError as EmptySetError
from .exceptions import ExportError as ExportError
from .exceptions import FlatSetError as FlatSetError
from .exceptions import MissingDependencyError as MissingDependencyError
from .exceptions import MissingSolverError as MissingSolverError
from .exceptions import ModelError as ModelError
from .exceptions import PoseError as PoseError
from .exceptions import SweepError as SweepError
from .exceptions import WrenchError as WrenchError
from .exceptions import WrenchsetError as WrenchsetError
from .tolerances import Tolerances as Tolerances
from .tolerances import tol as tol

if TYPE_CHECKING:
    from .aws import AvailableWrenchSet as AvailableWrenchSet
    from .aws import MarginResult as MarginResult
    from .aws import MarginStatus as MarginStatus
    from .aws import RequiredWrenchSet as RequiredWrenchSet
    from .aws import available_wrench_set as available_wrench_set
    from .aws import capacity_margin as capacity_margin
    from .aws import required_wrench_set as required_wrench_set
    from .bounds import Bounds as Bounds
    from .bounds import tension_bounds as tension_bounds
    from .cables import CableState as CableState
    from .cables import StaticsResult as StaticsResult
    from .cables import StaticsStatus as StaticsStatus
    from .cables import get_model as get_model
    from .distribution import DistributionProblem as DistributionProblem
    from .distribution import DistributionResult as DistributionResult
    from .distribution import DistributionStatus as DistributionStatus
    from .distribution import TensionSolver as TensionSolver
    from .distribution import distribute as distribute
    from .distribution import distribution_problem as distribution_problem
    from .exchange.robot_reader import load_robot as load_robot
    from .exchange.robot_reader import robot_from_mapping as robot_from_mapping
    from .geometry import ChordGeometry as ChordGeometry
    from .geometry import chord_geometry as chord_geometry
    from .poses import Poses as Poses
    from .poses import as_poses as as_poses
    from .poses import read_poses_csv as read_poses_csv
    from .poses import rotation_matrices as rotation_matrices
    from .robot import Robot as Robot
    from .statics import cable_weight_wrench as cable_weight_wrench
    from .statics import external_wrench as external_wrench
    from .statics import solve_statics as solve_statics
    from .statics import wrench_matrix as wrench_matrix
    from .warmup import warm_up as warm_up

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
